//! LMI analysis of polytopic LPV systems (docs/theory/ch1.md#thm-1-1, #thm-1-2) and the
//! a-posteriori grid verification every design carries.
//!
//! | function | theorem | guarantee |
//! |---|---|---|
//! | [`quadratic_stability`] | Thm 1.1 | stability for arbitrarily fast `θ(t)` |
//! | [`poly_quadratic_stability`] | Thm 1.2 (implementable form) | stability for the given rate bounds |
//! | [`l2_gain()`] | bounded-real lemma, common `P` | `‖y‖₂ < γ‖w‖₂`, any `θ(t)` |
//! | [`d_stability`] | Chilali–Gahinet | frozen poles in an LMI region |
//! | [`robust_quadratic_stability`] | Petersen / S-procedure | stability for every `‖N(t)‖ ≤ 1` |
//! | [`verify_on_grid`] | — | frozen loops on a dense grid + vertices |
//! | [`finite_frequency`] | generalised KYP (Iwasaki–Hara), docs/theory/ch3.md#gkyp | band-limited H∞ / H− bounds; builders for synthesis |
//! | [`Tightness`] | docs/theory/ch3.md#tightness | a certified bound against the true worst case it bounds |
//! | [`hinf_tightness`] | docs/theory/ch3.md#tightness | a `γ` against the exact H∞ norms of frozen systems, cross-checked by the bounded-real LMI |

pub mod finite_frequency;
pub mod grid;
pub mod l2_gain;
pub mod pole_region;
pub mod poly_quadratic;
pub mod quadratic;
pub mod rate_vertices;
pub mod robust;
pub mod tightness;

pub use grid::{verify_on_grid, GridLocation, GridPoint, GridReport, BOUND_REL_TOL};
pub use l2_gain::{l2_gain, L2Gain};
pub use pole_region::{d_stability, DStability, PoleRegion};
pub use poly_quadratic::{poly_quadratic_stability, PolyQuadraticStability};
pub use quadratic::{quadratic_stability, QuadraticStability};
pub use rate_vertices::{RateVertex, RateVertices};
pub use robust::{robust_quadratic_stability, RobustQuadraticStability};
pub use tightness::{hinf_tightness, Frozen, Tightness};
