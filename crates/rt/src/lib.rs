//! `lpvev-rt` — the online part of a gain-scheduled design, for an ECU.
//!
//! `#![no_std]`, no allocation, fixed-size arrays (const generics), generic
//! over `f32`/`f64` ([`Real`]); depends on no other workspace crate (only
//! `libm`).  The offline part (`lpvev-lpv`) designs vertex matrices; this
//! crate evaluates, once per sample:
//!
//! 1. [`weights`]: `η(θ)` from measured parameters (box/multilinear,
//!    `1/vx` two-vertex, chapter-3 chord polytope), same vertex order as
//!    `lpvev-lpv`'s `SchedulingMap`; out-of-range parameters are clipped;
//! 2. [`blend`]: `K(η) = Σ ηⱼ Kⱼ` and `L(η) = F(η)⁻¹ L̂(η)`;
//! 3. [`observer`], [`detector`], [`fault_detector`], [`controller`]: the step functions;
//!    [`discretise`]: the exact per-vertex discretisation of an observer at
//!    the ECU's sample period (for [`observer::Form::Discrete`]);
//!    [`feedthrough`]: the known-input part `D(η)u` of a measurement (the
//!    lateral acceleration), removed before any observer step;
//!    [`kinematic`]: the kinematic blend of a sideslip estimate with the
//!    measured lateral acceleration and yaw rate, after the observer step;
//!    [`roll_gravity`]: the roll-gravity correction of that acceleration
//!    from a measured roll rate; [`gnss`]: the kinematic sideslip anchored
//!    to a GNSS receiver's lateral velocity, fused at its measurement time.
//!
//! **No panics on finite inputs.** Every fallible call returns
//! `Result<_, `[`RtError`]`>`; a call that fails leaves its state exactly as
//! it was (so the state stays finite).  Constructors validate their data.
//!
//! ```
//! use lpvev_rt::{weights::InverseSpeedWeights, controller::Feedback};
//! let map = InverseSpeedWeights::new(5.0_f64, 30.0).unwrap();
//! let eta = map.weights(12.0).unwrap();
//! let k = Feedback::new([[[-1.0, -2.0]], [[-3.0, -4.0]]], [-0.5], [0.5]).unwrap();
//! let c = k.step(&eta, &[0.1, 0.0]).unwrap();
//! assert!(c.u[0] < 0.0 && !c.saturated);
//! ```
#![no_std]
#![forbid(unsafe_code)]
// Index loops read like the matrix formulas they implement.
#![allow(clippy::needless_range_loop)]

pub mod allocation;
pub mod blend;
pub mod controller;
pub mod detector;
pub mod discretise;
pub mod error;
pub mod fault_detector;
pub mod feedthrough;
pub mod gnss;
pub mod kinematic;
pub mod observer;
pub mod output_feedback;
pub mod real;
pub mod roll_gravity;
pub mod sliding_mode;
pub mod weights;
pub mod wheel_force;

pub use blend::Mat;
pub use error::RtError;
pub use real::Real;
