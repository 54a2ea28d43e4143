//! `lpvev identify` end to end: a log of the nonlinear simulator
//! (`lpvev simulate`) identified, its `vehicle.toml` designed on
//! (`lpvev design`, a spec without a preset) and the design replayed on the
//! log; bad logs refused with exit 2 and nothing written.
//!
//! Independent truths: the simulator's own parameters (`egv_ch2`: `I_z`,
//! and the axle stiffness `2 c_Ky F_z0` of its tyres at the static load),
//! its true sideslip (the replay's reference column), and the design on
//! the simulator's preset replayed on the same log.

mod common;

use common::*;
use serde_json::Value;

fn read_json(p: &std::path::Path) -> Value {
    serde_json::from_slice(&std::fs::read(p).expect("file")).expect("json")
}

/// Simulates the identification scenario with `seed` into `dir/run_<seed>`.
fn simulate(dir: &std::path::Path, seed: u32) -> String {
    let text = std::fs::read_to_string(example("scenario_identify.toml"))
        .unwrap()
        .replace("seed = 11", &format!("seed = {seed}"))
        .replace("seed = 3", &format!("seed = {}", seed + 100));
    let scenario = dir.join(format!("scenario_{seed}.toml"));
    std::fs::write(&scenario, text).unwrap();
    let run = dir.join(format!("run_{seed}"));
    let design =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/designs/observer.json");
    ok(&lpvev(&[
        "simulate",
        scenario.to_str().unwrap(),
        "--design",
        design.to_str().unwrap(),
        "-o",
        run.to_str().unwrap(),
        "-q",
    ]));
    run.join("trace.csv").to_string_lossy().into_owned()
}

