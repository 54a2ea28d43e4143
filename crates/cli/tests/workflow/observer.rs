//! The chapter-1 observer: design, simulation and report; replay of the
//! simulated log, also in other units; export to C and Rust, the C step
//! compared with the `lpvev-rt` step on the replayed rows.

use super::*;

#[test]
fn observer_design_simulate_report_end_to_end() {
    let dir = scratch("observer");
    let design = observer_design(&dir);
    let d = json(&design);
    assert_eq!(d["format"], "lpvev-design/2");
    assert_eq!(d["certificate"]["holds"], true);
    assert!(num(&d["certificate"], "lmi_margin") > 0.0);
    let gamma = num(&d, "gamma");
    assert!(gamma > 0.0 && num(&d["certificate"], "grid_worst_hinf") <= gamma * (1.0 + 1e-6));
    assert_eq!(d["certificate"]["robustness"]["holds"], true);
    // Independent check: every vertex error matrix A_j − L_j C_j is Hurwitz
    // (the diagonal LMIs Σⱼⱼ ≺ 0 imply it).
    for (v, l) in d["vertices"]
        .as_array()
        .unwrap()
        .iter()
        .zip(d["gains"].as_array().unwrap())
    {
        let (a, c, l) = (mat(&v["a"]), mat(&v["c"]), mat(l));
        let ae = [
            [a[0][0] - l[0][0] * c[0][0], a[0][1] - l[0][0] * c[0][1]],
            [a[1][0] - l[1][0] * c[0][0], a[1][1] - l[1][0] * c[0][1]],
        ];
        assert!(hurwitz(ae), "{ae:?}");
    }

    let run = dir.join("run_sim");
    let o = lpvev(&[
        "simulate",
        &example("scenario_sine.toml"),
        "--design",
        &s(&design),
        "-o",
        &s(&run),
        "--json",
    ]);
    ok(&o);
    // --json: exactly one JSON object on stdout, nothing else.
    let printed: Value = serde_json::from_slice(&o.stdout).expect("one JSON object on stdout");
    assert!(
        o.stderr.is_empty(),
        "no progress output when stderr is not a terminal: {}",
        stderr(&o)
    );
    assert!(printed["beta_error_rms_rad"].is_number());
    for f in [
        "trace.csv",
        "metrics.json",
        "design.json",
        "scenario.toml",
        "traces.svg",
        "traces.png",
        "run.json",
    ] {
        assert!(run.join(f).exists(), "{f} missing");
    }
    let m = json(&run.join("metrics.json"));
    // The estimate beats the trivial estimate β̂ = 0 by far: the error RMS is
    // below half of the RMS of the simulator's true sideslip.
    assert!(
        num(&m, "beta_error_rms_rad") < 0.5 * num(&m, "beta_rms_rad"),
        "{m}"
    );
    assert_eq!(num(&m, "rt_errors"), 0.0);
    assert_eq!(m["spun_out"], false);

    ok(&lpvev(&["report", &s(&run), "--quiet"]));
    let html = std::fs::read_to_string(run.join("report.html")).expect("report");
    assert!(html.contains("<svg") && html.contains("γ*") && html.contains("holds"));
    assert!(html.contains("beta_error_rms_rad") && html.contains("Thm 1.5"));
    assert!(
        !html.contains("src=") && !html.contains("href="),
        "self-contained"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn replay_of_a_simulated_log_with_unit_conversion_and_export_to_c() {
    let dir = scratch("replay");
    let design = observer_design(&dir);
    let run = dir.join("run_sim");
    ok(&lpvev(&[
        "simulate",
        &example("scenario_sine.toml"),
        "--design",
        &s(&design),
        "-o",
        &s(&run),
        "--quiet",
    ]));
    let replay = dir.join("run_replay");
    ok(&lpvev(&[
        "replay",
        &s(&run.join("trace.csv")),
        "--design",
        &s(&design),
        "--map",
        &example("replay_columns.toml"),
        "-o",
        &s(&replay),
        "--quiet",
    ]));
    let m = json(&replay.join("metrics.json"));
    let sim = json(&run.join("metrics.json"));
    // Against the simulator's true β: the replayed estimate tracks it, about
    // as well as the observer running inside the simulation (100 Hz log
    // instead of 1 kHz samples).
    let e = num(&m, "beta_error_rms_rad");
    assert!(e < 0.5 * num(&m, "beta_ref_rms_rad"), "{m}");
    assert!(
        e < 2.0 * num(&sim, "beta_error_rms_rad") + 1e-4,
        "{m} vs {sim}"
    );

    let (h1, a) = replay_in_other_units(&dir, &run, &design, &replay);
    export_matches_the_replay(&dir, &design, &a, &h1);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The column map of the log in other units.
const UNITS_MAP: &str = "[time]\ncolumn = \"time_ms\"\nunit = \"ms\"\n[yaw_rate]\ncolumn = \"gyro_degps\"\nunit = \"deg/s\"\n\
         [speed]\ncolumn = \"speed_kmh\"\nunit = \"km/h\"\n[steering]\ncolumn = \"handwheel_deg\"\nunit = \"deg\"\nhand_wheel_ratio = 18.0\n\
         [reference]\nsideslip = { column = \"beta_true_deg\", unit = \"deg\" }\n";

/// The same log in deg/s, km/h, ms and hand-wheel degrees replays to the
/// same estimates; returns the replayed rows of the SI log with their header.
fn replay_in_other_units(
    dir: &Path,
    run: &Path,
    design: &Path,
    replay: &Path,
) -> (Vec<String>, Vec<Vec<f64>>) {
    // The same log in deg/s, km/h, ms and hand-wheel degrees gives the same estimates.
    let (h, rows) = table(&std::fs::read_to_string(run.join("trace.csv")).unwrap());
    let (t, r, vx, dsw, beta) = (
        column(&h, "t_s"),
        column(&h, "r_meas_radps"),
        column(&h, "vx_wheel_mps"),
        column(&h, "delta_sw_meas_rad"),
        column(&h, "beta_rad"),
    );
    let mut log = String::from("time_ms,gyro_degps,speed_kmh,handwheel_deg,beta_true_deg\n");
    for row in &rows {
        log.push_str(&format!(
            "{},{},{},{},{}\n",
            row[t] * 1e3,
            row[r].to_degrees(),
            row[vx] * 3.6,
            row[dsw].to_degrees(),
            row[beta].to_degrees()
        ));
    }
    std::fs::write(dir.join("log_units.csv"), log).unwrap();
    std::fs::write(dir.join("map_units.toml"), UNITS_MAP).unwrap();
    let replay2 = dir.join("run_units");
    ok(&lpvev(&[
        "replay",
        &s(&dir.join("log_units.csv")),
        "--design",
        &s(design),
        "--map",
        &s(&dir.join("map_units.toml")),
        "-o",
        &s(&replay2),
        "--quiet",
    ]));
    let (h1, a) = table(&std::fs::read_to_string(replay.join("replay.csv")).unwrap());
    let (h2, b) = table(&std::fs::read_to_string(replay2.join("replay.csv")).unwrap());
    let (k1, k2) = (column(&h1, "beta_hat_rad"), column(&h2, "beta_hat_rad"));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!(
            (x[k1] - y[k2]).abs() < 1e-9 * (1.0 + x[k1].abs()),
            "{} vs {}",
            x[k1],
            y[k2]
        );
    }

    (h1, a)
}

/// The exported Rust module holds the gains and type-checks; the exported
/// C step reproduces the Rust runtime step on the replayed rows.
fn export_matches_the_replay(dir: &Path, design: &Path, a: &[Vec<f64>], h1: &[String]) {
    // Export: the C step reproduces the Rust runtime step on the recorded input.
    let header = dir.join("design.h");
    let module = dir.join("design.rs");
    ok(&lpvev(&[
        "export",
        &s(design),
        "--c",
        &s(&header),
        "--rust",
        &s(&module),
        "--quiet",
    ]));
    let rust = std::fs::read_to_string(&module).unwrap();
    let d = json(design);
    for g in d["gains"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|m| mat(m).into_iter().flatten())
    {
        assert!(
            rust.contains(&format!("{g:?}")),
            "gain {g:?} not in the Rust module"
        );
    }
    compile_rust_module(dir, &module);
    let Some(cc) = find_cc() else {
        eprintln!("SKIPPED: no `cc` on PATH, the exported C header was not compiled");
        return;
    };
    compare_c_step(&cc, dir, &header, &d, a, h1);
}

/// The exported step is explicit Euler (`Form::Euler`); `replay` steps the
/// observer exactly (ZOH), so the C step is compared with the `lpvev-rt`
/// Euler step run here on the replayed rows, each row's inputs held over
/// `⌈Δt/1 ms⌉` equal substeps: per row `(h, substeps, x̂ before the row)`.
fn euler_reference(d: &Value, rows: &[Vec<f64>], h: &[String]) -> Vec<(f64, usize, [f64; 2])> {
    use lpvev_rt::observer::{Form, Observer, ObserverData};
    assert_eq!(d["scheduling"]["polytope"], "chord");
    let fix = |v: &Value| -> Vec<Vec<f64>> { mat(v) };
    let verts = d["vertices"].as_array().unwrap();
    let gains = d["gains"].as_array().unwrap();
    let m22 = |m: Vec<Vec<f64>>| [[m[0][0], m[0][1]], [m[1][0], m[1][1]]];
    let data = ObserverData::<f64, 2, 2, 1, 3> {
        a: core::array::from_fn(|j| m22(fix(&verts[j]["a"]))),
        b: core::array::from_fn(|j| m22(fix(&verts[j]["b"]))),
        c: core::array::from_fn(|j| {
            let c = fix(&verts[j]["c"]);
            [[c[0][0], c[0][1]]]
        }),
        l: core::array::from_fn(|j| {
            let l = fix(&gains[j]);
            [[l[0][0]], [l[1][0]]]
        }),
        form: Form::Euler { h: 1e-3 },
    };
    let w = lpvev_rt::weights::ChordWeights::new(
        num(&d["scheduling"], "v_min_mps"),
        num(&d["scheduling"], "v_max_mps"),
    )
    .unwrap();
    let (kt, kv, km, kd, kr) = (
        column(h, "t_s"),
        column(h, "vx_mps"),
        column(h, "mz_nm"),
        column(h, "delta_rad"),
        column(h, "r_meas_radps"),
    );
    let mut x = [0.0; 2];
    let mut out = Vec::with_capacity(rows.len());
    for (i, r) in rows.iter().enumerate() {
        let (step, n) = if i + 1 < rows.len() {
            let dt = rows[i + 1][kt] - r[kt];
            let n = ((dt / 1e-3) * (1.0 - 1e-9)).ceil().max(1.0) as usize;
            (dt / n as f64, n)
        } else {
            (0.0, 0)
        };
        out.push((step, n, x));
        if n > 0 {
            let mut o = Observer::new(
                ObserverData {
                    form: Form::Euler { h: step },
                    ..data
                },
                x,
            )
            .unwrap();
            let eta = w.weights(r[kv]).unwrap();
            for _ in 0..n {
                o.step(&eta, &[r[km], r[kd]], &[r[kr]]).unwrap();
            }
            x = *o.state();
        }
    }
    out
}

/// Type-checks the exported Rust module against the `lpvev-rt` library the
/// binary was built with (skipped with a message when it cannot be found).
fn compile_rust_module(dir: &Path, module: &Path) {
    let deps = Path::new(env!("CARGO_BIN_EXE_lpvev"))
        .parent()
        .unwrap()
        .join("deps");
    let rlib = std::fs::read_dir(&deps).ok().and_then(|entries| {
        entries
            .filter_map(|e| e.ok())
            .filter(|e| {
                let n = e.file_name().to_string_lossy().into_owned();
                n.starts_with("liblpvev_rt-") && n.ends_with(".rlib")
            })
            .max_by_key(|e| e.metadata().and_then(|m| m.modified()).ok())
            .map(|e| e.path())
    });
    let Some(rlib) = rlib else {
        eprintln!("SKIPPED: no lpvev_rt rlib next to the binary, the Rust module was not compiled");
        return;
    };
    let out = Command::new("rustc")
        .args([
            "--edition",
            "2021",
            "--crate-type",
            "lib",
            "--emit",
            "metadata",
            "-D",
            "warnings",
            "-o",
        ])
        .arg(dir.join("design.rmeta"))
        .arg("-L")
        .arg(format!("dependency={}", deps.display()))
        .arg("--extern")
        .arg(format!("lpvev_rt={}", rlib.display()))
        .arg(module)
        .output();
    match out {
        Ok(o) => assert!(
            o.status.success(),
            "the exported Rust module does not compile: {}",
            stderr(&o)
        ),
        Err(e) => eprintln!("SKIPPED: rustc not runnable ({e}), the Rust module was not compiled"),
    }
}

const DRIVER: &str = r#"
#include <stdio.h>
#include "design.h"
/* stdin: one line per row "vx mz delta r h steps"; stdout: xhat before the row. */
int main(void) {
    double xhat[LPVEV_NX] = {0.0, 0.0};
    double vx, mz, delta, r, h, nu[LPVEV_NY], eta[LPVEV_NV];
    int steps, k;
    while (scanf("%lf %lf %lf %lf %lf %d", &vx, &mz, &delta, &r, &h, &steps) == 6) {
        printf("%.17g %.17g\n", xhat[0], xhat[1]);
        for (k = 0; k < steps; ++k) {
            double u[LPVEV_NU] = {mz, delta}, y[LPVEV_NY] = {r};
            if (lpvev_weights(vx, eta) != 0) return 3;
            if (lpvev_observer_step(xhat, eta, u, y, h, nu) != 0) return 4;
        }
    }
    return 0;
}
"#;

fn compare_c_step(cc: &str, dir: &Path, header: &Path, d: &Value, rows: &[Vec<f64>], h: &[String]) {
    let reference = euler_reference(d, rows, h);
    assert!(header.exists());
    std::fs::write(dir.join("driver.c"), DRIVER).unwrap();
    let exe = dir.join("driver");
    let build = Command::new(cc)
        .args([
            "-std=c99",
            "-Wall",
            "-Werror",
            "-O2",
            "-o",
            &s(&exe),
            &s(&dir.join("driver.c")),
            "-lm",
        ])
        .current_dir(dir)
        .output()
        .expect("cc runs");
    assert!(build.status.success(), "cc failed: {}", stderr(&build));
    let cols: Vec<usize> = ["vx_mps", "mz_nm", "delta_rad", "r_meas_radps"]
        .iter()
        .map(|c| column(h, c))
        .collect();
    let mut input = String::new();
    for (r, (step, n, _)) in rows.iter().zip(&reference) {
        input.push_str(&format!(
            "{:?} {:?} {:?} {:?} {:?} {}\n",
            r[cols[0]], r[cols[1]], r[cols[2]], r[cols[3]], step, n
        ));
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
    let mut worst: f64 = 0.0;
    for (line, (_, _, x)) in text.lines().zip(&reference) {
        let v: Vec<f64> = line.split(' ').map(|x| x.parse().unwrap()).collect();
        for (c, rust) in [(v[0], x[0]), (v[1], x[1])] {
            let err = (c - rust).abs() / (1.0 + rust.abs());
            worst = worst.max(err);
            assert!(err <= 1e-12, "C {c:e} vs Rust {rust:e} at row {n}");
        }
        n += 1;
    }
    assert_eq!(n, rows.len(), "one output line per row");
    assert!(
        reference.iter().any(|r| r.2[0].abs() > 1e-4),
        "the input excites the observer"
    );
    eprintln!("C step vs Rust step: {n} rows, worst relative difference {worst:e}");
}

/// `design --json` of the example observer prints `gamma_over_true_peak`
/// equal to γ* over a sweep written here: the error systems
/// `(A(η) − L(η) C(η), E(η), I)` rebuilt from the file's vertices and
/// gains with the chord weights by hand, `σ̄` on a log grid, on every
/// tenth speed of the 401-point true-peak grid (docs/theory/ch1.md#tightness).
#[test]
fn design_json_reports_gamma_over_the_true_peak_of_a_rebuilt_sweep() {
    let dir = scratch("observer_tightness");
    let (line, d) = design_with_json("ch1_observer.toml", &dir.join("design.json"));
    let (lo, hi) = (
        num(&d["scheduling"], "v_min_mps"),
        num(&d["scheduling"], "v_max_mps"),
    );
    let verts: Vec<&Value> = d["vertices"].as_array().unwrap().iter().collect();
    let gains: Vec<Vec<Vec<f64>>> = d["gains"].as_array().unwrap().iter().map(mat).collect();
    let freqs = log_freqs();
    let mut peak: f64 = 0.0;
    for k in 0..=40 {
        let vx = lo + (hi - lo) * k as f64 / 40.0;
        let eta = chord_weights(vx, lo, hi);
        let bl = |f: &dyn Fn(usize) -> f64| (0..3).map(|j| eta[j] * f(j)).sum::<f64>();
        let a: [[f64; 2]; 2] =
            core::array::from_fn(|r| core::array::from_fn(|c| bl(&|j| mat(&verts[j]["a"])[r][c])));
        let cy = [0, 1].map(|c| bl(&|j| mat(&verts[j]["c"])[0][c]));
        let l = [0, 1].map(|r| bl(&|j| gains[j][r][0]));
        // The steering column of B = [B₁ E] (steering known).
        let e = [0, 1].map(|r| bl(&|j| mat(&verts[j]["b"])[r][1]));
        let m: [[f64; 2]; 2] =
            core::array::from_fn(|r| core::array::from_fn(|c| a[r][c] - l[r] * cy[c]));
        peak = peak.max(sigma_peak(m, e, &[[1.0, 0.0], [0.0, 1.0]], &freqs));
    }
    let gamma = num(&d, "gamma");
    agrees_with_sweep(&line, gamma, peak);
    // The [uncertainty] corners are reported beside the ratio, not in it.
    let how = line["tightness"]["how"].as_str().unwrap();
    assert!(how.contains("[uncertainty] corners"), "{how}");
    assert!(
        d["certificate"].get("tightness").is_none(),
        "not in the file"
    );
}
