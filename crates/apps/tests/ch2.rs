//! Chapter 2 end to end (quick mode): the designed Observer 1 beats
//! Observer 2 on both norms of the sideslip error in both tests, both
//! yaw-rate estimates track the measurement, and the designs are certified
//! — re-asserted here from the summary numbers and from independent checks.

use lpvev_apps::ch2::{self, design};
use lpvev_apps::RunOptions;

#[test]
fn chapter2_observer1_beats_observer2_in_both_tests() {
    let out = ch2::run(&RunOptions { quick: true }).expect("chapter 2 runs");
    for c in &out.checks {
        println!("{} {} {}", c.name, c.passed, c.detail);
    }
    assert!(out.passed(), "{}", out.checks_markdown());
    let s = &out.summary;
    let num = |v: &serde_json::Value| v.as_f64().expect("number in summary.json");
    for test in ["test1", "test2"] {
        let t = &s["tables"][test];
        for metric in ["norm2", "norm_inf"] {
            let (o1, o2) = (num(&t["observer1"][metric]), num(&t["observer2"][metric]));
            assert!(o1 < o2, "{test} {metric}: {o1} ≥ {o2}");
            // The improvement is recomputed from the table rows.
            let impr = num(&t["improvement_percent"][metric]);
            assert!((impr - 100.0 * (o2 - o1) / o2).abs() < 1e-9);
        }
        // 2-norm on every seed run.
        let seeds = s["seeds"].as_array().expect("seeds");
        assert!(seeds.len() >= 2);
        for seed in seeds {
            let o1 = num(&seed[test]["observer1"]["norm2"]);
            let o2 = num(&seed[test]["observer2"]["norm2"]);
            assert!(o1 < o2, "seed {}: {o1} ≥ {o2}", seed["seed"]);
        }
        for obs in ["observer1", "observer2"] {
            let ratio = num(&t[obs]["yaw_rms"]) / num(&t[obs]["yaw_meas_rms"]);
            assert!(ratio < 0.05, "{test} {obs}: yaw error {ratio}");
            // Error level of a working estimator (the book's 2-norms are 0.53–0.77
            // on ≈ 2000 samples): RMS below 0.03 rad.
            let rms = num(&t[obs]["norm2"]) / 2000f64.sqrt();
            assert!(rms < 0.03, "{test} {obs}: RMS e_β {rms}");
        }
    }
    // The design-model mismatch note: the simulator's parameter set is the
    // preset's (stiffness = 2 × slope of its lateral tyre force at small
    // slip and static load), and the design model differs from it.
    let mm = &s["design_model_mismatch"];
    let p = lpvev_vehicle::presets::egv_ch2();
    let h = 1e-5;
    let t = &p.tyre_front;
    let fz = p.fz_static_front();
    let cf_fd = (t.fy_pure(h, fz, t.mu_ref) - t.fy_pure(-h, fz, t.mu_ref)) / h;
    assert!((num(&mm["simulator"]["cf"]) - cf_fd).abs() < 1e-6 * cf_fd);
    assert_eq!(num(&mm["simulator"]["iz"]), p.iz);
    assert!(num(&mm["simulator"]["a21"]).abs() < 1e-6);
    assert!((num(&mm["design"]["cf"]) - num(&mm["simulator"]["cf"])).abs() > 1e3);
    assert!(out.markdown.contains("## Design-model mismatch"));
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
    assert!(out.passed(), "{}", out.checks_markdown());
}
