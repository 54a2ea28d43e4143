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

pub mod channel;
pub mod driver;
pub mod faults;
pub mod manoeuvre;
pub mod sensors;
pub mod speed_profile;
#[cfg(test)]
mod tests;

use lpvev_vehicle::manoeuvre::{Manoeuvre, PreviewDriver, Steering};
use lpvev_vehicle::network::ChannelConfig;
use lpvev_vehicle::plant::ScheduledFault;
use lpvev_vehicle::sensors::SensorConfig;
use lpvev_vehicle::{VehicleError, VehicleParams};
use serde::{Deserialize, Serialize};

use super::quantity::{nonneg, positive, Dim, Quantity};
use super::vehicle::VehicleSpec;
use super::SpecError;

pub use channel::ChannelSpec;
pub use driver::DriverSpec;
pub use faults::FaultSpec;
pub use manoeuvre::ManoeuvreSpec;
pub use sensors::SensorsSpec;
pub use speed_profile::SpeedProfileSpec;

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

/// `[road]`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RoadSpec {
    /// Tyre–road friction coefficient μ, in (0, 1.5].
    pub mu: f64,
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
        let mut params = self.vehicle.resolve_plant()?;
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
