//! The output rules (`crates/cli/SPECS.md`, "Output rules"): lpvev
//! replaces or deletes only what it wrote itself, never an input, and a
//! run killed mid-way leaves the previous output as it was.  Every hazard
//! is tried as a user would, and the user's files are compared byte for
//! byte afterwards.

mod common;

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use common::{example, lpvev, ok, s, scratch, stderr};

/// Every file under `dir` (hidden ones included) with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).expect("list") {
            let e = e.expect("entry");
            let p = e.path();
            if e.file_type().expect("type").is_dir() {
                stack.push(p);
            } else {
                out.insert(
                    p.strip_prefix(dir).expect("inside").to_path_buf(),
                    fs::read(&p).expect("read"),
                );
            }
        }
    }
    out
}

fn refused(o: &Output, says: &str) {
    assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(o));
    let e = stderr(o);
    assert!(e.contains("refusing to write"), "{e}");
    assert!(e.contains(says), "expected {says:?} in: {e}");
    assert!(e.contains("nothing was written"), "{e}");
}

/// A chapter-1 observer design, made once per test binary.
fn design() -> &'static Path {
    static D: OnceLock<PathBuf> = OnceLock::new();
    D.get_or_init(|| {
        let dir = scratch("design");
        let d = dir.join("design.json");
        ok(&lpvev(&[
            "design",
            &example("ch1_observer.toml"),
            "-o",
            &s(&d),
            "--quiet",
        ]));
        d
    })
}

/// `lpvev simulate` of the sine scenario with the shared design into `run`.
fn simulate_into(run: &Path) {
    ok(&lpvev(&[
        "simulate",
        &example("scenario_sine.toml"),
        "--design",
        &s(design()),
        "-o",
        &s(run),
        "--quiet",
    ]));
}

/// A folder of the user's with a design and a notes file.
fn user_folder(tag: &str) -> (PathBuf, PathBuf) {
    let root = scratch(tag);
    let user = root.join("mine");
    fs::create_dir(&user).expect("mkdir");
    fs::write(user.join("notes.txt"), "my notes\n").expect("notes");
    fs::copy(design(), user.join("design.json")).expect("copy");
    (root, user)
}

#[test]
fn simulate_replay_campaign_refuse_a_folder_with_a_users_file() {
    let (root, _) = user_folder("foreign");
    let run = root.join("run");
    simulate_into(&run);
    // lpvev's own folder is replaced...
    simulate_into(&run);
    // ... until it holds a file lpvev did not write.
    fs::write(run.join("notes.txt"), "mine\n").expect("notes");
    let before = snapshot(&root);
    let trace = s(&run.join("trace.csv"));
    let attempts: Vec<Vec<String>> = vec![
        vec![
            "simulate".into(),
            example("scenario_sine.toml"),
            "--design".into(),
            s(design()),
        ],
        vec![
            "campaign".into(),
            example("campaign.toml"),
            "--design".into(),
            s(design()),
        ],
    ];
    for mut a in attempts {
        a.extend(["-o".into(), s(&run)]);
        let args: Vec<&str> = a.iter().map(String::as_str).collect();
        refused(&lpvev(&args), "notes.txt");
    }
    // Replay from a copy of the trace (the trace itself is inside `run`).
    let log = root.join("log.csv");
    fs::copy(&trace, &log).expect("copy");
    let before_log = fs::read(&log).expect("log");
    refused(
        &lpvev(&[
            "replay",
            &s(&log),
            "--design",
            &s(design()),
            "--map",
            &example("replay_columns.toml"),
            "-o",
            &s(&run),
        ]),
        "notes.txt",
    );
    assert_eq!(fs::read(&log).expect("log"), before_log);
    fs::remove_file(&log).expect("rm");
    assert_eq!(snapshot(&root), before, "every file byte-identical");
    let _ = fs::remove_dir_all(&root);
}

