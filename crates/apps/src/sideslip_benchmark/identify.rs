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

/// Cumulative trapezoid integral of `u` sampled at `t` (0 at `t[0]`).
fn integral(t: &[f64], u: &[f64]) -> Vec<f64> {
    let n = t.len().min(u.len());
    let mut out = vec![0.0; n];
    for k in 1..n {
        out[k] = out[k - 1] + 0.5 * (t[k] - t[k - 1]) * (u[k] + u[k - 1]);
    }
    out
}

/// Least squares of `y ≈ Σᵢ θᵢ xᵢ` for three regressors (normal equations,
/// Cramer's rule); `None` for a singular system.
fn least_squares3(x: [&[f64]; 3], y: &[f64]) -> Option<[f64; 3]> {
    let mut g = [[0.0; 3]; 3];
    let mut b = [0.0; 3];
    for i in 0..3 {
        for j in 0..3 {
            g[i][j] = x[i].iter().zip(x[j]).map(|(a, c)| a * c).sum();
        }
        b[i] = x[i].iter().zip(y).map(|(a, c)| a * c).sum();
    }
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&g);
    let scale = g.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
    // NaN-safe: a NaN determinant is singular too.
    if d.abs().partial_cmp(&(1e-12 * scale.powi(3))) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    Some(core::array::from_fn(|k| {
        let mut m = g;
        for i in 0..3 {
            m[i][k] = b[i];
        }
        det(&m) / d
    }))
}

/// The kinematic scale of the lateral acceleration on `log`
/// (docs/theory/kinematic_blend.md#scale): with `A(t) = ∫(a_y,m − b_a)` and
/// `V(t) = ∫v_x (r_m − b_r)`, the least-squares `s` of
/// `A = s V + c t + d`.  The kinematics `a_y = v̇_y + v_x r` give
/// `A = s (v_y(t) − v_y(0) + V)` for a reading `s a_y`: `v_y` stays small
/// while `V` wanders far on a drive with cornering, and `c t` takes up what
/// is left of the offsets.  `s` is the accelerometer's static gain, gravity
/// along the rolled axis included; the true sideslip is not used.  NaN for
/// a log without cornering.
pub fn kinematic_scale(log: &BenchLog, b_r: f64, b_a: f64) -> f64 {
    let ay: Vec<f64> = log.ay.iter().map(|a| a - b_a).collect();
    let vr: Vec<f64> = log
        .vx
        .iter()
        .zip(&log.r)
        .map(|(v, r)| v * (r - b_r))
        .collect();
    let (a, v) = (integral(&log.t, &ay), integral(&log.t, &vr));
    let t0 = log.t.first().copied().unwrap_or(0.0);
    let t: Vec<f64> = log.t.iter().map(|x| x - t0).collect();
    let one = vec![1.0; t.len()];
    least_squares3([&v, &t, &one], &a).map_or(f64::NAN, |th| th[0])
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
