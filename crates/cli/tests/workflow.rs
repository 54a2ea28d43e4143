//! The design → simulate → report → replay → export → campaign workflow of
//! the `lpvev` binary with the files of `examples/`, judged against truths
//! outside the code under test: the simulator's true sideslip, closed-form
//! 2×2 stability tests of the vertex matrices, a C compiler's build of the
//! exported header, and the full campaign against the union of its shards.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

mod common;
use common::{example, json, lpvev, ok, s, scratch, stderr};

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` missing in {v}"))
}

/// A 2×2 real matrix is Hurwitz iff its trace < 0 and determinant > 0.
fn hurwitz(m: [[f64; 2]; 2]) -> bool {
    m[0][0] + m[1][1] < 0.0 && m[0][0] * m[1][1] - m[0][1] * m[1][0] > 0.0
}

fn mat(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .expect("rows")
        .iter()
        .map(|r| {
            r.as_array()
                .expect("row")
                .iter()
                .map(|x| x.as_f64().expect("number"))
                .collect()
        })
        .collect()
}

/// The observer design of the example, shared by several tests.
fn observer_design(dir: &Path) -> PathBuf {
    let out = dir.join("design_observer.json");
    ok(&lpvev(&[
        "design",
        &example("ch1_observer.toml"),
        "-o",
        &s(&out),
        "--quiet",
    ]));
    out
}

#[test]
fn observer_design_simulate_report_end_to_end() {
    let dir = scratch("observer");
    let design = observer_design(&dir);
    let d = json(&design);
    assert_eq!(d["format"], "lpvev-design/1");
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

/// Rows of a CSV as numbers (header dropped).
fn table(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|x| x.parse::<f64>().expect("number"))
                .collect()
        })
        .collect();
    (header, rows)
}

fn column(h: &[String], name: &str) -> usize {
    h.iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name}"))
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
    std::fs::write(
        dir.join("map_units.toml"),
        "[time]\ncolumn = \"time_ms\"\nunit = \"ms\"\n[yaw_rate]\ncolumn = \"gyro_degps\"\nunit = \"deg/s\"\n\
         [speed]\ncolumn = \"speed_kmh\"\nunit = \"km/h\"\n[steering]\ncolumn = \"handwheel_deg\"\nunit = \"deg\"\nhand_wheel_ratio = 18.0\n\
         [reference]\nsideslip = { column = \"beta_true_deg\", unit = \"deg\" }\n",
    )
    .unwrap();
    let replay2 = dir.join("run_units");
    ok(&lpvev(&[
        "replay",
        &s(&dir.join("log_units.csv")),
        "--design",
        &s(&design),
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

    // Export: the C step reproduces the Rust runtime step on the recorded input.
    let header = dir.join("design.h");
    let module = dir.join("design.rs");
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&header),
        "--rust",
        &s(&module),
        "--quiet",
    ]));
    let rust = std::fs::read_to_string(&module).unwrap();
    let d = json(&design);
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
    compile_rust_module(&dir, &module);
    let Some(cc) = find_cc() else {
        eprintln!("SKIPPED: no `cc` on PATH, the exported C header was not compiled");
        let _ = std::fs::remove_dir_all(&dir);
        return;
    };
    compare_c_step(&cc, &dir, &header, &d, &a, &h1);
    let _ = std::fs::remove_dir_all(&dir);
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

fn find_cc() -> Option<String> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|p| p.join("cc"))
        .find(|p| p.is_file())
        .map(|p| s(&p))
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

#[test]
fn campaign_shards_union_equals_the_full_run() {
    let dir = scratch("campaign");
    let design = observer_design(&dir);
    let full = dir.join("full");
    ok(&lpvev(&[
        "campaign",
        &example("campaign.toml"),
        "--design",
        &s(&design),
        "-o",
        &s(&full),
        "--quiet",
    ]));
    let lines = |p: &Path| -> Vec<String> {
        std::fs::read_to_string(p.join("results.jsonl"))
            .unwrap()
            .lines()
            .map(String::from)
            .collect()
    };
    let all = lines(&full);
    assert_eq!(all.len(), 3 * 2 * 2 * 2);
    // One thread gives the same lines as the default pool.
    let single = dir.join("single");
    let o = Command::new(env!("CARGO_BIN_EXE_lpvev"))
        .args([
            "campaign",
            &example("campaign.toml"),
            "--design",
            &s(&design),
            "-o",
            &s(&single),
            "--quiet",
        ])
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .expect("runs");
    ok(&o);
    assert_eq!(lines(&single), all, "independent of the thread count");
    let mut union = Vec::new();
    for i in 1..=3 {
        let out = dir.join(format!("shard{i}"));
        ok(&lpvev(&[
            "campaign",
            &example("campaign.toml"),
            "--design",
            &s(&design),
            "--shard",
            &format!("{i}/3"),
            "-o",
            &s(&out),
            "--quiet",
        ]));
        union.extend(lines(&out));
    }
    let case = |l: &String| {
        serde_json::from_str::<Value>(l).unwrap()["case"]
            .as_u64()
            .unwrap()
    };
    union.sort_by_key(case);
    assert_eq!(union, all, "union of the shards == full run, byte for byte");
    let summary = json(&full.join("summary.json"));
    assert_eq!(num(&summary, "failed"), 0.0);
    assert!(full.join("summary.svg").exists() && full.join("summary.png").exists());
    // Heavier vehicles (mass × 1.2) are a model mismatch for the observer:
    // the error grows on average — a property of the physics, not of the code.
    let rows: Vec<Value> = all
        .iter()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let mean = |k: f64| {
        let v: Vec<f64> = rows
            .iter()
            .filter(|r| r["mass_scale"].as_f64() == Some(k))
            .map(|r| num(&r["metrics"], "beta_error_rms_rad"))
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    assert!(mean(1.2) > mean(1.0), "{} vs {}", mean(1.2), mean(1.0));
    ok(&lpvev(&["report", &s(&full), "--quiet"]));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs a failing command: exit 2, the message pieces on stderr, nothing
/// on stdout, and `out` not created.
fn fails_with(args: &[&str], out: &Path, pieces: &[&str]) {
    let o = lpvev(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert!(
        o.stdout.is_empty(),
        "stdout: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    for p in pieces {
        assert!(err.contains(p), "`{p}` not in: {err}");
    }
    assert!(!out.exists(), "{} was created", out.display());
    let parent = out.parent().unwrap();
    let leftovers: Vec<_> = std::fs::read_dir(parent)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("partial"))
        .collect();
    assert!(leftovers.is_empty(), "staging left behind: {leftovers:?}");
}

#[test]
fn bad_spec_values_and_unknown_fields_are_exit_2_naming_file_field_value() {
    let dir = scratch("badspec");
    let base = std::fs::read_to_string(example("ch1_observer.toml")).unwrap();
    let out = dir.join("design.json");
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "v_max = \"60 km/h\"",
            "v_max = \"5 km/h\"",
            &["scheduling.v_max", "\"5 km/h\"", "must be >"],
        ),
        (
            "v_max = \"60 km/h\"",
            "v_max = \"60 mph\"",
            &["scheduling.v_max", "mph", "km/h"],
        ),
        (
            "preset = \"egv_ch2\"",
            "preset = \"egv_ch2\"\ncolour = \"red\"",
            &["unknown field `colour`"],
        ),
        (
            "kind = \"observer\"",
            "kind = \"observer\"\ngain = 3",
            &["unknown field `gain`"],
        ),
        ("kind = \"observer\"", "kind = \"kalman\"", &["kalman"]),
        (
            "cornering_stiffness = \"20 %\"",
            "cornering_stiffness = 1.5",
            &["uncertainty.cornering_stiffness", "1.5"],
        ),
        (
            "grid_points = 101",
            "grid_points = 1",
            &["options.grid_points", "1"],
        ),
        (
            "polytope = \"chord\"",
            "polytope = \"hexagon\"",
            &["hexagon"],
        ),
    ];
    for (i, (from, to, pieces)) in cases.iter().enumerate() {
        assert!(base.contains(from));
        let spec = dir.join(format!("bad{i}.toml"));
        std::fs::write(&spec, base.replace(from, to)).unwrap();
        let mut all = pieces.to_vec();
        let name = format!("bad{i}.toml");
        all.push(&name);
        fails_with(&["design", &s(&spec), "-o", &s(&out)], &out, &all);
    }
    // A scenario with a bad value: no run folder.
    let design = observer_design(&dir);
    let scen = std::fs::read_to_string(example("scenario_sine.toml")).unwrap();
    let bad = dir.join("bad_scenario.toml");
    std::fs::write(&bad, scen.replace("mu = 0.9", "mu = 3.0")).unwrap();
    let run = dir.join("run");
    fails_with(
        &[
            "simulate",
            &s(&bad),
            "--design",
            &s(&design),
            "-o",
            &s(&run),
        ],
        &run,
        &["bad_scenario.toml", "road.mu", "3"],
    );
    std::fs::write(
        &bad,
        scen.replace("speed = \"36 km/h\"", "speed = \"fast\""),
    )
    .unwrap();
    fails_with(
        &[
            "simulate",
            &s(&bad),
            "--design",
            &s(&design),
            "-o",
            &s(&run),
        ],
        &run,
        &["manoeuvre.speed", "\"fast\""],
    );
    std::fs::write(&bad, scen.replace("value = 0.7", "value = 1.7")).unwrap();
    fails_with(
        &[
            "simulate",
            &s(&bad),
            "--design",
            &s(&design),
            "-o",
            &s(&run),
        ],
        &run,
        &["faults[0].value", "1.7"],
    );
    // Campaign: a bad shard and a bad sweep value.
    let camp = dir.join("camp");
    fails_with(
        &[
            "campaign",
            &example("campaign.toml"),
            "--design",
            &s(&design),
            "--shard",
            "4/3",
            "-o",
            &s(&camp),
        ],
        &camp,
        &["4/3"],
    );
    let c = std::fs::read_to_string(example("campaign.toml")).unwrap();
    let badc = dir.join("bad_campaign.toml");
    std::fs::write(
        &badc,
        c.replace("scenario_sine.toml", &example("scenario_sine.toml"))
            .replace("mu = [0.5, 0.9]", "mu = [0.5, -1]"),
    )
    .unwrap();
    fails_with(
        &[
            "campaign",
            &s(&badc),
            "--design",
            &s(&design),
            "-o",
            &s(&camp),
        ],
        &camp,
        &["sweep.mu[1]", "-1"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_logs_are_exit_2_with_the_row_and_no_output_folder() {
    let dir = scratch("badlog");
    let design = observer_design(&dir);
    let map = example("replay_columns.toml");
    let header = "t_s,r_meas_radps,vx_wheel_mps,delta_sw_meas_rad,beta_rad,r_radps\n";
    let good_row = |t: f64| format!("{t},0.01,10,0.02,0.001,0.01\n");
    let mut rows: Vec<String> = (0..20).map(|k| good_row(k as f64 * 0.01)).collect();
    let out = dir.join("run");
    let write = |name: &str, rows: &[String], header: &str| {
        let p = dir.join(name);
        std::fs::write(&p, format!("{header}{}", rows.concat())).unwrap();
        s(&p)
    };
    // A good log replays.
    let good = write("good.csv", &rows, header);
    ok(&lpvev(&[
        "replay",
        &good,
        "--design",
        &s(&design),
        "--map",
        &map,
        "-o",
        &s(&out),
        "--quiet",
    ]));
    std::fs::remove_dir_all(&out).unwrap();
    // Missing column.
    let p = write(
        "missing.csv",
        &rows,
        &header.replace("vx_wheel_mps", "speed"),
    );
    fails_with(
        &[
            "replay",
            &p,
            "--design",
            &s(&design),
            "--map",
            &map,
            "-o",
            &s(&out),
        ],
        &out,
        &["missing.csv", "vx_wheel_mps", "speed"],
    );
    // Non-numeric value on data row 7 (line 8).
    rows[6] = "0.06,0.01,ten,0.02,0.001,0.01\n".into();
    let p = write("text.csv", &rows, header);
    fails_with(
        &[
            "replay",
            &p,
            "--design",
            &s(&design),
            "--map",
            &map,
            "-o",
            &s(&out),
        ],
        &out,
        &["text.csv", "row 7", "line 8", "`ten`", "vx_wheel_mps"],
    );
    // Out-of-order time on data row 12.
    rows[6] = good_row(0.06);
    rows[11] = good_row(0.05);
    let p = write("order.csv", &rows, header);
    fails_with(
        &[
            "replay",
            &p,
            "--design",
            &s(&design),
            "--map",
            &map,
            "-o",
            &s(&out),
        ],
        &out,
        &["order.csv", "row 12", "increasing"],
    );
    // A state-feedback design cannot be replayed as an observer.
    let sf = dir.join("sf.json");
    ok(&lpvev(&[
        "design",
        &example("ch1_state_feedback.toml"),
        "-o",
        &s(&sf),
        "--quiet",
    ]));
    fails_with(
        &[
            "replay",
            &good,
            "--design",
            &s(&sf),
            "--map",
            &map,
            "-o",
            &s(&out),
        ],
        &out,
        &["not an observer"],
    );
    // A corrupted design file names the field.
    let text = std::fs::read_to_string(&design)
        .unwrap()
        .replace("\"lpvev-design/1\"", "\"lpvev-design/9\"");
    let bad_design = dir.join("bad_design.json");
    std::fs::write(&bad_design, text).unwrap();
    fails_with(
        &[
            "replay",
            &good,
            "--design",
            &s(&bad_design),
            "--map",
            &map,
            "-o",
            &s(&out),
        ],
        &out,
        &["bad_design.json", "format", "lpvev-design/9"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_infeasible_design_is_exit_1_and_writes_nothing() {
    let dir = scratch("infeasible");
    let base = std::fs::read_to_string(example("ch1_observer.toml")).unwrap();
    // Error poles in a disk of the right half plane (|s − 100| < 1) contradict
    // the bounded-real part of the theorem (A − LC Hurwitz): infeasible for
    // every gain.  (A fast decay rate is not: with C = [0 1] observable, a
    // large L places the error poles anywhere.)
    let spec = dir.join("unstable_region.toml");
    std::fs::write(
        &spec,
        format!("{base}\n[options.pole_region]\ndisk_center = 100.0\ndisk_radius = 1.0\n"),
    )
    .unwrap();
    let out = dir.join("design.json");
    let o = lpvev(&["design", &s(&spec), "-o", &s(&out)]);
    assert_eq!(o.status.code(), Some(1), "stderr: {}", stderr(&o));
    assert!(stderr(&o).contains("design failed"), "{}", stderr(&o));
    assert!(!out.exists());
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

#[test]
fn campaign_delay_axis_streams_json_lines_and_quiet_silences_everything() {
    let dir = scratch("delay");
    let design = dir.join("design_observer.json");
    // Off a terminal and without --quiet: a text summary on stdout, no progress on stderr.
    let o = lpvev(&["design", &example("ch1_observer.toml"), "-o", &s(&design)]);
    ok(&o);
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
    assert!(!o.stdout.is_empty());
    let out = dir.join("run");
    let o = lpvev(&[
        "campaign",
        &example("campaign_delay.toml"),
        "--design",
        &s(&design),
        "--jsonl",
        "-o",
        &s(&out),
    ]);
    ok(&o);
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
    let mut streamed: Vec<Value> = String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).expect("every stdout line is JSON"))
        .collect();
    let file: Vec<Value> = std::fs::read_to_string(out.join("results.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(file.len(), 4);
    let cases: Vec<u64> = file.iter().map(|l| l["case"].as_u64().unwrap()).collect();
    assert_eq!(cases, vec![0, 1, 2, 3], "the file is in case order");
    streamed.sort_by_key(|l| l["case"].as_u64());
    assert_eq!(streamed, file, "the stream holds the same lines");
    let delays: Vec<f64> = file.iter().map(|l| num(l, "delay_s")).collect();
    assert_eq!(delays, vec![0.0, 0.0, 0.1, 0.1]);
    // The observer sees the yaw rate 100 ms late: its estimate of the
    // current sideslip gets worse (physics of the stale data, seed by seed).
    for k in 0..2 {
        let (fresh, stale) = (
            num(&file[k]["metrics"], "beta_error_rms_rad"),
            num(&file[k + 2]["metrics"], "beta_error_rms_rad"),
        );
        assert!(stale > 1.2 * fresh, "seed {k}: {stale} vs {fresh}");
    }
    // --quiet: nothing on stdout or stderr.
    let q = dir.join("quiet");
    let o = lpvev(&[
        "campaign",
        &example("campaign_delay.toml"),
        "--design",
        &s(&design),
        "--shard",
        "1/2",
        "-o",
        &s(&q),
        "--quiet",
    ]);
    ok(&o);
    assert!(o.stdout.is_empty() && o.stderr.is_empty(), "{}", stderr(&o));
    let o = lpvev(&[
        "design",
        &example("ch1_observer.toml"),
        "-o",
        &s(&dir.join("d2.json")),
        "--quiet",
    ]);
    ok(&o);
    assert!(o.stdout.is_empty() && o.stderr.is_empty(), "{}", stderr(&o));
    // --json and --jsonl exclude each other; a delay axis needs a channel.
    let o = lpvev(&[
        "campaign",
        &example("campaign_delay.toml"),
        "--design",
        &s(&design),
        "--json",
        "--jsonl",
        "-o",
        &s(&dir.join("x")),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let c = std::fs::read_to_string(example("campaign_delay.toml")).unwrap();
    let bad = dir.join("no_channel.toml");
    let cut = c.find("[channel]").unwrap();
    std::fs::write(
        &bad,
        c[..cut].replace("scenario_sine.toml", &example("scenario_sine.toml")),
    )
    .unwrap();
    let x = dir.join("x");
    fails_with(
        &["campaign", &s(&bad), "--design", &s(&design), "-o", &s(&x)],
        &x,
        &["scenario_sine.toml", "sweep.delay", "[channel]"],
    );
    std::fs::write(
        &bad,
        c.replace("scenario_sine.toml", &example("scenario_sine.toml"))
            .replace("delay = \"30 ms\"", "delay = \"30 ms\"\ndropout = 2.0"),
    )
    .unwrap();
    fails_with(
        &["campaign", &s(&bad), "--design", &s(&design), "-o", &s(&x)],
        &x,
        &["no_channel.toml", "channel.dropout", "2"],
    );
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
