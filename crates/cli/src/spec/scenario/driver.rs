//! The `[driver]` table: the path-following driver of path manoeuvres
//! (pure pursuit or optimal preview) and its settings.

use lpvev_vehicle::manoeuvre::{OptimalPreview, PreviewDriver};
use serde::{Deserialize, Serialize};

use super::super::quantity::{positive, Dim, Quantity};
use super::super::SpecError;
use super::vehicle_error;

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

impl DriverSpec {
    pub(super) fn resolve(&self) -> Result<PreviewDriver, SpecError> {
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
