//! The chapter 3–7 paths of the `lpvev` binary, judged against truths
//! outside the code under test:
//!
//! * chapter 3 and 5 designs: the frozen closed loops are rebuilt here
//!   from the numbers written in design.json and the vehicle's own
//!   equations, and their band / H∞ norms are recomputed by a dense
//!   frequency sweep (own complex solve) and by `lpvev-lpv`'s
//!   Bruinsma–Steinbuch norm: both must be ≤ the written γ*;
//! * the `[scheduling]` range reaches the chapter 5, 6, 7 designs;
//! * the chapter-4 detector on the simulator: no alarm before a stuck
//!   steering actuator, an alarm soon after; replay of the same trace;
//! * the exported detector header, built by a C compiler, gives the gain
//!   `G₂(η)⁻¹ L̃(η)` computed here from the file's numbers;
//! * error paths: bad field values, missing columns, wrong design kinds.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use faer::Mat;
use lpvev_lpv::StateSpace;
use serde_json::Value;

mod common;
use common::{example, json, lpvev, ok, s, scratch, stderr};

fn design_text(dir: &Path, name: &str, text: &str) -> (Output, PathBuf) {
    let spec = dir.join(format!("{name}.toml"));
    std::fs::write(&spec, text).unwrap();
    let out = dir.join(format!("{name}.json"));
    let o = lpvev(&["design", &s(&spec), "-o", &s(&out), "--quiet"]);
    (o, out)
}

fn design_example(dir: &Path, name: &str) -> Value {
    let out = dir.join(format!("{name}.json"));
    let o = lpvev(&[
        "design",
        &example(&format!("{name}.toml")),
        "-o",
        &s(&out),
        "--quiet",
    ]);
    ok(&o);
    json(&out)
}

fn mat(v: &Value) -> Mat<f64> {
    let rows = v.as_array().expect("rows");
    let nc = rows.first().and_then(|r| r.as_array()).map_or(0, Vec::len);
    Mat::from_fn(rows.len(), nc, |i, j| rows[i][j].as_f64().expect("number"))
}

/// `max_ω |C (jωI − A)⁻¹ B|` (SISO) over `omegas`, by complex Gaussian
/// elimination with partial pivoting.
fn sweep_peak(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, omegas: &[f64]) -> f64 {
    let n = a.nrows();
    let mut peak = 0.0f64;
    for &w in omegas {
        // M = jωI − A, solve M x = b.
        let mut m: Vec<Vec<(f64, f64)>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| (-a[(i, j)], if i == j { w } else { 0.0 }))
                    .collect()
            })
            .collect();
        let mut x: Vec<(f64, f64)> = (0..n).map(|i| (b[(i, 0)], 0.0)).collect();
        for k in 0..n {
            let p = (k..n)
                .max_by(|&i, &j| {
                    let ni = m[i][k].0.hypot(m[i][k].1);
                    let nj = m[j][k].0.hypot(m[j][k].1);
                    ni.total_cmp(&nj)
                })
                .unwrap();
            m.swap(k, p);
            x.swap(k, p);
            let (pr, pi) = m[k][k];
            let d = pr * pr + pi * pi;
            let pivot_row = m[k].clone();
            for i in k + 1..n {
                let (ar, ai) = m[i][k];
                let f = ((ar * pr + ai * pi) / d, (ai * pr - ar * pi) / d);
                for (mij, &(br, bi)) in m[i].iter_mut().zip(&pivot_row).skip(k) {
                    mij.0 -= f.0 * br - f.1 * bi;
                    mij.1 -= f.0 * bi + f.1 * br;
                }
                let (xr, xi) = x[k];
                x[i].0 -= f.0 * xr - f.1 * xi;
                x[i].1 -= f.0 * xi + f.1 * xr;
            }
        }
        for k in (0..n).rev() {
            let (mut sr, mut si) = x[k];
            for j in k + 1..n {
                let (mr, mi) = m[k][j];
                sr -= mr * x[j].0 - mi * x[j].1;
                si -= mr * x[j].1 + mi * x[j].0;
            }
            let (pr, pi) = m[k][k];
            let d = pr * pr + pi * pi;
            x[k] = ((sr * pr + si * pi) / d, (si * pr - sr * pi) / d);
        }
        let (mut yr, mut yi) = (0.0, 0.0);
        for j in 0..n {
            yr += c[(0, j)] * x[j].0;
            yi += c[(0, j)] * x[j].1;
        }
        peak = peak.max(yr.hypot(yi));
    }
    peak
}

