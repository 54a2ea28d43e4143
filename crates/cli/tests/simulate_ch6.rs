//! `lpvev simulate` with a chapter-6 `delayed_feedback` design, judged
//! against truths outside the code under test:
//!
//! * the scenario's channel bounds the data age (30 ms delay + 4 drops ×
//!   2.5 ms + one period), and the run really is delayed;
//! * the book's controller keeps the car in the lane, stable and settled
//!   (final offset near zero), better than the driver alone;
//! * on the τ = 0 run, the logged command is `sat(K x)` recomputed here
//!   from the gain in design.json and the simulator's logged state;
//! * every metric agrees with the CSV traces recomputed here;
//! * a constant delay well below / above the delay margin predicted by
//!   the linear model with tyre relaxation (`ch6::design::relaxation_delay_margin`)
//!   is judged stable / unstable;
//! * error paths: a corrupted gain, an open-loop manoeuvre.

use std::path::{Path, PathBuf};
use std::process::Output;

use serde_json::Value;

mod common;
use common::{example, json, lpvev, ok, s, scratch, stderr};

/// A CSV file as named columns.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Csv {
    fn read(path: &Path) -> Csv {
        let text = std::fs::read_to_string(path).expect("read csv");
        let mut lines = text.lines();
        let header = lines
            .next()
            .expect("header")
            .split(',')
            .map(String::from)
            .collect();
        let rows = lines
            .map(|l| l.split(',').map(|x| x.parse().expect("number")).collect())
            .collect();
        Csv { header, rows }
    }
    fn col(&self, name: &str) -> Vec<f64> {
        let j = self
            .header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name}"));
        self.rows.iter().map(|r| r[j]).collect()
    }
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-9 * (1.0 + b.abs()),
        "{what}: metrics {a} vs recomputed {b}"
    );
}

fn num(m: &Value, key: &str) -> f64 {
    m[key]
        .as_f64()
        .unwrap_or_else(|| panic!("metric {key}: {}", m[key]))
}

fn design(dir: &Path) -> PathBuf {
    let out = dir.join("design_ch6.json");
    ok(&lpvev(&[
        "design",
        &example("ch6_delayed_feedback.toml"),
        "-o",
        &s(&out),
        "--quiet",
    ]));
    out
}

fn simulate(scenario: &str, design: &Path, run: &Path) -> Output {
    lpvev(&[
        "simulate",
        scenario,
        "--design",
        &s(design),
        "-o",
        &s(run),
        "--quiet",
    ])
}

fn gain(d: &Value) -> [f64; 4] {
    let row = d["gains"][0][0].as_array().expect("gain row");
    std::array::from_fn(|j| row[j].as_f64().expect("gain entry"))
}

