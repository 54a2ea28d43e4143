//! The exact inputs the fuzzing found, each fixed in its reader.

use super::fixtures::*;
use super::*;

fn message(e: &CliError, path: &Path) -> String {
    let msg = e.to_string();
    assert_eq!(e.exit_code(), 2, "{msg}");
    assert!(msg.contains(&path.display().to_string()), "{msg}");
    msg
}

#[test]
fn a_spec_that_is_not_utf8_is_refused_with_its_line_and_column() {
    let dir = scratch("reg-utf8-spec");
    let p = dir.join("spec.toml");
    // `preset = "egv` is 13 characters: the bad byte is column 14.
    std::fs::write(&p, b"[vehicle]\npreset = \"egv\xff_ch2\"\n").expect("write");
    let msg = message(&read_toml::<DesignSpec>(&p).expect_err("not UTF-8"), &p);
    assert!(
        msg.contains("line 2, column 14") && msg.contains("0xFF"),
        "{msg}"
    );
}

#[test]
fn a_design_file_that_is_not_utf8_is_refused_with_its_line() {
    let dir = scratch("reg-utf8-design");
    let p = dir.join("design.json");
    let mut bytes = crate::integrity::sealed_text(&mut observer().clone())
        .expect("sealed")
        .into_bytes();
    // Before the first character of line 3.
    let at = 1 + bytes
        .iter()
        .enumerate()
        .filter(|(_, &b)| b == b'\n')
        .nth(1)
        .expect("3 lines")
        .0;
    bytes.insert(at, 0xfe);
    std::fs::write(&p, &bytes).expect("write");
    let msg = message(&AnyDesign::read(&p).expect_err("not UTF-8"), &p);
    assert!(
        msg.contains("line 3, column 1") && msg.contains("0xFE"),
        "{msg}"
    );
}

#[test]
fn an_sdpa_error_names_the_file_and_the_line() {
    let dir = scratch("reg-sdpa");
    let p = dir.join("bad.dat-s");
    std::fs::write(&p, "1\n1\n{2}\n1.0\n0 1 1 1 x\n").expect("write");
    let msg = message(&crate::sdp::read_problem(&p).expect_err("bad value"), &p);
    assert!(msg.contains("line 5") && msg.contains("'x'"), "{msg}");
}

#[test]
fn malformed_recipe_data_of_a_book_design_is_refused_naming_the_file_and_field() {
    let dir = scratch("reg-book");
    let p = dir.join("design.json");
    let cases: [(&DetailedDesign, &str, &str); 3] = [
        (smo(), "f", "f"),
        (smo(), "c2", "c2"),
        (detector(), "g2", "g2"),
    ];
    for (d, key, field) in cases {
        let mut v = serde_json::to_value(d).expect("json");
        v[key] = serde_json::json!([]);
        std::fs::write(&p, serde_json::to_vec_pretty(&v).expect("json")).expect("write");
        let e = open_design(&p).expect_err("malformed");
        assert!(matches!(e, CliError::Input { .. }), "{e:?}");
        let msg = message(&e, &p);
        assert!(msg.contains(&format!("`{field}")), "{msg}");
    }
    // And the gain of a delayed feedback.
    let mut v = serde_json::to_value(book_design_of("ch6_delayed_feedback.toml")).expect("json");
    v["gains"][0] = serde_json::json!([[1.0, 2.0]]);
    std::fs::write(&p, serde_json::to_vec_pretty(&v).expect("json")).expect("write");
    let msg = message(&AnyDesign::read(&p).expect_err("short gain"), &p);
    assert!(msg.contains("`gains[0]`"), "{msg}");
}

#[test]
fn a_map_without_steering_for_a_design_that_needs_it_names_the_map() {
    let dir = scratch("reg-map");
    let p = dir.join("columns.toml");
    let text = "[time]\ncolumn = \"t_s\"\n[yaw_rate]\ncolumn = \"r_meas_radps\"\n[speed]\ncolumn = \"vx_wheel_mps\"\n";
    std::fs::write(&p, text).expect("write");
    let map: ColumnMap = read_toml(&p).expect("valid TOML");
    let cols = map.resolve().expect("resolves");
    let any = AnyDesign::Bicycle(Box::new(observer().clone()));
    let msg = message(
        &crate::replay::check_map(&p, &cols, &any).expect_err("no steering"),
        &p,
    );
    assert!(msg.contains("`steering`"), "{msg}");
}

#[test]
fn an_unknown_campaign_metric_names_the_file_and_the_field_and_writes_nothing() {
    let dir = scratch("reg-metric");
    let scenario = String::from_utf8(examples(&["scenario_sine.toml"]).remove(0))
        .expect("utf-8")
        .replace("duration = \"6 s\"", "duration = \"0.05 s\"")
        .replace("start = \"1 s\"", "start = \"0.01 s\"")
        .replace("at = \"4 s\"", "at = \"0.02 s\"");
    std::fs::write(dir.join("scenario.toml"), scenario).expect("scenario");
    let design = dir.join("design.json");
    std::fs::write(
        &design,
        crate::integrity::sealed_text(&mut observer().clone())
            .expect("sealed")
            .into_bytes(),
    )
    .expect("design");
    let p = dir.join("campaign.toml");
    std::fs::write(
        &p,
        "scenario = \"scenario.toml\"\nmetric = \"3 parsecs\"\n[sweep]\nseeds = [1, 2]\n",
    )
    .expect("write");
    let out = dir.join("out");
    let e = crate::campaign::run(&p, Some(&design), None, &out, false, false, true, false)
        .expect_err("unknown metric");
    let msg = message(&e, &p);
    assert!(
        msg.contains("`metric`") && msg.contains("3 parsecs"),
        "{msg}"
    );
    assert!(!out.exists());
}
