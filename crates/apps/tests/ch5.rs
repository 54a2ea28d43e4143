//! Chapter 5 end to end: the certified output-feedback design keeps the
//! car with a failed steering motor on the driver's yaw-rate reference by
//! differential front forces; the uncontrolled car with the same failure
//! is far worse; the verdicts against the best static yaw-rate feedback
//! follow from the reported errors.  Independent checks of the design: a time-domain
//! simulation of the LPV loop with fast-switching speed and uncertainty
//! against the certified γ, and frozen H∞ norms by a dense frequency sweep.

use lpvev_apps::ch5;
use lpvev_apps::RunOptions;
use lpvev_lpv::synthesis::output_feedback::{closed_loop, output_feedback};
use lpvev_vehicle::presets;

fn num(v: &serde_json::Value, path: &[&str]) -> f64 {
    let mut x = v;
    for k in path {
        x = &x[*k];
    }
    x.as_f64()
        .unwrap_or_else(|| panic!("summary key {path:?} missing or not a number"))
}

#[test]
fn chapter5_reproduces_the_book_claims() {
    let t0 = std::time::Instant::now();
    let out = ch5::run(&RunOptions { quick: true }).unwrap();
    for c in &out.checks {
        println!(
            "{} {}: {}",
            if c.passed { "pass" } else { "FAIL" },
            c.name,
            c.detail
        );
    }
    if let Some(dir) = std::env::var_os("LPVEV_CH5_DUMP") {
        let dir = std::path::PathBuf::from(dir);
        std::fs::create_dir_all(&dir).unwrap();
        for a in &out.files {
            std::fs::write(dir.join(&a.name), &a.bytes).unwrap();
        }
        std::fs::write(dir.join("summary.json"), out.summary.to_string()).unwrap();
    }
    assert!(out.passed(), "{}", out.checks_markdown());
    let s = &out.summary;
    // The baseline claims' verdicts follow from the reported RMS errors
    // (H∞ below the best static gain at every λ); the other claims hold.
    for c in &out.claims {
        let Some(m) =
            c.id.strip_prefix("ch5.")
                .and_then(|id| id.strip_suffix("_beats_best_static_feedback"))
        else {
            assert!(c.reproduced, "{}", out.claims_markdown());
            continue;
        };
        let beats = ["_lambda_m1", "", "_lambda_p1"].iter().all(|l| {
            num(
                s,
                &[m, &format!("controlled{l}"), "rms_tracking_error_radps"],
            ) < num(
                s,
                &[m, &format!("static_best{l}"), "rms_tracking_error_radps"],
            )
        });
        assert_eq!(c.reproduced, beats, "{}", c.numbers);
        // The best static gain is the sweep's least worst-case error.
        let pts = s[m]["static_sweep"]["points"].as_array().unwrap();
        let least = pts
            .iter()
            .map(|p| {
                (1..4)
                    .map(|i| p[i].as_f64().unwrap_or(f64::INFINITY))
                    .fold(0.0, f64::max)
            })
            .fold(f64::INFINITY, f64::min);
        let best = [
            "static_best_lambda_m1",
            "static_best",
            "static_best_lambda_p1",
        ]
        .iter()
        .map(|case| num(s, &[m, case, "rms_tracking_error_radps"]))
        .fold(0.0, f64::max);
        assert!(
            (best - least).abs() <= 1e-12 * least,
            "{m}: {best} vs {least}"
        );
    }
    let gamma = num(s, &["design", "gamma"]);
    assert!(num(s, &["design", "thm51_analysis_gamma"]) <= gamma * (1.0 + 1e-4));
    assert!(num(s, &["design", "grid_worst_hinf"]) <= gamma * (1.0 + 1e-6));
    assert!(num(s, &["design", "thm51_a_posteriori_worst_lambda_max"]) < 0.0);
    for m in ["j_turn", "double_lane_change"] {
        let c = num(s, &[m, "controlled", "rms_tracking_error_radps"]);
        let u = num(s, &[m, "uncontrolled", "rms_tracking_error_radps"]);
        println!("{m}: RMS tracking error controlled {c:.5}, uncontrolled {u:.5} rad/s");
        assert!(
            u >= 3.0 * c,
            "{m}: uncontrolled {u} not clearly worse than {c}"
        );
        for case in ["controlled", "controlled_lambda_m1", "controlled_lambda_p1"] {
            assert!(num(s, &[m, case, "corr_delta_delta_h"]) >= 0.6);
            assert!(
                num(s, &[m, case, "peak_tracking_error_radps"])
                    < num(s, &[m, "uncontrolled", "peak_tracking_error_radps"])
            );
        }
        // Without control the wheels are not steered at all.
        assert!(
            num(s, &[m, "uncontrolled", "rms_delta_rad"])
                < 0.1 * num(s, &[m, "controlled", "rms_delta_rad"])
        );
    }
    for f in [
        "ch5_j_turn.csv",
        "ch5_double_lane_change.csv",
        "ch5_j_turn.png",
        "ch5_design.svg",
    ] {
        assert!(out.files.iter().any(|a| a.name == f), "missing {f}");
    }
    println!("chapter 5 quick run: {:.1} s", t0.elapsed().as_secs_f64());
}

