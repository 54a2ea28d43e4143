//! `lpvev reproduce`: re-run the experiments of the project and write their
//! reports.
//!
//! Each experiment is an [`Experiment`] in [`EXPERIMENTS`]; it computes its
//! results and returns an [`Outcome`] with its files, a section of the
//! report index, its checks (the software's guarantees: certificates,
//! independent re-verifications, runs that complete) and its claims (the
//! book's comparative claims and the project's acceptance targets, each
//! reproduced or not).  All files, `index.md`, `reproduce.json` and the
//! self-contained page `index.html` ([`html`]) are written into a temporary
//! folder renamed to `--out` at the end, so a failed run leaves no partial
//! report; the claims not reproduced head `index.md` and `index.html`.
//!
//! Exit code ([`exit_code`]): 0 when every check holds, whatever the
//! claims; 1 when a check fails, or with `--strict` when a claim is not
//! reproduced.

mod ch1;
mod chapters;
mod html;
mod markdown;
mod sdplib;
mod sdplib_files;

use std::path::Path;
use std::process::ExitCode;

use lpvev_apps::{Check, Claim, RunOptions};

use crate::error::CliError;
use crate::output_dir::Guard;

/// One reproducible experiment.
pub struct Experiment {
    /// Name used on the command line (`lpvev reproduce NAME`).
    pub name: &'static str,
    /// One-line description for `lpvev reproduce list` and the report.
    pub title: &'static str,
    /// Runs the experiment on its built-in defaults.
    pub run: fn(&RunOptions) -> Result<Outcome, CliError>,
}

/// What an experiment produced.
pub struct Outcome {
    /// Whether every check holds (claims not reproduced do not count).
    pub passed: bool,
    /// Text printed to stdout when the run ends.
    pub summary: String,
    /// Markdown section of `index.md` (without its heading).
    pub markdown: String,
    /// The checks of the software's guarantees (the checks table of
    /// `index.html`).
    pub checks: Vec<Check>,
    /// The claims with their verdicts (the claims table of `index.html`).
    pub claims: Vec<Claim>,
    /// Markdown of the experiment's section of `index.html`: `markdown`
    /// without the checks table, which the page renders from `checks`.
    pub details: String,
    /// Files of the report folder: (file name, contents).
    pub files: Vec<(String, Vec<u8>)>,
}

/// Every experiment, in the order `reproduce all` runs them.
pub const EXPERIMENTS: &[Experiment] = &[
    sdplib::EXPERIMENT,
    ch1::EXPERIMENT,
    Experiment {
        name: "ch2",
        title: "Chapter 2: sliding-mode H∞ sideslip observer with uncertain scheduling (Tables 2.1, 2.2)",
        run: |o| chapters::run_chapter("ch2", lpvev_apps::ch2::run, o),
    },
    Experiment {
        name: "ch3",
        title: "Chapter 3: model identification and the finite-frequency H∞ sideslip observer",
        run: |o| chapters::run_chapter("ch3", lpvev_apps::ch3::run, o),
    },
    Experiment {
        name: "ch4",
        title: "Chapter 4: steering-actuator fault detection with the mixed finite-frequency H−/H∞ detector",
        run: |o| chapters::run_chapter("ch4", lpvev_apps::ch4::run, o),
    },
    Experiment {
        name: "ch5",
        title: "Chapter 5: robust H∞ dynamic output-feedback yaw control by differential steering",
        run: |o| chapters::run_chapter("ch5", lpvev_apps::ch5::run, o),
    },
    Experiment {
        name: "ch6",
        title: "Chapter 6: robust H∞ path following with network delay and packet dropout",
        run: |o| chapters::run_chapter("ch6", lpvev_apps::ch6::run, o),
    },
    Experiment {
        name: "ch7",
        title: "Chapter 7: LPV lateral control of a four-wheel-independently-actuated EV with input constraint and allocation",
        run: |o| chapters::run_chapter("ch7", lpvev_apps::ch7::run, o),
    },
    Experiment {
        name: "sideslip",
        title: "Sideslip observers on cars the design never saw (yaw rate alone, with the lateral acceleration, with a roll-rate gyro)",
        run: |o| chapters::run_chapter("sideslip", lpvev_apps::sideslip_benchmark::report::run, o),
    },
];

/// `--quiet` of the running `reproduce` (read by [`log`]).
static QUIET: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// A progress line on stderr, unless `--quiet`.
pub(crate) fn log(line: &str) {
    if !QUIET.load(std::sync::atomic::Ordering::Relaxed) {
        eprintln!("{line}");
    }
}

