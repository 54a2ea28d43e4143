//! The scenario of `lpvev simulate` and `lpvev campaign`: vehicle,
//! manoeuvre, speed profile, path-following driver, road friction,
//! sensors, steering faults and the networked channel, mapped onto the
//! simulator's API (`lpvev_vehicle`).
//!
//! Every manoeuvre of the simulator is reachable: the named kinds of
//! [`ManoeuvreSpec`] take quantities with units and the simulator's
//! defaults, and `kind = "custom"` embeds the simulator's own
//! [`Manoeuvre`] type.  Sensor settings and vehicle parameters accept any
//! field of the simulator's `SensorConfig` / `VehicleParams` (SI) over a
//! base set ([`super::vehicle::overlay`]).  After building, every object is
//! checked with the simulator's `validate()`, whose errors name the field
//! and the value.  The reference of every field (unit, default, range) is
//! `crates/cli/SPECS.md`.
//!
//! ```toml
//! [vehicle]
//! preset = "egv_ch2"
//!
//! [manoeuvre]
//! kind = "sine"
//! speed = "36 km/h"
//! amplitude = "3 deg"
//! period = "2 s"
//! cycles = 2
//! duration = "7 s"
//!
//! [road]
//! mu = 0.9
//! ```

use lpvev_vehicle::manoeuvre::speed::interpolate;
use lpvev_vehicle::manoeuvre::{
    random_speed_profile, Manoeuvre, OptimalPreview, Path, PreviewDriver, RandomSteerConfig,
    SpeedProfile, SteerProfile, Steering,
};
use lpvev_vehicle::network::{ChannelConfig, DelayModel, DropoutModel};
use lpvev_vehicle::plant::{ScheduledFault, SteeringFault};
use lpvev_vehicle::sensors::SensorConfig;
use lpvev_vehicle::{VehicleError, VehicleParams};
use serde::{Deserialize, Serialize};

use super::quantity::{nonneg, positive, Dim, Quantity};
use super::vehicle::VehicleSpec;
use super::SpecError;

/// A whole scenario.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// The simulated vehicle (may differ from the design's, to test robustness).
    pub vehicle: VehicleSpec,
    /// The manoeuvre.
    pub manoeuvre: ManoeuvreSpec,
    /// Road surface.
    pub road: RoadSpec,
    /// Sensor noise settings (optional; default: the simulator's noisy sensors, seed 1).
    #[serde(default)]
    pub sensors: SensorsSpec,
    /// Steering faults (optional, any number of `[[faults]]` tables).
    #[serde(default)]
    pub faults: Vec<FaultSpec>,
    /// Networked channel between the sensors and the designed block (optional).
    pub channel: Option<ChannelSpec>,
    /// Speed profile replacing the manoeuvre's (optional).
    pub speed_profile: Option<SpeedProfileSpec>,
    /// Path-following driver (optional; path manoeuvres only).
    pub driver: Option<DriverSpec>,
    /// Integration settings (optional).
    #[serde(default)]
    pub simulation: SimulationSpec,
}

/// `[manoeuvre]`: `kind` selects the variant.  Angles are road-wheel
/// angles unless `hand_wheel = true` (then hand-wheel angles, divided by the
/// vehicle's steering ratio `i_s`).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ManoeuvreSpec {
    /// J-turn / step steer: ramp to `amplitude` at `rate` from `start`, then held; speed held.
    #[serde(alias = "j_turn")]
    StepSteer {
        /// Speed [m/s].
        speed: Quantity,
        /// Final road-wheel angle `[rad]`.
        amplitude: Quantity,
        /// Ramp rate [rad/s].
        rate: Quantity,
        /// Start `[s]` (default 1 s).
        start: Option<Quantity>,
        /// Angles are hand-wheel angles (default false).
        hand_wheel: Option<bool>,
        /// Duration `[s]`.
        duration: Quantity,
    },
    /// `cycles` periods of `amplitude · sin(2π(t − start)/period)`; speed held.
    Sine {
        /// Speed [m/s].
        speed: Quantity,
        /// Road-wheel amplitude `[rad]`.
        amplitude: Quantity,
        /// Period `[s]`.
        period: Quantity,
        /// Number of periods (default 1).
        cycles: Option<f64>,
        /// Start `[s]` (default 1 s).
        start: Option<Quantity>,
        /// Angles are hand-wheel angles (default false).
        hand_wheel: Option<bool>,
        /// Duration `[s]`.
        duration: Quantity,
    },
    /// Open-loop single lane change: one sine period from `start`; speed held.
    SingleLaneChange {
        /// Speed [m/s].
        speed: Quantity,
        /// Amplitude `[rad]`.
        amplitude: Quantity,
        /// Period `[s]`.
        period: Quantity,
        /// Start `[s]` (default 1 s).
        start: Option<Quantity>,
        /// Angles are hand-wheel angles (default false).
        hand_wheel: Option<bool>,
        /// Duration `[s]` (default start + period + 3 s).
        duration: Option<Quantity>,
    },
    /// Sine with dwell (FMVSS 126), coasting from `speed` unless a `[speed_profile]` is given.
    SineWithDwell {
        /// Entry speed [m/s] (default 80 km/h).
        speed: Option<Quantity>,
        /// Amplitude `[rad]` (sign: initial direction).
        amplitude: Quantity,
        /// Frequency `[Hz]` (default 0.7 Hz).
        frequency: Option<Quantity>,
        /// Dwell at the second peak `[s]` (default 0.5 s).
        dwell: Option<Quantity>,
        /// Beginning of steer `[s]` (default 1 s).
        start: Option<Quantity>,
        /// Angles are hand-wheel angles (default false).
        hand_wheel: Option<bool>,
        /// Duration `[s]` (default 6 s).
        duration: Option<Quantity>,
    },
    /// ISO 3888-2 double lane change with a path-following driver, coasting from `speed`.
    IsoDoubleLaneChange {
        /// Entry speed [m/s].
        speed: Quantity,
        /// Follow the path of smallest peak curvature through the lanes
        /// (with the optimal preview driver) instead of the lane centre line
        /// (pure pursuit); default false.
        planned: Option<bool>,
        /// Planned path: clearance of the body corners to the lane edges `[m]` (default 0.05 m).
        margin: Option<Quantity>,
    },
    /// Path-based single lane change (chapter 6): lateral offset over a length.
    SingleLaneChangePath {
        /// Speed [m/s].
        speed: Quantity,
        /// Lateral offset `[m]` (default 3.5 m).
        offset: Option<Quantity>,
        /// Length of the manoeuvre `[m]` (default 100 m).
        length: Option<Quantity>,
        /// Arc length where it starts `[m]` (default 50 m).
        start: Option<Quantity>,
    },
    /// Constant-radius circle with the speed ramped from `speed` to `final_speed`.
    ConstantRadius {
        /// Radius `[m]`.
        radius: Quantity,
        /// Initial speed [m/s].
        speed: Quantity,
        /// Final speed [m/s].
        final_speed: Quantity,
        /// Acceleration of the ramp [m/s²].
        accel: Quantity,
    },
    /// A path given by its curvature κ(s) (piecewise linear through the
    /// breakpoints, held outside), followed by the preview driver at a held speed.
    Path {
        /// Speed [m/s].
        speed: Quantity,
        /// Arc-length breakpoints `[m]`, strictly increasing.
        s: Vec<Quantity>,
        /// Curvature at each breakpoint [1/m], positive for left turns.
        kappa: Vec<f64>,
        /// Path length `[m]` (default last breakpoint + 50 m).
        length: Option<Quantity>,
        /// Duration `[s]` (default (length − 20 m)/speed).
        duration: Option<Quantity>,
    },
    /// Band-limited random steering (chapters 2–4) at constant speed.
    RandomSteer {
        /// Speed [m/s].
        speed: Quantity,
        /// RMS road-wheel angle before clipping `[rad]` (default 0.06 rad).
        rms: Option<Quantity>,
        /// Soft-clip level `[rad]` (default 0.28 rad).
        clip: Option<Quantity>,
        /// Cut-off frequency `[Hz]` (default 0.4 Hz).
        cutoff: Option<Quantity>,
        /// Seed of the steering sequence (default 1).
        seed: Option<u64>,
        /// Duration `[s]`.
        duration: Quantity,
    },
    /// Any manoeuvre of the simulator in its own representation (SI units;
    /// `name`, `steering`, `speed`, `mu`, `initial_speed`, `duration`); the
    /// `[road]` friction replaces its `mu`.
    Custom(Box<Manoeuvre>),
}

