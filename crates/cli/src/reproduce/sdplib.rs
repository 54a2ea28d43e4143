//! The SDPLIB validation suite: every embedded SDPLIB file solved by the
//! built-in solver and held to its published optimum (Borchers, "SDPLIB 1.2,
//! a library of semidefinite programming test problems", Optim. Methods
//! Softw. 11(1), 1999) or to its known infeasibility.

use std::panic::{catch_unwind, AssertUnwindSafe};

use lpvev_sdp::reference::{judge, parse_optima, relative_error, Expectation, Published, Rule};
use lpvev_sdp::sdpa::read_sdpa;
use lpvev_sdp::{Problem, Settings, Solution};

use super::sdplib_files::{FILES, OPTIMA_CSV};
use super::{verdict, Experiment, Outcome};
use crate::error::CliError;
use lpvev_apps::{Check, RunOptions};

pub const EXPERIMENT: Experiment = Experiment {
    name: "sdplib",
    title: "SDPLIB 1.2 optima reproduced by the built-in SDP solver",
    run,
};

/// The result for one problem, as written to `sdplib.json`.
#[derive(Debug, serde::Serialize)]
struct Row {
    name: String,
    m: usize,
    blocks: Vec<i64>,
    expected: &'static str,
    status: String,
    objective: f64,
    dual_objective: f64,
    published: Option<f64>,
    significant_digits: Option<u32>,
    rule: Option<&'static str>,
    relative_error: Option<f64>,
    iterations: usize,
    solve_seconds: f64,
    primal_residual: f64,
    dual_residual: f64,
    relative_gap: f64,
    /// Optimal only at the solver's reduced tolerances.
    reduced_accuracy: bool,
    passed: bool,
}

/// Solves with the built-in solver; a solver panic is recorded as a failure
/// of that problem rather than ending the suite.
fn solve(problem: &Problem) -> Result<Solution, String> {
    catch_unwind(AssertUnwindSafe(|| {
        lpvev_sdp::solve(problem, &Settings::default())
    }))
    .map_err(|payload| {
        payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "solver panicked".to_string())
    })
}

fn evaluate(published: &Published, text: &str) -> Result<Row, CliError> {
    let problem = read_sdpa(text).map_err(|source| CliError::EmbeddedSdpa {
        name: published.name.clone(),
        source,
    })?;
    let (optimum, digits, rule) = match published.expect {
        Expectation::Optimal {
            optimum,
            digits,
            rule,
        } => (Some(optimum), Some(digits), Some(rule)),
        _ => (None, None, None),
    };
    let mut row = Row {
        name: published.name.clone(),
        m: problem.num_vars(),
        blocks: problem.blocks().iter().map(|b| b.sdpa_size()).collect(),
        expected: published.expect.as_str(),
        status: String::new(),
        objective: f64::NAN,
        dual_objective: f64::NAN,
        published: optimum,
        significant_digits: digits,
        rule: rule.map(rule_name),
        relative_error: None,
        iterations: 0,
        solve_seconds: 0.0,
        primal_residual: f64::NAN,
        dual_residual: f64::NAN,
        relative_gap: f64::NAN,
        reduced_accuracy: false,
        passed: false,
    };
    match solve(&problem) {
        Ok(s) => {
            row.status = s.status.as_str().to_string();
            row.objective = s.primal_objective;
            row.dual_objective = s.dual_objective;
            row.relative_error = optimum.map(|p| relative_error(s.primal_objective, p));
            row.iterations = s.info.iterations;
            row.solve_seconds = s.info.solve_seconds;
            row.primal_residual = s.info.primal_residual;
            row.dual_residual = s.info.dual_residual;
            row.relative_gap = s.info.relative_gap;
            row.reduced_accuracy = s.info.reduced_accuracy;
            row.passed = judge(&problem, &s, &published.expect);
        }
        Err(message) => row.status = format!("panic: {message}"),
    }
    Ok(row)
}

fn rule_name(rule: Rule) -> &'static str {
    match rule {
        Rule::Published => "published",
        Rule::Digits => "digits",
        Rule::FeasibleBelow => "feasible_below",
    }
}

