//! The chapter-7 controller stack run inside the simulator, every 1 ms
//! (A7-09): the gain-scheduled yaw-moment law `M_z = K(ρ)ξ` (7.39), the
//! closed-form allocation (7.48) with the slip-circle weights (7.49)–(7.50)
//! and the load-proportional split (7.42)–(7.43), the tyre-force observer
//! (7.53) and the boundary-layer sliding-mode motor law (7.61) on each
//! wheel.  Online blocks come from `lpvev-rt`.
//!
//! Sensing is ideal (A7-11): the simulator's true β, r, vx, a_x, a_y, ω
//! and the steer angle.  The wheel slips of the weights are computed from
//! the wheel-centre velocities as in A7-14.
//!
//! **Force bounds (addition to the book's allocation).**  Each step the
//! wheel loads are estimated from the measured accelerations, `F̂_zᵢ =
//! cᵢ(a_x, a_y) m₀ g` with the load fractions (7.42) (longitudinal and
//! lateral transfer) and the design model's mass `m₀` = 1028.6 kg (the
//! harmonic midpoint of A7-02's range, not the simulated car's 1080 kg),
//! and each wheel's longitudinal force is bounded by
//! what its tyre gives on the slip-circle radius `η` at the current slip
//! angle: `κ_limᵢ = η κᵢ^peak √(1 − (αᵢ/αᵢ^peak)²)` (0 past `α^peak`),
//! `hiᵢ = F_x(+κ_limᵢ, αᵢ, F̂_zᵢ)`, `loᵢ = F_x(−κ_limᵢ, αᵢ, F̂_zᵢ)` from the
//! combined-slip tyre curves at the scenario μ (the same model knowledge
//! as the peak slips of A7-15), within the motor's torque range.  The
//! demands are limited to the box (the yaw moment before the driver's
//! force) and (7.44) is minimised on it (`lpvev_rt::allocation::
//! Allocator::step_bounded`).  Without the bounds (`force_bounds: None`,
//! the book's allocation) the allocation keeps asking saturated tyres for
//! the driver's force: the wheels pass the peak slip and the slip weights
//! switch between the floor `ψ_min` and ≈ 0.18 in a ≈ 14 Hz relay cycle
//! (the motor-torque oscillation of the unbounded stack).

// Wheel and matrix indices are the mathematics here; iterators would hide them.
#![allow(clippy::needless_range_loop)]

use lpvev_rt::allocation::{AllocationParams, Allocator};
use lpvev_rt::controller::Feedback;
use lpvev_rt::weights::BoxWeights;
use lpvev_rt::wheel_force::{ForceObserver, SlidingModeTorque};
use lpvev_vehicle::closed_loop::{ControlOutput, Controller};
use lpvev_vehicle::sensors::Measurement;
use lpvev_vehicle::VehicleParams;

use super::model::DesignData;
use crate::AppError;

/// Tunables of the lower level (defaults: A7-16, A7-19, A7-20, A7-21,
/// except `Φ = 250 N` instead of A7-20's 100 N: with the 10 ms motor lag
/// the boundary-layer loop of 100 N is unstable below ≈ 5.5 m/s and
/// barely damped below 8 m/s, see
/// `super::wheel::layer_loop_poles`; and the force bounds).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LowerLevel {
    /// Observer rate `ϑ` \[1/s\].
    pub theta: f64,
    /// SMC switching gain `L` \[N·m\].
    pub l_gain: f64,
    /// Boundary layer `Φ` \[N\].
    pub phi: f64,
    /// Time constant of the prefilter on `F_x0` \[s\].
    pub prefilter: f64,
    /// Anti-reverse guard speed \[rad/s\].
    pub omega_guard: f64,
    /// Floor `ψ_min` of the slip-circle margin (A7-14: 0.05).
    pub psi_min: f64,
    /// Radius `η` of the slip circle the force bounds aim at (module
    /// docs); `None`: the book's unbounded allocation (7.48).
    pub force_bounds: Option<f64>,
}

impl Default for LowerLevel {
    fn default() -> Self {
        LowerLevel {
            theta: 100.0,
            l_gain: 100.0,
            phi: 250.0,
            prefilter: 0.02,
            omega_guard: 0.5,
            psi_min: 0.05,
            force_bounds: Some(0.8),
        }
    }
}

/// Wheel-centre slip ratio and slip angle (A7-14) of the four wheels from
/// the body velocities and the front steer angle.
pub fn wheel_slips(
    p: &VehicleParams,
    vx: f64,
    vy: f64,
    r: f64,
    delta: f64,
    omega: &[f64; 4],
) -> ([f64; 4], [f64; 4]) {
    let pos = p.wheel_positions();
    let mut s = [0.0; 4];
    let mut b = [0.0; 4];
    for i in 0..4 {
        let (x, y) = pos[i];
        let (vxb, vyb) = (vx - r * y, vy + r * x);
        let d = if i < 2 { delta } else { 0.0 };
        let vcx = d.cos() * vxb + d.sin() * vyb;
        let vcy = -d.sin() * vxb + d.cos() * vyb;
        let den = vcx.abs().max(0.5);
        s[i] = (omega[i] * p.re - vcx) / den;
        b[i] = (-vcy).atan2(den);
    }
    (s, b)
}

