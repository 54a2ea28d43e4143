//! Edited or uncertified design files are refused by every command:
//! a gain edited by one ulp, a failed certificate sealed again, the
//! observer of an observer-based feedback; `--allow-uncertified` runs
//! studies while export still refuses.

use super::*;

#[test]
fn a_gain_edited_by_one_ulp_is_refused_by_every_command() {
    let (dir, design_path, log) = observer_fixture("edited");
    let mut v = json(&design_path);
    let g = v["gains"][0][0][0].as_f64().unwrap();
    let nudged = f64::from_bits(g.to_bits() + 1);
    assert_ne!(nudged, g);
    v["gains"][0][0][0] = serde_json::json!(nudged);
    let recorded = v["integrity"]["digest"].as_str().unwrap().to_string();
    let found = digest_of(&v);
    assert_ne!(found, recorded);
    let bad = dir.join("edited_gain.json");
    std::fs::write(&bad, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    refused_everywhere(&dir, &bad, &log, &["digest mismatch", &recorded, &found]);
    // The same edit on the scheduling range and on the certificate.
    for (field, path) in [
        ("scheduling", ["scheduling", "v_max_mps"]),
        ("certificate", ["certificate", "grid_worst_hinf"]),
    ] {
        let mut v = json(&design_path);
        let x = v[path[0]][path[1]].as_f64().unwrap();
        v[path[0]][path[1]] = serde_json::json!(f64::from_bits(x.to_bits() + 1));
        let bad = dir.join(format!("edited_{field}.json"));
        std::fs::write(&bad, serde_json::to_string_pretty(&v).unwrap()).unwrap();
        let o = export(&bad, &dir.join("e.h"), &dir.join("e.rs"), &[]);
        assert_eq!(o.status.code(), Some(2), "{field}: {}", stderr(&o));
        assert!(stderr(&o).contains("digest mismatch"), "{}", stderr(&o));
        assert!(!dir.join("e.h").exists() && !dir.join("e.rs").exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failed_certificate_is_refused_even_when_sealed_again() {
    let (dir, design_path, log) = observer_fixture("failed");
    let mut v = json(&design_path);
    v["certificate"]["holds"] = Value::Bool(false);
    let bad = dir.join("failed_certificate.json");
    reseal(&mut v, &bad);
    // Only the certificate is wrong: the digest verifies.
    let o = export(&bad, &dir.join("f.h"), &dir.join("f.rs"), &[]);
    assert!(!stderr(&o).contains("digest mismatch"), "{}", stderr(&o));
    refused_everywhere(
        &dir,
        &bad,
        &log,
        &["certificate failed", "`certificate.holds` = false"],
    );
    // A chapter 2–7 design's certificate, the same.
    let mut b = design("ch7_input_constrained.toml", &dir.join("ch7.json"));
    b["certificate"]["holds"] = Value::Bool(false);
    let bad7 = dir.join("failed_ch7.json");
    reseal(&mut b, &bad7);
    let before = std::fs::read(&bad7).unwrap();
    let run = dir.join("run7");
    let o = lpvev(&[
        "simulate",
        &example("scenario_ch7.toml"),
        "--design",
        &s(&bad7),
        "-o",
        &s(&run),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("certificate failed"), "{}", stderr(&o));
    let o = export(&bad7, &dir.join("f7.h"), &dir.join("f7.rs"), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("failed_ch7.json"), "{}", stderr(&o));
    assert!(!run.exists() && !dir.join("f7.h").exists() && !dir.join("f7.rs").exists());
    assert_eq!(std::fs::read(&bad7).unwrap(), before);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn allow_uncertified_runs_studies_and_export_still_refuses() {
    let (dir, design_path, log) = observer_fixture("allow");
    let mut v = json(&design_path);
    let g = v["gains"][1][1][0].as_f64().unwrap();
    v["gains"][1][1][0] = serde_json::json!(g * (1.0 + 1e-3));
    let bad = dir.join("edited.json");
    std::fs::write(&bad, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let before = std::fs::read(&bad).unwrap();
    let flag = ["--allow-uncertified"];
    // simulate, replay and campaign run it, warn, and record it.
    let runs = [
        (
            "simulate",
            simulate(&bad, &dir.join("sim"), &flag),
            dir.join("sim"),
        ),
        (
            "replay",
            replay(&log, &bad, &dir.join("rp"), &flag),
            dir.join("rp"),
        ),
        (
            "campaign",
            campaign(&bad, &dir.join("camp"), &flag),
            dir.join("camp"),
        ),
    ];
    for (what, o, out) in runs {
        ok(&o);
        let err = stderr(&o);
        assert!(
            err.contains("warning")
                && err.contains("digest mismatch")
                && err.contains("edited.json"),
            "{what}: {err}"
        );
        let r = json(&out.join("run.json"));
        let rec = &r["design_integrity"];
        assert_eq!(rec["verified"], false, "{what}: {r}");
        assert_eq!(rec["allowed_by"], "--allow-uncertified", "{what}: {r}");
        assert!(
            rec["problems"][0]
                .as_str()
                .unwrap()
                .contains("digest mismatch"),
            "{what}: {r}"
        );
    }
    // The simulation is the edited design's, not the sealed one's: its
    // observer gain differs by 1e-3 relative, so the estimate moves.
    let genuine = dir.join("genuine_run");
    assert_eq!(
        json(&genuine.join("run.json"))["design_integrity"]["verified"],
        true
    );
    assert_ne!(
        std::fs::read(genuine.join("trace.csv")).unwrap(),
        std::fs::read(dir.join("sim").join("trace.csv")).unwrap()
    );
    // export has no such option, and refuses the file.
    let (h, m) = (dir.join("a.h"), dir.join("a.rs"));
    let o = export(&bad, &h, &m, &flag);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--allow-uncertified"), "{}", stderr(&o));
    let o = export(&bad, &h, &m, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("digest mismatch"), "{}", stderr(&o));
    assert!(!h.exists() && !m.exists());
    assert_eq!(std::fs::read(&bad).unwrap(), before);

    // A design file without a digest (an earlier lpvev): refused by export
    // and, without the option, by simulate; run with it.
    let mut old = json(&design_path);
    old.as_object_mut().unwrap().remove("integrity");
    let unsealed = dir.join("unsealed.json");
    std::fs::write(&unsealed, serde_json::to_string_pretty(&old).unwrap()).unwrap();
    let o = export(&unsealed, &h, &m, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no `integrity` record"),
        "{}",
        stderr(&o)
    );
    let o = simulate(&unsealed, &dir.join("old"), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("unsealed.json"), "{}", stderr(&o));
    assert!(!dir.join("old").exists() && !h.exists() && !m.exists());
    ok(&simulate(&unsealed, &dir.join("old"), &flag));
    assert_eq!(
        json(&dir.join("old").join("run.json"))["design_integrity"]["verified"],
        false
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_observer_of_an_observer_based_feedback_is_verified_too() {
    let (dir, observer, _) = observer_fixture("observer");
    let feedback = dir.join("feedback.json");
    design("ch1_state_feedback.toml", &feedback);
    let mut v = json(&observer);
    let g = v["gains"][0][1][0].as_f64().unwrap();
    v["gains"][0][1][0] = serde_json::json!(f64::from_bits(g.to_bits() - 1));
    let bad = dir.join("edited_observer.json");
    std::fs::write(&bad, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let before = std::fs::read(&bad).unwrap();
    let run = |obs: &Path, out: &Path, extra: &[&str]| {
        let (sc, d, ob, o) = (
            example("scenario_channel.toml"),
            s(&feedback),
            s(obs),
            s(out),
        );
        let mut args = vec![
            "simulate",
            &sc,
            "--design",
            &d,
            "--observer",
            &ob,
            "-o",
            &o,
            "--quiet",
        ];
        args.extend_from_slice(extra);
        lpvev(&args)
    };
    let out = dir.join("fb");
    let o = run(&bad, &out, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("edited_observer.json") && stderr(&o).contains("digest mismatch"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
    assert_eq!(std::fs::read(&bad).unwrap(), before);
    // With the option it runs; run.json tells which design did not verify.
    ok(&run(&bad, &out, &["--allow-uncertified"]));
    let r = json(&out.join("run.json"));
    assert_eq!(r["design_integrity"]["verified"], true, "{r}");
    assert_eq!(r["observer_integrity"]["verified"], false, "{r}");
    // The sealed observer verifies without it.
    let good = dir.join("fb_good");
    ok(&run(&observer, &good, &[]));
    assert_eq!(
        json(&good.join("run.json"))["observer_integrity"]["verified"],
        true
    );
    let _ = std::fs::remove_dir_all(&dir);
}