fn lin(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect()
}

/// The lateral bicycle model of chapter 3 at `vx` with stiffnesses `cf, cr`.
fn bicycle(v: &Value, cf: f64, cr: f64, vx: f64) -> (Mat<f64>, Mat<f64>) {
    let g = |k: &str| v["vehicle"][k].as_f64().unwrap();
    let (m, iz, lf, lr) = (g("m"), g("iz"), g("lf"), g("lr"));
    let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 0) => -(cf + cr) / (m * vx),
        (0, 1) => (lr * cr - lf * cf) / (m * vx * vx) - 1.0,
        (1, 0) => (lr * cr - lf * cf) / iz,
        _ => -(lf * lf * cf + lr * lr * cr) / (iz * vx),
    });
    let b = Mat::from_fn(
        2,
        1,
        |i, _| {
            if i == 0 {
                cf / (m * vx)
            } else {
                lf * cf / iz
            }
        },
    );
    (a, b)
}

/// Chord weights `((1−s)², 2s(1−s), s²)`, `s = (1/vx − 1/v̄)/(1/v̲ − 1/v̄)`.
fn chord(vx: f64, lo: f64, hi: f64) -> [f64; 3] {
    let s = (1.0 / vx - 1.0 / hi) / (1.0 / lo - 1.0 / hi);
    [(1.0 - s) * (1.0 - s), 2.0 * s * (1.0 - s), s * s]
}