/// `[road]`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RoadSpec {
    /// Tyre–road friction coefficient μ, in (0, 1.5].
    pub mu: f64,
}

/// Sensor noise level.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Noise {
    /// The simulator's default noise, biases and GPS latency.
    Default,
    /// Noise-free sensors.
    Ideal,
}

/// `[sensors]`: a base set, its seed, and any field of the simulator's
/// `SensorConfig` (SI units, its field names: `accel_sigma = 0.1`,
/// `[sensors.gyro] lowpass_hz = 10.0`, `[sensors.gps] latency = 0.1`)
/// replacing the base value.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
pub struct SensorsSpec {
    /// `default` (default) or `ideal`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise: Option<Noise>,
    /// Seed of the sensor noise streams (default 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Fields of `SensorConfig` replacing those of the base set.
    #[serde(flatten)]
    pub fields: toml::Table,
}

/// The kind of a steering fault.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// Road-wheel angle frozen (no `value`).
    Stuck,
    /// Effectiveness loss, `value` = remaining gain in [0, 1].
    GainLoss,
    /// Offset of the command, `value` `[rad]` in [−1.2, 1.2].
    Bias,
    /// The steering motor delivers no torque (steering mode D; no `value`).
    #[serde(alias = "complete_failure")]
    Failure,
    /// Extra rate limit, `value` [rad/s] > 0.
    RateLimit,
}

/// One `[[faults]]` table.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// Start time `[s]`.
    pub at: Quantity,
    /// `stuck`, `gain_loss`, `bias`, `failure`, `rate_limit`.
    pub kind: FaultKind,
    /// The fault's number (see [`FaultKind`]); unit by kind.
    pub value: Option<Quantity>,
}

/// The delay model of a channel.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DelaySpec {
    /// τ_k = `delay`.
    Constant {
        /// Delay `[s]`.
        delay: Quantity,
    },
    /// τ_k uniform on [`min`, `max`].
    Uniform {
        /// Lower bound `[s]`.
        min: Quantity,
        /// Upper bound τ_hi `[s]`.
        max: Quantity,
    },
    /// τ_k = `shift` + Exp(`mean`), truncated at `max`.
    ShiftedExponential {
        /// Shift `[s]`.
        shift: Quantity,
        /// Mean of the exponential part `[s]`.
        mean: Quantity,
        /// Upper bound τ_hi `[s]`.
        max: Quantity,
    },
}

/// `delay = "30 ms"` (constant) or a `{ kind = …, … }` table.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum DelayField {
    /// A constant delay `[s]`.
    Constant(Quantity),
    /// A delay model.
    Model(DelaySpec),
}

/// `max_consecutive = 4` or `"unbounded"`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum Consecutive {
    /// At most this many losses in a row.
    Count(u64),
    /// `"unbounded"`.
    Word(String),
}

/// `[channel]`: sensor → designed block network.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelSpec {
    /// Sampling period `[s]` (default 2.5 ms).
    pub period: Option<Quantity>,
    /// Delay (default constant 30 ms).
    pub delay: Option<DelayField>,
    /// Bernoulli packet-loss probability in [0, 1) (default 0).
    pub dropout: Option<f64>,
    /// Bound on consecutive losses, or `"unbounded"` (default 4).
    pub max_consecutive: Option<Consecutive>,
    /// Seed of the channel streams (default 1).
    pub seed: Option<u64>,
}

/// `[speed_profile]`: replaces the manoeuvre's speed profile; `kind` selects it.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SpeedProfileSpec {
    /// Hold the manoeuvre's speed (PI speed controller).
    Hold,
    /// Ramp from the manoeuvre's speed to `to` over [`start`, `start` + `duration`].
    Ramp {
        /// Final speed [m/s].
        to: Quantity,
        /// Ramp start `[s]` (default 1 s).
        start: Option<Quantity>,
        /// Ramp duration `[s]`.
        duration: Quantity,
    },
    /// Reference speed through `(t, v)` breakpoints (piecewise linear, held outside).
    Table {
        /// Times `[s]`, strictly increasing.
        t: Vec<Quantity>,
        /// Speeds [m/s].
        v: Vec<Quantity>,
    },
    /// Pedal released (coasting).
    Coast,
    /// Constant total wheel torque [N·m], open loop.
    Torque {
        /// Total torque [N·m].
        torque: Quantity,
    },
    /// Hard braking: coast until `start`, then `torque` on every wheel.
    Brake {
        /// Brake start `[s]`.
        start: Quantity,
        /// Brake torque per wheel [N·m].
        torque: Quantity,
    },
    /// A smooth random reference speed filling [`min`, `max`].
    Random {
        /// Lowest speed [m/s].
        min: Quantity,
        /// Highest speed [m/s].
        max: Quantity,
        /// Cut-off `[Hz]` (default 0.02 Hz).
        cutoff: Option<Quantity>,
        /// Seed (default 1).
        seed: Option<u64>,
    },
}

/// The steering law of the path-following driver.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DriverKind {
    /// Pure pursuit on the rear axle.
    PurePursuit,
    /// MacAdam's optimal preview control.
    OptimalPreview,
}

/// `[driver]`: the path-following driver (path manoeuvres only).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DriverSpec {
    /// `pure_pursuit` or `optimal_preview` (default `optimal_preview`).
    pub model: Option<DriverKind>,
    /// Optimal preview: preview time T_p `[s]` (default 0.4 s, 1 ms–10 s).
    pub preview_time: Option<Quantity>,
    /// Optimal preview: number of preview points (default 12, 1–1000).
    pub points: Option<usize>,
    /// Optimal preview: cornering-stiffness scale of the driver's model (default 1, 0.05–20).
    pub stiffness_scale: Option<f64>,
    /// Pure pursuit: minimum look-ahead `[m]` (default 4 m).
    pub min_lookahead: Option<Quantity>,
    /// Pure pursuit: look-ahead time `[s]` (default 0.6 s).
    pub lookahead_time: Option<Quantity>,
}

/// `[simulation]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// Plant integration step `[s]` (default 1 ms; 0.1–5 ms).
    pub step: Option<Quantity>,
}

