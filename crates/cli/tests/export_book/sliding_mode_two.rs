//! The two-output (yaw rate, lateral acceleration) sliding-mode observer
//! export reproduces the `lpvev-rt` observer built by hand from the design
//! file's numbers: `remove_feedthrough` then `step_scheduled_output`.

use lpvev_rt::feedthrough::remove_feedthrough;
use lpvev_rt::kinematic::KinematicBlend;

use super::lateral_acceleration::{mat, recorded, two_output_spec};
use super::*;

fn number(v: &Value, what: &str) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{what}: {v}"))
}

type Cv = [[[f64; 2]; 2]; 4];
type Dv = [[[f64; 1]; 2]; 4];

/// The runtime data, `Cⱼ`, `Dⱼ`, `B₂ⱼ` and the speed range of the JSON.
fn from_json(d: &Value, h: f64) -> (SlidingModeData<f64, 2, 1, 2, 4>, Cv, Dv, Dv, (f64, f64)) {
    let eps_y = number(&d["eps_y_radps"], "eps_y_radps");
    let switching = match d["switching"].as_str() {
        Some("dead_zone") => Switching::DeadZone { eps_y },
        Some("boundary_layer") => Switching::BoundaryLayer { eps_y },
        Some("off") => Switching::Off,
        other => panic!("switching {other:?}"),
    };
    let cv: Cv = std::array::from_fn(|j| mat(&d["output_vertices"][j]["c"], "c"));
    let dv: Dv = std::array::from_fn(|j| mat(&d["output_vertices"][j]["d"], "d"));
    let data = SlidingModeData {
        a: std::array::from_fn(|j| mat(&d["vertices"][j]["a"], "a")),
        b1: std::array::from_fn(|j| mat(&d["vertices"][j]["b1"], "b1")),
        f: std::array::from_fn(|j| mat(&d["f"][j], "f")),
        l_hat: std::array::from_fn(|j| mat(&d["gains"][j], "gains")),
        c: cv[0],
        p: mat(&d["p"], "p"),
        c1: std::array::from_fn(|j| number(&d["c1"][j], "c1")),
        c2: std::array::from_fn(|j| number(&d["c2"][j], "c2")),
        h,
        switching,
    };
    let b2: Dv = std::array::from_fn(|j| mat(&d["vertices"][j]["b2"], "b2"));
    let range = (
        number(&d["scheduling"]["v_min_mps"], "v_min"),
        number(&d["scheduling"]["v_max_mps"], "v_max"),
    );
    (data, cv, dv, b2, range)
}

/// Per row `[rc, β̂, r̂, κ, e_r, e_ay]` (κ, e 0 on an error) of the runtime
/// observer on the recording `(vx, M_z, δ, r, a_y)`, and `[rc_blend,
/// β̂_blend]` of the design's kinematic blend when it has one, stepped
/// first with the observer's `β̂` before its step
/// (`lpvev_rt::kinematic::KinematicBlend`, built here from the JSON).
fn reference(d: &Value, log: &[[f64; 5]], h: f64) -> Vec<Vec<f64>> {
    let (data, cv, dv, b2, (lo, hi)) = from_json(d, h);
    let weights = RectangleWeights::new(lo, hi).unwrap();
    let mut obs = SlidingModeObserver::new(data, [0.0; 2]).unwrap();
    let record = d.get("kinematic_blend").cloned();
    let mut blend: Option<KinematicBlend<f64>> = None;
    log.iter()
        .map(|&[vx, mz, delta, r, ay]| {
            let blended = record.as_ref().map(|b| {
                let kb = blend.get_or_insert_with(|| {
                    KinematicBlend::new(
                        number(&b["crossover_radps"], "crossover"),
                        number(&b["v_min_mps"], "v_min"),
                        obs.state()[0],
                        vx,
                    )
                    .and_then(|k| k.with_scale(b["accelerometer_scale"].as_f64().unwrap_or(1.0)))
                    .unwrap()
                });
                if kb.step(obs.state()[0], ay, r, vx, h).is_ok() {
                    0.0
                } else {
                    -1.0
                }
            });
            let mut row = observer_row(&mut obs, &weights, &cv, &dv, &b2, [vx, mz, delta, r, ay]);
            if let (Some(rcb), Some(kb)) = (blended, &blend) {
                row.extend([rcb, kb.sideslip(vx).unwrap()]);
            }
            row
        })
        .collect()
}

