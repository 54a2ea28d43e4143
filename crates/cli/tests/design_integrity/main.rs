//! Integrity of design files (`crates/cli/SPECS.md`, "Design file
//! (`design.json`) and its integrity record"), checked against truths
//! independent of lpvev's code:
//! * the digest `lpvev design` writes is recomputed here from the
//!   canonical form as this file rebuilds it (its own key sort, string
//!   escapes and number layout, the latter from serde_json's own float
//!   printer rather than the `{:e}` digits lpvev uses), hashed by the
//!   system's `sha256sum`, and by the Python recipe of SPECS.md when a
//!   `python3` is on `PATH`;
//! * an edit of one gain by one unit in the last place, a failed
//!   certificate re-sealed with the independently computed digest, and a
//!   file without a digest are refused by `simulate`, `replay`, `campaign`
//!   and `export` (exit 2, the file named, nothing written, the user's file
//!   byte-identical), and `--allow-uncertified` lets only the study
//!   commands run them;
//! * reformatting (compact, tab-indented, numbers respelled) keeps it valid.

#[path = "../common/mod.rs"]
mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use common::{example, json, lpvev, ok, s, scratch, stderr};
use serde_json::Value;

mod digest;
mod refusals;

/// The example spec of every recipe.
const RECIPES: [(&str, &str); 8] = [
    ("observer", "ch1_observer.toml"),
    ("state_feedback_poly_quadratic", "ch1_state_feedback.toml"),
    ("sliding_mode_observer", "ch2_sliding_mode_observer.toml"),
    (
        "finite_frequency_observer",
        "ch3_finite_frequency_observer.toml",
    ),
    ("fault_detector", "ch4_fault_detector.toml"),
    ("output_feedback", "ch5_output_feedback.toml"),
    ("delayed_feedback", "ch6_delayed_feedback.toml"),
    ("input_constrained", "ch7_input_constrained.toml"),
];

/// A number as the canonical form writes it, rebuilt from serde_json's
/// own printer (which writes `1e+16`, `1.5e-7`, `0.00001`, `12.0`): the
/// fixed layout of `−5 ≤ e ≤ 15` is the same, the exponent loses its `+`.
fn number(n: &serde_json::Number) -> String {
    if n.is_u64() || n.is_i64() {
        return n.to_string();
    }
    let text = n.to_string();
    match text.split_once('e') {
        Some((mantissa, exp)) => {
            let e: i32 = exp.parse().expect("exponent");
            let mantissa = mantissa.strip_suffix(".0").unwrap_or(mantissa);
            format!("{mantissa}e{e}")
        }
        None => text,
    }
}

/// A string with the minimal JSON escapes.
fn string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            '\u{8}' => out.push_str("\\b"),
            '\u{c}' => out.push_str("\\f"),
            c if u32::from(c) < 0x20 => out.push_str(&format!("\\u{:04x}", u32::from(c))),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The canonical form of SPECS.md, written here independently.
fn canon(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => b.to_string(),
        Value::Number(n) => number(n),
        Value::String(t) => string(t),
        Value::Array(a) => format!("[{}]", a.iter().map(canon).collect::<Vec<_>>().join(",")),
        Value::Object(o) => {
            let mut members: Vec<(&String, &Value)> = o.iter().collect();
            members.sort_by(|a, b| a.0.as_bytes().cmp(b.0.as_bytes()));
            let inner: Vec<String> = members
                .into_iter()
                .map(|(k, x)| format!("{}:{}", string(k), canon(x)))
                .collect();
            format!("{{{}}}", inner.join(","))
        }
    }
}

/// SHA-256 of `bytes` by the system's `sha256sum`.
fn sha256sum(bytes: &[u8]) -> String {
    use std::io::Write;
    let mut child = Command::new("sha256sum")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("sha256sum (coreutils) runs");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(bytes)
        .expect("write to sha256sum");
    let out = child.wait_with_output().expect("sha256sum output");
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let hex = text
        .split_whitespace()
        .next()
        .expect("a digest")
        .to_string();
    assert_eq!(hex.len(), 64, "{text}");
    hex
}

/// The digest of a design file's JSON, computed by this test: the
/// canonical form without `integrity`, hashed by `sha256sum`.
fn digest_of(v: &Value) -> String {
    let mut v = v.clone();
    v.as_object_mut().expect("an object").remove("integrity");
    sha256sum(canon(&v).as_bytes())
}

/// Writes `v` as pretty JSON with its `integrity.digest` recomputed by
/// [`digest_of`] (a file edited on purpose and sealed again).
fn reseal(v: &mut Value, path: &Path) {
    let d = digest_of(v);
    v["integrity"]["digest"] = Value::String(d);
    std::fs::write(path, serde_json::to_string_pretty(v).unwrap()).unwrap();
}

