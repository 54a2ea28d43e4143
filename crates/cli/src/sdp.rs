//! `lpvev sdp FILE`: solve one SDPA file and report the outcome.

use std::path::Path;
use std::process::ExitCode;

use lpvev_sdp::{Settings, Solution};

use crate::backend::Backend;
use crate::error::CliError;

/// The outcome of a solve as written by `--json` (SDPA sign convention:
/// `objective` is the primal cᵀx, `dual_objective` is tr(F₀Y)).
#[derive(Debug, serde::Serialize)]
pub struct Report<'a> {
    pub status: &'a str,
    pub objective: f64,
    pub dual_objective: f64,
    pub iterations: usize,
    pub solve_seconds: f64,
    pub primal_residual: f64,
    pub dual_residual: f64,
    pub relative_gap: f64,
    /// `true` when `optimal` holds only at the solver's reduced tolerances.
    pub reduced_accuracy: bool,
}

impl<'a> Report<'a> {
    pub fn of(solution: &'a Solution) -> Self {
        Report {
            status: solution.status.as_str(),
            objective: solution.primal_objective,
            dual_objective: solution.dual_objective,
            iterations: solution.info.iterations,
            solve_seconds: solution.info.solve_seconds,
            primal_residual: solution.info.primal_residual,
            dual_residual: solution.info.dual_residual,
            relative_gap: solution.info.relative_gap,
            reduced_accuracy: solution.info.reduced_accuracy,
        }
    }
}

/// Reads an SDPA file; a malformed file is an error naming the file and
/// the line (exit 2, `crates/cli/SPECS.md`, "Bad input").
pub fn read_problem(file: &Path) -> Result<lpvev_sdp::Problem, CliError> {
    lpvev_sdp::sdpa::read_sdpa_file(file).map_err(|e| match e {
        lpvev_sdp::sdpa::SdpaError::Io { .. } => CliError::Sdpa(e),
        parse => CliError::EmbeddedSdpa {
            name: file.display().to_string(),
            source: parse,
        },
    })
}

/// Reads `file`, solves it with `backend` and prints the outcome.  Nothing
/// goes to stdout unless the file was read and solved.
pub fn run(file: &Path, json: bool, backend: Backend, verbose: bool) -> Result<ExitCode, CliError> {
    backend.check_available()?;
    let problem = read_problem(file)?;
    let settings = Settings {
        verbose,
        ..Settings::default()
    };
    let solution = backend.solve(&problem, &settings)?;
    let report = Report::of(&solution);
    if json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        let accuracy = if report.reduced_accuracy {
            " (reduced accuracy)"
        } else {
            ""
        };
        println!("status           {}{accuracy}", report.status);
        println!("primal objective {:.10e}", report.objective);
        println!("dual objective   {:.10e}", report.dual_objective);
        println!("relative gap     {:.3e}", report.relative_gap);
        println!("primal residual  {:.3e}", report.primal_residual);
        println!("dual residual    {:.3e}", report.dual_residual);
        println!("iterations       {}", report.iterations);
        println!("solve time       {:.3} s", report.solve_seconds);
    }
    Ok(ExitCode::SUCCESS)
}
