//! The column map of `lpvev replay LOG.csv --map columns.toml`: which CSV
//! column holds each signal the observer needs, and in which unit.
//!
//! ```toml
//! [time]
//! column = "t_s"
//! unit = "s"
//!
//! [yaw_rate]
//! column = "r_meas_radps"
//! unit = "rad/s"
//!
//! [speed]
//! column = "vx_wheel_mps"
//! unit = "m/s"
//!
//! [steering]
//! column = "delta_sw_meas_rad"
//! unit = "rad"
//! hand_wheel_ratio = 16.0
//!
//! [lateral_acceleration]     # optional; read by `lpvev identify`
//! column = "ay_meas_mps2"
//! unit = "m/s^2"             # "m/s^2", "m/s²" or "g"
//! ```
//!
//! With `[lateral_acceleration]`, an optional `[roll_angle]` or
//! `[roll_rate]` column removes the gravity the rolled accelerometer
//! senses (docs/theory/ch3.md#output-error).
//!
//! A design with a GNSS anchor (`recipe.gnss_crossover`) replays with a
//! `[gnss]` table: the receiver's lateral velocity in the body axes, held
//! between its samples (each change of the value is a new sample, as is
//! the first row), and its latency, the time from a sample's measurement
//! to its first row (docs/theory/kinematic_blend.md#gnss):
//!
//! ```toml
//! [gnss]
//! column = "vy_gps_mps"
//! unit = "m/s"               # a speed unit
//! latency = 0.05             # s, ≥ 0 (default 0)
//! ```

use serde::{Deserialize, Serialize};

use super::quantity::Dim;
use super::SpecError;

/// One signal: the column's header name and the unit of its numbers.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ColumnSpec {
    /// Header name of the column (exact match).
    pub column: String,
    /// Unit of the values (see the quantity table; default the SI unit).
    pub unit: Option<String>,
}

/// `[steering]`: a road-wheel or hand-wheel angle.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SteeringColumnSpec {
    /// Header name of the column.
    pub column: String,
    /// Unit of the values: `rad` (default) or `deg`.
    pub unit: Option<String>,
    /// When the column is the hand-wheel angle: the steering ratio
    /// `i_s = δ_sw/δ` that turns it into the road-wheel angle.  Omit for a
    /// road-wheel angle.
    pub hand_wheel_ratio: Option<f64>,
}

/// `[reference]`: optional true signals (from a simulation or a reference
/// sensor) the estimates are compared with.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// True sideslip angle `β` `[rad]`.
    pub sideslip: Option<ColumnSpec>,
    /// True yaw rate `r` [rad/s].
    pub yaw_rate: Option<ColumnSpec>,
}

/// The whole column map.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ColumnMap {
    /// Time stamps `[s]`, strictly increasing.
    pub time: ColumnSpec,
    /// Measured yaw rate [rad/s] (the observer's output `y`).
    pub yaw_rate: ColumnSpec,
    /// Measured longitudinal speed [m/s] (the scheduling parameter).
    pub speed: ColumnSpec,
    /// Measured steering angle; required when the design uses it (`steering = "known"`).
    pub steering: Option<SteeringColumnSpec>,
    /// Measured external yaw moment `M_z` [N·m] (default 0).
    pub yaw_moment: Option<ColumnSpec>,
    /// True signals for error metrics (optional).
    #[serde(default)]
    pub reference: ReferenceSpec,
    /// Measured lateral acceleration `a_y` [m/s²] (`lpvev identify`; optional).
    pub lateral_acceleration: Option<ColumnSpec>,
    /// Measured body roll angle `φ` `[rad]`, positive left side up (optional;
    /// corrects `a_y` for gravity).
    pub roll_angle: Option<ColumnSpec>,
    /// Measured body roll rate [rad/s] (optional, instead of the angle).
    pub roll_rate: Option<ColumnSpec>,
    /// The GNSS receiver's lateral velocity (optional; a design with a
    /// GNSS anchor needs it).
    pub gnss: Option<GnssColumnSpec>,
}

