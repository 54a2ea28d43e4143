//! The kinematic blend of an observer design (`[recipe]
//! kinematic_crossover`) as a user meets it: spec errors exit 2 naming
//! the field and write nothing; a blended design simulates and replays
//! with the observer's own estimate beside the blend's and exports it
//! (the two-output sliding-mode observer too); a replay without the
//! lateral acceleration is refused by name.  With the online roll-gravity
//! correction (`roll_crossover`, `roll_gradient`) the replay needs the
//! roll rate and writes the corrected reading.  With a GNSS anchor
//! (`gnss_crossover`) the replay needs the `[gnss]` column and export
//! generates the fusion.

mod common;

use common::{example, json, lpvev, s, scratch, stderr};

const TWO: &str = "measurements = [\"yaw_rate\", \"lateral_acceleration\"]\n";

/// The chapter-1 example spec with `extra` in its `[recipe]` table.
fn ch1(extra: &str) -> String {
    std::fs::read_to_string(example("ch1_observer.toml"))
        .expect("example")
        .replacen("[recipe]\n", &format!("[recipe]\n{extra}"), 1)
}

/// The example replay map with the accelerometer's column.
fn ay_map() -> String {
    std::fs::read_to_string(example("replay_columns.toml")).unwrap()
        + "\n[lateral_acceleration]\ncolumn = \"ay_meas_mps2\"\nunit = \"m/s^2\"\n"
}

/// `lpvev replay` of `run`'s trace with `design` and the map `map_text`
/// (written beside `to`) into `to`.
fn replay_map(
    run: &std::path::Path,
    design: &std::path::Path,
    map_text: &str,
    to: &std::path::Path,
) -> std::process::Output {
    let map = to.with_extension("map.toml");
    std::fs::write(&map, map_text).unwrap();
    lpvev(&[
        "-q",
        "replay",
        &s(&run.join("trace.csv")),
        "--design",
        &s(design),
        "--map",
        &s(&map),
        "-o",
        &s(to),
    ])
}

