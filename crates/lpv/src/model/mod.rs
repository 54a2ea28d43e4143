//! Design models of chapter 1 built from physical parameters (spec ch. 1
//! §4.1–§4.2): the adaptive-cruise-control longitudinal model and the
//! two-degree-of-freedom bicycle model, as polytopic systems.
//!
//! The parameter structs are deliberately small and local: they carry only
//! what the linear design models need.  Values the book does not give are
//! the `[ASSUMPTION]` defaults of spec §6.

pub mod acc;
pub mod bicycle;

pub use acc::AccParams;
pub use bicycle::{BicycleMatrices, BicycleParams};

use crate::error::LpvError;

/// Errors unless `value` is finite and > 0.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<(), LpvError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(LpvError::Parameter {
            field,
            value,
            reason: "must be finite and > 0",
        })
    }
}
