//! `lpvev export` of the chapter-6 (`delayed_feedback`) and chapter-7
//! (`input_constrained`) example designs:
//!
//! * the C headers build with `cc -std=c99 -Wall -Werror` and a small C
//!   driver's steps match an independent computation here: for chapter 6
//!   `δ_f = sat(K x)` with the gain read from `design.json` and the
//!   steering limit of the `car_ch6` preset; for chapter 7
//!   `M_z = fade(vx) · sat(Σᵢ ηᵢ Kᵢ ξ)` with the vertex gains and `u_max`
//!   of `design.json`, the weights of `lpvev_lpv`'s
//!   `SchedulingMap::InverseSpeedRectangle` (a second implementation of
//!   the bilinear weights) at the clipped speed, and the yaw reference of
//!   `ch7::model::DesignData`; both also against the `lpvev-rt`
//!   `Feedback` step the simulations run; to 1e-12, on inputs that
//!   include saturated steps and clipped speeds (skipped only without `cc`);
//! * the Rust modules build with `rustc` against `lpvev-rt` (warnings
//!   denied) and a program using them gives the same steps (skipped only
//!   without `rustc` or the `lpvev-rt` library);
//! * chapter 2 (`sliding_mode_observer`, dead zone and boundary layer):
//!   the C step `lpvev_smo_step` and the Rust module's `observer` run
//!   4000 steps of a recorded drive (speed sweeping through and beyond the
//!   range, sinusoidal steering, noisy yaw rate with spikes) and every
//!   `x̂`, `κ`, `e_y` matches the `lpvev-rt` sliding-mode observer built
//!   here by hand from the numbers of `design.json`, with its weights
//!   checked against `lpvev_lpv`'s `SchedulingMap::InverseSpeedRectangle`,
//!   to 1e-12 relative; the run has injecting (`κ > 0`) and quiet
//!   (`κ = 0`) steps (dead zone), residuals on both sides of `ε_y`
//!   (boundary layer), and the C error codes leave `x̂` unchanged as the
//!   runtime does; a corrupted design file is refused naming the field,
//!   and nothing is written.

use std::path::Path;
use std::process::{Command, Stdio};

use lpvev_apps::ch7::model::DesignData;
use lpvev_lpv::SchedulingMap;
use lpvev_rt::controller::Feedback;
use lpvev_rt::sliding_mode::{RectangleWeights, SlidingModeData, SlidingModeObserver, Switching};
use lpvev_rt::RtError;
use serde_json::Value;

mod common;
use common::{example, find_rt, find_tool, lpvev, ok, s, scratch};

/// Designs the example `spec` and exports it; the design file's JSON.
fn design_and_export(dir: &Path, spec: &str, name: &str) -> Value {
    design_and_export_path(dir, &example(spec), name)
}

/// Designs the spec file `spec` and exports it; the design file's JSON.
fn design_and_export_path(dir: &Path, spec: &str, name: &str) -> Value {
    let design = dir.join(format!("{name}.json"));
    ok(&lpvev(&["design", spec, "-o", &s(&design), "--quiet"]));
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&dir.join(format!("{name}.h"))),
        "--rust",
        &s(&dir.join(format!("{name}.rs"))),
        "--quiet",
    ]));
    serde_json::from_str(&std::fs::read_to_string(&design).unwrap()).unwrap()
}

/// Builds `main_c` (which includes the header) and feeds it `input`; the
/// output lines split into numbers.  `None` without a C compiler.
fn run_c(dir: &Path, name: &str, main_c: &str, input: &str) -> Option<Vec<Vec<f64>>> {
    let Some(cc) = find_tool("cc") else {
        eprintln!("no C compiler: skipping the C build");
        return None;
    };
    let driver = dir.join(format!("{name}_main.c"));
    std::fs::write(&driver, main_c).unwrap();
    let exe = dir.join(format!("{name}_c"));
    let o = Command::new(cc)
        .args(["-std=c99", "-Wall", "-Werror", "-ffp-contract=off", "-o"])
        .arg(&exe)
        .arg(&driver)
        .arg("-lm")
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "cc: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    Some(run_exe(&exe, input))
}

