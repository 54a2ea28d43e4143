//! Errors of the applications.

use thiserror::Error;

/// Anything that stops an application run.
#[derive(Debug, Error)]
pub enum AppError {
    /// A design recipe failed (infeasible LMIs, failing certificate).
    #[error("design `{what}` failed: {source}")]
    Design {
        /// Which design (e.g. "chapter 2, Observer 1").
        what: String,
        /// The recipe's error.
        #[source]
        source: lpvev_lpv::LpvError,
    },
    /// The simulator rejected a configuration or diverged.
    #[error("simulation `{what}` failed: {source}")]
    Simulation {
        /// Which run.
        what: String,
        /// The simulator's error.
        #[source]
        source: lpvev_vehicle::VehicleError,
    },
    /// The online runtime rejected data (dimensions, non-finite gains).
    #[error("runtime `{what}`: {message}")]
    Runtime {
        /// Which block.
        what: String,
        /// Description.
        message: String,
    },
    /// A figure could not be drawn.
    #[error("plot: {0}")]
    Plot(String),
    /// Any other failed step, with a description.
    #[error("{0}")]
    Other(String),
}

impl AppError {
    /// Wraps a design error with context.
    pub fn design(what: impl Into<String>) -> impl FnOnce(lpvev_lpv::LpvError) -> AppError {
        let what = what.into();
        move |source| AppError::Design { what, source }
    }

    /// Wraps a simulator error with context.
    pub fn simulation(
        what: impl Into<String>,
    ) -> impl FnOnce(lpvev_vehicle::VehicleError) -> AppError {
        let what = what.into();
        move |source| AppError::Simulation { what, source }
    }
}
