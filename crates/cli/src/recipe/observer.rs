//! `observer`: the gain-scheduled H∞ Luenberger observer of `[β, r]`
//! from the measured yaw rate (Thm 1.5 / Cor 1.1), disturbance `w = δ`,
//! on the plant `BicycleParams::observer_polytope` (`y = r`), or with the
//! lateral acceleration as a second output
//! (`BicycleParams::observer_polytope_with`, `w = [δ; v]` with the
//! measurement noise `v`, docs/theory/ch1.md#measurements).  Its online
//! block is `x̂⁺ = x̂ + h(A x̂ + B u + L(y − C x̂))` ([`super::bicycle`]).

use faer::Mat;
use lpvev_lpv::model::{DisturbanceModel, MeasurementSet};
use lpvev_lpv::synthesis::{observer, DesignOptions};
use serde::{Deserialize, Serialize};

use super::bicycle::{assemble, bicycle_methods, failed, Context, Parts};
use super::design_file::{rows_of, AnyDesign, OnlineKind, VertexJson};
use super::{DesignSpec, Recipe, RecipeSpec};
use crate::error::CliError;
use crate::recipe::measurements::measurement_set;
use crate::recipe::Settings;
use crate::spec::SpecError;

/// What the observer's performance output weighs (`z = H_z e`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ObserverOutput {
    /// `H_z = I`: both the sideslip and the yaw-rate error (the book's choice).
    FullState,
    /// `H_z = [1 0]`: the sideslip error only.
    Sideslip,
}

/// Whether the observer runs with the measured steering angle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SteeringInput {
    /// The measured road-wheel angle enters the observer as a known input;
    /// the design's disturbance `w` is then its measurement error.
    Known,
    /// The observer does not use the steering angle (it is the unknown `w`).
    Unknown,
}

fn default_output() -> ObserverOutput {
    ObserverOutput::FullState
}
fn default_steering() -> SteeringInput {
    SteeringInput::Known
}

/// `[recipe]` of an `observer` spec.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// `full_state` (default) or `sideslip`.
    #[serde(default = "default_output")]
    pub output: ObserverOutput,
    /// `known` (default) or `unknown`.
    #[serde(default = "default_steering")]
    pub steering: SteeringInput,
    /// The measured outputs, in order ([`crate::recipe::measurements`]):
    /// `["yaw_rate"]` (default) or `["yaw_rate", "lateral_acceleration"]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measurements: Option<Vec<String>>,
    /// One noise weight per measurement, in its unit (default
    /// [`YAW_RATE_NOISE`] for the yaw rate, [`crate::recipe::measurements::DEFAULT_AY_NOISE`] for the lateral acceleration).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_weights: Option<Vec<f64>>,
    /// The unknown inputs of the H∞ design beside the noise
    /// (docs/theory/ch1.md#disturbance-model); absent: the book's `w = δ`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disturbance: Option<DisturbanceSpec>,
    /// The crossover `k` [rad/s] of the kinematic blend with the measured
    /// lateral acceleration ([`crate::recipe::kinematic`]); absent: no blend.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinematic_crossover: Option<f64>,
    /// The accelerometer's kinematic scale of the blend
    /// ([`crate::recipe::kinematic`]); absent: 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinematic_scale: Option<f64>,
    /// The crossover `ω` [1/s] of the online roll-gravity correction of
    /// the accelerometer from a roll-rate gyro
    /// ([`crate::recipe::kinematic`]); absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_crossover: Option<f64>,
    /// The roll gradient `K` [rad per m/s² of the reading] of that
    /// correction ([`crate::recipe::kinematic`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_gradient: Option<f64>,
    /// The crossover `ω` [1/s] of the GNSS anchor of the blend
    /// ([`crate::recipe::gnss`]); absent: no receiver.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gnss_crossover: Option<f64>,
    /// The receiver's timeout [s] ([`crate::recipe::gnss`]); absent: 1 s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gnss_timeout: Option<f64>,
}

/// `[recipe] disturbance` of an `observer` spec: the scales of the
/// unknown inputs `w = [δ/s_δ; ΔF_f/s_F; ΔF_r/s_F; v]`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    /// `s_δ` `[rad]`: the steering-angle error per unit disturbance (default
    /// 1, the book's `w = δ`).
    pub steering: Option<f64>,
    /// `s_F` `[N]`: the front and rear axle lateral-force errors per unit
    /// disturbance (default 0: none).
    pub axle_force: Option<f64>,
}

impl DisturbanceSpec {
    /// The model, checked (errors name `recipe.disturbance.…`).
    pub fn model(&self) -> Result<DisturbanceModel, SpecError> {
        let d = DisturbanceModel {
            steering: self.steering.unwrap_or(1.0),
            axle_force: self.axle_force.unwrap_or(0.0),
        };
        d.validate().map_err(|e| {
            let (field, value) = match &e {
                lpvev_lpv::LpvError::Parameter { field, value, .. } => (*field, *value),
                _ => ("steering", d.steering),
            };
            SpecError::field(
                &format!("recipe.disturbance.{field}"),
                format!("{value}"),
                e.to_string(),
            )
        })?;
        Ok(d)
    }
}

/// The default noise weight of the yaw rate `[rad/s]`: 0, the book's
/// `y = r` (docs/theory/ch1.md#measurements).
pub const YAW_RATE_NOISE: f64 = 0.0;

impl Spec {
    /// The measurement set of `measurements` and `noise_weights`.
    pub fn measurement_set(&self) -> Result<MeasurementSet, SpecError> {
        measurement_set(
            self.measurements.as_deref(),
            self.noise_weights.as_deref(),
            YAW_RATE_NOISE,
        )
    }

