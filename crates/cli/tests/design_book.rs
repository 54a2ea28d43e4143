//! `lpvev design` with the chapter 2–7 recipes: every example spec designs
//! and certifies (exit 0, a parseable design file, finite γ*, positive LMI
//! margin, the grid verification's own bounds respected), bad specs are
//! exit 2 naming the field, and `simulate` refuses `--observer` with a
//! chapter-2 design.

use std::path::{Path, PathBuf};
use std::process::Output;

mod common;

/// Runs the binary in the workspace folder.
fn lpvev(args: &[&str]) -> Output {
    common::lpvev_in(&repo(), args)
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lpvev-design-book-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn design(example: &str) -> (Output, Option<serde_json::Value>) {
    let out = scratch(&format!("{example}.json"));
    let o = lpvev(&[
        "design",
        &format!("examples/{example}.toml"),
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let v = std::fs::read_to_string(&out)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    (o, v)
}

fn num(v: &serde_json::Value, path: &[&str]) -> f64 {
    let mut x = v;
    for k in path {
        x = &x[*k];
    }
    x.as_f64().unwrap_or(f64::NAN)
}

#[test]
fn every_chapter_example_designs_and_certifies() {
    for (example, recipe) in [
        ("ch2_sliding_mode_observer", "sliding_mode_observer"),
        ("ch3_finite_frequency_observer", "finite_frequency_observer"),
        ("ch4_fault_detector", "fault_detector"),
        ("ch5_output_feedback", "output_feedback"),
        ("ch6_delayed_feedback", "delayed_feedback"),
        ("ch7_input_constrained", "input_constrained"),
    ] {
        let (o, v) = design(example);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{example}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v = v.unwrap_or_else(|| panic!("{example}: design.json parses"));
        assert_eq!(v["recipe"], recipe);
        let gamma = num(&v, &["gamma"]);
        assert!(gamma.is_finite() && gamma > 0.0, "{example}: γ = {gamma}");
        assert!(num(&v, &["certificate", "lmi_margin"]) > 0.0, "{example}");
        assert_eq!(v["certificate"]["holds"], true);
        let gains = v["gains"].as_array().expect("gains");
        assert!(!gains.is_empty(), "{example}: gains");
        assert!(gains
            .iter()
            .flat_map(|g| g.as_array().unwrap())
            .flat_map(|r| r.as_array().unwrap())
            .all(|x| x.as_f64().is_some_and(f64::is_finite)));
        // Independent of the LMI: the frozen-parameter numbers respect γ*.
        match recipe {
            "fault_detector" => {
                let beta = num(&v, &["beta"]);
                assert!(beta > 0.0);
                assert!(num(&v, &["worst_fault_gain"]) >= beta * (1.0 - 1e-6));
                assert!(num(&v, &["worst_disturbance_gain"]) <= gamma * (1.0 + 1e-6));
            }
            "delayed_feedback" => {
                assert!(num(&v, &["worst_delay_margin_s"]) > num(&v, &["tau_max_s"]));
            }
            "input_constrained" => {
                assert!(num(&v, &["gamma1"]) >= num(&v, &["gamma1_star"]));
            }
            "finite_frequency_observer" => {
                assert!(num(&v, &["certificate", "grid_worst_hinf"]) <= gamma * (1.0 + 1e-6));
                assert!(num(&v, &["certificate", "worst_disk_excess"]) < 0.0);
            }
            "output_feedback" => {
                assert!(num(&v, &["analysis_gamma"]) <= gamma * (1.0 + 1e-4));
            }
            _ => {}
        }
    }
}

fn bad_spec(name: &str, text: &str) -> Output {
    let path = scratch(&format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    lpvev(&[
        "design",
        path.to_str().unwrap(),
        "-o",
        scratch(&format!("{name}.json")).to_str().unwrap(),
        "--quiet",
    ])
}

const HEAD: &str =
    "[vehicle]\npreset = \"egv_ch4\"\n[scheduling]\nv_min = \"1 m/s\"\nv_max = \"10 m/s\"\n";

#[test]
fn bad_recipe_options_are_exit_2_naming_the_field() {
    let o = bad_spec(
        "unknown",
        &format!("{HEAD}[recipe]\nkind = \"fault_detector\"\nbandwidth = 1.0\n"),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("bandwidth"), "{err}");

    for (name, body, field) in [
        (
            "band",
            "kind = \"fault_detector\"\nband_hz = -1.0\n",
            "band_hz",
        ),
        (
            "kmin",
            "kind = \"sliding_mode_observer\"\nk_min = 1.5\n",
            "k_min",
        ),
        (
            "tau",
            "kind = \"delayed_feedback\"\ntau_max = \"-5 ms\"\n",
            "tau_max",
        ),
        (
            "g1",
            "kind = \"input_constrained\"\ngamma1_factor = 0.5\n",
            "gamma1_factor",
        ),
    ] {
        let o = bad_spec(name, &format!("{HEAD}[recipe]\n{body}"));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains(field), "{name}: {err}");
    }
}

#[test]
fn simulate_refuses_an_observer_based_run_of_a_chapter_2_design() {
    // `--observer` makes a state feedback observer-based; a
    // sliding_mode_observer design simulates on its own
    // (tests/smo_workflow/), not as a feedback.
    let path = scratch("refused.json");
    let o = lpvev(&[
        "design",
        "examples/ch2_sliding_mode_observer.toml",
        "-o",
        path.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0));
    let run = scratch("refused_run").join("run");
    let o = lpvev(&[
        "simulate",
        "examples/scenario_ch2.toml",
        "--design",
        path.to_str().unwrap(),
        "--observer",
        path.to_str().unwrap(),
        "-o",
        run.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--observer"), "{err}");
    assert!(!run.exists());
}
