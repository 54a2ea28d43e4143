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
//!
//! A blended design file carries `kinematic_blend = { crossover_radps,
//! v_min_mps }` (and `accelerometer_scale` unless it is 1) beside the
//! recipe's data, the speed floor being the
//! design's lowest scheduled speed (docs/theory/kinematic_blend.md#settings);
//! a design without the key has none and runs as before.  `export` of a
//! chapter-1 or chapter-3 observer appends the blend to the header
//! ([`c_blend`]) and the module ([`rs_blend`]), and so does that of a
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

use std::path::Path;

use lpvev_lpv::model::{Measurement, MeasurementSet};
use lpvev_rt::kinematic::KinematicBlend;
use lpvev_rt::RtError;
use serde::{Deserialize, Serialize};

use crate::error::CliError;
use crate::recipe::codegen::num;
use crate::recipe::design_file::NX;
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

/// The blend of a spec: its crossover and the accelerometer's kinematic
/// scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlendSettings {
    /// The crossover `k` [rad/s].
    pub crossover: f64,
    /// The accelerometer's kinematic scale `s` (1: a reading of
    /// `v̇_y + v_x r`).
    pub scale: f64,
}

/// The blend of a recipe's `kinematic_crossover` and `kinematic_scale`
/// with its measurement set (`None`: no blend): [`crossover`], then the
/// scale, finite and > 0, default 1, only with a crossover.  Errors name
/// the field and the value.
pub fn settings(
    k: Option<f64>,
    scale: Option<f64>,
    set: &MeasurementSet,
) -> Result<Option<BlendSettings>, SpecError> {
    let k = crossover(k, set)?;
    match (k, scale) {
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
            Ok(Some(BlendSettings { crossover, scale }))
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
}

impl BlendJson {
    /// The record of a design with the blend `b` scheduled from `v_min`
    /// (`None` without a blend).
    pub fn of(b: Option<BlendSettings>, v_min: f64) -> Option<BlendJson> {
        b.map(|b| BlendJson {
            crossover_radps: b.crossover,
            v_min_mps: v_min,
            accelerometer_scale: b.scale,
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

/// The kinematic blend in C (appended to an observer's header): the
/// constants `LPVEV_BLEND_K`, `LPVEV_BLEND_V_MIN` and the functions
/// `lpvev_blend_init`, `lpvev_blend_step` and `lpvev_blend_sideslip`, the
/// operations of `lpvev_rt::kinematic::KinematicBlend::{new, step,
/// sideslip}` in the same order.
pub fn c_blend(b: &BlendJson) -> String {
    format!(
        "/* Kinematic blend of the observer's sideslip (docs/theory/kinematic_blend.md#filter):\n   \
         vy' = ay - vx r + k (vx beta_a - vy), beta = vy / max(vx, LPVEV_BLEND_V_MIN), the observer's\n   \
         beta_a below the crossover k and the kinematics above it. Per step, first\n   \
         lpvev_blend_step with xhat[0] before lpvev_observer_step (held over h like y), then the\n   \
         observer step; the estimate is lpvev_blend_sideslip(vy, vx), r from xhat[1]. */\n\
         #define LPVEV_HAS_BLEND 1\n\
         static const double LPVEV_BLEND_K = {k};\n\
         static const double LPVEV_BLEND_V_MIN = {v};\n\
         /* The accelerometer's kinematic scale s: the step integrates ay / s. */\n\
         static const double LPVEV_BLEND_SCALE = {s};\n\n\
         static inline double lpvev_blend_speed(double vx) {{\n    \
         return vx > LPVEV_BLEND_V_MIN ? vx : LPVEV_BLEND_V_MIN;\n}}\n\n\
         /* The blend's state vy from the sideslip beta0 at the speed vx0 (e.g. xhat[0] at the first\n   \
         speed). Returns 0, or -1 (vy untouched) on non-finite inputs or result. */\n\
         static inline int lpvev_blend_init(double *vy, double beta0, double vx0) {{\n    \
         double v;\n    \
         if (!isfinite(beta0) || !isfinite(vx0)) return -1;\n    \
         v = beta0 * lpvev_blend_speed(vx0);\n    \
         if (!isfinite(v)) return -1;\n    *vy = v;\n    return 0;\n}}\n\n\
         /* One exact zero-order-hold step over h > 0 with the observer's sideslip beta_a, the measured\n   \
         lateral acceleration ay [m/s^2], yaw rate r [rad/s] and speed vx [m/s] held:\n   \
         phi = exp(-k h), vy = phi vy + (1 - phi) (v beta_a + (ay / s - v r) / k), v = max(vx, v_min).\n   \
         Returns 0, or -1 (vy untouched) on non-finite inputs, h <= 0 or a non-finite result. */\n\
         static inline int lpvev_blend_step(double *vy, double beta_a, double ay, double r, double vx,\n                                   \
         double h) {{\n    \
         double v, phi, target, next;\n    \
         if (!isfinite(beta_a) || !isfinite(ay) || !isfinite(r) || !isfinite(vx) || !isfinite(h) || !(h > 0.0))\n        \
         return -1;\n    \
         v = lpvev_blend_speed(vx);\n    \
         phi = exp(-(LPVEV_BLEND_K * h));\n    \
         target = v * beta_a + (ay / LPVEV_BLEND_SCALE - v * r) / LPVEV_BLEND_K;\n    \
         next = phi * *vy + (1.0 - phi) * target;\n    \
         if (!isfinite(next)) return -1;\n    *vy = next;\n    return 0;\n}}\n\n\
         /* The blended sideslip vy / max(vx, v_min). Returns 0, or -1 (beta untouched) on a non-finite\n   \
         vx or result. */\n\
         static inline int lpvev_blend_sideslip(double vy, double vx, double *beta) {{\n    \
         double b;\n    \
         if (!isfinite(vx)) return -1;\n    \
         b = vy / lpvev_blend_speed(vx);\n    \
         if (!isfinite(b)) return -1;\n    *beta = b;\n    return 0;\n}}\n\n",
        k = num(b.crossover_radps),
        v = num(b.v_min_mps),
        s = num(b.accelerometer_scale),
    )
}

/// The kinematic blend in Rust (appended to an observer's module): the
/// constants and the constructor of `lpvev_rt::kinematic::KinematicBlend`.
pub fn rs_blend(b: &BlendJson) -> String {
    format!(
        "\n/// Crossover `k` of the kinematic blend [rad/s] (docs/theory/kinematic_blend.md#filter).\n\
         pub const BLEND_CROSSOVER: f64 = {k};\n\
         /// Lowest speed of the kinematic blend [m/s].\npub const BLEND_V_MIN: f64 = {v};\n\
         /// The accelerometer's kinematic scale: the blend integrates `a_y / BLEND_SCALE`.\n\
         pub const BLEND_SCALE: f64 = {s};\n\n\
         /// The kinematic blend from the sideslip `beta0` at the speed `vx0` (e.g. the observer's `x̂[0]`\n\
         /// at the first speed). Per step, `step` with the observer's `x̂[0]` before the observer's\n\
         /// step (held over `h` like `y`), then the observer's step; the estimate is `sideslip(vx)`.\n\
         pub fn blend(beta0: f64, vx0: f64) -> Result<lpvev_rt::kinematic::KinematicBlend<f64>, RtError> {{\n    \
         lpvev_rt::kinematic::KinematicBlend::new(BLEND_CROSSOVER, BLEND_V_MIN, beta0, vx0)?\n        \
         .with_scale(BLEND_SCALE)\n}}\n",
        k = num(b.crossover_radps),
        v = num(b.v_min_mps),
        s = num(b.accelerometer_scale),
    )
}

/// The blend of a [`Kinematic`] observer: its settings and, once stepped,
/// its state and sideslip.
#[derive(Clone, Copy, Debug)]
struct Blend {
    record: BlendJson,
    /// The runtime block and its `β̂ = v_y / max(v_x, v_min)` at the last
    /// speed (`None` before the first step).
    state: Option<(KinematicBlend<f64>, f64)>,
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
            }),
        }
    }

    /// The inner observer.
    pub fn inner(&self) -> &O {
        &self.inner
    }
}

impl<O: SideslipObserver> SideslipObserver for Kinematic<O> {
    fn estimate(&self) -> [f64; NX] {
        let x = self.inner.estimate();
        match self.blend.and_then(|b| b.state) {
            Some((_, beta)) => [beta, x[1]],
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
        let Some(b) = &mut self.blend else {
            return self.inner.advance(vx, mz, delta, y, h);
        };
        // The blend is stepped on a copy and kept only when the inner
        // step succeeds too: an error leaves both states unchanged.
        let ay = y.ay.ok_or(RtError::NonFinite)?;
        let anchor = self.inner.estimate()[0];
        let mut kb = match b.state {
            Some((kb, _)) => kb,
            None => KinematicBlend::new(b.record.crossover_radps, b.record.v_min_mps, anchor, vx)?
                .with_scale(b.record.accelerometer_scale)?,
        };
        kb.step(anchor, ay, y.r, vx, h)?;
        let beta = kb.sideslip(vx)?;
        let out = self.inner.advance(vx, mz, delta, y, h)?;
        b.state = Some((kb, beta));
        Ok(out)
    }

    fn anchor(&self) -> Option<f64> {
        self.blend.map(|_| self.inner.estimate()[0])
    }
}

#[cfg(test)]
#[path = "kinematic_tests.rs"]
mod tests;
