//! Design models of chapter 1 built from physical parameters
//! (docs/theory/ch1.md#models): the adaptive-cruise-control longitudinal model and the
//! two-degree-of-freedom bicycle model, as polytopic systems.
//!
//! The parameter structs are deliberately small and local: they carry only
//! what the linear design models need.  Values the book does not give are
//! the `[ASSUMPTION]` defaults of docs/theory/ch1.md#defaults.

//!
//! The design models of chapters 4–7, built once here from plain numbers
//! (the applications and the command line derive them from a vehicle's
//! parameters):
//!
//! | module | chapter, recipe | model |
//! |---|---|---|
//! | [`measurement`] | 1–3, the observers | the measured outputs and their map on the bicycle state |
//! | [`fault_detector`] | 4, `fault_detector` | bicycle with stiffness and weight uncertainty, `DetectorModel::for_vehicle` |
//! | [`differential_steering`] | 5, `output_feedback` | differential-steering yaw model, polytope in `1/vx` |
//! | [`path_following`] | 6, `delayed_feedback` | path-following error model at any speed |
//! | [`yaw_moment`] | 7, `input_constrained` | bicycle with mass, inertia and stiffness uncertainty (Table 7.1) |
//!
//! Where a model becomes a synthesis plant type, the constructor
//! (`design_plant`, `plant`) is defined next to that type in `synthesis`, so
//! that `synthesis` depends on `model` and not the other way round.

pub mod acc;
pub mod bicycle;
pub mod differential_steering;
pub mod disturbance;
pub mod fault_detector;
pub mod measurement;
pub mod path_following;
pub mod yaw_moment;

pub use acc::AccParams;
pub use bicycle::{BicycleMatrices, BicycleParams};
pub use differential_steering::DifferentialSteeringParams;
pub use disturbance::DisturbanceModel;
pub use fault_detector::{DetectorModel, DetectorVertex, FrozenPoint};
pub use measurement::{MeasuredOutput, Measurement, MeasurementSet, OutputMap, UnknownMeasurement};
pub use path_following::{PathFollowingFactors, PathFollowingParams};
pub use yaw_moment::DesignData;

use crate::error::LpvError;

/// Errors unless `value` is finite and ≥ 0.
pub(crate) fn nonnegative(field: &'static str, value: f64) -> Result<(), LpvError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(LpvError::Parameter {
            field,
            value,
            reason: "must be finite and ≥ 0",
        })
    }
}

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
