//! The `lpvev` binary as a user meets it: exit codes, stdout/stderr
//! discipline, the JSON report and the reproduction report folder.

use std::path::Path;

mod common;
use common::{lpvev, scratch, stderr, stdout};

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write test file");
    path.to_string_lossy().into_owned()
}

fn sdplib(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../sdp/tests/data/sdplib")
        .join(format!("{name}.dat-s"))
        .to_string_lossy()
        .into_owned()
}

/// minimise x subject to [[x, 1], [1, x]] ⪰ 0, whose optimum is x = 1:
/// F₁ = I, F₀ = −[[0, 1], [1, 0]].
const TINY_SDP: &str =
    "\"min x s.t. [[x,1],[1,x]] >= 0\n1\n1\n2\n1.0\n0 1 1 2 -1\n1 1 1 1 1\n1 1 2 2 1\n";

const JSON_KEYS: &[&str] = &[
    "status",
    "objective",
    "dual_objective",
    "iterations",
    "solve_seconds",
    "primal_residual",
    "dual_residual",
    "relative_gap",
];

#[test]
fn malformed_file_fails_with_the_line_and_nothing_on_stdout() {
    let dir = scratch("malformed");
    let file = write(
        &dir,
        "bad.dat-s",
        "2\n3\n2 2 -3\n1.0 2.0\n0 1 1 1 1\n1 4 1 1 1\n",
    );
    for extra in [&[][..], &["--json"][..]] {
        let mut args = vec!["sdp", file.as_str()];
        args.extend_from_slice(extra);
        let out = lpvev(&args);
        assert_eq!(out.status.code(), Some(2), "stderr: {}", stderr(&out));
        assert!(stdout(&out).is_empty(), "stdout: {}", stdout(&out));
        assert!(
            stderr(&out).contains("line 6: block index 4 out of range 1..=3"),
            "stderr: {}",
            stderr(&out)
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unreadable_file_fails_with_nothing_on_stdout() {
    let out = lpvev(&["sdp", "no/such/file.dat-s", "--json"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stdout(&out).is_empty());
    assert!(
        stderr(&out).contains("cannot read no/such/file.dat-s"),
        "{}",
        stderr(&out)
    );
}

#[cfg(not(feature = "clarabel"))]
#[test]
fn clarabel_backend_without_the_feature_is_a_clear_error() {
    let dir = scratch("clarabel");
    let file = write(&dir, "tiny.dat-s", TINY_SDP);
    let out = lpvev(&["sdp", &file, "--backend", "clarabel", "--json"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stdout(&out).is_empty());
    let err = stderr(&out);
    assert!(err.contains("clarabel backend is not compiled"), "{err}");
    assert!(err.contains("--features clarabel"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unknown_backend_is_rejected_by_the_argument_parser() {
    let out = lpvev(&["sdp", "x.dat-s", "--backend", "mosek"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stdout(&out).is_empty());
}

/// Parses stdout as exactly one JSON object carrying every key.
fn one_json_object(text: &str) -> serde_json::Map<String, serde_json::Value> {
    let mut stream = serde_json::Deserializer::from_str(text).into_iter::<serde_json::Value>();
    let first = stream.next().expect("one JSON value").expect("valid JSON");
    assert!(
        stream.next().is_none(),
        "more than one JSON value in {text:?}"
    );
    let serde_json::Value::Object(map) = first else {
        panic!("not a JSON object: {text}");
    };
    for key in JSON_KEYS {
        assert!(map.contains_key(*key), "missing key {key} in {text}");
    }
    map
}

#[test]
fn json_output_is_one_object_with_the_optimum_of_a_tiny_sdp() {
    let dir = scratch("json");
    let file = write(&dir, "tiny.dat-s", TINY_SDP);
    let out = lpvev(&["sdp", &file, "--json"]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let map = one_json_object(&stdout(&out));
    assert_eq!(map["status"], "optimal");
    let objective = map["objective"].as_f64().expect("number");
    let dual = map["dual_objective"].as_f64().expect("number");
    assert!((objective - 1.0).abs() < 1e-6, "objective {objective}");
    assert!((dual - 1.0).abs() < 1e-6, "dual objective {dual}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn json_output_on_sdplib_truss1_matches_the_published_optimum() {
    let out = lpvev(&["sdp", &sdplib("truss1"), "--json"]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let map = one_json_object(&stdout(&out));
    assert_eq!(map["status"], "optimal");
    let objective = map["objective"].as_f64().expect("number");
    // SDPLIB 1.2: truss1 optimum −8.999996.
    assert!(
        (objective + 8.999996).abs() <= 8.999996e-6,
        "objective {objective}"
    );
}

#[test]
fn an_infeasible_file_is_solved_with_exit_code_zero() {
    let out = lpvev(&["sdp", &sdplib("infp1"), "--json"]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let map = one_json_object(&stdout(&out));
    assert_eq!(map["status"], "primal_infeasible");
}

#[test]
fn text_output_names_status_objectives_iterations_and_time() {
    let dir = scratch("text");
    let file = write(&dir, "tiny.dat-s", TINY_SDP);
    let out = lpvev(&["sdp", &file]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let text = stdout(&out);
    for word in [
        "status",
        "optimal",
        "primal objective",
        "dual objective",
        "iterations",
        "solve time",
    ] {
        assert!(text.contains(word), "missing '{word}' in {text}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The checks every `index.html` of a reproduction report must pass:
/// self-contained (no `src=`, only in-page `href="#…"` links, each to an
/// anchor of the page), one verdict badge per experiment matching the
/// `passed` of its JSON file, and every SVG figure of the experiment
/// folders inline with its file name as caption.
fn assert_index_html(report: &Path, experiments: &[(&str, &str)]) {
    let html = std::fs::read_to_string(report.join("index.html")).expect("index.html");
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    assert!(!html.contains("src="), "external resource in index.html");
    for (k, _) in html.match_indices("href=") {
        let rest = &html[k + "href=".len()..];
        assert!(
            rest.starts_with("\"#"),
            "non-anchor link: {}",
            &rest[..rest.len().min(60)]
        );
        let anchor = &rest[2..rest[1..].find('"').map_or(2, |e| e + 1)];
        assert!(
            html.contains(&format!("id=\"{anchor}\"")),
            "dangling link #{anchor}"
        );
    }
    // Every verdict badge says its verdict in words, not only in colour.
    let badges: Vec<&str> = html
        .match_indices("<span class=\"badge ")
        .map(|(k, _)| {
            let rest = &html[k..];
            let open = rest.find('>').expect("badge tag") + 1;
            &rest[open..rest.find("</span>").expect("badge end")]
        })
        .collect();
    assert!(!badges.is_empty());
    for text in &badges {
        assert!(
            ["PASS", "FAIL", "reproduced", "not reproduced"].contains(text),
            "badge without its verdict: {text:?}"
        );
    }
    let mut svg_files = 0;
    for (name, json) in experiments {
        let value: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(report.join(json)).expect("json"))
                .expect("valid JSON");
        let badge = if value["passed"] == true {
            "<span class=\"badge pass\">PASS</span>"
        } else {
            "<span class=\"badge fail\">FAIL</span>"
        };
        assert!(
            html.contains(&format!("<a href=\"#{name}\">{badge}</a>")),
            "{name}: contents row without its {badge}"
        );
        let start = html
            .find(&format!("<section id=\"{name}\">"))
            .unwrap_or_else(|| panic!("no section for {name}"));
        let section = &html[start..];
        let section = &section[..section.find("</section>").expect("section end")];
        assert!(section.contains(badge), "{name}: section without {badge}");
        let folder = report.join(name);
        if folder.is_dir() {
            for entry in std::fs::read_dir(&folder).expect("folder") {
                let file = entry
                    .expect("entry")
                    .file_name()
                    .to_string_lossy()
                    .into_owned();
                if file.ends_with(".svg") {
                    svg_files += 1;
                    assert!(
                        section.contains(&format!("<code>{name}/{file}</code></figcaption>")),
                        "{name}/{file} not shown"
                    );
                }
            }
        }
    }
    assert_eq!(
        html.matches("<svg").count(),
        svg_files,
        "one inline <svg> per figure file"
    );
}

#[test]
fn reproduce_list_names_the_experiments() {
    let out = lpvev(&["reproduce", "list"]);
    assert_eq!(out.status.code(), Some(0));
    assert!(stdout(&out).contains("sdplib"), "{}", stdout(&out));
    for name in ["ch1", "ch2", "ch3", "ch4", "ch5", "ch6", "ch7"] {
        assert!(stdout(&out).contains(name), "{name}: {}", stdout(&out));
    }
}

#[test]
fn reproduce_a_chapter_writes_its_folder_with_summary_and_figures() {
    let dir = scratch("ch7");
    let report = dir.join("report");
    let out = lpvev(&[
        "reproduce",
        "ch7",
        "--quick",
        "-o",
        &report.to_string_lossy(),
    ]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let json = std::fs::read_to_string(report.join("ch7/summary.json")).expect("summary.json");
    let value: serde_json::Value = serde_json::from_str(&json).expect("valid JSON");
    assert_eq!(value["chapter"], "ch7");
    assert_eq!(value["passed"], true);
    let checks = value["checks"].as_array().expect("checks");
    assert!(!checks.is_empty() && checks.iter().all(|c| c["passed"] == true));
    // Every claim of chapter 7 has its words, numbers and a verdict; the
    // claims on lpvev's stack (bounded allocation) are reproduced, those
    // on the book's stack carry whatever verdict its run gives.
    let claims = value["claims"].as_array().expect("claims");
    assert!(!claims.is_empty());
    for c in claims {
        assert!(
            c["id"].as_str().is_some_and(|id| id.starts_with("ch7.")),
            "{c}"
        );
        assert!(c["claim"].as_str().is_some_and(|w| !w.is_empty()), "{c}");
        assert!(c["numbers"].as_str().is_some_and(|n| !n.is_empty()), "{c}");
        assert!(c["reproduced"].is_boolean(), "{c}");
        if c["id"]
            .as_str()
            .is_some_and(|id| id.ends_with("_lpvev_stack"))
        {
            assert_eq!(c["reproduced"], true, "{c}");
        }
    }
    assert!(value["summary"]["design"]["gamma2"].as_f64().is_some());
    let files: Vec<String> = std::fs::read_dir(report.join("ch7"))
        .expect("ch7 folder")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    for ext in [".csv", ".svg", ".png"] {
        assert!(
            files.iter().any(|f| f.ends_with(ext)),
            "no {ext} in {files:?}"
        );
    }
    let png = files.iter().find(|f| f.ends_with(".png")).expect("png");
    let bytes = std::fs::read(report.join("ch7").join(png)).expect("read png");
    assert_eq!(&bytes[1..4], b"PNG");
    let index = std::fs::read_to_string(report.join("index.md")).expect("index.md");
    assert!(index.contains("## ch7"), "{index}");
    assert!(index.contains("(ch7/"), "figure links: {index}");
    assert!(files.iter().filter(|f| f.ends_with(".svg")).count() > 1);
    assert_index_html(&report, &[("ch7", "ch7/summary.json")]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The ids of the claims of `summary.json` that `reproduced` is not true
/// for.
fn claims_not_reproduced(value: &serde_json::Value) -> Vec<String> {
    value["claims"]
        .as_array()
        .expect("claims")
        .iter()
        .filter(|c| c["reproduced"] != true)
        .map(|c| c["id"].as_str().expect("id").to_string())
        .collect()
}

#[test]
fn a_claim_not_reproduced_exits_0_and_1_with_strict() {
    // Chapter 3's validation fit of the book's model on the roll/pitch
    // plant is not reproduced (docs/theory/ch3.md#results); its checks hold.
    let dir = scratch("claims");
    let report = dir.join("report");
    let out = lpvev(&[
        "reproduce",
        "ch3",
        "--quick",
        "-o",
        &report.to_string_lossy(),
    ]);
    let json = std::fs::read_to_string(report.join("ch3/summary.json")).expect("summary.json");
    let value: serde_json::Value = serde_json::from_str(&json).expect("valid JSON");
    let checks = value["checks"].as_array().expect("checks");
    assert!(!checks.is_empty() && checks.iter().all(|c| c["passed"] == true));
    assert_eq!(value["passed"], true);
    let missed = claims_not_reproduced(&value);
    assert!(
        !missed.is_empty(),
        "every claim of ch3 reproduced: pick another chapter"
    );
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    assert!(
        stdout(&out).contains(&format!("not reproduced: {}", missed.join(", "))),
        "{}",
        stdout(&out)
    );
    // The report lists the claims not reproduced first, before the chapters.
    let index = std::fs::read_to_string(report.join("index.md")).expect("index.md");
    let claims_at = index.find("## Claims").expect("claims section");
    let chapter_at = index.find("## ch3").expect("chapter section");
    assert!(claims_at < chapter_at);
    for id in &missed {
        let row = index
            .find(&format!("`{id}` | not reproduced |"))
            .expect("row");
        assert!(claims_at < row && row < chapter_at, "{id}");
    }
    let first_reproduced = index.find("| reproduced |").unwrap_or(chapter_at);
    assert!(index.find(" | not reproduced |").expect("a row") < first_reproduced);
    let html = std::fs::read_to_string(report.join("index.html")).expect("index.html");
    let table = html
        .find("<h2 id=\"claims\">Claims</h2>")
        .expect("claims table");
    let section = html.find("<section id=\"ch3\">").expect("ch3 section");
    assert!(table < html.find("<h2>Contents</h2>").expect("contents") && table < section);
    for id in &missed {
        let row = html
            .find(&format!("<code>{id}</code></td></tr>"))
            .expect("claim row");
        assert!(table < row && row < section, "{id}");
    }
    let top: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(report.join("reproduce.json")).expect("reproduce.json"),
    )
    .expect("valid JSON");
    assert_eq!(top["passed"], true);
    assert_eq!(top["claims_not_reproduced"], serde_json::json!(missed));
    assert_index_html(&report, &[("ch3", "ch3/summary.json")]);
    // The figures an engineer would show: the singular values under the
    // certified bound with its tightness, the estimates with their error
    // panel.
    let svg = |name: &str| std::fs::read_to_string(report.join("ch3").join(name)).expect(name);
    let sigma = svg("fig_singular_values.svg");
    assert!(sigma.contains("certified γ* = "), "no γ line");
    assert!(sigma.contains("γ / true peak = "), "no tightness");
    let estimation: Vec<String> = std::fs::read_dir(report.join("ch3"))
        .expect("ch3 folder")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .filter(|f| f.starts_with("fig_estimation_") && f.ends_with(".svg"))
        .collect();
    assert!(!estimation.is_empty());
    for f in &estimation {
        assert!(
            svg(f).contains("estimation error: estimate − truth"),
            "{f}: no error panel"
        );
    }

    // With --strict the same run exits 1, and writes the same report.
    let out = lpvev(&[
        "--quiet",
        "reproduce",
        "ch3",
        "--quick",
        "--strict",
        "-o",
        &report.to_string_lossy(),
    ]);
    assert_eq!(out.status.code(), Some(1), "stderr: {}", stderr(&out));
    let json = std::fs::read_to_string(report.join("ch3/summary.json")).expect("summary.json");
    let value: serde_json::Value = serde_json::from_str(&json).expect("valid JSON");
    assert_eq!(claims_not_reproduced(&value), missed);
    let top: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(report.join("reproduce.json")).expect("reproduce.json"),
    )
    .expect("valid JSON");
    assert_eq!(top["strict"], true);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn strict_with_every_claim_reproduced_exits_0() {
    // Chapter 1 has no claims, only checks: --strict changes nothing.
    let dir = scratch("strict_ch1");
    let report = dir.join("report");
    let out = lpvev(&[
        "--quiet",
        "reproduce",
        "ch1",
        "--strict",
        "-o",
        &report.to_string_lossy(),
    ]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let top: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(report.join("reproduce.json")).expect("reproduce.json"),
    )
    .expect("valid JSON");
    assert_eq!(top["claims_not_reproduced"], serde_json::json!([]));
    assert_eq!(top["passed"], true);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn reproduce_unknown_experiment_is_an_error_and_writes_nothing() {
    let dir = scratch("unknown");
    let report = dir.join("report");
    let out = lpvev(&["reproduce", "nosuch", "--out", &report.to_string_lossy()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("unknown experiment 'nosuch'"),
        "{}",
        stderr(&out)
    );
    assert!(!report.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn reproduce_sdplib_writes_a_complete_report() {
    let dir = scratch("reproduce");
    let report = dir.join("report");
    let out = lpvev(&["reproduce", "sdplib", "--out", &report.to_string_lossy()]);
    let code = out.status.code();
    assert!(
        matches!(code, Some(0) | Some(1)),
        "stderr: {}",
        stderr(&out)
    );

    let json = std::fs::read_to_string(report.join("sdplib.json")).expect("sdplib.json");
    let value: serde_json::Value = serde_json::from_str(&json).expect("valid JSON");
    let problems = value["problems"].as_array().expect("problems array");
    assert_eq!(problems.len(), 22);
    let all_passed = problems.iter().all(|p| p["passed"] == true);
    assert_eq!(value["passed"], all_passed);
    assert_eq!(code == Some(0), all_passed, "exit code follows the verdict");

    let index = std::fs::read_to_string(report.join("index.md")).expect("index.md");
    for name in [
        "truss1", "hinf3", "control1", "arch0", "qap5", "infp1", "infd2",
    ] {
        assert!(
            index.contains(&format!("| {name} |")),
            "{name} missing from index.md"
        );
    }
    assert!(stdout(&out).contains("sdplib:"), "{}", stdout(&out));
    assert_index_html(&report, &[("sdplib", "sdplib.json")]);
    // One checks-table row per problem, with its verdict from sdplib.json.
    let html = std::fs::read_to_string(report.join("index.html")).expect("index.html");
    for p in problems {
        let name = p["name"].as_str().expect("name");
        let row = if p["passed"] == true {
            format!("<tr><td><code>{name}</code></td><td><span class=\"badge pass\">PASS</span>")
        } else {
            format!("<tr class=\"failed\"><td><code>{name}</code></td><td><span class=\"badge fail\">FAIL</span>")
        };
        assert!(html.contains(&row), "{name}: no row {row}");
    }
    // Only the report folder is left beside it.
    assert_eq!(std::fs::read_dir(&dir).expect("list").count(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn reproduce_ch1_certifies_every_design_and_remark_1_6() {
    let dir = scratch("ch1");
    let report = dir.join("report");
    let out = lpvev(&["reproduce", "ch1", "--out", &report.to_string_lossy()]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let json = std::fs::read_to_string(report.join("ch1.json")).expect("ch1.json");
    let value: serde_json::Value = serde_json::from_str(&json).expect("valid JSON");
    assert_eq!(value["passed"], true);
    let designs = value["designs"].as_array().expect("designs");
    assert_eq!(designs.len(), 3);
    for d in designs {
        // The certified bound dominates every frozen loop on the grid.
        let gamma = d["gamma"].as_f64().expect("gamma");
        let worst = d["grid_worst_hinf"].as_f64().expect("worst frozen H∞");
        assert!(worst <= gamma * (1.0 + 1e-6), "{d}");
        assert!(d["lmi_margin"].as_f64().expect("margin") > 0.0);
        assert_eq!(
            d["gains"].as_array().expect("gains").len(),
            3,
            "one gain per vertex"
        );
    }
    let quadratic = designs[1]["gamma"].as_f64().expect("quadratic γ*");
    let poly = designs[2]["gamma"].as_f64().expect("poly-quadratic γ*");
    assert!(poly <= quadratic * (1.0 + 1e-6), "Remark 1.6");
    assert_index_html(&report, &[("ch1", "ch1.json")]);
    let html = std::fs::read_to_string(report.join("index.html")).expect("index.html");
    assert!(
        html.contains("Remark 1.6"),
        "the checks table names Remark 1.6"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn quiet_reproduce_prints_nothing_and_still_writes_the_report() {
    let dir = scratch("quiet");
    let report = dir.join("report");
    let out = lpvev(&[
        "--quiet",
        "reproduce",
        "ch1",
        "--out",
        &report.to_string_lossy(),
    ]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    assert_eq!(stdout(&out), "");
    assert_eq!(stderr(&out), "");
    assert!(report.join("ch1.json").is_file() && report.join("index.md").is_file());
    // Without --quiet the run is logged (stderr is not a terminal here, so
    // as lines, not a bar) and the summary printed.
    let out = lpvev(&["reproduce", "ch1", "--out", &report.to_string_lossy()]);
    assert!(stderr(&out).contains("running ch1"), "{}", stderr(&out));
    assert!(stdout(&out).contains("report written to"));
    // `report` on a reproduce folder points to its index.html.
    let out = lpvev(&["report", &report.to_string_lossy()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("index.html"), "{}", stderr(&out));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `design --dump-sdp`: one SDPA file per solve the `--json` tally counts;
/// each file, read back and solved again by `lpvev sdp`, ends as the design's
/// solve did (status, cᵀx to the solvers' tolerance); and a folder holding a user's file is refused
/// before anything is written.
#[test]
fn design_dump_sdp_writes_the_problems_the_design_solved() {
    let dir = scratch("dump_sdp");
    let dump = dir.join("sdps");
    let design = dir.join("design.json");
    let spec = common::example("ch1_observer.toml");
    let out = lpvev(&[
        "design",
        &spec,
        "-o",
        &common::s(&design),
        "--json",
        "--dump-sdp",
        &common::s(&dump),
    ]);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    let summary: serde_json::Value = serde_json::from_str(stdout(&out).trim()).expect("one object");
    let solves = summary["sdp"]["solves"].as_u64().expect("solves");
    assert!(solves > 0);
    assert!(summary["sdp"]["solver_seconds"].as_f64().expect("seconds") > 0.0);
    let index = common::json(&dump.join("solves.json"));
    let index = index.as_array().expect("a list");
    assert_eq!(index.len() as u64, solves);
    for item in index {
        let file = dump.join(item["file"].as_str().expect("file"));
        let again = lpvev(&["sdp", &common::s(&file), "--json"]);
        assert_eq!(again.status.code(), Some(0), "{}", stderr(&again));
        let again = one_json_object(&stdout(&again));
        assert_eq!(again["status"], item["status"], "{}", file.display());
        let (a, b) = (
            again["objective"].as_f64().expect("objective"),
            item["primal_objective"].as_f64().expect("objective"),
        );
        // Both are optima of the same problem to the solver's relative gap
        // (1e-8 by default; a design may ask for another): 1e-6 apart at most.
        assert!(
            (a - b).abs() <= 1e-6 * (1.0 + b.abs()),
            "{}: {a} vs {b}",
            file.display()
        );
    }

    let user = dir.join("mine");
    std::fs::create_dir_all(&user).unwrap();
    std::fs::write(user.join("notes.txt"), "keep me").unwrap();
    let design2 = dir.join("design2.json");
    let out = lpvev(&[
        "design",
        &spec,
        "-o",
        &common::s(&design2),
        "--dump-sdp",
        &common::s(&user),
    ]);
    assert_eq!(out.status.code(), Some(2), "stderr: {}", stderr(&out));
    assert!(stderr(&out).contains("notes.txt"), "{}", stderr(&out));
    assert_eq!(
        std::fs::read_to_string(user.join("notes.txt")).unwrap(),
        "keep me"
    );
    assert!(!design2.exists(), "nothing written");
    let _ = std::fs::remove_dir_all(&dir);
}
