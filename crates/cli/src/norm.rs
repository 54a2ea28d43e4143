//! `lpvev norm SYSTEM.json [--json]`: poles, H∞ norm (with its peak
//! frequency) and H2 norm of a continuous-time state-space system
//!
//! ```text
//!   {"a": [[..], ..], "b": [[..], ..], "c": [[..], ..], "d": [[..], ..]}
//! ```
//!
//! (rows of numbers).  With `--json` one object with the keys `hinf`,
//! `hinf_frequency`, `h2`, `stable` and `poles` (`[[re, im], ..]`); a
//! norm that is infinite is `null` (an unstable system has `hinf: null`,
//! a system with `D ≠ 0` or unstable has `h2: null`), and so is the
//! frequency when the supremum is only approached as `ω → ∞`.  Malformed
//! input gets an error naming the field on stderr, exit code 2 and nothing
//! on stdout.

use std::path::Path;
use std::process::ExitCode;

use lpvev_lpv::lti::{mat_from_rows, StateSpace};
use lpvev_lpv::LtiError;
use serde_json::Value;

/// Why a system file could not be analysed.
#[derive(Debug, thiserror::Error)]
pub(crate) enum NormError {
    /// The file could not be read or is not UTF-8 text (names the file).
    #[error("{0}")]
    Read(crate::error::CliError),
    #[error("{path}: not valid JSON: {source}")]
    Json {
        path: String,
        source: serde_json::Error,
    },
    #[error("{path}: {message}")]
    Field { path: String, message: String },
    #[error("{path}: {source}")]
    System { path: String, source: LtiError },
}

/// The `--json` report.
#[derive(Debug, serde::Serialize)]
pub(crate) struct Report {
    hinf: Option<f64>,
    hinf_frequency: Option<f64>,
    h2: Option<f64>,
    stable: bool,
    poles: Vec<[f64; 2]>,
}

/// Runs the subcommand; errors go to stderr with exit code 2.
pub fn run(file: &Path, json: bool) -> ExitCode {
    match analyse(file) {
        Ok(report) => {
            if json {
                match serde_json::to_string(&report) {
                    Ok(s) => println!("{s}"),
                    Err(e) => {
                        eprintln!("error: cannot encode JSON: {e}");
                        return ExitCode::from(1);
                    }
                }
            } else {
                print_text(&report);
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

impl From<NormError> for crate::error::CliError {
    /// The same message as a [`crate::error::CliError`] (exit code 2).
    fn from(e: NormError) -> Self {
        use crate::error::CliError;
        match e {
            NormError::Read(e) => e,
            NormError::Json { path, source } => CliError::Parse {
                path: path.into(),
                message: format!("not valid JSON: {source}"),
            },
            NormError::Field { path, message } => CliError::Input {
                path: path.into(),
                message,
            },
            NormError::System { path, source } => CliError::Input {
                path: path.into(),
                message: source.to_string(),
            },
        }
    }
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Reads and analyses a system file (every error names the file).
pub(crate) fn analyse(file: &Path) -> Result<Report, NormError> {
    let path = file.display().to_string();
    let text = crate::spec::read_text(file).map_err(NormError::Read)?;
    let value: Value = serde_json::from_str(&text).map_err(|source| NormError::Json {
        path: path.clone(),
        source,
    })?;
    let field_err = |message: String| NormError::Field {
        path: path.clone(),
        message,
    };
    let obj = value
        .as_object()
        .ok_or_else(|| field_err("the top level must be an object with keys a, b, c, d".into()))?;
    let matrix = |key: &str, name: &'static str| {
        let rows = read_rows(obj.get(key), key).map_err(field_err)?;
        mat_from_rows(name, &rows).map_err(|source| NormError::System {
            path: path.clone(),
            source,
        })
    };
    let (a, b, c, d) = (
        matrix("a", "A")?,
        matrix("b", "B")?,
        matrix("c", "C")?,
        matrix("d", "D")?,
    );
    report(&path, a, b, c, d)
}

/// [`analyse`] of a system given as rows (`name` stands for the file in
/// messages).
pub(crate) fn analyse_rows(
    name: &str,
    a: &[Vec<f64>],
    b: &[Vec<f64>],
    c: &[Vec<f64>],
    d: &[Vec<f64>],
) -> Result<Report, NormError> {
    let matrix = |label: &'static str, rows: &[Vec<f64>]| {
        mat_from_rows(label, rows).map_err(|source| NormError::System {
            path: name.to_string(),
            source,
        })
    };
    report(
        name,
        matrix("A", a)?,
        matrix("B", b)?,
        matrix("C", c)?,
        matrix("D", d)?,
    )
}

/// Poles and norms of `(A, B, C, D)`.
fn report(
    path: &str,
    a: faer::Mat<f64>,
    b: faer::Mat<f64>,
    c: faer::Mat<f64>,
    d: faer::Mat<f64>,
) -> Result<Report, NormError> {
    let system_err = |source| NormError::System {
        path: path.to_string(),
        source,
    };
    let sys = StateSpace::new(a, b, c, d).map_err(system_err)?;
    let poles = sys.poles().map_err(system_err)?;
    let stable = sys.is_stable().map_err(system_err)?;
    let (hinf, hinf_frequency) = if stable {
        let peak = sys.linf_peak().map_err(system_err)?;
        (finite(peak.value()), finite(peak.omega))
    } else {
        (None, None)
    };
    let h2 = finite(sys.h2_norm().map_err(system_err)?);
    Ok(Report {
        hinf,
        hinf_frequency,
        h2,
        stable,
        poles: poles.iter().map(|p| [p.re, p.im]).collect(),
    })
}

/// The rows of the matrix under `key`: an array of arrays of numbers.
fn read_rows(value: Option<&Value>, key: &str) -> Result<Vec<Vec<f64>>, String> {
    let value = value.ok_or_else(|| format!("field `{key}` is missing"))?;
    let rows = value
        .as_array()
        .ok_or_else(|| format!("field `{key}` must be an array of rows, got {value}"))?;
    rows.iter()
        .enumerate()
        .map(|(i, row)| {
            let row = row.as_array().ok_or_else(|| {
                format!(
                    "field `{key}`, row {}: must be an array of numbers, got {row}",
                    i + 1
                )
            })?;
            row.iter()
                .enumerate()
                .map(|(j, x)| {
                    x.as_f64().ok_or_else(|| {
                        format!(
                            "field `{key}`, row {}, entry {}: not a number: {x}",
                            i + 1,
                            j + 1
                        )
                    })
                })
                .collect()
        })
        .collect()
}

fn print_text(r: &Report) {
    println!("poles:");
    if r.poles.is_empty() {
        println!("  (none)");
    }
    for p in &r.poles {
        println!("  {:+.6e} {:+.6e}i", p[0], p[1]);
    }
    println!("stable: {}", r.stable);
    match (r.hinf, r.hinf_frequency) {
        (Some(h), Some(w)) => println!("H∞ norm: {h:.9e} at ω = {w:.6e} rad/s"),
        (Some(h), None) => println!("H∞ norm: {h:.9e} approached as ω → ∞"),
        _ => println!("H∞ norm: infinite (unstable)"),
    }
    match r.h2 {
        Some(h) => println!("H2 norm: {h:.9e}"),
        None => println!("H2 norm: infinite"),
    }
}
