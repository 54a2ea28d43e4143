//! `lpvev identify` end to end: a log of the nonlinear simulator
//! (`lpvev simulate`) identified, its `vehicle.toml` designed on
//! (`lpvev design`, a spec without a preset) and the design replayed on the
//! log; the same log identified with its true sideslip fitted
//! (`--fit-sideslip`); bad logs and a missing sideslip column refused with
//! exit 2 and nothing written.
//!
//! Independent truths: the simulator's own parameters (`egv_ch2`: `I_z`,
//! and the axle stiffness `2 c_Ky F_z0` of its tyres at the static load),
//! its true sideslip (the replay's and the identification's reference
//! column), and the design on the simulator's preset replayed on the same
//! log.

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

/// `examples/identify_columns.toml` with the navigation system's sideslip
/// `nav_beta_rad` ([`with_nav_sideslip`]) as the `[reference] sideslip`
/// column, written into `dir`.
fn map_with_sideslip(dir: &std::path::Path) -> String {
    let text = std::fs::read_to_string(example("identify_columns.toml")).unwrap();
    let map = dir.join("columns_sideslip.toml");
    let reference = "\n[reference]\nsideslip = { column = \"nav_beta_rad\", unit = \"rad\" }\n";
    std::fs::write(&map, format!("{text}{reference}")).unwrap();
    s(&map)
}

/// A GPS-INS sideslip's white noise [rad]: 0.1 deg, the order of a
/// navigation system's slip-angle accuracy at these speeds.
const NAV_NOISE: f64 = 0.1 * std::f64::consts::PI / 180.0;

/// A copy `dst` of the simulator's log `src` with a column `nav_beta_rad`:
/// the true sideslip `beta_rad` plus white Gaussian noise of standard
/// deviation `sigma` (a navigation system's sideslip; `sigma = 0`: the
/// truth itself).
fn with_nav_sideslip(src: &str, dst: &std::path::Path, sigma: f64) -> String {
    let text = std::fs::read_to_string(src).unwrap();
    let mut lines = text.lines();
    let head = lines.next().unwrap();
    let j = head.split(',').position(|h| h == "beta_rad").unwrap();
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let mut out = format!("{head},nav_beta_rad\n");
    for l in lines {
        let beta: f64 = l.split(',').nth(j).unwrap().parse().unwrap();
        let (u1, u2) = (uniform(), uniform());
        let n = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
        out.push_str(&format!("{l},{}\n", beta + sigma * n));
    }
    std::fs::write(dst, out).unwrap();
    s(dst)
}

/// `lpvev identify` of `log` (validated on `log2`) with the map `map`,
/// the e2e test's options and `extra`, into `out`; its JSON summary.
fn identify(log: &str, log2: &str, map: &str, out: &std::path::Path, extra: &[&str]) -> Value {
    let known = example("identify_known.toml");
    let mut args = vec![
        "identify",
        log,
        "--map",
        map,
        "--vehicle",
        &known,
        "--validate",
        log2,
        "--relaxation-length",
        "fit",
        "--offset",
        "yaw-rate",
        "-o",
        out.to_str().unwrap(),
        "--json",
    ];
    args.extend_from_slice(extra);
    let o = lpvev(&args);
    ok(&o);
    serde_json::from_str(stdout(&o).trim()).expect("one JSON object")
}

/// The RMS deviation about its mean of the column `name` of the CSV log
/// at `path`, over the rows faster than `v_min` (column `vx_wheel_mps`).
fn column_rms_deviation(path: &str, name: &str, v_min: f64) -> f64 {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (j, jv) = (at(name), at("vx_wheel_mps"));
    let x: Vec<f64> = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| f[jv].parse::<f64>().unwrap() >= v_min)
        .map(|f| f[j].parse().unwrap())
        .collect();
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|b| (b - mean).powi(2)).sum::<f64>() / x.len() as f64).sqrt()
}

