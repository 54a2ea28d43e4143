//! Physical quantities in spec files: a bare number is in SI units, a
//! string `"<number> <unit>"` names its unit and is converted to SI once,
//! here (`"36 km/h"` → 10 m/s, `"2 deg"` → 0.0349 rad).
//!
//! | dimension | SI unit | other units accepted |
//! |---|---|---|
//! | speed | `m/s` | `km/h` |
//! | angle | `rad` | `deg` |
//! | angular rate | `rad/s` | `deg/s` |
//! | acceleration | `m/s^2` (`m/s²`) | `g` (9.81 m/s²) |
//! | mass | `kg` | `t` |
//! | length | `m` | `cm`, `mm` |
//! | yaw inertia | `kg*m^2` (`kg·m²`, `kg m^2`) | — |
//! | cornering stiffness | `N/rad` | `N/deg` |
//! | time | `s` | `ms` |
//! | torque | `N*m` (`N·m`, `Nm`) | — |
//! | frequency | `Hz` | — |
//! | ratio | (none) | `%` |

use serde::{Deserialize, Serialize};

use super::SpecError;

/// A number in SI units or a string with its unit.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum Quantity {
    /// Already in SI units.
    Si(f64),
    /// `"<number> <unit>"`.
    Text(String),
}

/// What a quantity measures (fixes the units it may be written in).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dim {
    /// m/s.
    Speed,
    /// rad.
    Angle,
    /// rad/s.
    AngularRate,
    /// m/s².
    Acceleration,
    /// kg.
    Mass,
    /// m.
    Length,
    /// kg·m².
    Inertia,
    /// N/rad.
    Stiffness,
    /// s.
    Time,
    /// N·m.
    Torque,
    /// Hz.
    Frequency,
    /// Dimensionless.
    Ratio,
}

impl Dim {
    /// `(unit, factor to SI)` pairs; the first is the SI unit.
    fn units(self) -> &'static [(&'static str, f64)] {
        const DEG: f64 = std::f64::consts::PI / 180.0;
        match self {
            Dim::Speed => &[("m/s", 1.0), ("km/h", 1.0 / 3.6)],
            Dim::Angle => &[("rad", 1.0), ("deg", DEG)],
            Dim::AngularRate => &[("rad/s", 1.0), ("deg/s", DEG)],
            Dim::Acceleration => &[("m/s^2", 1.0), ("m/s²", 1.0), ("g", 9.81)],
            Dim::Mass => &[("kg", 1.0), ("t", 1000.0)],
            Dim::Length => &[("m", 1.0), ("cm", 0.01), ("mm", 0.001)],
            Dim::Inertia => &[("kg*m^2", 1.0), ("kg·m²", 1.0), ("kg m^2", 1.0)],
            Dim::Stiffness => &[("N/rad", 1.0), ("N/deg", 1.0 / DEG)],
            Dim::Time => &[("s", 1.0), ("ms", 1e-3)],
            Dim::Torque => &[("N*m", 1.0), ("N·m", 1.0), ("Nm", 1.0)],
            Dim::Frequency => &[("Hz", 1.0)],
            Dim::Ratio => &[("", 1.0), ("%", 0.01)],
        }
    }

    /// The units accepted, for error messages.
    pub fn accepted(self) -> String {
        self.units()
            .iter()
            .map(|(u, _)| if u.is_empty() { "(none)" } else { u })
            .collect::<Vec<_>>()
            .join(", ")
    }
}

impl Quantity {
    /// The value in SI units; errors name `field` and the value as written.
    pub fn si(&self, field: &str, dim: Dim) -> Result<f64, SpecError> {
        let bad = |reason: String| SpecError::field(field, self.as_written(), reason);
        let value = match self {
            Quantity::Si(x) => *x,
            Quantity::Text(text) => {
                let text = text.trim();
                let split = text
                    .find(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))
                    .unwrap_or(text.len());
                let (number, unit) = text.split_at(split);
                let number: f64 = number
                    .trim()
                    .parse()
                    .map_err(|_| bad("expected \"<number> <unit>\"".into()))?;
                let unit = unit.trim();
                let Some((_, factor)) = dim.units().iter().find(|(u, _)| *u == unit) else {
                    return Err(bad(format!(
                        "unknown unit `{unit}`; accepted: {}",
                        dim.accepted()
                    )));
                };
                number * factor
            }
        };
        if value.is_finite() {
            Ok(value)
        } else {
            Err(bad("must be finite".into()))
        }
    }

    /// The value as the user wrote it.
    pub fn as_written(&self) -> String {
        match self {
            Quantity::Si(x) => format!("{x}"),
            Quantity::Text(t) => format!("\"{t}\""),
        }
    }
}

impl From<f64> for Quantity {
    fn from(x: f64) -> Self {
        Quantity::Si(x)
    }
}

/// A positive quantity in SI units.
pub fn positive(q: &Quantity, field: &str, dim: Dim) -> Result<f64, SpecError> {
    let v = q.si(field, dim)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(SpecError::field(field, q.as_written(), "must be > 0"))
    }
}

/// A non-negative quantity in SI units.
pub fn nonneg(q: &Quantity, field: &str, dim: Dim) -> Result<f64, SpecError> {
    let v = q.si(field, dim)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(SpecError::field(field, q.as_written(), "must be >= 0"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_convert_to_si() {
        let q = |s: &str| Quantity::Text(s.into());
        assert!((q("36 km/h").si("v", Dim::Speed).unwrap() - 10.0).abs() < 1e-12);
        assert!((q("180 deg").si("a", Dim::Angle).unwrap() - std::f64::consts::PI).abs() < 1e-15);
        assert_eq!(q("2.5 ms").si("t", Dim::Time).unwrap(), 2.5e-3);
        assert_eq!(q("1e3 kg").si("m", Dim::Mass).unwrap(), 1000.0);
        assert_eq!(q("50 %").si("r", Dim::Ratio).unwrap(), 0.5);
        assert_eq!(q("0.4").si("r", Dim::Ratio).unwrap(), 0.4);
        assert_eq!(Quantity::Si(3.0).si("x", Dim::Speed).unwrap(), 3.0);
    }

    #[test]
    fn bad_units_and_numbers_name_the_field() {
        let e = Quantity::Text("10 mph".into())
            .si("scheduling.v_max", Dim::Speed)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("scheduling.v_max") && e.contains("mph") && e.contains("km/h"),
            "{e}"
        );
        let e = Quantity::Text("fast".into())
            .si("v", Dim::Speed)
            .unwrap_err()
            .to_string();
        assert!(e.contains("\"fast\""), "{e}");
        assert!(positive(&Quantity::Si(-1.0), "m", Dim::Mass).is_err());
        assert!(Quantity::Si(f64::NAN).si("m", Dim::Mass).is_err());
    }
}
