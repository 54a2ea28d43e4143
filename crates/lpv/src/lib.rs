//! `lpvev-lpv`: state-space (LTI) and polytopic LPV systems, their LMI
//! analysis and the chapter-1 synthesis recipes.
//!
//! | module | holds |
//! |---|---|
//! | [`lti`] | the LTI toolkit (norms, Lyapunov, Riccati) |
//! | [`polytope`] | [`PolytopicSystem`] and the scheduling maps |
//! | [`model`] | bicycle and ACC design models from physical parameters |
//! | [`analysis`] | Thm 1.1, Thm 1.2, `L₂` gain, pole regions, grid verification |
//! | [`synthesis`] | Thm 1.3, Thm 1.4, Thm 1.5/Cor 1.1, each returning a certified `Design` |
//!
//! From vehicle parameters to a certified gain-scheduled observer (the
//! electric ground vehicle of chapters 2–4, `vx ∈ [1, 10]` m/s, the chord
//! polytope of chapter 3):
//!
//! ```
//! use faer::Mat;
//! use lpvev_lpv::model::BicycleParams;
//! use lpvev_lpv::synthesis::{observer, DesignOptions};
//! use lpvev_lpv::SchedulingMap;
//!
//! # fn main() -> Result<(), lpvev_lpv::LpvError> {
//! let plant = BicycleParams::egv().observer_polytope(SchedulingMap::chord_polytope(1.0, 10.0)?)?;
//! let design = observer(&plant, &Mat::identity(2, 2), &DesignOptions::default())?;
//! // Certified: LMI margins recomputed in f64, frozen error systems on a
//! // dense speed grid and at the vertices all below γ*.
//! assert!(design.lmi_margin() > 0.0 && design.grid.holds());
//! assert!(design.grid.worst_hinf <= design.gamma * (1.0 + 1e-6));
//! let l = design.gain(&[4.2])?; // L(vx) = Σ ηⱼ(vx) Lⱼ, 2 × 1
//! assert_eq!((l.nrows(), l.ncols()), (2, 1));
//! println!("{design}");
//! # Ok(())
//! # }
//! ```
//!
//! [`lti`] holds the linear time-invariant toolkit every design recipe leans
//! on: validated [`lti::StateSpace`] models, frequency response, the H∞ norm
//! (Bruinsma & Steinbuch 1990, with a Hamiltonian bisection and a frequency
//! sweep as independent checks), the H2 norm and the continuous Lyapunov
//! equation.  [`linalg`] holds the dense factorisations faer keeps private
//! (the complex Schur form).
//!
//! ```
//! use lpvev_lpv::lti::ss;
//!
//! # fn main() -> Result<(), lpvev_lpv::LtiError> {
//! // ω²/(s² + 2ζωs + ω²) with ζ = 0.1, ω = 2: resonance peak 1/(2ζ√(1 − ζ²)).
//! let (zeta, omega) = (0.1, 2.0);
//! let g = ss(
//!     &[[0.0, 1.0], [-omega * omega, -2.0 * zeta * omega]],
//!     &[[0.0], [1.0]],
//!     &[[omega * omega, 0.0]],
//!     &[[0.0]],
//! )?;
//! assert!(g.is_stable()?);
//! let peak = g.linf_peak()?; // Bruinsma & Steinbuch (1990)
//! let expected = 1.0 / (2.0 * zeta * (1.0 - zeta * zeta as f64).sqrt());
//! assert!((peak.value() - expected).abs() < 1e-8 * expected);
//! assert!((g.hinf_norm_bisection(1e-10)? - expected).abs() < 1e-8 * expected);
//! // ‖G‖₂² = ω/(4ζ) from the controllability Gramian.
//! assert!((g.h2_norm()? - (omega / (4.0 * zeta)).sqrt()).abs() < 1e-10);
//! // The band [0, 1] rad/s stays below the resonance at ω√(1 − 2ζ²) ≈ 1.98.
//! assert!(g.hinf_norm_band(0.0, 1.0)? < 2.0);
//! # Ok(())
//! # }
//! ```

pub mod analysis;
pub mod error;
pub mod linalg;
pub mod lti;
pub mod model;
pub mod polytope;
pub mod synthesis;

pub use error::LpvError;
pub use lti::{LtiError, StateSpace, TimeDomain};
pub use polytope::{PolytopicSystem, SchedulingMap, VertexSystem};

/// The README's Rust code blocks, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
