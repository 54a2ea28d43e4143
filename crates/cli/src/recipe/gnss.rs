//! The GNSS anchor of the three observer recipes' kinematic blend: the
//! `[recipe]` keys `gnss_crossover` and `gnss_timeout`, their record
//! `kinematic_blend.gnss` in a design file, and the receiver's samples as
//! the online blocks take them (docs/theory/kinematic_blend.md#gnss).
//!
//! | `[recipe]` key | meaning |
//! |---|---|
//! | `gnss_crossover` | the crossover `ω` [1/s] (finite, > 0) below which the receiver's lateral velocity anchors the kinematics (`lpvev_rt::gnss::GnssFusion`); needs `kinematic_crossover`; absent: no receiver |
//! | `gnss_timeout` | the longest age [s] (finite, > 0; default [`DEFAULT_TIMEOUT`]) of the last sample's measurement for the receiver to anchor the estimate; silent for longer, the observer anchors it again; needs `gnss_crossover` |
//!
//! Online, a sample ([`GnssSample`]: the lateral velocity and the age of
//! its measurement) is fused at the start of the interval it arrives in,
//! before the fusion's step over that interval.

use lpvev_rt::gnss::{GnssFusion, GnssSettings};
use lpvev_rt::RtError;
use serde::{Deserialize, Serialize};

use crate::spec::SpecError;

/// The spec fields of the receiver.
pub const FIELDS: [&str; 2] = ["recipe.gnss_crossover", "recipe.gnss_timeout"];

/// The default `gnss_timeout` [s].
pub const DEFAULT_TIMEOUT: f64 = lpvev_rt::gnss::DEFAULT_TIMEOUT;

/// The steps of history the online fusion keeps (2.56 s at 100 Hz): a
/// sample older than that is refused ([`RtError::InvalidData`]).
pub const HISTORY: usize = lpvev_rt::gnss::HISTORY;

/// The online fusion of a design with a receiver.
pub type Fusion = GnssFusion<f64, HISTORY>;

/// One sample of the receiver, given on the row it arrives at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GnssSample {
    /// The body's lateral velocity [m/s] the receiver measured.
    pub lateral_velocity: f64,
    /// How long ago it was measured [s] (the receiver's latency, ≥ 0).
    pub age: f64,
}

/// `kinematic_blend.gnss` of a design file.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GnssJson {
    /// The crossover `ω` [1/s] (finite, > 0).
    pub crossover_radps: f64,
    /// The timeout [s] (finite, > 0).
    pub timeout_s: f64,
}

/// The receiver of `gnss_crossover` and `gnss_timeout` (`None`: no
/// receiver), only with a kinematic blend (`blended`).  Errors name the
/// field and the value.
pub fn settings(
    crossover: Option<f64>,
    timeout: Option<f64>,
    blended: bool,
) -> Result<Option<GnssJson>, SpecError> {
    let w = match (crossover, timeout) {
        (None, None) => return Ok(None),
        (None, Some(t)) => {
            return Err(SpecError::field(
                FIELDS[1],
                format!("{t}"),
                "the receiver's timeout belongs to its crossover: set recipe.gnss_crossover \
                 too (1/s, e.g. 0.5), or remove gnss_timeout",
            ))
        }
        (Some(w), _) => w,
    };
    if !blended {
        return Err(SpecError::field(
            FIELDS[0],
            format!("{w}"),
            "the GNSS receiver anchors the kinematic blend: set recipe.kinematic_crossover \
             too, or remove gnss_crossover",
        ));
    }
    if !(w.is_finite() && w > 0.0) {
        return Err(SpecError::field(
            FIELDS[0],
            format!("{w}"),
            "must be a finite crossover > 0 in 1/s",
        ));
    }
    let t = timeout.unwrap_or(DEFAULT_TIMEOUT);
    if !(t.is_finite() && t > 0.0) {
        return Err(SpecError::field(
            FIELDS[1],
            format!("{t}"),
            "must be a finite time > 0 in s",
        ));
    }
    Ok(Some(GnssJson {
        crossover_radps: w,
        timeout_s: t,
    }))
}

impl GnssJson {
    /// The numbers; the message names the field and the value.
    pub fn check(&self) -> Result<(), String> {
        for (name, x) in [
            ("crossover_radps", self.crossover_radps),
            ("timeout_s", self.timeout_s),
        ] {
            if !(x.is_finite() && x > 0.0) {
                return Err(format!(
                    "field `kinematic_blend.gnss.{name}` = {x}: must be finite and > 0"
                ));
            }
        }
        Ok(())
    }

    /// The runtime fusion with the blend's crossover `k`, speed floor and
    /// scale, silent, from `beta0` at `vx0`.
    pub fn fusion(
        &self,
        (k, v_min, scale): (f64, f64, f64),
        beta0: f64,
        vx0: f64,
    ) -> Result<Fusion, RtError> {
        Fusion::new(
            GnssSettings {
                omega: self.crossover_radps,
                crossover: k,
                v_min,
                timeout: self.timeout_s,
            },
            beta0,
            vx0,
        )?
        .with_scale(scale)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_checked_with_their_value() {
        assert_eq!(settings(None, None, false).unwrap(), None);
        let s = settings(Some(0.5), None, true).unwrap().unwrap();
        assert_eq!((s.crossover_radps, s.timeout_s), (0.5, DEFAULT_TIMEOUT));
        for (w, t, blended, field, value) in [
            (Some(0.5), None, false, FIELDS[0], "0.5"),
            (None, Some(2.0), true, FIELDS[1], "2"),
            (Some(0.0), None, true, FIELDS[0], "0"),
            (Some(f64::NAN), None, true, FIELDS[0], "NaN"),
            (Some(0.5), Some(-1.0), true, FIELDS[1], "-1"),
            (Some(0.5), Some(f64::INFINITY), true, FIELDS[1], "inf"),
        ] {
            let e = settings(w, t, blended).unwrap_err().to_string();
            assert!(e.contains(field) && e.contains(value), "{e}");
        }
        let bad = GnssJson {
            crossover_radps: 0.5,
            timeout_s: 0.0,
        };
        assert!(bad
            .check()
            .unwrap_err()
            .contains("kinematic_blend.gnss.timeout_s"));
    }
}
