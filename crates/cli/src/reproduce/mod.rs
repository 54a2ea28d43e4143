//! `lpvev reproduce`: re-run the experiments of the project and write their
//! reports.
//!
//! Each experiment is an [`Experiment`] in [`EXPERIMENTS`]; it computes its
//! results, judges them against published numbers, and returns an
//! [`Outcome`] with its files and a section of the report index.  All
//! files, `index.md` and the self-contained page `index.html` ([`html`])
//! are written into a temporary folder renamed to `--out` at the end, so a
//! failed run leaves no partial report.

mod ch1;
mod chapters;
mod html;
mod markdown;
mod sdplib;
mod sdplib_files;

use std::path::Path;
use std::process::ExitCode;

use lpvev_apps::RunOptions;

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
    /// Whether every acceptance check passed.
    pub passed: bool,
    /// Text printed to stdout when the run ends.
    pub summary: String,
    /// Markdown section of `index.md` (without its heading).
    pub markdown: String,
    /// The acceptance checks (the checks table of `index.html`).
    pub checks: Vec<lpvev_apps::Check>,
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
        title: "Sideslip observers on cars the design never saw (yaw rate alone and with the lateral acceleration)",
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
/// Exit code 0 when every experiment passed, 1 otherwise.
pub fn run(
    what: &str,
    out: &Path,
    options: &RunOptions,
    quiet: bool,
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
    let mut index = String::from("# lpvev reproduction report\n\n");
    let mut summaries = Vec::new();
    let mut sections = Vec::new();
    let mut all_passed = true;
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
        all_passed &= outcome.passed;
        index.push_str(&format!(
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
            markdown: outcome.details,
            figures,
        });
        files.extend(outcome.files);
    }
    files.push(("index.md".to_string(), index.into_bytes()));
    let notes = if options.quick {
        "quick run (--quick: fewer seeds, shorter sweeps; the same checks)"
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
        println!("report written to {}", out.display());
    }
    Ok(if all_passed {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// "pass" or "FAIL".
pub fn verdict(passed: bool) -> &'static str {
    if passed {
        "pass"
    } else {
        "FAIL"
    }
}
