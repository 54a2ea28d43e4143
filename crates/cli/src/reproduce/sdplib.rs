//! The SDPLIB validation suite: every embedded SDPLIB file solved by the
//! built-in solver and held to its published optimum (Borchers, "SDPLIB 1.2,
//! a library of semidefinite programming test problems", Optim. Methods
//! Softw. 11(1), 1999) or to its known infeasibility.

use std::panic::{catch_unwind, AssertUnwindSafe};

use lpvev_sdp::sdpa::read_sdpa;
use lpvev_sdp::{Problem, Settings, Solution, Status};

use super::acceptance::{agrees_with_published, relative_error};
use super::sdplib_files::{FILES, OPTIMA_CSV};
use super::{verdict, Experiment, Outcome};
use crate::error::CliError;

pub const EXPERIMENT: Experiment = Experiment {
    name: "sdplib",
    title: "SDPLIB 1.2 optima reproduced by the built-in SDP solver",
    run,
};

/// What SDPLIB says about a problem.
#[derive(Clone, Debug, PartialEq)]
pub enum Expectation {
    /// Optimal with the published objective, printed with `digits` significant digits.
    Optimal {
        optimum: f64,
        digits: u32,
    },
    PrimalInfeasible,
    DualInfeasible,
}

impl Expectation {
    fn as_str(&self) -> &'static str {
        match self {
            Expectation::Optimal { .. } => "optimal",
            Expectation::PrimalInfeasible => "primal_infeasible",
            Expectation::DualInfeasible => "dual_infeasible",
        }
    }

    /// Whether a solve ending in `status` with primal objective `objective` meets it.
    pub fn is_met(&self, status: Status, objective: f64) -> bool {
        match *self {
            Expectation::Optimal { optimum, digits } => {
                status == Status::Optimal && agrees_with_published(objective, optimum, digits)
            }
            Expectation::PrimalInfeasible => status == Status::PrimalInfeasible,
            Expectation::DualInfeasible => status == Status::DualInfeasible,
        }
    }
}

/// One row of `optima.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Published {
    pub name: String,
    pub expect: Expectation,
}

/// Parses `name,optimum,significant_digits,expect` lines (with a header
/// line); `optimum` and `significant_digits` are empty for infeasible problems.
pub fn parse_optima(csv: &str) -> Result<Vec<Published>, CliError> {
    let mut rows = Vec::new();
    for (index, line) in csv.lines().enumerate().skip(1) {
        let line_no = index + 1;
        let bad = |message: String| CliError::Optima {
            line: line_no,
            message,
        };
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let &[name, optimum, digits, expect] = fields.as_slice() else {
            return Err(bad(format!("expected 4 fields, found {}", fields.len())));
        };
        let expect = match expect {
            "optimal" => {
                let optimum: f64 = optimum
                    .parse()
                    .map_err(|_| bad(format!("optimum '{optimum}' is not a number")))?;
                let digits: u32 = digits
                    .parse()
                    .map_err(|_| bad(format!("significant_digits '{digits}' is not a count")))?;
                if !optimum.is_finite() || digits == 0 {
                    return Err(bad(format!("bad optimum {optimum} or digits {digits}")));
                }
                Expectation::Optimal { optimum, digits }
            }
            "primal_infeasible" => Expectation::PrimalInfeasible,
            "dual_infeasible" => Expectation::DualInfeasible,
            other => return Err(bad(format!("unknown expectation '{other}'"))),
        };
        rows.push(Published {
            name: name.to_string(),
            expect,
        });
    }
    Ok(rows)
}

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
    relative_error: Option<f64>,
    iterations: usize,
    solve_seconds: f64,
    primal_residual: f64,
    dual_residual: f64,
    relative_gap: f64,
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
    let (optimum, digits) = match published.expect {
        Expectation::Optimal { optimum, digits } => (Some(optimum), Some(digits)),
        _ => (None, None),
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
        relative_error: None,
        iterations: 0,
        solve_seconds: 0.0,
        primal_residual: f64::NAN,
        dual_residual: f64::NAN,
        relative_gap: f64::NAN,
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
            row.passed = published.expect.is_met(s.status, s.primal_objective);
        }
        Err(message) => row.status = format!("panic: {message}"),
    }
    Ok(row)
}

fn markdown_table(rows: &[Row]) -> String {
    let mut md = String::from(
        "| problem | m | blocks | expected | status | objective | published | rel. error | iterations | seconds | pass/fail |\n\
         |---|---:|---|---|---|---:|---:|---:|---:|---:|---|\n",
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
            "| {} | {} | {} | {} | {} | {:.9e} | {} | {} | {} | {:.3} | {} |\n",
            r.name,
            r.m,
            blocks.join(" "),
            r.expected,
            r.status,
            r.objective,
            published,
            rel,
            r.iterations,
            r.solve_seconds,
            verdict(r.passed),
        ));
    }
    md
}

fn run() -> Result<Outcome, CliError> {
    let optima = parse_optima(OPTIMA_CSV)?;
    let mut rows = Vec::new();
    for published in &optima {
        let Some(&(_, text)) = FILES.iter().find(|(name, _)| *name == published.name) else {
            return Err(CliError::Optima {
                line: 0,
                message: format!("no embedded file for '{}'", published.name),
            });
        };
        eprintln!("  solving {}", published.name);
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
        "Acceptance: status as published; objective within relative error 1e-6 when \
         SDPLIB gives ≥ 6 significant digits, else within half a unit of the last digit given.\n\n{}",
        markdown_table(&rows)
    );
    Ok(Outcome {
        passed,
        summary,
        markdown,
        files: vec![("sdplib.json".to_string(), json)],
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
                digits: 3
            })
        );
        assert_eq!(
            find("control1"),
            Some(Expectation::Optimal {
                optimum: 17.78463,
                digits: 7
            })
        );
        assert_eq!(find("infp1"), Some(Expectation::PrimalInfeasible));
        assert_eq!(find("infd2"), Some(Expectation::DualInfeasible));
    }

    #[test]
    fn expectations_need_the_status_and_the_digits() {
        let hinf3 = Expectation::Optimal {
            optimum: 56.9,
            digits: 3,
        };
        assert!(hinf3.is_met(Status::Optimal, 56.94));
        assert!(!hinf3.is_met(Status::Optimal, 57.0));
        assert!(!hinf3.is_met(Status::MaxIterations, 56.9));
        assert!(Expectation::DualInfeasible.is_met(Status::DualInfeasible, f64::NAN));
        assert!(!Expectation::DualInfeasible.is_met(Status::PrimalInfeasible, 0.0));
    }

    #[test]
    fn malformed_optima_are_errors_with_line_numbers() {
        let bad = "name,optimum,significant_digits,expect\nx,1.0,3,optimal\ny,abc,3,optimal\n";
        match parse_optima(bad) {
            Err(CliError::Optima { line, .. }) => assert_eq!(line, 3),
            other => panic!("expected an error, got {other:?}"),
        }
        assert!(parse_optima("h\nx,1,3,maybe\n").is_err());
        assert!(parse_optima("h\nx,1,3\n").is_err());
    }
}