/// One row `[rc, β̂, r̂, κ, e_r, e_ay]` of the runtime observer.
fn observer_row(
    obs: &mut SlidingModeObserver<f64, 2, 1, 2, 4>,
    weights: &RectangleWeights<f64>,
    cv: &Cv,
    dv: &Dv,
    b2: &Dv,
    [vx, mz, delta, r, ay]: [f64; 5],
) -> Vec<f64> {
    let eta = weights.weights(vx).unwrap();
    let step = remove_feedthrough(dv, &eta, &[delta], &[r, ay])
        .and_then(|y| obs.step_scheduled_output(&eta, cv, &[delta], &y));
    match step {
        Ok(s) => {
            obs.add_known_input(&eta, b2, &[mz]).unwrap();
            let x = obs.state();
            vec![0.0, x[0], x[1], s.kappa, s.innovation[0], s.innovation[1]]
        }
        Err(_) => {
            let x = obs.state();
            vec![-1.0, x[0], x[1], 0.0, 0.0, 0.0]
        }
    }
}

fn agree(got: &[Vec<f64>], want: &[Vec<f64>], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: rows");
    let mut worst: f64 = 0.0;
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert_eq!(g[0], w[0], "{what} row {k}: status {g:?} vs {w:?}");
        for i in 1..w.len() {
            let e = if w[i] == 0.0 {
                g[i].abs()
            } else {
                (g[i] - w[i]).abs() / w[i].abs()
            };
            assert!(
                e <= 1e-12,
                "{what} row {k} column {i}: {g:?} vs lpvev-rt {w:?}"
            );
            worst = worst.max(e);
        }
    }
    eprintln!(
        "{what}: {} steps, worst relative difference {worst:e}",
        got.len()
    );
}

