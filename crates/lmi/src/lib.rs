//! `lpvev-lmi`: linear matrix inequalities written as printed, compiled to
//! the block-diagonal SDP solver of `lpvev-sdp`, solved and certified.
//!
//! # Mathematics
//!
//! A problem has a decision vector `x ∈ ℝᵐ` (the scalars of all matrix
//! variables), constraints on affine symmetric matrix functions
//! `F(x) = C + Σₖ xₖ Mₖ` and a linear objective:
//!
//! ```text
//!   minimise  cᵀx   s.t.  Fᵢ(x) ≺ 0 | ⪯ 0 | ≻ 0 | ⪰ 0,   g(x) ≥ 0,   h(x) = 0.
//! ```
//!
//! * Variables ([`Problem`]): scalar, symmetric (upper-triangle
//!   parametrisation, `n(n+1)/2` scalars), full, diagonal, given zero
//!   pattern; structures sharing blocks are block matrices of variables.
//! * Expressions ([`Expr`]): `A·X·B`, `Xᵀ`, sums, scalar multiples,
//!   `s·M` (scalar variable times constant), `He(X) = X + Xᵀ`, Kronecker
//!   products with constants, block matrices with `∗` completion
//!   ([`block!`]).  Coefficients `Mₖ` are sparse.
//! * Strict LMIs are imposed with a margin: `F ≺ 0` ⇝ `F ⪯ −εI`,
//!   `ε` = [`Settings::strict_margin`] (default 1e-8).  Without an
//!   objective the problem is solved as a feasibility problem maximising the
//!   common margin, like LMI Lab's `feasp`.
//! * Equalities are eliminated by an orthonormal null-space parametrisation
//!   `x = x₀ + N z` ([`elimination`]); the reduced problem is compiled to
//!   SDPA form, one PSD block per LMI ([`compile`]).
//! * The returned point is re-checked in f64: the extreme eigenvalue of
//!   every LMI ([`Certificate`]).  A failing check is an error.
//!
//! # Example: the bounded-real lemma
//!
//! For `ẋ = Ax + Bw`, `z = Cx + Dw` with `A` Hurwitz, the H∞ norm is
//! `γ* = min γ` subject to `P ≻ 0` and
//!
//! ```text
//!   ⎡ AᵀP + PA   PB    Cᵀ ⎤
//!   ⎢    ∗      −γI    Dᵀ ⎥ ≺ 0.
//!   ⎣    ∗        ∗   −γI ⎦
//! ```
//!
//! ```
//! use faer::Mat;
//! use lpvev_lmi::{block, Expr, Problem, Settings, Star};
//!
//! # fn main() -> Result<(), lpvev_lmi::LmiError> {
//! // G(s) = 1/(s + 1): ‖G‖∞ = 1.
//! let a = Mat::from_fn(1, 1, |_, _| -1.0);
//! let b = Mat::from_fn(1, 1, |_, _| 1.0);
//! let c = Mat::from_fn(1, 1, |_, _| 1.0);
//! let d = Mat::from_fn(1, 1, |_, _| 0.0);
//! let (n, m, p) = (a.nrows(), b.ncols(), c.nrows());
//!
//! let mut lmi = Problem::new();
//! let pm = lmi.symmetric("P", n);
//! let gamma = lmi.scalar("γ");
//! let brl = block![
//!     [(&pm * &a).he(), &pm * &b,                          c.transpose().to_owned()],
//!     [Star,            -gamma.times(&Mat::identity(m, m)), d.transpose().to_owned()],
//!     [Star,            Star,                              -gamma.times(&Mat::identity(p, p))],
//! ];
//! lmi.negative_definite("bounded real", &brl)?;
//! lmi.positive_definite("P ≻ 0", &pm)?;
//! lmi.minimise(&gamma)?;
//!
//! let sol = lmi.solve(&Settings::default())?;
//! let g = sol.scalar(&gamma)?;
//! assert!((g - 1.0).abs() < 1e-6);
//! // Every LMI re-checked at the returned point:
//! for e in &sol.certificate().entries {
//!     println!("{}: {} = {:e}", e.name, e.measure.symbol(), e.value);
//! }
//! # Ok(())
//! # }
//! ```
//!
//! `&pm * &a` is `P·A` (an expression times a constant), `.he()` is
//! `He(PA) = AᵀP + PA`, and `gamma.times(&I)` is `γI`.

mod block;
pub mod certificate;
pub mod compile;
pub mod elimination;
mod error;
mod expr;
mod problem;
pub mod record;
mod settings;
mod solve;
mod sparse;

pub use block::{Entry, Star, Zero};
pub use certificate::{Certificate, CertificateEntry, Measure};
pub use compile::{Compiled, Placement};
pub use error::LmiError;
pub use expr::{he, Expr};
pub use problem::{Problem, Relation, Sense, Variable, VariableKind};
pub use settings::{Backend, Settings};
pub use solve::Solution;

/// Re-exported so callers can name the solver's status and statistics.
pub use lpvev_sdp::{Info, Status};
