//! The kinematic blend of the three observer recipes (`observer`,
//! `sliding_mode_observer`, `finite_frequency_observer`): the `[recipe]`
//! key `kinematic_crossover`, its record `kinematic_blend` in a design
//! file, and the online decorator [`Kinematic`] that blends an observer's
//! sideslip estimate with the model-free kinematics through
//! `lpvev_rt::kinematic::KinematicBlend` (docs/theory/kinematic_blend.md#filter).
//!
//! | `[recipe]` key | meaning |
//! |---|---|
//! | `kinematic_crossover` | the crossover `k` [rad/s] (finite, > 0) of `v̇_y = a_y/s − v_x r + k (v_x β̂ₐ − v_y)`; needs `"lateral_acceleration"` in `measurements`; absent: no blend |
//! | `kinematic_scale` | the accelerometer's kinematic scale `s` (finite, > 0; default 1): its reading per unit of `v̇_y + v_x r`, `fit.lateral_acceleration_kinematic_scale` of `lpvev identify` (docs/theory/kinematic_blend.md#scale); needs `kinematic_crossover` |
//! | `roll_crossover` | the crossover `ω` [1/s] (finite, > 0) of the online roll-gravity correction of the accelerometer from a roll-rate gyro (`lpvev_rt::roll_gravity::RollGravity`, docs/theory/kinematic_blend.md#roll-online); needs `kinematic_crossover` and `roll_gradient` |
//! | `roll_gradient` | the roll gradient `K` [rad per m/s² of the reading] (finite) of that correction, `fit.roll_gradient_rad_per_mps2` of `lpvev identify`; needs `roll_crossover` |
//!
//! A blended design file carries `kinematic_blend = { crossover_radps,
//! v_min_mps }` (and `accelerometer_scale` unless it is 1, `roll_gravity =
//! { crossover_radps, gradient_rad_per_mps2 }` with the roll correction)
//! beside the recipe's data, the speed floor being the
//! design's lowest scheduled speed (docs/theory/kinematic_blend.md#settings);
//! a design without the key has none and runs as before.  `export` of a
//! chapter-1 or chapter-3 observer appends the blend (with its roll
//! correction and GNSS anchor) to the header ([`c_blend`]) and the module
//! ([`rs_blend`]), and so does that of a
//! two-output sliding-mode observer (the only kind a blend can have: it
//! measures the lateral acceleration; [`refuse_export`] otherwise).
//!
//! Online, each interval `[t_k, t_k + h)` steps the blend with the inner
//! observer's `β̂ₐ(t_k)` (its estimate before its own step, held over the
//! interval like the measured `a_y`, `r` and `v_x`), then the inner
//! observer; the estimate is `[v_y / max(v_x, v_min), r̂]` with the speed
//! of the last interval and the inner observer's `r̂`.  A step that fails
//! (in the blend or in the observer) leaves both states unchanged.  Before
//! the first step the estimate is the inner observer's; the blend starts
//! from its `β̂` at the first speed.
//!
//! With `roll_gravity`, each interval first replaces the accelerometer's
//! reading `a_m` by `(a_m − g sin φ̂)/cos φ̂` at the roll estimate reached
//! so far, for the blend and the inner observer alike, and after both
//! steps the roll filter takes its own step with `a_m` and the measured
//! roll rate `p_m` held over the interval (level, bias 0, at the start).
//! A missing roll rate is [`RtError::NonFinite`].

use std::path::Path;

use lpvev_lpv::model::{Measurement, MeasurementSet};
use lpvev_rt::kinematic::KinematicBlend;
use lpvev_rt::roll_gravity::RollGravity;
use lpvev_rt::RtError;
use serde::{Deserialize, Serialize};

use crate::error::CliError;
use crate::recipe::design_file::NX;
use crate::recipe::gnss::{self, Fusion, GnssJson};
use crate::recipe::measurements::{Sensed, MAX_OUTPUTS};
use crate::recipe::sideslip::SideslipObserver;
use crate::spec::SpecError;

/// The spec field of the crossover.
pub const FIELD: &str = "recipe.kinematic_crossover";

