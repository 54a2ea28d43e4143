//! Bad sliding-mode inputs are exit 2 naming the field and write nothing.

use super::*;

#[test]
fn bad_sliding_mode_inputs_exit_2_naming_the_field_and_write_nothing() {
    let dir = scratch("smo-bad");
    // Recipe options.
    for (extra, field) in [
        ("eps_y = \"-1 rad/s\"", "recipe.eps_y"),
        ("eps_y = \"1 m/s\"", "recipe.eps_y"),
        ("switching = \"sometimes\"", "sometimes"),
    ] {
        let spec = std::fs::read_to_string(example("ch2_sliding_mode_observer.toml"))
            .unwrap()
            .replace("k_max = 1.1", &format!("k_max = 1.1\n{extra}"));
        let path = dir.join("spec.toml");
        std::fs::write(&path, spec).unwrap();
        let out = dir.join("never.json");
        let o = lpvev(&["design", &s(&path), "-o", &s(&out), "--quiet"]);
        assert_eq!(o.status.code(), Some(2), "{extra}: {}", stderr(&o));
        assert!(stderr(&o).contains(field), "{extra}: {}", stderr(&o));
        assert!(!out.exists());
    }
    // A corrupted design file in simulate and replay.
    let design = dir.join("design.json");
    ok(&lpvev(&[
        "design",
        &example("ch2_sliding_mode_observer.toml"),
        "-o",
        &s(&design),
        "--quiet",
    ]));
    let mut d = json(&design);
    d["c2"][1] = serde_json::json!(-1.0);
    let bad = dir.join("bad.json");
    std::fs::write(&bad, serde_json::to_string(&d).unwrap()).unwrap();
    let run = dir.join("run");
    let o = lpvev(&[
        "simulate",
        &example("scenario_ch2.toml"),
        "--design",
        &s(&bad),
        "-o",
        &s(&run),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("`c2"), "{}", stderr(&o));
    assert!(!run.exists());
    // A column map without the steering angle the observer needs, and a
    // non-numeric row (named by its line): exit 2, no run folder.
    let rp = dir.join("replay");
    for (log, map, expected) in [
        (
            "t,v,r\n0,5,0\n0.01,5,0\n",
            &MAP[..MAP.find("[steering]").unwrap()],
            "[steering]",
        ),
        ("t,v,r,d\n0,5,0,0\n0.01,5,x,0\n0.02,5,0,0\n", MAP, "line 3"),
    ] {
        std::fs::write(dir.join("log.csv"), log).unwrap();
        std::fs::write(dir.join("map.toml"), map).unwrap();
        let o = replay(
            &dir.join("log.csv"),
            &design,
            &dir.join("map.toml"),
            &rp,
            false,
        );
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{}", stderr(&o));
        assert!(!rp.exists());
    }
}
