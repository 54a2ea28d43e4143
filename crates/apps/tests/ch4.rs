//! Chapter 4 end to end (quick mode): certified designs, Table 4.1 trend,
//! thresholds on calibration runs, no false alarms on other runs, both
//! faults detected in time; the residual-evaluation blocks against direct
//! sums and filter responses.

use faer::Mat;
use lpvev_apps::ch4::evaluation::{BandFilter, LossEstimator, WindowedMeanSquare};
use lpvev_apps::ch4::OnlineDetector;
use lpvev_apps::{ch4, RunOptions};
use lpvev_lpv::lti::discretize::expm;
use lpvev_lpv::synthesis::fault_detector::DetectorDesign;

/// The campaign's statistics recomputed from its sorted delays (`null`:
/// the first `early_alarms` are alarms before the onset, the rest missed),
/// and each detection claim's verdict from its rule: ≥ 90 % within the
/// criterion, no alarm before the onset, no false alarm (and, in full
/// mode, ≥ 16 manoeuvres and ≥ 100 fault-free runs).
fn check_campaign_claims(out: &lpvev_apps::output::ChapterOutput, full: bool) {
    let c = &out.summary["faults"]["campaign"];
    let n_free = c["fault_free_runs"].as_u64().unwrap();
    let verdict = |fault: &str, key: &str| -> bool {
        let v = &c[fault][key];
        let crit = c["criteria_s"][fault].as_f64().unwrap();
        let early = v["early_alarms"].as_u64().unwrap() as usize;
        let raw = v["delays_s"].as_array().unwrap();
        let d: Vec<f64> = raw
            .iter()
            .enumerate()
            .map(|(k, x)| match x.as_f64() {
                Some(x) => x,
                None if k < early => f64::NEG_INFINITY,
                None => f64::INFINITY,
            })
            .collect();
        assert!(d.windows(2).all(|w| w[0] <= w[1]), "{fault}/{key}: sorted");
        let n = d.len();
        let within = d.iter().filter(|x| **x >= 0.0 && **x <= crit).count();
        assert_eq!(v["runs"].as_u64(), Some(n as u64));
        assert_eq!(
            v["within_criterion"].as_u64(),
            Some(within as u64),
            "{fault}/{key}"
        );
        let rate = v["detection_rate"].as_f64().unwrap();
        assert!((rate - within as f64 / n as f64).abs() < 1e-12);
        let median = if n % 2 == 1 {
            d[n / 2]
        } else {
            0.5 * (d[n / 2 - 1] + d[n / 2])
        };
        match v["median_delay_s"].as_f64() {
            Some(m) => assert!(
                (m - median).abs() < 1.5e-3,
                "{fault}/{key}: {m} vs {median}"
            ),
            None => assert!(!median.is_finite(), "{fault}/{key}"),
        }
        match v["worst_delay_s"].as_f64() {
            Some(w) => assert!((w - d[n - 1]).abs() < 1e-9),
            None => assert!(!d[n - 1].is_finite()),
        }
        let fa = v["false_alarms"].as_u64().unwrap();
        let sizes = !full || (n >= 16 && n_free >= 100);
        sizes && early == 0 && fa == 0 && within as f64 >= 0.9 * n as f64
    };
    let claim = |id: &str| {
        out.claims
            .iter()
            .find(|c| c.id == id)
            .unwrap_or_else(|| panic!("claim {id}"))
            .reproduced
    };
    assert_eq!(
        claim("ch4.stuck_detected_immediately"),
        verdict("stuck", "window")
    );
    assert_eq!(claim("ch4.gain95_detected"), verdict("gain95", "window"));
    assert_eq!(
        claim("ch4.beyond_book_gain95_detected"),
        verdict("gain95", "window_or_cusum")
    );
    // Every variant's campaign false alarms are its count over all fault-free runs.
    for (key, v) in out.summary["variants"].as_object().unwrap() {
        assert_eq!(v["false_alarms"], c["gain95"][key]["false_alarms"], "{key}");
        assert_eq!(
            v["false_alarms"].as_u64().unwrap(),
            v["false_alarms_evaluation"].as_u64().unwrap()
                + v["false_alarms_holdout"].as_u64().unwrap()
        );
    }
}