/// The Python recipe of SPECS.md, run on `path` (None without python3).
fn python_recipe(path: &Path) -> Option<String> {
    let python = common::find_tool("python3")?;
    let specs = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("SPECS.md"))
        .expect("SPECS.md");
    let section = &specs[specs
        .find("## Design file (`design.json`) and its integrity record")
        .expect("the integrity section of SPECS.md")..];
    let start = section.find("```python\n").expect("the Python recipe") + 10;
    let script = &section[start..start + section[start..].find("```").unwrap()];
    let script_path = path.with_extension("check.py");
    std::fs::write(&script_path, script).unwrap();
    let o = Command::new(python)
        .arg(&script_path)
        .arg(path)
        .output()
        .expect("python3 runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.trim_end().ends_with("verified"), "{text}");
    Some(text.split_whitespace().next().unwrap().to_string())
}

fn design(spec: &str, out: &Path) -> Value {
    ok(&lpvev(&[
        "design",
        &example(spec),
        "-o",
        &s(out),
        "--quiet",
    ]));
    json(out)
}

/// The ch1 observer design, a simulated log of it, and the scratch folder.
fn observer_fixture(tag: &str) -> (PathBuf, PathBuf, PathBuf) {
    let dir = scratch(tag);
    let design_path = dir.join("design.json");
    design("ch1_observer.toml", &design_path);
    let run = dir.join("genuine_run");
    ok(&lpvev(&[
        "simulate",
        &example("scenario_sine.toml"),
        "--design",
        &s(&design_path),
        "-o",
        &s(&run),
        "--quiet",
    ]));
    (dir, design_path, run.join("trace.csv"))
}

fn simulate(design: &Path, out: &Path, extra: &[&str]) -> Output {
    let (sc, d, o) = (example("scenario_sine.toml"), s(design), s(out));
    let mut args = vec!["simulate", &sc, "--design", &d, "-o", &o, "--quiet"];
    args.extend_from_slice(extra);
    lpvev(&args)
}

fn replay(log: &Path, design: &Path, out: &Path, extra: &[&str]) -> Output {
    let (l, d, m, o) = (s(log), s(design), example("replay_columns.toml"), s(out));
    let mut args = vec![
        "replay", &l, "--design", &d, "--map", &m, "-o", &o, "--quiet",
    ];
    args.extend_from_slice(extra);
    lpvev(&args)
}

fn export(design: &Path, header: &Path, module: &Path, extra: &[&str]) -> Output {
    let (d, h, r) = (s(design), s(header), s(module));
    let mut args = vec!["export", &d, "--c", &h, "--rust", &r, "--quiet"];
    args.extend_from_slice(extra);
    lpvev(&args)
}

/// One case of the campaign example (shard 1 of its 24 cases).
fn campaign(design: &Path, out: &Path, extra: &[&str]) -> Output {
    let (c, d, o) = (example("campaign.toml"), s(design), s(out));
    let mut args = vec![
        "campaign", &c, "--design", &d, "--shard", "1/24", "-o", &o, "--quiet",
    ];
    args.extend_from_slice(extra);
    lpvev(&args)
}

/// Every command refuses the design at `bad` with exit 2, a message naming
/// the file and containing each of `needles` and "nothing was written" (and
/// the option `--allow-uncertified` for the study commands only), no
/// output, and the file left byte for byte as it was.
fn refused_everywhere(dir: &Path, bad: &Path, log: &Path, needles: &[&str]) {
    let before = std::fs::read(bad).unwrap();
    let name = bad.file_name().unwrap().to_string_lossy().into_owned();
    let outs = [
        dir.join("refused_sim"),
        dir.join("refused_replay"),
        dir.join("refused_campaign"),
    ];
    let (header, module) = (dir.join("refused.h"), dir.join("refused.rs"));
    let runs = [
        ("simulate", simulate(bad, &outs[0], &[])),
        ("replay", replay(log, bad, &outs[1], &[])),
        ("campaign", campaign(bad, &outs[2], &[])),
        ("export", export(bad, &header, &module, &[])),
    ];
    for (what, o) in runs {
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{what}: {err}");
        assert!(err.contains(&name), "{what} names the file: {err}");
        assert!(err.contains("nothing was written"), "{what}: {err}");
        for n in needles {
            assert!(err.contains(n), "{what}: `{n}` missing from: {err}");
        }
        // The study commands name their option; export has none to offer.
        assert_eq!(
            err.contains("--allow-uncertified"),
            what != "export",
            "{what}: {err}"
        );
    }
    for p in outs.iter().chain([&header, &module]) {
        assert!(!p.exists(), "{} was written", p.display());
    }
    assert_eq!(
        std::fs::read(bad).unwrap(),
        before,
        "the design file changed"
    );
}
