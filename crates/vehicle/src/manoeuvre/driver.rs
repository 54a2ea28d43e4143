//! Preview (pure-pursuit) path-following driver of §5.1.
//!
//! Pure pursuit on the rear axle: with the look-ahead point at arc distance
//! `l_d = max(4 m, 0.6 s · v_x)` beyond the rear axle's projection and `η` its
//! bearing relative to the heading, `δ = atan(2 L sin η / l_d)`. The
//! hand-wheel rate is limited to 1000 °/s (road wheel: ÷ i_s).

use super::path::{Path, Projection};
use crate::params::VehicleParams;

/// Pure-pursuit driver state.
#[derive(Clone, Debug, PartialEq)]
pub struct PreviewDriver {
    /// Minimum look-ahead [m] (4).
    pub min_lookahead: f64,
    /// Look-ahead time [s] (0.6).
    pub lookahead_time: f64,
    /// Hand-wheel rate limit [rad/s] (1000 °/s).
    pub hand_wheel_rate: f64,
    hint: usize,
    last_delta: f64,
}

impl Default for PreviewDriver {
    fn default() -> Self {
        Self {
            min_lookahead: 4.0,
            lookahead_time: 0.6,
            hand_wheel_rate: 1000f64.to_radians(),
            hint: 0,
            last_delta: 0.0,
        }
    }
}

impl PreviewDriver {
    /// Road-wheel command for the pose `(x, y, ψ)` at speed `vx`, after `dt` s.
    pub fn steer(
        &mut self,
        p: &VehicleParams,
        path: &Path,
        pose: (f64, f64, f64),
        vx: f64,
        dt: f64,
    ) -> f64 {
        let (x, y, psi) = pose;
        let (xr, yr) = (x - p.lr * psi.cos(), y - p.lr * psi.sin());
        let proj: Projection = path.project(xr, yr, self.hint);
        self.hint = proj.index;
        let ld = self.min_lookahead.max(self.lookahead_time * vx);
        let (tx, ty, _, _) = path.at(proj.s + ld);
        let eta = (ty - yr).atan2(tx - xr) - psi;
        let dist = (tx - xr).hypot(ty - yr).max(1e-3);
        let target = (2.0 * p.wheelbase() * eta.sin() / dist).atan();
        let max_step = self.hand_wheel_rate / p.steering_ratio * dt;
        let delta = self.last_delta + (target - self.last_delta).clamp(-max_step, max_step);
        self.last_delta = delta;
        delta
    }
}