fn run_exe(exe: &Path, input: &str) -> Vec<Vec<f64>> {
    let mut child = Command::new(exe)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    // Fed from a thread: a long input would otherwise block against the
    // unread output.
    let mut stdin = child.stdin.take().unwrap();
    let bytes = input.as_bytes().to_vec();
    let feeder = std::thread::spawn(move || {
        use std::io::Write;
        stdin.write_all(&bytes).unwrap();
    });
    let out = child.wait_with_output().unwrap();
    feeder.join().unwrap();
    assert!(out.status.success(), "{} failed", exe.display());
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// Builds the exported module `name.rs` as a library (warnings denied) and
/// a program `main_rs` using it; runs the program on `input`.  `None`
/// without `rustc` or the `lpvev-rt` library.
fn run_rust(dir: &Path, name: &str, main_rs: &str, input: &str) -> Option<Vec<Vec<f64>>> {
    let (Some(rc), Some(rt)) = (find_tool("rustc"), find_rt()) else {
        eprintln!("no rustc or no lpvev-rt library: skipping the Rust build");
        return None;
    };
    let rustc = |args: &[&str]| {
        Command::new(&rc)
            .args(["--edition", "2021"])
            .arg("--extern")
            .arg(format!("lpvev_rt={}", rt.0.display()))
            .arg("-L")
            .arg(format!("dependency={}", rt.1.display()))
            .args(args)
            .output()
            .expect("rustc runs")
    };
    let module = dir.join(format!("{name}.rs"));
    ok(&rustc(&[
        "--crate-type",
        "lib",
        "-D",
        "warnings",
        "--out-dir",
        &s(dir),
        &s(&module),
    ]));
    let main = dir.join(format!("{name}_main.rs"));
    std::fs::write(&main, main_rs).unwrap();
    let exe = dir.join(format!("{name}_rs"));
    ok(&rustc(&["-O", "-o", &s(&exe), &s(&main)]));
    Some(run_exe(&exe, input))
}

fn close(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() <= 1e-12 * want.abs().max(1.0),
        "{what}: export {got:?} vs independent {want:?}"
    );
}

fn rows(v: &[Vec<f64>]) -> String {
    v.iter()
        .map(|r| {
            r.iter()
                .map(|x| format!("{x:?}"))
                .collect::<Vec<_>>()
                .join(" ")
                + "\n"
        })
        .collect()
}