/// Thresholds are `factor × max over the calibration runs`, and a single
/// statistic alarms on a fault-free run exactly when its largest value
/// exceeds the threshold.
fn check_thresholds(s: &serde_json::Value) {
    for key in ["book_raw_input", "book", "window", "loss", "loss_cusum"] {
        let v = &s["variants"][key];
        let th = v["threshold"].as_f64().unwrap();
        let cal = v["max_calibration"].as_f64().unwrap();
        assert!((th - v["factor"].as_f64().unwrap() * cal).abs() <= 1e-12 * th);
        let worst = v["max_free_over_threshold"].as_f64().unwrap();
        assert_eq!(v["false_alarms"].as_u64() == Some(0), worst <= 1.0, "{key}");
    }
    // The combined variants alarm when either part does.
    let fa = |k: &str| s["variants"][k]["false_alarms"].as_u64().unwrap();
    assert!(fa("window_or_cusum") >= fa("window").max(fa("loss_cusum")));
    assert!(fa("window_or_cusum") <= fa("window") + fa("loss_cusum"));
}

#[test]
fn chapter_4_quick_run_reproduces_the_claims() {
    let t = std::time::Instant::now();
    let out = ch4::run(&RunOptions { quick: true }).unwrap();
    eprintln!("ch4 quick run: {:.1} s", t.elapsed().as_secs_f64());
    if let Ok(dir) = std::env::var("CH4_QUICK_OUT") {
        std::fs::create_dir_all(&dir).unwrap();
        for f in &out.files {
            std::fs::write(std::path::Path::new(&dir).join(&f.name), &f.bytes).unwrap();
        }
    }
    eprintln!("{}", out.markdown);
    eprintln!("{}", out.checks_markdown());
    eprintln!("{}", out.claims_markdown());
    assert!(out.passed(), "{}", out.checks_markdown());
    let s = &out.summary;
    // Table 4.1 trend and the sweep re-check, from the summary numbers.
    let table = s["table_4_1"].as_array().unwrap();
    let beta: Vec<f64> = table.iter().map(|r| r["beta"].as_f64().unwrap()).collect();
    assert!(
        beta[0] >= beta[1] * (1.0 - 1e-4) && beta[1] > beta[2] && beta[2] > 0.0,
        "{beta:?}"
    );
    for r in table {
        let min_f = r["sweep_min_fault_gain"].as_f64().unwrap();
        let b = r["beta"].as_f64().unwrap();
        assert!(min_f >= b);
        assert!((r["tightness"].as_f64().unwrap() - b / min_f).abs() < 1e-12);
        assert!(r["sweep_max_disturbance_gain"].as_f64().unwrap() <= 100.0);
        // docs/theory/ch4.md#tightness: the 4001-frequency sweep (which
        // includes the truth's worst points) agrees with the true extremes;
        // the ratios are the records' quotients; the least γ is sound.
        let peak = r["gamma_tightness"]["true_peak"].as_f64().unwrap();
        let max_d = r["sweep_max_disturbance_gain"].as_f64().unwrap();
        assert!(max_d <= peak * (1.0 + 1e-6) && max_d >= peak * (1.0 - 1e-3));
        let ratio = r["gamma_over_true_peak"].as_f64().unwrap();
        assert!((ratio - 100.0 / max_d).abs() <= 1e-3 * ratio);
        let least = r["least_gamma"].as_f64().unwrap();
        assert!(least >= peak && least <= 100.0 * (1.0 + 1e-6), "{least}");
        let true_min = r["beta_tightness"]["true_peak"].as_f64().unwrap();
        assert!(min_f >= true_min * (1.0 - 1e-6) && min_f <= true_min * (1.0 + 1e-3));
        assert!((r["true_min_over_beta"].as_f64().unwrap() - true_min / b).abs() < 1e-12);
    }
    assert!(s["poles"]["plant_disk_ratio"].as_f64().unwrap() <= 1.0);
    assert!(s["poles"]["error_disk_ratio"].as_f64().unwrap() <= 1.0);
    assert_eq!(s["chosen_detector"].as_str(), Some("window"));
    assert_eq!(s["beyond_detector"].as_str(), Some("window_or_cusum"));
    assert!(s["calibration"]["runs"].as_u64().unwrap() >= 50);
    assert!(s["false_alarm_runs"]["runs"].as_u64().unwrap() >= 50);
    check_thresholds(s);
    check_campaign_claims(&out, false);
    // Both faults of the validation run are found after their onset by the
    // chosen detector, and its fault-free twin raises no alarm.
    let f = &s["faults"];
    for fault in ["stuck", "gain95"] {
        let c = &f[fault]["window"];
        assert_eq!(c["alarm_before_fault"].as_bool(), Some(false), "{fault}");
        assert!(c["delay_s"].as_f64().unwrap() >= 0.0, "{fault}");
    }
    assert!(f["validation_fault_free_alarm"].is_null());
    assert!(out.files.iter().any(|f| f.name == "fault_stuck.png"));
    assert!(out.files.iter().any(|f| f.name == "pole_map.svg"));
}

