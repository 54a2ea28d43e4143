//! Chapter 2 end to end (quick mode), every variant (roll/pitch and planar
//! plant, wheel-speed and random-factor v̂x): the designs are certified,
//! both yaw-rate estimates track the measurement, and the comparison of
//! Observer 1 and Observer 2 is reported per seed as claims that require a
//! win on every seed.  On the design model identified with the book's model
//! (3.2) the claim does not hold (docs/theory/ch2.md#results): the
//! comparative claims are re-derived here from the per-seed numbers and the
//! documented finding — Observer 1 more accurate once the start is over and
//! lower on test 2's 2-norm, Observer 2 lower where the start (test 1 from
//! rest, test 2 from a zero initial estimate) sets the norm — is asserted,
//! so that a change of either is noticed.

use lpvev_apps::ch2::{self, design};
use lpvev_apps::RunOptions;

#[test]
fn chapter2_observers_compared_on_the_identified_model() {
    let out = ch2::run(&RunOptions { quick: true }).expect("chapter 2 runs");
    for c in &out.checks {
        println!("{} {} {}", c.name, c.passed, c.detail);
    }
    for c in &out.claims {
        println!("{} {} {}", c.id, c.reproduced, c.numbers);
    }
    // Every check holds in every variant (certificates, Assumption A1 of
    // the design model), and every claim other than the comparison
    // (yaw-rate tracking).
    for c in &out.checks {
        assert!(c.passed, "{}: {}", c.name, c.detail);
    }
    assert!(out.passed());
    for c in &out.claims {
        assert!(
            c.reproduced || comparative(&c.id),
            "{}: {}",
            c.id,
            c.numbers
        );
    }
    let s = &out.summary;
    let variants = s["variants"].as_object().expect("variants");
    assert_eq!(variants.len(), 3);
    check_variant(&out, s, "");
    for (key, v) in variants {
        check_variant(&out, v, &format!("{key}."));
    }
    assert!(
        out.claims_not_reproduced().count() > 0,
        "the comparison now holds: update the finding"
    );
    // The design model: the simulator's linearised values recomputed here
    // as twice the slope of its lateral tyre force at small slip and static
    // load, on the roll/pitch EGV (load-sensitive K_y).
    let dm = &s["design_model"];
    let p = lpvev_vehicle::presets::egv_ch2_rp();
    let h = 1e-5;
    for (k, t, fz) in [
        ("cf", &p.tyre_front, p.fz_static_front()),
        ("cr", &p.tyre_rear, p.fz_static_rear()),
    ] {
        let c_fd = (t.fy_pure(h, fz, t.mu_ref) - t.fy_pure(-h, fz, t.mu_ref)) / h;
        assert!((num(&dm["simulator"][k]) - c_fd).abs() < 1e-6 * c_fd);
    }
    assert_eq!(num(&dm["simulator"]["iz"]), p.iz);
    assert!(num(&dm["simulator"]["a21"]) > 5.0, "understeer: A21 > 0");
    assert!(num(&dm["design"]["a21"]).abs() > 0.0, "A1: observable");
    assert!(out
        .markdown
        .contains("## Variant: Planar plant (egv_ch2), random-factor v̂x"));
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

/// Whether a claim id is one of the Observer 1 / Observer 2 comparisons.
fn comparative(id: &str) -> bool {
    id.rsplit('.')
        .next()
        .is_some_and(|n| n.starts_with("observer1_beats_observer2_"))
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().expect("number in summary.json")
}

/// The claims of one variant (`prefix` of its claim names) against its
/// numbers, and the documented finding.
fn check_variant(out: &lpvev_apps::ChapterOutput, s: &serde_json::Value, prefix: &str) {
    let seeds = s["seeds"].as_array().expect("seeds");
    assert!(seeds.len() >= 2);
    let check = |name: String| {
        let id = format!("ch2.{name}");
        out.claims
            .iter()
            .find(|c| c.id == id)
            .unwrap_or_else(|| panic!("no claim {id}"))
            .reproduced
    };
    for test in ["test1", "test2"] {
        let t = &s["tables"][test];
        for metric in ["norm2", "norm_inf"] {
            let (o1, o2) = (num(&t["observer1"][metric]), num(&t["observer2"][metric]));
            // The improvement is recomputed from the table rows.
            let impr = num(&t["improvement_percent"][metric]);
            assert!((impr - 100.0 * (o2 - o1) / o2).abs() < 1e-9);
            // The claims say what the numbers say.
            assert_eq!(
                check(format!("{prefix}observer1_beats_observer2_{test}_{metric}")),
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
                    "{prefix}observer1_beats_observer2_{test}_{metric}_every_seed"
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
        for sd in seeds {
            let g = |o: &str, m: &str| num(&sd[test][o][m]);
            // After the start Observer 1 (output injection) is the more
            // accurate against the true sideslip: the design model is off.
            assert!(
                g("observer1", "rms_true_settled") < g("observer2", "rms_true_settled"),
                "{prefix}{test} seed {}",
                sd["seed"]
            );
            // Observer 1's ∞-norm is set in the first second: the start.
            assert!(g("observer1", "norm_inf_t") < 1.0, "{prefix}{test}");
        }
    }
    // Test 1 (from rest, through v_x < 1 m/s): Observer 2 lower on both
    // norms; test 2: Observer 1 lower 2-norm; on every seed.
    for sd in seeds {
        let g = |t: &str, o: &str, m: &str| num(&sd[t][o][m]);
        for m in ["norm2", "norm_inf"] {
            assert!(g("test1", "observer2", m) < g("test1", "observer1", m));
        }
        assert!(g("test2", "observer1", "norm2") < g("test2", "observer2", "norm2"));
    }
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
    for c in &out.claims {
        assert!(
            c.reproduced || comparative(&c.id),
            "{}: {}",
            c.id,
            c.numbers
        );
    }
}
