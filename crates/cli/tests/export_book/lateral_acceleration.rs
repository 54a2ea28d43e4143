//! The chapter-1 (`observer`) and chapter-3 (`finite_frequency_observer`)
//! observers of the yaw rate and the lateral acceleration
//! (`measurements = ["yaw_rate", "lateral_acceleration"]`): the exported
//! C step and the Rust module reproduce, step by step on a recorded drive
//! with both outputs, the `lpvev-rt` observer built here by hand from the
//! numbers of `design.json` (explicit Euler at 1 ms, on `y − D(η)u` from
//! `lpvev_rt::feedthrough`), with the weights checked against
//! `lpvev_lpv`'s `SchedulingMap::InverseSpeedTriangle`, and the chapter-1
//! design's kinematic blend (`kinematic_crossover`) the `lpvev-rt`
//! `KinematicBlend` stepped before the observer with its `β̂` (their
//! `--sample-period` step: `tests/export_period/two_outputs.rs`).

use lpvev_rt::feedthrough::remove_feedthrough;
use lpvev_rt::kinematic::KinematicBlend;
use lpvev_rt::observer::{Form, Observer, ObserverData};
use lpvev_rt::weights::ChordWeights;

use super::*;

/// The Euler step of the drive (the 1 ms rows of `lpvev simulate`).
const H: f64 = 1e-3;

pub(super) fn mat<const R: usize, const C: usize>(v: &Value, what: &str) -> [[f64; C]; R] {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            v[i][j]
                .as_f64()
                .unwrap_or_else(|| panic!("{what}[{i}][{j}]: {v}"))
        })
    })
}

/// The example `name` with `measurements = [yaw rate, lateral
/// acceleration]` added to its `[recipe]` (and, `drop`, lines removed).
pub(super) fn two_output_spec(dir: &Path, name: &str, drop: &[&str]) -> String {
    let text = std::fs::read_to_string(example(name)).unwrap();
    let mut out = String::new();
    let mut added = false;
    for line in text.lines() {
        if drop.iter().any(|d| line.starts_with(d)) {
            continue;
        }
        out.push_str(line);
        out.push('\n');
        if line.starts_with("kind = ") && !added {
            out.push_str("measurements = [\"yaw_rate\", \"lateral_acceleration\"]\n");
            added = true;
        }
    }
    assert!(added, "{name}: no `kind = ` line");
    let path = dir.join(name);
    std::fs::write(&path, out).unwrap();
    s(&path)
}

/// `lpvev simulate` of `examples/scenario_ch2.toml` with the design: per
/// 1 ms row `(vx, M_z, δ, r, a_y)`, the measured speed, steering, yaw rate
/// and lateral acceleration of the trace, with a known yaw moment
/// `M_z = 300 sin(2.3 t)` N·m (so the `M_z` column of `Bⱼ` is exercised)
/// and one row whose `a_y` is not a number.
pub(super) fn recorded(dir: &Path, design: &Path) -> Vec<[f64; 5]> {
    let run = dir.join("run");
    ok(&lpvev(&[
        "simulate",
        &example("scenario_ch2.toml"),
        "--design",
        &s(design),
        "-o",
        &s(&run),
        "--quiet",
    ]));
    let text = std::fs::read_to_string(run.join("trace.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| {
        head.iter()
            .position(|c| *c == n)
            .unwrap_or_else(|| panic!("no {n}"))
    };
    let (t, vx, dsw, r, ay) = (
        col("t_s"),
        col("vx_wheel_mps"),
        col("delta_sw_meas_rad"),
        col("r_meas_radps"),
        col("ay_meas_mps2"),
    );
    let ratio = lpvev_vehicle::presets::egv_ch2().steering_ratio;
    let mut rows: Vec<[f64; 5]> = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [
                v[vx],
                300.0 * (2.3 * v[t]).sin(),
                v[dsw] / ratio,
                v[r],
                v[ay],
            ]
        })
        .collect();
    assert!(rows.len() > 3000, "{} rows", rows.len());
    rows[1500][4] = f64::NAN;
    rows
}

