//! Errors of the vehicle crate, as values.

/// Everything that can go wrong when building or running a simulation.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum VehicleError {
    /// A parameter is out of its physical range or not finite.
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// Dotted path of the field, e.g. `tyre_front.cky`.
        field: String,
        /// The offending value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// The step size is too large for the fastest mode of the model.
    #[error("step h = {h} s is unstable for RK4: h·λmax = {h_lambda:.3} > 1.5 (λmax = {lambda_max:.1} 1/s from {source_mode})")]
    StepTooLarge {
        /// Requested step `[s]`.
        h: f64,
        /// Product h·λmax.
        h_lambda: f64,
        /// Fastest eigenvalue estimate [1/s].
        lambda_max: f64,
        /// Which mode set λmax.
        source_mode: &'static str,
    },
    /// A state or output became NaN or infinite.
    #[error("non-finite value in `{what}` at t = {t} s")]
    NonFinite {
        /// Simulation time `[s]`.
        t: f64,
        /// Which quantity.
        what: String,
    },
    /// The vehicle started to roll backwards (out of scope, R-23).
    #[error("vehicle reversing at t = {t} s (vx = {vx} m/s)")]
    Reverse {
        /// Simulation time `[s]`.
        t: f64,
        /// Longitudinal speed [m/s].
        vx: f64,
    },
    /// Manoeuvre or path data are inconsistent.
    #[error("invalid manoeuvre `{field}`: {reason}")]
    InvalidManoeuvre {
        /// Field name.
        field: &'static str,
        /// Explanation.
        reason: String,
    },
    /// Writing a log failed.
    #[error("log I/O error: {0}")]
    Io(String),
}

impl From<std::io::Error> for VehicleError {
    fn from(e: std::io::Error) -> Self {
        VehicleError::Io(e.to_string())
    }
}

/// Returns `Ok(value)` when `value` is finite and `lo <= value <= hi`.
pub(crate) fn check_range(
    field: &str,
    value: f64,
    lo: f64,
    hi: f64,
    reason: &'static str,
) -> Result<f64, VehicleError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(VehicleError::InvalidParameter {
            field: field.to_string(),
            value,
            reason,
        })
    }
}

/// Returns `Ok(value)` when `value` is finite and strictly positive.
pub(crate) fn check_positive(field: &str, value: f64) -> Result<f64, VehicleError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(VehicleError::InvalidParameter {
            field: field.to_string(),
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Returns `Ok(value)` when `value` is finite and non-negative.
pub(crate) fn check_nonneg(field: &str, value: f64) -> Result<f64, VehicleError> {
    check_range(field, value, 0.0, f64::INFINITY, "must be finite and >= 0")
}
