//! The chapter-1 state feedback on a lossy channel, alone and with the
//! observer in the loop, with its exported C step compared on the trace;
//! and a path-following run with braking and a uniform delay channel.

use super::*;

#[test]
fn state_feedback_design_and_simulation_on_a_lossy_channel() {
    let dir = scratch("feedback");
    let design = dir.join("design_feedback.json");
    ok(&lpvev(&[
        "design",
        &example("ch1_state_feedback.toml"),
        "-o",
        &s(&design),
        "--quiet",
    ]));
    let d = json(&design);
    assert_eq!(d["kind"], "state_feedback");
    // Independent check: each vertex loop A_j + B₁ⱼ K_j is Hurwitz.
    for (v, k) in d["vertices"]
        .as_array()
        .unwrap()
        .iter()
        .zip(d["gains"].as_array().unwrap())
    {
        let (a, b, k) = (mat(&v["a"]), mat(&v["b"]), mat(k));
        let acl = [
            [a[0][0] + b[0][0] * k[0][0], a[0][1] + b[0][0] * k[0][1]],
            [a[1][0] + b[1][0] * k[0][0], a[1][1] + b[1][0] * k[0][1]],
        ];
        assert!(hurwitz(acl), "{acl:?}");
    }
    let run = dir.join("run");
    ok(&lpvev(&[
        "simulate",
        &example("scenario_channel.toml"),
        "--design",
        &s(&design),
        "-o",
        &s(&run),
        "--quiet",
    ]));
    let m = json(&run.join("metrics.json"));
    assert!(num(&m, "max_abs_mz_nm") > 0.0);
    // The design attenuates the steering → yaw-rate transfer (z = [β, r, ρ_u M_z],
    // w = δ): on the nonlinear vehicle the peak yaw rate drops well below
    // that of the same run without the block.
    assert!(
        num(&m, "max_abs_r_radps") < 0.8 * num(&m, "uncontrolled_max_abs_r_radps"),
        "{m}"
    );
    assert_eq!(num(&m, "rt_errors"), 0.0);
    let trace = std::fs::read_to_string(run.join("trace.csv")).expect("trace");
    let header = trace.lines().next().unwrap();
    assert!(header.contains("mz_cmd_nm") && header.contains("net_dropped"));
    // Export: the C feedback step reproduces the lpvev-rt step on the
    // recorded measurements (vx, β_m, r_m of the trace).
    let (h, rows) = table(&trace);
    let c_header = dir.join("design.h");
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&c_header),
        "--quiet",
    ]));
    match find_cc() {
        Some(cc) => compare_c_feedback(&cc, &dir, &d, &rows, &h),
        None => eprintln!("SKIPPED: no `cc` on PATH, the exported C header was not compiled"),
    }
    // Observer-based: M_z = K(vx) x̂ with the chapter-1 observer in the loop.
    let obs = observer_design(&dir);
    let run2 = dir.join("run_observer_based");
    ok(&lpvev(&[
        "simulate",
        &example("scenario_channel.toml"),
        "--design",
        &s(&design),
        "--observer",
        &s(&obs),
        "-o",
        &s(&run2),
        "--quiet",
    ]));
    let m2 = json(&run2.join("metrics.json"));
    assert!(
        num(&m2, "max_abs_r_radps") < 0.8 * num(&m2, "uncontrolled_max_abs_r_radps"),
        "{m2}"
    );
    assert!(
        num(&m2, "beta_error_rms_rad") < 0.5 * num(&m2, "beta_rms_rad"),
        "{m2}"
    );
    // The observer alone cannot be the --design of an observer-based loop.
    let o = lpvev(&[
        "simulate",
        &example("scenario_channel.toml"),
        "--design",
        &s(&obs),
        "--observer",
        &s(&obs),
        "-o",
        &s(&dir.join("x")),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("state-feedback"), "{}", stderr(&o));
    assert!(!dir.join("x").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_path_with_the_preview_driver_braking_and_a_uniform_delay_channel() {
    let dir = scratch("path");
    let design = observer_design(&dir);
    let run = dir.join("run");
    ok(&lpvev(&[
        "simulate",
        &example("scenario_path.toml"),
        "--design",
        &s(&design),
        "-o",
        &s(&run),
        "--quiet",
    ]));
    let m = json(&run.join("metrics.json"));
    // Kinematics of the curve: r = v κ = 10 m/s · 0.025 1/m = 0.25 rad/s once
    // the driver follows it (small overshoot allowed).
    let r = num(&m, "max_abs_r_radps");
    assert!((0.2..0.35).contains(&r), "{m}");
    // Hard braking from 6 s: the car slows, never faster than μ g allows.
    let vx = num(&m, "final_vx_mps");
    assert!(
        (10.0 - 0.9 * 9.81 * 2.0 - 0.5..10.0 - 2.0).contains(&vx),
        "{m}"
    );
    let trace = std::fs::read_to_string(run.join("trace.csv")).unwrap();
    let (h, rows) = table(&trace);
    // The channel's age of data stays within its bound τ_hi + N_max h_s + h_s
    // (+ one plant step).
    let age = column(&h, "net_age_s");
    let worst = rows.iter().map(|r| r[age]).fold(0.0, f64::max);
    assert!(
        worst <= 0.020 + 3.0 * 2.5e-3 + 2.5e-3 + 1e-3 + 1e-9,
        "{worst}"
    );
    assert!(worst >= 0.005, "{worst}");
    let _ = std::fs::remove_dir_all(&dir);
}

const DRIVER_FEEDBACK: &str = r#"
#include <stdio.h>
#include "design.h"
/* stdin: "vx beta r limit" per line; stdout: "mz saturated". */
int main(void) {
    double vx, z[LPVEV_NX], limit, eta[LPVEV_NV], mz;
    int sat;
    while (scanf("%lf %lf %lf %lf", &vx, &z[0], &z[1], &limit) == 4) {
        if (lpvev_weights(vx, eta) != 0) return 3;
        if (lpvev_feedback_step(eta, z, -limit, limit, &mz, &sat) != 0) return 4;
        printf("%.17g %d\n", mz, sat);
    }
    return 0;
}
"#;

fn compare_c_feedback(cc: &str, dir: &Path, d: &Value, rows: &[Vec<f64>], h: &[String]) {
    std::fs::write(dir.join("driver_fb.c"), DRIVER_FEEDBACK).unwrap();
    let exe = dir.join("driver_fb");
    let build = Command::new(cc)
        .args(["-std=c99", "-Wall", "-Werror", "-O2", "-o"])
        .arg(&exe)
        .arg(dir.join("driver_fb.c"))
        .arg("-lm")
        .current_dir(dir)
        .output()
        .expect("cc runs");
    assert!(build.status.success(), "cc failed: {}", stderr(&build));
    assert_eq!(d["scheduling"]["polytope"], "chord");
    let gains: Vec<Vec<Vec<f64>>> = d["gains"].as_array().unwrap().iter().map(mat).collect();
    assert_eq!(gains.len(), 3);
    let k: [[[f64; 2]; 1]; 3] = std::array::from_fn(|j| [[gains[j][0][0], gains[j][0][1]]]);
    let weights = lpvev_rt::weights::ChordWeights::new(
        num(&d["scheduling"], "v_min_mps"),
        num(&d["scheduling"], "v_max_mps"),
    )
    .unwrap();
    let (cv, cb, cr) = (
        column(h, "vx_wheel_mps"),
        column(h, "beta_meas_rad"),
        column(h, "r_meas_radps"),
    );
    // Two limits: one that never binds and one that often does.
    let mut input = String::new();
    let mut want = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        let limit = if i % 2 == 0 { 1e9 } else { 150.0 };
        input.push_str(&format!(
            "{:?} {:?} {:?} {:?}\n",
            r[cv], r[cb], r[cr], limit
        ));
        let fb = lpvev_rt::controller::Feedback::new(k, [-limit], [limit]).unwrap();
        let eta = weights.weights(r[cv]).unwrap();
        let u = fb.step(&eta, &[r[cb], r[cr]]).unwrap();
        want.push((u.u[0], u.saturated));
    }
    use std::io::Write;
    let mut child = Command::new(&exe)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("driver runs");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "driver exit {:?}", out.status);
    let text = String::from_utf8(out.stdout).unwrap();
    let mut n = 0;
    for (line, (mz, sat)) in text.lines().zip(&want) {
        let mut it = line.split(' ');
        let c: f64 = it.next().unwrap().parse().unwrap();
        let cs = it.next().unwrap() == "1";
        assert!(
            (c - mz).abs() <= 1e-12 * (1.0 + mz.abs()),
            "C {c:e} vs Rust {mz:e} at row {n}"
        );
        assert_eq!(cs, *sat, "saturation flag at row {n}");
        n += 1;
    }
    assert_eq!(n, rows.len(), "one output line per row");
    assert!(want.iter().any(|w| w.1) && want.iter().any(|w| !w.1 && w.0.abs() > 10.0));
}