#[test]
fn the_book_controller_follows_the_path_over_the_network() {
    let dir = scratch("run");
    let d = design(&dir);
    let dj = json(&d);
    let k = gain(&dj);
    let run = dir.join("run");
    ok(&simulate(&example("scenario_ch6.toml"), &d, &run));
    for f in [
        "trace.csv",
        "tau0.csv",
        "baseline.csv",
        "metrics.json",
        "design.json",
        "scenario.toml",
        "traces.svg",
        "traces.png",
    ] {
        assert!(run.join(f).exists(), "{f} missing");
    }
    let m = json(&run.join("metrics.json"));
    let ctl = Csv::read(&run.join("trace.csv"));
    let tau0 = Csv::read(&run.join("tau0.csv"));
    let base = Csv::read(&run.join("baseline.csv"));

    // The channel of the scenario: delay ≤ 30 ms, ≤ 4 drops of 2.5 ms,
    // plus the sampling period; and it is in the loop.
    let age = peak(&ctl.col("net_age_s"));
    assert!(age > 0.020 && age <= 0.0425 + 1e-9, "data age {age}");
    assert!(age <= num(&dj, "tau_max_s") + 0.0025 + 1e-9);

    // In the lane, stable, settled at the end, better than the driver.
    let e = ctl.col("e_lat_m");
    assert!(peak(&e) < 1.75, "offset {}", peak(&e));
    assert!(
        e.last().unwrap().abs() < 0.05,
        "final offset {:?}",
        e.last()
    );
    assert_eq!(m["stable"], true);
    assert_eq!(m["in_lane"], true);
    assert_eq!(m["diverged"], false);
    assert_eq!(m["rt_errors"], 0);
    let eb = base.col("e_lat_m");
    assert!(
        rms(&e) < 0.8 * rms(&eb),
        "{} vs driver {}",
        rms(&e),
        rms(&eb)
    );
    // The delay costs little for this controller (margin ≫ 42.5 ms).
    let e0 = tau0.col("e_lat_m");
    assert!((rms(&e) - rms(&e0)).abs() < 0.05 * rms(&e0));

    // τ = 0: the command is sat(K x) of the state one plant step earlier.
    let x = [
        tau0.col("e_lat_m"),
        tau0.col("e_psi_rad"),
        tau0.col("beta_rad"),
        tau0.col("r_radps"),
    ];
    let cmd = tau0.col("delta_fb_cmd_rad");
    let dmax = lpvev_vehicle::presets::car_ch6().steering.delta_max;
    let mut worst: f64 = 0.0;
    for (i, c) in cmd.iter().enumerate() {
        let u: f64 = (0..4).map(|j| k[j] * x[j][i]).sum();
        worst = worst.max((c - u.clamp(-dmax, dmax)).abs());
    }
    assert!(
        worst < 2e-4 * (1.0 + peak(&cmd) / 0.01),
        "command vs K x: {worst}"
    );
    assert!(peak(&cmd) > 0.005, "the controller steers: {}", peak(&cmd));

    // Every metric from the traces.
    for (prefix, tr) in [("", &ctl), ("tau0_", &tau0), ("uncontrolled_", &base)] {
        let key = |k: &str| format!("{prefix}{k}");
        let (t, e, psi, delta) = (
            tr.col("t_s"),
            tr.col("e_lat_m"),
            tr.col("e_psi_rad"),
            tr.col("delta_rad"),
        );
        close(num(&m, &key("e_rms_m")), rms(&e), "e_rms_m");
        close(num(&m, &key("e_peak_m")), peak(&e), "e_peak_m");
        close(num(&m, &key("psi_rms_rad")), rms(&psi), "psi_rms_rad");
        close(num(&m, &key("psi_peak_rad")), peak(&psi), "psi_peak_rad");
        close(
            num(&m, &key("delta_peak_rad")),
            peak(&delta),
            "delta_peak_rad",
        );
        let tv: f64 = delta.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
        close(
            num(&m, &key("steer_total_variation_rad")),
            tv,
            "total variation",
        );
        let rate: Vec<f64> = (1..t.len())
            .map(|i| (delta[i] - delta[i - 1]) / (t[i] - t[i - 1]))
            .collect();
        close(
            num(&m, &key("steer_rate_rms_radps")),
            rms(&rate),
            "steer rate",
        );
        close(
            num(&m, &key("max_age_s")),
            peak(&tr.col("net_age_s")),
            "max_age_s",
        );
        close(num(&m, &key("t_end_s")), *t.last().unwrap(), "t_end_s");
    }
    assert_eq!(num(&m, "tau0_max_age_s"), 0.0);

    // The report shows the run.
    ok(&lpvev(&["report", &s(&run), "--quiet"]));
    let html = std::fs::read_to_string(run.join("report.html")).unwrap();
    assert!(html.contains("e_rms_m") && html.contains("<svg"));
}