/// `[gnss]`: the receiver's lateral velocity in the body axes, held
/// between samples, and its latency.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GnssColumnSpec {
    /// Header name of the column.
    pub column: String,
    /// Unit of the values (a speed; default m/s).
    pub unit: Option<String>,
    /// The time from a sample's measurement to the first row it is on
    /// `[s]` (≥ 0; default 0).
    pub latency: Option<f64>,
}

/// The resolved `[gnss]` table.
#[derive(Clone, Debug, PartialEq)]
pub struct GnssColumn {
    /// The lateral velocity's column.
    pub column: Column,
    /// The latency `[s]`.
    pub latency: f64,
}

/// A resolved column: name and factor to SI.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Header name.
    pub name: String,
    /// Multiplier to SI.
    pub factor: f64,
}

fn factor(field: &str, unit: &Option<String>, dim: Dim) -> Result<f64, SpecError> {
    let Some(unit) = unit else { return Ok(1.0) };
    super::Quantity::Text(format!("1 {unit}"))
        .si(field, dim)
        .map_err(|_| {
            SpecError::field(
                field,
                format!("\"{unit}\""),
                format!("unknown unit; accepted: {}", dim.accepted()),
            )
        })
}

impl ColumnSpec {
    fn resolve(&self, field: &str, dim: Dim) -> Result<Column, SpecError> {
        if self.column.trim().is_empty() {
            return Err(SpecError::field(
                &format!("{field}.column"),
                "\"\"",
                "must name a column",
            ));
        }
        Ok(Column {
            name: self.column.clone(),
            factor: factor(&format!("{field}.unit"), &self.unit, dim)?,
        })
    }
}

/// The resolved map.
#[derive(Clone, Debug, PartialEq)]
pub struct Columns {
    /// Time `[s]`.
    pub time: Column,
    /// Yaw rate [rad/s].
    pub yaw_rate: Column,
    /// Speed [m/s].
    pub speed: Column,
    /// Road-wheel angle `[rad]` (factor includes the steering ratio).
    pub steering: Option<Column>,
    /// Yaw moment [N·m].
    pub yaw_moment: Option<Column>,
    /// True sideslip `[rad]`.
    pub ref_sideslip: Option<Column>,
    /// True yaw rate [rad/s].
    pub ref_yaw_rate: Option<Column>,
    /// Lateral acceleration [m/s²].
    pub lateral_acceleration: Option<Column>,
    /// The roll signal of the gravity correction.
    pub roll: Option<Roll>,
    /// The GNSS receiver's lateral velocity.
    pub gnss: Option<GnssColumn>,
}

/// The roll signal of the gravity correction of `a_y`.
#[derive(Clone, Debug, PartialEq)]
pub enum Roll {
    /// The roll angle `[rad]`.
    Angle(Column),
    /// The roll rate [rad/s] (integrated).
    Rate(Column),
}

