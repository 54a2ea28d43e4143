//! The library calls against the command line's own files and against
//! hand-derived cases.

use super::*;

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

#[test]
fn a_dict_spec_is_the_toml_file_it_stands_for() {
    // The same spec as a file and as a JSON object give the same design
    // file, byte for byte (the digest covers every number).
    let path = example("ch1_observer.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let table: toml::Value = toml::from_str(&text).unwrap();
    let json = serde_json::to_string(&table).unwrap();
    let from_file = Design::from_spec_file(&path).unwrap();
    let from_json = Design::from_spec(Source::Json {
        name: "spec (dict)",
        json: &json,
    })
    .unwrap();
    assert_eq!(from_file.json(), from_json.json());
    assert!(from_file.certified());
    assert_eq!(
        from_file.recipe(),
        crate::recipe::Recipe::name(&crate::recipe::observer::RECIPE)
    );
}

#[test]
fn a_null_and_a_bad_field_are_errors_naming_them() {
    let e = Design::from_spec(Source::Json {
        name: "spec (dict)",
        json: r#"{"vehicle": {"preset": null}}"#,
    })
    .unwrap_err();
    assert_eq!(e.exit_code, 2);
    assert!(e.message.contains("vehicle.preset"), "{}", e.message);
    assert!(e.message.contains("spec (dict)"), "{}", e.message);
    let e = Design::from_spec(Source::Json {
        name: "spec (dict)",
        json: "[1, 2]",
    })
    .unwrap_err();
    assert!(e.message.contains("table"), "{}", e.message);
}

#[test]
fn the_frozen_loop_is_bounded_by_gamma_and_tight_at_its_worst_speed() {
    // γ* bounds the exact H∞ norm of every frozen loop, and the design's
    // own tightness sweep names the ratio: at the sweep's ends the norm
    // is within that ratio of γ*.
    let d = Design::from_spec_file(&example("ch1_observer.toml")).unwrap();
    let s = d.scheduling();
    let (lo, hi) = (
        s["v_min_mps"].as_f64().unwrap(),
        s["v_max_mps"].as_f64().unwrap(),
    );
    let ratio = d.summary()["gamma_over_true_peak"].as_f64().unwrap();
    let mut worst: f64 = 0.0;
    for k in 0..=40 {
        let vx = lo + (hi - lo) * k as f64 / 40.0;
        let f = d.frozen_loop(vx).unwrap();
        let n = f.system.hinf_norm().unwrap();
        assert!(
            n <= d.gamma() * (1.0 + 1e-6),
            "vx {vx}: {n} > γ* {}",
            d.gamma()
        );
        worst = worst.max(n);
    }
    // A coarser grid than the design's 401 points sees at most its peak.
    assert!(d.gamma() / worst >= ratio * (1.0 - 1e-6));
    assert!(
        d.gamma() / worst <= ratio * 1.05,
        "{} vs {ratio}",
        d.gamma() / worst
    );
    let e = d.frozen_loop(hi + 1.0).unwrap_err();
    assert!(e.message.contains("outside"), "{}", e.message);
}

#[test]
fn norm_of_a_first_order_lag_is_its_dc_gain() {
    // 2/(s + 4): H∞ = 0.5 at ω = 0, H2 = sqrt(4/8) = 0.7071…
    let r = norm(&[vec![-4.0]], &[vec![2.0]], &[vec![1.0]], &[vec![0.0]]).unwrap();
    assert!((r["hinf"].as_f64().unwrap() - 0.5).abs() < 1e-9, "{r}");
    assert!(
        (r["h2"].as_f64().unwrap() - 0.5f64.sqrt()).abs() < 1e-9,
        "{r}"
    );
    let e = norm(&[vec![-4.0, 1.0]], &[vec![2.0]], &[vec![1.0]], &[vec![0.0]]).unwrap_err();
    assert_eq!(e.exit_code, 2);
}
