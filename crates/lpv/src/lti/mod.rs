//! Linear time-invariant systems: the toolkit under every LPV analysis.
//!
//! | item | computes |
//! |---|---|
//! | [`StateSpace`] | validated `(A, B, C, D)` with a [`TimeDomain`] |
//! | [`StateSpace::poles`], [`StateSpace::is_stable`] | eigenvalues of `A`, Hurwitz test |
//! | [`StateSpace::freqresp`], [`StateSpace::sigma_max`], [`StateSpace::sigma_sweep`] | `G(jω)` and its largest singular value |
//! | [`StateSpace::hinf_norm`] | H∞ norm, Bruinsma & Steinbuch (1990) |
//! | [`StateSpace::hinf_norm_band`] | peak of σ̄ over `[ω₁, ω₂]` |
//! | [`StateSpace::hinf_norm_bisection`] | H∞ norm, Boyd–Balakrishnan–Kabamba bisection |
//! | [`StateSpace::h2_norm`] | H2 norm via the controllability Gramian |
//! | [`lyap()`] | `A X + X Aᵀ + Q = 0` (Bartels–Stewart) |
//! | [`care`] | `AᵀX + XA − XBR⁻¹BᵀX + Q = 0`, stabilising solution (Laub's Schur method) |
//! | [`lqr()`] | the LQR gain `K = R⁻¹BᵀX` |
//! | [`StateSpace::series`], [`StateSpace::parallel`], [`StateSpace::feedback`] | interconnections |
//! | [`StateSpace::c2d_zoh`], [`expm`] | zero-order-hold discretisation, matrix exponential |

pub mod discretize;
pub mod error;
pub mod freqresp;
pub mod h2;
pub mod hamiltonian;
pub mod hinf;
pub mod interconnect;
pub mod lqr;
pub mod lyap;
pub mod poles;
pub mod riccati;
pub mod state_space;

pub use discretize::expm;
pub use error::LtiError;
pub use freqresp::logspace;
pub use hamiltonian::hamiltonian;
pub use hinf::{Peak, HINF_REL_TOL};
pub use lqr::lqr;
pub use lyap::{lyap, lyap_kronecker, lyap_residual};
pub use riccati::care;
pub use state_space::{mat_from_rows, ss, StateSpace, TimeDomain};