/// Per row `[rc, β̂, r̂, ν_r, ν_ay]` (after the step; `ν` 0 on an error)
/// of the `lpvev-rt` observer built from the design file's JSON, with
/// `[rc_blend, β̂_blend]` of its kinematic blend when the design has one
/// (stepped first, with the observer's `β̂` before its step), and the
/// largest `‖D(η)u‖`.
fn reference(d: &Value, log: &[[f64; 5]]) -> (Vec<Vec<f64>>, f64) {
    let vs = &d["vertices"];
    let data = ObserverData::<f64, 2, 2, 2, 3> {
        a: std::array::from_fn(|j| mat(&vs[j]["a"], "a")),
        b: std::array::from_fn(|j| mat(&vs[j]["b"], "b")),
        c: std::array::from_fn(|j| mat(&vs[j]["c"], "c")),
        l: std::array::from_fn(|j| mat(&d["gains"][j], "gains")),
        form: Form::Euler { h: H },
    };
    let dm: [[[f64; 2]; 2]; 3] = std::array::from_fn(|j| mat(&vs[j]["d"], "d"));
    let (lo, hi) = (
        d["scheduling"]["v_min_mps"].as_f64().unwrap(),
        d["scheduling"]["v_max_mps"].as_f64().unwrap(),
    );
    let weights = ChordWeights::new(lo, hi).unwrap();
    let map = SchedulingMap::InverseSpeedTriangle {
        v_min: lo,
        v_max: hi,
    };
    let mut obs = Observer::new(data, [0.0; 2]).unwrap();
    let mut blend = d.get("kinematic_blend").map(|b| {
        let k = b["crossover_radps"].as_f64().unwrap();
        let s = b
            .get("accelerometer_scale")
            .map_or(1.0, |s| s.as_f64().unwrap());
        KinematicBlend::new(k, b["v_min_mps"].as_f64().unwrap(), 0.0, log[0][0])
            .and_then(|b| b.with_scale(s))
            .unwrap()
    });
    let mut feed: f64 = 0.0;
    let out = log
        .iter()
        .map(|r| {
            let eta = weights.weights(r[0]).unwrap();
            let want = map.weights(&[r[0].clamp(lo, hi)]).unwrap();
            for (j, (a, b)) in eta.iter().zip(&want).enumerate() {
                assert!((a - b).abs() < 1e-12, "vx {}: weight {j} {a} vs {b}", r[0]);
            }
            let u = [r[1], r[2]];
            let y = [r[3], r[4]];
            let blended = blend.as_mut().map(|b| {
                let rc = b.step(obs.state()[0], r[4], r[3], r[0], H);
                [f64::from(-i8::from(rc.is_err())), b.sideslip(r[0]).unwrap()]
            });
            let step = remove_feedthrough(&dm, &eta, &u, &y).and_then(|ym| {
                feed = feed.max((y[0] - ym[0]).hypot(y[1] - ym[1]));
                obs.step(&eta, &u, &ym)
            });
            let x = *obs.state();
            let mut row = match step {
                Ok(nu) => vec![0.0, x[0], x[1], nu[0], nu[1]],
                Err(_) => vec![-1.0, x[0], x[1], 0.0, 0.0],
            };
            row.extend(blended.into_iter().flatten());
            row
        })
        .collect();
    (out, feed)
}

const C_DRIVER: &str = r#"
#include <stdio.h>
#include "design.h"
/* stdin: "vx mz delta r ay" per 1 ms row; stdout: "rc xhat0 xhat1 nu0 nu1" after the step,
   and with the kinematic blend (stepped first) "rc_blend beta_blend". */
