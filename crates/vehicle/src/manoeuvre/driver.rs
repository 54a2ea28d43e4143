//! Path-following driver models (docs/theory/simulator.md#manoeuvres).
//!
//! * [`DriverModel::PurePursuit`] (default, docs/theory/simulator.md#manoeuvres): pure pursuit
//!   on the rear axle; with the look-ahead point at arc distance
//!   `l_d = max(4 m, 0.6 s · v_x)` beyond the rear axle's projection and `η`
//!   its bearing relative to the heading, `δ = atan(2 L sin η / l_d)`.
//! * [`DriverModel::OptimalPreview`]: MacAdam's optimal preview control
//!   (C. C. MacAdam, "Application of an optimal preview control for
//!   simulation of closed-loop automobile driving", IEEE Trans. SMC 11(6),
//!   1981). The driver predicts the lateral position over a preview window
//!   `τ_i = i T_p/N`, i = 1…N, with the linear bicycle model of the same
//!   parameters in the current body frame (`ẏ = v_x ψ + v_y`, `ψ̇ = r`, the
//!   2-DOF lateral/yaw dynamics), for a road-wheel angle held over the window:
//!   `y(τ_i) = y_free(τ_i) + g(τ_i) δ`. The angle minimising
//!   `Σ (y_ref(τ_i) − y(τ_i))²` is `δ = Σ g_i (y_ref,i − y_free,i)/Σ g_i²`,
//!   with `y_ref,i` the path point `v_x τ_i` ahead of the CG's projection,
//!   expressed in the body frame.
//!
//! Both limit the hand-wheel rate to 1000 °/s (road wheel: ÷ i_s).

use super::path::{Path, Projection};
use crate::params::VehicleParams;

/// Settings of MacAdam's optimal preview driver (see the module docs).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimalPreview {
    /// Preview time `T_p` `[s]`.
    pub preview_time: f64,
    /// Number of preview points N.
    pub points: usize,
    /// Scale of the axle cornering stiffnesses in the driver's internal model
    /// (1: the nominal `C_f`, `C_r` of the parameters).
    pub stiffness_scale: f64,
}

impl Default for OptimalPreview {
    fn default() -> Self {
        Self {
            preview_time: 0.4,
            points: 12,
            stiffness_scale: 1.0,
        }
    }
}

/// The steering law of a [`PreviewDriver`].
#[derive(Clone, Debug, PartialEq)]
pub enum DriverModel {
    /// Pure pursuit on the rear axle (docs/theory/simulator.md#manoeuvres, default).
    PurePursuit,
    /// MacAdam's optimal preview control.
    OptimalPreview(OptimalPreview),
}

/// Path-following driver state.
#[derive(Clone, Debug, PartialEq)]
pub struct PreviewDriver {
    /// Minimum look-ahead `[m]` (4).
    pub min_lookahead: f64,
    /// Look-ahead time `[s]` (0.6).
    pub lookahead_time: f64,
    /// Hand-wheel rate limit [rad/s] (1000 °/s).
    pub hand_wheel_rate: f64,
    /// Steering law (pure pursuit by default).
    pub model: DriverModel,
    hint: usize,
    last_delta: f64,
}

impl Default for PreviewDriver {
    fn default() -> Self {
        Self {
            min_lookahead: 4.0,
            lookahead_time: 0.6,
            hand_wheel_rate: 1000f64.to_radians(),
            model: DriverModel::PurePursuit,
            hint: 0,
            last_delta: 0.0,
        }
    }
}

impl PreviewDriver {
    /// MacAdam's optimal preview driver with the given settings.
    pub fn optimal_preview(settings: OptimalPreview) -> Self {
        Self {
            model: DriverModel::OptimalPreview(settings),
            ..Self::default()
        }
    }

    /// Road-wheel command for the pose `(x, y, ψ)` at speed `vx`, after `dt` s
    /// (pure pursuit; the optimal preview model needs the lateral velocity
    /// and yaw rate as well, see [`PreviewDriver::steer_state`], and is given
    /// zero for them here).
    pub fn steer(
        &mut self,
        p: &VehicleParams,
        path: &Path,
        pose: (f64, f64, f64),
        vx: f64,
        dt: f64,
    ) -> f64 {
        self.steer_state(p, path, pose, (vx, 0.0, 0.0), dt)
    }

