//! `lpvev simulate` with a chapter-7 `input_constrained` design, judged
//! against the same manoeuvre without the controller and against the CSV
//! traces read back here: the yaw-rate error and the sideslip are much
//! smaller with the stack, the commanded moment stays within the design's
//! `u_max`, and the metrics agree with the traces.

use std::path::{Path, PathBuf};

use serde_json::Value;

mod common;
use common::{example, json, lpvev, ok, s, stderr};

/// One named column of a CSV file.
fn column(path: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(path).expect("read csv");
    let mut lines = text.lines();
    let j = lines
        .next()
        .expect("header")
        .split(',')
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    lines
        .map(|l| l.split(',').nth(j).unwrap().parse().unwrap())
        .collect()
}

fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

fn num(m: &Value, key: &str) -> f64 {
    m[key]
        .as_f64()
        .unwrap_or_else(|| panic!("metric {key}: {}", m[key]))
}

#[test]
fn the_input_constrained_stack_beats_the_uncontrolled_car() {
    let dir: PathBuf = std::env::temp_dir().join(format!("lpvev-ch7-run-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let design = dir.join("design_ch7.json");
    ok(&lpvev(&[
        "design",
        &example("ch7_input_constrained.toml"),
        "-o",
        &s(&design),
        "--quiet",
    ]));
    let d = json(&design);
    let run = dir.join("run");
    ok(&lpvev(&[
        "simulate",
        &example("scenario_ch7.toml"),
        "--design",
        &s(&design),
        "-o",
        &s(&run),
        "--quiet",
    ]));
    for f in [
        "trace.csv",
        "baseline.csv",
        "metrics.json",
        "traces.svg",
        "traces.png",
    ] {
        assert!(run.join(f).exists(), "{f} missing");
    }
    let m = json(&run.join("metrics.json"));
    let (trace, base) = (run.join("trace.csv"), run.join("baseline.csv"));

    // The moment bound of the design holds on the commanded moment.
    let u_max = num(&d, "u_max");
    let mz = column(&trace, "mz_cmd_nm");
    assert!(
        peak(&mz) <= u_max * (1.0 + 1e-12),
        "{} > {u_max}",
        peak(&mz)
    );
    assert!(peak(&mz) > 100.0, "the stack acts: {}", peak(&mz));
    // Metrics from the traces.
    let beta = column(&trace, "beta_rad");
    let beta_b = column(&base, "beta_rad");
    assert!((num(&m, "max_abs_beta_rad") - peak(&beta)).abs() < 1e-12);
    assert!((num(&m, "uncontrolled_max_abs_beta_rad") - peak(&beta_b)).abs() < 1e-12);
    assert!((num(&m, "max_abs_mz_nm") - peak(&mz)).abs() < 1e-9);
    let err: Vec<f64> = column(&trace, "r_radps")
        .iter()
        .zip(column(&trace, "r_ref_radps"))
        .map(|(r, rr)| r - rr)
        .collect();
    let e_csv = rms(&err);
    let e_m = num(&m, "rms_yaw_error_radps");
    assert!((e_m - e_csv).abs() < 0.1 * e_csv, "{e_m} vs CSV {e_csv}");
    // Comparative claims against the uncontrolled run.
    assert!(e_m < 0.5 * num(&m, "uncontrolled_rms_yaw_error_radps"));
    assert!(peak(&beta) < 0.5 * peak(&beta_b));
    assert_eq!(m["spun_out"], false);

    // A corrupted vertex gain is exit 2 naming the field.
    let mut bad = d.clone();
    bad["gains"][2][0] = serde_json::json!([1.0]);
    let bad_path = dir.join("bad.json");
    std::fs::write(&bad_path, serde_json::to_string(&bad).unwrap()).unwrap();
    let o = lpvev(&[
        "simulate",
        &example("scenario_ch7.toml"),
        "--design",
        &s(&bad_path),
        "-o",
        &s(&dir.join("bad_run")),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("gains[2]"), "{}", stderr(&o));
    assert!(!dir.join("bad_run").exists());
}

/// `lpvev design --json` of the example prints `gamma_over_true_peak` of
/// γ₂: γ₂ over the corner-plant peak it reports.  Truth written here: the
/// physical bicycles of Table 7.1 (m, I_z at both ends of their ranges,
/// tied as the design's N_m ties them; C_f, C_r at 0.7, 1 and 1.3 of
/// nominal) on 26 speeds of [5, 30] m/s in closed loop with the design
/// file's gains blended by the rectangle's bilinear weights, `|T_wz(jω)|`
/// swept on 400 log-spaced frequencies (2 × 2 inverse by hand): γ₂ bounds
/// them, and so does the reported true peak (the covered set holds them).
#[test]
fn design_json_reports_gamma2_over_its_true_peak() {
    let dir: PathBuf = std::env::temp_dir().join(format!("lpvev-ch7-tight-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let design = dir.join("design_ch7.json");
    let o = lpvev(&[
        "design",
        &example("ch7_input_constrained.toml"),
        "-o",
        &s(&design),
        "--json",
    ]);
    ok(&o);
    let line: Value = String::from_utf8_lossy(&o.stdout)
        .lines()
        .last()
        .and_then(|l| serde_json::from_str(l).ok())
        .expect("a --json line");
    let d = json(&design);
    let k: Vec<[f64; 2]> = (0..4)
        .map(|i| [0, 1].map(|j| d["gains"][i][0][j].as_f64().unwrap()))
        .collect();
    let (lf, lr, cf0, cr0) = (1.0, 1.0, 22_000.0, 25_000.0);
    let (a, b) = (1.0 / 30.0, 1.0 / 5.0);
    let mut peak: f64 = 0.0;
    for i in 0..26 {
        let v = 5.0 + i as f64;
        let (s1, t1) = (
            (1.0 / v - a) / (b - a),
            (1.0 / (v * v) - a * a) / (b * b - a * a),
        );
        let wts = [
            (1.0 - s1) * (1.0 - t1),
            s1 * (1.0 - t1),
            (1.0 - s1) * t1,
            s1 * t1,
        ];
        let kv = [0, 1].map(|j| (0..4).map(|q| wts[q] * k[q][j]).sum::<f64>());
        for (m, iz) in [(900.0, 1200.0), (1200.0, 1600.0)] {
            for f in [0.7, 1.0, 1.3] {
                let (cf, cr) = (cf0 * f, cr0 * f);
                let a11 = -(cf + cr) / (m * v);
                let a12 = -1.0 + (cr * lr - cf * lf) / (m * v * v);
                let a21 = (cr * lr - cf * lf) / iz + kv[0] / iz;
                let a22 = -(cf * lf * lf + cr * lr * lr) / (iz * v) + kv[1] / iz;
                let (b1, b2) = (cf / (m * v), cf * lf / iz);
                for wi in 0..400 {
                    let w = 10f64.powf(-2.0 + 4.0 * wi as f64 / 399.0);
                    // (jωI − A)⁻¹ b = adj(jωI − A) b / det.
                    let (p, q) = ((-a11, w), (-a22, w)); // diagonal entries
                    let det = (p.0 * q.0 - p.1 * q.1 - a12 * a21, p.0 * q.1 + p.1 * q.0);
                    let x1 = (q.0 * b1 + a12 * b2, q.1 * b1);
                    let x2 = (a21 * b1 + p.0 * b2, p.1 * b2);
                    let dn = det.0 * det.0 + det.1 * det.1;
                    let n1 = (x1.0 * x1.0 + x1.1 * x1.1) / dn;
                    let n2 = (x2.0 * x2.0 + x2.1 * x2.1) / dn;
                    peak = peak.max((25.0 * n1 + n2).sqrt());
                }
            }
        }
    }
    let gamma = line["gamma"].as_f64().expect("gamma");
    let ratio = line["gamma_over_true_peak"]
        .as_f64()
        .unwrap_or_else(|| panic!("no gamma_over_true_peak: {line}"));
    let true_peak = line["tightness"]["true_peak"].as_f64().expect("true_peak");
    assert!(
        gamma >= true_peak && true_peak >= peak,
        "γ₂ {gamma}, reported {true_peak}, swept {peak}"
    );
    assert!((ratio - gamma / true_peak).abs() <= 1e-9 * ratio, "{line}");
    assert!(ratio >= 1.0 && gamma / peak > ratio, "{ratio} {peak}");
}