/// The crossover `k` [rad/s] of a recipe's `kinematic_crossover` with its
/// measurement set (`None`: no blend).  Errors name [`FIELD`] and the
/// value: a non-finite or non-positive `k`, or a set without the lateral
/// acceleration the blend integrates.
pub fn crossover(k: Option<f64>, set: &MeasurementSet) -> Result<Option<f64>, SpecError> {
    let Some(k) = k else {
        return Ok(None);
    };
    if !(k.is_finite() && k > 0.0) {
        return Err(SpecError::field(
            FIELD,
            format!("{k}"),
            "must be a finite crossover > 0 in rad/s",
        ));
    }
    if !set
        .outputs()
        .iter()
        .any(|o| o.quantity == Measurement::LateralAcceleration)
    {
        return Err(SpecError::field(
            FIELD,
            format!("{k}"),
            "the kinematic blend integrates the measured lateral acceleration \
             (v̇_y = a_y − v_x r): add \"lateral_acceleration\" to recipe.measurements, \
             or remove kinematic_crossover",
        ));
    }
    Ok(Some(k))
}

/// The spec field of the accelerometer's kinematic scale.
pub const SCALE_FIELD: &str = "recipe.kinematic_scale";

/// The blend of a spec: its crossover, the accelerometer's kinematic
/// scale and the online roll-gravity correction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlendSettings {
    /// The crossover `k` [rad/s].
    pub crossover: f64,
    /// The accelerometer's kinematic scale `s` (1: a reading of
    /// `v̇_y + v_x r`).
    pub scale: f64,
    /// The roll-gravity correction of the reading (`None`: none).
    pub roll: Option<RollJson>,
    /// The GNSS anchor ([`crate::recipe::gnss`]; `None`: none).
    pub gnss: Option<GnssJson>,
}

/// The keys of a recipe's kinematic blend, as its `[recipe]` table has
/// them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BlendKeys {
    /// `kinematic_crossover`.
    pub crossover: Option<f64>,
    /// `kinematic_scale`.
    pub scale: Option<f64>,
    /// `roll_crossover`.
    pub roll_crossover: Option<f64>,
    /// `roll_gradient`.
    pub roll_gradient: Option<f64>,
    /// `gnss_crossover`.
    pub gnss_crossover: Option<f64>,
    /// `gnss_timeout`.
    pub gnss_timeout: Option<f64>,
}

/// The spec fields of the roll-gravity correction.
pub const ROLL_FIELDS: [&str; 2] = ["recipe.roll_crossover", "recipe.roll_gradient"];

/// The roll-gravity correction of `roll_crossover` and `roll_gradient`
/// (`None`: neither given): both or neither, the crossover finite and
/// > 0, the gradient finite; only with a blend (`blended`).
fn roll(keys: &BlendKeys, blended: bool) -> Result<Option<RollJson>, SpecError> {
    let (w, k) = match (keys.roll_crossover, keys.roll_gradient) {
        (None, None) => return Ok(None),
        (Some(w), Some(k)) => (w, k),
        (Some(w), None) => return Err(SpecError::field(
            ROLL_FIELDS[0],
            format!("{w}"),
            "the roll-gravity correction needs the roll gradient too: add recipe.roll_gradient \
                 (rad per m/s² of the reading, fit.roll_gradient_rad_per_mps2 of lpvev identify)",
        )),
        (None, Some(k)) => {
            return Err(SpecError::field(
                ROLL_FIELDS[1],
                format!("{k}"),
                "the roll-gravity correction needs its crossover too: add recipe.roll_crossover \
                 (1/s, e.g. 0.5)",
            ))
        }
    };
    if !blended {
        return Err(SpecError::field(
            ROLL_FIELDS[0],
            format!("{w}"),
            "the roll-gravity correction belongs to the kinematic blend: set \
             recipe.kinematic_crossover too, or remove roll_crossover and roll_gradient",
        ));
    }
    if !(w.is_finite() && w > 0.0) {
        return Err(SpecError::field(
            ROLL_FIELDS[0],
            format!("{w}"),
            "must be a finite crossover > 0 in 1/s",
        ));
    }
    if !k.is_finite() {
        return Err(SpecError::field(
            ROLL_FIELDS[1],
            format!("{k}"),
            "must be a finite roll gradient in rad per m/s²",
        ));
    }
    Ok(Some(RollJson {
        crossover_radps: w,
        gradient_rad_per_mps2: k,
    }))
}