#[test]
fn chapter_3_observer_meets_its_band_bound_on_a_dense_sweep() {
    let dir = scratch("ch3");
    let v = design_example(&dir, "ch3_finite_frequency_observer");
    assert_eq!(v["recipe"], "finite_frequency_observer");
    assert_eq!(v["kind"], "observer");
    let gamma = v["gamma"].as_f64().unwrap();
    let omega_bar = v["certificate"]["band_radps"].as_f64().unwrap();
    assert!((omega_bar - 0.8 * std::f64::consts::PI).abs() < 1e-12);
    let (lo, hi) = (
        v["scheduling"]["v_min_mps"].as_f64().unwrap(),
        v["scheduling"]["v_max_mps"].as_f64().unwrap(),
    );
    let cf = v["vehicle"]["cf"].as_f64().unwrap();
    let cr = v["vehicle"]["cr"].as_f64().unwrap();
    let verts: Vec<(Mat<f64>, Mat<f64>)> = v["vertices"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| (mat(&x["a"]), mat(&x["b"])))
        .collect();
    let gains: Vec<Mat<f64>> = v["gains"].as_array().unwrap().iter().map(mat).collect();
    assert_eq!((verts.len(), gains.len()), (3, 3));
    let omegas = lin(0.0, omega_bar, 300);
    let (mut peak, mut norm_peak) = (0.0f64, 0.0f64);
    for vx in lin(lo, hi, 13) {
        let w = chord(vx, lo, hi);
        let blend = |f: &dyn Fn(usize) -> Mat<f64>| {
            let mut m = f(0) * faer::Scale(w[0]);
            for (j, wj) in w.iter().enumerate().skip(1) {
                m += f(j) * faer::Scale(*wj);
            }
            m
        };
        let abar = blend(&|j| verts[j].0.clone());
        let bbar = Mat::from_fn(2, 1, |i, _| blend(&|j| verts[j].1.clone())[(i, 1)]);
        let l = blend(&|j| gains[j].clone());
        // The written vertices blend to the bicycle model at this speed.
        let (an, bn) = bicycle(&v, cf, cr, vx);
        for i in 0..2 {
            assert!((bbar[(i, 0)] - bn[(i, 0)]).abs() <= 1e-9 * bn[(i, 0)].abs().max(1.0));
            for j in 0..2 {
                assert!(
                    (abar[(i, j)] - an[(i, j)]).abs() <= 1e-9 * an[(i, j)].abs().max(1.0),
                    "vx {vx}: A[{i}][{j}] {} vs {}",
                    abar[(i, j)],
                    an[(i, j)]
                );
            }
        }
        for n in [-1.0, 0.0, 1.0] {
            let (a, b) = bicycle(&v, cf * (1.0 + 0.2 * n), cr * (1.0 + 0.2 * n), vx);
            // ξ = [e; x]: ė = (Ā − L C) e + (A − Ā) x + (B − B̄) δ, ẋ = A x + B δ.
            let aa = Mat::from_fn(4, 4, |i, j| match (i < 2, j < 2) {
                (true, true) => abar[(i, j)] - if j == 1 { l[(i, 0)] } else { 0.0 },
                (true, false) => a[(i, j - 2)] - abar[(i, j - 2)],
                (false, true) => 0.0,
                (false, false) => a[(i - 2, j - 2)],
            });
            let bb = Mat::from_fn(4, 1, |i, _| {
                if i < 2 {
                    b[(i, 0)] - bbar[(i, 0)]
                } else {
                    b[(i - 2, 0)]
                }
            });
            let cc = Mat::from_fn(1, 4, |_, j| if j == 0 { 1.0 } else { 0.0 });
            peak = peak.max(sweep_peak(&aa, &bb, &cc, &omegas));
            let sys = StateSpace::new(aa, bb, cc, Mat::zeros(1, 1)).unwrap();
            // Poles in the disk of the spec (centre −500, radius 500).
            for p in sys.poles().unwrap() {
                assert!(
                    (p.re + 500.0).hypot(p.im) < 500.0,
                    "vx {vx} N {n}: pole {p:?}"
                );
            }
            norm_peak = norm_peak.max(sys.hinf_norm_band(0.0, omega_bar).unwrap());
        }
    }
    assert!(peak <= gamma * (1.0 + 1e-6), "sweep {peak} vs γ* {gamma}");
    assert!(
        norm_peak <= gamma * (1.0 + 1e-6),
        "band norm {norm_peak} vs γ* {gamma}"
    );
    assert!(
        peak <= norm_peak * (1.0 + 1e-6),
        "sweep {peak} > band norm {norm_peak}"
    );
    let written = v["certificate"]["grid_worst_hinf"].as_f64().unwrap();
    assert!(
        peak > 0.5 * written && peak < 2.0 * written,
        "{peak} vs the certificate's {written}"
    );

    // The observer design runs in simulate, replay and export like chapter 1's.
    let design = dir.join("ch3_finite_frequency_observer.json");
    let run = dir.join("sim");
    ok(&lpvev(&[
        "simulate",
        &example("scenario_sine.toml"),
        "--design",
        &s(&design),
        "-o",
        &s(&run),
        "--quiet",
    ]));
    let m = json(&run.join("metrics.json"));
    let (eb, br) = (
        m["beta_error_rms_rad"].as_f64().unwrap(),
        m["beta_rms_rad"].as_f64().unwrap(),
    );
    assert!(eb < 0.5 * br, "β error RMS {eb} vs β RMS {br}");
    ok(&lpvev(&["report", &s(&run), "--quiet"]));
    let html = std::fs::read_to_string(run.join("report.html")).unwrap();
    assert!(html.contains("band peak") && html.contains("Pole disk"));
    ok(&lpvev(&[
        "replay",
        &s(&run.join("trace.csv")),
        "--design",
        &s(&design),
        "--map",
        &example("replay_columns.toml"),
        "-o",
        &s(&dir.join("replay")),
        "--quiet",
    ]));
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&dir.join("ch3.h")),
        "--quiet",
    ]));
    let h = std::fs::read_to_string(dir.join("ch3.h")).unwrap();
    assert!(h.contains("lpvev_observer_step") && h.contains("LPVEV_L["));
}

