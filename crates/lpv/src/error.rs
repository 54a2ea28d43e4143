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
        vertex: usize,
        field: &'static str,
        rows: usize,
        cols: usize,
        expected: String,
    },
    /// A vertex matrix has a NaN or infinite entry.
    #[error(
        "vertex {vertex}: matrix `{field}` has the non-finite entry {value} at ({row}, {col})"
    )]
    NonFinite {
        vertex: usize,
        field: &'static str,
        row: usize,
        col: usize,
        value: f64,
    },
    /// A physical or scheduling parameter out of its admissible range.
    #[error("parameter `{field}` = {value}: {reason}")]
    Parameter {
        field: &'static str,
        value: f64,
        reason: &'static str,
    },
    /// A setting or input the recipe cannot use (missing rate bounds, an
    /// option it does not support, the wrong scheduling map).
    #[error("{what}: {reason}")]
    Unsupported {
        what: &'static str,
        reason: &'static str,
    },
    /// Mismatched counts (vertices vs weights, gains vs vertices, θ length…).
    #[error("{what}: got {got}, expected {expected}")]
    Count {
        what: &'static str,
        got: usize,
        expected: usize,
    },
    /// The LMI problem has no solution (the analysis or design fails).
    #[error("{recipe}: the LMIs are infeasible: {source}")]
    Infeasible {
        recipe: &'static str,
        #[source]
        source: LmiError,
    },
    /// The LMI layer failed for another reason (modelling bug, solver failure).
    #[error("{recipe}: {source}")]
    Lmi {
        recipe: &'static str,
        #[source]
        source: LmiError,
    },
    /// A frozen-parameter check failed.
    #[error(transparent)]
    Lti(#[from] LtiError),
    /// A design whose a-posteriori grid verification fails.
    #[error("{recipe}: the certificate does not hold: {reason}")]
    CertificateFailed {
        recipe: &'static str,
        reason: String,
    },
    /// A linear solve in gain recovery failed (singular Lyapunov or slack matrix).
    #[error("{recipe}: gain recovery failed: {reason}")]
    GainRecovery {
        recipe: &'static str,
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
