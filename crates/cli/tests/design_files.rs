//! The design files kept in `tests/data/designs/` (format 1) and
//! `tests/data/designs/format2/`, one per recipe each, were written by
//! earlier lpvevs from the `examples/ch*.toml` specs (the
//! `state_feedback_quadratic` one from `ch1_state_feedback.toml` with that
//! kind and without `taus`).  Every later lpvev must read them: `export`
//! verifies their digest and writes code, `simulate` runs each one on its
//! example scenario.

mod common;

use common::{lpvev, ok, s, scratch, stderr};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Every recipe and the scenario its design is simulated on.
const KEPT: [(&str, &str); 9] = [
    ("observer", "scenario_sine.toml"),
    ("state_feedback_quadratic", "scenario_sine.toml"),
    ("state_feedback_poly_quadratic", "scenario_sine.toml"),
    ("sliding_mode_observer", "scenario_ch2.toml"),
    ("finite_frequency_observer", "scenario_ch2.toml"),
    ("fault_detector", "scenario_fault.toml"),
    ("output_feedback", "scenario_ch5.toml"),
    ("delayed_feedback", "scenario_ch6.toml"),
    ("input_constrained", "scenario_ch7.toml"),
];

/// The kept design files: format 1 (`tests/data/designs/`, written before
/// the one envelope) and format 2 (`tests/data/designs/format2/`, written
/// by the lpvev that introduced it), each with its format tag.
const FORMATS: [(&str, &str); 2] = [("", "lpvev-design/1"), ("format2", "lpvev-design/2")];

fn kept_in(folder: &str, recipe: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/designs")
        .join(folder)
        .join(format!("{recipe}.json"))
}

fn kept(recipe: &str) -> PathBuf {
    kept_in("", recipe)
}

#[test]
fn every_kept_design_file_names_its_recipe_and_carries_a_digest() {
    for ((folder, format), (recipe, _)) in FORMATS.iter().flat_map(|f| KEPT.map(|k| (*f, k))) {
        let v = common::json(&kept_in(folder, recipe));
        assert_eq!(v["format"], format, "{recipe}");
        assert_eq!(v["recipe"], recipe);
        assert_eq!(v["spec"]["recipe"]["kind"], recipe);
        assert_eq!(v["integrity"]["algorithm"], "sha-256", "{recipe}");
        assert!(v["gamma"].as_f64().is_some(), "{recipe}");
        assert_eq!(v["certificate"]["holds"], true, "{recipe}");
    }
}

#[test]
fn every_kept_design_file_exports_with_its_digest_verified() {
    let dir = scratch("kept-export");
    for ((folder, _), (recipe, _)) in FORMATS.iter().flat_map(|f| KEPT.map(|k| (*f, k))) {
        let h = dir.join(format!("{recipe}{folder}.h"));
        let r = dir.join(format!("{recipe}{folder}.rs"));
        let o = lpvev(&[
            "export",
            &s(&kept_in(folder, recipe)),
            "--c",
            &s(&h),
            "--rust",
            &s(&r),
            "--quiet",
        ]);
        ok(&o);
        assert!(stderr(&o).is_empty(), "{recipe}: {}", stderr(&o));
        let header = std::fs::read_to_string(&h).unwrap();
        assert!(header.contains("#ifndef"), "{recipe}");
        assert!(std::fs::metadata(&r).unwrap().len() > 100, "{recipe}");
    }
}

#[test]
fn every_kept_design_file_simulates_on_its_example_scenario() {
    let dir = scratch("kept-simulate");
    for ((folder, _), (recipe, scenario)) in FORMATS.iter().flat_map(|f| KEPT.map(|k| (*f, k))) {
        let out = dir.join(format!("{recipe}{folder}"));
        let o = lpvev(&[
            "simulate",
            &common::example(scenario),
            "--design",
            &s(&kept_in(folder, recipe)),
            "-o",
            &s(&out),
            "--quiet",
        ]);
        ok(&o);
        let m = common::json(&out.join("metrics.json"));
        assert!(m["t_end_s"].as_f64().is_some(), "{recipe}: {m}");
        // The run folder keeps the design file as read.
        let d = common::json(&out.join("design.json"));
        assert_eq!(d["recipe"], recipe);
    }
}

