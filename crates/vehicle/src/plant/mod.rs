//! The nonlinear plant: two-track body (planar, or with the roll/pitch
//! sprung mass of `plant::suspension`), wheels, tyres, load transfer, actuators
//! and steering, advanced by fixed-step RK4 (R-01, R-20).
//!
//! One [`Plant::step`] advances `h` seconds with the inputs held (ZOH). At the
//! start of each step the plant decides everything that must stay frozen over
//! the RK4 stages: the effective steering command after faults, the motor
//! torque targets (clamp to `[t_min, t_max]` and the power limit
//! `|T| ≤ P_max/max(|ω|, ω_base)`, `ω_base = P_max/T_max`, then all four
//! scaled together to the battery limit `Σ|T ω| ≤ P_batt`), and the brake
//! stick/slip mode of every wheel (R-13).

pub mod input;
pub mod loads;
pub mod state;
pub mod steering;
pub(crate) mod suspension;
pub mod two_track;

pub use input::PlantInput;
use state::NX_PLANAR;
pub use state::{idx, VehicleState, NX};
pub use steering::{ScheduledFault, SteeringFault};
pub use two_track::{PlantOutputs, WheelOutputs};

use crate::error::VehicleError;
use crate::integrator::rk4_step;
use crate::params::{SteeringMode, VehicleParams};
use crate::tyre::{CurveBatch, CurveCoeffs};
use two_track::{rhs_inline, Derived, StepContext, OMEGA_STICK};

/// Speed below which a held vehicle counts as stopped, v_stop [m/s] (R-23).
pub const V_STOP: f64 = 0.05;

/// Discrete events of the plant (logged to `events.csv`).
#[derive(Clone, Debug, PartialEq)]
pub enum PlantEvent {
    /// A steering fault became active.
    Fault {
        /// Time `[s]`.
        t: f64,
        /// The fault.
        fault: SteeringFault,
    },
    /// A wheel lifted off (F_z < F_z,min).
    WheelLift {
        /// Time `[s]`.
        t: f64,
        /// Wheel index 0–3.
        wheel: usize,
    },
    /// The vehicle entered the stopped state.
    Stopped {
        /// Time `[s]`.
        t: f64,
    },
}

/// The simulated vehicle.
#[derive(Clone, Debug)]
pub struct Plant {
    params: VehicleParams,
    derived: Derived,
    h: f64,
    t: f64,
    state: VehicleState,
    // Outputs are evaluated on demand: one extra right-hand side per step
    // only when someone reads them.
    outputs: std::cell::OnceCell<PlantOutputs>,
    ctx: StepContext,
    faults: Vec<steering::ScheduledFault>,
    fault_logged: Vec<bool>,
    stuck_delta: Option<f64>,
    stopped: bool,
    lifted: [bool; 4],
    events: Vec<PlantEvent>,
    last_input: PlantInput,
    // Load-independent tyre coefficients at the current road friction.
    coeffs: [CurveCoeffs; 4],
    batch: CurveBatch<4>,
    // Whether the CPU has AVX2 (detected once; see `integrate`).
    wide_simd: bool,
}

impl Plant {
    /// Validates the parameters and the step `h` `[s]` (R-21, checked up to 45 m/s),
    /// and starts at `initial` at t = 0.
    pub fn new(params: VehicleParams, h: f64, initial: VehicleState) -> Result<Self, VehicleError> {
        params.validate()?;
        params.check_step(h, initial.vx().abs().max(45.0))?;
        if let Some(i) = initial.first_non_finite() {
            return Err(VehicleError::InvalidParameter {
                field: format!("initial_state[{i}]"),
                value: initial.0[i],
                reason: "must be finite",
            });
        }
        let derived = Derived::new(&params);
        let coeffs = two_track::curve_coeffs(&params, &[1.0; 4]);
        let batch = CurveBatch::new(&coeffs);
        let mut plant = Self {
            params,
            derived,
            h,
            t: 0.0,
            state: initial,
            outputs: std::cell::OnceCell::new(),
            ctx: StepContext::idle(),
            faults: Vec::new(),
            fault_logged: Vec::new(),
            stuck_delta: None,
            stopped: false,
            lifted: [false; 4],
            events: Vec::new(),
            last_input: PlantInput::coast(1.0),
            wide_simd: wide_simd_available(),
            coeffs,
            batch,
        };
        plant.refresh_outputs();
        Ok(plant)
    }