#[test]
fn loss_cusum_against_hand_derived_sequences() {
    use lpvev_apps::ch4::evaluation::LossCusum;
    // r = θ s with constant s: g grows by (θ − θ₁/2) s² per sample.
    let (theta1, s) = (0.07, 0.2);
    let mut g = LossCusum::new(theta1).unwrap();
    for k in 1..=100 {
        let v = g.step(0.05 * s, s);
        let want = k as f64 * (0.05 - 0.5 * theta1) * s * s;
        assert!(
            (v - want).abs() < 1e-12 * (1.0 + want),
            "{k}: {v} vs {want}"
        );
    }
    // r = 0: the drift −θ₁ s²/2 takes it back to 0 and holds it there.
    let top = 100.0 * (0.05 - 0.5 * theta1) * s * s;
    let steps = (top / (0.5 * theta1 * s * s)).ceil() as usize;
    let mut last = top;
    for _ in 0..steps {
        last = g.step(0.0, s);
    }
    assert_eq!(last, 0.0);
    assert_eq!(g.step(0.0, s), 0.0);
    // No steering, s = 0: g stays put.
    let mut g = LossCusum::new(theta1).unwrap();
    g.step(0.05, 1.0);
    let held = g.step(0.0, 1e-300);
    assert_eq!(g.step(0.3, 0.0), held);
    assert!(LossCusum::new(0.0).is_err() && LossCusum::new(f64::NAN).is_err());
}

#[test]
fn fault_free_statistics_are_deterministic_and_cusum_matches_its_definition() {
    // Thresholds (4.19) are maxima over seeded runs: the same seed gives
    // bit-identical statistics, and the online CUSUM equals its recursion
    // applied afterwards to the recorded residual and signature.
    let model = ch4::design_model();
    let d = ch4::design(&model, 0.5).unwrap();
    for seed in [1000u64, 1001] {
        let spec = ch4::RunSpec::varied(format!("calibration_{seed}"), seed, 30.0);
        let a = ch4::simulate(&d, &spec).unwrap();
        let b = ch4::simulate(&d, &spec).unwrap();
        assert_eq!(a, b, "seed {seed}");
        let theta1 = ch4::EVALUATION.cusum_theta1;
        let mut g = 0.0f64;
        for k in 0..a.t.len() {
            let (r, s) = (a.residual_band[k], a.signature_band[k]);
            g = (g + s * r - 0.5 * theta1 * s * s).max(0.0);
            assert!(
                (a.cusum[k] - g).abs() <= 1e-12 * (1.0 + g),
                "seed {seed}, k {k}"
            );
        }
        assert!(a.max_after(&a.cusum, ch4::BAND_WARMUP) > 0.0);
    }
}

/// A ZOH step of `ẋ = A x + B u` (exact for piecewise-constant `u`).
fn zoh(a: &Mat<f64>, b: &Mat<f64>, x: [f64; 2], u: f64, h: f64) -> [f64; 2] {
    let mut m = Mat::<f64>::zeros(3, 3);
    for i in 0..2 {
        for j in 0..2 {
            m[(i, j)] = a[(i, j)] * h;
        }
        m[(i, 2)] = b[(i, 0)] * h;
    }
    let e = expm(&m);
    [
        e[(0, 0)] * x[0] + e[(0, 1)] * x[1] + e[(0, 2)] * u,
        e[(1, 0)] * x[0] + e[(1, 1)] * x[1] + e[(1, 2)] * u,
    ]
}