#[test]
fn identify_design_replay_on_a_simulator_log() {
    let dir = scratch("e2e");
    let (log, log2) = (simulate(&dir, 11), simulate(&dir, 12));
    let out = dir.join("identified");
    let o = lpvev(&[
        "identify",
        &log,
        "--map",
        &example("identify_columns.toml"),
        "--vehicle",
        &example("identify_known.toml"),
        "--validate",
        &log2,
        "--relaxation-length",
        "fit",
        "--offset",
        "yaw-rate",
        "-o",
        out.to_str().unwrap(),
        "--json",
    ]);
    ok(&o);
    let summary: Value = serde_json::from_str(stdout(&o).trim()).expect("one JSON object");
    let file = read_json(&out.join("identification.json"));
    assert_eq!(summary, file);
    for f in [
        "vehicle.toml",
        "identification.png",
        "identification.svg",
        "validation.png",
        "validation.svg",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    // The simulator's parameters (independent of the identification).
    let p = lpvev_vehicle::presets::egv_ch2();
    let vehicle: toml::Table =
        toml::from_str(&std::fs::read_to_string(out.join("vehicle.toml")).unwrap()).unwrap();
    let v = vehicle["vehicle"].as_table().unwrap();
    let get = |k: &str| v[k].as_float().unwrap();
    for (k, truth) in [("cf", p.cf()), ("cr", p.cr()), ("iz", p.iz)] {
        let rel = get(k) / truth - 1.0;
        assert!(
            rel.abs() < 0.05,
            "{k}: {} vs {truth} ({:+.2} %)",
            get(k),
            100.0 * rel
        );
        let ci = &file["estimates"][k]["ci95"];
        assert!(ci[0].as_f64().unwrap() < get(k) && get(k) < ci[1].as_f64().unwrap());
    }
    assert_eq!((get("m"), get("lf"), get("lr")), (880.0, 1.082, 0.808));
    let fit = file["validation"]["yaw_rate_fit"].as_f64().unwrap();
    assert!(fit > 0.9, "validation fit {fit}");
    // The kinematic scale is reported (its accuracy is tested against
    // CommonRoad's roll in the apps tests). On this planar car the reading
    // is the kinematic acceleration, so it lies near 1; the steered front
    // wheels' speed and the wandering v_y move it by a few per cent
    // (docs/theory/kinematic_blend.md#scale).
    let scale = file["fit"]["lateral_acceleration_kinematic_scale"]
        .as_f64()
        .unwrap();
    assert!((scale - 1.0).abs() < 0.1, "kinematic scale {scale}");

    // design on vehicle.toml as the spec's [vehicle] (no preset) ...
    let spec_rest: String = std::fs::read_to_string(example("ch1_observer.toml"))
        .unwrap()
        .split("\n[scheduling]")
        .nth(1)
        .map(|r| format!("\n[scheduling]{r}"))
        .unwrap();
    let spec = dir.join("spec.toml");
    let vt = std::fs::read_to_string(out.join("vehicle.toml")).unwrap();
    std::fs::write(&spec, format!("{vt}{spec_rest}")).unwrap();
    let d_id = dir.join("design_identified.json");
    ok(&lpvev(&[
        "design",
        spec.to_str().unwrap(),
        "-o",
        d_id.to_str().unwrap(),
        "-q",
    ]));
    let d_preset = dir.join("design_preset.json");
    ok(&lpvev(&[
        "design",
        &example("ch1_observer.toml"),
        "-o",
        d_preset.to_str().unwrap(),
        "-q",
    ]));
    let design = read_json(&d_id);
    assert!((design["vehicle"]["cf"].as_f64().unwrap() / get("cf") - 1.0).abs() < 1e-12);

    // ... and replay both designs on the validation log against the true sideslip.
    let beta_rms = |d: &std::path::Path, tag: &str| {
        let run = dir.join(tag);
        ok(&lpvev(&[
            "replay",
            &log2,
            "--design",
            d.to_str().unwrap(),
            "--map",
            &example("replay_columns.toml"),
            "-o",
            run.to_str().unwrap(),
            "-q",
        ]));
        read_json(&run.join("metrics.json"))["beta_error_rms_rad"]
            .as_f64()
            .unwrap()
    };
    let (e_id, e_preset) = (
        beta_rms(&d_id, "replay_id"),
        beta_rms(&d_preset, "replay_preset"),
    );
    assert!(
        e_id <= 1.2 * e_preset,
        "β RMS error {e_id} (identified) vs {e_preset} (preset)"
    );

    simulate_refuses_the_bicycle_table(&dir, &vt, &d_id);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The simulator needs more than the bicycle table `vt`: a scenario with
/// it is refused naming `vehicle.preset`, and nothing is written.
fn simulate_refuses_the_bicycle_table(dir: &std::path::Path, vt: &str, d_id: &std::path::Path) {
    let sc = dir.join("scenario_table.toml");
    let rest = std::fs::read_to_string(example("scenario_sine.toml")).unwrap();
    let rest = rest.split("\n[manoeuvre]").nth(1).unwrap();
    std::fs::write(&sc, format!("{vt}\n[manoeuvre]{rest}")).unwrap();
    let o = lpvev(&[
        "simulate",
        sc.to_str().unwrap(),
        "--design",
        d_id.to_str().unwrap(),
        "-o",
        dir.join("sim").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("vehicle.preset") && stderr(&o).contains("simulator"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.join("sim").exists());
}

/// A log of `rows` rows at 100 Hz: time, yaw rate, speed, hand-wheel
/// angle and lateral acceleration by row.
fn log_text(rows: usize, row: impl Fn(usize) -> (f64, f64, f64, f64)) -> String {
    let mut s = String::from("t_s,r_meas_radps,vx_wheel_mps,delta_sw_meas_rad,ay_meas_mps2\n");
    for k in 0..rows {
        let (r, v, d, a) = row(k);
        s.push_str(&format!("{},{r},{v},{d},{a}\n", 0.01 * k as f64));
    }
    s
}

/// Runs identify on `text`; asserts exit 2, no output, the log named and
/// every `needle` in the message.
fn refused(tag: &str, text: &str, needles: &[&str]) {
    let dir = scratch(tag);
    let log = dir.join("log.csv");
    std::fs::write(&log, text).unwrap();
    let out = dir.join("out");
    let o = lpvev(&[
        "identify",
        log.to_str().unwrap(),
        "--map",
        &example("identify_columns.toml"),
        "--vehicle",
        &example("identify_known.toml"),
        "-o",
        out.to_str().unwrap(),
    ]);
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{tag}: {msg}");
    assert!(msg.contains(log.to_str().unwrap()), "{tag}: {msg}");
    for n in needles {
        assert!(msg.contains(n), "{tag}: `{n}` not in {msg}");
    }
    assert!(!out.exists(), "{tag}: something was written");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1, "{tag}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_logs_are_refused_naming_the_cause() {
    let wave = |k: usize| {
        (
            0.02 * (0.03 * k as f64).sin(),
            7.0,
            0.3 * (0.03 * k as f64).sin(),
            0.1,
        )
    };
    // Constant steering at speed: the parameters are not determined.
    refused(
        "constant_steer",
        &log_text(3000, |_| (0.05, 7.0, 0.36, 0.35)),
        &["too little excitation", "rad RMS"],
    );
    // Creeping at 1 m/s.
    refused(
        "slow",
        &log_text(3000, |k| {
            let w = wave(k);
            (w.0, 1.0, w.2, w.3)
        }),
        &["speed too low", "vx ≥ 3 m/s", "highest speed is 1.00 m/s"],
    );
    // No lateral-acceleration column although the map names one.
    let text = log_text(300, wave);
    let no_ay: String = text
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string() + "\n")
        .collect();
    refused(
        "missing_column",
        &no_ay,
        &[
            "`ay_meas_mps2`",
            "lateral_acceleration",
            "not in the header",
        ],
    );
    // A NaN on data row 5.
    let nan: String = text
        .lines()
        .enumerate()
        .map(|(i, l)| if i == 5 { l.replace(",7,", ",NaN,") } else { l.to_string() } + "\n")
        .collect();
    refused("nan_row", &nan, &["row 5 (line 6)", "vx_wheel_mps", "NaN"]);
}
