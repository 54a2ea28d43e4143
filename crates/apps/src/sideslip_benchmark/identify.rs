//! The design model from one log (docs/theory/sideslip_benchmark.md#identify):
//! the output-error identification of the single-track model (3.2)
//! ([`crate::ch3::output_error::identify`]: no tyre relaxation, yaw-rate
//! and lateral-acceleration offsets as parameters) from the measured speed,
//! road-wheel angle, yaw rate and lateral acceleration.  `m`, `l_f`, `l_r`
//! are known; `c_f`, `c_r`, `I_z` and the offsets are identified.  The true
//! sideslip of the log is not used.

use lpvev_lpv::model::BicycleParams;

use super::logs::BenchLog;
use crate::ch3::output_error::{
    identify, Identification, Known, Offsets, Record, Relaxation, Settings,
};
use crate::error::AppError;

/// The identified design model and the sensor offsets it found.
#[derive(Clone, Debug, PartialEq)]
pub struct IdentifiedModel {
    /// The log it was identified on.
    pub log: String,
    /// `(m, I_z, l_f, l_r, c_f, c_r)`: `m`, `l_f`, `l_r` known, the rest identified.
    pub params: BicycleParams,
    /// Identified yaw-rate offset `b_r` [rad/s].
    pub yaw_rate_offset: f64,
    /// Identified lateral-acceleration offset `b_a` [m/s²].
    pub lateral_acceleration_offset: f64,
    /// Fit of the yaw rate and the lateral acceleration on the
    /// identification log (1 − ‖e‖/‖y − ȳ‖).
    pub fit: (f64, f64),
    /// The accelerometer's reading per unit of kinematic lateral
    /// acceleration, `s` in `a_y,m − b_a ≈ s v_x (r_m − b_r)` at low
    /// frequency ([`kinematic_scale`]): above 1 by about `g dφ/da_y` on a
    /// rolling body.
    pub kinematic_scale: f64,
}

/// Cut-off [Hz] of the zero-phase low-pass of [`kinematic_scale`].
pub const KINEMATIC_SCALE_CUTOFF_HZ: f64 = 0.2;

/// Zero-phase first-order low-pass (forward then backward, each
/// `x⁺ = x + (1 − e^{−2π f_c h})(u − x)`) of `u` sampled at `t`.
fn zero_phase_lowpass(t: &[f64], u: &[f64], fc: f64) -> Vec<f64> {
    let n = t.len().min(u.len());
    let gain = |k: usize| 1.0 - (-2.0 * std::f64::consts::PI * fc * (t[k] - t[k - 1]).abs()).exp();
    let mut y: Vec<f64> = u[..n].to_vec();
    for k in 1..n {
        y[k] = y[k - 1] + gain(k) * (u[k] - y[k - 1]);
    }
    for k in (1..n).rev() {
        y[k - 1] = y[k] + gain(k) * (y[k - 1] - y[k]);
    }
    y
}

/// The kinematic scale of the lateral acceleration on `log`
/// (docs/theory/kinematic_blend.md#scale): the least-squares `s` of
/// `LP(a_y,m − b_a) = s LP(v_x (r_m − b_r))` with the zero-phase low-pass
/// `LP` at [`KINEMATIC_SCALE_CUTOFF_HZ`].  Below the cut-off `v̇_y` is small
/// against `v_x r`, so `s` is the accelerometer's static gain, gravity
/// along the rolled axis included; the true sideslip is not used.  NaN
/// for a log without cornering.
pub fn kinematic_scale(log: &BenchLog, b_r: f64, b_a: f64) -> f64 {
    let fc = KINEMATIC_SCALE_CUTOFF_HZ;
    let ay: Vec<f64> = log.ay.iter().map(|a| a - b_a).collect();
    let vr: Vec<f64> = log
        .vx
        .iter()
        .zip(&log.r)
        .map(|(v, r)| v * (r - b_r))
        .collect();
    let (y, u) = (
        zero_phase_lowpass(&log.t, &ay, fc),
        zero_phase_lowpass(&log.t, &vr, fc),
    );
    let uu: f64 = u.iter().map(|x| x * x).sum();
    let yu: f64 = y.iter().zip(&u).map(|(a, b)| a * b).sum();
    if uu > 0.0 {
        yu / uu
    } else {
        f64::NAN
    }
}

/// The identification record of a log (no sideslip).
pub fn record(log: &BenchLog) -> Record {
    Record {
        t: log.t.clone(),
        vx: log.vx.clone(),
        delta: log.delta.clone(),
        r: log.r.clone(),
        ay: Some(log.ay.clone()),
    }
}

/// The identification settings: the book's model (3.2) without tyre
/// relaxation, yaw-rate and lateral-acceleration offsets fitted, every
/// other setting the default of [`Settings`].
pub fn settings() -> Settings {
    Settings {
        relaxation: Relaxation::None,
        offsets: Offsets {
            yaw_rate: true,
            lateral_acceleration: true,
            steering: false,
        },
        ..Settings::default()
    }
}

/// Identifies `(c_f, c_r, I_z)` and the offsets on `log` with the known
/// `m`, `l_f`, `l_r`.
pub fn identify_model(
    log: &BenchLog,
    m: f64,
    lf: f64,
    lr: f64,
) -> Result<IdentifiedModel, AppError> {
    let known = Known {
        m,
        lf,
        lr,
        iz: None,
    };
    let id: Identification = identify(&record(log), &known, &settings())
        .map_err(|e| AppError::Other(format!("identification on `{}`: {e}", log.name)))?;
    let ph = id.physical;
    let (b_r, b_a) = (id.offsets.1, id.offsets.2);
    Ok(IdentifiedModel {
        log: log.name.clone(),
        params: BicycleParams {
            m: ph.m,
            iz: ph.iz,
            lf: ph.lf,
            lr: ph.lr,
            cf: ph.cf,
            cr: ph.cr,
        },
        yaw_rate_offset: b_r,
        lateral_acceleration_offset: b_a,
        kinematic_scale: kinematic_scale(log, b_r, b_a),
        fit: (
            id.prediction.r_fit,
            id.prediction.ay_fit.unwrap_or(f64::NAN),
        ),
    })
}
