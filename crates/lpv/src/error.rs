//! Errors of the polytopic LPV layer (models, scheduling, analysis, synthesis).

use crate::lti::LtiError;
use lpvev_lmi::LmiError;

/// Everything that can go wrong building, analysing or designing for a
/// polytopic LPV system.  Input errors name the field and the value found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LpvError {
    /// A vertex matrix has the wrong shape.
    #[error("vertex {vertex}: matrix `{field}` is {rows}×{cols}, expected {expected}")]
    Shape {
        /// The 1-based vertex number.
        vertex: usize,
        /// Name of the matrix (`a`, `b`, `c`, `d`, ...).
        field: &'static str,
        /// Rows found.
        rows: usize,
        /// Columns found.
        cols: usize,
        /// The shape it should have, e.g. "4×4".
        expected: String,
    },
    /// A vertex matrix has a NaN or infinite entry.
    #[error(
        "vertex {vertex}: matrix `{field}` has the non-finite entry {value} at ({row}, {col})"
    )]
    NonFinite {
        /// The 1-based vertex number.
        vertex: usize,
        /// Name of the matrix.
        field: &'static str,
        /// 0-based row of the entry.
        row: usize,
        /// 0-based column of the entry.
        col: usize,
        /// The entry, NaN or ±∞.
        value: f64,
    },
    /// A physical or scheduling parameter out of its admissible range.
    #[error("parameter `{field}` = {value}: {reason}")]
    Parameter {
        /// Name of the parameter.
        field: &'static str,
        /// The rejected value (in the parameter's own unit).
        value: f64,
        /// The admissible range, in words.
        reason: &'static str,
    },
    /// A setting or input the recipe cannot use (missing rate bounds, an
    /// option it does not support, the wrong scheduling map).
    #[error("{what}: {reason}")]
    Unsupported {
        /// The setting or input.
        what: &'static str,
        /// Why it cannot be used.
        reason: &'static str,
    },
    /// Mismatched counts (vertices vs weights, gains vs vertices, θ length…).
    #[error("{what}: got {got}, expected {expected}")]
    Count {
        /// What was counted.
        what: &'static str,
        /// The number supplied.
        got: usize,
        /// The number required.
        expected: usize,
    },
    /// The LMI problem has no solution (the analysis or design fails).
    #[error("{recipe}: the LMIs are infeasible: {source}")]
    Infeasible {
        /// The analysis or synthesis routine that built the LMIs.
        recipe: &'static str,
        /// The LMI layer's infeasibility report.
        #[source]
        source: LmiError,
    },
    /// The LMI layer failed for another reason (modelling bug, solver failure).
    #[error("{recipe}: {source}")]
    Lmi {
        /// The analysis or synthesis routine that built the LMIs.
        recipe: &'static str,
        /// The LMI layer's error.
        #[source]
        source: LmiError,
    },
    /// A frozen-parameter check failed.
    #[error(transparent)]
    Lti(#[from] LtiError),
    /// A design whose a-posteriori grid verification fails.
    #[error("{recipe}: the certificate does not hold: {reason}")]
    CertificateFailed {
        /// The synthesis routine whose design was checked.
        recipe: &'static str,
        /// Which inequality failed, at which grid point, by how much.
        reason: String,
    },
    /// A linear solve in gain recovery failed (singular Lyapunov or slack matrix).
    #[error("{recipe}: gain recovery failed: {reason}")]
    GainRecovery {
        /// The synthesis routine recovering the gains.
        recipe: &'static str,
        /// Which solve failed and why.
        reason: String,
    },
}

impl LpvError {
    /// Wraps an LMI error, telling infeasibility apart from other failures.
    pub(crate) fn from_lmi(recipe: &'static str, source: LmiError) -> LpvError {
        let infeasible = matches!(&source, LmiError::Infeasible(_))
            || matches!(&source, LmiError::In { source: s, .. } if matches!(**s, LmiError::Infeasible(_)));
        if infeasible {
            LpvError::Infeasible { recipe, source }
        } else {
            LpvError::Lmi { recipe, source }
        }
    }

    /// True for [`LpvError::Infeasible`].
    pub fn is_infeasible(&self) -> bool {
        matches!(self, LpvError::Infeasible { .. })
    }
}
