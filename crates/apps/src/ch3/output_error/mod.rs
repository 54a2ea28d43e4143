//! Output-error identification of the single-track model (3.2) on any
//! recorded log (docs/theory/ch3.md#output-error): the chapter-3 Steps
//! 1–3 generalised to a log of measured speed, road-wheel angle, yaw rate
//! and (optionally) lateral acceleration and sideslip (the book's Step 2
//! fits the sideslip of a navigation system and the yaw rate).
//!
//! Unknowns `φ = (ln c_f, ln c_r[, ln I_z][, ln σ])` (positivity by the
//! logarithm) and the linear parameters `ξ` (the initial state of each
//! usable segment, and the named sensor offsets `b_δ`, `b_r`, `b_a`).  The
//! model is discretised exactly on the log's own sample times
//! ([`model`]), `ξ` is projected out for each `φ` ([`fit`]), and
//!
//! ```text
//!   J(φ) = w_r Σ_k (r_m,k − r̂_k)² + w_a Σ_k (a_m,k − â_k)² + w_β Σ_k (β_m,k − β̂_k)²,   w = 1/σ̂²
//! ```
//!
//! is minimised by Levenberg–Marquardt ([`lm`]) from three starts; the
//! weights are first the model-free second-difference noise estimates,
//! then the residual variances of that fit (one re-weighted fit).  The 95 %
//! intervals come from the Gauss–Newton covariance `s² (JᵀJ)⁻¹` of all
//! parameters (white residuals assumed), and from the Newey–West sandwich
//! (residual autocorrelation allowed) as a second, robust interval.

pub mod fit;
pub mod kinematic;
pub mod lm;
pub mod model;
pub mod stats;
#[cfg(test)]
mod tests;

mod run;

pub use model::Physical;
pub use run::{identify, predict};

/// A log in SI units.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Record {
    /// Time `[s]`, strictly increasing.
    pub t: Vec<f64>,
    /// Longitudinal speed [m/s].
    pub vx: Vec<f64>,
    /// Road-wheel angle `[rad]` as measured (a steering offset is a parameter).
    pub delta: Vec<f64>,
    /// Measured yaw rate [rad/s].
    pub r: Vec<f64>,
    /// Measured lateral acceleration [m/s²] (gravity from roll removed), if any.
    pub ay: Option<Vec<f64>>,
    /// Measured sideslip `[rad]` at the centre of gravity, if any (a
    /// navigation system's, as in the book's Step 1).
    pub beta: Option<Vec<f64>>,
}

/// What is known of the vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Known {
    /// Mass `[kg]`.
    pub m: f64,
    /// CG to front axle `[m]`.
    pub lf: f64,
    /// CG to rear axle `[m]`.
    pub lr: f64,
    /// Yaw inertia [kg·m²], identified when `None`.
    pub iz: Option<f64>,
}

/// The tyre relaxation of the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Relaxation {
    /// None: the book's model (3.2).
    None,
    /// A known relaxation length `[m]`.
    Known(f64),
    /// The relaxation length is a parameter.
    Fit,
}

/// Which sensor offsets are parameters.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Offsets {
    /// A constant yaw-rate offset `b_r` (gyro bias).
    pub yaw_rate: bool,
    /// A constant lateral-acceleration offset `b_a`.
    pub lateral_acceleration: bool,
    /// A constant road-wheel-angle offset `b_δ` (the model's input is `δ_m − b_δ`).
    pub steering: bool,
}

/// Options of [`identify`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// The tyre relaxation.
    pub relaxation: Relaxation,
    /// The sensor offsets.
    pub offsets: Offsets,
    /// Rows with a lower speed are not used [m/s].
    pub v_min: f64,
    /// Shortest usable segment `[s]`.
    pub min_segment: f64,
    /// Least total usable time `[s]`.
    pub min_duration: f64,
    /// Least RMS deviation of the road-wheel angle from its mean `[rad]`.
    pub min_steer_rms: f64,
    /// Largest accepted standard error of `ln c_f`, `ln c_r`, `ln I_z`
    /// (relative standard error).
    pub max_relative_se: f64,
    /// The sideslip's noise standard deviation `[rad]` behind its weight,
    /// fixed (e.g. the navigation system's stated accuracy); `None`: from
    /// the data like the other outputs.  A nearly noise-free sideslip
    /// otherwise weighs only the model's own error and dominates the fit
    /// (docs/theory/ch3.md#output-error-sideslip).
    pub sideslip_noise: Option<f64>,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            relaxation: Relaxation::None,
            offsets: Offsets::default(),
            v_min: 3.0,
            min_segment: 2.0,
            min_duration: 10.0,
            min_steer_rms: 1e-3,
            max_relative_se: 0.25,
            sideslip_noise: None,
        }
    }
}