/// A scenario resolved into simulator objects.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Vehicle parameters.
    pub params: VehicleParams,
    /// The manoeuvre.
    pub manoeuvre: Manoeuvre,
    /// The path-following driver (`None`: the simulator's default).
    pub driver: Option<PreviewDriver>,
    /// Sensor settings.
    pub sensors: SensorConfig,
    /// Scheduled steering faults.
    pub faults: Vec<ScheduledFault>,
    /// The channel, if any.
    pub channel: Option<ChannelConfig>,
    /// Plant step `[s]`.
    pub step: f64,
}

/// Overrides a campaign applies to a scenario.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Overrides {
    /// Manoeuvre speed [m/s].
    pub speed: Option<f64>,
    /// Road friction.
    pub mu: Option<f64>,
    /// Mass (and yaw inertia) scale factor.
    pub mass_scale: Option<f64>,
    /// Upper bound of the channel delay τ_hi `[s]`.
    pub delay: Option<f64>,
    /// Seed of the sensor noise (and of the random steering, if any).
    pub seed: Option<u64>,
}

/// A simulator validation error as a spec error (the simulator names the field).
pub fn vehicle_error(context: &str, e: VehicleError) -> SpecError {
    match e {
        VehicleError::InvalidParameter {
            field,
            value,
            reason,
        } => SpecError::field(&field, format!("{value}"), reason),
        other => SpecError::field(context, "(table)", other.to_string()),
    }
}

impl ScenarioSpec {
    /// Validates and builds the simulator objects, with a campaign's
    /// overrides applied (`Overrides::default()` for none).
    pub fn resolve_with(&self, o: &Overrides) -> Result<Scenario, SpecError> {
        let mut params = self.vehicle.resolve()?;
        if let Some(k) = o.mass_scale {
            params = params.with_mass_scaled(k);
        }
        let mu = o.mu.unwrap_or(self.road.mu);
        if !(mu.is_finite() && mu > 0.0 && mu <= 1.5) {
            return Err(SpecError::field(
                "road.mu",
                format!("{mu}"),
                "must lie in (0, 1.5]",
            ));
        }
        let (mut manoeuvre, mut driver) = self.manoeuvre.resolve(&params, mu, o)?;
        if let Some(sp) = &self.speed_profile {
            manoeuvre.speed = sp.resolve(manoeuvre.initial_speed, manoeuvre.duration)?;
        }
        manoeuvre
            .validate()
            .map_err(|e| vehicle_error("manoeuvre", e))?;
        if let Some(d) = &self.driver {
            if !matches!(manoeuvre.steering, Steering::FollowPath(_)) {
                return Err(SpecError::field(
                    "driver",
                    "(table)",
                    "the manoeuvre does not follow a path (open-loop steering)",
                ));
            }
            driver = Some(d.resolve()?);
        }
        let sensors = self.sensors.resolve(o.seed)?;
        let faults = self
            .faults
            .iter()
            .enumerate()
            .map(|(i, f)| f.resolve(i))
            .collect::<Result<Vec<_>, _>>()?;
        lpvev_vehicle::config::validate_faults(&faults).map_err(|e| vehicle_error("faults", e))?;
        let channel = match (&self.channel, o.delay) {
            (Some(c), _) => Some(c.resolve(o.delay)?),
            (None, Some(d)) => {
                return Err(SpecError::field(
                    "sweep.delay",
                    format!("{d} s"),
                    "a delay axis needs a [channel] in the scenario or the campaign",
                ))
            }
            (None, None) => None,
        };
        let step = match &self.simulation.step {
            Some(q) => {
                let h = positive(q, "simulation.step", Dim::Time)?;
                if !(1e-4..=5e-3).contains(&h) {
                    return Err(SpecError::field(
                        "simulation.step",
                        q.as_written(),
                        "must lie in [0.1, 5] ms",
                    ));
                }
                h
            }
            None => 1e-3,
        };
        Ok(Scenario {
            params,
            manoeuvre,
            driver,
            sensors,
            faults,
            channel,
            step,
        })
    }
}

fn duration(q: &Quantity) -> Result<f64, SpecError> {
    let d = positive(q, "manoeuvre.duration", Dim::Time)?;
    if d > 3600.0 {
        return Err(SpecError::field(
            "manoeuvre.duration",
            q.as_written(),
            "must be at most 1 h",
        ));
    }
    Ok(d)
}

fn check_speed(v: f64, field: &str, written: String) -> Result<f64, SpecError> {
    if !(v > 0.5 && v < 80.0) {
        return Err(SpecError::field(
            field,
            written,
            "must lie in (0.5, 80) m/s",
        ));
    }
    Ok(v)
}

fn speed(q: &Quantity, o: &Overrides) -> Result<f64, SpecError> {
    match o.speed {
        Some(v) => check_speed(v, "manoeuvre.speed", format!("{v} m/s")),
        None => {
            let v = positive(q, "manoeuvre.speed", Dim::Speed)?;
            check_speed(v, "manoeuvre.speed", q.as_written())
        }
    }
}

fn opt(q: &Option<Quantity>, field: &str, dim: Dim, default: f64) -> Result<f64, SpecError> {
    match q {
        Some(q) => positive(q, field, dim),
        None => Ok(default),
    }
}

fn opt_nonneg(q: &Option<Quantity>, field: &str, default: f64) -> Result<f64, SpecError> {
    match q {
        Some(q) => nonneg(q, field, Dim::Time),
        None => Ok(default),
    }
}

fn path_err(e: VehicleError) -> SpecError {
    vehicle_error("manoeuvre", e)
}

/// A manoeuvre held at speed `v` with an open-loop steering profile.
fn open_loop(name: &str, profile: SteerProfile, v: f64, mu: f64, duration: f64) -> Manoeuvre {
    Manoeuvre {
        name: name.into(),
        steering: Steering::OpenLoop(profile),
        speed: SpeedProfile::Constant(v),
        mu,
        initial_speed: v,
        duration,
    }
}

