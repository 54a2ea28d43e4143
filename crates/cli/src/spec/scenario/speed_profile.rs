//! The `[speed_profile]` table: a speed profile replacing the manoeuvre's
//! (hold, ramp, table, coast, torque, brake, random reference).

use lpvev_vehicle::manoeuvre::{random_speed_profile, SpeedProfile};
use serde::{Deserialize, Serialize};

use super::super::quantity::{nonneg, positive, Dim, Quantity};
use super::super::SpecError;
use super::{opt, opt_nonneg, vehicle_error};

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

impl SpeedProfileSpec {
    pub(super) fn resolve(&self, v0: f64, duration: f64) -> Result<SpeedProfile, SpecError> {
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