/// The blend of a recipe's keys with its measurement set (`None`: no
/// blend): [`crossover`], then the scale, finite and > 0, default 1, and
/// the roll-gravity correction, only with a crossover.  Errors name the
/// field and the value.
pub fn settings(keys: BlendKeys, set: &MeasurementSet) -> Result<Option<BlendSettings>, SpecError> {
    let k = crossover(keys.crossover, set)?;
    let roll = roll(&keys, k.is_some())?;
    let gnss = gnss::settings(keys.gnss_crossover, keys.gnss_timeout, k.is_some())?;
    match (k, keys.scale) {
        (None, None) => Ok(None),
        (None, Some(s)) => Err(SpecError::field(
            SCALE_FIELD,
            format!("{s}"),
            "the accelerometer's kinematic scale belongs to the kinematic blend: set              recipe.kinematic_crossover too, or remove kinematic_scale",
        )),
        (Some(crossover), s) => {
            let scale = s.unwrap_or(1.0);
            if !(scale.is_finite() && scale > 0.0) {
                return Err(SpecError::field(
                    SCALE_FIELD,
                    format!("{scale}"),
                    "must be a finite scale > 0 (the accelerometer's reading per unit of                      v̇_y + v_x r, e.g. fit.lateral_acceleration_kinematic_scale of lpvev identify)",
                ));
            }
            Ok(Some(BlendSettings {
                crossover,
                scale,
                roll,
                gnss,
            }))
        }
    }
}

fn one() -> f64 {
    1.0
}

fn is_one(x: &f64) -> bool {
    *x == 1.0
}

/// `kinematic_blend` of a design file: the blend's crossover, speed
/// floor and accelerometer scale.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BlendJson {
    /// The crossover `k` [rad/s] (finite, > 0).
    pub crossover_radps: f64,
    /// The lowest speed the kinematics use [m/s] (finite, > 0): the
    /// design's lowest scheduled speed.
    pub v_min_mps: f64,
    /// The accelerometer's kinematic scale `s` (finite, > 0; absent: 1).
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub accelerometer_scale: f64,
    /// The online roll-gravity correction of the reading (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_gravity: Option<RollJson>,
    /// The GNSS anchor (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gnss: Option<GnssJson>,
}

/// `kinematic_blend.roll_gravity` of a design file: the roll filter's
/// crossover and roll gradient (`lpvev_rt::roll_gravity::RollGravity`).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RollJson {
    /// The crossover `ω` [1/s] (finite, > 0).
    pub crossover_radps: f64,
    /// The roll gradient `K` [rad per m/s² of the reading] (finite).
    pub gradient_rad_per_mps2: f64,
}

impl RollJson {
    /// The runtime filter, level and with bias 0 (gravity
    /// [`crate::lateral_acceleration::G`]).
    pub fn filter(&self) -> Result<RollGravity<f64>, RtError> {
        RollGravity::new(
            self.crossover_radps,
            self.gradient_rad_per_mps2,
            crate::lateral_acceleration::G,
            0.0,
        )
    }
}

impl BlendJson {
    /// The record of a design with the blend `b` scheduled from `v_min`
    /// (`None` without a blend).
    pub fn of(b: Option<BlendSettings>, v_min: f64) -> Option<BlendJson> {
        b.map(|b| BlendJson {
            crossover_radps: b.crossover,
            v_min_mps: v_min,
            accelerometer_scale: b.scale,
            roll_gravity: b.roll,
            gnss: b.gnss,
        })
    }