/// Runs the online detector on the exact linear model (nominal stiffness,
/// measured speed = true speed) with a stuck fault from `t_f` (`None`: no
/// fault); returns `(t, Rₑ, J, alarm)` samples.
fn linear_run(
    d: &DetectorDesign,
    h: f64,
    threshold: f64,
    t_f: Option<f64>,
) -> Vec<(f64, f64, f64, bool)> {
    let mut det = OnlineDetector::new(d, h, threshold, 1.0).unwrap();
    let mut x = [0.0; 2];
    let mut held = None;
    let mut out = Vec::new();
    for k in 0..(20.0 / h).round() as usize {
        let t = k as f64 * h;
        let vx = 5.0 + 3.0 * (0.05 * t).sin();
        let delta_d = 0.05 * (1.3 * t).sin() + 0.02 * (0.4 * t).cos();
        let delta = match t_f {
            Some(tf) if t >= tf => *held.get_or_insert(delta_d),
            _ => delta_d,
        };
        let s = det.step(t, delta_d, x[1], vx).unwrap();
        out.push((t, s.residual, s.j, s.alarm));
        let (a, b) = d.model.plant(vx, 0.0);
        x = zoh(&a, &b, x, delta, h);
    }
    out
}

#[test]
fn online_detector_on_the_exact_linear_model() {
    let model = ch4::design_model();
    let d = ch4::design(&model, 0.5).unwrap();
    // No fault, exact model (T4.7): Rₑ → 0; what remains is the sampling
    // of y (held over a step while the continuous yaw rate moves), so it
    // shrinks with the step.
    let h = ch4::DETECTOR_STEP;
    let peak = |run: &[(f64, f64, f64, bool)]| run.iter().map(|s| s.1.abs()).fold(0.0, f64::max);
    let free = peak(&linear_run(&d, h, f64::INFINITY, None));
    let fine = peak(&linear_run(&d, h / 10.0, f64::INFINITY, None));
    assert!(
        free < 5e-3 && fine < free / 5.0,
        "fault-free residual {free} (h), {fine} (h/10)"
    );
    // J is the running mean of Rₑ² (4.18).
    let stuck = linear_run(&d, h, f64::INFINITY, Some(10.0));
    assert!(peak(&stuck) > 10.0 * free);
    let mut sum = 0.0;
    for (k, s) in stuck.iter().enumerate() {
        sum += s.1 * s.1;
        assert!((s.2 - sum / (k + 1) as f64).abs() <= 1e-12 * (1.0 + s.2));
    }
    assert!(stuck.last().unwrap().2 > 1e-6);
    // Detection time is monotone in the threshold, and never before t_f.
    let mut last = 0.0;
    for th in [1e-6, 1e-5, 1e-4, 3e-4] {
        let run = linear_run(&d, h, th, Some(10.0));
        let t = run
            .iter()
            .find(|s| s.3)
            .map(|s| s.0)
            .unwrap_or(f64::INFINITY);
        assert!(t >= 10.0 && t >= last, "threshold {th}: alarm at {t}");
        last = t;
    }
    assert!(last.is_finite());
}

/// The full campaign (100 calibration runs, 50 + 100 fault-free runs of
/// 65 s, 32 manoeuvres per fault); writes the artefacts to `$CH4_OUT` if set.
#[test]
#[ignore]
fn chapter_4_full_run() {
    let t = std::time::Instant::now();
    let out = ch4::run(&RunOptions { quick: false }).unwrap();
    eprintln!("ch4 full run: {:.1} s", t.elapsed().as_secs_f64());
    eprintln!("{}", out.markdown);
    eprintln!("{}", out.checks_markdown());
    eprintln!("{}", out.claims_markdown());
    if let Ok(dir) = std::env::var("CH4_OUT") {
        std::fs::create_dir_all(&dir).unwrap();
        for f in &out.files {
            std::fs::write(std::path::Path::new(&dir).join(&f.name), &f.bytes).unwrap();
        }
        std::fs::write(
            std::path::Path::new(&dir).join("summary.json"),
            serde_json::to_string_pretty(&out.summary).unwrap(),
        )
        .unwrap();
    }
    assert!(out.passed(), "{}", out.checks_markdown());
    let s = &out.summary;
    assert!(s["faults"]["campaign"]["runs"].as_u64().unwrap() >= 16);
    assert!(s["faults"]["campaign"]["fault_free_runs"].as_u64().unwrap() >= 100);
    check_thresholds(s);
    check_campaign_claims(&out, true);
}

