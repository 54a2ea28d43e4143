//! Chapter 2 end to end (quick mode): the designs are certified, both
//! yaw-rate estimates track the measurement, and the comparison of Observer
//! 1 and Observer 2 is reported per seed as checks that require a win on
//! every seed.  On the model consistent with the simulated vehicle the claim
//! does not hold in test 2 (docs/theory/ch2.md#results): the
//! comparative checks are re-derived here from the per-seed numbers and the
//! documented finding — Observer 2 lower in test 2 on every seed, more
//! accurate than Observer 1 once test 1's start from rest is over — is
//! asserted, so that a change of either is noticed.

use lpvev_apps::ch2::{self, design};
use lpvev_apps::RunOptions;

#[test]
fn chapter2_observers_compared_on_the_consistent_model() {
    let out = ch2::run(&RunOptions { quick: true }).expect("chapter 2 runs");
    for c in &out.checks {
        println!("{} {} {}", c.name, c.passed, c.detail);
    }
    // Every check other than the comparison holds: certificates, yaw-rate
    // tracking, the identification accuracy of the design model.
    let comparative = |n: &str| n.starts_with("observer1_beats_observer2_");
    for c in &out.checks {
        assert!(c.passed || comparative(&c.name), "{}: {}", c.name, c.detail);
    }
    assert!(out
        .checks
        .iter()
        .any(|c| c.name == "design_model_identified_within_5_percent"));
    let s = &out.summary;
    let num = |v: &serde_json::Value| v.as_f64().expect("number in summary.json");
    let seeds = s["seeds"].as_array().expect("seeds");
    assert!(seeds.len() >= 2);
    for test in ["test1", "test2"] {
        let t = &s["tables"][test];
        for metric in ["norm2", "norm_inf"] {
            let (o1, o2) = (num(&t["observer1"][metric]), num(&t["observer2"][metric]));
            // The improvement is recomputed from the table rows.
            let impr = num(&t["improvement_percent"][metric]);
            assert!((impr - 100.0 * (o2 - o1) / o2).abs() < 1e-9);
            // The checks say what the numbers say.
            let check = |name: String| {
                out.checks
                    .iter()
                    .find(|c| c.name == name)
                    .unwrap_or_else(|| panic!("no check {name}"))
                    .passed
            };
            assert_eq!(
                check(format!("observer1_beats_observer2_{test}_{metric}")),
                o1 < o2
            );
            let wins = seeds
                .iter()
                .filter(|sd| {
                    num(&sd[test]["observer1"][metric]) < num(&sd[test]["observer2"][metric])
                })
                .count();
            assert_eq!(
                num(&s["seeds_summary"][test][format!("observer1_wins_{metric}")]) as usize,
                wins
            );
            assert_eq!(
                check(format!(
                    "observer1_beats_observer2_{test}_{metric}_every_seed"
                )),
                wins == seeds.len()
            );
        }
        for obs in ["observer1", "observer2"] {
            let ratio = num(&t[obs]["yaw_rms"]) / num(&t[obs]["yaw_meas_rms"]);
            assert!(ratio < 0.05, "{test} {obs}: yaw error {ratio}");
            // Error level of a working estimator (the book's 2-norms are 0.53–0.77
            // on ≈ 2000 samples): RMS below 0.03 rad.
            let rms = num(&t[obs]["norm2"]) / 2000f64.sqrt();
            assert!(rms < 0.03, "{test} {obs}: RMS e_β {rms}");
            // Neither is better than the noise of the reference itself allows.
            assert!(num(&t[obs]["norm2"]) > 0.9 * num(&t["reference_noise_norm2"]));
        }
        // The finding: after the start, Observer 2 (the model, L ≈ 0) is the
        // more accurate one against the true sideslip, on every seed.
        for sd in seeds {
            let o1 = num(&sd[test]["observer1"]["rms_true_settled"]);
            let o2 = num(&sd[test]["observer2"]["rms_true_settled"]);
            assert!(o2 < o1, "{test} seed {}: settled {o2} ≥ {o1}", sd["seed"]);
        }
    }
    // Test 1 (start from rest): Observer 1 lower 2-norm on every seed;
    // test 2: Observer 2 lower on both norms on every seed.
    for sd in seeds {
        let g = |t: &str, o: &str, m: &str| num(&sd[t][o][m]);
        assert!(g("test1", "observer1", "norm2") < g("test1", "observer2", "norm2"));
        for m in ["norm2", "norm_inf"] {
            assert!(g("test2", "observer2", m) < g("test2", "observer1", m));
        }
    }
    assert!(
        !out.passed(),
        "the comparison now holds: update the finding"
    );

    // The design model: identified within 5 % of the simulator's linear
    // regime, whose stiffness is recomputed here as twice the slope of its
    // lateral tyre force at small slip and static load.
    let dm = &s["design_model"];
    let p = lpvev_vehicle::presets::egv_ch2();
    let h = 1e-5;
    for (k, t, fz) in [
        ("cf", &p.tyre_front, p.fz_static_front()),
        ("cr", &p.tyre_rear, p.fz_static_rear()),
    ] {
        let c_fd = (t.fy_pure(h, fz, t.mu_ref) - t.fy_pure(-h, fz, t.mu_ref)) / h;
        assert!((num(&dm["simulator"][k]) - c_fd).abs() < 1e-6 * c_fd);
        assert!((num(&dm["design"][k]) / c_fd - 1.0).abs() < 0.05, "{k}");
    }
    assert_eq!(num(&dm["simulator"]["iz"]), p.iz);
    assert!((num(&dm["design"]["iz"]) / p.iz - 1.0).abs() < 0.05);
    assert!(num(&dm["simulator"]["a21"]) > 5.0, "understeer: A21 > 0");
    assert!(out.markdown.contains("## Design model"));
    assert!(!out.markdown.contains("mismatch"));
    assert!(out.files.iter().any(|f| f.name == "test1.csv"));
    assert!(out.files.iter().any(|f| f.name == "test2_sideslip.png"));
    let csv = String::from_utf8(
        out.files
            .iter()
            .find(|f| f.name == "test2.csv")
            .unwrap()
            .bytes
            .clone(),
    )
    .unwrap();
    assert!(csv.starts_with("t_s,delta_rad,vx_true_mps,vx_meas_mps,r_meas_radps"));
}

