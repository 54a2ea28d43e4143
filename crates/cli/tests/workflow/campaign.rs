//! Campaigns: the union of the shards is the full run; a delay axis
//! streams JSON lines and `--quiet` silences everything.

use super::*;

#[test]
fn campaign_shards_union_equals_the_full_run() {
    let dir = scratch("campaign");
    let design = observer_design(&dir);
    let full = dir.join("full");
    ok(&lpvev(&[
        "campaign",
        &example("campaign.toml"),
        "--design",
        &s(&design),
        "-o",
        &s(&full),
        "--quiet",
    ]));
    let lines = |p: &Path| -> Vec<String> {
        std::fs::read_to_string(p.join("results.jsonl"))
            .unwrap()
            .lines()
            .map(String::from)
            .collect()
    };
    let all = lines(&full);
    assert_eq!(all.len(), 3 * 2 * 2 * 2);
    // One thread gives the same lines as the default pool.
    let single = dir.join("single");
    let o = Command::new(env!("CARGO_BIN_EXE_lpvev"))
        .args([
            "campaign",
            &example("campaign.toml"),
            "--design",
            &s(&design),
            "-o",
            &s(&single),
            "--quiet",
        ])
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .expect("runs");
    ok(&o);
    assert_eq!(lines(&single), all, "independent of the thread count");
    let mut union = Vec::new();
    for i in 1..=3 {
        let out = dir.join(format!("shard{i}"));
        ok(&lpvev(&[
            "campaign",
            &example("campaign.toml"),
            "--design",
            &s(&design),
            "--shard",
            &format!("{i}/3"),
            "-o",
            &s(&out),
            "--quiet",
        ]));
        union.extend(lines(&out));
    }
    let case = |l: &String| {
        serde_json::from_str::<Value>(l).unwrap()["case"]
            .as_u64()
            .unwrap()
    };
    union.sort_by_key(case);
    assert_eq!(union, all, "union of the shards == full run, byte for byte");
    let summary = json(&full.join("summary.json"));
    assert_eq!(num(&summary, "failed"), 0.0);
    assert!(full.join("summary.svg").exists() && full.join("summary.png").exists());
    // Heavier vehicles (mass × 1.2) are a model mismatch for the observer:
    // the error grows on average — a property of the physics, not of the code.
    let rows: Vec<Value> = all
        .iter()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let mean = |k: f64| {
        let v: Vec<f64> = rows
            .iter()
            .filter(|r| r["mass_scale"].as_f64() == Some(k))
            .map(|r| num(&r["metrics"], "beta_error_rms_rad"))
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    assert!(mean(1.2) > mean(1.0), "{} vs {}", mean(1.2), mean(1.0));
    ok(&lpvev(&["report", &s(&full), "--quiet"]));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn campaign_delay_axis_streams_json_lines_and_quiet_silences_everything() {
    let dir = scratch("delay");
    let design = dir.join("design_observer.json");
    // Off a terminal and without --quiet: a text summary on stdout, no progress on stderr.
    let o = lpvev(&["design", &example("ch1_observer.toml"), "-o", &s(&design)]);
    ok(&o);
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
    assert!(!o.stdout.is_empty());
    let out = dir.join("run");
    let o = lpvev(&[
        "campaign",
        &example("campaign_delay.toml"),
        "--design",
        &s(&design),
        "--jsonl",
        "-o",
        &s(&out),
    ]);
    ok(&o);
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
    let mut streamed: Vec<Value> = String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).expect("every stdout line is JSON"))
        .collect();
    let file: Vec<Value> = std::fs::read_to_string(out.join("results.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(file.len(), 4);
    let cases: Vec<u64> = file.iter().map(|l| l["case"].as_u64().unwrap()).collect();
    assert_eq!(cases, vec![0, 1, 2, 3], "the file is in case order");
    streamed.sort_by_key(|l| l["case"].as_u64());
    assert_eq!(streamed, file, "the stream holds the same lines");
    let delays: Vec<f64> = file.iter().map(|l| num(l, "delay_s")).collect();
    assert_eq!(delays, vec![0.0, 0.0, 0.1, 0.1]);
    // The observer sees the yaw rate 100 ms late: its estimate of the
    // current sideslip gets worse (physics of the stale data, seed by seed).
    for k in 0..2 {
        let (fresh, stale) = (
            num(&file[k]["metrics"], "beta_error_rms_rad"),
            num(&file[k + 2]["metrics"], "beta_error_rms_rad"),
        );
        assert!(stale > 1.2 * fresh, "seed {k}: {stale} vs {fresh}");
    }
    // --quiet: nothing on stdout or stderr.
    let q = dir.join("quiet");
    let o = lpvev(&[
        "campaign",
        &example("campaign_delay.toml"),
        "--design",
        &s(&design),
        "--shard",
        "1/2",
        "-o",
        &s(&q),
        "--quiet",
    ]);
    ok(&o);
    assert!(o.stdout.is_empty() && o.stderr.is_empty(), "{}", stderr(&o));
    let o = lpvev(&[
        "design",
        &example("ch1_observer.toml"),
        "-o",
        &s(&dir.join("d2.json")),
        "--quiet",
    ]);
    ok(&o);
    assert!(o.stdout.is_empty() && o.stderr.is_empty(), "{}", stderr(&o));
    // --json and --jsonl exclude each other; a delay axis needs a channel.
    let o = lpvev(&[
        "campaign",
        &example("campaign_delay.toml"),
        "--design",
        &s(&design),
        "--json",
        "--jsonl",
        "-o",
        &s(&dir.join("x")),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let c = std::fs::read_to_string(example("campaign_delay.toml")).unwrap();
    let bad = dir.join("no_channel.toml");
    let cut = c.find("[channel]").unwrap();
    std::fs::write(
        &bad,
        c[..cut].replace("scenario_sine.toml", &example("scenario_sine.toml")),
    )
    .unwrap();
    let x = dir.join("x");
    fails_with(
        &["campaign", &s(&bad), "--design", &s(&design), "-o", &s(&x)],
        &x,
        &["scenario_sine.toml", "sweep.delay", "[channel]"],
    );
    std::fs::write(
        &bad,
        c.replace("scenario_sine.toml", &example("scenario_sine.toml"))
            .replace("delay = \"30 ms\"", "delay = \"30 ms\"\ndropout = 2.0"),
    )
    .unwrap();
    fails_with(
        &["campaign", &s(&bad), "--design", &s(&design), "-o", &s(&x)],
        &x,
        &["no_channel.toml", "channel.dropout", "2"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}
