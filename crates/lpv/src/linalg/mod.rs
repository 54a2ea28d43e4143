//! Dense linear algebra that faer 0.24 does not expose publicly.

pub mod schur;

pub use schur::{schur_complex, ComplexSchur};
