//! Choice of SDP solver.

use lpvev_sdp::{Problem, Settings, Solution};

use crate::error::CliError;

/// The SDP solvers the binary can call.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// The pure-Rust interior-point solver of lpvev-sdp.
    Builtin,
    /// Clarabel (only with the `clarabel` cargo feature).
    Clarabel,
}

impl Backend {
    /// Fails if this backend is not compiled into the binary.
    pub fn check_available(self) -> Result<(), CliError> {
        match self {
            Backend::Builtin => Ok(()),
            Backend::Clarabel if cfg!(feature = "clarabel") => Ok(()),
            Backend::Clarabel => Err(CliError::BackendUnavailable),
        }
    }

    /// Solves `problem` with this backend.
    pub fn solve(self, problem: &Problem, settings: &Settings) -> Result<Solution, CliError> {
        match self {
            Backend::Builtin => Ok(lpvev_sdp::solve(problem, settings)),
            #[cfg(feature = "clarabel")]
            Backend::Clarabel => Ok(lpvev_sdp::clarabel_backend::solve(problem, settings)),
            #[cfg(not(feature = "clarabel"))]
            Backend::Clarabel => Err(CliError::BackendUnavailable),
        }
    }
}
