//! Chapters 2–7: the applications of `lpvev-apps`, each written into its
//! own sub-folder `chN/` of the report (CSV traces, SVG/PNG figures,
//! `summary.md`, `summary.json`).

use lpvev_apps::{ChapterOutput, RunOptions};

use super::Outcome;
use crate::error::CliError;

/// Runs one chapter application and turns its output into report files.
pub fn run_chapter(
    name: &'static str,
    run: fn(&RunOptions) -> Result<ChapterOutput, lpvev_apps::AppError>,
    options: &RunOptions,
) -> Result<Outcome, CliError> {
    let output = run(options).map_err(|e| CliError::Experiment {
        name,
        message: e.to_string(),
    })?;
    Ok(outcome(output))
}

/// `markdown` without its first line when that is a heading: the report
/// titles each chapter itself (`# chN — title` in `summary.md`, a section
/// heading in `index.md` and `index.html`).
fn without_title(markdown: &str) -> &str {
    let text = markdown.trim_start();
    match text.split_once('\n') {
        Some((first, rest)) if first.starts_with('#') => rest.trim_start(),
        None if text.starts_with('#') => "",
        _ => text,
    }
}

fn outcome(output: ChapterOutput) -> Outcome {
    let passed = output.passed();
    let chapter = output.chapter.clone();
    let summary = super::summary_line(&chapter, &output.checks, &output.claims);
    let claims = output.claims_markdown();
    let checks = output.checks_markdown();
    let files_line = format!(
        "Files: [`{chapter}/`]({chapter}/), numbers in [`{chapter}/summary.json`]({chapter}/summary.json).\n"
    );
    let claims_section = if output.claims.is_empty() {
        String::new()
    } else {
        format!("### Claims\n\n{claims}\n")
    };
    let markdown = format!(
        "{claims_section}{}\n\n### Checks\n\n{checks}\n{files_line}",
        without_title(&output.markdown).trim_end()
    );
    let details = format!(
        "{}\n\n{files_line}",
        without_title(&output.markdown).trim_end()
    );
    let json = serde_json::json!({
        "chapter": chapter,
        "title": output.title,
        "passed": passed,
        "claims": &output.claims,
        "checks": &output.checks,
        "summary": output.summary,
    });
    let mut files: Vec<(String, Vec<u8>)> = output
        .files
        .into_iter()
        .map(|a| (format!("{chapter}/{}", a.name), a.bytes))
        .collect();
    files.push((
        format!("{chapter}/summary.json"),
        serde_json::to_vec_pretty(&json).unwrap_or_default(),
    ));
    files.push((
        format!("{chapter}/summary.md"),
        format!("# {} — {}\n\n{markdown}", chapter, output.title).into_bytes(),
    ));
    Outcome {
        passed,
        summary,
        markdown,
        checks: output.checks,
        claims: output.claims,
        details,
        files,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chapter_title_is_dropped_once() {
        assert_eq!(
            without_title("# Chapter 2 — x\n\n## Designs\n"),
            "## Designs\n"
        );
        assert_eq!(without_title("\n## Chapter 3\ntext"), "text");
        assert_eq!(without_title("text first\n# later"), "text first\n# later");
        assert_eq!(without_title("# only"), "");
        assert_eq!(without_title(""), "");
    }

    #[test]
    fn files_go_into_the_chapter_folder_with_a_summary() {
        let mut out = ChapterOutput::new("chX", "a test chapter");
        out.add_text("trace.csv", "t_s\n0\n");
        out.check("claim", true, "1 < 2");
        out.summary = serde_json::json!({ "gamma": 0.5 });
        let o = outcome(out.clone());
        assert!(o.passed);
        let names: Vec<&str> = o.files.iter().map(|f| f.0.as_str()).collect();
        assert_eq!(
            names,
            ["chX/trace.csv", "chX/summary.json", "chX/summary.md"]
        );
        let json: serde_json::Value = serde_json::from_slice(&o.files[1].1).expect("json");
        assert_eq!(json["summary"]["gamma"], 0.5);
        assert_eq!(json["checks"][0]["name"], "claim");
        assert_eq!(json["claims"], serde_json::json!([]));

        // A claim not reproduced is reported, in summary.json and at the top
        // of summary.md, and does not fail the chapter.
        out.claim("a_beats_b", "A beats B", "A 2 vs B 1", false);
        let o = outcome(out.clone());
        assert!(o.passed);
        let json: serde_json::Value = serde_json::from_slice(&o.files[1].1).expect("json");
        assert_eq!(json["passed"], true);
        assert_eq!(json["claims"][0]["id"], "chX.a_beats_b");
        assert_eq!(json["claims"][0]["claim"], "A beats B");
        assert_eq!(json["claims"][0]["numbers"], "A 2 vs B 1");
        assert_eq!(json["claims"][0]["reproduced"], false);
        let md = String::from_utf8(o.files[2].1.clone()).expect("utf-8");
        let (claims, checks) = (
            md.find("### Claims").unwrap(),
            md.find("### Checks").unwrap(),
        );
        assert!(claims < checks, "{md}");
        assert!(md.contains("| A beats B | `chX.a_beats_b` | not reproduced | A 2 vs B 1 |"));
        assert!(
            o.summary.contains("not reproduced: chX.a_beats_b"),
            "{}",
            o.summary
        );

        out.check("second", false, "3 > 2");
        let o = outcome(out);
        assert!(!o.passed);
        assert!(o.summary.contains("failed: second"), "{}", o.summary);
    }
}