#[test]
fn chapter_6_export_reproduces_the_saturated_state_feedback() {
    let dir = scratch("ch6");
    let d = design_and_export(&dir, "ch6_delayed_feedback.toml", "ch6");
    let k: Vec<f64> = d["gains"][0][0]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(k.len(), 4);
    let dmax = lpvev_vehicle::presets::car_ch6().steering.delta_max;
    let header = std::fs::read_to_string(dir.join("ch6.h")).unwrap();
    assert!(
        header.contains(&format!("LPVEV_DELTA_MAX = {dmax:?};")),
        "{header}"
    );
    assert!(header.contains("LPVEV_TAU_MAX = 0.04;"), "{header}");
    // Recorded states [e, e_ψ, β, r]: small, mixed-sign, and two far off
    // the path whose K x exceeds ±δ_max.
    let states: Vec<Vec<f64>> = vec![
        vec![0.0, 0.0, 0.0, 0.0],
        vec![0.12, -0.015, 0.004, 0.03],
        vec![-0.4, 0.02, -0.01, -0.05],
        vec![1.3, 0.11, 0.02, 0.2],
        vec![12.0, 0.3, 0.05, 0.4],
        vec![-9.5, -0.25, -0.04, -0.35],
    ];
    let rt = Feedback::new([[[k[0], k[1], k[2], k[3]]]], [-dmax], [dmax]).unwrap();
    let mut want = Vec::new();
    for x in &states {
        let v: f64 = k.iter().zip(x).map(|(a, b)| a * b).sum();
        let u = v.clamp(-dmax, dmax);
        let c = rt.step(&[1.0], &[x[0], x[1], x[2], x[3]]).unwrap();
        close(c.u[0], u, "lpvev-rt step");
        assert_eq!(c.saturated, v.abs() > dmax);
        want.push((u, v.abs() > dmax));
    }
    assert!(want.iter().filter(|w| w.1).count() >= 2, "saturated inputs");
    assert!(want.iter().filter(|w| !w.1).count() >= 3, "linear inputs");
    let input = rows(&states);
    let check = |out: Vec<Vec<f64>>, what: &str| {
        assert_eq!(out.len(), states.len(), "{what}");
        for (i, (line, w)) in out.iter().zip(&want).enumerate() {
            close(line[0], w.0, &format!("{what} state {i}"));
            assert_eq!(line[1] != 0.0, w.1, "{what} state {i}: saturated flag");
        }
    };
    // Every function is `static inline`: a file that includes the header
    // and uses none of them builds with -Wall -Werror.
    if let Some(out) = run_c(
        &dir,
        "ch6_unused",
        "#include \"ch6.h\"\nint main(void) { return 0; }\n",
        "",
    ) {
        assert!(out.is_empty());
    }
    if let Some(out) = run_c(
        &dir,
        "ch6",
        "#include <stdio.h>\n#include \"ch6.h\"\n\
         int main(void) {\n  double x[LPVEV_NX], delta;\n  int sat;\n\
         while (scanf(\"%lf %lf %lf %lf\", &x[0], &x[1], &x[2], &x[3]) == 4) {\n\
         if (lpvev_feedback_step(x, &delta, &sat)) return 3;\n\
         printf(\"%.17g %d\\n\", delta, sat);\n  }\n\
         x[0] = NAN;\n  if (lpvev_feedback_step(x, &delta, &sat) != -1) return 4;\n  return 0;\n}\n",
        &input,
    ) {
        check(out, "C");
    }
    if let Some(out) = run_rust(
        &dir,
        "ch6",
        "#[path = \"ch6.rs\"]\nmod ch6;\nuse std::io::BufRead;\n\
         fn main() {\n    let f = ch6::feedback().unwrap();\n\
         for l in std::io::stdin().lock().lines() {\n        \
         let x: Vec<f64> = l.unwrap().split_whitespace().map(|t| t.parse().unwrap()).collect();\n        \
         let c = f.step(&[1.0], &[x[0], x[1], x[2], x[3]]).unwrap();\n        \
         println!(\"{:?} {}\", c.u[0], u8::from(c.saturated));\n    }\n    \
         assert!(ch6::TAU_MAX > 0.0 && ch6::SAMPLE_PERIOD > 0.0 && ch6::DESIGN_SPEED >= ch6::V_MIN);\n}\n",
        &input,
    ) {
        check(out, "Rust module");
    }
}