int main(void) {
    double xhat[LPVEV_NX] = {0.0, 0.0};
    double vx, mz, delta, r, ay, eta[LPVEV_NV];
#ifdef LPVEV_HAS_BLEND
    double vy = 0.0;
    int first = 1;
#endif
    while (scanf("%lf %lf %lf %lf %lf", &vx, &mz, &delta, &r, &ay) == 5) {
        double u[LPVEV_NU] = {mz, delta}, y[LPVEV_NY] = {r, ay}, nu[LPVEV_NY] = {0.0, 0.0};
        int rc;
#ifdef LPVEV_HAS_BLEND
        int rcb;
        double beta = 0.0;
        if (first && lpvev_blend_init(&vy, xhat[0], vx) != 0) return 4;
        first = 0;
        rcb = lpvev_blend_step(&vy, xhat[0], ay, r, vx, 0.001);
#endif
        if (lpvev_weights(vx, eta) != 0) return 3;
        rc = lpvev_observer_step(xhat, eta, u, y, 0.001, nu);
        if (rc != 0) nu[0] = nu[1] = 0.0;
        printf("%d %.17g %.17g %.17g %.17g", rc, xhat[0], xhat[1], nu[0], nu[1]);
#ifdef LPVEV_HAS_BLEND
        if (lpvev_blend_sideslip(vy, vx, &beta) != 0) return 5;
        printf(" %d %.17g", rcb, beta);
#endif
        printf("\n");
    }
    return 0;
}
"#;

const RUST_DRIVER: &str = r#"
#![allow(dead_code)]
#[path = "design.rs"]
mod design;
use std::io::BufRead;
fn main() {
    let mut obs = design::observer(0.001).unwrap();
    for line in std::io::stdin().lock().lines() {
        let v: Vec<f64> = line.unwrap().split(' ').map(|x| x.parse().unwrap()).collect();
        let eta = design::eta(v[0]).unwrap();
        let u = [v[1], v[2]];
        let step = design::measurement(&eta, &u, &[v[3], v[4]]).and_then(|y| obs.step(&eta, &u, &y));
        let x = *obs.state();
        match step {
            Ok(nu) => println!("0 {:?} {:?} {:?} {:?}", x[0], x[1], nu[0], nu[1]),
            Err(_) => println!("-1 {:?} {:?} 0.0 0.0", x[0], x[1]),
        }
    }
}
"#;

const RUST_BLEND_DRIVER: &str = r#"
#![allow(dead_code)]
#[path = "design.rs"]
mod design;
use std::io::BufRead;
fn main() {
    let mut obs = design::observer(0.001).unwrap();
    let mut blend = None;
    for line in std::io::stdin().lock().lines() {
        let v: Vec<f64> = line.unwrap().split(' ').map(|x| x.parse().unwrap()).collect();
        let b = blend.get_or_insert_with(|| design::blend(obs.state()[0], v[0]).unwrap());
        let rcb = if b.step(obs.state()[0], v[4], v[3], v[0], 0.001).is_ok() { 0 } else { -1 };
        let eta = design::eta(v[0]).unwrap();
        let u = [v[1], v[2]];
        let step = design::measurement(&eta, &u, &[v[3], v[4]]).and_then(|y| obs.step(&eta, &u, &y));
        let x = *obs.state();
        let beta = b.sideslip(v[0]).unwrap();
        match step {
            Ok(nu) => println!("0 {:?} {:?} {:?} {:?} {rcb} {beta:?}", x[0], x[1], nu[0], nu[1]),
            Err(_) => println!("-1 {:?} {:?} 0.0 0.0 {rcb} {beta:?}", x[0], x[1]),
        }
    }
}
"#;

/// `got` within 1e-9 relative of `want` (absolute below 1e-3), the
/// statuses (columns 0 and 5) equal and the blend's sideslip (column 6)
/// within 1e-12 relative.
fn agree(got: &[Vec<f64>], want: &[Vec<f64>], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: rows");
    let (mut worst, mut worst_blend): (f64, f64) = (0.0, 0.0);
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert_eq!(g.len(), w.len(), "{what} row {k}: columns {g:?} vs {w:?}");
        assert_eq!(g[0], w[0], "{what} row {k}: status {g:?} vs {w:?}");
        for i in 1..w.len() {
            let e = (g[i] - w[i]).abs() / w[i].abs().max(1e-3);
            match i {
                5 => assert_eq!(g[5], w[5], "{what} row {k}: blend status {g:?} vs {w:?}"),
                6 => {
                    assert!(e <= 1e-12, "{what} row {k}: blend {g:?} vs lpvev-rt {w:?}");
                    worst_blend = worst_blend.max(e);
                }
                _ => {
                    assert!(
                        e <= 1e-9,
                        "{what} row {k} column {i}: {g:?} vs lpvev-rt {w:?}"
                    );
                    worst = worst.max(e);
                }
            }
        }
    }
    eprintln!(
        "{what}: {} steps, largest relative difference to lpvev-rt {worst:e} (blend {worst_blend:e})",
        got.len()
    );
}

