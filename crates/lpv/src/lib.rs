//! `lpvev-lpv`: state-space (LTI) and, later, polytopic LPV systems.
//!
//! [`lti`] holds the linear time-invariant toolkit every design recipe leans
//! on: validated [`lti::StateSpace`] models, frequency response, the H∞ norm
//! (Bruinsma & Steinbuch 1990, with a Hamiltonian bisection and a frequency
//! sweep as independent checks), the H2 norm and the continuous Lyapunov
//! equation.  [`linalg`] holds the dense factorisations faer keeps private
//! (the complex Schur form).

pub mod linalg;
pub mod lti;

pub use lti::{LtiError, StateSpace, TimeDomain};