impl ManoeuvreSpec {
    fn resolve(
        &self,
        p: &VehicleParams,
        mu: f64,
        o: &Overrides,
    ) -> Result<(Manoeuvre, Option<PreviewDriver>), SpecError> {
        // Road-wheel angle [rad] of a written angle (hand-wheel angles ÷ i_s).
        let angle = |q: &Quantity, name: &str, hw: &Option<bool>| -> Result<f64, SpecError> {
            let field = format!("manoeuvre.{name}");
            let mut a = q.si(&field, Dim::Angle)?;
            if hw.unwrap_or(false) {
                a /= p.steering_ratio;
            }
            if a.abs() > 0.6 {
                return Err(SpecError::field(
                    &field,
                    q.as_written(),
                    "road-wheel angle must be within ±0.6 rad (34°)",
                ));
            }
            Ok(a)
        };
        let start = |q: &Option<Quantity>| opt_nonneg(q, "manoeuvre.start", 1.0);
        let mut driver = None;
        let m = match self {
            ManoeuvreSpec::StepSteer {
                speed: v,
                amplitude,
                rate,
                start: t0,
                hand_wheel,
                duration: d,
            } => {
                let mut rate = positive(rate, "manoeuvre.rate", Dim::AngularRate)?;
                if hand_wheel.unwrap_or(false) {
                    rate /= p.steering_ratio;
                }
                open_loop(
                    "step_steer",
                    SteerProfile::Step {
                        t0: start(t0)?,
                        amplitude: angle(amplitude, "amplitude", hand_wheel)?,
                        rate,
                    },
                    speed(v, o)?,
                    mu,
                    duration(d)?,
                )
            }
            ManoeuvreSpec::Sine {
                speed: v,
                amplitude,
                period,
                cycles,
                start: t0,
                hand_wheel,
                duration: d,
            } => {
                let cycles = cycles.unwrap_or(1.0);
                if !(cycles.is_finite() && cycles > 0.0) {
                    return Err(SpecError::field(
                        "manoeuvre.cycles",
                        format!("{cycles}"),
                        "must be > 0",
                    ));
                }
                open_loop(
                    "sine",
                    SteerProfile::Sine {
                        t0: start(t0)?,
                        amplitude: angle(amplitude, "amplitude", hand_wheel)?,
                        period: positive(period, "manoeuvre.period", Dim::Time)?,
                        cycles,
                    },
                    speed(v, o)?,
                    mu,
                    duration(d)?,
                )
            }
            ManoeuvreSpec::SingleLaneChange {
                speed: v,
                amplitude,
                period,
                start: t0,
                hand_wheel,
                duration: d,
            } => {
                let t0 = start(t0)?;
                let period = positive(period, "manoeuvre.period", Dim::Time)?;
                let d = match d {
                    Some(q) => duration(q)?,
                    None => t0 + period + 3.0,
                };
                open_loop(
                    "single_lane_change",
                    SteerProfile::SineOnce {
                        t0,
                        amplitude: angle(amplitude, "amplitude", hand_wheel)?,
                        period,
                    },
                    speed(v, o)?,
                    mu,
                    d,
                )
            }
            ManoeuvreSpec::SineWithDwell {
                speed: v,
                amplitude,
                frequency,
                dwell,
                start: t0,
                hand_wheel,
                duration: d,
            } => {
                let v = match v {
                    Some(q) => speed(q, o)?,
                    None => match o.speed {
                        Some(s) => check_speed(s, "manoeuvre.speed", format!("{s} m/s"))?,
                        None => 80.0 / 3.6,
                    },
                };
                let mut m = open_loop(
                    "sine_with_dwell",
                    SteerProfile::SineWithDwell {
                        t0: start(t0)?,
                        amplitude: angle(amplitude, "amplitude", hand_wheel)?,
                        frequency: opt(frequency, "manoeuvre.frequency", Dim::Frequency, 0.7)?,
                        dwell: opt_nonneg(dwell, "manoeuvre.dwell", 0.5)?,
                    },
                    v,
                    mu,
                    match d {
                        Some(q) => duration(q)?,
                        None => 6.0,
                    },
                );
                m.speed = SpeedProfile::Coast;
                m
            }
            ManoeuvreSpec::IsoDoubleLaneChange {
                speed: v,
                planned,
                margin,
            } => {
                let v = speed(v, o)?;
                if planned.unwrap_or(false) {
                    let margin = match margin {
                        Some(q) => nonneg(q, "manoeuvre.margin", Dim::Length)?,
                        None => 0.05,
                    };
                    driver = Some(PreviewDriver::optimal_preview(OptimalPreview::default()));
                    Manoeuvre::iso_double_lane_change_planned(p, v, mu, margin).map_err(path_err)?
                } else {
                    if margin.is_some() {
                        return Err(SpecError::field(
                            "manoeuvre.margin",
                            "(given)",
                            "only with planned = true",
                        ));
                    }
                    Manoeuvre::iso_double_lane_change(p, v, mu).map_err(path_err)?
                }
            }
            ManoeuvreSpec::SingleLaneChangePath {
                speed: v,
                offset,
                length,
                start: s0,
            } => {
                let offset = match offset {
                    Some(q) => q.si("manoeuvre.offset", Dim::Length)?,
                    None => 3.5,
                };
                Manoeuvre::single_lane_change_path(
                    offset,
                    opt(length, "manoeuvre.length", Dim::Length, 100.0)?,
                    match s0 {
                        Some(q) => nonneg(q, "manoeuvre.start", Dim::Length)?,
                        None => 50.0,
                    },
                    speed(v, o)?,
                    mu,
                )
                .map_err(path_err)?
            }
            ManoeuvreSpec::ConstantRadius {
                radius,
                speed: v,
                final_speed,
                accel,
            } => {
                let v0 = speed(v, o)?;
                let v1 = positive(final_speed, "manoeuvre.final_speed", Dim::Speed)?;
                check_speed(v1, "manoeuvre.final_speed", final_speed.as_written())?;
                if v1 <= v0 {
                    return Err(SpecError::field(
                        "manoeuvre.final_speed",
                        final_speed.as_written(),
                        format!("must exceed the initial speed {v0} m/s"),
                    ));
                }
                Manoeuvre::constant_radius(
                    positive(radius, "manoeuvre.radius", Dim::Length)?,
                    v0,
                    v1,
                    positive(accel, "manoeuvre.accel", Dim::Acceleration)?,
                    mu,
                )
                .map_err(path_err)?
            }
            ManoeuvreSpec::Path {
                speed: v,
                s,
                kappa,
                length,
                duration: d,
            } => {
                let v = speed(v, o)?;
                if s.is_empty() || s.len() != kappa.len() {
                    return Err(SpecError::field(
                        "manoeuvre.kappa",
                        format!("{} values", kappa.len()),
                        format!(
                            "needs one value per breakpoint of `s` ({}), at least one",
                            s.len()
                        ),
                    ));
                }
                let mut points: Vec<(f64, f64)> = Vec::with_capacity(s.len());
                for (i, (q, &k)) in s.iter().zip(kappa).enumerate() {
                    let si = nonneg(q, &format!("manoeuvre.s[{i}]"), Dim::Length)?;
                    if i > 0 && si <= points[i - 1].0 {
                        return Err(SpecError::field(
                            &format!("manoeuvre.s[{i}]"),
                            q.as_written(),
                            "arc lengths must increase strictly",
                        ));
                    }
                    if !(k.is_finite() && k.abs() <= 1.0) {
                        return Err(SpecError::field(
                            &format!("manoeuvre.kappa[{i}]"),
                            format!("{k}"),
                            "curvature must lie in [-1, 1] 1/m",
                        ));
                    }
                    points.push((si, k));
                }
                let last = points[points.len() - 1].0;
                let length = match length {
                    Some(q) => positive(q, "manoeuvre.length", Dim::Length)?,
                    None => last + 50.0,
                };
                if !(length > 25.0 && length <= 1e5) {
                    return Err(SpecError::field(
                        "manoeuvre.length",
                        format!("{length} m"),
                        "must lie in (25, 100000] m",
                    ));
                }
                let path = Path::from_curvature(|x| interpolate(&points, x), length, 0.05)
                    .map_err(path_err)?;
                Manoeuvre {
                    name: "path".into(),
                    steering: Steering::FollowPath(path),
                    speed: SpeedProfile::Constant(v),
                    mu,
                    initial_speed: v,
                    duration: match d {
                        Some(q) => duration(q)?,
                        None => (length - 20.0) / v,
                    },
                }
            }
            ManoeuvreSpec::RandomSteer {
                speed: v,
                rms,
                clip,
                cutoff,
                seed,
                duration: d,
            } => {
                let mut c = RandomSteerConfig {
                    duration: duration(d)?,
                    seed: o.seed.or(*seed).unwrap_or(1),
                    ..Default::default()
                };
                if let Some(q) = rms {
                    c.rms = positive(q, "manoeuvre.rms", Dim::Angle)?;
                }
                if let Some(q) = clip {
                    c.clip = positive(q, "manoeuvre.clip", Dim::Angle)?;
                }
                if let Some(q) = cutoff {
                    c.cutoff_hz = positive(q, "manoeuvre.cutoff", Dim::Frequency)?;
                }
                c.validate().map_err(|e| vehicle_error("manoeuvre", e))?;
                Manoeuvre::random_steer(&c, speed(v, o)?, mu).map_err(path_err)?
            }
            ManoeuvreSpec::Custom(m) => {
                let mut m = (**m).clone();
                m.mu = mu;
                if let Some(v) = o.speed {
                    check_speed(v, "manoeuvre.initial_speed", format!("{v} m/s"))?;
                    m.initial_speed = v;
                    if let SpeedProfile::Constant(_) = m.speed {
                        m.speed = SpeedProfile::Constant(v);
                    }
                }
                m
            }
        };
        Ok((m, driver))
    }
}