#[test]
fn chapter_5_controller_meets_its_hinf_bound_on_frozen_loops() {
    let dir = scratch("ch5");
    let v = design_example(&dir, "ch5_output_feedback");
    assert_eq!(v["recipe"], "output_feedback");
    let gamma = v["gamma"].as_f64().unwrap();
    let d = &v["details"];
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
        }
    }
    assert!(
        worst <= gamma * (1.0 + 1e-6),
        "frozen H∞ {worst} vs γ* {gamma}"
    );
    assert!(worst > 0.1 * gamma, "frozen H∞ {worst} ≪ γ* {gamma}");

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
    bad["details"]["ak"][0][1] = serde_json::json!([[1.0, 2.0]]);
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
    assert!(stderr(&o).contains("details.ak[0][1]"), "{}", stderr(&o));
    assert!(!dir.join("bad_run").exists());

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
            .current_dir(&dir)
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

    // The range reaches the plant: a narrower range, other vertex matrices.
    let text = std::fs::read_to_string(example("ch5_output_feedback.toml"))
        .unwrap()
        .replace("v_min = \"20 m/s\"", "v_min = \"25 m/s\"");
    let (o, out) = design_text(&dir, "narrow", &text);
    ok(&o);
    let w = json(&out);
    assert_eq!(w["scheduling"]["v_min_mps"].as_f64(), Some(25.0));
    assert_ne!(
        w["details"]["plant"]["a0"][1],
        v["details"]["plant"]["a0"][1]
    );
    assert_eq!(
        w["details"]["plant"]["a0"][0],
        v["details"]["plant"]["a0"][0]
    );
}

#[test]
fn chapter_6_and_7_designs_follow_the_scheduling_range() {
    let dir = scratch("range");
    // Chapter 7: the rectangle polytope of [scheduling].
    let base7 = std::fs::read_to_string(example("ch7_input_constrained.toml")).unwrap();
    let (o, a) = design_text(&dir, "ch7a", &base7);
    ok(&o);
    let (o, b) = design_text(
        &dir,
        "ch7b",
        &base7.replace("v_min = \"5 m/s\"", "v_min = \"10 m/s\""),
    );
    ok(&o);
    let (a, b) = (json(&a), json(&b));
    assert_eq!(a["scheduling"]["v_min_mps"].as_f64(), Some(5.0));
    assert_eq!(b["scheduling"]["v_min_mps"].as_f64(), Some(10.0));
    assert!(b["scheduling"]["map"].as_str().unwrap().contains("10"));
    assert_ne!(a["gains"], b["gains"]);

    // Chapter 6: designed at the middle speed, verified over the range.
    let base6 = std::fs::read_to_string(example("ch6_delayed_feedback.toml")).unwrap();
    let (o, a) = design_text(&dir, "ch6a", &base6);
    ok(&o);
    let (o, b) = design_text(
        &dir,
        "ch6b",
        &base6
            .replace("v_min = \"20 m/s\"", "v_min = \"16 m/s\"")
            .replace("v_max = \"30 m/s\"", "v_max = \"24 m/s\""),
    );
    ok(&o);
    let (a, b) = (json(&a), json(&b));
    assert_eq!(a["details"]["design_speed_mps"].as_f64(), Some(25.0));
    assert_eq!(b["details"]["design_speed_mps"].as_f64(), Some(20.0));
    assert_ne!(a["gains"], b["gains"]);
    let checks = b["details"]["range_delay_margins"].as_array().unwrap();
    let speeds: Vec<f64> = checks
        .iter()
        .map(|c| c["vx_mps"].as_f64().unwrap())
        .collect();
    assert!(
        speeds.contains(&16.0) && speeds.contains(&24.0),
        "{speeds:?}"
    );
    let tau = b["details"]["tau_max_s"].as_f64().unwrap();
    assert!(checks
        .iter()
        .all(|c| c["delay_margin_s"].as_f64().unwrap() > tau));
}