#[test]
fn band_filter_passes_band_and_blocks_dc_and_high_frequencies() {
    let h = 0.01;
    let gain = |f: f64| {
        let mut bf = BandFilter::new(1.0, 0.05, h).unwrap();
        let n = (60.0 / h) as usize;
        let mut peak = 0.0f64;
        for k in 0..n {
            let t = k as f64 * h;
            let y = bf.step((2.0 * std::f64::consts::PI * f * t).sin());
            if t > 40.0 {
                peak = peak.max(y.abs());
            }
        }
        peak
    };
    assert!((gain(0.3) - 1.0).abs() < 0.05, "{}", gain(0.3));
    assert!(gain(10.0) < 0.02, "{}", gain(10.0));
    let mut bf = BandFilter::new(1.0, 0.05, h).unwrap();
    let mut y = 0.0;
    for _ in 0..(60.0 / h) as usize {
        y = bf.step(1.0);
    }
    assert!(y.abs() < 1e-3, "{y}");
}

#[test]
fn window_and_loss_estimator_match_direct_sums() {
    let mut w = WindowedMeanSquare::new(7).unwrap();
    let mut l = LossEstimator::new(7, 1e-3).unwrap();
    let xs: Vec<f64> = (0..50)
        .map(|k| ((k * 37 % 11) as f64 - 5.0) * 0.1)
        .collect();
    let ss: Vec<f64> = (0..50).map(|k| 0.2 + 0.01 * k as f64).collect();
    for k in 0..50 {
        let j = w.step(xs[k]);
        let th = l.step(0.05 * ss[k] + 0.001 * xs[k], ss[k]);
        let lo = k.saturating_sub(6);
        let direct = xs[lo..=k].iter().map(|x| x * x).sum::<f64>() / (k - lo + 1) as f64;
        assert!((j - direct).abs() < 1e-12);
        let num: f64 = (lo..=k)
            .map(|i| (0.05 * ss[i] + 0.001 * xs[i]) * ss[i])
            .sum();
        let den: f64 = (lo..=k).map(|i| ss[i] * ss[i]).sum();
        assert!((th - num / den).abs() < 1e-12);
    }
}

#[test]
fn speed_fusion_tracks_a_ramp_and_averages_the_speed_noise() {
    use lpvev_apps::ch4::evaluation::SpeedFusion;
    let h = 0.01;
    // Exact measurements of a constant-acceleration ramp are reproduced.
    let mut f = SpeedFusion::new(2.0).unwrap();
    for k in 0..2000 {
        let v = 5.0 + 0.3 * k as f64 * h;
        assert!((f.step(v, 0.3, h) - v).abs() < 1e-9);
    }
    // ±5 % speed noise held 0.1 s (the v̂x of docs/theory/ch4.md#defaults) shrinks below 1 % RMS.
    let mut f = SpeedFusion::new(2.0).unwrap();
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    let mut eta = 1.0;
    let (mut sum, mut n) = (0.0, 0);
    for k in 0..6000 {
        if k % 10 == 0 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            eta = 0.95 + 0.1 * ((s >> 11) as f64 / (1u64 << 53) as f64);
        }
        let v = 5.0 + 0.3 * k as f64 * h;
        let e = f.step(eta * v, 0.3, h) / v - 1.0;
        if k > 1000 {
            sum += e * e;
            n += 1;
        }
    }
    let rms = (sum / n as f64).sqrt();
    assert!(rms < 0.01, "fused speed error {rms}");
}
