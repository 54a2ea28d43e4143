//! Chapter 5: the output-feedback controller meets its H∞ bound on the
//! rebuilt frozen closed loops, beats the uncontrolled run on the
//! simulator, exports a header giving the frozen controller, and follows
//! the scheduling range.

use super::*;

#[test]
fn chapter_5_controller_meets_its_hinf_bound_on_frozen_loops() {
    let dir = scratch("ch5");
    let (v, line) = design_example_json(&dir, "ch5_output_feedback");
    assert_eq!(v["recipe"], "output_feedback");
    let peak = ch5_frozen_loops_meet_gamma(&v);
    ch5_design_json_reports_the_tightness(&v, &line, peak);
    ch5_controller_on_the_simulator(&dir, &v);
    ch5_exported_header_gives_the_frozen_controller(&dir, &v);
    ch5_range_reaches_the_plant(&dir, &v);
}

/// docs/theory/ch5.md#tightness: `design --json` prints
/// `gamma_over_true_peak`; its true peak (a dense grid, four times the
/// verification's speeds × 9 values of λ, containing this test's 9 × 3) is at least this test's own
/// σ̄ sweep of the rebuilt loops and within 10⁻³ of it (the worst loop is a
/// corner of both grids), and the ratio is γ* over this sweep's peak.
fn ch5_design_json_reports_the_tightness(v: &Value, line: &Value, peak: f64) {
    let gamma = v["gamma"].as_f64().unwrap();
    let true_peak = line["tightness"]["true_peak"].as_f64().unwrap();
    let ratio = line["gamma_over_true_peak"].as_f64().unwrap();
    assert!(
        true_peak >= peak * (1.0 - 1e-9) && true_peak <= peak * (1.0 + 1e-3),
        "true peak {true_peak} vs sweep {peak}"
    );
    assert!(
        (ratio - gamma / peak).abs() <= 1e-3 * ratio,
        "{ratio} vs {gamma} / {peak}"
    );
    assert!((1.0..=2.0).contains(&ratio), "{ratio}");
    assert!(v["certificate"].get("tightness").is_none());
}