#[test]
fn designs_are_certified_independently_of_the_lmi() {
    // Independent of the solver: at random speeds off the verification grid
    // and random k inside [0.9, 1.1]⁴, the frozen error systems of
    // Observer 1 are stable with H∞ norm ≤ γ*; Observer 2's only at k = 1.
    let cfg = design::DesignConfig::default();
    let (o1, o2) = design::design_both(&cfg).unwrap();
    assert!(
        o1.gamma > o2.gamma,
        "the uncertain design is the harder one"
    );
    let map = o1.problem.sys.map().clone();
    let mut state = 12345u64;
    let mut rnd = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % 1_000_000) as f64 / 1e6
    };
    for _ in 0..40 {
        let vx = 1.0 + 9.0 * rnd();
        let alpha = map.weights(&[vx]).unwrap();
        let k: Vec<f64> = (0..4).map(|_| 0.9 + 0.2 * rnd()).collect();
        let sys = o1.frozen_error_system(&alpha, &k).unwrap();
        assert!(sys.is_stable().unwrap());
        assert!(sys.hinf_norm().unwrap() <= o1.gamma * (1.0 + 1e-6));
        let sys2 = o2.frozen_error_system(&alpha, &[1.0; 4]).unwrap();
        assert!(sys2.hinf_norm().unwrap() <= o2.gamma * (1.0 + 1e-6));
    }
}

/// The full run (5 seeds), printed; `cargo test --release -p lpvev-apps
/// --test ch2 -- --ignored --nocapture`.
#[test]
#[ignore]
fn chapter2_full_run() {
    let out = ch2::run(&RunOptions { quick: false }).expect("chapter 2 runs");
    println!("{}", out.markdown);
    println!("{}", serde_json::to_string_pretty(&out.summary).unwrap());
    for c in &out.checks {
        assert!(
            c.passed || c.name.starts_with("observer1_beats_observer2_"),
            "{}: {}",
            c.name,
            c.detail
        );
    }
}