#[test]
fn chapter_7_export_reproduces_the_scheduled_saturated_yaw_moment() {
    let dir = scratch("ch7");
    let d = design_and_export(&dir, "ch7_input_constrained.toml", "ch7");
    let gains: Vec<[f64; 2]> = d["gains"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| [g[0][0].as_f64().unwrap(), g[0][1].as_f64().unwrap()])
        .collect();
    assert_eq!(gains.len(), 4);
    let u_max = d["details"]["u_max"].as_f64().unwrap();
    let (lo, hi) = (
        d["scheduling"]["v_min_mps"].as_f64().unwrap(),
        d["scheduling"]["v_max_mps"].as_f64().unwrap(),
    );
    assert!(d["scheduling"]["map"]
        .as_str()
        .unwrap()
        .starts_with("InverseSpeedRectangle"));
    let map = SchedulingMap::InverseSpeedRectangle {
        v_min: lo,
        v_max: hi,
    };
    let model = DesignData::default();
    // Recorded inputs (vx, β, r − r_r, δ, μ): below the fade, in the fade,
    // below / inside / above the scheduling range, and saturated moments.
    let inputs: Vec<Vec<f64>> = vec![
        vec![0.5, 0.01, 0.02, 0.05, 1.0],
        vec![2.0, -0.02, 0.05, 0.1, 0.8],
        vec![4.0, 0.005, -0.03, -0.04, 1.0],
        vec![9.3, 0.012, -0.08, 0.03, 0.3],
        vec![17.0, -0.004, 0.11, -0.02, 1.0],
        vec![27.5, 0.02, 0.06, 0.01, 0.5],
        vec![38.0, -0.01, -0.02, 0.005, 1.0],
        vec![20.0, 0.3, -0.9, 0.08, 1.0],
        vec![12.0, -0.25, 0.8, -0.1, 0.6],
        // Saturated inside the fade: fade · sat(v) = 0.75 u_max, not sat(fade · v).
        vec![2.5, 0.3, -0.9, 0.05, 1.0],
    ];
    let k: [[[f64; 2]; 1]; 4] = std::array::from_fn(|i| [gains[i]]);
    let rt = Feedback::new(k, [-u_max], [u_max]).unwrap();
    let mut want = Vec::new();
    for x in &inputs {
        let (vx, xi, delta, mu) = (x[0], [x[1], x[2]], x[3], x[4]);
        let eta = map.weights(&[vx.clamp(lo, hi)]).unwrap();
        let v: f64 = (0..4)
            .map(|i| eta[i] * (gains[i][0] * xi[0] + gains[i][1] * xi[1]))
            .sum();
        let fade = ((vx - 1.0) / 2.0).clamp(0.0, 1.0);
        let u = v.clamp(-u_max, u_max);
        let c = rt.step(&[eta[0], eta[1], eta[2], eta[3]], &xi).unwrap();
        close(c.u[0], u, "lpvev-rt step");
        want.push((
            fade * u,
            v.abs() > u_max,
            model.yaw_reference(vx, delta, Some(mu)),
        ));
    }
    assert!(want.iter().filter(|w| w.1).count() >= 3, "saturated inputs");
    assert!(want.iter().filter(|w| !w.1).count() >= 5, "linear inputs");
    let input = rows(&inputs);
    let check = |out: Vec<Vec<f64>>, what: &str| {
        assert_eq!(out.len(), inputs.len(), "{what}");
        for (i, (line, w)) in out.iter().zip(&want).enumerate() {
            close(line[0], w.0, &format!("{what} input {i}: M_z"));
            assert_eq!(line[1] != 0.0, w.1, "{what} input {i}: saturated flag");
            close(line[2], w.2, &format!("{what} input {i}: r_r"));
        }
    };
    // Every function is `static inline`: a file that includes the header
    // and uses none of them builds with -Wall -Werror.
    if let Some(out) = run_c(
        &dir,
        "ch7_unused",
        "#include \"ch7.h\"\nint main(void) { return 0; }\n",
        "",
    ) {
        assert!(out.is_empty());
    }
    if let Some(out) = run_c(
        &dir,
        "ch7",
        "#include <stdio.h>\n#include \"ch7.h\"\n\
         int main(void) {\n  double vx, xi[LPVEV_NX], delta, mu, mz;\n  int sat;\n\
         while (scanf(\"%lf %lf %lf %lf %lf\", &vx, &xi[0], &xi[1], &delta, &mu) == 5) {\n\
         if (lpvev_yaw_moment(vx, xi, &mz, &sat)) return 3;\n\
         printf(\"%.17g %d %.17g\\n\", mz, sat, lpvev_yaw_reference(vx, delta, mu));\n  }\n\
         if (lpvev_yaw_moment(NAN, xi, &mz, &sat) != -1) return 4;\n  return 0;\n}\n",
        &input,
    ) {
        check(out, "C");
    }
    if let Some(out) = run_rust(
        &dir,
        "ch7",
        "#[path = \"ch7.rs\"]\nmod ch7;\nuse std::io::BufRead;\n\
         fn main() {\n    let f = ch7::feedback().unwrap();\n\
         for l in std::io::stdin().lock().lines() {\n        \
         let x: Vec<f64> = l.unwrap().split_whitespace().map(|t| t.parse().unwrap()).collect();\n        \
         let c = f.step(&ch7::eta(x[0]).unwrap(), &[x[1], x[2]]).unwrap();\n        \
         println!(\"{:?} {} {:?}\", ch7::fade(x[0]) * c.u[0], u8::from(c.saturated), ch7::yaw_reference(x[0], x[3], x[4]));\n    }\n    \
         assert!(ch7::GAMMA > 0.0 && ch7::GAMMA1 > 0.0 && ch7::U_MAX > 0.0);\n}\n",
        &input,
    ) {
        check(out, "Rust module");
    }
}