#[test]
fn the_stability_verdict_follows_the_predicted_delay_margin() {
    let dir = scratch("margin");
    let d = design(&dir);
    let k = gain(&json(&d));
    let margin =
        lpvev_apps::ch6::design::relaxation_delay_margin(&lpvev_vehicle::presets::car_ch6(), k)
            .unwrap();
    assert!(margin > 0.08 && margin < 0.4, "predicted margin {margin}");
    let text = std::fs::read_to_string(example("scenario_ch6.toml")).unwrap();
    for (factor, stable) in [(0.6, true), (1.5, false)] {
        let tau_ms = (1e3 * factor * margin).round();
        let sc = text
            .lines()
            .map(|l| {
                if l.starts_with("delay =") {
                    format!("delay = \"{tau_ms} ms\"")
                } else if l.starts_with("dropout =") {
                    "dropout = 0.0".to_string()
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n");
        let path = dir.join(format!("s{factor}.toml"));
        std::fs::write(&path, sc).unwrap();
        let run = dir.join(format!("run{factor}"));
        ok(&simulate(&s(&path), &d, &run));
        let m = json(&run.join("metrics.json"));
        assert_eq!(
            m["stable"], stable,
            "τ = {tau_ms} ms (predicted margin {margin} s): {m}"
        );
        let age = num(&m, "max_age_s");
        assert!(
            (age - tau_ms / 1e3).abs() < 0.003,
            "age {age} vs {tau_ms} ms"
        );
    }
}

#[test]
fn delayed_feedback_error_paths_name_the_problem() {
    let dir = scratch("errors");
    let d = design(&dir);
    let mut bad = json(&d);
    bad["gains"][0][0] = serde_json::json!([1.0, 2.0]);
    let bad_path = dir.join("bad.json");
    std::fs::write(&bad_path, serde_json::to_string(&bad).unwrap()).unwrap();
    let o = simulate(
        &example("scenario_ch6.toml"),
        &bad_path,
        &dir.join("bad_run"),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("gains[0]"), "{}", stderr(&o));
    assert!(!dir.join("bad_run").exists());
    // An open-loop manoeuvre has no path to follow.
    let o = simulate(&example("scenario_sine.toml"), &d, &dir.join("sine_run"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("manoeuvre.kind"), "{}", stderr(&o));
    assert!(!dir.join("sine_run").exists());
}

/// `A(λ)`, `B(λ)` of the chapter-6 design model written out here from the
/// book's vehicle (docs/theory/ch6.md#lateral-dynamics: m = 1500 kg,
/// I_z = 2500 kg·m², l_f = 1.3 m, l_r = 1.4 m, C₀ = 40 000 N/rad ± 20 %,
/// v_x = 25 m/s), `x = [e, ψ, β, r]`.
fn book_plant(lambda: f64) -> ([[f64; 4]; 4], [f64; 4]) {
    let (m, iz, lf, lr, vx) = (1500.0, 2500.0, 1.3, 1.4, 25.0);
    let c = 40_000.0 * (1.0 + 0.2 * lambda);
    let a11 = -(c + c) / (m * vx);
    let a12 = -1.0 - (lf * c - lr * c) / (m * vx * vx);
    let a21 = (lr * c - lf * c) / iz;
    let a22 = -(lf * lf * c + lr * lr * c) / (iz * vx);
    (
        [
            [0.0, vx, vx, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [0.0, 0.0, a11, a12],
            [0.0, 0.0, a21, a22],
        ],
        [0.0, 0.0, c / (m * vx), lf * c / iz],
    )
}

/// `lpvev design --json` prints `gamma_over_true_peak`: the certified γ
/// over the worst constant-delay H∞ norm, equal to γ over the peak swept
/// here — `σ̄(M⁻¹) = 1/σ_min(M)`, `M = jωI − A(λ) − B(λ)K e^{−jωτ}`, on
/// 21 λ × 9 delays in [0, 40 ms] × ω = 0 and a 600-point log grid — to
/// 1e-3, and the γ is sound (at least that peak).
#[test]
fn design_json_reports_gamma_over_the_true_delayed_peak() {
    use faer::{c64, Mat};
    let dir = scratch("tight");
    let out = dir.join("design_tight.json");
    let o = lpvev(&[
        "design",
        &example("ch6_delayed_feedback.toml"),
        "-o",
        &s(&out),
        "--json",
    ]);
    ok(&o);
    let line: Value = common::stdout(&o)
        .lines()
        .last()
        .and_then(|l| serde_json::from_str(l).ok())
        .expect("a --json line");
    let k = gain(&json(&out));
    let mut omegas = vec![0.0];
    omegas.extend((0..600).map(|i| 10f64.powf(-2.0 + 5.0 * i as f64 / 599.0)));
    let mut peak: f64 = 0.0;
    for li in 0..21 {
        let (a, b) = book_plant(-1.0 + 0.1 * li as f64);
        for ti in 0..9 {
            let tau = 0.040 * ti as f64 / 8.0;
            for &w in &omegas {
                let z = c64::new((w * tau).cos(), -(w * tau).sin());
                let m = Mat::from_fn(4, 4, |i, j| {
                    let eye = if i == j {
                        c64::new(0.0, w)
                    } else {
                        c64::new(0.0, 0.0)
                    };
                    eye - c64::new(a[i][j], 0.0) - z * c64::new(b[i] * k[j], 0.0)
                });
                let sv = m.singular_values().unwrap();
                let smin = sv.iter().copied().fold(f64::INFINITY, f64::min);
                peak = peak.max(1.0 / smin);
            }
        }
    }
    let gamma = line["gamma"].as_f64().expect("gamma");
    let ratio = line["gamma_over_true_peak"]
        .as_f64()
        .unwrap_or_else(|| panic!("no gamma_over_true_peak: {line}"));
    assert!(gamma >= peak, "γ {gamma} below the swept peak {peak}");
    assert!(
        (ratio - gamma / peak).abs() <= 1e-3 * ratio,
        "gamma_over_true_peak {ratio} vs γ/peak {} (peak {peak})",
        gamma / peak
    );
    let t = &line["tightness"];
    assert!(
        (t["true_peak"].as_f64().unwrap() - peak).abs() <= 1e-3 * peak,
        "{t}"
    );
}