    /// The kinematic blend (`None`: no blend), checked against the
    /// measurement set ([`crate::recipe::kinematic::settings`]).
    pub fn kinematic_blend(
        &self,
    ) -> Result<Option<crate::recipe::kinematic::BlendSettings>, SpecError> {
        crate::recipe::kinematic::settings(
            crate::recipe::kinematic::BlendKeys {
                crossover: self.kinematic_crossover,
                scale: self.kinematic_scale,
                roll_crossover: self.roll_crossover,
                roll_gradient: self.roll_gradient,
                gnss_crossover: self.gnss_crossover,
                gnss_timeout: self.gnss_timeout,
            },
            &self.measurement_set()?,
        )
    }
}

impl Settings for Spec {
    /// Checks the measurements, their noise weights and the kinematic
    /// crossover.
    fn validate(&self) -> Result<(), SpecError> {
        if let Some(d) = &self.disturbance {
            d.model()?;
        }
        self.kinematic_blend().map(|_| ())
    }
}

/// The recipe.
pub struct Observer;

/// The registry's instance.
pub static RECIPE: Observer = Observer;

/// Runs Thm 1.5 / Cor 1.1 on the chapter-1 observer plant.
/// The observer's polytopic plants: the online model, the plant the LMI
/// certifies when a disturbance model makes it differ, the performance
/// weight `H_z` and the measurements.
type Plants = (
    lpvev_lpv::PolytopicSystem,
    Option<lpvev_lpv::PolytopicSystem>,
    Mat<f64>,
    MeasurementSet,
);

/// The plants of [`parts`] (no LMI solved).
fn plants(ctx: &Context, s: &Spec) -> Result<Plants, CliError> {
    let set = s
        .measurement_set()
        .map_err(|e| CliError::DesignFailed(format!("spec: {e}")))?;
    let plant = if set.is_yaw_rate_only() && !set.has_noise() {
        ctx.bicycle.observer_polytope(ctx.sched.map.clone())
    } else {
        ctx.bicycle
            .observer_polytope_with(ctx.sched.map.clone(), &set)
    }
    .map_err(failed)?;
    // The design's plant: with a disturbance model its unknown inputs are
    // scaled and extended; the online model and the robustness check keep
    // the unscaled steering columns of `plant`.
    let designed = match &s.disturbance {
        None => None,
        Some(d) => Some(
            ctx.bicycle
                .observer_polytope_disturbed(
                    ctx.sched.map.clone(),
                    &set,
                    &d.model()
                        .map_err(|e| CliError::DesignFailed(format!("spec: {e}")))?,
                )
                .map_err(failed)?,
        ),
    };
    let hz = match s.output {
        ObserverOutput::FullState => Mat::identity(2, 2),
        ObserverOutput::Sideslip => Mat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.0 }),
    };
    Ok((plant, designed, hz, set))
}

fn parts(ctx: &Context, s: &Spec) -> Result<Parts, CliError> {
    let (plant, designed, hz, set) = plants(ctx, s)?;
    let feedthrough = !set.is_yaw_rate_only();
    let design =
        observer(designed.as_ref().unwrap_or(&plant), &hz, &ctx.options).map_err(failed)?;
    let known = s.steering == SteeringInput::Known;
    let online = plant
        .vertices()
        .iter()
        .map(|v| VertexJson {
            a: rows_of(&v.a),
            b: (0..2)
                .map(|i| vec![v.b[(i, 0)], if known { v.e[(i, 0)] } else { 0.0 }])
                .collect(),
            c: rows_of(&v.c),
            // The steering feedthrough of the outputs (column δ of F),
            // subtracted online when the steering angle is measured.
            d: (feedthrough && known)
                .then(|| (0..v.c.nrows()).map(|i| vec![0.0, v.f[(i, 0)]]).collect()),
        })
        .collect();
    Ok(Parts {
        kind: OnlineKind::Observer,
        plant,
        designed,
        design,
        online,
        hz,
        steering_known: known,
        input_weight: 0.0,
        measurements: set,
        kinematic_blend: s
            .kinematic_blend()
            .map_err(|e| CliError::DesignFailed(format!("spec: {e}")))?,
    })
}

impl Recipe for Observer {
    fn name(&self) -> &'static str {
        "observer"
    }

    fn validate(&self, _spec: &DesignSpec, _options: &DesignOptions) -> Result<(), SpecError> {
        Ok(())
    }

    fn design(&self, spec: &DesignSpec) -> Result<AnyDesign, CliError> {
        let Some(s) = spec.recipe.settings::<Spec>() else {
            return Err(CliError::DesignFailed(format!(
                "{}: not an {} spec",
                spec.recipe.name(),
                self.name()
            )));
        };
        let ctx = Context::of(spec)?;
        let f = assemble(self, spec, &ctx, parts(&ctx, s)?)?;
        Ok(AnyDesign::Bicycle(Box::new(f)))
    }

    fn has_frozen_loop(&self) -> bool {
        true
    }

    fn frozen_loop(
        &self,
        any: &AnyDesign,
        design: &std::path::Path,
        vx: f64,
    ) -> Result<super::FrozenLoop, CliError> {
        super::bicycle::frozen::of::<Spec>(self, any, design, vx, |ctx, s| {
            let (plant, designed, hz, _) = plants(ctx, s)?;
            Ok((designed.unwrap_or(plant), Some(hz)))
        })
    }

    fn observes(&self) -> bool {
        true
    }

    fn replay_needs_steering(&self, spec: &RecipeSpec) -> bool {
        matches!(
            spec.settings::<Spec>(),
            Some(Spec {
                steering: SteeringInput::Known,
                ..
            })
        )
    }

    bicycle_methods!();
}
