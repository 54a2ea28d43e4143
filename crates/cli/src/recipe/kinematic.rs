//! The kinematic blend of the three observer recipes (`observer`,
//! `sliding_mode_observer`, `finite_frequency_observer`): the `[recipe]`
//! key `kinematic_crossover`, its record `kinematic_blend` in a design
//! file, and the online decorator [`Kinematic`] that blends an observer's
//! sideslip estimate with the model-free kinematics through
//! `lpvev_rt::kinematic::KinematicBlend` (docs/theory/kinematic_blend.md#filter).
//!
//! | `[recipe]` key | meaning |
//! |---|---|
//! | `kinematic_crossover` | the crossover `k` [rad/s] (finite, > 0) of `v̇_y = a_y − v_x r + k (v_x β̂ₐ − v_y)`; needs `"lateral_acceleration"` in `measurements`; absent: no blend |
//!
//! A blended design file carries `kinematic_blend = { crossover_radps,
//! v_min_mps }` beside the recipe's data, the speed floor being the
//! design's lowest scheduled speed (docs/theory/kinematic_blend.md#settings);
//! a design without the key has none and runs as before.
//!
//! Online, each interval `[t_k, t_k + h)` steps the blend with the inner
//! observer's `β̂ₐ(t_k)` (its estimate before its own step, held over the
//! interval like the measured `a_y`, `r` and `v_x`), then the inner
//! observer; the estimate is `[v_y / max(v_x, v_min), r̂]` with the inner
//! observer's `r̂`.  Before the first step the estimate is the inner
//! observer's; the blend starts from its `β̂` at the first speed.

use std::path::Path;

use lpvev_lpv::model::{Measurement, MeasurementSet};
use lpvev_rt::kinematic::KinematicBlend;
use lpvev_rt::RtError;
use serde::{Deserialize, Serialize};

use crate::error::CliError;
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

/// `kinematic_blend` of a design file: the blend's crossover and speed
/// floor.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BlendJson {
    /// The crossover `k` [rad/s] (finite, > 0).
    pub crossover_radps: f64,
    /// The lowest speed the kinematics use [m/s] (finite, > 0): the
    /// design's lowest scheduled speed.
    pub v_min_mps: f64,
}

impl BlendJson {
    /// The record of a design with the crossover `k` scheduled from
    /// `v_min` (`None` without a crossover).
    pub fn of(k: Option<f64>, v_min: f64) -> Option<BlendJson> {
        k.map(|k| BlendJson {
            crossover_radps: k,
            v_min_mps: v_min,
        })
    }

    /// The numbers and the design's outputs (a blend needs the lateral
    /// acceleration); the message names the field and the value.
    pub fn check(&self, outputs: &[Measurement]) -> Result<(), String> {
        for (name, x) in [
            ("crossover_radps", self.crossover_radps),
            ("v_min_mps", self.v_min_mps),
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

/// The refusal of `export` for a blended design at `design`: the
/// exported header and module carry the observer alone.
pub fn refuse_export(design: &Path) -> CliError {
    CliError::Input {
        path: design.to_path_buf(),
        message: "field `kinematic_blend`: export does not write the kinematic blend \
                  (recipe.kinematic_crossover) of an observer; remove kinematic_crossover from \
                  the spec and design again to export the observer alone, or run this design with \
                  lpvev simulate / replay; nothing written"
            .into(),
    }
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
            None => KinematicBlend::new(b.record.crossover_radps, b.record.v_min_mps, anchor, vx)?,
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