fn number(v: &Value, what: &str) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{what}: {v}"))
}

fn mat<const R: usize, const C: usize>(v: &Value, what: &str) -> [[f64; C]; R] {
    std::array::from_fn(|i| std::array::from_fn(|j| number(&v[i][j], what)))
}

/// The observer of a `sliding_mode_observer` design file, built by hand
/// from its JSON (not through the CLI's reader), with the speed range.
fn smo_from_json(d: &Value, h: f64) -> (SlidingModeData<f64, 2, 1, 1, 4>, f64, f64) {
    let x = &d["details"];
    let eps_y = number(&x["eps_y_radps"], "eps_y_radps");
    let switching = match x["switching"].as_str() {
        Some("dead_zone") => Switching::DeadZone { eps_y },
        Some("boundary_layer") => Switching::BoundaryLayer { eps_y },
        other => panic!("switching {other:?}"),
    };
    let data = SlidingModeData {
        a: std::array::from_fn(|j| mat(&x["vertices"][j]["a"], "a")),
        b1: std::array::from_fn(|j| mat(&x["vertices"][j]["b1"], "b1")),
        f: std::array::from_fn(|j| mat(&x["f"][j], "f")),
        l_hat: std::array::from_fn(|j| mat(&d["gains"][j], "gains")),
        c: mat(&x["c"], "c"),
        p: mat(&x["p"], "p"),
        c1: std::array::from_fn(|j| number(&x["c1"][j], "c1")),
        c2: std::array::from_fn(|j| number(&x["c2"][j], "c2")),
        h,
        switching,
    };
    (
        data,
        number(&d["scheduling"]["v_min_mps"], "v_min"),
        number(&d["scheduling"]["v_max_mps"], "v_max"),
    )
}

/// A deterministic recorded drive `(vx, δ, y, M_z)`: the speed sweeps
/// through and beyond the design range [1, 10] m/s (down to −1 m/s, up to
/// 12 m/s), sinusoidal steering, a yaw rate with pseudo-random noise and
/// spikes, so that the residual is on both sides of `ε_y`, and a known yaw
/// moment that is zero half of the time.
fn smo_recording(n: usize, h: f64) -> Vec<Vec<f64>> {
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut noise = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    (0..n)
        .map(|k| {
            let t = k as f64 * h;
            let vx = 5.5 + 6.5 * (1.6 * t).sin();
            let delta = 0.05 * (2.0 * t).sin();
            let spike = if k % 500 < 5 { 0.05 } else { 0.0 };
            let y = 0.2 * (2.0 * t - 0.3).sin() + 0.01 * noise() + spike;
            let mz = (900.0 * (3.0 * t).sin()).max(0.0);
            vec![vx, delta, y, mz]
        })
        .collect()
}

/// Relative difference (exact match required against a zero).
fn rel(got: f64, want: f64) -> f64 {
    if want == 0.0 {
        if got == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    } else {
        (got - want).abs() / want.abs()
    }
}