impl ColumnMap {
    /// Validates names, units and the steering ratio.
    pub fn resolve(&self) -> Result<Columns, SpecError> {
        let steering = match &self.steering {
            None => None,
            Some(s) => {
                let mut f = factor("steering.unit", &s.unit, Dim::Angle)?;
                if let Some(i) = s.hand_wheel_ratio {
                    if !(i.is_finite() && i > 0.0) {
                        return Err(SpecError::field(
                            "steering.hand_wheel_ratio",
                            format!("{i}"),
                            "must be finite and > 0",
                        ));
                    }
                    f /= i;
                }
                if s.column.trim().is_empty() {
                    return Err(SpecError::field(
                        "steering.column",
                        "\"\"",
                        "must name a column",
                    ));
                }
                Some(Column {
                    name: s.column.clone(),
                    factor: f,
                })
            }
        };
        let roll = match (&self.roll_angle, &self.roll_rate) {
            (Some(_), Some(_)) => {
                return Err(SpecError::field(
                    "roll_rate",
                    "(table)",
                    "give either [roll_angle] or [roll_rate], not both",
                ))
            }
            (Some(c), None) => Some(Roll::Angle(c.resolve("roll_angle", Dim::Angle)?)),
            (None, Some(c)) => Some(Roll::Rate(c.resolve("roll_rate", Dim::AngularRate)?)),
            (None, None) => None,
        };
        let lateral_acceleration = self
            .lateral_acceleration
            .as_ref()
            .map(|c| c.resolve("lateral_acceleration", Dim::Acceleration))
            .transpose()?;
        if roll.is_some() && lateral_acceleration.is_none() {
            return Err(SpecError::field(
                if self.roll_angle.is_some() { "roll_angle" } else { "roll_rate" },
                "(table)",
                "the roll signal corrects the lateral acceleration: add a [lateral_acceleration] table",
            ));
        }
        let gnss = match &self.gnss {
            None => None,
            Some(g) => {
                let latency = g.latency.unwrap_or(0.0);
                if !(latency.is_finite() && latency >= 0.0) {
                    return Err(SpecError::field(
                        "gnss.latency",
                        format!("{latency}"),
                        "must be a finite time ≥ 0 in s",
                    ));
                }
                let column = ColumnSpec {
                    column: g.column.clone(),
                    unit: g.unit.clone(),
                }
                .resolve("gnss", Dim::Speed)?;
                Some(GnssColumn { column, latency })
            }
        };
        Ok(Columns {
            lateral_acceleration,
            roll,
            gnss,
            time: self.time.resolve("time", Dim::Time)?,
            yaw_rate: self.yaw_rate.resolve("yaw_rate", Dim::AngularRate)?,
            speed: self.speed.resolve("speed", Dim::Speed)?,
            steering,
            yaw_moment: self
                .yaw_moment
                .as_ref()
                .map(|c| c.resolve("yaw_moment", Dim::Torque))
                .transpose()?,
            ref_sideslip: self
                .reference
                .sideslip
                .as_ref()
                .map(|c| c.resolve("reference.sideslip", Dim::Angle))
                .transpose()?,
            ref_yaw_rate: self
                .reference
                .yaw_rate
                .as_ref()
                .map(|c| c.resolve("reference.yaw_rate", Dim::AngularRate))
                .transpose()?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(extra: &str) -> Result<Columns, SpecError> {
        let text = format!(
            "[time]\ncolumn = \"t\"\n[yaw_rate]\ncolumn = \"r\"\n[speed]\ncolumn = \"v\"\n{extra}"
        );
        toml::from_str::<ColumnMap>(&text).expect("toml").resolve()
    }

    #[test]
    fn lateral_acceleration_units_convert_to_si() {
        for (unit, factor) in [("m/s^2", 1.0), ("m/s²", 1.0), ("g", 9.81)] {
            let c = map(&format!(
                "[lateral_acceleration]\ncolumn = \"ay\"\nunit = \"{unit}\"\n"
            ))
            .unwrap();
            assert_eq!(c.lateral_acceleration.unwrap().factor, factor, "{unit}");
        }
        let e = map("[lateral_acceleration]\ncolumn = \"ay\"\nunit = \"ft/s^2\"\n").unwrap_err();
        assert_eq!(e.field, "lateral_acceleration.unit");
        assert!(e.reason.contains("m/s²") && e.reason.contains('g'), "{e}");
    }

    #[test]
    fn roll_signals_need_the_acceleration_and_exclude_each_other() {
        let ay = "[lateral_acceleration]\ncolumn = \"ay\"\n";
        let c = map(&format!(
            "{ay}[roll_rate]\ncolumn = \"p\"\nunit = \"deg/s\"\n"
        ))
        .unwrap();
        assert!(
            matches!(c.roll, Some(Roll::Rate(ref r)) if (r.factor - 1f64.to_radians()).abs() < 1e-15)
        );
        let e = map("[roll_angle]\ncolumn = \"phi\"\n").unwrap_err();
        assert_eq!(e.field, "roll_angle");
        let e = map(&format!(
            "{ay}[roll_angle]\ncolumn = \"a\"\n[roll_rate]\ncolumn = \"p\"\n"
        ))
        .unwrap_err();
        assert_eq!(e.field, "roll_rate");
    }
}
