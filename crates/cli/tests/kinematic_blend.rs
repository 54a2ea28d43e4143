//! The kinematic blend of an observer design (`[recipe]
//! kinematic_crossover`) as a user meets it: spec errors exit 2 naming
//! the field and write nothing; a blended design simulates and replays
//! with the observer's own estimate beside the blend's and exports it;
//! a replay without the lateral acceleration and the export of a blended
//! sliding-mode observer are refused by name.

mod common;

use common::{example, json, lpvev, s, scratch, stderr};

const TWO: &str = "measurements = [\"yaw_rate\", \"lateral_acceleration\"]\n";

/// The chapter-1 example spec with `extra` in its `[recipe]` table.
fn ch1(extra: &str) -> String {
    std::fs::read_to_string(example("ch1_observer.toml"))
        .expect("example")
        .replacen("[recipe]\n", &format!("[recipe]\n{extra}"), 1)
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
    let out = lpvev(&[
        "-q",
        "export",
        &s(&design),
        "--c",
        &s(&header),
        "--rust",
        &s(&module),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let h = std::fs::read_to_string(&header).unwrap();
    assert!(
        h.contains("static const double LPVEV_BLEND_K = 2.0;") && h.contains("lpvev_blend_step"),
        "{h}"
    );
    let m = std::fs::read_to_string(&module).unwrap();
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
fn a_blended_sliding_mode_observer_is_not_exported() {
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
    let out = lpvev(&["export", &s(&design), "--c", &s(&header)]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("kinematic_blend")
            && err.contains("kinematic_crossover")
            && err.contains("nothing written"),
        "{err}"
    );
    assert!(!header.exists());
    let _ = std::fs::remove_dir_all(&dir);
}