/// Designs the chapter-2 spec `spec`, exports it and runs the C step and
/// the Rust module on the recording against `lpvev-rt` built from the
/// design file's numbers; returns the recording and the reference
/// `[β̂, r̂, κ, e_y]` per step.
fn smo_export_matches_the_runtime(
    dir: &Path,
    spec: &str,
    name: &str,
) -> (Vec<Vec<f64>>, Vec<[f64; 4]>) {
    let h = 1e-3;
    let d = design_and_export_path(dir, spec, name);
    assert_eq!(d["recipe"], "sliding_mode_observer");
    let (data, lo, hi) = smo_from_json(&d, h);
    assert_eq!(data.c, [[0.0, 1.0]], "the measurement is the yaw rate");
    let map = SchedulingMap::InverseSpeedRectangle {
        v_min: lo,
        v_max: hi,
    };
    let weights = RectangleWeights::new(lo, hi).unwrap();
    let mut obs = SlidingModeObserver::new(data, [0.0; 2]).unwrap();
    let b2: [[[f64; 1]; 2]; 4] =
        std::array::from_fn(|j| mat(&d["details"]["vertices"][j]["b2"], "b2"));
    let rec = smo_recording(4000, h);
    let mut want = Vec::new();
    let (mut below, mut above) = (0usize, 0usize);
    for x in &rec {
        let eta = weights.weights(x[0]).unwrap();
        // A second implementation of the rectangle weights (lpvev-lpv).
        let eta2 = map.weights(&[x[0].clamp(lo, hi)]).unwrap();
        for i in 0..4 {
            assert!(
                (eta[i] - eta2[i]).abs() <= 1e-14,
                "vx {}: {eta:?} vs {eta2:?}",
                x[0]
            );
        }
        let s = obs.step(&eta, &[x[1]], &[x[2]]).unwrap();
        obs.add_known_input(&eta, &b2, &[x[3]]).unwrap();
        let st = obs.state();
        want.push([st[0], st[1], s.kappa, s.innovation[0]]);
        assert!(st.iter().all(|v| v.is_finite() && v.abs() < 10.0));
        let eps_y = match data.switching {
            Switching::DeadZone { eps_y } | Switching::BoundaryLayer { eps_y } => eps_y,
            Switching::Off => unreachable!(),
        };
        if s.innovation[0].abs() > eps_y {
            above += 1;
        } else {
            below += 1;
        }
    }
    assert!(
        above > 0 && below > 0,
        "residual above ε_y {above}, below {below}"
    );
    // The runtime's error paths, which the C driver checks for its own.
    {
        let eta = weights.weights(5.0).unwrap();
        let mut o = obs;
        let keep = *o.state();
        assert_eq!(o.step(&eta, &[0.0], &[f64::NAN]), Err(RtError::NonFinite));
        assert_eq!(o.step(&[0.0; 4], &[0.0], &[0.1]), Err(RtError::Singular));
        assert_eq!(*o.state(), keep);
        o.set_state([1e200, 0.0]).unwrap();
        assert_eq!(o.step(&eta, &[0.0], &[1.0]), Err(RtError::Overflow));
        assert_eq!(*o.state(), [1e200, 0.0]);
    }
    let input = rows(&rec);
    let check = |out: Vec<Vec<f64>>, what: &str| {
        assert_eq!(out.len(), want.len(), "{what}");
        let mut worst = 0.0_f64;
        for (k, (line, w)) in out.iter().zip(&want).enumerate() {
            for i in 0..4 {
                let r = rel(line[i], w[i]);
                assert!(
                    r <= 1e-12,
                    "{what} step {k} entry {i}: export {:?} vs lpvev-rt {:?}",
                    line[i],
                    w[i]
                );
                worst = worst.max(r);
            }
        }
        eprintln!(
            "{name} {what}: {} steps, worst relative difference {worst:e}",
            out.len()
        );
    };
    let header = std::fs::read_to_string(dir.join(format!("{name}.h"))).unwrap();
    assert!(
        header.contains(&format!(
            "LPVEV_EPS_Y = {:?};",
            number(&d["details"]["eps_y_radps"], "eps_y")
        )),
        "{header}"
    );
    if let Some(out) = run_c(
        dir,
        &format!("{name}_unused"),
        &format!("#include \"{name}.h\"\nint main(void) {{ return 0; }}\n"),
        "",
    ) {
        assert!(out.is_empty());
    }
    let driver = format!(
        "#include <stdio.h>\n#include \"{name}.h\"\n\
         int main(void) {{\n  double x[LPVEV_NX] = {{0.0, 0.0}}, vx, delta, y, mz, eta[LPVEV_NV], ey, kappa, keep[2];\n  \
         const double h = {h:?};\n  const double zero[LPVEV_NV] = {{0.0, 0.0, 0.0, 0.0}};\n  \
         while (scanf(\"%lf %lf %lf %lf\", &vx, &delta, &y, &mz) == 4) {{\n    \
         if (lpvev_weights(vx, eta)) return 3;\n    \
         if (lpvev_smo_step(x, eta, delta, y, h, &ey, &kappa)) return 4;\n    \
         if (lpvev_smo_known_moment(x, eta, mz, h)) return 13;\n    \
         printf(\"%.17g %.17g %.17g %.17g\\n\", x[0], x[1], kappa, ey);\n  }}\n  \
         keep[0] = x[0];\n  keep[1] = x[1];\n  \
         if (lpvev_weights(5.0, eta)) return 5;\n  \
         if (lpvev_smo_step(x, eta, 0.0, NAN, h, &ey, &kappa) != LPVEV_ERR_NONFINITE) return 6;\n  \
         if (lpvev_smo_update(x, NAN, 0.0, 0.1, h, &ey, &kappa) != LPVEV_ERR_NONFINITE) return 7;\n  \
         if (lpvev_smo_step(x, eta, 0.0, 0.1, -h, &ey, &kappa) != LPVEV_ERR_NONFINITE) return 8;\n  \
         if (lpvev_smo_step(x, zero, 0.0, 0.1, h, &ey, &kappa) != LPVEV_ERR_SINGULAR) return 9;\n  \
         if (lpvev_smo_known_moment(x, eta, NAN, h) != LPVEV_ERR_NONFINITE) return 14;\n  \
         if (x[0] != keep[0] || x[1] != keep[1]) return 10;\n  \
         x[0] = 1e200;\n  x[1] = 0.0;\n  \
         if (lpvev_smo_step(x, eta, 0.0, 1.0, h, &ey, &kappa) != LPVEV_ERR_OVERFLOW) return 11;\n  \
         if (x[0] != 1e200 || x[1] != 0.0) return 12;\n  return 0;\n}}\n"
    );
    if let Some(out) = run_c(dir, name, &driver, &input) {
        check(out, "C");
    }
    let main_rs = format!(
        "#[path = \"{name}.rs\"]\nmod smo;\nuse std::io::BufRead;\n\
         fn main() {{\n    let mut o = smo::observer({h:?}).unwrap();\n\
         for l in std::io::stdin().lock().lines() {{\n        \
         let x: Vec<f64> = l.unwrap().split_whitespace().map(|t| t.parse().unwrap()).collect();\n        \
         let eta = smo::eta(x[0]).unwrap();\n        \
         let s = o.step(&eta, &[x[1]], &[x[2]]).unwrap();\n        \
         o.add_known_input(&eta, &smo::B2, &[x[3]]).unwrap();\n        \
         println!(\"{{:?}} {{:?}} {{:?}} {{:?}}\", o.state()[0], o.state()[1], s.kappa, s.innovation[0]);\n    }}\n    \
         assert!(smo::GAMMA > 0.0 && smo::EPS_Y > 0.0 && smo::P[0][0] > 0.0);\n}}\n"
    );
    if let Some(out) = run_rust(dir, name, &main_rs, &input) {
        check(out, "Rust module");
    }
    (rec, want)
}