/// Chapter 5: every frozen closed loop (9 speeds, λ ∈ {−1, 0, 1}) is
/// stable, its H∞ norm bounds a dense sweep and stays within γ*; returns
/// the largest σ̄ of the loops `d → z` on 2000 log-spaced frequencies
/// (SVD of the frequency response, not the Hamiltonian norm).
fn ch5_frozen_loops_meet_gamma(v: &Value) -> f64 {
    let gamma = v["gamma"].as_f64().unwrap();
    let d = &v;
    let p = &d["plant"];
    let a0: Vec<Mat<f64>> = p["a0"].as_array().unwrap().iter().map(mat).collect();
    let e1: Vec<Mat<f64>> = p["e1"].as_array().unwrap().iter().map(mat).collect();
    let (b, b1, c1, c2, hh) = (
        mat(&p["b"]),
        mat(&p["b1"]),
        mat(&p["c1"]),
        mat(&p["c2"]),
        mat(&p["h"]),
    );
    let ak: Vec<Vec<Mat<f64>>> = d["ak"]
        .as_array()
        .unwrap()
        .iter()
        .map(|row| row.as_array().unwrap().iter().map(mat).collect())
        .collect();
    let bk: Vec<Mat<f64>> = d["bk"].as_array().unwrap().iter().map(mat).collect();
    let ck: Vec<Mat<f64>> = d["ck"].as_array().unwrap().iter().map(mat).collect();
    let dk = mat(&d["dk"]);
    let wu = d["effort_weight_si"].as_f64().unwrap();
    let (lo, hi) = (
        v["scheduling"]["v_min_mps"].as_f64().unwrap(),
        v["scheduling"]["v_max_mps"].as_f64().unwrap(),
    );
    assert_eq!((lo, hi), (20.0, 40.0));
    let (n, nk) = (a0[0].nrows(), ak[0][0].nrows());
    let mut worst = 0.0f64;
    let mut sigma_peak = 0.0f64;
    let freqs: Vec<f64> = (0..2000)
        .map(|k| 10f64.powf(-2.0 + 5.0 * k as f64 / 1999.0))
        .collect();
    for vx in lin(lo, hi, 9) {
        // Vertex 1 at v̄, vertex 2 at v̲, affine in 1/vx.
        let h1 = (1.0 / vx - 1.0 / lo) / (1.0 / hi - 1.0 / lo);
        let h = [h1, 1.0 - h1];
        for lambda in [-1.0, 0.0, 1.0] {
            let mut a = Mat::<f64>::zeros(n, n);
            for i in 0..2 {
                a += (&a0[i] + &hh * &e1[i] * faer::Scale(lambda)) * faer::Scale(h[i]);
            }
            let mut akf = Mat::<f64>::zeros(nk, nk);
            for (i, row) in ak.iter().enumerate() {
                for (j, m) in row.iter().enumerate() {
                    akf += m * faer::Scale(h[i] * h[j]);
                }
            }
            let bkf = &bk[0] * faer::Scale(h[0]) + &bk[1] * faer::Scale(h[1]);
            let ckf = &ck[0] * faer::Scale(h[0]) + &ck[1] * faer::Scale(h[1]);
            let a11 = &a + &b * &dk * &c1;
            let a12 = &b * &ckf;
            let a21 = &bkf * &c1;
            let acl = Mat::from_fn(n + nk, n + nk, |r, c| match (r < n, c < n) {
                (true, true) => a11[(r, c)],
                (true, false) => a12[(r, c - n)],
                (false, true) => a21[(r - n, c)],
                (false, false) => akf[(r - n, c - n)],
            });
            let bcl = Mat::from_fn(
                n + nk,
                b1.ncols(),
                |r, c| if r < n { b1[(r, c)] } else { 0.0 },
            );
            let u_row = Mat::from_fn(1, n + nk, |_, c| {
                if c < n {
                    wu * (&dk * &c1)[(0, c)]
                } else {
                    wu * ckf[(0, c - n)]
                }
            });
            let ccl = Mat::from_fn(c2.nrows() + 1, n + nk, |r, c| {
                if r < c2.nrows() {
                    if c < n {
                        c2[(r, c)]
                    } else {
                        0.0
                    }
                } else {
                    u_row[(0, c)]
                }
            });
            let sys = StateSpace::new(
                acl.clone(),
                bcl.clone(),
                ccl.clone(),
                Mat::zeros(ccl.nrows(), bcl.ncols()),
            )
            .unwrap();
            assert!(sys.spectral_abscissa().unwrap() < 0.0, "vx {vx} λ {lambda}");
            let hinf = sys.hinf_norm().unwrap();
            // A dense sweep of the first output (yaw rate) channel from each input.
            for col in 0..bcl.ncols() {
                let bc = Mat::from_fn(n + nk, 1, |r, _| bcl[(r, col)]);
                let cr = Mat::from_fn(1, n + nk, |_, c| ccl[(0, c)]);
                let omegas: Vec<f64> = (0..400)
                    .map(|k| 10f64.powf(-2.0 + 6.0 * k as f64 / 399.0))
                    .collect();
                let pk = sweep_peak(&acl, &bc, &cr, &omegas);
                assert!(pk <= hinf * (1.0 + 1e-6), "sweep {pk} > H∞ {hinf}");
            }
            worst = worst.max(hinf);
            sigma_peak = sys
                .sigma_sweep(&freqs)
                .unwrap()
                .into_iter()
                .fold(sigma_peak, f64::max);
        }
    }
    assert!(
        worst <= gamma * (1.0 + 1e-6),
        "frozen H∞ {worst} vs γ* {gamma}"
    );
    assert!(worst > 0.1 * gamma, "frozen H∞ {worst} ≪ γ* {gamma}");
    sigma_peak
}