/// T5.8: one constant `P` certifies arbitrarily fast parameter variation —
/// simulate the LPV loop (5.26) with `vx` switching between the polytope
/// ends at 2 Hz and `λ(t)` switching between ±1 at 3 Hz, driven by a
/// finite-energy disturbance; the output energy ratio must stay below γ².
#[test]
fn energy_gain_below_gamma_with_fast_switching_parameters() {
    let p = presets::car_ch5();
    let plant = ch5::model::design_plant(&p).unwrap();
    let d = output_feedback(&plant, &ch5::design_options(true)).unwrap();
    let dt = 1e-4;
    let steps = (3.0 / dt) as usize;
    let mut x = vec![0.0; 4];
    let (mut ez, mut ed) = (0.0, 0.0);
    for k in 0..steps {
        let t = k as f64 * dt;
        let eta = if (t * 4.0).floor() as i64 % 2 == 0 {
            [1.0, 0.0]
        } else {
            [0.0, 1.0]
        };
        let lambda = if (t * 6.0).floor() as i64 % 2 == 0 {
            1.0
        } else {
            -1.0
        };
        let sys = closed_loop(&plant, &d.controller, &eta, lambda, d.effort_weight_si).unwrap();
        // A band-limited burst on both disturbance channels during 1 s.
        let w = if t < 1.0 {
            [
                (7.0 * t).sin() + 0.5 * (23.0 * t).cos(),
                (3.0 * t).cos() - 0.3 * (41.0 * t).sin(),
            ]
        } else {
            [0.0, 0.0]
        };
        let f = |x: &[f64]| -> Vec<f64> {
            (0..4)
                .map(|i| {
                    (0..4).map(|j| sys.a()[(i, j)] * x[j]).sum::<f64>()
                        + (0..2).map(|j| sys.b()[(i, j)] * w[j]).sum::<f64>()
                })
                .collect()
        };
        // RK4 with the disturbance held over the step.
        let k1 = f(&x);
        let x2: Vec<f64> = (0..4).map(|i| x[i] + 0.5 * dt * k1[i]).collect();
        let k2 = f(&x2);
        let x3: Vec<f64> = (0..4).map(|i| x[i] + 0.5 * dt * k2[i]).collect();
        let k3 = f(&x3);
        let x4: Vec<f64> = (0..4).map(|i| x[i] + dt * k3[i]).collect();
        let k4 = f(&x4);
        for i in 0..4 {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        let z: f64 = (0..sys.c().nrows())
            .map(|r| {
                let v: f64 = (0..4).map(|j| sys.c()[(r, j)] * x[j]).sum();
                v * v
            })
            .sum();
        ez += z * dt;
        ed += (w[0] * w[0] + w[1] * w[1]) * dt;
    }
    let ratio = (ez / ed).sqrt();
    println!("energy gain {ratio:.4} vs γ {:.4}", d.gamma);
    assert!(ratio < d.gamma);
    assert!(
        x.iter().all(|v| v.abs() < 1e-3),
        "state not decaying: {x:?}"
    );
}

/// The grid's H∞ norms (Hamiltonian method) agree with a dense frequency
/// sweep of the largest singular value (a lower bound, so it may only be
/// below, and close).
#[test]
fn frozen_norms_agree_with_a_frequency_sweep() {
    let p = presets::car_ch5();
    let plant = ch5::model::design_plant(&p).unwrap();
    let d = output_feedback(&plant, &ch5::design_options(true)).unwrap();
    let freqs: Vec<f64> = std::iter::once(0.0)
        .chain((0..3000).map(|k| 10f64.powf(-3.0 + 7.0 * k as f64 / 2999.0)))
        .collect();
    for vx in [20.0, 27.0, 40.0] {
        for lambda in [-1.0, 0.0, 1.0] {
            let eta = plant.map().weights(&[vx]).unwrap();
            let sys = closed_loop(&plant, &d.controller, &eta, lambda, d.effort_weight_si).unwrap();
            let hinf = sys.hinf_norm().unwrap();
            let sweep = freqs
                .iter()
                .map(|&w| sys.sigma_max(w).unwrap())
                .fold(0.0f64, f64::max);
            assert!(
                sweep <= hinf * (1.0 + 1e-9) && sweep >= 0.99 * hinf,
                "{vx} {lambda}: {sweep} vs {hinf}"
            );
            assert!(hinf <= d.gamma * (1.0 + 1e-6));
        }
    }
}

/// The full run (13 values of ε₁, 101 speeds): the same claims hold.
#[test]
#[ignore = "full ε₁ line search; run with --ignored"]
fn chapter5_full_run_passes() {
    let out = ch5::run(&RunOptions { quick: false }).unwrap();
    for c in out.checks.iter().filter(|c| !c.passed) {
        println!("FAIL {}: {}", c.name, c.detail);
    }
    println!("γ = {}", out.summary["design"]["gamma"]);
    assert!(out.passed(), "{}", out.checks_markdown());
    // Every claim but the comparison with the static baseline (whose
    // verdict the quick test derives from the numbers) holds.
    assert!(
        out.claims
            .iter()
            .all(|c| c.reproduced || c.id.ends_with("_beats_best_static_feedback")),
        "{}",
        out.claims_markdown()
    );
}
