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
