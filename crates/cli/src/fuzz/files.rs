//! Fuzzing of the data-file readers: CSV logs, design files, SDPA files
//! and system JSON files.

use super::fixtures::*;
use super::*;

#[test]
fn csv_logs() {
    let base = vec![fixture_log().into_bytes()];
    let cols = map_of("replay_columns.toml");
    let r = fuzz(
        "log-observer",
        "log.csv",
        &base,
        CSV_VALUES,
        1500,
        |p| {
            crate::replay::replay(
                p,
                &read_log(p)?,
                &cols,
                observer(),
                crate::recipe::sample_rate::RangeMode::Include,
            )
            .map(|_| ())
        },
        row_and_line,
    );
    assert_mixed(r, "logs (observer)");
    let cols = map_of("replay_columns_ch2.toml");
    let r = fuzz(
        "log-smo",
        "log.csv",
        &base,
        CSV_VALUES,
        400,
        |p| {
            let mut obs = crate::recipe::sliding_mode_observer::online::OnlineSmo::new(smo())?;
            let limits = crate::recipe::log_replay::Limits {
                range: obs.range(),
                pole_rate: crate::recipe::sliding_mode_observer::pole_rate(smo()),
                mode: crate::recipe::sample_rate::RangeMode::Include,
            };
            crate::recipe::log_replay::replay_with(
                p,
                &read_log(p)?,
                &cols,
                &mut obs,
                true,
                true,
                limits,
            )
            .map(|_| ())
        },
        row_and_line,
    );
    assert_mixed(r, "logs (sliding-mode observer)");
    let cols = map_of("replay_columns_detector.toml");
    let args = crate::recipe::fault_detector::replay::DetectorArgs {
        threshold: Some(1e-4),
        warmup: 0.5,
    };
    let r = fuzz(
        "log-detector",
        "log.csv",
        &base,
        CSV_VALUES,
        400,
        |p| {
            crate::recipe::fault_detector::replay::replay(
                p,
                &read_log(p)?,
                &cols,
                detector(),
                args,
                crate::recipe::sample_rate::RangeMode::Include,
            )
            .map(|_| ())
        },
        row_and_line,
    );
    assert_mixed(r, "logs (fault detector)");
}

#[test]
fn design_files() {
    let block = |name: &str| serde_json::to_vec_pretty(&design_of(name)).expect("json");
    let book = |name: &str| serde_json::to_vec_pretty(&book_design_of(name)).expect("json");
    let bases = vec![
        crate::integrity::sealed_text(&mut observer().clone())
            .expect("sealed")
            .into_bytes(),
        block("ch1_state_feedback.toml"),
        block("ch3_finite_frequency_observer.toml"),
        serde_json::to_vec_pretty(smo()).expect("json"),
        serde_json::to_vec_pretty(detector()).expect("json"),
        book("ch5_output_feedback.toml"),
        book("ch6_delayed_feedback.toml"),
        book("ch7_input_constrained.toml"),
    ];
    let r = fuzz(
        "design-file",
        "design.json",
        &bases,
        JSON_VALUES,
        300,
        open_design,
        no_extra,
    );
    assert_mixed(r, "design files");
}

#[test]
fn sdpa_files() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../sdp/tests/data/sdplib");
    let bases: Vec<Vec<u8>> = ["truss1.dat-s", "control1.dat-s", "hinf1.dat-s"]
        .iter()
        .map(|n| std::fs::read(dir.join(n)).expect("SDPLIB file"))
        .collect();
    let r = fuzz(
        "sdpa",
        "problem.dat-s",
        &bases,
        SDPA_VALUES,
        400,
        crate::sdp::read_problem,
        |_, msg| {
            if msg.contains("cannot read") || msg.contains("line ") {
                Ok(())
            } else {
                Err(format!("an SDPA error without its line: {msg}"))
            }
        },
    );
    assert_mixed(r, "SDPA files");
}