#[test]
fn chapter_2_dead_zone_export_reproduces_the_runtime_observer() {
    let dir = scratch("ch2dz");
    let (rec, want) =
        smo_export_matches_the_runtime(&dir, &example("ch2_sliding_mode_observer.toml"), "ch2dz");
    let injecting = want.iter().filter(|w| w[2] > 0.0).count();
    let quiet = want.iter().filter(|w| w[2] == 0.0).count();
    // Injecting steps without a known moment (which moves r̂ after the
    // step) that end on the dead-zone boundary |y − r̂⁺| = ε_y (the stop of
    // the injection, C = [0 1]).
    let eps_y = 0.01;
    let stops = rec
        .iter()
        .zip(&want)
        .filter(|(x, w)| {
            x[3] == 0.0 && w[2] > 0.0 && ((x[2] - w[1]).abs() - eps_y).abs() <= 1e-9 * eps_y
        })
        .count();
    eprintln!("dead zone: {injecting} injecting steps ({stops} stopped on the boundary), {quiet} quiet steps");
    assert!(injecting > 0, "the switching terms never acted");
    assert!(quiet > 0, "the dead zone was never entered");
    assert!(
        stops > 0,
        "the injection never stopped on the dead-zone boundary"
    );
}

#[test]
fn chapter_2_boundary_layer_export_reproduces_the_runtime_observer() {
    let dir = scratch("ch2bl");
    let spec = std::fs::read_to_string(example("ch2_sliding_mode_observer.toml")).unwrap();
    assert!(
        spec.trim_end().ends_with("k_max = 1.1"),
        "[recipe] is the last table"
    );
    let path = dir.join("ch2bl.toml");
    std::fs::write(
        &path,
        format!("{spec}switching = \"boundary_layer\"\neps_y = \"0.02 rad/s\"\n"),
    )
    .unwrap();
    let (_, want) = smo_export_matches_the_runtime(&dir, &s(&path), "ch2bl");
    let header = std::fs::read_to_string(dir.join("ch2bl.h")).unwrap();
    assert!(
        header.contains("LPVEV_SWITCHING_BOUNDARY_LAYER"),
        "{header}"
    );
    assert!(header.contains("LPVEV_EPS_Y = 0.02;"), "{header}");
    // The boundary layer injects at every step (c₁ > 0).
    assert!(want.iter().all(|w| w[2] > 0.0));
}

