//! The design model from one log (docs/theory/sideslip_benchmark.md#identify):
//! the output-error identification of the single-track model (3.2)
//! ([`crate::ch3::output_error::identify`]: no tyre relaxation, yaw-rate
//! and lateral-acceleration offsets as parameters) from the measured speed,
//! road-wheel angle, yaw rate and lateral acceleration.  `m`, `l_f`, `l_r`
//! are known; `c_f`, `c_r`, `I_z` and the offsets are identified.  The true
//! sideslip of the log is not used; with [`Sideslip::Navigation`] the
//! navigation system's sideslip of the identification log is a fourth
//! output, as in the book's Step 2.

use lpvev_lpv::model::BicycleParams;

use super::logs::BenchLog;
use crate::ch3::output_error::kinematic::{roll_fit, RollFit};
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
    /// Fit of the navigation system's sideslip when the identification
    /// used it ([`Sideslip::Navigation`]).
    pub sideslip_fit: Option<f64>,
    /// The accelerometer's reading per unit of kinematic lateral
    /// acceleration (`crate::ch3::output_error::kinematic::kinematic_scale`):
    /// above 1 by about `g dφ/da_y` on a rolling body; NaN when it cannot be
    /// found.
    pub kinematic_scale: f64,
    /// The accelerometer's offset in the kinematic sense
    /// (`crate::ch3::output_error::kinematic::KinematicFit::offset`) [m/s²]:
    /// the offset the kinematic blend subtracts; the identified
    /// `lateral_acceleration_offset` when it cannot be found.
    pub kinematic_offset: f64,
    /// The roll per unit of the lateral reading and the roll-rate gyro's
    /// offset (`crate::ch3::output_error::kinematic::roll_fit`); `None`
    /// without cornering.
    pub roll: Option<RollFit>,
}

/// Whether the identification fits a measured sideslip.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Sideslip {
    /// No sideslip: the yaw rate and the lateral acceleration only.
    #[default]
    None,
    /// The navigation system's sideslip of the identification log
    /// ([`BenchLog::beta_nav`]), as the book's Step 2.
    Navigation,
}

/// The identification record of a log.
pub fn record(log: &BenchLog, sideslip: Sideslip) -> Record {
    Record {
        t: log.t.clone(),
        vx: log.vx.clone(),
        delta: log.delta.clone(),
        r: log.r.clone(),
        ay: Some(log.ay.clone()),
        beta: (sideslip == Sideslip::Navigation).then(|| log.beta_nav.clone()),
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
/// `m`, `l_f`, `l_r`, with or without its measured sideslip.
pub fn identify_model(
    log: &BenchLog,
    (m, lf, lr): (f64, f64, f64),
    sideslip: Sideslip,
) -> Result<IdentifiedModel, AppError> {
    let known = Known {
        m,
        lf,
        lr,
        iz: None,
    };
    let id: Identification = identify(&record(log, sideslip), &known, &settings())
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
        kinematic_scale: id.kinematic.map_or(f64::NAN, |k| k.scale),
        kinematic_offset: id.kinematic.map_or(b_a, |k| k.offset),
        roll: roll_fit(&log.t, &log.p, &log.ay),
        fit: (
            id.prediction.r_fit,
            id.prediction.ay_fit.unwrap_or(f64::NAN),
        ),
        sideslip_fit: id.prediction.beta_fit,
    })
}