/// Chapter 5: the controller on the simulator beats the uncontrolled run;
/// a corrupted controller matrix is exit 2 naming the field.
fn ch5_controller_on_the_simulator(dir: &Path, v: &Value) {
    // The controller on the simulator (steering motor failed, J-turn on a
    // speed ramp): truth is the same scenario run without it.
    let design = dir.join("ch5_output_feedback.json");
    let run = dir.join("sim");
    ok(&lpvev(&[
        "simulate",
        &example("scenario_ch5.toml"),
        "--design",
        &s(&design),
        "-o",
        &s(&run),
        "--quiet",
    ]));
    let m = json(&run.join("metrics.json"));
    let (ctl, open) = (
        m["yaw_error_rms_radps"].as_f64().unwrap(),
        m["uncontrolled_yaw_error_rms_radps"].as_f64().unwrap(),
    );
    assert!(
        ctl < open / 3.0,
        "yaw error RMS {ctl} vs uncontrolled {open}"
    );
    assert_eq!(m["spun_out"], false);
    assert!(run.join("traces.svg").exists());
    // A corrupted controller matrix is exit 2 naming the field.
    let mut bad = v.clone();
    bad["ak"][0][1] = serde_json::json!([[1.0, 2.0]]);
    let bad_path = dir.join("bad_ch5.json");
    std::fs::write(&bad_path, serde_json::to_string(&bad).unwrap()).unwrap();
    let o = lpvev(&[
        "simulate",
        &example("scenario_ch5.toml"),
        "--design",
        &s(&bad_path),
        "-o",
        &s(&dir.join("bad_run")),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("`ak[0][1]"), "{}", stderr(&o));
    assert!(!dir.join("bad_run").exists());
}

/// Chapter 5: the exported header gives the frozen controller.
fn ch5_exported_header_gives_the_frozen_controller(dir: &Path, v: &Value) {
    let design = dir.join("ch5_output_feedback.json");
    let d = &v;
    let ak: Vec<Vec<Mat<f64>>> = d["ak"]
        .as_array()
        .unwrap()
        .iter()
        .map(|row| row.as_array().unwrap().iter().map(mat).collect())
        .collect();
    let bk: Vec<Mat<f64>> = d["bk"].as_array().unwrap().iter().map(mat).collect();
    let ck: Vec<Mat<f64>> = d["ck"].as_array().unwrap().iter().map(mat).collect();
    let (lo, hi) = (
        v["scheduling"]["v_min_mps"].as_f64().unwrap(),
        v["scheduling"]["v_max_mps"].as_f64().unwrap(),
    );
    // The exported header, built by a C compiler, gives the frozen
    // controller (5.42) computed here from the file's matrices.
    let header = dir.join("of.h");
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&header),
        "--rust",
        &s(&dir.join("of.rs")),
        "--quiet",
    ]));
    if let Some(cc) = find_cc() {
        let driver = dir.join("of.c");
        std::fs::write(
            &driver,
            "#include <stdio.h>\n#include \"of.h\"\n\
             int main(void) {\n  double vx, eta[LPVEV_NV], a[2][2], b[2][1], c[1][2];\n\
             while (scanf(\"%lf\", &vx) == 1) {\n    if (lpvev_weights(vx, eta)) return 3;\n\
             if (lpvev_controller_at(eta, a, b, c)) return 4;\n\
             printf(\"%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\\n\", a[0][0], a[0][1], a[1][0], a[1][1], b[0][0], b[1][0], c[0][0], c[0][1]);\n  }\n  return 0;\n}\n",
        )
        .unwrap();
        let exe = dir.join("of");
        let o = Command::new(&cc)
            .args(["-std=c99", "-Wall", "-Werror", "-ffp-contract=off", "-o"])
            .arg(&exe)
            .arg(&driver)
            .arg("-lm")
            .current_dir(dir)
            .output()
            .unwrap();
        assert!(o.status.success(), "cc: {}", stderr(&o));
        let speeds: [f64; 5] = [15.0, 20.0, 27.3, 33.0, 40.0];
        let input: String = speeds.iter().map(|v| format!("{v}\n")).collect();
        let mut child = Command::new(&exe)
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        {
            use std::io::Write;
            child
                .stdin
                .take()
                .unwrap()
                .write_all(input.as_bytes())
                .unwrap();
        }
        let text = String::from_utf8(child.wait_with_output().unwrap().stdout).unwrap();
        assert_eq!(text.lines().count(), speeds.len());
        for (line, &vx) in text.lines().zip(&speeds) {
            let v = vx.clamp(lo, hi);
            let h1 = (1.0 / v - 1.0 / lo) / (1.0 / hi - 1.0 / lo);
            let h = [h1, 1.0 - h1];
            let mut akf = Mat::<f64>::zeros(2, 2);
            for (i, row) in ak.iter().enumerate() {
                for (j, m) in row.iter().enumerate() {
                    akf += m * faer::Scale(h[i] * h[j]);
                }
            }
            let bkf = &bk[0] * faer::Scale(h[0]) + &bk[1] * faer::Scale(h[1]);
            let ckf = &ck[0] * faer::Scale(h[0]) + &ck[1] * faer::Scale(h[1]);
            let want = [
                akf[(0, 0)],
                akf[(0, 1)],
                akf[(1, 0)],
                akf[(1, 1)],
                bkf[(0, 0)],
                bkf[(1, 0)],
                ckf[(0, 0)],
                ckf[(0, 1)],
            ];
            let got: Vec<f64> = line.split(' ').map(|x| x.parse().unwrap()).collect();
            for (g, w) in got.iter().zip(want) {
                assert!(
                    (g - w).abs() <= 1e-12 * w.abs().max(1.0),
                    "vx {vx}: {g} vs {w}"
                );
            }
        }
    }
}

/// Chapter 5: the scheduling range reaches the plant.
fn ch5_range_reaches_the_plant(dir: &Path, v: &Value) {
    // The range reaches the plant: a narrower range, other vertex matrices.
    let text = std::fs::read_to_string(example("ch5_output_feedback.toml"))
        .unwrap()
        .replace("v_min = \"20 m/s\"", "v_min = \"25 m/s\"");
    let (o, out) = design_text(dir, "narrow", &text);
    ok(&o);
    let w = json(&out);
    assert_eq!(w["scheduling"]["v_min_mps"].as_f64(), Some(25.0));
    assert_ne!(w["plant"]["a0"][1], v["plant"]["a0"][1]);
    assert_eq!(w["plant"]["a0"][0], v["plant"]["a0"][0]);
}