/// Runs `what` (`all`, `list` or an experiment name), writing into `out`,
/// with a progress bar over the experiments on a terminal (`quiet`: no
/// bar, no log lines and no summaries, errors only).
/// Exit code by [`exit_code`] (`strict`: a claim not reproduced fails).
pub fn run(
    what: &str,
    out: &Path,
    options: &RunOptions,
    quiet: bool,
    strict: bool,
) -> Result<ExitCode, CliError> {
    let selected: Vec<&Experiment> = match what {
        "list" => {
            for e in EXPERIMENTS {
                println!("{:<12} {}", e.name, e.title);
            }
            return Ok(ExitCode::SUCCESS);
        }
        "all" => EXPERIMENTS.iter().collect(),
        name => match EXPERIMENTS.iter().find(|e| e.name == name) {
            Some(e) => vec![e],
            None => {
                return Err(CliError::UnknownExperiment {
                    name: name.to_string(),
                    known: EXPERIMENTS
                        .iter()
                        .map(|e| e.name)
                        .collect::<Vec<_>>()
                        .join(", "),
                })
            }
        },
    };

    let guard = Guard::new(out, &[])?;
    guard.check_folder()?;
    let mut files = Vec::new();
    let mut chapters = String::new();
    let mut summaries = Vec::new();
    let mut sections = Vec::new();
    QUIET.store(quiet, std::sync::atomic::Ordering::Relaxed);
    let progress = crate::progress::bar(quiet, selected.len() as u64, "reproduce");
    progress.enable_steady_tick(std::time::Duration::from_millis(250));
    for experiment in selected {
        if progress.is_hidden() {
            log(&format!(
                "running {} — {}",
                experiment.name, experiment.title
            ));
        } else {
            progress.set_message(format!("reproduce {}", experiment.name));
        }
        let outcome = (experiment.run)(options)?;
        progress.inc(1);
        chapters.push_str(&format!(
            "## {} — {} ({})\n\n{}\n",
            experiment.name,
            experiment.title,
            verdict(outcome.passed),
            outcome.markdown
        ));
        summaries.push(outcome.summary);
        let mut figures: Vec<(String, String)> = outcome
            .files
            .iter()
            .filter(|(name, _)| name.ends_with(".svg"))
            .map(|(name, bytes)| (name.clone(), String::from_utf8_lossy(bytes).into_owned()))
            .collect();
        figures.sort_by(|a, b| a.0.cmp(&b.0));
        sections.push(html::Section {
            name: experiment.name.to_string(),
            title: experiment.title.to_string(),
            passed: outcome.passed,
            checks: outcome.checks,
            claims: outcome.claims,
            markdown: outcome.details,
            figures,
        });
        files.extend(outcome.files);
    }
    let all_passed = sections.iter().all(|s| s.passed);
    let claims: Vec<Claim> = sections.iter().flat_map(|s| s.claims.clone()).collect();
    let index = format!(
        "# lpvev reproduction report\n\n{}\n{chapters}",
        claims_overview(all_passed, &sections, &claims)
    );
    files.push(("index.md".to_string(), index.into_bytes()));
    files.push((
        "reproduce.json".to_string(),
        serde_json::to_vec_pretty(&top_summary(&sections, strict))?,
    ));
    let notes = if options.quick {
        "quick run (--quick: fewer seeds, shorter sweeps; the same checks and claims)"
    } else {
        "full run"
    };
    files.push((
        "index.html".to_string(),
        html::page(env!("CARGO_PKG_VERSION"), notes, &sections).into_bytes(),
    ));
    guard.write_folder("reproduce", &files)?;
    progress.finish_and_clear();

    if !quiet {
        for summary in summaries {
            println!("{summary}");
        }
        let missed: Vec<&Claim> = claims.iter().filter(|c| !c.reproduced).collect();
        if !missed.is_empty() {
            println!(
                "{} of {} claims not reproduced (listed at the top of the report){}",
                missed.len(),
                claims.len(),
                if strict { "; --strict: exit 1" } else { "" }
            );
        }
        println!("report written to {}", out.display());
    }
    Ok(ExitCode::from(exit_code(all_passed, &claims, strict)))
}

/// The exit code of a run: 1 when a check failed (`all_passed` false), or
/// with `strict` when a claim is not reproduced; 0 otherwise.
pub fn exit_code(all_passed: bool, claims: &[Claim], strict: bool) -> u8 {
    let claims_hold = claims.iter().all(|c| c.reproduced);
    if !all_passed || (strict && !claims_hold) {
        1
    } else {
        0
    }
}

/// The head of `index.md`: the verdict of the checks and the table of every
/// claim, the ones not reproduced first.
fn claims_overview(all_passed: bool, sections: &[html::Section], claims: &[Claim]) -> String {
    let checks: usize = sections.iter().map(|s| s.checks.len()).sum();
    let failed: Vec<String> = sections
        .iter()
        .flat_map(|s| {
            s.checks
                .iter()
                .filter(|c| !c.passed)
                .map(move |c| format!("{}: {}", s.name, c.name))
        })
        .collect();
    let missed = claims.iter().filter(|c| !c.reproduced).count();
    let mut md = format!(
        "Checks of the software (certificates, independent re-verifications, runs that complete): {}, {} of {checks} hold{}.\n\n",
        verdict(all_passed),
        checks - failed.len(),
        if failed.is_empty() {
            String::new()
        } else {
            format!("; failed: {}", failed.join(", "))
        }
    );
    if claims.is_empty() {
        return md;
    }
    md.push_str(&format!(
        "## Claims\n\n{} of {} claims of the book and acceptance targets of the project reproduced; {missed} not reproduced, listed first.\n\n{}",
        claims.len() - missed,
        claims.len(),
        lpvev_apps::claims_markdown(claims)
    ));
    md
}