/// `design --json` of the example state feedback prints
/// `gamma_over_true_peak` equal to γ* over a sweep written here: the closed
/// loops `(A + B₁K, E, [I; ρ_u K])` rebuilt from the file with the chord
/// weights by hand, `σ̄` on a log grid (docs/theory/ch1.md#tightness).
#[test]
fn design_json_reports_gamma_over_the_true_peak_of_the_closed_loops() {
    let dir = scratch("feedback_tightness");
    let (line, d) = design_with_json("ch1_state_feedback.toml", &dir.join("design.json"));
    let (lo, hi) = (
        num(&d["scheduling"], "v_min_mps"),
        num(&d["scheduling"], "v_max_mps"),
    );
    let rho = num(&d["spec"]["recipe"], "input_weight");
    let verts: Vec<&Value> = d["vertices"].as_array().unwrap().iter().collect();
    let gains: Vec<Vec<Vec<f64>>> = d["gains"].as_array().unwrap().iter().map(mat).collect();
    let freqs = log_freqs();
    let (mut peak, mut open): (f64, f64) = (0.0, 0.0);
    for k in 0..=40 {
        let vx = lo + (hi - lo) * k as f64 / 40.0;
        let eta = chord_weights(vx, lo, hi);
        let bl = |f: &dyn Fn(usize) -> f64| (0..3).map(|j| eta[j] * f(j)).sum::<f64>();
        let a: [[f64; 2]; 2] =
            core::array::from_fn(|r| core::array::from_fn(|c| bl(&|j| mat(&verts[j]["a"])[r][c])));
        let b1 = [0, 1].map(|r| bl(&|j| mat(&verts[j]["b"])[r][0]));
        let e = [0, 1].map(|r| bl(&|j| mat(&verts[j]["b"])[r][1]));
        let kk = [0, 1].map(|c| bl(&|j| gains[j][0][c]));
        let m: [[f64; 2]; 2] =
            core::array::from_fn(|r| core::array::from_fn(|c| a[r][c] + b1[r] * kk[c]));
        let cz = [[1.0, 0.0], [0.0, 1.0], [rho * kk[0], rho * kk[1]]];
        peak = peak.max(sigma_peak(m, e, &cz, &freqs));
        open = open.max(sigma_peak(a, e, &cz[..2], &freqs));
    }
    let gamma = num(&d, "gamma");
    agrees_with_sweep(&line, gamma, peak);
    // The feedback does something: below the uncontrolled car (K = 0).
    assert!(peak < open, "closed loop {peak} vs uncontrolled {open}");
}