#[test]
fn export_of_a_corrupted_sliding_mode_observer_design_names_the_field() {
    let dir = scratch("ch2bad");
    let design = dir.join("ch2.json");
    ok(&lpvev(&[
        "design",
        &example("ch2_sliding_mode_observer.toml"),
        "-o",
        &s(&design),
        "--quiet",
    ]));
    let good: Value = serde_json::from_str(&std::fs::read_to_string(&design).unwrap()).unwrap();
    let cases: [(&str, Value, &str); 3] = [
        ("c1", serde_json::json!([1.0, 2.0, -3.0, 4.0]), "details.c1"),
        (
            "p",
            serde_json::json!([[1.0, 2.0], [2.0, 1.0]]),
            "details.p",
        ),
        (
            "switching",
            serde_json::json!("sometimes"),
            "details.switching",
        ),
    ];
    for (key, value, field) in cases {
        let mut bad = good.clone();
        bad["details"][key] = value;
        let path = dir.join(format!("bad_{key}.json"));
        std::fs::write(&path, serde_json::to_string(&bad).unwrap()).unwrap();
        let (header, module) = (dir.join(format!("{key}.h")), dir.join(format!("{key}.rs")));
        let o = lpvev(&[
            "export",
            &s(&path),
            "--c",
            &s(&header),
            "--rust",
            &s(&module),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{key}: {err}");
        assert!(err.contains(field), "{key}: {err}");
        assert!(
            !header.exists() && !module.exists(),
            "{key}: a file was written"
        );
    }
    // The uncorrupted file exports.
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&dir.join("good.h")),
        "--quiet",
    ]));
    assert!(dir.join("good.h").exists());
}
