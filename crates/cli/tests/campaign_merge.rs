//! Campaigns across machines: the shards of a campaign, run as separate
//! processes at the same time (GNU parallel, as a cluster's array job runs
//! them), merged by `lpvev campaign merge`, give the unsharded run case by
//! case, bit for bit; shards that do not make up one campaign are refused
//! and nothing is written.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

#[path = "common/mod.rs"]
mod common;
use common::{
    copy_folder, example, fails_with, find_tool, json, lpvev, observer_design, ok, s, scratch,
    stderr,
};

/// Runs the campaign `spec` (shard `shard`, when given) into `out`.
fn campaign(spec: &str, design: &Path, shard: Option<&str>, out: &Path) {
    let (design, out) = (s(design), s(out));
    let mut args = vec!["campaign", spec, "--design", &design, "-o", &out, "--quiet"];
    if let Some(i) = shard {
        args.extend(["--shard", i]);
    }
    ok(&lpvev(&args));
}

/// GNU parallel, or `None` (a notice) on a machine without it; under CI
/// (`CI` set), which installs it, its absence fails the test.
fn gnu_parallel() -> Option<PathBuf> {
    let found = find_tool("parallel").filter(|p| {
        Command::new(p)
            .arg("--version")
            .output()
            .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).contains("GNU parallel"))
    });
    if found.is_none() {
        assert!(
            std::env::var_os("CI").is_none(),
            "GNU parallel (Debian package `parallel`) is not on PATH, and CI is set: .ci/run installs it"
        );
        eprintln!("note: GNU parallel (Debian package `parallel`) is not on PATH; the concurrent-shards test is skipped");
    }
    found
}

fn rows(dir: &Path) -> Vec<Value> {
    std::fs::read_to_string(dir.join("results.jsonl"))
        .expect("results.jsonl")
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect()
}