/// `reproduce.json` of the report folder: the verdict of the checks, the
/// claims not reproduced, and per experiment its checks and claims.
fn top_summary(sections: &[html::Section], strict: bool) -> serde_json::Value {
    let claims: Vec<&Claim> = sections.iter().flat_map(|s| &s.claims).collect();
    serde_json::json!({
        "passed": sections.iter().all(|s| s.passed),
        "strict": strict,
        "claims_reproduced": claims.iter().filter(|c| c.reproduced).count(),
        "claims_not_reproduced": claims
            .iter()
            .filter(|c| !c.reproduced)
            .map(|c| c.id.as_str())
            .collect::<Vec<_>>(),
        "experiments": sections
            .iter()
            .map(|s| serde_json::json!({
                "name": s.name,
                "title": s.title,
                "passed": s.passed,
                "checks": s.checks,
                "claims": s.claims,
            }))
            .collect::<Vec<_>>(),
    })
}

/// The line printed for an experiment: its verdict, the failed checks and
/// the claims not reproduced.
pub(crate) fn summary_line(name: &str, checks: &[Check], claims: &[Claim]) -> String {
    let failed: Vec<&str> = checks
        .iter()
        .filter(|c| !c.passed)
        .map(|c| c.name.as_str())
        .collect();
    let mut line = if failed.is_empty() {
        format!("{name}: pass — all {} checks hold", checks.len())
    } else {
        format!("{name}: FAIL — failed: {}", failed.join(", "))
    };
    let missed: Vec<&str> = claims
        .iter()
        .filter(|c| !c.reproduced)
        .map(|c| c.id.as_str())
        .collect();
    if !claims.is_empty() {
        line.push_str(&format!(
            "; {} of {} claims reproduced",
            claims.len() - missed.len(),
            claims.len()
        ));
    }
    if !missed.is_empty() {
        line.push_str(&format!(", not reproduced: {}", missed.join(", ")));
    }
    line
}

/// "pass" or "FAIL".
pub fn verdict(passed: bool) -> &'static str {
    if passed {
        "pass"
    } else {
        "FAIL"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn claim(id: &str, reproduced: bool) -> Claim {
        Claim {
            id: id.into(),
            claim: format!("claim {id}"),
            numbers: "1 vs 2".into(),
            reproduced,
        }
    }

    #[test]
    fn the_exit_code_follows_the_checks_and_with_strict_the_claims() {
        let held = [claim("a", true), claim("b", true)];
        let missed = [claim("a", true), claim("b", false)];
        // Every check holds: 0 whatever the claims, unless --strict.
        assert_eq!(exit_code(true, &held, false), 0);
        assert_eq!(exit_code(true, &missed, false), 0);
        assert_eq!(exit_code(true, &held, true), 0);
        assert_eq!(exit_code(true, &missed, true), 1);
        assert_eq!(exit_code(true, &[], true), 0);
        // A failed check: 1 whatever the claims.
        for strict in [false, true] {
            assert_eq!(exit_code(false, &held, strict), 1);
            assert_eq!(exit_code(false, &missed, strict), 1);
        }
    }

    #[test]
    fn the_index_lists_the_claims_not_reproduced_first() {
        let sections = [html::Section {
            name: "chX".into(),
            title: "t".into(),
            passed: false,
            checks: vec![Check {
                name: "certificate".into(),
                passed: false,
                detail: "margin −1".into(),
            }],
            claims: vec![claim("chX.a", true), claim("chX.b", false)],
            markdown: String::new(),
            figures: Vec::new(),
        }];
        let md = claims_overview(false, &sections, &sections[0].claims);
        assert!(
            md.contains("FAIL, 0 of 1 hold; failed: chX: certificate"),
            "{md}"
        );
        assert!(md.contains("1 of 2 claims"), "{md}");
        let (b, a) = (md.find("`chX.b`").unwrap(), md.find("`chX.a`").unwrap());
        assert!(b < a, "{md}");
        assert!(md.contains("| not reproduced | 1 vs 2 |"));
        let json = top_summary(&sections, true);
        assert_eq!(json["passed"], false);
        assert_eq!(json["claims_not_reproduced"], serde_json::json!(["chX.b"]));
        assert_eq!(json["experiments"][0]["claims"][1]["reproduced"], false);
        let line = summary_line("chX", &sections[0].checks, &sections[0].claims);
        assert_eq!(
            line,
            "chX: FAIL — failed: certificate; 1 of 2 claims reproduced, not reproduced: chX.b"
        );
    }
}