impl SpeedProfileSpec {
    fn resolve(&self, v0: f64, duration: f64) -> Result<SpeedProfile, SpecError> {
        let f = |n: &str| format!("speed_profile.{n}");
        let sp = match self {
            SpeedProfileSpec::Hold => SpeedProfile::Constant(v0),
            SpeedProfileSpec::Ramp {
                to,
                start,
                duration,
            } => SpeedProfile::Ramp {
                v0,
                v1: nonneg(to, &f("to"), Dim::Speed)?,
                t0: opt_nonneg(start, &f("start"), 1.0)?,
                duration: nonneg(duration, &f("duration"), Dim::Time)?,
            },
            SpeedProfileSpec::Table { t, v } => {
                if t.is_empty() || t.len() != v.len() {
                    return Err(SpecError::field(
                        &f("v"),
                        format!("{} values", v.len()),
                        format!(
                            "needs one speed per time of `t` ({}), at least one",
                            t.len()
                        ),
                    ));
                }
                let mut points = Vec::with_capacity(t.len());
                for (i, (tq, vq)) in t.iter().zip(v).enumerate() {
                    points.push((
                        tq.si(&f(&format!("t[{i}]")), Dim::Time)?,
                        nonneg(vq, &f(&format!("v[{i}]")), Dim::Speed)?,
                    ));
                }
                SpeedProfile::Table(points)
            }
            SpeedProfileSpec::Coast => SpeedProfile::Coast,
            SpeedProfileSpec::Torque { torque } => {
                SpeedProfile::Torque(torque.si(&f("torque"), Dim::Torque)?)
            }
            SpeedProfileSpec::Brake { start, torque } => SpeedProfile::Brake {
                t0: nonneg(start, &f("start"), Dim::Time)?,
                torque: nonneg(torque, &f("torque"), Dim::Torque)?,
            },
            SpeedProfileSpec::Random {
                min,
                max,
                cutoff,
                seed,
            } => {
                let lo = nonneg(min, &f("min"), Dim::Speed)?;
                let hi = positive(max, &f("max"), Dim::Speed)?;
                if hi <= lo {
                    return Err(SpecError::field(
                        &f("max"),
                        max.as_written(),
                        "must exceed `min`",
                    ));
                }
                let fc = opt(cutoff, &f("cutoff"), Dim::Frequency, 0.02)?;
                if fc >= 50.0 {
                    return Err(SpecError::field(
                        &f("cutoff"),
                        format!("{fc} Hz"),
                        "must be below 50 Hz",
                    ));
                }
                random_speed_profile(lo, hi, fc, duration, seed.unwrap_or(1))
                    .map_err(|e| vehicle_error("speed_profile", e))?
            }
        };
        sp.validate("speed_profile")
            .map_err(|e| vehicle_error("speed_profile", e))?;
        Ok(sp)
    }
}

impl DriverSpec {
    fn resolve(&self) -> Result<PreviewDriver, SpecError> {
        let mut d = match self.model.unwrap_or(DriverKind::OptimalPreview) {
            DriverKind::PurePursuit => PreviewDriver::default(),
            DriverKind::OptimalPreview => {
                let mut o = OptimalPreview::default();
                if let Some(q) = &self.preview_time {
                    o.preview_time = positive(q, "driver.preview_time", Dim::Time)?;
                }
                if let Some(n) = self.points {
                    o.points = n;
                }
                if let Some(k) = self.stiffness_scale {
                    o.stiffness_scale = k;
                }
                o.validate().map_err(|e| vehicle_error("driver", e))?;
                PreviewDriver::optimal_preview(o)
            }
        };
        if let Some(q) = &self.min_lookahead {
            d.min_lookahead = positive(q, "driver.min_lookahead", Dim::Length)?;
        }
        if let Some(q) = &self.lookahead_time {
            d.lookahead_time = positive(q, "driver.lookahead_time", Dim::Time)?;
        }
        Ok(d)
    }
}

impl SensorsSpec {
    fn resolve(&self, seed: Option<u64>) -> Result<SensorConfig, SpecError> {
        let base = match self.noise.unwrap_or(Noise::Default) {
            Noise::Default => SensorConfig::default(),
            Noise::Ideal => SensorConfig::ideal(),
        };
        let mut s: SensorConfig = super::vehicle::overlay("sensors", &base, &self.fields)?;
        s.seed = seed.or(self.seed).unwrap_or(1);
        s.validate().map_err(|e| vehicle_error("sensors", e))?;
        Ok(s)
    }
}

impl FaultSpec {
    fn resolve(&self, i: usize) -> Result<ScheduledFault, SpecError> {
        let field = |name: &str| format!("faults[{i}].{name}");
        let at = nonneg(&self.at, &field("at"), Dim::Time)?;
        let value = |dim| -> Result<(f64, &Quantity), SpecError> {
            let q = self.value.as_ref().ok_or_else(|| {
                SpecError::field(
                    &field("value"),
                    "(missing)",
                    format!("{:?} needs a value", self.kind),
                )
            })?;
            Ok((q.si(&field("value"), dim)?, q))
        };
        let no_value = || -> Result<(), SpecError> {
            match &self.value {
                Some(q) => Err(SpecError::field(
                    &field("value"),
                    q.as_written(),
                    format!("{:?} takes no value", self.kind),
                )),
                None => Ok(()),
            }
        };
        let fault = match self.kind {
            FaultKind::Stuck => {
                no_value()?;
                SteeringFault::Stuck
            }
            FaultKind::Failure => {
                no_value()?;
                SteeringFault::CompleteFailure
            }
            FaultKind::GainLoss => {
                let (k, q) = value(Dim::Ratio)?;
                if !(0.0..=1.0).contains(&k) {
                    return Err(SpecError::field(
                        &field("value"),
                        q.as_written(),
                        "gain must lie in [0, 1]",
                    ));
                }
                SteeringFault::GainLoss(k)
            }
            FaultKind::Bias => SteeringFault::Bias(value(Dim::Angle)?.0),
            FaultKind::RateLimit => {
                let (r, q) = value(Dim::AngularRate)?;
                if r <= 0.0 {
                    return Err(SpecError::field(
                        &field("value"),
                        q.as_written(),
                        "must be > 0",
                    ));
                }
                SteeringFault::RateLimit(r)
            }
        };
        Ok(ScheduledFault { at, fault })
    }
}