#[test]
fn a_non_empty_folder_lpvev_did_not_write_is_refused_by_every_command() {
    let (root, user) = user_folder("user");
    let before = snapshot(&root);
    let out = s(&user);
    let cases: Vec<Vec<String>> = vec![
        vec![
            "reproduce".into(),
            "sdplib".into(),
            "-o".into(),
            out.clone(),
        ],
        vec![
            "simulate".into(),
            example("scenario_sine.toml"),
            "--design".into(),
            s(design()),
            "-o".into(),
            out.clone(),
        ],
        vec![
            "campaign".into(),
            example("campaign.toml"),
            "--design".into(),
            s(design()),
            "-o".into(),
            out.clone(),
        ],
    ];
    for a in cases {
        let args: Vec<&str> = a.iter().map(String::as_str).collect();
        refused(&lpvev(&args), "lpvev did not write");
    }
    assert_eq!(snapshot(&root), before);
    let _ = fs::remove_dir_all(&root);
}

#[test]
fn an_output_that_is_contains_or_lies_in_an_input_is_refused() {
    let (root, user) = user_folder("inputs");
    let d = user.join("design.json");
    let log = user.join("log.csv");
    simulate_into(&root.join("run"));
    fs::copy(root.join("run/trace.csv"), &log).expect("log");
    fs::remove_dir_all(root.join("run")).expect("rm");
    let before = snapshot(&root);
    let map = example("replay_columns.toml");
    let replay = |out: &Path| {
        lpvev(&[
            "replay",
            &s(&log),
            "--design",
            &s(&d),
            "--map",
            &map,
            "-o",
            &s(out),
        ])
    };
    // The log itself: it stays a file with its bytes (no hidden copy).
    refused(&replay(&log), "is the input");
    // The folder holding the log and the design.
    refused(&replay(&user), "contains the input");
    // The design as the output of `design`, the spec as its own output.
    refused(
        &lpvev(&["design", &example("ch1_observer.toml"), "-o", &s(&log)]),
        "not an lpvev design file",
    );
    let spec = user.join("spec.toml");
    fs::copy(example("ch1_observer.toml"), &spec).expect("spec");
    let before_spec = snapshot(&root);
    refused(
        &lpvev(&["design", &s(&spec), "-o", &s(&spec)]),
        "is the input",
    );
    assert_eq!(snapshot(&root), before_spec);
    fs::remove_file(&spec).expect("rm");
    // Export onto the design file, or both outputs onto one file.
    refused(&lpvev(&["export", &s(&d), "--c", &s(&d)]), "is the input");
    let h = root.join("x.h");
    refused(
        &lpvev(&["export", &s(&d), "--c", &s(&h), "--rust", &s(&h)]),
        "also the output",
    );
    assert!(!h.exists());
    // The scenario's folder as a campaign output (it holds the spec).
    let camp = user.join("campaign.toml");
    fs::write(
        &camp,
        fs::read_to_string(example("campaign.toml"))
            .expect("campaign")
            .replace(
                "scenario = \"",
                &format!(
                    "scenario = \"{}/",
                    s(Path::new(&example("scenario_sine.toml"))
                        .parent()
                        .expect("examples"))
                ),
            ),
    )
    .expect("campaign");
    let before_camp = snapshot(&root);
    refused(
        &lpvev(&["campaign", &s(&camp), "--design", &s(&d), "-o", &s(&user)]),
        "contains the input",
    );
    assert_eq!(snapshot(&root), before_camp);
    fs::remove_file(&camp).expect("rm");
    assert_eq!(snapshot(&root), before, "every file byte-identical");
    let _ = fs::remove_dir_all(&root);
}

