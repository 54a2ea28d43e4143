//! Bad input: spec values, unknown fields, logs and designs are exit 2
//! naming the file, the field and the value (or the row), with no output;
//! an infeasible design is exit 1 and writes nothing.

use super::*;

#[test]
fn bad_spec_values_and_unknown_fields_are_exit_2_naming_file_field_value() {
    let dir = scratch("badspec");
    let base = std::fs::read_to_string(example("ch1_observer.toml")).unwrap();
    let out = dir.join("design.json");
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "v_max = \"60 km/h\"",
            "v_max = \"5 km/h\"",
            &["scheduling.v_max", "\"5 km/h\"", "must be >"],
        ),
        (
            "v_max = \"60 km/h\"",
            "v_max = \"60 mph\"",
            &["scheduling.v_max", "mph", "km/h"],
        ),
        (
            "preset = \"egv_ch2\"",
            "preset = \"egv_ch2\"\ncolour = \"red\"",
            &["unknown field `colour`"],
        ),
        (
            "kind = \"observer\"",
            "kind = \"observer\"\ngain = 3",
            &["unknown field `gain`"],
        ),
        ("kind = \"observer\"", "kind = \"kalman\"", &["kalman"]),
        (
            "cornering_stiffness = \"20 %\"",
            "cornering_stiffness = 1.5",
            &["uncertainty.cornering_stiffness", "1.5"],
        ),
        (
            "grid_points = 101",
            "grid_points = 1",
            &["options.grid_points", "1"],
        ),
        (
            "polytope = \"chord\"",
            "polytope = \"hexagon\"",
            &["hexagon"],
        ),
    ];
    for (i, (from, to, pieces)) in cases.iter().enumerate() {
        assert!(base.contains(from));
        let spec = dir.join(format!("bad{i}.toml"));
        std::fs::write(&spec, base.replace(from, to)).unwrap();
        let mut all = pieces.to_vec();
        let name = format!("bad{i}.toml");
        all.push(&name);
        fails_with(&["design", &s(&spec), "-o", &s(&out)], &out, &all);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_scenario_values_are_exit_2_naming_file_field_value() {
    let dir = scratch("badscenario");
    // A scenario with a bad value: no run folder.
    let design = observer_design(&dir);
    let scen = std::fs::read_to_string(example("scenario_sine.toml")).unwrap();
    let bad = dir.join("bad_scenario.toml");
    std::fs::write(&bad, scen.replace("mu = 0.9", "mu = 3.0")).unwrap();
    let run = dir.join("run");
    fails_with(
        &[
            "simulate",
            &s(&bad),
            "--design",
            &s(&design),
            "-o",
            &s(&run),
        ],
        &run,
        &["bad_scenario.toml", "road.mu", "3"],
    );
    std::fs::write(
        &bad,
        scen.replace("speed = \"36 km/h\"", "speed = \"fast\""),
    )
    .unwrap();
    fails_with(
        &[
            "simulate",
            &s(&bad),
            "--design",
            &s(&design),
            "-o",
            &s(&run),
        ],
        &run,
        &["manoeuvre.speed", "\"fast\""],
    );
    std::fs::write(&bad, scen.replace("value = 0.7", "value = 1.7")).unwrap();
    fails_with(
        &[
            "simulate",
            &s(&bad),
            "--design",
            &s(&design),
            "-o",
            &s(&run),
        ],
        &run,
        &["faults[0].value", "1.7"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_campaign_shard_and_sweep_values_are_exit_2() {
    let dir = scratch("badcampaign");
    let design = observer_design(&dir);
    // Campaign: a bad shard and a bad sweep value.
    let camp = dir.join("camp");
    fails_with(
        &[
            "campaign",
            &example("campaign.toml"),
            "--design",
            &s(&design),
            "--shard",
            "4/3",
            "-o",
            &s(&camp),
        ],
        &camp,
        &["4/3"],
    );
    let c = std::fs::read_to_string(example("campaign.toml")).unwrap();
    let badc = dir.join("bad_campaign.toml");
    std::fs::write(
        &badc,
        c.replace("scenario_sine.toml", &example("scenario_sine.toml"))
            .replace("mu = [0.5, 0.9]", "mu = [0.5, -1]"),
    )
    .unwrap();
    fails_with(
        &[
            "campaign",
            &s(&badc),
            "--design",
            &s(&design),
            "-o",
            &s(&camp),
        ],
        &camp,
        &["sweep.mu[1]", "-1"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_logs_are_exit_2_with_the_row_and_no_output_folder() {
    let dir = scratch("badlog");
    let design = observer_design(&dir);
    let map = example("replay_columns.toml");
    let header = "t_s,r_meas_radps,vx_wheel_mps,delta_sw_meas_rad,beta_rad,r_radps\n";
    let good_row = |t: f64| format!("{t},0.01,10,0.02,0.001,0.01\n");
    let mut rows: Vec<String> = (0..20).map(|k| good_row(k as f64 * 0.01)).collect();
    let out = dir.join("run");
    let write = |name: &str, rows: &[String], header: &str| {
        let p = dir.join(name);
        std::fs::write(&p, format!("{header}{}", rows.concat())).unwrap();
        s(&p)
    };
    // A good log replays.
    let good = write("good.csv", &rows, header);
    ok(&lpvev(&[
        "replay",
        &good,
        "--design",
        &s(&design),
        "--map",
        &map,
        "-o",
        &s(&out),
        "--quiet",
    ]));
    std::fs::remove_dir_all(&out).unwrap();
    // Missing column.
    let p = write(
        "missing.csv",
        &rows,
        &header.replace("vx_wheel_mps", "speed"),
    );
    fails_with(
        &[
            "replay",
            &p,
            "--design",
            &s(&design),
            "--map",
            &map,
            "-o",
            &s(&out),
        ],
        &out,
        &["missing.csv", "vx_wheel_mps", "speed"],
    );
    // Non-numeric value on data row 7 (line 8).
    rows[6] = "0.06,0.01,ten,0.02,0.001,0.01\n".into();
    let p = write("text.csv", &rows, header);
    fails_with(
        &[
            "replay",
            &p,
            "--design",
            &s(&design),
            "--map",
            &map,
            "-o",
            &s(&out),
        ],
        &out,
        &["text.csv", "row 7", "line 8", "`ten`", "vx_wheel_mps"],
    );
    // Out-of-order time on data row 12.
    rows[6] = good_row(0.06);
    rows[11] = good_row(0.05);
    let p = write("order.csv", &rows, header);
    fails_with(
        &[
            "replay",
            &p,
            "--design",
            &s(&design),
            "--map",
            &map,
            "-o",
            &s(&out),
        ],
        &out,
        &["order.csv", "row 12", "increasing"],
    );
    refuses_designs_that_are_not_a_valid_observer(&dir, &good, &design, &map, &out);
    let _ = std::fs::remove_dir_all(&dir);
}

/// `replay` of a good log refuses a state-feedback design and a corrupted
/// design file, naming the problem.
fn refuses_designs_that_are_not_a_valid_observer(
    dir: &Path,
    good: &str,
    design: &Path,
    map: &str,
    out: &Path,
) {
    // A state-feedback design cannot be replayed as an observer.
    let sf = dir.join("sf.json");
    ok(&lpvev(&[
        "design",
        &example("ch1_state_feedback.toml"),
        "-o",
        &s(&sf),
        "--quiet",
    ]));
    fails_with(
        &[
            "replay",
            good,
            "--design",
            &s(&sf),
            "--map",
            map,
            "-o",
            &s(out),
        ],
        out,
        &["not an observer"],
    );
    // A corrupted design file names the field.
    let text = std::fs::read_to_string(design)
        .unwrap()
        .replace("\"lpvev-design/2\"", "\"lpvev-design/9\"");
    let bad_design = dir.join("bad_design.json");
    std::fs::write(&bad_design, text).unwrap();
    fails_with(
        &[
            "replay",
            good,
            "--design",
            &s(&bad_design),
            "--map",
            map,
            "-o",
            &s(out),
        ],
        out,
        &["bad_design.json", "format", "lpvev-design/9"],
    );
}

#[test]
fn an_infeasible_design_is_exit_1_and_writes_nothing() {
    let dir = scratch("infeasible");
    let base = std::fs::read_to_string(example("ch1_observer.toml")).unwrap();
    // Error poles in a disk of the right half plane (|s − 100| < 1) contradict
    // the bounded-real part of the theorem (A − LC Hurwitz): infeasible for
    // every gain.  (A fast decay rate is not: with C = [0 1] observable, a
    // large L places the error poles anywhere.)
    let spec = dir.join("unstable_region.toml");
    std::fs::write(
        &spec,
        format!("{base}\n[options.pole_region]\ndisk_center = 100.0\ndisk_radius = 1.0\n"),
    )
    .unwrap();
    let out = dir.join("design.json");
    let o = lpvev(&["design", &s(&spec), "-o", &s(&out)]);
    assert_eq!(o.status.code(), Some(1), "stderr: {}", stderr(&o));
    assert!(stderr(&o).contains("design failed"), "{}", stderr(&o));
    assert!(!out.exists());
    let _ = std::fs::remove_dir_all(&dir);
}