#[test]
fn bad_chapter_3_and_5_fields_are_exit_2_naming_the_field() {
    let dir = scratch("bad");
    let ch3 = std::fs::read_to_string(example("ch3_finite_frequency_observer.toml")).unwrap();
    let ch5 = std::fs::read_to_string(example("ch5_output_feedback.toml")).unwrap();
    for (name, text, field) in [
        (
            "band",
            ch3.replace("\"0.4 Hz\"", "\"-1 Hz\""),
            "recipe.band",
        ),
        (
            "band_unit",
            ch3.replace("\"0.4 Hz\"", "\"0.4 kHz\""),
            "recipe.band",
        ),
        (
            "disk",
            ch3.replace("disk_radius = 500.0", "disk_radius = 600.0"),
            "recipe.disk_radius",
        ),
        (
            "center",
            ch3.replace("disk_center = -500.0", "disk_center = 5.0"),
            "recipe.disk_center",
        ),
        (
            "dev",
            ch3.replace("\"20 %\"", "\"120 %\""),
            "recipe.stiffness_deviation",
        ),
        (
            "polytope",
            ch3.replace("polytope = \"chord\"", "polytope = \"rectangle\""),
            "scheduling.polytope",
        ),
        (
            "uncertainty",
            format!("{ch3}\n[uncertainty]\ncornering_stiffness = 0.1\n"),
            "uncertainty",
        ),
        (
            "coupling",
            ch3.replace("\"as_printed\"", "\"loose\""),
            "coupling",
        ),
        (
            "eps",
            ch5.replace(
                "epsilons = [1.0, 3.1622776601683795, 10.0, 31.622776601683793]",
                "epsilons = [1.0, -2.0]",
            ),
            "recipe.epsilons",
        ),
        (
            "eps_empty",
            ch5.replace(
                "epsilons = [1.0, 3.1622776601683795, 10.0, 31.622776601683793]",
                "epsilons = []",
            ),
            "recipe.epsilons",
        ),
        (
            "effort",
            ch5.replace("effort_weight = 0.05", "effort_weight = -1.0"),
            "recipe.effort_weight",
        ),
        (
            "book_uncertainty",
            format!("{ch5}\n[uncertainty]\nmass = 0.1\n"),
            "uncertainty",
        ),
    ] {
        let (o, out) = design_text(&dir, name, &text);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(field), "{name}: `{field}` not in {err}");
        assert!(!out.exists(), "{name}: no design file on error");
    }
}

fn detector_design(dir: &Path) -> PathBuf {
    design_example(dir, "ch4_fault_detector");
    dir.join("ch4_fault_detector.json")
}