#[test]
fn two_output_observers_export_the_runtime_step_with_the_feedthrough() {
    // The chapter-1 design with the kinematic blend, the chapter-3 one without.
    for (example_name, blended) in [
        ("ch1_observer.toml", true),
        ("ch3_finite_frequency_observer.toml", false),
    ] {
        let dir = scratch("export_ay");
        let spec = two_output_spec(&dir, example_name, &[]);
        if blended {
            let text = std::fs::read_to_string(&spec).unwrap().replacen(
                "lateral_acceleration\"]\n",
                "lateral_acceleration\"]\nkinematic_crossover = 2.0\nkinematic_scale = 1.07\n",
                1,
            );
            std::fs::write(&spec, text).unwrap();
        }
        let d = design_and_export_path(&dir, &spec, "design");
        assert_eq!(d.get("kinematic_blend").is_some(), blended);
        assert_eq!(
            d["outputs"],
            serde_json::json!(["r_meas_radps", "ay_meas_mps2"])
        );
        let header = std::fs::read_to_string(dir.join("design.h")).unwrap();
        assert!(
            header.contains("#define LPVEV_NY 2")
                && header.contains("LPVEV_D[LPVEV_NV][LPVEV_NY][LPVEV_NU]"),
            "{header}"
        );
        // The header offers the period form (tests/export_period/two_outputs.rs).
        assert!(header.contains("Export with --sample-period"), "{header}");
        let log = recorded(&dir, &dir.join("design.json"));
        let (want, feed) = reference(&d, &log);
        // The drive exercises the observer and the feedthrough, and the
        // row with a non-finite a_y is refused with x̂ kept.
        let peak = |i: usize| want.iter().map(|r| r[i].abs()).fold(0.0, f64::max);
        assert!(
            peak(1) > 1e-3 && peak(2) > 0.05,
            "β̂ {} r̂ {}",
            peak(1),
            peak(2)
        );
        assert!(
            peak(1).is_finite() && peak(1) < 1.0,
            "the 1 ms Euler step is stable"
        );
        assert!(feed > 0.1, "largest |D(η)u| {feed} m/s²");
        assert_eq!(want[1500][0], -1.0);
        assert_eq!(want[1500][1..3], want[1499][1..3]);
        assert_eq!(header.contains("lpvev_blend_step"), blended);
        if blended {
            // The blend moves away from the observer's own β̂ on this drive,
            // and refuses the row without a_y too.
            let apart = want.iter().map(|r| (r[6] - r[1]).abs()).fold(0.0, f64::max);
            assert!(apart > 1e-3, "blend vs observer {apart}");
            // (its v_y kept: β̂ · max(vx, v_min) of the two rows).
            let v_min = d["kinematic_blend"]["v_min_mps"].as_f64().unwrap();
            let vy = |i: usize| want[i][6] * log[i][0].max(v_min);
            assert_eq!(want[1500][5], -1.0);
            assert!(
                (vy(1500) - vy(1499)).abs() <= 1e-15 * vy(1499).abs(),
                "{} vs {}",
                vy(1500),
                vy(1499)
            );
        }
        let input = rows(&log.iter().map(|r| r.to_vec()).collect::<Vec<_>>());
        if let Some(c) = run_c(&dir, "design", C_DRIVER, &input) {
            agree(&c, &want, &format!("{example_name}: C header"));
        }
        let driver = if blended {
            RUST_BLEND_DRIVER
        } else {
            RUST_DRIVER
        };
        if let Some(r) = run_rust(&dir, "design", driver, &input) {
            agree(&r, &want, &format!("{example_name}: Rust module"));
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
