//! The README's walk "From a log of your car to a certified observer",
//! run as written: its shell block, with `lpvev` the binary under test, in
//! a scratch folder holding the workspace's examples.

mod common;

use std::path::Path;
use std::process::Command;

use common::{json, scratch};

/// The shell lines of the README section's code block (continuations joined).
fn readme_commands() -> Vec<String> {
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md"))
            .expect("README");
    let at = readme
        .find("## From a log of your car to a certified observer")
        .expect("the README section");
    let block = readme[at..]
        .split("```sh\n")
        .nth(1)
        .and_then(|b| b.split("\n```").next())
        .expect("its code block");
    let mut lines: Vec<String> = Vec::new();
    let mut joined = String::new();
    for l in block.lines() {
        let code = l.split("  # ").next().unwrap_or(l).trim_end();
        if let Some(head) = code.strip_suffix('\\') {
            joined.push_str(head);
        } else {
            joined.push_str(code);
            lines.push(std::mem::take(&mut joined));
        }
    }
    lines
}

#[test]
fn the_readme_walk_from_a_log_to_an_observer_runs_as_written() {
    let dir = scratch("from-a-log");
    std::os::unix::fs::symlink(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples"),
        dir.join("examples"),
    )
    .expect("examples link");
    let bin = env!("CARGO_BIN_EXE_lpvev");
    for line in readme_commands() {
        let cmd = line.replace("lpvev ", &format!("{bin} "));
        let out = Command::new("sh")
            .arg("-c")
            .arg(&cmd)
            .current_dir(&dir)
            .output()
            .expect("sh");
        assert!(
            out.status.success(),
            "`{line}` failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // What the user gave is kept exactly (independent truth: the known file).
    let v: toml::Table =
        toml::from_str(&std::fs::read_to_string(dir.join("identified_car/vehicle.toml")).unwrap())
            .unwrap();
    let veh = v["vehicle"].as_table().unwrap();
    let num = |k: &str| veh[k].as_float().unwrap();
    assert_eq!((num("m"), num("lf"), num("lr")), (1450.0, 1.05, 1.60));
    // The identified stiffnesses of the single-track model against the
    // preset's tyres (their slope at the static load, docs/theory/simulator.md):
    // the book's model on the roll/pitch body is biased (the issue's
    // −20…−30 %), not wrong by a factor.
    let p = lpvev_vehicle::presets::sedan_c_class();
    let truth = lpvev_apps::design_model::bicycle(&p);
    for (k, t) in [("cf", truth.cf), ("cr", truth.cr)] {
        let x = num(k);
        assert!(x > 0.5 * t && x < 1.5 * t, "{k} = {x} vs the tyres' {t}");
    }
    // The three observers replayed the second drive, with the second
    // output's columns only where it is measured, and beat the estimate
    // β̂ = 0.
    for (run, ay) in [
        ("replay_r", false),
        ("replay_ay", true),
        ("replay_blend", true),
        ("replay_blend_roll", true),
        ("replay_blend_roll_online", true),
        ("replay_blend_gnss", true),
    ] {
        let m = json(&dir.join(run).join("metrics.json"));
        let (e, peak, b) = (
            m["beta_error_rms_rad"].as_f64().unwrap(),
            m["beta_error_max_rad"].as_f64().unwrap(),
            m["beta_ref_rms_rad"].as_f64().unwrap(),
        );
        eprintln!("{run}: β error RMS {e:.3e} rad, peak {peak:.3e} rad (β RMS {b:.3e} rad)");
        assert!(e < 0.6 * b, "{run}: β error RMS {e} vs β RMS {b}");
        let header = std::fs::read_to_string(dir.join(run).join("replay.csv")).unwrap();
        let header = header.lines().next().unwrap();
        assert_eq!(header.contains("innovation_ay_mps2"), ay, "{run}: {header}");
        assert_eq!(
            header.contains("beta_observer_rad"),
            run.starts_with("replay_blend"),
            "{run}: {header}"
        );
    }
    // The roll gradient identify reports from the roll-rate gyro against
    // the simulator's true roll (least squares of `roll_rad` on the
    // reading along the identification drive), and the example's value is
    // what identify reports.
    let trace = std::fs::read_to_string(dir.join("run_ident_car/trace.csv")).unwrap();
    let mut lines = trace.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (ka, kp) = (
        head.iter().position(|h| *h == "ay_meas_mps2").unwrap(),
        head.iter().position(|h| *h == "roll_rad").unwrap(),
    );
    let (a, phi): (Vec<f64>, Vec<f64>) = lines
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            (v[ka].parse::<f64>().unwrap(), v[kp].parse::<f64>().unwrap())
        })
        .unzip();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (ma, mp) = (mean(&a), mean(&phi));
    let saa: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let sap: f64 = a.iter().zip(&phi).map(|(x, y)| (x - ma) * (y - mp)).sum();
    let truth = sap / saa;
    let id = json(&dir.join("identified_car_roll/identification.json"));
    let k = id["fit"]["roll_gradient_rad_per_mps2"].as_f64().unwrap();
    eprintln!("roll gradient: identified {k:.5e}, true roll {truth:.5e} rad per m/s²");
    assert_eq!(id["fit"]["roll_source"], "roll_rate");
    assert!((k / truth - 1.0).abs() < 0.03, "{k} vs {truth}");
    let example: toml::Table = toml::from_str(
        &std::fs::read_to_string(dir.join("examples/observer_from_log_blend_roll.toml")).unwrap(),
    )
    .unwrap();
    let written = example["recipe"]["roll_gradient"].as_float().unwrap();
    assert!(
        (written / k - 1.0).abs() < 0.01,
        "example {written} vs identify {k}"
    );
    // The blended design's own observer is the observer of observer_ay
    // (the same spec without the crossover): its column is that replay's
    // estimate.
    let column = |run: &str, name: &str| -> Vec<String> {
        let text = std::fs::read_to_string(dir.join(run).join("replay.csv")).unwrap();
        let mut lines = text.lines();
        let k = lines
            .next()
            .unwrap()
            .split(',')
            .position(|c| c == name)
            .expect(name);
        lines
            .map(|l| l.split(',').nth(k).unwrap().to_string())
            .collect()
    };
    assert_eq!(
        column("replay_blend", "beta_observer_rad"),
        column("replay_ay", "beta_hat_rad")
    );
    let _ = std::fs::remove_dir_all(&dir);
}
