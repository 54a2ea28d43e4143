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

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use common::{example, json, lpvev, ok, s, scratch, stderr};
use serde_json::Value;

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

#[test]
fn every_recipe_s_digest_is_the_sha256_of_the_canonical_form() {
    let dir = scratch("recipes");
    for (recipe, spec) in RECIPES {
        let path = dir.join(format!("{recipe}.json"));
        let v = design(spec, &path);
        assert_eq!(v["recipe"], recipe);
        let record = &v["integrity"];
        assert_eq!(record["algorithm"], "sha-256", "{recipe}");
        let recorded = record["digest"].as_str().expect("a digest");
        assert_eq!(
            digest_of(&v),
            recorded,
            "{recipe}: sha256sum of the canonical form"
        );
        if let Some(py) = python_recipe(&path) {
            assert_eq!(py, recorded, "{recipe}: the Python recipe of SPECS.md");
        }
        // Each digest covers the certificate and the gains: another value
        // of either gives another digest.
        let mut edited = v.clone();
        edited["certificate"]["lmi_margin"] =
            serde_json::json!(edited["certificate"]["lmi_margin"].as_f64().unwrap() * 2.0);
        assert_ne!(digest_of(&edited), recorded, "{recipe}");
        // The file verifies: export (which never takes an unverified design)
        // accepts it.
        let o = export(
            &path,
            &dir.join(format!("{recipe}.h")),
            &dir.join(format!("{recipe}.rs")),
            &[],
        );
        ok(&o);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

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

/// JSON text of `v` with every non-integer number respelled in upper-case
/// exponent form (`5E-1` for `0.5`), compact.
fn respelled(v: &Value) -> String {
    match v {
        Value::Number(n) if n.is_f64() => format!("{:E}", n.as_f64().unwrap()),
        Value::Array(a) => format!(
            "[{}]",
            a.iter().map(respelled).collect::<Vec<_>>().join(", ")
        ),
        Value::Object(o) => {
            let inner: Vec<String> = o
                .iter()
                .rev()
                .map(|(k, x)| format!("{}: {}", serde_json::to_string(k).unwrap(), respelled(x)))
                .collect();
            format!("{{\n{}\n}}", inner.join(",\n"))
        }
        other => serde_json::to_string(other).unwrap(),
    }
}

#[test]
fn reformatting_the_json_keeps_the_digest_valid() {
    let (dir, design_path, log) = observer_fixture("format");
    let v = json(&design_path);
    let mut tabs = Vec::new();
    let fmt = serde_json::ser::PrettyFormatter::with_indent(b"\t");
    let mut ser = serde_json::Serializer::with_formatter(&mut tabs, fmt);
    serde::Serialize::serialize(&v, &mut ser).unwrap();
    let variants = [
        ("compact", serde_json::to_string(&v).unwrap()),
        ("tabs", String::from_utf8(tabs).unwrap()),
        ("respelled", respelled(&v)),
    ];
    for (name, text) in &variants {
        assert_ne!(
            text.as_bytes(),
            std::fs::read(&design_path).unwrap().as_slice()
        );
        let path = dir.join(format!("{name}.json"));
        std::fs::write(&path, text).unwrap();
        let o = export(
            &path,
            &dir.join(format!("{name}.h")),
            &dir.join(format!("{name}.rs")),
            &[],
        );
        ok(&o);
    }
    let compact = dir.join("compact.json");
    ok(&simulate(&compact, &dir.join("sim"), &[]));
    ok(&replay(
        &log,
        &dir.join("respelled.json"),
        &dir.join("rp"),
        &[],
    ));
    // The run folder's copy of the design verifies too.
    ok(&export(
        &dir.join("sim").join("design.json"),
        &dir.join("copy.h"),
        &dir.join("copy.rs"),
        &[],
    ));
    assert_eq!(
        std::fs::read(dir.join("copy.h")).unwrap(),
        std::fs::read(dir.join("compact.h")).unwrap()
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