    /// Adds a steering fault schedule (R-16).
    pub fn with_faults(mut self, faults: Vec<ScheduledFault>) -> Self {
        self.fault_logged = vec![false; faults.len()];
        self.faults = faults;
        self
    }

    /// The parameters the plant runs with.
    pub fn params(&self) -> &VehicleParams {
        &self.params
    }
    /// Simulation time `[s]`.
    pub fn time(&self) -> f64 {
        self.t
    }
    /// Step size h `[s]`.
    pub fn step_size(&self) -> f64 {
        self.h
    }
    /// Current state.
    pub fn state(&self) -> &VehicleState {
        &self.state
    }
    /// Outputs (accelerations, tyre forces, loads …) at the current state.
    pub fn outputs(&self) -> &PlantOutputs {
        self.outputs.get_or_init(|| {
            let fresh;
            let batch = if (0..4).all(|i| self.coeffs[i].mu.to_bits() == self.ctx.mu[i].to_bits()) {
                &self.batch
            } else {
                fresh = CurveBatch::new(&two_track::curve_coeffs(&self.params, &self.ctx.mu));
                &fresh
            };
            evaluate_outputs(
                &self.params,
                &self.derived,
                batch,
                &self.state.0,
                &self.ctx,
                self.wide_simd,
            )
        })
    }
    /// Whether the vehicle is in the stopped state (R-23).
    pub fn is_stopped(&self) -> bool {
        self.stopped
    }
    /// Events so far.
    pub fn events(&self) -> &[PlantEvent] {
        &self.events
    }

    fn context(&mut self, u: &PlantInput) -> StepContext {
        let p = &self.params;
        let cmd = steering::apply_faults(&self.faults, self.t, u.delta_cmd, u.tau_steer_act);
        for (k, f) in self.faults.iter().enumerate() {
            if self.t >= f.at && !self.fault_logged[k] {
                self.fault_logged[k] = true;
                self.events.push(PlantEvent::Fault {
                    t: self.t,
                    fault: f.fault,
                });
            }
        }
        let mut tm_target = [0.0; 4];
        let mut tb_target = [0.0; 4];
        let mut stick = [false; 4];
        for i in 0..4 {
            let omega = self.state.omega(i);
            let mut t = (p.motor.gain * u.t_cmd[i]).clamp(p.motor.t_min, p.motor.t_max);
            if p.motor.p_max.is_finite() && p.motor.t_max > 0.0 {
                let omega_base = p.motor.p_max / p.motor.t_max;
                let lim = p.motor.p_max / omega.abs().max(omega_base);
                t = t.clamp(-lim, lim);
            }
            tm_target[i] = if t.is_finite() { t } else { 0.0 };
            let tb = u.t_brk_cmd[i];
            tb_target[i] = if tb.is_finite() {
                tb.clamp(0.0, p.brake_max(i))
            } else {
                0.0
            };
            stick[i] = omega.abs() <= OMEGA_STICK;
        }
        // Battery limit: scale all motor targets together when Σ|T ω| > P_batt.
        let demand: f64 = (0..4)
            .map(|i| (tm_target[i] * self.state.omega(i)).abs())
            .sum();
        if demand > p.motor.battery_power {
            let k = p.motor.battery_power / demand;
            tm_target.iter_mut().for_each(|t| *t *= k);
        }
        let mu = u.mu.map(|m| if m.is_finite() { m.max(0.0) } else { 0.0 });
        StepContext {
            delta_cmd: cmd.delta_cmd,
            tau_act: cmd.tau_act,
            stuck: cmd.stuck,
            rate_limit: cmd.rate_limit,
            tm_target,
            tb_target,
            mu,
            ext: [u.f_ext_x, u.f_ext_y, u.m_ext_z],
            stick,
            tau_stick: 10.0 * self.h,
        }
    }

