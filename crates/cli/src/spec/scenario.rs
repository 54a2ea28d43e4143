//! The scenario of `lpvev simulate` and `lpvev campaign`: vehicle,
//! manoeuvre, road friction, sensors, steering faults and the networked
//! channel, mapped onto the simulator's API (`lpvev_vehicle`).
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

use lpvev_vehicle::manoeuvre::{
    Manoeuvre, RandomSteerConfig, SpeedProfile, SteerProfile, Steering,
};
use lpvev_vehicle::network::{ChannelConfig, DelayModel, DropoutModel};
use lpvev_vehicle::plant::{ScheduledFault, SteeringFault};
use lpvev_vehicle::sensors::SensorConfig;
use lpvev_vehicle::VehicleParams;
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
    /// Integration settings (optional).
    #[serde(default)]
    pub simulation: SimulationSpec,
}

/// `[manoeuvre]`: `kind` selects the variant.  Angles are road-wheel angles.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ManoeuvreSpec {
    /// Ramp to `amplitude` at `rate` from t = 1 s, then held; speed held.
    StepSteer {
        /// Speed [m/s].
        speed: Quantity,
        /// Final road-wheel angle [rad].
        amplitude: Quantity,
        /// Ramp rate [rad/s].
        rate: Quantity,
        /// Duration [s].
        duration: Quantity,
    },
    /// `cycles` periods of `amplitude · sin(2π(t − start)/period)`; speed held.
    Sine {
        /// Speed [m/s].
        speed: Quantity,
        /// Road-wheel amplitude [rad].
        amplitude: Quantity,
        /// Period [s].
        period: Quantity,
        /// Number of periods (default 1).
        cycles: Option<f64>,
        /// Start [s] (default 1 s).
        start: Option<Quantity>,
        /// Duration [s].
        duration: Quantity,
    },
    /// ISO 3888-2 double lane change with the preview driver, coasting from `speed`.
    IsoDoubleLaneChange {
        /// Entry speed [m/s].
        speed: Quantity,
    },
    /// Band-limited random steering (chapters 2–4) at constant speed.
    RandomSteer {
        /// Speed [m/s].
        speed: Quantity,
        /// RMS road-wheel angle before clipping [rad] (default 0.06 rad).
        rms: Option<Quantity>,
        /// Cut-off frequency [Hz] (default 0.4 Hz).
        cutoff: Option<Quantity>,
        /// Seed of the steering sequence (default 1).
        seed: Option<u64>,
        /// Duration [s].
        duration: Quantity,
    },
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

/// `[sensors]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SensorsSpec {
    /// `default` (default) or `ideal`.
    pub noise: Option<Noise>,
    /// Seed of the sensor noise streams (default 1).
    pub seed: Option<u64>,
}

/// The kind of a steering fault.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// Road-wheel angle frozen (no `value`).
    Stuck,
    /// Effectiveness loss, `value` = remaining gain in [0, 1].
    GainLoss,
    /// Offset of the command, `value` [rad].
    Bias,
    /// Extra rate limit, `value` [rad/s] > 0.
    RateLimit,
}

/// One `[[faults]]` table.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// Start time [s].
    pub at: Quantity,
    /// `stuck`, `gain_loss`, `bias`, `rate_limit`.
    pub kind: FaultKind,
    /// The fault's number (see [`FaultKind`]); unit by kind.
    pub value: Option<Quantity>,
}

/// `[channel]`: sensor → designed block network (constant delay, Bernoulli dropouts).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelSpec {
    /// Sampling period [s] (default 2.5 ms).
    pub period: Option<Quantity>,
    /// Constant delay [s] (default 30 ms).
    pub delay: Option<Quantity>,
    /// Packet-loss probability in [0, 1) (default 0).
    pub dropout: Option<f64>,
    /// Bound on consecutive losses (default 4).
    pub max_consecutive: Option<usize>,
    /// Seed of the channel streams (default 1).
    pub seed: Option<u64>,
}

/// `[simulation]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// Plant integration step [s] (default 1 ms; 0.1–5 ms).
    pub step: Option<Quantity>,
}

/// A scenario resolved into simulator objects.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// Vehicle parameters.
    pub params: VehicleParams,
    /// The manoeuvre.
    pub manoeuvre: Manoeuvre,
    /// Sensor settings.
    pub sensors: SensorConfig,
    /// Scheduled steering faults.
    pub faults: Vec<ScheduledFault>,
    /// The channel, if any.
    pub channel: Option<ChannelConfig>,
    /// Plant step [s].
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
    /// Seed of the sensor noise (and of the random steering, if any).
    pub seed: Option<u64>,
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
        let manoeuvre = self.manoeuvre.resolve(&params, mu, o)?;
        let noise = self.sensors.noise.unwrap_or(Noise::Default);
        let mut sensors = match noise {
            Noise::Default => SensorConfig::default(),
            Noise::Ideal => SensorConfig::ideal(),
        };
        sensors.seed = o.seed.or(self.sensors.seed).unwrap_or(1);
        let faults = self
            .faults
            .iter()
            .enumerate()
            .map(|(i, f)| f.resolve(i))
            .collect::<Result<Vec<_>, _>>()?;
        let channel = self.channel.as_ref().map(|c| c.resolve()).transpose()?;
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