#[test]
fn two_output_sliding_mode_export_reproduces_the_runtime_observer() {
    let dir = scratch("ch2two");
    let spec = two_output_spec(&dir, "ch2_sliding_mode_observer.toml", &["k_min", "k_max"]);
    let d = design_and_export_path(&dir, &spec, "smo2");
    assert_eq!(d["recipe"], "sliding_mode_observer");
    let h = 1e-3;
    let log = recorded(&dir, &dir.join("smo2.json"));
    let want = reference(&d, &log, h);
    let failed = want.iter().filter(|w| w[0] != 0.0).count();
    let injecting = want.iter().filter(|w| w[3] > 0.0).count();
    eprintln!(
        "{} steps: {injecting} injecting, {failed} refused",
        want.len()
    );
    assert_eq!(failed, 1, "the row with a non-finite a_y, and only it");
    assert!(injecting > 0, "the switching terms never acted");
    let header = std::fs::read_to_string(dir.join("smo2.h")).unwrap();
    assert!(header.contains("#define LPVEV_NY 2"), "{header}");
    let input = rows(&log.iter().map(|r| r.to_vec()).collect::<Vec<_>>());
    let driver = format!(
        "#include <stdio.h>\n#include \"smo2.h\"\n\
         int main(void) {{\n  double x[LPVEV_NX] = {{0.0, 0.0}}, vx, mz, delta, y[2], eta[LPVEV_NV], ey[2], kappa;\n  \
         const double h = {h:?};\n  const double zero[LPVEV_NV] = {{0.0, 0.0, 0.0, 0.0}};\n  \
         while (scanf(\"%lf %lf %lf %lf %lf\", &vx, &mz, &delta, &y[0], &y[1]) == 5) {{\n    \
         int rc;\n    if (lpvev_weights(vx, eta)) return 3;\n    \
         rc = lpvev_smo_step(x, eta, delta, y, h, ey, &kappa);\n    \
         if (rc == 0) {{\n      if (lpvev_smo_known_moment(x, eta, mz, h)) return 4;\n      \
         printf(\"0 %.17g %.17g %.17g %.17g %.17g\\n\", x[0], x[1], kappa, ey[0], ey[1]);\n    }} else {{\n      \
         if (rc != LPVEV_ERR_NONFINITE) return 5;\n      \
         printf(\"-1 %.17g %.17g 0 0 0\\n\", x[0], x[1]);\n    }}\n  }}\n  \
         y[0] = 0.1;\n  y[1] = 1.0;\n  \
         if (lpvev_smo_step(x, zero, 0.0, y, h, ey, &kappa) != LPVEV_ERR_SINGULAR) return 6;\n  \
         if (lpvev_smo_step(x, eta, 0.0, y, -h, ey, &kappa) != LPVEV_ERR_NONFINITE) return 7;\n  \
         if (lpvev_smo_update(x, NAN, 0.0, y, h, ey, &kappa) != LPVEV_ERR_NONFINITE) return 8;\n  \
         return 0;\n}}\n"
    );
    if let Some(out) = run_c(&dir, "smo2", &driver, &input) {
        agree(&out, &want, "C");
    }
    let main_rs = format!(
        "#[path = \"smo2.rs\"]\nmod smo;\nuse std::io::BufRead;\n\
         fn main() {{\n    let mut o = smo::observer({h:?}).unwrap();\n    \
         for l in std::io::stdin().lock().lines() {{\n        \
         let x: Vec<f64> = l.unwrap().split_whitespace().map(|t| t.parse().unwrap()).collect();\n        \
         let eta = smo::eta(x[0]).unwrap();\n        \
         match smo::step(&mut o, &eta, x[2], &[x[3], x[4]]) {{\n            \
         Ok(s) => {{\n                o.add_known_input(&eta, &smo::B2, &[x[1]]).unwrap();\n                \
         println!(\"0 {{:?}} {{:?}} {{:?}} {{:?}} {{:?}}\", o.state()[0], o.state()[1], s.kappa, s.innovation[0], s.innovation[1]);\n            }}\n            \
         Err(_) => println!(\"-1 {{:?}} {{:?}} 0 0 0\", o.state()[0], o.state()[1]),\n        }}\n    }}\n    \
         assert!(smo::GAMMA > 0.0 && smo::EPS_Y > 0.0 && smo::P[0][0] > 0.0);\n}}\n"
    );
    if let Some(out) = run_rust(&dir, "smo2", &main_rs, &input) {
        agree(&out, &want, "Rust module");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The C driver of a blended design: per row the blend's step with the
/// observer's `β̂` first, then the observer's; `rc β̂ r̂ κ e_r e_ay rc_blend β̂_blend`.
const C_BLEND_DRIVER: &str = r#"
#include <stdio.h>
#include "smo2b.h"
int main(void) {
    double x[LPVEV_NX] = {0.0, 0.0}, vx, mz, delta, y[2], eta[LPVEV_NV], ey[2], kappa, vy = 0.0, beta;
    int first = 1;
    while (scanf("%lf %lf %lf %lf %lf", &vx, &mz, &delta, &y[0], &y[1]) == 5) {
        int rc, rcb;
        if (first && lpvev_blend_init(&vy, x[0], vx) != 0) return 4;
        first = 0;
        rcb = lpvev_blend_step(&vy, x[0], y[1], y[0], vx, 0.001);
        if (lpvev_weights(vx, eta)) return 3;
        rc = lpvev_smo_step(x, eta, delta, y, 0.001, ey, &kappa);
        if (rc == 0) {
            if (lpvev_smo_known_moment(x, eta, mz, 0.001)) return 5;
        } else {
            if (rc != LPVEV_ERR_NONFINITE) return 6;
            kappa = ey[0] = ey[1] = 0.0;
        }
        if (lpvev_blend_sideslip(vy, vx, &beta) != 0) return 7;
        printf("%d %.17g %.17g %.17g %.17g %.17g %d %.17g\n", rc == 0 ? 0 : -1, x[0], x[1], kappa, ey[0], ey[1],
               rcb, beta);
    }
    return 0;
}
"#;

/// The Rust driver of a blended design, the same rows as [`C_BLEND_DRIVER`].
const RUST_BLEND_DRIVER: &str = r#"
#[path = "smo2b.rs"]
mod smo;
use std::io::BufRead;
fn main() {
    let mut o = smo::observer(0.001).unwrap();
    let mut blend = None;
    for l in std::io::stdin().lock().lines() {
        let x: Vec<f64> = l.unwrap().split_whitespace().map(|t| t.parse().unwrap()).collect();
        let b = blend.get_or_insert_with(|| smo::blend(o.state()[0], x[0]).unwrap());
        let rcb = if b.step(o.state()[0], x[4], x[3], x[0], 0.001).is_ok() { 0 } else { -1 };
        let eta = smo::eta(x[0]).unwrap();
        let row = match smo::step(&mut o, &eta, x[2], &[x[3], x[4]]) {
            Ok(s) => {
                o.add_known_input(&eta, &smo::B2, &[x[1]]).unwrap();
                format!("0 {:?} {:?} {:?} {:?} {:?}", o.state()[0], o.state()[1], s.kappa, s.innovation[0], s.innovation[1])
            }
            Err(_) => format!("-1 {:?} {:?} 0 0 0", o.state()[0], o.state()[1]),
        };
        println!("{row} {rcb} {:?}", b.sideslip(x[0]).unwrap());
    }
}
"#;

#[test]
fn blended_two_output_sliding_mode_export_reproduces_the_runtime_blend() {
    let dir = scratch("ch2twoblend");
    let spec = two_output_spec(&dir, "ch2_sliding_mode_observer.toml", &["k_min", "k_max"]);
    let text = std::fs::read_to_string(&spec).unwrap().replacen(
        "lateral_acceleration\"]\n",
        "lateral_acceleration\"]\nkinematic_crossover = 2.0\nkinematic_scale = 1.07\n",
        1,
    );
    std::fs::write(&spec, text).unwrap();
    let d = design_and_export_path(&dir, &spec, "smo2b");
    assert_eq!(
        d["kinematic_blend"]["crossover_radps"], 2.0,
        "{}",
        d["kinematic_blend"]
    );
    let log = recorded(&dir, &dir.join("smo2b.json"));
    let want = reference(&d, &log, 1e-3);
    assert_eq!(want[0].len(), 8, "the blend's columns");
    // The blend moves away from its anchor (the kinematics act), and the
    // row with a non-finite a_y is refused by the blend and the observer.
    let apart = want.iter().map(|w| (w[7] - w[1]).abs()).fold(0.0, f64::max);
    assert!(apart > 1e-4, "blend and anchor apart by {apart}");
    assert_eq!(want.iter().filter(|w| w[6] != 0.0).count(), 1);
    let header = std::fs::read_to_string(dir.join("smo2b.h")).unwrap();
    assert!(
        header.contains("LPVEV_HAS_BLEND")
            && header.find("LPVEV_HAS_BLEND") < header.rfind("#endif"),
        "the blend inside the include guard"
    );
    let input = rows(&log.iter().map(|r| r.to_vec()).collect::<Vec<_>>());
    if let Some(out) = run_c(&dir, "smo2b", C_BLEND_DRIVER, &input) {
        agree(&out, &want, "C, blended");
    }
    if let Some(out) = run_rust(&dir, "smo2b", RUST_BLEND_DRIVER, &input) {
        agree(&out, &want, "Rust module, blended");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