#[test]
fn dot_home_and_root_are_refused() {
    let (root, user) = user_folder("dot");
    let before = snapshot(&root);
    let elsewhere = root.join("home-of-nobody");
    let run = |args: &[&str], cwd: &Path, home: &Path| {
        Command::new(env!("CARGO_BIN_EXE_lpvev"))
            .args(args)
            .current_dir(cwd)
            .env("HOME", home)
            .output()
            .expect("runs")
    };
    let sim = |out: &str| {
        vec![
            "simulate".to_string(),
            example("scenario_sine.toml"),
            "--design".into(),
            s(design()),
            "-o".into(),
            out.to_string(),
        ]
    };
    for (out, says) in [
        (".", "current folder"),
        ("./", "current folder"),
        ("..", "contains the current folder"),
        ("/", "root folder"),
    ] {
        for a in [
            sim(out),
            vec!["reproduce".into(), "sdplib".into(), "-o".into(), out.into()],
        ] {
            let args: Vec<&str> = a.iter().map(String::as_str).collect();
            refused(&run(&args, &user, &elsewhere), says);
        }
    }
    // The home folder, given as a path from elsewhere.
    let a = sim(&s(&user));
    let args: Vec<&str> = a.iter().map(String::as_str).collect();
    refused(&run(&args, &root, &user), "home folder");
    // `.` is refused even when empty.
    let empty = root.join("empty");
    fs::create_dir(&empty).expect("mkdir");
    let a = sim(".");
    let args: Vec<&str> = a.iter().map(String::as_str).collect();
    refused(&run(&args, &empty, &elsewhere), "current folder");
    fs::remove_dir(&empty).expect("rm");
    assert_eq!(snapshot(&root), before);
    let _ = fs::remove_dir_all(&root);
}

#[test]
fn design_and_export_replace_only_files_lpvev_wrote() {
    let (root, user) = user_folder("files");
    let theirs = user.join("notes.txt");
    let before = snapshot(&root);
    refused(
        &lpvev(&["design", &example("ch1_observer.toml"), "-o", &s(&theirs)]),
        "not an lpvev design file",
    );
    refused(
        &lpvev(&["design", &example("ch1_observer.toml"), "-o", &s(&user)]),
        "is a folder",
    );
    let header = user.join("ecu.h");
    fs::write(&header, "#pragma once /* the user's */\n").expect("header");
    let before_h = snapshot(&root);
    refused(
        &lpvev(&["export", &s(design()), "--c", &s(&header)]),
        "not a header or module generated by lpvev",
    );
    assert_eq!(snapshot(&root), before_h);
    fs::remove_file(&header).expect("rm");
    assert_eq!(snapshot(&root), before);
    // lpvev's own files are replaced.
    let mine = root.join("again.json");
    fs::copy(design(), &mine).expect("copy");
    ok(&lpvev(&[
        "design",
        &example("ch1_observer.toml"),
        "-o",
        &s(&mine),
        "--quiet",
    ]));
    let h = root.join("d.h");
    ok(&lpvev(&["export", &s(&mine), "--c", &s(&h), "--quiet"]));
    ok(&lpvev(&["export", &s(&mine), "--c", &s(&h), "--quiet"]));
    let _ = fs::remove_dir_all(&root);
}

#[test]
fn report_writes_only_into_an_lpvev_folder() {
    let (root, user) = user_folder("report");
    let before = snapshot(&root);
    refused(&lpvev(&["report", &s(&user)]), "not a folder lpvev wrote");
    assert_eq!(snapshot(&root), before);
    let run = root.join("run");
    simulate_into(&run);
    ok(&lpvev(&["report", &s(&run), "--quiet"]));
    ok(&lpvev(&["report", &s(&run), "--quiet"]));
    // The page is in the manifest: the folder can still be replaced.
    simulate_into(&run);
    // A report.html of the user's is kept.
    fs::write(run.join("report.html"), "<p>mine</p>").expect("page");
    refused(&lpvev(&["report", &s(&run)]), "report.html");
    assert_eq!(
        fs::read(run.join("report.html")).expect("kept"),
        b"<p>mine</p>"
    );
    let _ = fs::remove_dir_all(&root);
}

/// Hidden entries of `dir` other than lpvev's manifest.
fn hidden(dir: &Path) -> Vec<String> {
    fs::read_dir(dir)
        .expect("list")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect()
}