    /// Road-wheel command for the pose `(x, y, ψ)` and the body velocities
    /// `(v_x, v_y, r)`, after `dt` s.
    pub fn steer_state(
        &mut self,
        p: &VehicleParams,
        path: &Path,
        pose: (f64, f64, f64),
        vel: (f64, f64, f64),
        dt: f64,
    ) -> f64 {
        let target = match &self.model {
            DriverModel::PurePursuit => self.pure_pursuit(p, path, pose, vel.0),
            DriverModel::OptimalPreview(o) => {
                let o = o.clone();
                self.macadam(p, path, pose, vel, &o)
            }
        };
        let max_step = self.hand_wheel_rate / p.steering_ratio * dt;
        let delta = self.last_delta + (target - self.last_delta).clamp(-max_step, max_step);
        self.last_delta = delta;
        delta
    }

    fn macadam(
        &mut self,
        p: &VehicleParams,
        path: &Path,
        pose: (f64, f64, f64),
        vel: (f64, f64, f64),
        o: &OptimalPreview,
    ) -> f64 {
        let (x, y, psi) = pose;
        let (vx, vy, r) = (vel.0.max(1.0), vel.1, vel.2);
        let proj: Projection = path.project(x, y, self.hint);
        self.hint = proj.index;
        let (sp, cp) = psi.sin_cos();
        let (cf, cr) = (o.stiffness_scale * p.cf(), o.stiffness_scale * p.cr());
        let (m, iz, lf, lr) = (p.m, p.iz, p.lf, p.lr);
        // z = [y, ψ, v_y, r] in the current body frame, ż = A z + b δ.
        let f = |z: [f64; 4], d: f64| {
            let fyf = cf * (d - (z[2] + lf * z[3]) / vx);
            let fyr = -cr * (z[2] - lr * z[3]) / vx;
            [
                vx * z[1] + z[2],
                z[3],
                (fyf + fyr) / m - vx * z[3],
                (lf * fyf - lr * fyr) / iz,
            ]
        };
        let n = o.points.max(1);
        let sub = 4;
        let h = o.preview_time / (n * sub) as f64;
        let rk4 = |z: [f64; 4], d: f64| {
            let add = |a: [f64; 4], k: [f64; 4], c: f64| std::array::from_fn(|i| a[i] + c * k[i]);
            let k1 = f(z, d);
            let k2 = f(add(z, k1, 0.5 * h), d);
            let k3 = f(add(z, k2, 0.5 * h), d);
            let k4 = f(add(z, k3, h), d);
            std::array::from_fn(|i| z[i] + h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]))
        };
        let mut z_free = [0.0, 0.0, vy, r];
        let mut z_unit = [0.0; 4];
        let (mut a00, mut b0) = (0.0, 0.0);
        for i in 1..=n {
            for _ in 0..sub {
                z_free = rk4(z_free, 0.0);
                z_unit = rk4(z_unit, 1.0);
            }
            let tau = i as f64 * o.preview_time / n as f64;
            let (tx, ty, _, _) = path.at(proj.s + vx * tau);
            let y_ref = -(tx - x) * sp + (ty - y) * cp;
            let g = z_unit[0];
            a00 += g * g;
            b0 += g * (y_ref - z_free[0]);
        }
        if a00 > 0.0 {
            b0 / a00
        } else {
            0.0
        }
    }

    fn pure_pursuit(
        &mut self,
        p: &VehicleParams,
        path: &Path,
        pose: (f64, f64, f64),
        vx: f64,
    ) -> f64 {
        let (x, y, psi) = pose;
        let (xr, yr) = (x - p.lr * psi.cos(), y - p.lr * psi.sin());
        let proj: Projection = path.project(xr, yr, self.hint);
        self.hint = proj.index;
        let ld = self.min_lookahead.max(self.lookahead_time * vx);
        let (tx, ty, _, _) = path.at(proj.s + ld);
        let eta = (ty - yr).atan2(tx - xr) - psi;
        let dist = (tx - xr).hypot(ty - yr).max(1e-3);
        (2.0 * p.wheelbase() * eta.sin() / dist).atan()
    }
}