/// `lpvev export` of `design` into the C `header` and the Rust `module`;
/// their texts.
fn export_code(
    design: &std::path::Path,
    header: &std::path::Path,
    module: &std::path::Path,
) -> (String, String) {
    let out = lpvev(&[
        "-q",
        "export",
        &s(design),
        "--c",
        &s(header),
        "--rust",
        &s(module),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    (
        std::fs::read_to_string(header).unwrap(),
        std::fs::read_to_string(module).unwrap(),
    )
}

#[test]
fn a_bad_crossover_exits_2_naming_the_field_and_writes_no_design() {
    let dir = scratch("blend-spec");
    for (extra, wanted) in [
        ("kinematic_crossover = 2.0\n", "lateral_acceleration"),
        (
            &format!("{TWO}kinematic_crossover = -1.5\n") as &str,
            "-1.5",
        ),
        (&format!("{TWO}kinematic_crossover = 0.0\n"), "> 0"),
    ] {
        let spec = dir.join("spec.toml");
        std::fs::write(&spec, ch1(extra)).unwrap();
        let out_file = dir.join("design.json");
        let out = lpvev(&["design", &s(&spec), "-o", &s(&out_file)]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{extra}: {err}");
        assert!(
            err.contains("recipe.kinematic_crossover") && err.contains(wanted),
            "{extra}: {err}"
        );
        assert!(!out_file.exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_blended_design_runs_with_simulate_replay_and_export() {
    let dir = scratch("blend-run");
    let spec = dir.join("spec.toml");
    std::fs::write(&spec, ch1(&format!("{TWO}kinematic_crossover = 2.0\n"))).unwrap();
    let design = dir.join("design.json");
    let out = lpvev(&["-q", "design", &s(&spec), "-o", &s(&design)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v = json(&design);
    assert_eq!(v["kinematic_blend"]["crossover_radps"], 2.0);

    // Export: the header and the module carry the blend.
    let (header, module) = (dir.join("design.h"), dir.join("design.rs"));
    let (h, m) = export_code(&design, &header, &module);
    assert!(
        h.contains("static const double LPVEV_BLEND_K = 2.0;") && h.contains("lpvev_blend_step"),
        "{h}"
    );
    assert!(m.contains("pub const BLEND_CROSSOVER: f64 = 2.0;"), "{m}");

    // Simulate: the blend's β̂ and the observer's own.
    let run = dir.join("run_sim");
    let out = lpvev(&[
        "-q",
        "simulate",
        &example("scenario_sine.toml"),
        "--design",
        &s(&design),
        "-o",
        &s(&run),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let trace = std::fs::read_to_string(run.join("trace.csv")).unwrap();
    assert!(trace.lines().next().unwrap().contains("beta_observer_rad"));
    let m = json(&run.join("metrics.json"));
    for key in ["beta_error_rms_rad", "beta_observer_error_rms_rad"] {
        assert!(m[key].as_f64().unwrap().is_finite(), "{key}: {m}");
    }

    // Replay of the simulated log: without the lateral acceleration in
    // the map it is refused, with it both estimates are written.
    let map = std::fs::read_to_string(example("replay_columns.toml")).unwrap();
    let no_ay = dir.join("no_ay.toml");
    std::fs::write(&no_ay, &map).unwrap();
    let replay = dir.join("replay");
    let (trace_path, design_path, replay_path) =
        (s(&run.join("trace.csv")), s(&design), s(&replay));
    let run_args = |m: &std::path::Path| {
        let m = s(m);
        lpvev(&[
            "-q",
            "replay",
            &trace_path,
            "--design",
            &design_path,
            "--map",
            &m,
            "-o",
            &replay_path,
        ])
    };
    let out = run_args(&no_ay);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("[lateral_acceleration]"), "{err}");
    assert!(!replay.exists());
    let with_ay = dir.join("with_ay.toml");
    std::fs::write(
        &with_ay,
        format!("{map}\n[lateral_acceleration]\ncolumn = \"ay_meas_mps2\"\nunit = \"m/s^2\"\n"),
    )
    .unwrap();
    let out = run_args(&with_ay);
    assert!(out.status.success(), "{}", stderr(&out));
    let csv = std::fs::read_to_string(replay.join("replay.csv")).unwrap();
    let head = csv.lines().next().unwrap();
    assert!(
        head.contains("beta_observer_rad") && head.contains("beta_observer_error_rad"),
        "{head}"
    );
    let m = json(&replay.join("metrics.json"));
    assert!(m["beta_observer_error_rms_rad"]
        .as_f64()
        .unwrap()
        .is_finite());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_blended_sliding_mode_observer_exports_its_blend() {
    let dir = scratch("blend-smo");
    let text: String = std::fs::read_to_string(example("ch2_sliding_mode_observer.toml"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("k_min") && !l.starts_with("k_max"))
        .map(|l| format!("{l}\n"))
        .collect();
    let spec = dir.join("spec.toml");
    std::fs::write(
        &spec,
        text.replacen(
            "[recipe]\n",
            &format!("[recipe]\n{TWO}kinematic_crossover = 2.0\n"),
            1,
        ),
    )
    .unwrap();
    let design = dir.join("design.json");
    let out = lpvev(&["-q", "design", &s(&spec), "-o", &s(&design)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let header = dir.join("design.h");
    let out = lpvev(&["-q", "export", &s(&design), "--c", &s(&header)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let h = std::fs::read_to_string(&header).unwrap();
    assert!(
        h.contains("#define LPVEV_NY 2") && h.contains("lpvev_blend_step"),
        "{h}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_roll_corrected_design_replays_from_the_roll_rate_and_refuses_a_map_without_it() {
    let dir = scratch("blend-roll");
    let spec = dir.join("spec.toml");
    std::fs::write(
        &spec,
        ch1(&format!(
            "{TWO}kinematic_crossover = 2.0\nroll_crossover = 0.5\nroll_gradient = 0.008\n"
        )),
    )
    .unwrap();
    let design = dir.join("design.json");
    let out = lpvev(&["-q", "design", &s(&spec), "-o", &s(&design)]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        json(&design)["kinematic_blend"]["roll_gravity"]["gradient_rad_per_mps2"],
        0.008
    );
    let run = dir.join("run_sim");
    let out = lpvev(&[
        "-q",
        "simulate",
        &example("scenario_sine.toml"),
        "--design",
        &s(&design),
        "-o",
        &s(&run),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let m = json(&run.join("metrics.json"));
    assert!(m["beta_error_rms_rad"].as_f64().unwrap().is_finite(), "{m}");
    let base = ay_map();
    let replay = dir.join("replay");
    let replay_with = |map_text: &str| replay_map(&run, &design, map_text, &replay);
    for refused in [
        base.clone(),
        format!("{base}[roll_angle]\ncolumn = \"p_meas_radps\"\nunit = \"rad\"\n"),
    ] {
        let out = replay_with(&refused);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(
            err.contains("[roll_rate]") && err.contains("roll_gravity"),
            "{err}"
        );
        assert!(!replay.exists());
    }
    let out = replay_with(&format!(
        "{base}[roll_rate]\ncolumn = \"p_meas_radps\"\nunit = \"rad/s\"\n"
    ));
    assert!(out.status.success(), "{}", stderr(&out));
    let csv = std::fs::read_to_string(replay.join("replay.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| {
        head.iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{name}: {head:?}"))
    };
    let (am, ac) = (col("ay_meas_mps2"), col("ay_corrected_mps2"));
    col("p_meas_radps");
    // The correction removes g sin φ̂: it differs from the reading once the
    // filter has a roll, and never by more than the gravity of a 5° roll.
    let mut moved: f64 = 0.0;
    for l in lines {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        let d = (v[ac] - v[am]).abs();
        assert!(
            d < 9.81 * 5f64.to_radians().sin() + 0.05 * v[am].abs(),
            "{l}"
        );
        moved = moved.max(d);
    }
    assert!(moved > 1e-3, "the correction never acted: {moved}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A constant-radius drive (30 m, 6 → 11 m/s) of the `egv_ch2` simulator
/// with its default sensors, its GPS receiver (10 Hz, 50 ms latency).
const CIRCLE: &str = "[vehicle]\npreset = \"egv_ch2\"\n[manoeuvre]\nkind = \"constant_radius\"\n\
    radius = 30\nspeed = 6\nfinal_speed = 11\naccel = 0.2\n[road]\nmu = 0.9\n\
    [sensors]\nnoise = \"default\"\nseed = 1\n";

#[test]
fn a_gnss_anchor_takes_out_the_steady_error_of_a_wrong_tyre_law() {
    // The truth is the simulator's sideslip.  The designs are made with a
    // rear cornering stiffness 30 % low (56 000 against the preset's
    // 80 000 N/rad): in steady cornering the blend is then the observer's
    // sideslip, which the kinematics cannot correct, while the receiver
    // observes it.
    let dir = scratch("blend-gnss");
    let wrong = |extra: &str| {
        ch1(&format!("{TWO}kinematic_crossover = 2.0\n{extra}")).replacen(
            "preset = \"egv_ch2\"",
            "preset = \"egv_ch2\"\ncr = 56000",
            1,
        )
    };
    // The keys: the receiver belongs to the blend.
    let spec = dir.join("bad.toml");
    std::fs::write(&spec, ch1(&format!("{TWO}gnss_crossover = 0.5\n"))).unwrap();
    let out = lpvev(&["design", &s(&spec), "-o", &s(&dir.join("bad.json"))]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("recipe.gnss_crossover") && err.contains("kinematic_crossover"),
        "{err}"
    );
    assert!(!dir.join("bad.json").exists());

    let scenario = dir.join("circle.toml");
    std::fs::write(&scenario, CIRCLE).unwrap();
    let mut rms = Vec::new();
    for (name, extra) in [("blend", ""), ("gnss", "gnss_crossover = 0.5\n")] {
        let spec = dir.join(format!("{name}.toml"));
        std::fs::write(&spec, wrong(extra)).unwrap();
        let design = dir.join(format!("{name}.json"));
        let out = lpvev(&["-q", "design", &s(&spec), "-o", &s(&design)]);
        assert!(out.status.success(), "{}", stderr(&out));
        let run = dir.join(format!("run_{name}"));
        let out = lpvev(&[
            "-q",
            "simulate",
            &s(&scenario),
            "--design",
            &s(&design),
            "-o",
            &s(&run),
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        let sim = json(&run.join("metrics.json"))["beta_error_rms_rad"]
            .as_f64()
            .unwrap();
        let map = ay_map();
        let replay = |map_text: &str, to: &str| replay_map(&run, &design, map_text, &dir.join(to));
        if name == "gnss" {
            // Without the receiver's column the replay is refused by name.
            let out = replay(&map, "replay_no_gnss");
            let err = stderr(&out);
            assert_eq!(out.status.code(), Some(2), "{err}");
            assert!(err.contains("[gnss]"), "{err}");
            assert!(!dir.join("replay_no_gnss").exists());
            // Export generates the receiver's fusion in the header and
            // the module.
            let (header, module) = (dir.join("gnss.h"), dir.join("gnss.rs"));
            let (h, m) = export_code(&design, &header, &module);
            for f in [
                "static const double LPVEV_GNSS_OMEGA = 0.5;",
                "static const double LPVEV_GNSS_TIMEOUT = 1.0;",
                "#define LPVEV_GNSS_HISTORY 256",
                "lpvev_gnss_state",
                "lpvev_gnss_init(",
                "lpvev_gnss_step(",
                "lpvev_gnss_fuse(",
                "lpvev_gnss_sideslip(",
            ] {
                assert!(h.contains(f), "{f} not in the header");
            }
            assert!(
                m.contains("pub const GNSS_CROSSOVER: f64 = 0.5;") && m.contains("pub fn gnss("),
                "{m}"
            );
        }
        let gnss = "\n[gnss]\ncolumn = \"vy_gps_mps\"\nunit = \"m/s\"\nlatency = 0.05\n";
        let out = replay(&format!("{map}{gnss}"), &format!("replay_{name}"));
        assert!(out.status.success(), "{}", stderr(&out));
        let m = json(&dir.join(format!("replay_{name}")).join("metrics.json"));
        let rep = m["beta_error_rms_rad"].as_f64().unwrap();
        // The receiver anchors every row after its first samples (10 Hz,
        // within the 1-s timeout); a design without it writes no column.
        let csv =
            std::fs::read_to_string(dir.join(format!("replay_{name}")).join("replay.csv")).unwrap();
        let mut lines = csv.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let fresh = head.iter().position(|c| *c == "gnss_fresh");
        assert_eq!(fresh.is_some(), name == "gnss", "{head:?}");
        if let Some(k) = fresh {
            let flags: Vec<f64> = lines
                .map(|l| l.split(',').nth(k).unwrap().parse().unwrap())
                .collect();
            let anchored = flags.iter().filter(|&&f| f == 1.0).count();
            assert!(
                flags[0] == 0.0 && anchored + 30 > flags.len(),
                "{anchored} of {}",
                flags.len()
            );
        }
        eprintln!("{name}: sideslip RMS error {sim:.3e} rad (simulate), {rep:.3e} rad (replay)");
        rms.push((sim, rep));
    }
    // Measured: 6.2 mrad with the blend alone, 1.3–1.4 mrad with the
    // receiver, in simulate and in replay alike.
    let ((blend_sim, blend_rep), (gnss_sim, gnss_rep)) = (rms[0], rms[1]);
    assert!(blend_sim > 4e-3 && blend_rep > 4e-3, "{rms:?}");
    assert!(
        gnss_sim < 0.4 * blend_sim && gnss_rep < 0.4 * blend_rep,
        "{rms:?}"
    );
    assert!((gnss_rep - gnss_sim).abs() < 0.25 * gnss_sim, "{rms:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