/// The example spec each kept file was designed from.
const SPECS: [(&str, &str); 8] = [
    ("observer", "ch1_observer.toml"),
    ("state_feedback_poly_quadratic", "ch1_state_feedback.toml"),
    ("sliding_mode_observer", "ch2_sliding_mode_observer.toml"),
    (
        "finite_frequency_observer",
        "ch3_finite_frequency_observer.toml",
    ),
    ("fault_detector", "ch4_fault_detector.toml"),
    ("output_feedback", "ch5_output_feedback.toml"),
    ("delayed_feedback", "ch6_delayed_feedback.toml"),
    ("input_constrained", "ch7_input_constrained.toml"),
];

/// The keys of a JSON object, sorted.
fn keys(v: &serde_json::Value) -> Vec<String> {
    let mut k: Vec<String> = v
        .as_object()
        .map(|o| o.keys().cloned().collect())
        .unwrap_or_default();
    k.sort();
    k
}

/// The keys of format 2 that a kept file of format 1 maps to, by the
/// table of `crates/cli/SPECS.md` ("Design file"): `details.K` → `K`,
/// `details.sample_rate` → `certificate.sample_rate`, the bicycle
/// layout's certificate gains `grid_summary` and its scheduling `map`,
/// and a `null` `beta`, `tau` or `robustness` is left out.
fn format2_keys(old: &Value) -> (Vec<String>, Vec<String>, Vec<String>) {
    let drop_null = |v: &Value, k: &str| v.get(k).is_some_and(Value::is_null);
    let mut top: Vec<String> = keys(old)
        .into_iter()
        .filter(|k| k != "details" && !drop_null(old, k))
        .collect();
    let mut cert: Vec<String> = keys(&old["certificate"])
        .into_iter()
        .filter(|k| !drop_null(&old["certificate"], k))
        .collect();
    let mut sched = keys(&old["scheduling"]);
    match old.get("details") {
        Some(d) => {
            for k in keys(d) {
                if k == "sample_rate" {
                    cert.push(k);
                } else {
                    top.push(k);
                }
            }
        }
        None => {
            cert.push("grid_summary".into());
            sched.push("map".into());
        }
    }
    top.sort();
    cert.sort();
    sched.sort();
    (top, cert, sched)
}

#[test]
fn a_design_written_now_has_the_kept_keys_in_format_2_and_reads_back() {
    let dir = scratch("kept-rewrite");
    for (recipe, spec) in SPECS {
        let out = dir.join(format!("{recipe}.json"));
        ok(&lpvev(&[
            "design",
            &common::example(spec),
            "-o",
            &s(&out),
            "--quiet",
        ]));
        let (new, old) = (common::json(&out), common::json(&kept(recipe)));
        assert_eq!(new["format"], "lpvev-design/2", "{recipe}");
        let (top, cert, sched) = format2_keys(&old);
        assert_eq!(keys(&new), top, "{recipe}");
        assert_eq!(keys(&new["certificate"]), cert, "{recipe}");
        assert_eq!(keys(&new["scheduling"]), sched, "{recipe}");
        // And exactly the keys of the kept file of format 2.
        let two = common::json(&kept_in("format2", recipe));
        for part in ["", "certificate", "scheduling"] {
            let (a, b) = if part.is_empty() {
                (&new, &two)
            } else {
                (&new[part], &two[part])
            };
            assert_eq!(keys(a), keys(b), "{recipe} {part}");
        }
        assert_eq!(new["spec"], old["spec"], "{recipe}");
        let h = dir.join(format!("{recipe}.h"));
        ok(&lpvev(&["export", &s(&out), "--c", &s(&h), "--quiet"]));
    }
}