/// The full stack of docs/theory/ch7.md#online-law, #allocation and #wheel as a [`Controller`].
pub struct LateralController {
    data: DesignData,
    params: VehicleParams,
    mu: f64,
    weights: BoxWeights<f64, 2, 4>,
    feedback: Feedback<f64, 1, 2, 4>,
    allocator: Allocator<f64>,
    observers: [ForceObserver<f64>; 4],
    smc: SlidingModeTorque<f64>,
    lower: LowerLevel,
    /// Mass of the load estimate: the design's `m₀` \[kg\].
    mass_estimate: f64,
    started: bool,
    fx0_filtered: [f64; 4],
    // logged
    r_ref: f64,
    mz: f64,
    fx0: [f64; 4],
    f_hat: [f64; 4],
    psi: [f64; 4],
    u_m: [f64; 4],
    f_d_driver: f64,
    f_d_alloc: f64,
    mz_alloc: f64,
    lo: [f64; 4],
    hi: [f64; 4],
}

impl LateralController {
    /// The stack for the vehicle `params` on a road of friction `mu`, with
    /// the vertex gains `gains` (N·m per rad, N·m per rad/s) in the vertex
    /// order of `data.map()`.
    pub fn new(
        data: &DesignData,
        params: &VehicleParams,
        mu: f64,
        gains: &[[f64; 2]; 4],
        lower: LowerLevel,
    ) -> Result<Self, AppError> {
        let rt_err = |what: &str| {
            let what = what.to_string();
            move |e: lpvev_rt::RtError| AppError::Runtime {
                what,
                message: e.to_string(),
            }
        };
        let (v_min, v_max) = data.v_range;
        let (a, b) = (1.0 / v_max, 1.0 / v_min);
        let weights =
            BoxWeights::new([a, a * a], [b, b * b]).map_err(rt_err("scheduling weights"))?;
        let k = gains.map(|g| [g]);
        let feedback =
            Feedback::new(k, [-data.u_max], [data.u_max]).map_err(rt_err("yaw-moment law"))?;
        let mut s_peak = [0.0; 4];
        let mut beta_peak = [0.0; 4];
        for i in 0..4 {
            let fz = if i < 2 {
                params.fz_static_front()
            } else {
                params.fz_static_rear()
            };
            s_peak[i] = params.tyre(i).peak_slip_x(fz, mu);
            beta_peak[i] = params.tyre(i).peak_slip_y(fz, mu);
        }
        let ap = AllocationParams {
            psi_min: lower.psi_min,
            ..AllocationParams::new(data.ls, data.lf, data.lr, data.h_cg, s_peak, beta_peak)
        };
        let allocator = Allocator::new(ap).map_err(rt_err("allocation"))?;
        let obs = ForceObserver::new(params.iw, params.re, params.motor.gain, lower.theta, 1e-3)
            .map_err(rt_err("tyre-force observer"))?;
        let smc = SlidingModeTorque {
            rt: params.re,
            k: params.motor.gain,
            l_gain: lower.l_gain,
            phi: lower.phi,
            t_min: params.motor.t_min,
            t_max: params.motor.t_max,
            omega_guard: lower.omega_guard,
        };
        smc.validate().map_err(rt_err("sliding-mode law"))?;
        if let Some(eta) = lower.force_bounds {
            if !(eta.is_finite() && eta > 0.0 && eta <= 1.0) {
                return Err(AppError::Other(format!(
                    "lower level: force_bounds = {eta} must be a slip-circle radius in (0, 1]"
                )));
            }
        }
        Ok(LateralController {
            data: data.clone(),
            params: params.clone(),
            mu,
            weights,
            feedback,
            allocator,
            observers: [obs; 4],
            smc,
            lower,
            mass_estimate: 1.0 / super::model::inverse_midpoint(data.m_range).0,
            started: false,
            fx0_filtered: [0.0; 4],
            r_ref: 0.0,
            mz: 0.0,
            fx0: [0.0; 4],
            f_hat: [0.0; 4],
            psi: [1.0; 4],
            u_m: [0.0; 4],
            f_d_driver: 0.0,
            f_d_alloc: 0.0,
            mz_alloc: 0.0,
            lo: [0.0; 4],
            hi: [0.0; 4],
        })
    }

    /// The peak slips `(s^peak, β^peak)` used by the weights (A7-15).
    pub fn peak_slips(&self) -> ([f64; 4], [f64; 4]) {
        let p = self.allocator.params();
        (p.s_peak, p.beta_peak)
    }