#[test]
fn a_reproduce_killed_mid_run_leaves_the_previous_report_intact() {
    let root = scratch("kill");
    let report = root.join("report");
    let args = ["reproduce", "ch5", "--quick", "--quiet", "-o"];
    let t0 = Instant::now();
    let first = Command::new(env!("CARGO_BIN_EXE_lpvev"))
        .args(args)
        .arg(&report)
        .output()
        .expect("runs");
    let full = t0.elapsed();
    assert!(
        matches!(first.status.code(), Some(0 | 1)),
        "{}",
        stderr(&first)
    );
    let before = snapshot(&root);
    assert!(before.len() > 5, "a report with files");
    let (mut during_write, mut kept) = (0, 0);
    // Signals at fractions of a full run, then as soon as the staging
    // folder appears (the write stage itself).
    let mut plans: Vec<(i32, Option<Duration>)> = Vec::new();
    for (k, f) in [0.1, 0.4, 0.7, 0.9].iter().enumerate() {
        let sig = if k % 2 == 0 { 2 } else { 15 };
        plans.push((sig, Some(full.mul_f64(*f))));
    }
    for k in 0..6 {
        plans.push((if k % 2 == 0 { 15 } else { 2 }, None));
    }
    for (sig, at) in plans {
        let mut child = Command::new(env!("CARGO_BIN_EXE_lpvev"))
            .args(args)
            .arg(&report)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn");
        let start = Instant::now();
        let mut seen_staging = false;
        loop {
            if let Ok(Some(_)) = child.try_wait() {
                break;
            }
            let fire = match at {
                Some(t) => start.elapsed() >= t,
                None => {
                    seen_staging = hidden(&root).iter().any(|n| n.contains("lpvev-partial"));
                    seen_staging || start.elapsed() > full * 3
                }
            };
            if fire {
                let _ = Command::new("kill")
                    .arg(format!("-{sig}"))
                    .arg(child.id().to_string())
                    .status();
                break;
            }
            std::thread::sleep(Duration::from_micros(200));
        }
        let status = child.wait().expect("wait");
        during_write += usize::from(seen_staging);
        // Either the run finished first (a new, complete report) or the
        // previous report is byte-identical; never a stray hidden file.
        assert_eq!(
            hidden(&root),
            Vec::<String>::new(),
            "signal {sig} at {at:?}"
        );
        let after = snapshot(&root);
        if after == before {
            kept += 1;
        } else {
            // The signal came after the swap: the new report is complete.
            let names = |m: &BTreeMap<PathBuf, Vec<u8>>| m.keys().cloned().collect::<Vec<_>>();
            assert_eq!(
                names(&after),
                names(&before),
                "signal {sig} at {at:?} (exit {:?}): neither the previous report nor a complete new one",
                status.code()
            );
        }
    }
    assert!(kept > 0, "at least one run was stopped before its swap");
    assert!(
        during_write > 0,
        "at least one signal arrived during the write stage"
    );
    let _ = fs::remove_dir_all(&root);
}

#[test]
fn a_write_that_fails_for_lack_of_space_keeps_the_previous_run() {
    // A file-size limit (`ulimit -f`, SIGXFSZ ignored so `write` fails with
    // EFBIG) stands in for a full disk: the trace no longer fits.
    let root = scratch("full");
    let run = root.join("run");
    let sim = |limit_blocks: Option<u32>| {
        let mut script = String::from("trap '' XFSZ; ");
        if let Some(b) = limit_blocks {
            script.push_str(&format!("ulimit -f {b}; "));
        }
        script.push_str("exec \"$0\" \"$@\"");
        Command::new("bash")
            .arg("-c")
            .arg(script)
            .arg(env!("CARGO_BIN_EXE_lpvev"))
            .args([
                "simulate",
                &example("scenario_sine.toml"),
                "--design",
                &s(design()),
                "-o",
                &s(&run),
                "--quiet",
            ])
            .output()
            .expect("runs")
    };
    ok(&sim(None));
    let before = snapshot(&root);
    let o = sim(Some(8));
    assert_eq!(o.status.code(), Some(1), "stderr: {}", stderr(&o));
    assert!(stderr(&o).contains("cannot write"), "{}", stderr(&o));
    assert_eq!(
        hidden(&root),
        Vec::<String>::new(),
        "no hidden sibling left"
    );
    assert!(
        snapshot(&root) == before,
        "the previous run is byte-identical"
    );
    let _ = fs::remove_dir_all(&root);
}