#[test]
fn four_shards_run_concurrently_by_gnu_parallel_merge_into_the_unsharded_run() {
    let Some(parallel) = gnu_parallel() else {
        return;
    };
    let dir = scratch("parallel");
    let design = observer_design(&dir);
    let spec = example("campaign.toml");
    // Four processes at once, one rayon thread each, as four cluster tasks.
    let o = Command::new(parallel)
        .args(["--will-cite", "--halt", "now,fail=1", "-j4"])
        .args([env!("CARGO_BIN_EXE_lpvev"), "campaign", &spec, "--design"])
        .args([&s(&design), "--shard", "{}/4", "-o"])
        .arg(dir.join("s{}"))
        .args(["--quiet", ":::", "1", "2", "3", "4"])
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .expect("parallel runs");
    ok(&o);
    let merged = dir.join("merged");
    // In any order on the command line.
    let shards: Vec<String> = [3, 1, 4, 2]
        .iter()
        .map(|i| s(&dir.join(format!("s{i}"))))
        .collect();
    let mut args = vec!["campaign", "merge"];
    args.extend(shards.iter().map(String::as_str));
    let merged_arg = s(&merged);
    args.extend(["-o", merged_arg.as_str(), "--json"]);
    let m = lpvev(&args);
    ok(&m);
    let printed: Value = serde_json::from_slice(&m.stdout).expect("--json prints the summary");
    let full = dir.join("full");
    campaign(&spec, &design, None, &full);

    // Case by case: every field of every row.
    let (want, got) = (rows(&full), rows(&merged));
    assert_eq!(want.len(), 24);
    assert_eq!(got.len(), want.len());
    for (k, (w, g)) in want.iter().zip(&got).enumerate() {
        assert_eq!(g["case"].as_u64(), Some(k as u64));
        assert_eq!(g, w, "case {k}");
        for key in ["speed_mps", "mu", "mass_scale", "seed"] {
            assert_eq!(g[key], w[key], "case {k} `{key}`");
        }
        let (wm, gm) = (
            w["metrics"].as_object().unwrap(),
            g["metrics"].as_object().unwrap(),
        );
        assert_eq!(wm.keys().collect::<Vec<_>>(), gm.keys().collect::<Vec<_>>());
        for (key, x) in wm {
            if let (Some(a), Some(b)) = (x.as_f64(), gm[key].as_f64()) {
                assert_eq!(a.to_bits(), b.to_bits(), "case {k} `{key}`: {a} vs {b}");
            }
        }
    }
    let bytes = |d: &Path, f: &str| std::fs::read(d.join(f)).expect(f);
    for f in [
        "results.jsonl",
        "summary.json",
        "design.json",
        "summary.svg",
        "summary.png",
    ] {
        assert!(
            bytes(&full, f) == bytes(&merged, f),
            "{f} differs from the unsharded run's"
        );
    }
    // The summary: the same statistics, and no shard.
    let (ws, gs) = (
        json(&full.join("summary.json")),
        json(&merged.join("summary.json")),
    );
    for key in [
        "metric",
        "cases",
        "total_cases",
        "failed",
        "min",
        "max",
        "mean",
        "worst_case",
        "campaign_digest",
    ] {
        assert_eq!(gs[key], ws[key], "summary `{key}`");
        assert_eq!(printed[key], ws[key], "printed summary `{key}`");
    }
    assert!(gs["shard"].is_null(), "{gs}");
    let shard = json(&dir.join("s2/summary.json"));
    assert_eq!(shard["shard"], "2/4");
    assert_eq!(shard["cases"], 6);
    assert_eq!(shard["campaign_digest"], ws["campaign_digest"]);
    let run = json(&merged.join("run.json"));
    assert_eq!(run["command"], "campaign merge");
    let from: Vec<String> = (1..=4).map(|i| s(&dir.join(format!("s{i}")))).collect();
    assert_eq!(
        run["merged_from"],
        serde_json::json!(from),
        "in shard order"
    );
    ok(&lpvev(&["report", &s(&merged), "--quiet"]));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn shards_that_are_not_one_whole_campaign_are_refused_and_nothing_is_written() {
    let dir = scratch("refusals");
    let design = observer_design(&dir);
    let shard = |spec: &str, i: &str, name: &str| -> String {
        let out = dir.join(name);
        campaign(spec, &design, Some(i), &out);
        s(&out)
    };
    // The four-case delay sweep, and the same with other seeds.
    let spec = example("campaign_delay.toml");
    let text = std::fs::read_to_string(&spec).unwrap();
    let other = dir.join("other_seeds.toml");
    std::fs::write(
        &other,
        text.replace("scenario_sine.toml", &example("scenario_sine.toml"))
            .replace("seeds = [1, 2]", "seeds = [1, 3]"),
    )
    .unwrap();
    let (a1, a2) = (shard(&spec, "1/2", "a1"), shard(&spec, "2/2", "a2"));
    let b2 = shard(&s(&other), "2/2", "b2");
    let c1 = shard(&spec, "1/3", "c1");
    let out = dir.join("merged");
    let o = s(&out);
    let merge = |dirs: &[&str], pieces: &[&str]| {
        let mut args = vec!["campaign", "merge"];
        args.extend(dirs);
        args.extend(["-o", o.as_str()]);
        fails_with(&args, &out, pieces);
    };
    merge(
        &[&a1, &b2],
        &["b2/summary.json", "campaign_digest", "different campaigns"],
    );
    merge(&[&a1], &["missing shard 2 of 2"]);
    let copy = dir.join("a1_copy");
    copy_folder(Path::new(&a1), &copy);
    merge(
        &[&a1, &a2, &s(&copy)],
        &["shard 1/2 is given twice", "a1_copy"],
    );
    merge(
        &[&a2, &c1],
        &["c1/summary.json", "\"1/3\"", "mixed shard counts"],
    );
    // Not a campaign shard: a user's folder, and the unsharded run.
    let notes = dir.join("notes");
    std::fs::create_dir_all(&notes).unwrap();
    std::fs::write(notes.join("notes.txt"), "mine").unwrap();
    merge(
        &[&a1, &s(&notes)],
        &["notes", "not a campaign output folder"],
    );
    let full = dir.join("full");
    campaign(&spec, &design, None, &full);
    merge(
        &[&s(&full)],
        &["full/summary.json", "`shard` = null", "unsharded"],
    );
    // A corrupted results file: the file, the line and the value.
    let bad = dir.join("bad");
    copy_folder(Path::new(&a2), &bad);
    let results = bad.join("results.jsonl");
    let lines = std::fs::read_to_string(&results).unwrap();
    std::fs::write(
        &results,
        lines.replacen("\"seed\":2", "\"seed\":\"two\"", 1),
    )
    .unwrap();
    merge(
        &[&a1, &s(&bad)],
        &["bad/results.jsonl", "line 1", "`seed` = \"two\""],
    );
    std::fs::write(&results, &lines[..lines.len() - 20]).unwrap();
    merge(
        &[&a1, &s(&bad)],
        &["bad/results.jsonl", "line 2", "not a JSON case line"],
    );
    // The output may not be a shard, nor contain one.
    for target in [a1.clone(), s(&dir)] {
        let r = lpvev(&["campaign", "merge", &a1, &a2, "-o", &target]);
        assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
        assert!(stderr(&r).contains("refusing to write"), "{}", stderr(&r));
    }
    // The whole campaign merges.
    ok(&lpvev(&[
        "campaign", "merge", &a2, &a1, "-o", &o, "--quiet",
    ]));
    assert_eq!(rows(&out), rows(&full));
    let _ = std::fs::remove_dir_all(&dir);
}
