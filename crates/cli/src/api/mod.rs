//! lpvev's commands as library calls, for programs that drive lpvev
//! without a shell (the Python package in `python/` is built on it).
//!
//! Every call is the command's own code path, so its numbers are the
//! command's, bit for bit: [`Design::from_spec_file`] is `lpvev design`
//! (the same `γ*`, the same sealed design file), [`Design::load`] reads a
//! design file as `simulate` and `replay` do (digest and certificate
//! verified, an unverified design refused), [`simulate`] and [`replay`]
//! are the commands' runs without their output folders, [`solve_sdp`] is
//! `lpvev sdp --json` and [`norm`] is `lpvev norm --json`.  Errors carry
//! the command's message and exit code ([`Error`]); nothing is written
//! but by [`Design::save`], under the command line's output rules.
//!
//! ```no_run
//! use lpvev_cli::api::{Design, Source};
//! use std::path::Path;
//!
//! let d = Design::from_spec(Source::File(Path::new("examples/ch1_observer.toml")))?;
//! assert!(d.certified());
//! let run = lpvev_cli::api::simulate(Source::File(Path::new("examples/scenario_sine.toml")), &d)?;
//! println!("{} rows, β error RMS {}", run.rows.len(), run.metrics["beta_error_rms_rad"]);
//! let frozen = d.frozen_loop(20.0)?;   // ‖frozen.system‖∞ ≤ γ*
//! # Ok::<(), lpvev_cli::api::Error>(())
//! ```

mod design;
mod run;

pub use design::Design;
pub use run::{norm, replay, simulate, solve_sdp, Table};

pub use crate::recipe::FrozenLoop;

use std::path::{Path, PathBuf};

use crate::error::CliError;

/// A failed call: the message the command line prints after `error: `
/// and its exit code (2 bad input, 1 a failed design or run).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error {
    /// The message (names the file, the field and the value).
    pub message: String,
    /// The command line's exit code for it.
    pub exit_code: u8,
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Error {}

impl From<CliError> for Error {
    fn from(e: CliError) -> Self {
        Error {
            message: e.to_string(),
            exit_code: e.exit_code(),
        }
    }
}

/// Where a TOML input (spec, scenario, column map) comes from.
#[derive(Clone, Copy, Debug)]
pub enum Source<'a> {
    /// A file, read as the command line reads it.
    File(&'a Path),
    /// A JSON object with the file's tables (a Python dict), converted to
    /// TOML text and then read as that file would be; `name` stands for
    /// the file in messages.
    Json {
        /// What messages call it.
        name: &'a str,
        /// The JSON text of the object.
        json: &'a str,
    },
}

impl Source<'_> {
    /// The path messages name.
    fn label(&self) -> PathBuf {
        match self {
            Source::File(p) => p.to_path_buf(),
            Source::Json { name, .. } => PathBuf::from(name),
        }
    }

    /// The TOML text.
    fn text(&self) -> Result<String, CliError> {
        match self {
            Source::File(p) => crate::spec::read_text(p),
            Source::Json { name, json } => toml_of_json(name, json),
        }
    }
}

/// The TOML text of a JSON object (`null` has no TOML form: an error
/// naming it).
fn toml_of_json(name: &str, json: &str) -> Result<String, CliError> {
    let parse = |message: String| CliError::Parse {
        path: PathBuf::from(name),
        message,
    };
    let value: serde_json::Value =
        serde_json::from_str(json).map_err(|e| parse(format!("not a JSON object: {e}")))?;
    if !value.is_object() {
        return Err(parse("the top level must be a table (a dict)".into()));
    }
    if let Some(at) = first_null(&value, "") {
        return Err(parse(format!(
            "`{at}` is None (null); TOML has no null: leave the key out instead"
        )));
    }
    let table = toml::Value::try_from(&value).map_err(|e| parse(e.to_string()))?;
    toml::to_string(&table).map_err(|e| parse(e.to_string()))
}

/// The dotted key of the first `null` in `v`.
fn first_null(v: &serde_json::Value, at: &str) -> Option<String> {
    let key = |k: &str| {
        if at.is_empty() {
            k.to_string()
        } else {
            format!("{at}.{k}")
        }
    };
    match v {
        serde_json::Value::Null => Some(at.to_string()),
        serde_json::Value::Object(m) => m.iter().find_map(|(k, x)| first_null(x, &key(k))),
        serde_json::Value::Array(a) => a
            .iter()
            .enumerate()
            .find_map(|(i, x)| first_null(x, &format!("{at}[{i}]"))),
        _ => None,
    }
}

#[cfg(test)]
mod frozen_tests;
#[cfg(test)]
mod tests;