    /// Advances one step `h` with the input `u` held (ZOH).
    ///
    /// Fails on a non-finite state and when the vehicle rolls backwards
    /// (`v_x < −0.1 m/s`, out of scope).
    pub fn step(&mut self, u: &PlantInput) -> Result<(), VehicleError> {
        let ctx = self.context(u);
        self.last_input = *u;
        let p = &self.params;
        let st = &p.steering;
        let mut x = self.state.0;

        // Steering decided at the step start: stuck angle, or mode K angle.
        if ctx.stuck {
            let held = *self.stuck_delta.get_or_insert(x[idx::DELTA]);
            x[idx::DELTA] = held;
            x[idx::DELTA_DOT] = 0.0;
        } else {
            self.stuck_delta = None;
            if st.mode == SteeringMode::Kinematic && st.kinematic_filter_hz.is_none() {
                let target = ctx.delta_cmd.clamp(-st.delta_max, st.delta_max);
                let max_change = ctx.rate_limit * self.h;
                let prev = x[idx::DELTA];
                let next = prev + (target - prev).clamp(-max_change, max_change);
                x[idx::DELTA_DOT] = (next - prev) / self.h;
                x[idx::DELTA] = next;
            }
        }

        if self.stopped {
            if self.can_leave_stop(&ctx) {
                self.stopped = false;
            } else {
                self.hold_stopped(&mut x, &ctx);
                self.state = VehicleState(x);
                self.t += self.h;
                self.refresh_outputs_with(&ctx);
                return Ok(());
            }
        }

        let d = &self.derived;
        if (0..4).any(|i| self.coeffs[i].mu.to_bits() != ctx.mu[i].to_bits()) {
            self.coeffs = two_track::curve_coeffs(p, &ctx.mu);
            self.batch = CurveBatch::new(&self.coeffs);
        }
        let mut next = integrate(p, d, &self.batch, &x, self.h, &ctx, self.wide_simd);
        if st.mode == SteeringMode::Kingpin && ctx.stuck {
            next[idx::DELTA] = x[idx::DELTA];
            next[idx::DELTA_DOT] = 0.0;
        }
        self.t += self.h;
        if let Some(i) = VehicleState(next).first_non_finite() {
            return Err(VehicleError::NonFinite {
                t: self.t,
                what: state_name(i).to_string(),
            });
        }
        if next[idx::VX] < -0.1 {
            return Err(VehicleError::Reverse {
                t: self.t,
                vx: next[idx::VX],
            });
        }
        self.state = VehicleState(next);
        if self.should_stop(&ctx) {
            self.stopped = true;
            self.events.push(PlantEvent::Stopped { t: self.t });
            let mut x = self.state.0;
            self.hold_stopped(&mut x, &ctx);
            self.state = VehicleState(x);
        }
        self.refresh_outputs_with(&ctx);
        // Lift detection needs only the loads, not a full evaluation.
        let fz = two_track::wheel_loads(&self.params, &self.derived, &self.state.0);
        for (i, f) in fz.iter().enumerate() {
            let lifted = *f < crate::tyre::FZ_MIN;
            if lifted && !self.lifted[i] {
                self.events.push(PlantEvent::WheelLift {
                    t: self.t,
                    wheel: i,
                });
            }
            self.lifted[i] = lifted;
        }
        Ok(())
    }

