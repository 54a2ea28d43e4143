//! Errors of the modelling layer.
//!
//! Expression arithmetic never panics on a shape error: the failing
//! operation yields a *poisoned* [`crate::Expr`] that carries the error, and
//! the error surfaces (with the name of the constraint or objective it was
//! used in) when the expression is handed to a [`crate::Problem`] or
//! evaluated.

use lpvev_sdp::Status;

/// Everything that can go wrong while modelling, compiling, solving or
/// certifying an LMI problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LmiError {
    /// Two operands of `op` have incompatible shapes (rows × cols).
    #[error("dimension mismatch in {op}: {}×{} vs {}×{}", left.0, left.1, right.0, right.1)]
    DimensionMismatch {
        /// The operation, e.g. "add" or "mul".
        op: String,
        /// Shape (rows, cols) of the left operand.
        left: (usize, usize),
        /// Shape (rows, cols) of the right operand.
        right: (usize, usize),
    },
    /// `op` needs a square (or 1 × 1) operand.
    #[error("{op} needs a {expected} operand, got {}×{}", shape.0, shape.1)]
    BadShape {
        /// The operation.
        op: String,
        /// The shape it needs, in words ("square", "1×1").
        expected: &'static str,
        /// Shape (rows, cols) of the operand it got.
        shape: (usize, usize),
    },
    /// A block matrix whose block sizes cannot be inferred or are inconsistent.
    #[error("block matrix: {0}")]
    BlockStructure(String),
    /// The product of two expressions that both depend on decision variables.
    #[error(
        "{op}: product of two expressions that both depend on decision variables is not affine"
    )]
    NotAffine {
        /// The operation that would have produced a quadratic term.
        op: String,
    },
    /// Expressions built from variables of two different problems were combined.
    #[error("{op}: the operands belong to different LMI problems")]
    ForeignVariables {
        /// The operation that mixed the two problems.
        op: String,
    },
    /// A constant with a NaN or infinite entry.
    #[error("{what} has a non-finite entry {value} at ({row}, {col})")]
    NonFinite {
        /// Which constant (e.g. "constant matrix").
        what: String,
        /// 0-based row of the entry.
        row: usize,
        /// 0-based column of the entry.
        col: usize,
        /// The entry, NaN or ±∞.
        value: f64,
    },
    /// A matrix inequality on an expression that is not symmetric.
    #[error(
        "constraint '{constraint}' is not symmetric: entry ({row}, {col}) differs from its \
         mirror by {difference:e} (relative tolerance 1e-12){}",
        match variable { Some(v) => format!(" in the coefficient of decision scalar {v}"), None => " in the constant part".to_string() }
    )]
    NotSymmetric {
        /// Name of the constraint.
        constraint: String,
        /// 0-based row of the first asymmetric entry (upper triangle for a coefficient).
        row: usize,
        /// 0-based column of that entry.
        col: usize,
        /// |Mᵢⱼ − Mⱼᵢ| of the offending matrix.
        difference: f64,
        /// Index of the decision scalar whose coefficient matrix is asymmetric,
        /// or `None` when the constant part is.
        variable: Option<usize>,
    },
    /// An error raised while building the expression used by a constraint or objective.
    #[error("in '{context}': {source}")]
    In {
        /// Name of the constraint or objective.
        context: String,
        /// The underlying error.
        #[source]
        source: Box<LmiError>,
    },
    /// Nothing to solve.
    #[error("empty problem: {0}")]
    EmptyProblem(String),
    /// The equality constraints have no common solution.
    #[error(
        "the equality constraints are inconsistent: least-squares residual {residual:e} \
         (largest in '{constraint}')"
    )]
    InconsistentEqualities {
        /// The equality constraint with the largest residual.
        constraint: String,
        /// Least-squares residual ‖Ax − b‖ of the equality system.
        residual: f64,
    },
    /// The LMIs have no solution.
    #[error("infeasible: {0}")]
    Infeasible(String),
    /// The objective is unbounded below over the feasible set.
    #[error("unbounded: {0}")]
    Unbounded(String),
    /// The solver stopped without an answer.
    #[error("solver failed with status {}: {detail}", status.as_str())]
    SolverFailed {
        /// The solver's final status.
        status: Status,
        /// The solver's explanation (iterations, residuals).
        detail: String,
    },
    /// The a-posteriori check at the returned point failed: the design is not certified.
    #[error(
        "certificate failed for '{constraint}': {quantity} = {value:e} does not satisfy {requirement}"
    )]
    CertificateFailed {
        /// Name of the constraint that fails the check.
        constraint: String,
        /// Symbol of the measured quantity (e.g. the smallest eigenvalue).
        quantity: &'static str,
        /// Its value at the returned point.
        value: f64,
        /// The bound it should meet, in words.
        requirement: String,
    },
    /// The requested backend is not compiled in.
    #[error("backend {0} is not available: rebuild lpvev-lmi with the cargo feature `clarabel`")]
    BackendUnavailable(&'static str),
    /// A settings field out of range.
    #[error("invalid setting {field} = {value}: {reason}")]
    InvalidSetting {
        /// Name of the settings field.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The admissible range, in words.
        reason: &'static str,
    },
    /// Error from the solver's problem builder (a bug in compilation if it happens).
    #[error("building the SDP: {0}")]
    Sdp(#[from] lpvev_sdp::ProblemError),
    /// A linear-algebra routine failed (eigenvalues or SVD did not converge).
    #[error("linear algebra: {0}")]
    LinearAlgebra(String),
}

impl LmiError {
    /// Wraps `self` with the name of the constraint or objective it arose in.
    pub(crate) fn within(self, context: &str) -> LmiError {
        LmiError::In {
            context: context.to_string(),
            source: Box::new(self),
        }
    }

    /// A [`LmiError::DimensionMismatch`] for operation `op`.
    pub(crate) fn mismatch(op: &str, left: (usize, usize), right: (usize, usize)) -> LmiError {
        LmiError::DimensionMismatch {
            op: op.to_string(),
            left,
            right,
        }
    }
}