#[test]
fn system_json_files() {
    let bases: Vec<Vec<u8>> = [
        r#"{"a": [[0, 1], [-4, -0.4]], "b": [[0], [1]], "c": [[4, 0]], "d": [[0]]}"#,
        "{\n  \"a\": [[-1, 2, 0], [0, -3, 1], [0, 0, -0.5]],\n  \"b\": [[1, 0], [0, 1], [1, 1]],\n  \"c\": [[1, 0, 0], [0, 1, 1]],\n  \"d\": [[0, 0], [0.1, 0]]\n}\n",
        r#"{"a": [[1]], "b": [[1]], "c": [[1]], "d": [[2]]}"#,
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect();
    let r = fuzz(
        "norm",
        "system.json",
        &bases,
        JSON_VALUES,
        400,
        |p| crate::norm::analyse(p).map_err(CliError::from),
        no_extra,
    );
    assert_mixed(r, "system files");
}

/// A shard folder as `lpvev campaign --shard 2/3` writes it for a campaign
/// of 8 cases (one case failed), in `dir`: the input of `campaign merge`.
fn shard_folder(dir: &Path) {
    let mut results = String::new();
    for (j, k) in [1, 4, 7].iter().enumerate() {
        let outcome = if j == 1 {
            r#""error":"simulation failed: the vehicle spun""#.to_string()
        } else {
            format!(
                r#""metrics":{{"beta_error_rms_rad":{},"beta_error_max_rad":0.03,"steps":2000}}"#,
                0.001 * (*k as f64 + 0.5)
            )
        };
        results.push_str(&format!(
            r#"{{"case":{k},"delay_s":null,"mass_scale":1.2,"mu":0.9,"seed":{},"speed_mps":{}.5,{outcome}}}"#,
            k % 2 + 1,
            10 + k
        ));
        results.push('\n');
    }
    let summary = serde_json::json!({
        "metric": "beta_error_rms_rad", "cases": 3, "total_cases": 8, "shard": "2/3",
        "failed": 1, "min": 0.0015, "max": 0.0075, "mean": 0.0045, "worst_case": 7,
        "campaign_digest": "0123456789abcdef0123456789abcdef0123456789abcdef0123456789abcdef",
    });
    let design = crate::integrity::sealed_text(&mut observer().clone()).expect("sealed");
    let files: Vec<(String, Vec<u8>)> = vec![
        ("results.jsonl".into(), results.into_bytes()),
        (
            "summary.json".into(),
            serde_json::to_vec_pretty(&summary).expect("json"),
        ),
        ("design.json".into(), design.into_bytes()),
        ("run.json".into(), br#"{"command": "campaign"}"#.to_vec()),
    ];
    for (name, bytes) in &files {
        std::fs::write(dir.join(name), bytes).expect("write the fixture");
    }
    let manifest = serde_json::json!({
        "format": "lpvev-output/1",
        "command": "campaign",
        "files": files.iter().map(|f| f.0.clone()).collect::<Vec<_>>(),
    });
    std::fs::write(dir.join(crate::output_dir::MANIFEST), manifest.to_string())
        .expect("write the manifest");
}

#[test]
fn campaign_shard_folders() {
    let read = |p: &Path| crate::campaign::shard_dir::read(p.parent().unwrap_or(p));
    for (file, cases) in [("results.jsonl", 1500), ("summary.json", 600)] {
        let dir = scratch(&format!("shard-{file}"));
        shard_folder(&dir);
        assert!(read(&dir.join(file)).is_ok(), "the fixture reads");
        let base = vec![std::fs::read(dir.join(file)).expect("the fixture")];
        let r = fuzz_in(
            &dir,
            "shard",
            file,
            &base,
            JSON_VALUES,
            cases,
            read,
            no_extra,
        );
        assert_mixed(r, &format!("campaign shard {file}"));
    }
}