    /// Per-wheel bounds `(lo, hi)` on `F_x` \[N\] on the slip circle of
    /// radius `eta` at the slip angles `alpha` (module docs).
    pub fn force_bounds(
        &self,
        eta: f64,
        ax: f64,
        ay: f64,
        alpha: &[f64; 4],
    ) -> Result<([f64; 4], [f64; 4]), lpvev_rt::RtError> {
        let ap = self.allocator.params();
        let c = lpvev_rt::allocation::load_fractions(ap, ax, ay)?;
        let (f_min, f_max) = (
            self.params.motor.t_min / self.params.re,
            self.params.motor.t_max / self.params.re,
        );
        let mut lo = [0.0; 4];
        let mut hi = [0.0; 4];
        for i in 0..4 {
            let fz = c[i] * self.mass_estimate * ap.g;
            let a = (alpha[i] / ap.beta_peak[i]).abs();
            let k = eta * ap.s_peak[i] * (1.0 - a * a).max(0.0).sqrt();
            let tyre = self.params.tyre(i);
            hi[i] = tyre.forces(k, alpha[i], fz, self.mu).fx.clamp(0.0, f_max);
            lo[i] = tyre.forces(-k, alpha[i], fz, self.mu).fx.clamp(f_min, 0.0);
        }
        Ok((lo, hi))
    }

    fn try_update(&mut self, y: &Measurement) -> Result<[f64; 4], lpvev_rt::RtError> {
        let tr = &y.truth;
        let h = self.period();
        if !self.started {
            for i in 0..4 {
                self.observers[i].reset(tr.omega[i]);
            }
            self.started = true;
        }
        // Higher level (7.39) with the online clamp and the low-speed fade.
        let (v_min, v_max) = self.data.v_range;
        let v = tr.vx.clamp(v_min, v_max);
        let eta = self.weights.weights(&[1.0 / v, 1.0 / (v * v)])?;
        self.r_ref = self
            .data
            .yaw_reference(tr.vx, y.driver.delta_cmd, Some(self.mu));
        let xi = [tr.beta, tr.r - self.r_ref];
        let fade = ((tr.vx - 1.0) / 2.0).clamp(0.0, 1.0);
        self.mz = fade * self.feedback.step(&eta, &xi)?.u[0];
        // Allocation (7.48).
        let (s, b) = wheel_slips(&self.params, tr.vx, tr.vy, tr.r, tr.delta, &tr.omega);
        let (ax, ay) = tr.accel;
        self.f_d_driver = y.driver.force;
        let alloc = match self.lower.force_bounds {
            None => {
                let a = self
                    .allocator
                    .step(y.driver.force, self.mz, ax, ay, &s, &b)?;
                (self.f_d_alloc, self.mz_alloc) = (y.driver.force, self.mz);
                a
            }
            Some(eta) => {
                let (lo, hi) = self.force_bounds(eta, ax, ay, &b)?;
                (self.lo, self.hi) = (lo, hi);
                let a = self.allocator.step_bounded(
                    y.driver.force,
                    self.mz,
                    ax,
                    ay,
                    &s,
                    &b,
                    &lo,
                    &hi,
                )?;
                (self.f_d_alloc, self.mz_alloc) = (a.f_d, a.m_z);
                a.alloc
            }
        };
        self.fx0 = alloc.fx0;
        self.psi = alloc.psi;
        let a = h / (self.lower.prefilter + h);
        for i in 0..4 {
            self.fx0_filtered[i] += a * (alloc.fx0[i] - self.fx0_filtered[i]);
        }
        // Observer and sliding-mode law per wheel.
        let mut u = [0.0; 4];
        for i in 0..4 {
            self.f_hat[i] = self.observers[i].estimate(tr.omega[i]);
            u[i] = self
                .smc
                .command(self.f_hat[i], self.fx0_filtered[i], tr.omega[i])?;
        }
        for i in 0..4 {
            self.observers[i].propagate(tr.omega[i], u[i])?;
        }
        self.u_m = u;
        Ok(u)
    }
}

impl Controller for LateralController {
    fn period(&self) -> f64 {
        1e-3
    }

    fn update(&mut self, _t: f64, y: &Measurement, _age: f64) -> ControlOutput {
        // On a rejected input the wheels fall back to the driver's torques.
        let u = self.try_update(y).unwrap_or(y.driver.motor);
        let mut out = ControlOutput::default();
        for i in 0..4 {
            out.motor[i] = u[i] - y.driver.motor[i];
        }
        out
    }

    fn log_columns(&self) -> Vec<String> {
        let mut c = vec![
            "r_ref_radps".to_string(),
            "mz_cmd_nm".to_string(),
            "fd_driver_n".to_string(),
            "fd_alloc_n".to_string(),
            "mz_alloc_nm".to_string(),
        ];
        for w in ["fl", "fr", "rl", "rr"] {
            c.push(format!("fx0_{w}_n"));
            c.push(format!("fx_hat_{w}_n"));
            c.push(format!("psi_{w}"));
            c.push(format!("um_{w}_nm"));
            c.push(format!("fx_lo_{w}_n"));
            c.push(format!("fx_hi_{w}_n"));
        }
        c
    }

    fn log_values(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(&[
            self.r_ref,
            self.mz,
            self.f_d_driver,
            self.f_d_alloc,
            self.mz_alloc,
        ]);
        for i in 0..4 {
            out.extend_from_slice(&[
                self.fx0_filtered[i],
                self.f_hat[i],
                self.psi[i],
                self.u_m[i],
                self.lo[i],
                self.hi[i],
            ]);
        }
    }
}