#[test]
fn the_chapter_4_detector_flags_a_stuck_actuator_in_simulate_and_replay() {
    let dir = scratch("ch4");
    let design = detector_design(&dir);
    // Calibration: the same scenario without the fault (onset after the end).
    let scenario = std::fs::read_to_string(example("scenario_fault.toml")).unwrap();
    let calib = dir.join("calib.toml");
    std::fs::write(&calib, scenario.replace("at = \"6 s\"", "at = \"99 s\"")).unwrap();
    let run0 = dir.join("run0");
    ok(&lpvev(&[
        "simulate",
        &s(&calib),
        "--design",
        &s(&design),
        "-o",
        &s(&run0),
        "--quiet",
    ]));
    let m0 = json(&run0.join("metrics.json"));
    let j0 = m0["max_j"].as_f64().unwrap();
    assert!(j0 > 0.0 && m0["first_alarm_s"].is_null(), "{m0}");
    let threshold = 2.0 * j0;
    let run = dir.join("run");
    ok(&lpvev(&[
        "simulate",
        &example("scenario_fault.toml"),
        "--design",
        &s(&design),
        "--threshold",
        &format!("{threshold}"),
        "-o",
        &s(&run),
        "--quiet",
    ]));
    let m = json(&run.join("metrics.json"));
    assert_eq!(m["fault_time_s"].as_f64(), Some(6.0));
    assert_eq!(m["false_alarm"], false, "{m}");
    let delay = m["detection_delay_s"].as_f64().expect("detected");
    assert!((0.0..1.0).contains(&delay), "delay {delay}");
    // Independent of the detector: the stuck actuator stops following the
    // driver's command in the simulator's own trace.
    let trace = std::fs::read_to_string(run.join("trace.csv")).unwrap();
    let mut lines = trace.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (kt, kd, kc, kj) = (k("t_s"), k("delta_rad"), k("delta_cmd_rad"), k("j_rad2ps2"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let gap_after = rows
        .iter()
        .filter(|r| r[kt] > 7.0)
        .map(|r| (r[kd] - r[kc]).abs())
        .fold(0.0f64, f64::max);
    assert!(
        gap_after > 0.03,
        "the fault is active: |δ − δ_cmd| = {gap_after}"
    );
    let j_end = rows.last().unwrap()[kj];
    assert!(
        j_end > 10.0 * threshold,
        "J at the end {j_end} vs J_th {threshold}"
    );
    assert!(run.join("detector.svg").exists() && run.join("detector.png").exists());

    // Replay the simulated trace: alarm within a few samples of simulate's.
    let rep = dir.join("replay");
    ok(&lpvev(&[
        "replay",
        &s(&run.join("trace.csv")),
        "--design",
        &s(&design),
        "--map",
        &example("replay_columns_detector.toml"),
        "--threshold",
        &format!("{threshold}"),
        "-o",
        &s(&rep),
        "--quiet",
    ]));
    let r = json(&rep.join("metrics.json"));
    let ta = r["first_alarm_s"].as_f64().expect("replay alarms");
    let ts = m["first_alarm_s"].as_f64().unwrap();
    assert!((ta - ts).abs() < 0.1, "replay {ta} vs simulate {ts}");
    ok(&lpvev(&["report", &s(&rep), "--quiet"]));
    let html = std::fs::read_to_string(rep.join("report.html")).unwrap();
    assert!(html.contains("Corollary 4.1") && html.contains("<svg"));
}

#[test]
fn detector_error_paths_name_the_problem() {
    let dir = scratch("ch4err");
    let design = detector_design(&dir);
    // A log with the columns of the detector map, fault-free.
    let log = dir.join("log.csv");
    let mut text = String::from("t_s,r_meas_radps,vx_wheel_mps,delta_cmd_rad\n");
    for k in 0..200 {
        text.push_str(&format!("{},0.0,5.0,0.0\n", k as f64 * 0.01));
    }
    std::fs::write(&log, &text).unwrap();
    let base = std::fs::read_to_string(example("replay_columns_detector.toml")).unwrap();
    let map = dir.join("map.toml");
    std::fs::write(&map, &base).unwrap();
    let replay = |args: &[&str], out: &str| {
        let mut v = vec![
            "replay".to_string(),
            s(&log),
            "--design".into(),
            s(&design),
            "-o".into(),
            s(&dir.join(out)),
        ];
        v.extend(args.iter().map(|a| a.to_string()));
        let refs: Vec<&str> = v.iter().map(String::as_str).collect();
        lpvev(&refs)
    };
    // A zero input gives a zero residual and never alarms.
    let o = replay(&["--map", &s(&map), "--threshold", "1e-9", "--quiet"], "r0");
    ok(&o);
    let m = json(&dir.join("r0/metrics.json"));
    assert_eq!(m["max_j"].as_f64(), Some(0.0));
    assert!(m["first_alarm_s"].is_null());

    let o = replay(&["--map", &s(&map), "--threshold", "-1"], "r1");
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--threshold"), "{}", stderr(&o));
    assert!(!dir.join("r1").exists());

    let no_steer = dir.join("nosteer.toml");
    let cut = base.find("[steering]").unwrap();
    std::fs::write(&no_steer, &base[..cut]).unwrap();
    let o = replay(&["--map", &s(&no_steer)], "r2");
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("[steering]"), "{}", stderr(&o));

    let missing = dir.join("missing.toml");
    std::fs::write(&missing, base.replace("delta_cmd_rad", "delta_command")).unwrap();
    let o = replay(&["--map", &s(&missing)], "r3");
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("delta_command"), "{}", stderr(&o));

    // Out-of-order rows name the row.
    let bad_log = dir.join("bad.csv");
    std::fs::write(
        &bad_log,
        "t_s,r_meas_radps,vx_wheel_mps,delta_cmd_rad\n0,0,5,0\n0.02,0,5,0\n0.01,0,5,0\n",
    )
    .unwrap();
    let o = lpvev(&[
        "replay",
        &s(&bad_log),
        "--design",
        &s(&design),
        "--map",
        &s(&map),
        "-o",
        &s(&dir.join("r4")),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("row"), "{}", stderr(&o));

    // Wrong design kind: a chapter-7 design in replay (export runs it,
    // tests/export_book.rs; it refuses a sliding_mode_observer design).
    let (o, ch7) = design_text(
        &dir,
        "ch7",
        &std::fs::read_to_string(example("ch7_input_constrained.toml")).unwrap(),
    );
    ok(&o);
    let o = lpvev(&[
        "replay",
        &s(&log),
        "--design",
        &s(&ch7),
        "--map",
        &s(&map),
        "-o",
        &s(&dir.join("w2")),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("does not apply to a input_constrained design"),
        "{}",
        stderr(&o)
    );
    // ... and the chapter-7 design exports.
    ok(&lpvev(&[
        "export",
        &s(&ch7),
        "--c",
        &s(&dir.join("w3.h")),
        "--quiet",
    ]));
    // A detector with --observer is a usage error.
    let o = lpvev(&[
        "simulate",
        &example("scenario_fault.toml"),
        "--design",
        &s(&design),
        "--observer",
        &s(&design),
        "-o",
        &s(&dir.join("w4")),
    ]);
    assert_eq!(o.status.code(), Some(2));
}

fn find_cc() -> Option<String> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|p| p.join("cc"))
        .find(|p| p.is_file())
        .map(|p| s(&p))
}