impl ChannelSpec {
    /// The channel; `delay_bound` (a campaign's delay axis) replaces the
    /// upper bound τ_hi of the delay model.
    pub fn resolve(&self, delay_bound: Option<f64>) -> Result<ChannelConfig, SpecError> {
        let period = match &self.period {
            Some(q) => positive(q, "channel.period", Dim::Time)?,
            None => 2.5e-3,
        };
        let t = |q: &Quantity, n: &str| nonneg(q, &format!("channel.delay.{n}"), Dim::Time);
        let mut delay = match &self.delay {
            None => DelayModel::Constant(0.030),
            Some(DelayField::Constant(q)) => {
                DelayModel::Constant(nonneg(q, "channel.delay", Dim::Time)?)
            }
            Some(DelayField::Model(DelaySpec::Constant { delay })) => {
                DelayModel::Constant(t(delay, "delay")?)
            }
            Some(DelayField::Model(DelaySpec::Uniform { min, max })) => DelayModel::Uniform {
                lo: t(min, "min")?,
                hi: t(max, "max")?,
            },
            Some(DelayField::Model(DelaySpec::ShiftedExponential { shift, mean, max })) => {
                DelayModel::ShiftedExponential {
                    shift: t(shift, "shift")?,
                    mean: positive(mean, "channel.delay.mean", Dim::Time)?,
                    max: t(max, "max")?,
                }
            }
        };
        if let Some(b) = delay_bound {
            if !(b.is_finite() && b >= 0.0) {
                return Err(SpecError::field(
                    "sweep.delay",
                    format!("{b} s"),
                    "must be >= 0",
                ));
            }
            delay = match delay {
                DelayModel::Constant(_) => DelayModel::Constant(b),
                DelayModel::Uniform { lo, .. } => DelayModel::Uniform {
                    lo: lo.min(b),
                    hi: b,
                },
                DelayModel::ShiftedExponential { shift, mean, .. } => {
                    DelayModel::ShiftedExponential {
                        shift: shift.min(b),
                        mean,
                        max: b,
                    }
                }
            };
        }
        if delay.upper_bound() > 1.0 {
            return Err(SpecError::field(
                "channel.delay",
                format!("{} s", delay.upper_bound()),
                "delay bound must be at most 1 s",
            ));
        }
        let p = self.dropout.unwrap_or(0.0);
        if !(p.is_finite() && (0.0..1.0).contains(&p)) {
            return Err(SpecError::field(
                "channel.dropout",
                format!("{p}"),
                "must lie in [0, 1)",
            ));
        }
        let max_consecutive = match &self.max_consecutive {
            None => 4,
            Some(Consecutive::Count(n)) => usize::try_from(*n).unwrap_or(usize::MAX),
            Some(Consecutive::Word(w)) if w == "unbounded" => usize::MAX,
            Some(Consecutive::Word(w)) => {
                return Err(SpecError::field(
                    "channel.max_consecutive",
                    format!("\"{w}\""),
                    "a count or \"unbounded\"",
                ))
            }
        };
        let cfg = ChannelConfig {
            period,
            delay,
            dropout: if p > 0.0 {
                DropoutModel::Bernoulli { p, max_consecutive }
            } else {
                DropoutModel::None
            },
            seed: self.seed.unwrap_or(1),
        };
        cfg.validate().map_err(|e| vehicle_error("channel", e))?;
        Ok(cfg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::parse_toml;
    use lpvev_vehicle::presets;

    const HEAD: &str = "[vehicle]\npreset = \"egv_ch2\"\n[road]\nmu = 0.8\n";

    fn spec(body: &str) -> ScenarioSpec {
        parse_toml(std::path::Path::new("s.toml"), &format!("{HEAD}{body}"))
            .unwrap_or_else(|e| panic!("{e}"))
    }

    fn resolve(body: &str) -> Result<Scenario, SpecError> {
        spec(body).resolve_with(&Overrides::default())
    }

    fn profile(s: &Scenario) -> &SteerProfile {
        match &s.manoeuvre.steering {
            Steering::OpenLoop(p) => p,
            Steering::FollowPath(_) => panic!("open loop expected"),
        }
    }

    fn path(s: &Scenario) -> &Path {
        match &s.manoeuvre.steering {
            Steering::FollowPath(p) => p,
            Steering::OpenLoop(_) => panic!("path expected"),
        }
    }

    #[test]
    fn open_loop_manoeuvres_with_hand_wheel_angles() {
        // egv_ch2 has i_s = 18: 36° at the hand wheel is 2° at the road wheel.
        let s = resolve(
            "[manoeuvre]\nkind = \"j_turn\"\nspeed = \"54 km/h\"\namplitude = \"36 deg\"\nrate = \"180 deg/s\"\nstart = \"0.5 s\"\nhand_wheel = true\nduration = \"3 s\"\n",
        )
        .unwrap();
        let p = profile(&s);
        assert!((p.delta(10.0) - 2f64.to_radians()).abs() < 1e-15);
        // Ramp at 10°/s road wheel: 1° after 0.1 s past the start.
        assert!((p.delta(0.6) - 1f64.to_radians()).abs() < 1e-12);
        assert_eq!(p.delta(0.49), 0.0);
        assert_eq!(s.manoeuvre.initial_speed, 15.0);
        let s = resolve(
            "[manoeuvre]\nkind = \"sine_with_dwell\"\namplitude = \"5 deg\"\n[speed_profile]\nkind = \"brake\"\nstart = \"2 s\"\ntorque = \"800 N*m\"\n",
        )
        .unwrap();
        let a = 5f64.to_radians();
        let p = profile(&s);
        // First peak a quarter period after the start, then −A held during the dwell.
        assert!((p.delta(1.0 + 0.25 / 0.7) - a).abs() < 1e-12);
        assert!((p.delta(1.0 + 0.75 / 0.7 + 0.25) + a).abs() < 1e-12);
        assert!((s.manoeuvre.initial_speed - 80.0 / 3.6).abs() < 1e-12);
        assert_eq!(s.manoeuvre.duration, 6.0);
        assert_eq!(
            s.manoeuvre.speed,
            SpeedProfile::Brake {
                t0: 2.0,
                torque: 800.0
            }
        );
        let s = resolve(
            "[manoeuvre]\nkind = \"single_lane_change\"\nspeed = 20\namplitude = \"1 deg\"\nperiod = \"3 s\"\n",
        )
        .unwrap();
        assert!((profile(&s).delta(1.75) - 1f64.to_radians()).abs() < 1e-12);
        assert_eq!(profile(&s).delta(4.5), 0.0);
        assert_eq!(s.manoeuvre.duration, 7.0);
    }

    #[test]
    fn path_manoeuvres_and_the_preview_driver() {
        // Constant curvature 0.02 1/m from s = 0: the heading after 100 m is 2 rad.
        let s = resolve(
            "[manoeuvre]\nkind = \"path\"\nspeed = 10\ns = [0, 200]\nkappa = [0.02, 0.02]\nlength = \"150 m\"\n[driver]\nmodel = \"optimal_preview\"\npreview_time = \"0.6 s\"\npoints = 8\n",
        )
        .unwrap();
        let p = path(&s);
        let k = p.s.iter().position(|&x| (x - 100.0).abs() < 1e-9).unwrap();
        assert!((p.psi[k] - 2.0).abs() < 1e-9, "{}", p.psi[k]);
        assert!((s.manoeuvre.duration - 13.0).abs() < 1e-12);
        let d = s.driver.as_ref().unwrap();
        assert_eq!(
            d.model,
            lpvev_vehicle::manoeuvre::DriverModel::OptimalPreview(OptimalPreview {
                preview_time: 0.6,
                points: 8,
                stiffness_scale: 1.0
            })
        );
        let s = resolve(
            "[manoeuvre]\nkind = \"constant_radius\"\nradius = \"40 m\"\nspeed = 5\nfinal_speed = 12\naccel = 0.1\n",
        )
        .unwrap();
        assert!((path(&s).kappa.last().unwrap() - 1.0 / 40.0).abs() < 1e-12);
        let s = resolve(
            "[manoeuvre]\nkind = \"iso_double_lane_change\"\nspeed = \"60 km/h\"\nplanned = true\n",
        )
        .unwrap();
        assert!(matches!(
            s.driver.unwrap().model,
            lpvev_vehicle::manoeuvre::DriverModel::OptimalPreview(_)
        ));
        let s = resolve(
            "[manoeuvre]\nkind = \"single_lane_change_path\"\nspeed = 20\noffset = \"3 m\"\n",
        )
        .unwrap();
        // The path ends 3 m to the left, heading back along +X.
        assert!((path(&s).y.last().unwrap() - 3.0).abs() < 0.01);
        assert!(path(&s).psi.last().unwrap().abs() < 1e-6);
        // Errors name the field.
        for (body, field) in [
            ("kind = \"path\"\nspeed = 10\ns = [0, 50, 40]\nkappa = [0, 0.01, 0]\n", "manoeuvre.s[2]"),
            ("kind = \"path\"\nspeed = 10\ns = [0]\nkappa = [0, 1]\n", "manoeuvre.kappa"),
            ("kind = \"path\"\nspeed = 10\ns = [0]\nkappa = [3]\n", "manoeuvre.kappa[0]"),
            ("kind = \"constant_radius\"\nradius = 40\nspeed = 12\nfinal_speed = 5\naccel = 0.1\n", "manoeuvre.final_speed"),
            ("kind = \"iso_double_lane_change\"\nspeed = 20\nmargin = 0.1\n", "manoeuvre.margin"),
        ] {
            let e = resolve(&format!("[manoeuvre]\n{body}")).unwrap_err();
            assert_eq!(e.field, field, "{body}: {e}");
        }
        let e = resolve("[manoeuvre]\nkind = \"sine\"\nspeed = 10\namplitude = 0.01\nperiod = 2\nduration = 5\n[driver]\nmodel = \"pure_pursuit\"\n").unwrap_err();
        assert_eq!(e.field, "driver");
    }

    #[test]
    fn a_custom_manoeuvre_is_the_simulator_type_verbatim() {
        let m = Manoeuvre::ch7_s1(&presets::fwia_ch7(), 20f64.to_radians());
        let body = format!(
            "[manoeuvre]\nkind = \"custom\"\n{}",
            toml::to_string(&m).unwrap()
        )
        .replace("[steering", "[manoeuvre.steering")
        .replace("[speed", "[manoeuvre.speed");
        let s = resolve(&body).unwrap_or_else(|e| panic!("{e}\n{body}"));
        // The road friction of the scenario wins.
        assert_eq!(
            s.manoeuvre,
            Manoeuvre {
                mu: 0.8,
                ..m.clone()
            }
        );
        let e = resolve(&body.replace("duration = 6.0", "duration = -1.0")).unwrap_err();
        assert_eq!(
            (e.field.as_str(), e.value.as_str()),
            ("manoeuvre.duration", "-1")
        );
    }

    #[test]
    fn speed_profiles_resolve_and_are_checked() {
        let base = "[manoeuvre]\nkind = \"sine\"\nspeed = 10\namplitude = 0.01\nperiod = 2\nduration = 5\n[speed_profile]\n";
        let s = resolve(&format!(
            "{base}kind = \"ramp\"\nto = \"72 km/h\"\nduration = 4\n"
        ))
        .unwrap();
        assert_eq!(s.manoeuvre.speed.v_ref(3.0), Some(15.0));
        let s = resolve(&format!(
            "{base}kind = \"table\"\nt = [0, \"2 s\"]\nv = [10, \"36 km/h\"]\n"
        ))
        .unwrap();
        assert_eq!(
            s.manoeuvre.speed,
            SpeedProfile::Table(vec![(0.0, 10.0), (2.0, 10.0)])
        );
        let s = resolve(&format!(
            "{base}kind = \"random\"\nmin = 5\nmax = 15\nseed = 3\n"
        ))
        .unwrap();
        let SpeedProfile::Table(points) = &s.manoeuvre.speed else {
            panic!("table expected")
        };
        assert!(points
            .iter()
            .all(|p| (5.0 - 1e-9..=15.0 + 1e-9).contains(&p.1)));
        assert_eq!(
            resolve(&format!("{base}kind = \"coast\"\n"))
                .unwrap()
                .manoeuvre
                .speed,
            SpeedProfile::Coast
        );
        for (body, field) in [
            (
                "kind = \"table\"\nt = [0, 1]\nv = [10]\n",
                "speed_profile.v",
            ),
            (
                "kind = \"table\"\nt = [1, 0]\nv = [10, 10]\n",
                "speed_profile.Table[1].t",
            ),
            (
                "kind = \"brake\"\nstart = 1\ntorque = -5\n",
                "speed_profile.torque",
            ),
            (
                "kind = \"random\"\nmin = 15\nmax = 5\n",
                "speed_profile.max",
            ),
        ] {
            let e = resolve(&format!("{base}{body}")).unwrap_err();
            assert_eq!(e.field, field, "{body}: {e}");
        }
    }

    #[test]
    fn faults_of_every_kind() {
        let base = "[manoeuvre]\nkind = \"sine\"\nspeed = 10\namplitude = 0.01\nperiod = 2\nduration = 5\n";
        let s = resolve(&format!(
            "{base}[[faults]]\nat = 1\nkind = \"stuck\"\n[[faults]]\nat = 2\nkind = \"failure\"\n[[faults]]\nat = \"2500 ms\"\nkind = \"bias\"\nvalue = \"1 deg\"\n[[faults]]\nat = 3\nkind = \"gain_loss\"\nvalue = \"60 %\"\n[[faults]]\nat = 3\nkind = \"rate_limit\"\nvalue = \"10 deg/s\"\n"
        ))
        .unwrap();
        let f: Vec<SteeringFault> = s.faults.iter().map(|f| f.fault).collect();
        assert_eq!(
            f,
            vec![
                SteeringFault::Stuck,
                SteeringFault::CompleteFailure,
                SteeringFault::Bias(1f64.to_radians()),
                SteeringFault::GainLoss(0.6),
                SteeringFault::RateLimit(10f64.to_radians())
            ]
        );
        assert_eq!(s.faults[2].at, 2.5);
        for (body, field, value) in [
            ("kind = \"stuck\"\nvalue = 1", "faults[0].value", "1"),
            (
                "kind = \"bias\"\nvalue = \"90 deg\"",
                "faults[0].Bias",
                "1.5707963267948966",
            ),
            ("kind = \"bias\"", "faults[0].value", "(missing)"),
        ] {
            let e = resolve(&format!("{base}[[faults]]\nat = 1\n{body}\n")).unwrap_err();
            assert_eq!((e.field.as_str(), e.value.as_str()), (field, value), "{e}");
        }
    }

    #[test]
    fn channel_delay_models_dropout_bound_and_the_delay_override() {
        let base = "[manoeuvre]\nkind = \"sine\"\nspeed = 10\namplitude = 0.01\nperiod = 2\nduration = 5\n[channel]\n";
        let s = resolve(&format!(
            "{base}delay = {{ kind = \"uniform\", min = \"5 ms\", max = \"40 ms\" }}\ndropout = 0.2\nmax_consecutive = \"unbounded\"\n"
        ))
        .unwrap();
        let c = s.channel.unwrap();
        assert_eq!(
            c.delay,
            DelayModel::Uniform {
                lo: 0.005,
                hi: 0.04
            }
        );
        assert_eq!(
            c.dropout,
            DropoutModel::Bernoulli {
                p: 0.2,
                max_consecutive: usize::MAX
            }
        );
        // A campaign's delay bound replaces τ_hi (and lowers τ_lo if needed).
        let sp = spec(&format!(
            "{base}delay = {{ kind = \"shifted_exponential\", shift = \"5 ms\", mean = \"10 ms\", max = \"40 ms\" }}\n"
        ));
        let o = Overrides {
            delay: Some(0.002),
            ..Default::default()
        };
        assert_eq!(
            sp.resolve_with(&o).unwrap().channel.unwrap().delay,
            DelayModel::ShiftedExponential {
                shift: 0.002,
                mean: 0.01,
                max: 0.002
            }
        );
        let c = resolve(&format!("{base}delay = \"10 ms\"\n"))
            .unwrap()
            .channel
            .unwrap();
        assert_eq!(
            (c.delay, c.dropout),
            (DelayModel::Constant(0.01), DropoutModel::None)
        );
        for (body, field) in [
            (
                "max_consecutive = \"often\"\ndropout = 0.1",
                "channel.max_consecutive",
            ),
            ("delay = \"2 s\"", "channel.delay"),
            (
                "delay = { kind = \"uniform\", min = \"40 ms\", max = \"5 ms\" }",
                "channel.delay.hi",
            ),
            ("dropout = 1.0", "channel.dropout"),
        ] {
            let e = resolve(&format!("{base}{body}\n")).unwrap_err();
            assert_eq!(e.field, field, "{body}: {e}");
        }
        // A delay axis without a channel.
        let e = spec("[manoeuvre]\nkind = \"sine\"\nspeed = 10\namplitude = 0.01\nperiod = 2\nduration = 5\n")
            .resolve_with(&o)
            .unwrap_err();
        assert_eq!(e.field, "sweep.delay");
    }

    #[test]
    fn sensor_fields_replace_the_base_set() {
        let base = "[manoeuvre]\nkind = \"sine\"\nspeed = 10\namplitude = 0.01\nperiod = 2\nduration = 5\n[sensors]\nnoise = \"ideal\"\nseed = 4\n";
        let s = resolve(&format!(
            "{base}accel_sigma = 0.1\nvx_from_wheels = \"MeanRear\"\n[sensors.gyro]\nlowpass_hz = 10.0\nsigma = 0.01\n[sensors.gps]\nlatency = 0.1\n"
        ))
        .unwrap();
        let mut want = SensorConfig::ideal();
        want.seed = 4;
        want.accel_sigma = 0.1;
        want.vx_from_wheels = lpvev_vehicle::sensors::VxFromWheels::MeanRear;
        want.gyro.lowpass_hz = Some(10.0);
        want.gyro.sigma = 0.01;
        want.gps.latency = 0.1;
        assert_eq!(s.sensors, want);
        let e = resolve(&format!("{base}[sensors.gyro]\nsigmaa = 0.01\n")).unwrap_err();
        assert_eq!(e.field, "sensors.gyro.sigmaa", "{e}");
        let e = resolve(&format!("{base}[sensors.gyro]\nsigma = -0.01\n")).unwrap_err();
        assert_eq!(
            (e.field.as_str(), e.value.as_str()),
            ("sensors.gyro.sigma", "-0.01")
        );
        let e = resolve(&format!("{base}accel_sigma = \"lots\"\n")).unwrap_err();
        assert_eq!(
            (e.field.as_str(), e.value.as_str()),
            ("sensors.accel_sigma", "\"lots\""),
            "{e}"
        );
    }

    #[test]
    fn a_full_vehicle_table_and_preset_fields() {
        let man = "[manoeuvre]\nkind = \"sine\"\nspeed = 10\namplitude = 0.01\nperiod = 2\nduration = 5\n[road]\nmu = 0.8\n";
        let p = presets::car_ch5();
        let table = toml::to_string(&p).unwrap();
        let full = |t: &str| -> String {
            let mut out = String::from("[vehicle]\n");
            for l in t.lines() {
                out.push_str(&l.replacen('[', "[vehicle.", 1));
                out.push('\n');
            }
            format!("{out}{man}")
        };
        let read = |text: &str| -> Result<Scenario, SpecError> {
            parse_toml::<ScenarioSpec>(std::path::Path::new("s.toml"), text)
                .unwrap_or_else(|e| panic!("{e}"))
                .resolve_with(&Overrides::default())
        };
        assert_eq!(read(&full(&table)).unwrap().params, p);
        // A unit-aware field of the full table.
        let s = read(&full(&table.replacen("\nm = 1500.0", "\nm = \"1.6 t\"", 1))).unwrap();
        assert_eq!(s.params.m, 1600.0);
        let e = read(&full(&table.replacen("\nh_cg = ", "\nhcg = ", 1))).unwrap_err();
        assert!(e.field.starts_with("vehicle"), "{e}");
        assert!(e.reason.contains("hcg") || e.field.contains("hcg"), "{e}");
        // Preset with other fields of the parameter set.
        let s = read(&format!(
            "[vehicle]\npreset = \"car_ch5\"\nh_cg = 0.6\n[vehicle.motor]\nt_max = 300.0\n{man}"
        ))
        .unwrap();
        assert_eq!((s.params.h_cg, s.params.motor.t_max), (0.6, 300.0));
        assert_eq!(s.params.motor.gain, p.motor.gain);
        let e = read(&format!(
            "[vehicle]\npreset = \"car_ch5\"\n[vehicle.motor]\nt_maxx = 300.0\n{man}"
        ))
        .unwrap_err();
        assert_eq!(e.field, "vehicle.motor.t_maxx", "{e}");
        let e = read(&format!("[vehicle]\npreset = \"car_ch5\"\nfr = 0.5\n{man}")).unwrap_err();
        assert_eq!((e.field.as_str(), e.value.as_str()), ("vehicle.fr", "0.5"));
        let e = read(&format!("[vehicle]\nm = 1000\n{man}")).unwrap_err();
        assert!(e.field.starts_with("vehicle"), "{e}");
    }
}
