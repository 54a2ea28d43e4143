//! What the solver returns.

use faer::Mat;

/// Termination status.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Primal and dual solutions within tolerance; `x`, `y`, `s` hold them.
    Optimal,
    /// (P) is infeasible.  `y` holds a Farkas certificate:
    /// Y ⪰ 0, tr(Fᵢ Y) ≈ 0 for all i, tr(F₀ Y) = 1.
    PrimalInfeasible,
    /// (D) is infeasible (so (P) is unbounded if feasible).  `x` holds a
    /// certificate: Σ xᵢ Fᵢ ⪰ 0 (returned in `s`), cᵀx = −1.
    DualInfeasible,
    /// The iteration or time limit was reached; the last iterate is returned.
    MaxIterations,
    /// The Newton system could not be solved or the iterates stalled.
    NumericalError,
}

impl Status {
    /// Lower-case name used in JSON output.
    pub fn as_str(&self) -> &'static str {
        match self {
            Status::Optimal => "optimal",
            Status::PrimalInfeasible => "primal_infeasible",
            Status::DualInfeasible => "dual_infeasible",
            Status::MaxIterations => "max_iterations",
            Status::NumericalError => "numerical_error",
        }
    }
}

/// The value of one block of a block-diagonal matrix.
#[derive(Clone, Debug, PartialEq)]
pub enum BlockValue {
    /// Dense symmetric block (both triangles filled).
    Psd(Mat<f64>),
    /// Diagonal block.
    Diagonal(Vec<f64>),
}

impl BlockValue {
    /// Entry `(i, j)` of the block.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        match self {
            BlockValue::Psd(m) => m[(i, j)],
            BlockValue::Diagonal(d) => {
                if i == j {
                    d[i]
                } else {
                    0.0
                }
            }
        }
    }
}

/// Iteration statistics and final accuracy measures.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Info {
    /// Interior-point iterations taken (each one Newton system solve).
    pub iterations: usize,
    /// Wall-clock time of the solve in seconds.
    pub solve_seconds: f64,
    /// ‖F(x) − S‖ / (1 + ‖F₀‖) at the returned point, on the equilibrated
    /// problem (every Fᵢ scaled to unit Frobenius norm, F₀ and c to norm ≤ 1):
    /// the quantity the tolerances apply to.
    pub primal_residual: f64,
    /// ‖tr(Fᵢ Y) − cᵢ‖ / (1 + ‖c‖) at the returned point, equilibrated.
    pub dual_residual: f64,
    /// As `primal_residual` on the original data.
    pub primal_residual_unscaled: f64,
    /// As `dual_residual` on the original data.
    pub dual_residual_unscaled: f64,
    /// |cᵀx − tr(F₀Y)| / max(1, |cᵀx|, |tr(F₀Y)|).
    pub relative_gap: f64,
    /// `true` when the status is `Optimal` only at the reduced tolerances of
    /// [`crate::Settings`] (the iterates stalled before full accuracy).
    pub reduced_accuracy: bool,
}

/// Result of [`crate::solve`].
#[derive(Clone, Debug)]
pub struct Solution {
    /// How the solve ended; decides how `x` and `y` are read.
    pub status: Status,
    /// Primal variables of (P) (or the dual-infeasibility certificate).
    pub x: Vec<f64>,
    /// Dual matrix Y of (D), per block (or the primal-infeasibility certificate).
    pub y: Vec<BlockValue>,
    /// Primal slack S = F(x) ⪰ 0, per block.
    pub s: Vec<BlockValue>,
    /// cᵀx.
    pub primal_objective: f64,
    /// tr(F₀ Y).
    pub dual_objective: f64,
    /// Iteration count, residuals and gap at the returned point.
    pub info: Info,
}
