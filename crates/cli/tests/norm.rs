//! `lpvev norm` as a user meets it: the text and JSON reports against
//! hand-computed norms, unstable systems, and malformed input (exit 2,
//! nothing on stdout, the field named).

use std::path::PathBuf;
use std::process::{Command, Output};

fn lpvev(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lpvev"))
        .args(args)
        .output()
        .expect("the lpvev binary runs")
}

fn file(tag: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("lpvev-norm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    let path: PathBuf = dir.join(format!("{tag}.json"));
    std::fs::write(&path, text).expect("write test file");
    path.to_string_lossy().into_owned()
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = lpvev(args);
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object on stdout")
}

#[test]
fn second_order_resonance_matches_the_hand_values() {
    // ω²/(s² + 2ζωs + ω²), ζ = 0.1, ω = 2: peak 1/(2ζ√(1 − ζ²)) at
    // ω√(1 − 2ζ²); ‖G‖₂² = ω/(4ζ) = 5; poles −0.2 ± 2√0.99 j.
    let f = file(
        "resonance",
        r#"{"a": [[0, 1], [-4, -0.4]], "b": [[0], [1]], "c": [[4, 0]], "d": [[0]]}"#,
    );
    let v = json(&["norm", &f, "--json"]);
    let peak = 1.0 / (0.2 * 0.99f64.sqrt());
    assert!((v["hinf"].as_f64().unwrap() - peak).abs() < 1e-7 * peak);
    let w = 2.0 * (1.0 - 0.02f64).sqrt();
    assert!((v["hinf_frequency"].as_f64().unwrap() - w).abs() < 1e-3 * w);
    assert!((v["h2"].as_f64().unwrap() - 5f64.sqrt()).abs() < 1e-9);
    assert_eq!(v["stable"], true);
    let poles = v["poles"].as_array().unwrap();
    assert_eq!(poles.len(), 2);
    for p in poles {
        assert!((p[0].as_f64().unwrap() + 0.2).abs() < 1e-12);
        assert!((p[1].as_f64().unwrap().abs() - 2.0 * 0.99f64.sqrt()).abs() < 1e-12);
    }
    let text = lpvev(&["norm", &f]);
    assert!(text.status.success());
    let s = String::from_utf8_lossy(&text.stdout);
    assert!(
        s.contains("H∞ norm") && s.contains("H2 norm") && s.contains("poles"),
        "{s}"
    );
}

#[test]
fn feedthrough_makes_h2_infinite() {
    // 1/(s + 1) + 2: H∞ = 3 at ω = 0, H2 infinite.
    let f = file(
        "feedthrough",
        r#"{"a": [[-1]], "b": [[1]], "c": [[1]], "d": [[2]]}"#,
    );
    let v = json(&["norm", &f, "--json"]);
    assert!((v["hinf"].as_f64().unwrap() - 3.0).abs() < 1e-8);
    assert!(v["h2"].is_null());
}

#[test]
fn unstable_system_reports_stable_false_and_null_norms() {
    let f = file(
        "unstable",
        r#"{"a": [[1, 0], [0, -2]], "b": [[1], [1]], "c": [[1, 1]], "d": [[0]]}"#,
    );
    let v = json(&["norm", &f, "--json"]);
    assert_eq!(v["stable"], false);
    assert!(v["hinf"].is_null() && v["h2"].is_null() && v["hinf_frequency"].is_null());
    assert_eq!(v["poles"].as_array().unwrap().len(), 2);
}

#[test]
fn malformed_input_names_the_field_and_exits_2() {
    let cases = [
        ("missing", r#"{"a": [[-1]], "b": [[1]], "c": [[1]]}"#, "`d`"),
        (
            "not-number",
            r#"{"a": [[-1]], "b": [["x"]], "c": [[1]], "d": [[0]]}"#,
            "`b`",
        ),
        (
            "ragged",
            r#"{"a": [[-1, 0], [1]], "b": [[1], [0]], "c": [[1, 0]], "d": [[0]]}"#,
            "`A`",
        ),
        (
            "dims",
            r#"{"a": [[-1, 0], [0, -2]], "b": [[1]], "c": [[1, 0]], "d": [[0]]}"#,
            "`B`",
        ),
        ("syntax", r#"{"a": [[-1]], "#, "not valid JSON"),
        ("top", r#"[1, 2]"#, "object"),
    ];
    for (tag, text, needle) in cases {
        let f = file(tag, text);
        for args in [vec!["norm", f.as_str()], vec!["norm", f.as_str(), "--json"]] {
            let out = lpvev(&args);
            assert_eq!(out.status.code(), Some(2), "{tag}");
            assert!(
                out.stdout.is_empty(),
                "{tag}: stdout {:?}",
                String::from_utf8_lossy(&out.stdout)
            );
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(err.contains(needle), "{tag}: stderr {err}");
        }
    }
    let out = lpvev(&["norm", "/nonexistent/system.json"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
}
