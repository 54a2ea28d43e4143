//! Errors of the command line, each mapped to an exit code.

use std::path::PathBuf;

/// Anything that stops a command before it produced its result.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error(transparent)]
    Sdpa(#[from] lpvev_sdp::sdpa::SdpaError),
    #[error("{name}: {source}")]
    EmbeddedSdpa {
        name: String,
        #[source]
        source: lpvev_sdp::sdpa::SdpaError,
    },
    #[error("the clarabel backend is not compiled into this binary; rebuild with `--features clarabel` (needs libopenblas-dev and libgfortran-12-dev)")]
    BackendUnavailable,
    #[error("unknown experiment '{name}'; known: all, list, {known}")]
    UnknownExperiment { name: String, known: String },
    #[error("experiment {name}: {message}")]
    Experiment { name: &'static str, message: String },
    #[error("optima.csv line {line}: {message}")]
    Optima { line: usize, message: String },
    #[error("cannot write {}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot encode JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// An output that lpvev may not write (it would replace or delete
    /// what lpvev did not write, or an input); nothing was written.
    #[error("refusing to write {}: {reason}; nothing was written", path.display())]
    Refused { path: PathBuf, reason: String },
    /// An input file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A spec or design file is not valid TOML/JSON or has an unknown field
    /// or a wrong type (the message names the line and the key).
    #[error("{}: {message}", path.display())]
    Parse { path: PathBuf, message: String },
    /// A field of a spec has a bad value.
    #[error("{}: {source}", path.display())]
    Spec {
        path: PathBuf,
        #[source]
        source: SpecError,
    },
    /// A data file (CSV log, design file) is inconsistent.
    #[error("{}: {message}", path.display())]
    Input { path: PathBuf, message: String },
    /// Bad command-line arguments that clap cannot check.
    #[error("{0}")]
    Usage(String),
    /// The design recipe failed or its certificate does not hold.
    #[error("design failed: {0}")]
    DesignFailed(String),
    /// The simulator stopped with an error.
    #[error("simulation failed: {0}")]
    Simulation(String),
    /// The online runtime rejected data or overflowed.
    #[error("runtime: {0}")]
    Runtime(String),
    /// Plotting failed.
    #[error("plot: {0}")]
    Plot(String),
}

impl CliError {
    /// Exit code: 2 for bad input or a missing feature, 1 for failures
    /// while producing output (including a design whose certificate fails).
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Write { .. }
            | CliError::Json(_)
            | CliError::DesignFailed(_)
            | CliError::Simulation(_)
            | CliError::Runtime(_)
            | CliError::Plot(_) => 1,
            _ => 2,
        }
    }
}

/// A field of a spec with a bad value.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("field `{field}` = {value}: {reason}")]
pub struct SpecError {
    /// Dotted path of the field, e.g. `scheduling.v_max`.
    pub field: String,
    /// The value as written.
    pub value: String,
    /// What the value must satisfy.
    pub reason: String,
}

impl SpecError {
    /// A bad value of `field`.
    pub fn field(field: &str, value: impl Into<String>, reason: impl Into<String>) -> Self {
        SpecError {
            field: field.to_string(),
            value: value.into(),
            reason: reason.into(),
        }
    }
}
