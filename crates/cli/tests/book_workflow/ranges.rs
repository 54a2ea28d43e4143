//! The `[scheduling]` range reaches the chapter 6 and 7 designs; bad
//! chapter 3 and 5 fields are exit 2 naming the field.

use super::*;

#[test]
fn chapter_6_and_7_designs_follow_the_scheduling_range() {
    let dir = scratch("range");
    // Chapter 7: the rectangle polytope of [scheduling].
    let base7 = std::fs::read_to_string(example("ch7_input_constrained.toml")).unwrap();
    let (o, a) = design_text(&dir, "ch7a", &base7);
    ok(&o);
    let (o, b) = design_text(
        &dir,
        "ch7b",
        &base7.replace("v_min = \"5 m/s\"", "v_min = \"10 m/s\""),
    );
    ok(&o);
    let (a, b) = (json(&a), json(&b));
    assert_eq!(a["scheduling"]["v_min_mps"].as_f64(), Some(5.0));
    assert_eq!(b["scheduling"]["v_min_mps"].as_f64(), Some(10.0));
    assert!(b["scheduling"]["map"].as_str().unwrap().contains("10"));
    assert_ne!(a["gains"], b["gains"]);

    // Chapter 6: designed at the middle speed, verified over the range.
    let base6 = std::fs::read_to_string(example("ch6_delayed_feedback.toml")).unwrap();
    let (o, a) = design_text(&dir, "ch6a", &base6);
    ok(&o);
    let (o, b) = design_text(
        &dir,
        "ch6b",
        &base6
            .replace("v_min = \"20 m/s\"", "v_min = \"16 m/s\"")
            .replace("v_max = \"30 m/s\"", "v_max = \"24 m/s\""),
    );
    ok(&o);
    let (a, b) = (json(&a), json(&b));
    assert_eq!(a["design_speed_mps"].as_f64(), Some(25.0));
    assert_eq!(b["design_speed_mps"].as_f64(), Some(20.0));
    assert_ne!(a["gains"], b["gains"]);
    let checks = b["range_delay_margins"].as_array().unwrap();
    let speeds: Vec<f64> = checks
        .iter()
        .map(|c| c["vx_mps"].as_f64().unwrap())
        .collect();
    assert!(
        speeds.contains(&16.0) && speeds.contains(&24.0),
        "{speeds:?}"
    );
    let tau = b["tau_max_s"].as_f64().unwrap();
    assert!(checks
        .iter()
        .all(|c| c["delay_margin_s"].as_f64().unwrap() > tau));
}

#[test]
fn bad_chapter_3_and_5_fields_are_exit_2_naming_the_field() {
    let dir = scratch("bad");
    let ch3 = std::fs::read_to_string(example("ch3_finite_frequency_observer.toml")).unwrap();
    let ch5 = std::fs::read_to_string(example("ch5_output_feedback.toml")).unwrap();
    for (name, text, field) in [
        (
            "band",
            ch3.replace("\"0.4 Hz\"", "\"-1 Hz\""),
            "recipe.band",
        ),
        (
            "band_unit",
            ch3.replace("\"0.4 Hz\"", "\"0.4 kHz\""),
            "recipe.band",
        ),
        (
            "disk",
            ch3.replace("disk_radius = 500.0", "disk_radius = 600.0"),
            "recipe.disk_radius",
        ),
        (
            "center",
            ch3.replace("disk_center = -500.0", "disk_center = 5.0"),
            "recipe.disk_center",
        ),
        (
            "dev",
            ch3.replace("\"20 %\"", "\"120 %\""),
            "recipe.stiffness_deviation",
        ),
        (
            "polytope",
            ch3.replace("polytope = \"chord\"", "polytope = \"rectangle\""),
            "scheduling.polytope",
        ),
        (
            "uncertainty",
            format!("{ch3}\n[uncertainty]\ncornering_stiffness = 0.1\n"),
            "uncertainty",
        ),
        (
            "coupling",
            ch3.replace("\"as_printed\"", "\"loose\""),
            "coupling",
        ),
        (
            "eps",
            ch5.replace(
                "epsilons = [1.0, 3.1622776601683795, 10.0, 31.622776601683793]",
                "epsilons = [1.0, -2.0]",
            ),
            "recipe.epsilons",
        ),
        (
            "eps_empty",
            ch5.replace(
                "epsilons = [1.0, 3.1622776601683795, 10.0, 31.622776601683793]",
                "epsilons = []",
            ),
            "recipe.epsilons",
        ),
        (
            "effort",
            ch5.replace("effort_weight = 0.05", "effort_weight = -1.0"),
            "recipe.effort_weight",
        ),
        (
            "book_uncertainty",
            format!("{ch5}\n[uncertainty]\nmass = 0.1\n"),
            "uncertainty",
        ),
    ] {
        let (o, out) = design_text(&dir, name, &text);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(field), "{name}: `{field}` not in {err}");
        assert!(!out.exists(), "{name}: no design file on error");
    }
}