    /// R-23: at rest with every wheel slower than ω_s and no motor torque able
    /// to overcome the brakes and rolling resistance.
    fn should_stop(&self, ctx: &StepContext) -> bool {
        let s = &self.state;
        s.vx().abs() < V_STOP
            && s.vy().abs() < V_STOP
            && s.r().abs() < V_STOP
            && (0..4).all(|i| s.omega(i).abs() < OMEGA_STICK)
            && !self.can_leave_stop(ctx)
            && self.params.grade == 0.0
            && ctx.ext.iter().all(|&e| e == 0.0)
    }

    fn can_leave_stop(&self, ctx: &StepContext) -> bool {
        (0..4).any(|i| ctx.tm_target[i].abs() > ctx.tb_target[i] + 1e-9)
            || self.params.grade != 0.0
            || ctx.ext.iter().any(|&e| e != 0.0)
    }

    fn hold_stopped(&self, x: &mut [f64; NX], ctx: &StepContext) {
        for k in [idx::VX, idx::VY, idx::R, idx::AXF, idx::AYF] {
            x[k] = 0.0;
        }
        // The body settles with the vehicle (grade and external loads keep it moving).
        for k in [idx::PHI, idx::PHI_DOT, idx::THETA, idx::THETA_DOT] {
            x[k] = 0.0;
        }
        for i in 0..4 {
            x[idx::OMEGA + i] = 0.0;
            x[idx::KAPPA + i] = 0.0;
            x[idx::ALPHA + i] = 0.0;
            // Actuator lags keep running so that leaving the stop is smooth.
            let a = (-self.h / self.params.motor.tau).exp();
            x[idx::TM + i] = a * x[idx::TM + i] + (1.0 - a) * ctx.tm_target[i];
            let b = (-self.h / self.params.brake.tau).exp();
            x[idx::TB + i] = b * x[idx::TB + i] + (1.0 - b) * ctx.tb_target[i];
        }
    }

    fn refresh_outputs(&mut self) {
        let ctx = self.context(&self.last_input.clone());
        self.refresh_outputs_with(&ctx);
    }

    fn refresh_outputs_with(&mut self, ctx: &StepContext) {
        self.ctx = *ctx;
        self.outputs = std::cell::OnceCell::new();
    }

    /// Overrides the state (for scenario set-up).
    pub fn set_state(&mut self, s: VehicleState) {
        self.state = s;
        self.stopped = false;
        self.refresh_outputs();
    }
}

fn state_name(i: usize) -> &'static str {
    match i {
        idx::X => "x",
        idx::Y => "y",
        idx::PSI => "psi",
        idx::VX => "vx",
        idx::VY => "vy",
        idx::R => "r",
        6..=9 => "omega",
        10..=13 => "kappa_transient",
        14..=17 => "alpha_transient",
        18 | 19 => "load_transfer_filter",
        20 | 21 => "steering",
        22..=25 => "motor_torque",
        26..=29 => "brake_torque",
        idx::PHI | idx::PHI_DOT => "roll",
        _ => "pitch",
    }
}