    /// The numbers and the design's outputs (a blend needs the lateral
    /// acceleration); the message names the field and the value.
    pub fn check(&self, outputs: &[Measurement]) -> Result<(), String> {
        for (name, x) in [
            ("crossover_radps", self.crossover_radps),
            ("v_min_mps", self.v_min_mps),
            ("accelerometer_scale", self.accelerometer_scale),
        ] {
            if !(x.is_finite() && x > 0.0) {
                return Err(format!(
                    "field `kinematic_blend.{name}` = {x}: must be finite and > 0"
                ));
            }
        }
        if let Some(r) = &self.roll_gravity {
            if !(r.crossover_radps.is_finite() && r.crossover_radps > 0.0) {
                return Err(format!(
                    "field `kinematic_blend.roll_gravity.crossover_radps` = {}: must be finite and > 0",
                    r.crossover_radps
                ));
            }
            if !r.gradient_rad_per_mps2.is_finite() {
                return Err(format!(
                    "field `kinematic_blend.roll_gravity.gradient_rad_per_mps2` = {}: must be finite",
                    r.gradient_rad_per_mps2
                ));
            }
        }
        if let Some(g) = &self.gnss {
            g.check()?;
        }
        if !outputs.contains(&Measurement::LateralAcceleration) {
            return Err(
                "field `kinematic_blend`: the design does not measure the lateral acceleration \
                 the blend integrates (no \"ay_meas_mps2\" in `outputs`)"
                    .into(),
            );
        }
        Ok(())
    }
}

/// The refusal of `export` for a blended sliding-mode observer at
/// `design` whose exported step does not take the lateral acceleration
/// the blend integrates.
pub fn refuse_export(design: &Path) -> CliError {
    CliError::Input {
        path: design.to_path_buf(),
        message: "field `kinematic_blend`: the design blends the sliding-mode observer with the \
                  kinematics (recipe.kinematic_crossover), but its outputs are not the yaw rate \
                  and the lateral acceleration the exported two-output step takes; design again \
                  with measurements = [\"yaw_rate\", \"lateral_acceleration\"] to export; \
                  nothing written"
            .into(),
    }
}

/// The runtime block of a blend: the kinematic blend, or with a GNSS
/// anchor the fusion (whose silent steps are the blend's).
#[derive(Clone, Debug)]
// One per observer; inline, so that the copy each step takes (an error
// leaves every state unchanged) needs no allocation.
#[allow(clippy::large_enum_variant)]
enum Runtime {
    Blend(KinematicBlend<f64>),
    Gnss(Fusion),
}

impl Runtime {
    /// The block of `record`, from the sideslip `beta0` at the speed `vx0`.
    fn new(record: &BlendJson, beta0: f64, vx0: f64) -> Result<Runtime, RtError> {
        let (k, v_min, s) = (
            record.crossover_radps,
            record.v_min_mps,
            record.accelerometer_scale,
        );
        Ok(match &record.gnss {
            Some(g) => Runtime::Gnss(g.fusion((k, v_min, s), beta0, vx0)?),
            None => Runtime::Blend(KinematicBlend::new(k, v_min, beta0, vx0)?.with_scale(s)?),
        })
    }

    /// The sample `y.gnss` fused (with a receiver), then the step over
    /// `h`; returns the sideslip at `vx`.
    fn advance(
        &mut self,
        anchor: f64,
        ay: f64,
        y: &Sensed,
        vx: f64,
        h: f64,
    ) -> Result<f64, RtError> {
        match self {
            Runtime::Blend(b) => {
                b.step(anchor, ay, y.r, vx, h)?;
                b.sideslip(vx)
            }
            Runtime::Gnss(f) => {
                if let Some(g) = y.gnss {
                    f.fuse(g.lateral_velocity, g.age)?;
                }
                f.step(anchor, ay, y.r, vx, h)?;
                f.sideslip(vx)
            }
        }
    }
}

/// The blend of a [`Kinematic`] observer: its settings and, once stepped,
/// its state and sideslip.
#[derive(Clone, Debug)]
struct Blend {
    record: BlendJson,
    /// The runtime block and its `β̂ = v_y / max(v_x, v_min)` at the last
    /// speed (`None` before the first step).
    state: Option<(Runtime, f64)>,
    /// The roll filter of `record.roll_gravity` (`None` before the first
    /// step).
    roll: Option<RollGravity<f64>>,
}