#[test]
fn identify_design_replay_on_a_simulator_log() {
    let dir = scratch("e2e");
    let (log, log2) = (simulate(&dir, 11), simulate(&dir, 12));
    let out = dir.join("identified");
    // The map names a navigation system's sideslip (the truth on the
    // validation log): compared with the model, not fitted.
    let map = map_with_sideslip(&dir);
    let nav = with_nav_sideslip(&log, &dir.join("nav_11.csv"), NAV_NOISE);
    let truth2 = with_nav_sideslip(&log2, &dir.join("truth_12.csv"), 0.0);
    let summary = identify(&nav, &truth2, &map, &out, &[]);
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

    fitting_the_sideslip(&dir, &log, &truth2, &map, &file);
    simulate_refuses_the_bicycle_table(&dir, &vt, &d_id);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The identification of `log` with a navigation system's sideslip fitted
/// (`--fit-sideslip`, [`NAV_NOISE`]): the simulator's stiffnesses and
/// inertia within the same 5 %, and the sideslip of the validation log
/// `truth2` (the simulator's true sideslip in the map's column) predicted
/// within a fraction of its own variation, no worse than by the
/// identification `base` that did not fit it.  With the noise-free true
/// sideslip fitted, its weight is that of the model's error alone: the
/// sideslip is predicted better, the stiffnesses move further.
fn fitting_the_sideslip(dir: &std::path::Path, log: &str, truth2: &str, map: &str, base: &Value) {
    let names = |v: &Value| v["fitted_outputs"].clone();
    assert_eq!(
        names(base),
        serde_json::json!(["yaw_rate", "lateral_acceleration"])
    );
    assert!(base["fit"]["noise_std_sideslip_rad"].is_null());
    let nav = s(&dir.join("nav_11.csv"));
    let out = dir.join("identified_sideslip");
    let file = identify(&nav, truth2, map, &out, &["--fit-sideslip"]);
    assert_eq!(
        names(&file),
        serde_json::json!(["yaw_rate", "lateral_acceleration", "sideslip"])
    );
    let sigma = file["fit"]["noise_std_sideslip_rad"].as_f64().unwrap();
    assert!(
        (sigma / NAV_NOISE - 1.0).abs() < 0.1,
        "sideslip noise {sigma} vs {NAV_NOISE} rad"
    );
    let truth_free = with_nav_sideslip(log, &dir.join("truth_11.csv"), 0.0);
    let exact = identify(
        &truth_free,
        truth2,
        map,
        &dir.join("identified_exact"),
        &["--fit-sideslip"],
    );
    // The same noise-free sideslip with its noise fixed at the navigation
    // system's stated accuracy (`--sideslip-noise`): weighed as a real
    // sensor, it no longer pulls the stiffnesses.
    let stated = identify(
        &truth_free,
        truth2,
        map,
        &dir.join("identified_stated"),
        &["--fit-sideslip", "--sideslip-noise", "0.1 deg"],
    );
    let fixed = stated["fit"]["noise_std_sideslip_rad"].as_f64().unwrap();
    assert!((fixed - 0.1f64.to_radians()).abs() < 1e-15, "{fixed}");
    assert_eq!(
        stated["settings"]["sideslip_noise_rad"].as_f64(),
        Some(fixed)
    );
    // The noise-free sideslip weighs the model's own error (the nonlinear
    // simulator's β against (3.2)'s), so the stiffnesses trade yaw-rate fit
    // for sideslip fit: a looser bound there.
    let p = lpvev_vehicle::presets::egv_ch2();
    for (k, truth) in [("cf", p.cf()), ("cr", p.cr()), ("iz", p.iz)] {
        for (what, v, tol) in [
            ("navigation", &file, 0.05),
            ("noise-free", &exact, 0.15),
            ("noise-free, stated noise", &stated, 0.05),
        ] {
            let v = v["vehicle"][k].as_f64().unwrap();
            let rel = v / truth - 1.0;
            eprintln!("{k}, {what} β: {:+.2} %", 100.0 * rel);
            assert!(
                rel.abs() < tol,
                "{k}, {what} β: {v} vs {truth} ({:+.2} %)",
                100.0 * rel
            );
        }
    }
    // The true sideslip's variation over the validation log's fast rows.
    let beta_dev = column_rms_deviation(truth2, "beta_rad", 3.0);
    let err = |v: &Value| v["validation"]["sideslip_rms_error_rad"].as_f64().unwrap();
    let (e_nav, e_exact, e_base) = (err(&file), err(&exact), err(base));
    eprintln!(
        "validation β RMS error {e_nav:.3e} rad (navigation β fitted), {e_exact:.3e} (true β fitted), \
         {e_base:.3e} (not fitted); β varies by {beta_dev:.3e} rad RMS"
    );
    for (what, e) in [
        ("navigation", e_nav),
        ("noise-free", e_exact),
        ("not fitted", e_base),
    ] {
        assert!(
            e < 0.1 * beta_dev,
            "{what}: β RMS error {e} vs β's {beta_dev}"
        );
    }
    assert!(
        e_nav <= 1.05 * e_base,
        "β RMS error {e_nav} fitted vs {e_base} not"
    );
    assert!(
        e_exact <= e_base,
        "β RMS error {e_exact} (true β fitted) vs {e_base} not"
    );
    // On the identification log: measured (noisy) against predicted.
    for v in [&file, base] {
        let e = v["fit"]["identification"]["sideslip_rms_error_rad"]
            .as_f64()
            .unwrap();
        assert!(
            e < 1.2 * NAV_NOISE + 0.1 * beta_dev,
            "identification-log β error {e}"
        );
    }
    assert!(out.join("identification.png").exists());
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

#[test]
fn a_sideslip_noise_without_fit_sideslip_is_refused() {
    let dir = scratch("noise_without_fit");
    let log = dir.join("log.csv");
    std::fs::write(&log, log_text(300, |_| (0.0, 7.0, 0.0, 0.0))).unwrap();
    let out = dir.join("out");
    fails_with(
        &[
            "identify",
            &s(&log),
            "--map",
            &example("identify_columns.toml"),
            "--vehicle",
            &example("identify_known.toml"),
            "--sideslip-noise",
            "0.1 deg",
            "-o",
            &s(&out),
        ],
        &out,
        &["--sideslip-noise", "--fit-sideslip"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fit_sideslip_without_the_column_is_refused() {
    let dir = scratch("no_sideslip");
    let log = dir.join("log.csv");
    std::fs::write(&log, log_text(300, |_| (0.0, 7.0, 0.0, 0.0))).unwrap();
    let out = dir.join("out");
    let map = example("identify_columns.toml");
    fails_with(
        &[
            "identify",
            &s(&log),
            "--map",
            &map,
            "--vehicle",
            &example("identify_known.toml"),
            "--fit-sideslip",
            "-o",
            &s(&out),
        ],
        &out,
        &[
            "identify_columns.toml",
            "reference.sideslip",
            "--fit-sideslip",
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
}
