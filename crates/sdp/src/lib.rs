//! `lpvev-sdp`: a dense primal-dual interior-point solver for block-diagonal
//! semidefinite programs in SDPA form, with an SDPA sparse-format reader and
//! writer.
//!
//! The algorithm is a homogeneous self-dual embedding (so infeasibility is
//! detected with a certificate) solved by a Mehrotra predictor–corrector
//! path-following method with the Nesterov–Todd scaling; the Newton system
//! is reduced to the m × m Schur complement, assembled block by block with
//! the sparsity-dependent formulas of Fujisawa, Kojima & Nakata (1997).
//! See [`solver`] for the details and [`Problem`] for the problem form.

pub mod error;
pub mod problem;
pub mod reference;
pub mod sdpa;
pub mod settings;
pub mod solution;
pub mod solver;

#[cfg(feature = "clarabel")]
pub mod clarabel_backend;

pub use error::ProblemError;
pub use problem::{Block, BlockSparse, Problem, SparseSym};
pub use settings::Settings;
pub use solution::{BlockValue, Info, Solution, Status};
pub use solver::solve;