/// A sideslip observer, blended with the kinematics when its design has a
/// `kinematic_blend` (module doc); without one it is the inner observer.
#[derive(Clone, Debug)]
pub struct Kinematic<O> {
    inner: O,
    blend: Option<Blend>,
}

impl<O: SideslipObserver> Kinematic<O> {
    /// `inner`, blended with `record` when there is one.
    pub fn new(inner: O, record: Option<BlendJson>) -> Self {
        Kinematic {
            inner,
            blend: record.map(|record| Blend {
                record,
                state: None,
                roll: None,
            }),
        }
    }

    /// The inner observer.
    pub fn inner(&self) -> &O {
        &self.inner
    }

    /// The roll filter as the next step will use it (`None` without a
    /// roll correction).
    fn roll_filter(&self) -> Option<Result<RollGravity<f64>, RtError>> {
        let b = self.blend.as_ref()?;
        let record = b.record.roll_gravity?;
        Some(b.roll.map_or_else(|| record.filter(), Ok))
    }
}

impl<O: SideslipObserver> SideslipObserver for Kinematic<O> {
    fn estimate(&self) -> [f64; NX] {
        let x = self.inner.estimate();
        match self.blend.as_ref().and_then(|b| b.state.as_ref()) {
            Some(&(_, beta)) => [beta, x[1]],
            None => x,
        }
    }

    fn outputs(&self) -> &[Measurement] {
        self.inner.outputs()
    }

    fn predicted(&self, vx: f64, mz: f64, delta: f64) -> Result<[f64; MAX_OUTPUTS], RtError> {
        self.inner.predicted(vx, mz, delta)
    }

    fn advance(
        &mut self,
        vx: f64,
        mz: f64,
        delta: f64,
        y: &Sensed,
        h: f64,
    ) -> Result<([f64; MAX_OUTPUTS], f64), RtError> {
        if self.blend.is_none() {
            return self.inner.advance(vx, mz, delta, y, h);
        }
        // The blend and the roll filter are stepped on copies and kept
        // only when the inner step succeeds too: an error leaves every
        // state unchanged.
        let reading = y.ay.ok_or(RtError::NonFinite)?;
        let (roll, ay) = match self.roll_filter() {
            Some(f) => {
                let mut f = f?;
                let ay = f.corrected(reading)?;
                f.step(reading, y.p.ok_or(RtError::NonFinite)?, h)?;
                (Some(f), ay)
            }
            None => (None, reading),
        };
        let anchor = self.inner.estimate()[0];
        let Some(b) = &mut self.blend else {
            return Err(RtError::InvalidData);
        };
        let mut kb = match &b.state {
            Some((kb, _)) => kb.clone(),
            None => Runtime::new(&b.record, anchor, vx)?,
        };
        let beta = kb.advance(anchor, ay, y, vx, h)?;
        let sensed = Sensed { ay: Some(ay), ..*y };
        let out = self.inner.advance(vx, mz, delta, &sensed, h)?;
        b.state = Some((kb, beta));
        b.roll = roll;
        Ok(out)
    }

    fn needs_roll_rate(&self) -> bool {
        self.blend
            .as_ref()
            .is_some_and(|b| b.record.roll_gravity.is_some())
    }

    fn uses_gnss(&self) -> bool {
        self.blend.as_ref().is_some_and(|b| b.record.gnss.is_some())
    }

    fn gnss_fresh(&self) -> bool {
        matches!(
            self.blend.as_ref().and_then(|b| b.state.as_ref()),
            Some((Runtime::Gnss(f), _)) if f.is_fresh()
        )
    }

    fn corrected_ay(&self, reading: f64) -> Option<f64> {
        self.roll_filter()?.and_then(|f| f.corrected(reading)).ok()
    }

    fn anchor(&self) -> Option<f64> {
        self.blend.as_ref().map(|_| self.inner.estimate()[0])
    }
}

#[path = "kinematic_export.rs"]
mod export;
pub(crate) use export::c_gnss_step;
pub use export::{c_blend, rs_blend};

#[cfg(test)]
#[path = "kinematic_tests.rs"]
mod tests;

#[cfg(test)]
#[path = "roll_online_tests.rs"]
mod roll_tests;