#[test]
fn the_exported_detector_header_builds_and_gives_the_gain() {
    let dir = scratch("ch4c");
    let design = detector_design(&dir);
    let header = dir.join("detector.h");
    let module = dir.join("detector.rs");
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&header),
        "--rust",
        &s(&module),
        "--quiet",
    ]));
    let rs = std::fs::read_to_string(&module).unwrap();
    assert!(rs.contains("pub fn gain(vx: f64)") && rs.contains("pub const G2"));
    let Some(cc) = find_cc() else {
        eprintln!("no C compiler: skipping the build");
        return;
    };
    let driver = dir.join("main.c");
    std::fs::write(
        &driver,
        "#include <stdio.h>\n#include \"detector.h\"\n\
         int main(void) {\n  double vx, eta[LPVEV_NV], l[2][1];\n\
         while (scanf(\"%lf\", &vx) == 1) {\n    if (lpvev_weights(vx, eta)) return 3;\n\
         if (lpvev_detector_gain(eta, l)) return 4;\n    printf(\"%.17g %.17g\\n\", l[0][0], l[1][0]);\n  }\n  return 0;\n}\n",
    )
    .unwrap();
    let exe = dir.join("det");
    let o = Command::new(&cc)
        .args(["-std=c99", "-Wall", "-Werror", "-ffp-contract=off", "-o"])
        .arg(&exe)
        .arg(&driver)
        .arg("-lm")
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "cc: {}", stderr(&o));
    let speeds: [f64; 7] = [0.5, 1.0, 2.3, 5.0, 7.7, 10.0, 14.0];
    let mut child = Command::new(&exe)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    {
        use std::io::Write;
        let mut stdin = child.stdin.take().unwrap();
        for v in speeds {
            writeln!(stdin, "{v}").unwrap();
        }
    }
    let out = child.wait_with_output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    // Truth: the bilinear box weights and the 2×2 inverse from the file.
    let d = json(&design);
    let g2: Vec<Mat<f64>> = d["details"]["g2"]
        .as_array()
        .unwrap()
        .iter()
        .map(mat)
        .collect();
    let lt: Vec<Mat<f64>> = d["gains"].as_array().unwrap().iter().map(mat).collect();
    let (lo, hi) = (1.0f64, 10.0f64);
    for (line, &vx) in text.lines().zip(&speeds) {
        let v = vx.clamp(lo, hi);
        let (a, b) = (1.0 / hi, 1.0 / lo);
        let w1 = (1.0 / v - a) / (b - a);
        let w2 = (1.0 / (v * v) - a * a) / (b * b - a * a);
        let eta = [
            (1.0 - w1) * (1.0 - w2),
            w1 * (1.0 - w2),
            (1.0 - w1) * w2,
            w1 * w2,
        ];
        let mut g = Mat::<f64>::zeros(2, 2);
        let mut t = Mat::<f64>::zeros(2, 1);
        for j in 0..4 {
            g += &g2[j] * faer::Scale(eta[j]);
            t += &lt[j] * faer::Scale(eta[j]);
        }
        let det = g[(0, 0)] * g[(1, 1)] - g[(0, 1)] * g[(1, 0)];
        let want = [
            (g[(1, 1)] * t[(0, 0)] - g[(0, 1)] * t[(1, 0)]) / det,
            (g[(0, 0)] * t[(1, 0)] - g[(1, 0)] * t[(0, 0)]) / det,
        ];
        let got: Vec<f64> = line.split(' ').map(|x| x.parse().unwrap()).collect();
        for i in 0..2 {
            assert!(
                (got[i] - want[i]).abs() <= 1e-12 * want[i].abs().max(1.0),
                "vx {vx}: L[{i}] {} vs {}",
                got[i],
                want[i]
            );
        }
    }
    assert_eq!(text.lines().count(), speeds.len());
}
