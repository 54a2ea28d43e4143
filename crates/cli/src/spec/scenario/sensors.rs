//! The `[sensors]` table: a base sensor set (the simulator's default noise
//! or ideal sensors), its seed, and any `SensorConfig` field replacing the
//! base value.

use lpvev_vehicle::sensors::SensorConfig;
use serde::{Deserialize, Serialize};

use super::super::SpecError;
use super::vehicle_error;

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

impl SensorsSpec {
    pub(super) fn resolve(&self, seed: Option<u64>) -> Result<SensorConfig, SpecError> {
        let base = match self.noise.unwrap_or(Noise::Default) {
            Noise::Default => SensorConfig::default(),
            Noise::Ideal => SensorConfig::ideal(),
        };
        let mut s: SensorConfig = super::super::vehicle::overlay("sensors", &base, &self.fields)?;
        s.seed = seed.or(self.seed).unwrap_or(1);
        s.validate().map_err(|e| vehicle_error("sensors", e))?;
        Ok(s)
    }
}