fn speed(q: &Quantity, o: &Overrides) -> Result<f64, SpecError> {
    let v = match o.speed {
        Some(v) => v,
        None => positive(q, "manoeuvre.speed", Dim::Speed)?,
    };
    if !(v > 0.5 && v < 80.0) {
        return Err(SpecError::field(
            "manoeuvre.speed",
            format!("{v} m/s"),
            "must lie in (0.5, 80) m/s",
        ));
    }
    Ok(v)
}

impl ManoeuvreSpec {
    fn resolve(&self, p: &VehicleParams, mu: f64, o: &Overrides) -> Result<Manoeuvre, SpecError> {
        let angle = |q: &Quantity, name: &str| -> Result<f64, SpecError> {
            let field = format!("manoeuvre.{name}");
            let a = q.si(&field, Dim::Angle)?;
            if a.abs() > 0.6 {
                return Err(SpecError::field(
                    &field,
                    q.as_written(),
                    "road-wheel angle must be within ±0.6 rad (34°)",
                ));
            }
            Ok(a)
        };
        Ok(match self {
            ManoeuvreSpec::StepSteer {
                speed: v,
                amplitude,
                rate,
                duration: d,
            } => Manoeuvre::step_steer(
                speed(v, o)?,
                angle(amplitude, "amplitude")?,
                positive(rate, "manoeuvre.rate", Dim::AngularRate)?,
                mu,
                duration(d)?,
            ),
            ManoeuvreSpec::Sine {
                speed: v,
                amplitude,
                period,
                cycles,
                start,
                duration: d,
            } => {
                let v = speed(v, o)?;
                let cycles = cycles.unwrap_or(1.0);
                if !(cycles.is_finite() && cycles > 0.0) {
                    return Err(SpecError::field(
                        "manoeuvre.cycles",
                        format!("{cycles}"),
                        "must be > 0",
                    ));
                }
                Manoeuvre {
                    name: "sine".into(),
                    steering: Steering::OpenLoop(SteerProfile::Sine {
                        t0: match start {
                            Some(q) => nonneg(q, "manoeuvre.start", Dim::Time)?,
                            None => 1.0,
                        },
                        amplitude: angle(amplitude, "amplitude")?,
                        period: positive(period, "manoeuvre.period", Dim::Time)?,
                        cycles,
                    }),
                    speed: SpeedProfile::Constant(v),
                    mu,
                    initial_speed: v,
                    duration: duration(d)?,
                }
            }
            ManoeuvreSpec::IsoDoubleLaneChange { speed: v } => {
                Manoeuvre::iso_double_lane_change(p, speed(v, o)?, mu).map_err(|e| {
                    SpecError::field("manoeuvre", "iso_double_lane_change", e.to_string())
                })?
            }
            ManoeuvreSpec::RandomSteer {
                speed: v,
                rms,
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
                if let Some(q) = cutoff {
                    c.cutoff_hz = positive(q, "manoeuvre.cutoff", Dim::Frequency)?;
                }
                Manoeuvre::random_steer(&c, speed(v, o)?, mu)
                    .map_err(|e| SpecError::field("manoeuvre", "random_steer", e.to_string()))?
            }
        })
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
        let fault = match self.kind {
            FaultKind::Stuck => SteeringFault::Stuck,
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
    fn resolve(&self) -> Result<ChannelConfig, SpecError> {
        let period = match &self.period {
            Some(q) => positive(q, "channel.period", Dim::Time)?,
            None => 2.5e-3,
        };
        let delay = match &self.delay {
            Some(q) => nonneg(q, "channel.delay", Dim::Time)?,
            None => 0.030,
        };
        let p = self.dropout.unwrap_or(0.0);
        if !(p.is_finite() && (0.0..1.0).contains(&p)) {
            return Err(SpecError::field(
                "channel.dropout",
                format!("{p}"),
                "must lie in [0, 1)",
            ));
        }
        let cfg = ChannelConfig {
            period,
            delay: DelayModel::Constant(delay),
            dropout: if p > 0.0 {
                DropoutModel::Bernoulli {
                    p,
                    max_consecutive: self.max_consecutive.unwrap_or(4),
                }
            } else {
                DropoutModel::None
            },
            seed: self.seed.unwrap_or(1),
        };
        cfg.validate()
            .map_err(|e| SpecError::field("channel", "(table)", e.to_string()))?;
        Ok(cfg)
    }
}
