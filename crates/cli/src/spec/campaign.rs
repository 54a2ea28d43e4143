//! The campaign spec of `lpvev campaign SPEC`: a scenario and a design run
//! over the Cartesian product of the sweep axes.
//!
//! ```toml
//! scenario = "scenario_sine.toml"   # relative to this file
//! design = "design.json"            # relative to this file (or --design)
//! metric = "beta_error_rms_rad"
//!
//! [sweep]
//! speed = ["20 km/h", "30 km/h", "36 km/h"]
//! mu = [0.5, 0.9]
//! mass_scale = [1.0, 1.2]
//! delay = ["10 ms", "30 ms"]        # needs a [channel] (scenario or campaign)
//! seeds = [1, 2]
//!
//! [channel]                         # replaces the scenario's channel
//! delay = "30 ms"
//! dropout = 0.1
//! ```
//!
//! Case `k` (from 0) enumerates the axes with `seeds` fastest, then
//! `delay`, `mass_scale`, `mu`, `speed`; an empty or absent axis keeps the
//! scenario's value.

use serde::{Deserialize, Serialize};

use super::quantity::{positive, Dim, Quantity};
use super::scenario::{ChannelSpec, Overrides};
use super::SpecError;

/// A campaign.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignSpec {
    /// Path of the scenario TOML, relative to the campaign file.
    pub scenario: String,
    /// Path of the design JSON, relative to the campaign file (`--design`
    /// on the command line takes precedence).
    pub design: Option<String>,
    /// Metric plotted in the summary figure (a key of the run metrics,
    /// e.g. `beta_error_rms_rad` for an observer, `max_abs_beta_rad` for a
    /// state feedback); default by design kind.
    pub metric: Option<String>,
    /// The sweep axes.
    pub sweep: SweepSpec,
    /// Sensor → block channel replacing the scenario's (optional).
    pub channel: Option<ChannelSpec>,
}

/// `[sweep]`.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Manoeuvre speeds [m/s].
    #[serde(default)]
    pub speed: Vec<Quantity>,
    /// Road friction coefficients.
    #[serde(default)]
    pub mu: Vec<f64>,
    /// Mass and yaw-inertia scale factors.
    #[serde(default)]
    pub mass_scale: Vec<f64>,
    /// Upper bounds τ_hi of the channel delay `[s]` (0–1 s).
    #[serde(default)]
    pub delay: Vec<Quantity>,
    /// Seeds of the sensor noise (and random steering).
    #[serde(default)]
    pub seeds: Vec<u64>,
}

/// Most cases one campaign may hold.
pub const MAX_CASES: usize = 100_000;

impl SweepSpec {
    /// The cases in campaign order (see the module doc).
    pub fn cases(&self) -> Result<Vec<Overrides>, SpecError> {
        let speeds = self
            .speed
            .iter()
            .enumerate()
            .map(|(i, q)| positive(q, &format!("sweep.speed[{i}]"), Dim::Speed).map(Some))
            .collect::<Result<Vec<_>, _>>()?;
        for (i, &mu) in self.mu.iter().enumerate() {
            if !(mu.is_finite() && mu > 0.0 && mu <= 1.5) {
                return Err(SpecError::field(
                    &format!("sweep.mu[{i}]"),
                    format!("{mu}"),
                    "must lie in (0, 1.5]",
                ));
            }
        }
        for (i, &k) in self.mass_scale.iter().enumerate() {
            if !(k.is_finite() && (0.5..=2.0).contains(&k)) {
                return Err(SpecError::field(
                    &format!("sweep.mass_scale[{i}]"),
                    format!("{k}"),
                    "must lie in [0.5, 2]",
                ));
            }
        }
        let delays = self
            .delay
            .iter()
            .enumerate()
            .map(|(i, q)| {
                let field = format!("sweep.delay[{i}]");
                let d = super::quantity::nonneg(q, &field, Dim::Time)?;
                if d > 1.0 {
                    return Err(SpecError::field(
                        &field,
                        q.as_written(),
                        "must be at most 1 s",
                    ));
                }
                Ok(Some(d))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let axis = |v: Vec<Option<f64>>| if v.is_empty() { vec![None] } else { v };
        let speeds = axis(speeds);
        let mus = axis(self.mu.iter().map(|&m| Some(m)).collect());
        let masses = axis(self.mass_scale.iter().map(|&m| Some(m)).collect());
        let seeds: Vec<Option<u64>> = if self.seeds.is_empty() {
            vec![None]
        } else {
            self.seeds.iter().map(|&s| Some(s)).collect()
        };
        let delays = axis(delays);
        let total = speeds.len() * mus.len() * masses.len() * delays.len() * seeds.len();
        if total > MAX_CASES {
            return Err(SpecError::field(
                "sweep",
                format!("{total} cases"),
                format!("at most {MAX_CASES} cases"),
            ));
        }
        let mut cases = Vec::with_capacity(total);
        for &speed in &speeds {
            for &mu in &mus {
                for &mass_scale in &masses {
                    for &delay in &delays {
                        for &seed in &seeds {
                            cases.push(Overrides {
                                speed,
                                mu,
                                mass_scale,
                                delay,
                                seed,
                            });
                        }
                    }
                }
            }
        }
        Ok(cases)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cases_enumerate_the_product_seeds_fastest() {
        let s = SweepSpec {
            speed: vec![Quantity::Si(10.0), Quantity::Text("72 km/h".into())],
            mu: vec![0.5, 0.9],
            mass_scale: vec![],
            delay: vec![],
            seeds: vec![1, 2, 3],
        };
        let c = s.cases().unwrap();
        assert_eq!(c.len(), 12);
        assert_eq!(c[0].seed, Some(1));
        assert_eq!(c[1].seed, Some(2));
        assert_eq!(c[3].mu, Some(0.9));
        assert_eq!(c[6].speed, Some(20.0));
        assert!(c
            .iter()
            .all(|o| o.mass_scale.is_none() && o.delay.is_none()));
    }

    #[test]
    fn the_delay_axis_sits_between_mass_and_seeds_and_is_bounded() {
        let s = SweepSpec {
            mass_scale: vec![1.0, 1.2],
            delay: vec![Quantity::Text("10 ms".into()), Quantity::Si(0.05)],
            seeds: vec![1, 2],
            ..Default::default()
        };
        let c = s.cases().unwrap();
        assert_eq!(c.len(), 8);
        assert_eq!((c[1].delay, c[1].seed), (Some(0.01), Some(2)));
        assert_eq!((c[2].delay, c[2].mass_scale), (Some(0.05), Some(1.0)));
        assert_eq!(c[4].mass_scale, Some(1.2));
        for bad in [
            Quantity::Si(-0.01),
            Quantity::Text("2 s".into()),
            Quantity::Text("3 km/h".into()),
        ] {
            let e = SweepSpec {
                delay: vec![Quantity::Si(0.0), bad.clone()],
                ..Default::default()
            }
            .cases()
            .unwrap_err();
            assert_eq!(e.field, "sweep.delay[1]", "{bad:?}");
            assert_eq!(e.value, bad.as_written());
        }
    }
}
