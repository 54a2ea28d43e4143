//! The measured outputs of the lateral observers and their output map on
//! the bicycle model (docs/theory/ch1.md#measurements).
//!
//! A [`MeasurementSet`] lists `p ≥ 1` distinct [`Measurement`]s, each with a
//! noise weight `wₖ ≥ 0`: the measurement is `y = C x + D u + diag(w) v`
//! with a unit noise vector `v ∈ ℝᵖ`.  For the bicycle state `x = [β, r]ᵀ`
//! with `ρ₁ = 1/vx`:
//!
//! ```text
//!   yaw rate              r    = [0, 1] x
//!   lateral acceleration  a_y  = vx (β̇ + r) = (F_yf + F_yr)/m
//!                              = −(C_f + C_r)/m β + (C_r l_r − C_f l_f) ρ₁/m r + C_f/m δ
//! ```
//!
//! so `C` and the steering feedthrough are affine in `ρ₁` (exact at the
//! vertices of every polytope with the premise `1/vx`); the yaw moment
//! `M_z` does not enter either output.

use std::fmt;
use std::str::FromStr;

use faer::Mat;

use crate::error::LpvError;

/// One measured quantity of the lateral observers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Measurement {
    /// The yaw rate `r` (rad/s), e.g. from the gyroscope.
    YawRate,
    /// The lateral acceleration `a_y = vx(β̇ + r)` (m/s²) at the centre of
    /// gravity, from the accelerometer.
    LateralAcceleration,
}

impl Measurement {
    /// Every measurement, in the order of [`Measurement::name`].
    pub const ALL: [Measurement; 2] = [Measurement::YawRate, Measurement::LateralAcceleration];

    /// The name used in specs and design files: `yaw_rate`, `lateral_acceleration`.
    pub fn name(self) -> &'static str {
        match self {
            Measurement::YawRate => "yaw_rate",
            Measurement::LateralAcceleration => "lateral_acceleration",
        }
    }

    /// The SI unit of the quantity.
    pub fn unit(self) -> &'static str {
        match self {
            Measurement::YawRate => "rad/s",
            Measurement::LateralAcceleration => "m/s²",
        }
    }
}

impl fmt::Display for Measurement {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A measurement name that is not one of [`Measurement::ALL`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown measurement `{0}` (expected one of `yaw_rate`, `lateral_acceleration`)")]
pub struct UnknownMeasurement(pub String);

impl FromStr for Measurement {
    type Err = UnknownMeasurement;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Measurement::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| UnknownMeasurement(s.to_owned()))
    }
}

/// One output of a [`MeasurementSet`]: the quantity and its noise weight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeasuredOutput {
    /// The quantity.
    pub quantity: Measurement,
    /// `wₖ ≥ 0`: the noise `wₖ vₖ` (in the quantity's unit) added to it.
    pub noise_weight: f64,
}

/// The ordered, non-empty list of distinct measured outputs of an observer.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasurementSet {
    outputs: Vec<MeasuredOutput>,
}

impl MeasurementSet {
    /// Errors unless `outputs` is non-empty, has no quantity twice and
    /// every noise weight is finite and `≥ 0`.
    pub fn new(outputs: Vec<MeasuredOutput>) -> Result<Self, LpvError> {
        if outputs.is_empty() {
            return Err(LpvError::Count {
                what: "measured outputs",
                got: 0,
                expected: 1,
            });
        }
        for (k, o) in outputs.iter().enumerate() {
            if !(o.noise_weight.is_finite() && o.noise_weight >= 0.0) {
                return Err(LpvError::Parameter {
                    field: "noise_weight",
                    value: o.noise_weight,
                    reason: "must be finite and ≥ 0",
                });
            }
            if outputs[..k].iter().any(|p| p.quantity == o.quantity) {
                return Err(LpvError::Unsupported {
                    what: "measured outputs",
                    reason: "a quantity is listed twice",
                });
            }
        }
        Ok(MeasurementSet { outputs })
    }

    /// The quantities `names` (spec names, [`Measurement::name`]) with the
    /// noise weights `weights` (one per name).
    pub fn from_names(names: &[&str], weights: &[f64]) -> Result<Self, LpvError> {
        if names.len() != weights.len() {
            return Err(LpvError::Count {
                what: "noise weights of the measured outputs",
                got: weights.len(),
                expected: names.len(),
            });
        }
        let outputs = names
            .iter()
            .zip(weights)
            .map(|(n, &w)| {
                let quantity = n
                    .parse::<Measurement>()
                    .map_err(|_| LpvError::Unsupported {
                        what: "measurement",
                        reason: "expected one of `yaw_rate`, `lateral_acceleration`",
                    })?;
                Ok(MeasuredOutput {
                    quantity,
                    noise_weight: w,
                })
            })
            .collect::<Result<Vec<_>, LpvError>>()?;
        MeasurementSet::new(outputs)
    }

    /// The yaw rate alone with noise weight `noise_weight` (the default set
    /// of every observer recipe).
    pub fn yaw_rate(noise_weight: f64) -> Result<Self, LpvError> {
        MeasurementSet::new(vec![MeasuredOutput {
            quantity: Measurement::YawRate,
            noise_weight,
        }])
    }

    /// The outputs, in the order of the rows of `C`.
    pub fn outputs(&self) -> &[MeasuredOutput] {
        &self.outputs
    }

    /// `p`, the number of outputs.
    pub fn len(&self) -> usize {
        self.outputs.len()
    }

    /// Always `false` (a set has at least one output).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Whether the set is the yaw rate alone.
    pub fn is_yaw_rate_only(&self) -> bool {
        self.outputs.len() == 1 && self.outputs[0].quantity == Measurement::YawRate
    }

    /// Whether some output has a positive noise weight (the noise vector
    /// `v` is then part of the disturbance).
    pub fn has_noise(&self) -> bool {
        self.outputs.iter().any(|o| o.noise_weight > 0.0)
    }

    /// `diag(w₁, …, w_p)`.
    pub fn noise_matrix(&self) -> Mat<f64> {
        let p = self.len();
        Mat::from_fn(p, p, |i, j| {
            if i == j {
                self.outputs[i].noise_weight
            } else {
                0.0
            }
        })
    }
}

/// The bicycle output map at one operating point: `y = C x + D_δ δ + D_M M_z`
/// (docs/theory/ch1.md#measurements).
#[derive(Clone, Debug, PartialEq)]
pub struct OutputMap {
    /// `C` (`p × 2`, states `β`, `r`).
    pub c: Mat<f64>,
    /// The steering-angle feedthrough `D_δ` (`p × 1`).
    pub d_delta: Mat<f64>,
    /// The yaw-moment feedthrough `D_M` (`p × 1`; zero for every output).
    pub d_mz: Mat<f64>,
}
