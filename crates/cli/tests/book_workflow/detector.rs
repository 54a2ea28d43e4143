//! The chapter-4 fault detector: an alarm soon after a stuck steering
//! actuator in simulate and replay, its error paths, and the exported
//! header giving the gain computed from the file's numbers.

use super::*;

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
    // tests/export_book/; it refuses a sliding_mode_observer design).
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
    let g2: Vec<Mat<f64>> = d["g2"].as_array().unwrap().iter().map(mat).collect();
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

/// `L(v̂x) = G₂(α̂)⁻¹ L̃(α̂)` from the file's numbers: the bilinear box
/// weights over `[1, 10]` m/s and the 2×2 inverse written out.
fn file_gain(g2: &[Mat<f64>], lt: &[Mat<f64>], v: f64) -> [f64; 2] {
    let (a, b) = (1.0 / 10.0, 1.0);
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
    [
        (g[(1, 1)] * t[(0, 0)] - g[(0, 1)] * t[(1, 0)]) / det,
        (g[(0, 0)] * t[(1, 0)] - g[(1, 0)] * t[(0, 0)]) / det,
    ]
}

/// docs/theory/ch4.md#tightness: `design --json` of the example prints
/// `gamma_over_true_peak` = the fixed γ over the true band peak of
/// `δ_d → Rₑ`; this test rebuilds the residual system (4.15)–(4.17) by
/// hand from the file's gains and the design model's uncertain plant at
/// 5 speeds × `N₁, m₁ ∈ {−1, 0, 1}` (a subset of the reported grid) and
/// sweeps `|G_d|` on 2001 frequencies of the band (own complex solve): the
/// reported true peak is at least that sweep and within 10⁻³ of it, the
/// ratio is γ over it to 10⁻³, and the least γ and β* in `how` are sound.
#[test]
fn design_json_reports_how_tight_the_detector_bounds_are() {
    use lpvev_lpv::synthesis::fault_detector::FrozenPoint;
    let dir = scratch("ch4t");
    let (d, line) = design_example_json(&dir, "ch4_fault_detector");
    let g2: Vec<Mat<f64>> = d["g2"].as_array().unwrap().iter().map(mat).collect();
    let lt: Vec<Mat<f64>> = d["gains"].as_array().unwrap().iter().map(mat).collect();
    let band = d["band_radps"].as_f64().unwrap();
    let gamma = d["gamma"].as_f64().unwrap();
    let model = lpvev_apps::ch4::design_model();
    let omegas: Vec<f64> = (0..=2000).map(|k| band * k as f64 / 2000.0).collect();
    let mut peak = 0.0f64;
    for vx_hat in [1.0, 3.25, 5.5, 7.75, 10.0] {
        let l = file_gain(&g2, &lt, vx_hat);
        let (an, bn) = model.nominal(vx_hat).unwrap();
        for n1 in [-1.0, 0.0, 1.0] {
            for m1 in [-1.0, 0.0, 1.0] {
                let p = FrozenPoint { vx_hat, n1, m1 };
                let (ap, bp) = model.uncertain_plant(&p).unwrap();
                // ξ = [x; e]: ẋ = A_p x + B_p δ_d,
                // ė = (A_p − Ā) x + (Ā − L C_y) e + (B_p − B̄) δ_d, Rₑ = e₂.
                let a = Mat::from_fn(4, 4, |r, c| match (r < 2, c < 2) {
                    (true, true) => ap[(r, c)],
                    (true, false) => 0.0,
                    (false, true) => ap[(r - 2, c)] - an[(r - 2, c)],
                    (false, false) => an[(r - 2, c - 2)] - if c == 3 { l[r - 2] } else { 0.0 },
                });
                let b = Mat::from_fn(4, 1, |r, _| {
                    if r < 2 {
                        bp[(r, 0)]
                    } else {
                        bp[(r - 2, 0)] - bn[(r - 2, 0)]
                    }
                });
                let c = Mat::from_fn(1, 4, |_, j| if j == 3 { 1.0 } else { 0.0 });
                peak = peak.max(sweep_peak(&a, &b, &c, &omegas));
            }
        }
    }
    let t = &line["tightness"];
    let true_peak = t["true_peak"].as_f64().unwrap();
    let ratio = line["gamma_over_true_peak"].as_f64().unwrap();
    assert!(
        true_peak >= peak * (1.0 - 1e-9) && true_peak <= peak * (1.0 + 1e-3),
        "true peak {true_peak} vs sweep {peak}"
    );
    assert!(
        (ratio - gamma / peak).abs() <= 1e-3 * ratio,
        "{ratio} vs {gamma} / {peak}"
    );
    let how = t["how"].as_str().unwrap();
    assert!(
        how.contains("least γ of Thm 4.6") && how.contains("β*"),
        "{how}"
    );
    assert!(d["certificate"].get("tightness").is_none());
}
