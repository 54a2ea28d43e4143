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
}

impl CliError {
    /// Exit code: 2 for bad input or a missing feature, 1 for failures
    /// while producing output.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Write { .. } | CliError::Json(_) => 1,
            _ => 2,
        }
    }
}