fn markdown_table(rows: &[Row]) -> String {
    let mut md = String::from(
        "| problem | m | blocks | expected | status | objective | published | rule | rel. error | iterations | seconds | pass/fail |\n\
         |---|---:|---|---|---|---:|---:|---|---:|---:|---:|---|\n",
    );
    for r in rows {
        let blocks: Vec<String> = r.blocks.iter().map(i64::to_string).collect();
        let published = match (r.published, r.significant_digits) {
            (Some(p), Some(d)) => format!("{p:.*e}", d.saturating_sub(1) as usize),
            _ => "—".to_string(),
        };
        let rel = r
            .relative_error
            .map_or_else(|| "—".to_string(), |e| format!("{e:.1e}"));
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {:.9e} | {} | {} | {} | {} | {:.3} | {} |\n",
            r.name,
            r.m,
            blocks.join(" "),
            r.expected,
            if r.reduced_accuracy {
                format!("{} (reduced accuracy)", r.status)
            } else {
                r.status.clone()
            },
            r.objective,
            published,
            r.rule.unwrap_or("—"),
            rel,
            r.iterations,
            r.solve_seconds,
            verdict(r.passed),
        ));
    }
    md
}

fn run(_options: &RunOptions) -> Result<Outcome, CliError> {
    let optima = parse_optima(OPTIMA_CSV).map_err(|e| CliError::Optima {
        line: e.line,
        message: e.message,
    })?;
    let mut rows = Vec::new();
    for published in &optima {
        let Some(&(_, text)) = FILES.iter().find(|(name, _)| *name == published.name) else {
            return Err(CliError::Optima {
                line: 0,
                message: format!("no embedded file for '{}'", published.name),
            });
        };
        super::log(&format!("  solving {}", published.name));
        rows.push(evaluate(published, text)?);
    }
    let failed: Vec<&str> = rows
        .iter()
        .filter(|r| !r.passed)
        .map(|r| r.name.as_str())
        .collect();
    let passed = failed.is_empty();
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "experiment": EXPERIMENT.name,
        "passed": passed,
        "problems": rows,
    }))?;
    let mut summary = format!(
        "sdplib: {} of {} problems pass",
        rows.len() - failed.len(),
        rows.len()
    );
    if !passed {
        summary.push_str(&format!("; failing: {}", failed.join(", ")));
    }
    let markdown = format!(
        "Acceptance (rule column): `published` — status as published, objective within \
         relative error 1e-6 when SDPLIB gives ≥ 6 significant digits, else within half a \
         unit of the last digit given; `digits` — within half a unit of the last digit \
         given (hinf family, whose optima were published to limited accuracy); \
         `feasible_below` — the published value is not reproduced: the returned x is \
         feasible (eigenvalues of F(x)) with an objective below the published value.\n\n{}",
        markdown_table(&rows)
    );
    let checks = rows
        .iter()
        .map(|r| Check {
            name: r.name.clone(),
            passed: r.passed,
            detail: match r.relative_error {
                Some(e) => format!(
                    "expected {}, status {}, objective {:.9e}, relative error {e:.1e} ({} rule)",
                    r.expected,
                    r.status,
                    r.objective,
                    r.rule.unwrap_or("—")
                ),
                None => format!("expected {}, status {}", r.expected, r.status),
            },
        })
        .collect();
    Ok(Outcome {
        passed,
        summary,
        details: markdown.clone(),
        markdown,
        checks,
        claims: Vec::new(),
        files: vec![("sdplib.json".to_string(), json.into_bytes())],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_embedded_file_has_exactly_one_published_row() {
        let optima = parse_optima(OPTIMA_CSV).expect("valid optima.csv");
        assert_eq!(optima.len(), FILES.len());
        for (name, text) in FILES {
            assert_eq!(
                optima.iter().filter(|p| p.name == *name).count(),
                1,
                "{name}"
            );
            assert!(read_sdpa(text).is_ok(), "{name} parses");
        }
    }

    #[test]
    fn optima_rows_match_the_sdplib_table() {
        let optima = parse_optima(OPTIMA_CSV).expect("valid optima.csv");
        let find = |n: &str| {
            optima
                .iter()
                .find(|p| p.name == n)
                .map(|p| p.expect.clone())
        };
        assert_eq!(
            find("hinf3"),
            Some(Expectation::Optimal {
                optimum: 56.9,
                digits: 3,
                rule: Rule::Digits,
            })
        );
        assert_eq!(
            find("control1"),
            Some(Expectation::Optimal {
                optimum: 17.78463,
                digits: 7,
                rule: Rule::Published,
            })
        );
        assert_eq!(find("infp1"), Some(Expectation::PrimalInfeasible));
        assert_eq!(find("infd2"), Some(Expectation::DualInfeasible));
    }
}