/// One RK4 step of the plant. The same code is compiled twice: for the
/// baseline target and, on x86-64 CPUs that have it, for AVX2, where the
/// batched tyre curves run four lanes wide. No fused multiply-add is enabled,
/// and every operation involved (+, −, ×, ÷, √, bit selects) is correctly
/// rounded in IEEE 754, so both versions give bit-identical results.
#[inline(always)]
fn integrate(
    p: &VehicleParams,
    d: &Derived,
    k: &CurveBatch<4>,
    x: &[f64; NX],
    h: f64,
    ctx: &StepContext,
    wide_simd: bool,
) -> [f64; NX] {
    #[cfg(target_arch = "x86_64")]
    if wide_simd {
        // SAFETY: `wide_simd` is true only when the running CPU reports AVX2
        // (`wide_simd_available`).
        return unsafe { integrate_avx2(p, d, k, x, h, ctx) };
    }
    let _ = wide_simd;
    integrate_body(p, d, k, x, h, ctx)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn integrate_avx2(
    p: &VehicleParams,
    d: &Derived,
    k: &CurveBatch<4>,
    x: &[f64; NX],
    h: f64,
    ctx: &StepContext,
) -> [f64; NX] {
    integrate_body(p, d, k, x, h, ctx)
}

/// The RK4 step of the full or the planar state, inlined into both the
/// portable and the AVX2 entry (so each is compiled for its target).
#[inline(always)]
fn integrate_body(
    p: &VehicleParams,
    d: &Derived,
    k: &CurveBatch<4>,
    x: &[f64; NX],
    h: f64,
    ctx: &StepContext,
) -> [f64; NX] {
    if d.full {
        rk4_step(x, h, |s| rhs_inline::<true, NX>(p, d, k, s, ctx, None))
    } else {
        let planar = rk4_step(planar_part(x), h, |s| {
            rhs_inline::<false, NX_PLANAR>(p, d, k, s, ctx, None)
        });
        let mut next = *x;
        next[..NX_PLANAR].copy_from_slice(&planar);
        next
    }
}

/// The outputs at state `x` (one right-hand side), in the same two builds as
/// [`integrate`].
fn evaluate_outputs(
    p: &VehicleParams,
    d: &Derived,
    k: &CurveBatch<4>,
    x: &[f64; NX],
    ctx: &StepContext,
    wide_simd: bool,
) -> PlantOutputs {
    #[cfg(target_arch = "x86_64")]
    if wide_simd {
        // SAFETY: `wide_simd` is true only when the running CPU reports AVX2.
        return unsafe { evaluate_outputs_avx2(p, d, k, x, ctx) };
    }
    let _ = wide_simd;
    let mut out = PlantOutputs::default();
    if d.full {
        rhs_inline::<true, NX>(p, d, k, x, ctx, Some(&mut out));
    } else {
        rhs_inline::<false, NX_PLANAR>(p, d, k, planar_part(x), ctx, Some(&mut out));
    }
    out
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn evaluate_outputs_avx2(
    p: &VehicleParams,
    d: &Derived,
    k: &CurveBatch<4>,
    x: &[f64; NX],
    ctx: &StepContext,
) -> PlantOutputs {
    let mut out = PlantOutputs::default();
    if d.full {
        rhs_inline::<true, NX>(p, d, k, x, ctx, Some(&mut out));
    } else {
        rhs_inline::<false, NX_PLANAR>(p, d, k, planar_part(x), ctx, Some(&mut out));
    }
    out
}

/// The states of the planar body, `x[..NX_PLANAR]`.
#[inline(always)]
fn planar_part(x: &[f64; NX]) -> &[f64; NX_PLANAR] {
    x.first_chunk().expect("NX_PLANAR <= NX")
}

fn wide_simd_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::presets;

    /// The AVX2 build of the integrator and the baseline one give the same
    /// bits (no FMA, only correctly rounded operations), over a manoeuvre that
    /// exercises combined slip, load transfer and low speed.
    #[test]
    fn vectorised_and_baseline_integrators_agree_bit_for_bit() {
        let p = presets::fwia_ch7().with_mass_scaled(1.2);
        let run = |wide: bool| {
            let mut plant =
                Plant::new(p.clone(), 1e-3, VehicleState::straight(15.0, p.re)).expect("preset");
            plant.wide_simd = wide && wide_simd_available();
            let mut u = PlantInput::coast(0.7);
            let mut trace = Vec::new();
            for k in 0..3000 {
                let t = k as f64 * 1e-3;
                u.delta_cmd = 0.08 * (2.0 * std::f64::consts::PI * 0.7 * t).sin();
                u.t_cmd = if t < 1.5 { [150.0; 4] } else { [-400.0; 4] };
                u.mu = [0.6, 0.6, 0.5, 0.5];
                plant.step(&u).expect("no failure");
                trace.push(plant.state().0.map(f64::to_bits));
            }
            trace
        };
        assert!(run(true) == run(false));
    }
}
