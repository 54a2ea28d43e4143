//! Homogeneous self-dual interior-point method for SDPA-form problems.
//!
//! With `s = F(x)` and `z = Y`, problem (P)/(D) of [`crate::problem`] is the
//! conic pair `min cᵀx s.t. 𝒜x − F₀ = S ∈ 𝒦` / `max ⟨F₀, Y⟩ s.t. 𝒜*Y = c,
//! Y ∈ 𝒦` (`𝒜x = Σ xᵢFᵢ`, `(𝒜*Y)ᵢ = ⟨Fᵢ, Y⟩`).  We solve its homogeneous
//! self-dual embedding (Ye, Todd & Mizuno 1994; Andersen, Roos & Terlaky
//! 2003)
//!
//! ```text
//!   r_x = −𝒜*Y + c τ          = 0
//!   r_z = −𝒜x + S + F₀ τ      = 0
//!   r_τ = cᵀx − ⟨F₀, Y⟩ + κ   = 0,     S, Y ⪰ 0,  τ, κ ≥ 0,  S∘Y = 0,  τκ = 0,
//! ```
//!
//! from `x = 0, S = Y = I, τ = κ = 1`.  At the limit either `τ > 0` and
//! `(x, S, Y)/τ` is optimal, or `κ > 0` and `Y` (resp. `x`) is a Farkas
//! certificate of primal (resp. dual) infeasibility.
//!
//! Each iteration takes a Mehrotra predictor–corrector step (Mehrotra 1992)
//! along Nesterov–Todd directions (see `solver/cone.rs`).  Eliminating `ΔS`, `ΔY`
//! and `Δκ` leaves the m × m Schur complement `M = 𝒜*(W⁻¹ · W⁻¹)𝒜` (see
//! `solver/schur.rs`), factored once per iteration by Cholesky (with a diagonal
//! regularisation fallback and iterative refinement) and solved for three
//! right-hand sides: the `Δτ` column (two solves, reused by predictor and
//! corrector) and one per step.
//!
//! Before solving, variables are scaled so every `Fᵢ` has unit Frobenius
//! norm, and `F₀`, `c` are divided by `max(1, ‖·‖)`; all tolerances are
//! checked on the unscaled problem.

mod cone;
mod dense;
mod factor;
mod ipm;
mod newton;
mod ops;
mod predictor_corrector;
mod scaling;
mod schur;
mod step_length;
mod termination;

use crate::problem::Problem;
use crate::solution::Solution;
use crate::Settings;
use ipm::Ipm;
use scaling::ScaledProblem;
use std::time::Instant;

#[cfg(feature = "clarabel")]
pub(crate) use scaling::Equilibration;

/// Solves `problem` (see the module documentation for the method).
///
/// Never panics on a valid [`Problem`]; numerical trouble is reported as
/// [`crate::Status::NumericalError`] with the last iterate.
pub fn solve(problem: &Problem, settings: &Settings) -> Solution {
    let start = Instant::now();
    let scaled = ScaledProblem::new(problem);
    let mut solver = Ipm::new(&scaled, settings);
    let (status, iterations) = solver.run(start);
    let mut solution = solver.solution(status);
    solution.info.iterations = iterations;
    solution.info.solve_seconds = start.elapsed().as_secs_f64();
    solution
}