/// One identified parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// Name (`cf`, `cr`, `iz`, `relaxation_length`, `yaw_rate_offset`,
    /// `lateral_acceleration_offset`, `steering_offset`).
    pub name: String,
    /// SI unit.
    pub unit: &'static str,
    /// Value.
    pub value: f64,
    /// Standard error (white residuals; for a log parameter, of the value
    /// to first order).
    pub std_error: f64,
    /// 95 % interval, white residuals.
    pub ci95: (f64, f64),
    /// 95 % interval, Newey–West (autocorrelated residuals).
    pub ci95_robust: (f64, f64),
}

/// Measured against predicted outputs on one log.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Prediction {
    /// Time of each used row `[s]`.
    pub t: Vec<f64>,
    /// Measured yaw rate (offset removed) [rad/s].
    pub r_meas: Vec<f64>,
    /// Predicted yaw rate [rad/s].
    pub r_pred: Vec<f64>,
    /// Measured lateral acceleration (offset removed) [m/s²].
    pub ay_meas: Option<Vec<f64>>,
    /// Predicted lateral acceleration [m/s²].
    pub ay_pred: Option<Vec<f64>>,
    /// RMS yaw-rate error [rad/s].
    pub r_rms: f64,
    /// Yaw-rate fit (1 − ‖e‖/‖y − ȳ‖).
    pub r_fit: f64,
    /// RMS lateral-acceleration error [m/s²].
    pub ay_rms: Option<f64>,
    /// Lateral-acceleration fit.
    pub ay_fit: Option<f64>,
    /// Measured sideslip `[rad]`.
    pub beta_meas: Option<Vec<f64>>,
    /// Predicted sideslip `[rad]`.
    pub beta_pred: Option<Vec<f64>>,
    /// RMS sideslip error `[rad]`.
    pub beta_rms: Option<f64>,
    /// Sideslip fit.
    pub beta_fit: Option<f64>,
    /// The usable segments (row ranges).
    pub segments: Vec<std::ops::Range<usize>>,
}

/// The identification.
#[derive(Clone, Debug, PartialEq)]
pub struct Identification {
    /// The model at the estimate.
    pub physical: Physical,
    /// The estimates with their intervals.
    pub estimates: Vec<Estimate>,
    /// `(b_δ, b_r, b_a)` (0 when not a parameter).
    pub offsets: (f64, f64, f64),
    /// Noise standard deviations `(r, a_y)` behind the weights.
    pub noise_std: (f64, Option<f64>),
    /// Noise standard deviation of the sideslip behind its weight `[rad]`.
    pub beta_noise_std: Option<f64>,
    /// `s² = ‖e‖²/(rows − parameters)` (≈ 1 when the weights are right).
    pub s2: f64,
    /// Bartlett lag of the Newey–West interval (samples).
    pub nw_lag: usize,
    /// Lag-1 autocorrelation of the yaw-rate residual.
    pub residual_autocorrelation: f64,
    /// Residual rows and parameters (nonlinear + linear).
    pub rows: usize,
    /// Number of parameters.
    pub parameters: usize,
    /// Weighted cost of each start (final fit last).
    pub start_costs: Vec<f64>,
    /// LM iterations of the final fit.
    pub iterations: usize,
    /// Measured against predicted on the identification log.
    pub prediction: Prediction,
    /// The kinematic scale and offset of the lateral acceleration
    /// ([`kinematic::kinematic_fit`], the identified offsets subtracted
    /// first); `None` without a lateral acceleration or without cornering.
    pub kinematic: Option<kinematic::KinematicFit>,
}

/// Why a log cannot be identified.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IdentError {
    /// Too little of the log is fast enough.
    #[error("speed too low: {usable:.1} s of the {total:.1} s log lie in segments of at least {min_segment} s with vx ≥ {v_min} m/s (the highest speed is {v_max:.2} m/s); at least {min_duration} s are needed")]
    SpeedTooLow {
        /// Usable time `[s]`.
        usable: f64,
        /// Log duration `[s]`.
        total: f64,
        /// The speed threshold [m/s].
        v_min: f64,
        /// The highest speed of the log [m/s].
        v_max: f64,
        /// Shortest segment `[s]`.
        min_segment: f64,
        /// Least usable time `[s]`.
        min_duration: f64,
    },
    /// The log does not determine the parameters.
    #[error("too little excitation: {0}")]
    TooLittleExcitation(String),
    /// The model could not be evaluated (non-finite values).
    #[error("the model could not be fitted: {0}")]
    Failed(String),
}
