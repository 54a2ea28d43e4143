//! Right-hand side of the two-track model (docs/theory/simulator.md#body … #steering),
//! planar, or with the roll/pitch sprung mass of `plant::suspension`
//! (docs/theory/simulator.md#roll-pitch), which replaces the loads, the body
//! accelerations and the wheels' steer angles and camber below.
//!
//! Body (ISO 8855, CG origin), with `F_X,i = F_x,i cos δ_i − F_y,i sin δ_i`,
//! `F_Y,i = F_x,i sin δ_i + F_y,i cos δ_i`:
//!
//! * `m(v̇_x − r v_y) = Σ F_X,i − ½ρ C_dA v_x|v_x| − m g sin θ + f_ext,x`
//! * `m(v̇_y + r v_x) = Σ F_Y,i + f_ext,y`
//! * `I_z ṙ = Σ (x_i F_Y,i − y_i F_X,i) + Σ M_al,i + m_ext,z`
//! * `Ẋ = v_x cos ψ − v_y sin ψ`, `Ẏ = v_x sin ψ + v_y cos ψ`, `ψ̇ = r`
//!
//! Transient slips (relaxation lengths, R-08) — nothing is divided by v:
//! `σκ κ̇' + |v_cx| κ' = ω R_e − v_cx`, `σα α̇' + |v_cx| α' = −v_cy`, and the
//! forces use `κ'` and `α_eff = atan α'`.  Below `v_low` the tyre springs get
//! the damping `−k_low(v) V_s` of R-09.
//!
//! Wheels: `I_w ω̇ = T_m − T_b − R_e F_x − f_r F_z R_e tanh(ω/ω_rr)`; motor and
//! brake torques follow first-order lags; a slowly turning braked wheel is
//! held by the stick model of R-13.
//!
//! Steering mode D: `J_eff δ̈ + b_eff δ̇ = r_σ(F_x2 − F_x1) + M_al1 + M_al2
//! − t_m(F_y1 + F_y2) − τ_f tanh(δ̇/δ̇_ε) + τ_act − τ_stop`.

use super::loads::normal_loads_cos;
use super::state::{idx, NX};
use super::suspension::RollPitch;
use crate::fastmath;
use crate::params::{SteeringMode, VehicleParams, G};
use crate::tyre::{forces_with_coeffs, CurveBatch, CurveCoeffs, FZ_MIN};

/// Wheel-spin speed scale of the rolling-resistance sign smoothing ω_rr [rad/s].
pub const OMEGA_RR: f64 = 0.5;
/// Below this wheel speed [rad/s] a braked wheel may stick (ω_s of R-13).
pub const OMEGA_STICK: f64 = 0.1;
/// Steer-rate scale of the Coulomb friction smoothing δ̇_ε [rad/s].
pub const DELTA_DOT_EPS: f64 = 0.01;

/// Everything held constant over one step (decided at the step start).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepContext {
    /// Effective road-wheel command `[rad]` after faults.
    pub delta_cmd: f64,
    /// Effective mode-D actuator torque [N·m].
    pub tau_act: f64,
    /// δ frozen by a fault.
    pub stuck: bool,
    /// Extra steer-rate limit [rad/s].
    pub rate_limit: f64,
    /// Motor torque targets after clamp and power limit [N·m].
    pub tm_target: [f64; 4],
    /// Brake torque magnitude targets [N·m].
    pub tb_target: [f64; 4],
    /// Road friction per wheel.
    pub mu: [f64; 4],
    /// External force x, force y, yaw moment.
    pub ext: [f64; 3],
    /// Wheels in the brake stick mode.
    pub stick: [bool; 4],
    /// Stick time constant τ_s = 10 h `[s]`.
    pub tau_stick: f64,
}

impl StepContext {
    /// No commands, μ = 1 (used before the first step).
    pub fn idle() -> Self {
        Self {
            delta_cmd: 0.0,
            tau_act: 0.0,
            stuck: false,
            rate_limit: f64::INFINITY,
            tm_target: [0.0; 4],
            tb_target: [0.0; 4],
            mu: [1.0; 4],
            ext: [0.0; 3],
            stick: [false; 4],
            tau_stick: 0.01,
        }
    }
}

/// Per-wheel quantities, for sensors and logs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelOutputs {
    /// Normal load `[N]`.
    pub fz: f64,
    /// Longitudinal tyre force, wheel frame `[N]`.
    pub fx: f64,
    /// Lateral tyre force, wheel frame `[N]`.
    pub fy: f64,
    /// Aligning moment [N·m].
    pub mal: f64,
    /// Reported steady-state slip κ (floor v_ε).
    pub kappa: f64,
    /// Reported slip angle α `[rad]`.
    pub alpha: f64,
    /// Wheel-centre velocity along the wheel [m/s].
    pub vcx: f64,
    /// Wheel-centre velocity across the wheel [m/s].
    pub vcy: f64,
    /// Signed brake torque acting [N·m].
    pub tb: f64,
    /// Whether the wheel is lifted (F_z < F_z,min).
    pub lifted: bool,
}

/// Body-level quantities evaluated together with the derivative.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PlantOutputs {
    /// CG longitudinal acceleration `a_x = v̇_x − r v_y` [m/s²].
    pub ax: f64,
    /// CG lateral acceleration `a_y = v̇_y + r v_x` [m/s²].
    pub ay: f64,
    /// Sideslip `atan2(v_y, max(v_x, v_ε))`, 0 below v_ε `[rad]`.
    pub beta: f64,
    /// Per-wheel quantities fl, fr, rl, rr.
    pub wheels: [WheelOutputs; 4],
    /// Kingpin moment from the scrub radius `r_σ(F_x2 − F_x1)` [N·m].
    pub tau_kingpin: f64,
    /// Sum of the front aligning moments [N·m].
    pub tau_align: f64,
    /// Yaw moment of the longitudinal forces, book form `l_s Σ(−1)^i F_x,i` [N·m].
    pub mz_long: f64,
}

/// Constants derived once from the parameters.
#[derive(Clone, Debug)]
pub struct Derived {
    pub(crate) pos: [(f64, f64); 4],
    pub(crate) k_low: [(f64, f64); 4],
    // Reciprocals, so the right-hand side multiplies instead of dividing.
    inv_sigma: [(f64, f64); 4],
    inv_m: f64,
    inv_iz: f64,
    inv_iw: f64,
    inv_tau_m: f64,
    inv_tau_b: f64,
    inv_tau_lt: f64,
    sin_grade: f64,
    cos_grade: f64,
    // The roll/pitch body, when the parameters have a suspension.
    pub(crate) roll: Option<RollPitch>,
    // Whether a tyre has a load-sensitive cornering stiffness.
    ky_load: bool,
    /// Whether the right-hand side needs the general path (roll/pitch body or
    /// load-sensitive tyres), `rhs_inline::<true>`.
    pub(crate) full: bool,
}

impl Derived {
    /// Precomputes wheel positions and low-speed damping gains.
    pub fn new(p: &VehicleParams) -> Self {
        Self {
            pos: p.wheel_positions(),
            k_low: [0, 1, 2, 3].map(|i| p.low_speed_damping(i)),
            inv_sigma: [0, 1, 2, 3]
                .map(|i| (1.0 / p.tyre(i).sigma_kappa, 1.0 / p.tyre(i).sigma_alpha)),
            inv_m: 1.0 / p.m,
            inv_iz: 1.0 / p.iz,
            inv_iw: 1.0 / p.iw,
            inv_tau_m: 1.0 / p.motor.tau,
            inv_tau_b: 1.0 / p.brake.tau,
            inv_tau_lt: 1.0 / p.tau_load_transfer,
            sin_grade: p.grade.sin(),
            cos_grade: p.grade.cos(),
            roll: p.suspension.as_ref().map(|s| RollPitch::new(p, s)),
            ky_load: p.tyre_front.ky_load.is_some() || p.tyre_rear.ky_load.is_some(),
            full: p.suspension.is_some()
                || p.tyre_front.ky_load.is_some()
                || p.tyre_rear.ky_load.is_some(),
        }
    }
}

/// Evaluates `ẋ = f(x)` and, when `out` is given, the outputs at `x`.
pub fn rhs(
    p: &VehicleParams,
    d: &Derived,
    x: &[f64; NX],
    c: &StepContext,
    out: Option<&mut PlantOutputs>,
) -> [f64; NX] {
    let k = CurveBatch::new(&curve_coeffs(p, &c.mu));
    if d.full {
        rhs_inline::<true, NX>(p, d, &k, x, c, out)
    } else {
        rhs_inline::<false, NX>(p, d, &k, x, c, out)
    }
}

/// The per-step tyre coefficients of the four wheels at road friction `mu`.
pub(crate) fn curve_coeffs(p: &VehicleParams, mu: &[f64; 4]) -> [CurveCoeffs; 4] {
    std::array::from_fn(|i| CurveCoeffs::new(p.tyre(i), mu[i]))
}

/// The normal loads `[fl, fr, rl, rr]` `[N]` at state `x`: the planar
/// filtered transfer (docs/theory/simulator.md#loads) or the suspension's
/// (docs/theory/simulator.md#rp-loads).
#[inline(always)]
pub(crate) fn wheel_loads(p: &VehicleParams, d: &Derived, x: &[f64]) -> [f64; 4] {
    match &d.roll {
        None => normal_loads_cos(p, d.cos_grade, x[idx::AXF], x[idx::AYF]),
        Some(rp) => rp.loads(x, d.cos_grade),
    }
}

/// [`rhs`], always inlined, so that the integrator loop can be compiled for
/// a wider instruction set as a whole (see `Plant::step`). `FULL` must equal
/// `d.full`: `false` compiles the planar body with linear tyre stiffness
/// alone (the rear wheels unsteered, no load-sensitivity factors). `N` is
/// the state length: `NX`, or `NX_PLANAR` for the planar body (which then
/// integrates without the body-angle states).
#[inline(always)]
pub(crate) fn rhs_inline<const FULL: bool, const N: usize>(
    p: &VehicleParams,
    d: &Derived,
    k: &CurveBatch<4>,
    x: &[f64; N],
    c: &StepContext,
    mut out: Option<&mut PlantOutputs>,
) -> [f64; N] {
    let mut dx = [0.0; N];
    let (vx, vy, r, psi) = (x[idx::VX], x[idx::VY], x[idx::R], x[idx::PSI]);
    let fz = if FULL {
        wheel_loads(p, d, x)
    } else {
        normal_loads_cos(p, d.cos_grade, x[idx::AXF], x[idx::AYF])
    };
    let (sd, cd) = sin_cos(x[idx::DELTA]);
    let mut steer = [(sd, cd), (sd, cd), (0.0, 1.0), (0.0, 1.0)];
    let mut ky_scale = [1.0; 4];
    if FULL && d.ky_load {
        for (i, s) in ky_scale.iter_mut().enumerate() {
            *s = p.tyre(i).ky_scale(fz[i]);
        }
    }
    let mut shift = None;
    let mut vy_shift = [0.0; 4];
    if let Some(rp) = d.roll.as_ref().filter(|rp| FULL && rp.kinematics) {
        let angles = rp.steer_angles(x, x[idx::DELTA]);
        for i in 0..4 {
            steer[i] = sin_cos(angles[i]);
        }
        shift = Some(rp.camber_shift(x, &ky_scale));
        let phi_d = x[idx::PHI_DOT];
        vy_shift = [
            rp.slip_h.0 * phi_d,
            rp.slip_h.0 * phi_d,
            rp.slip_h.1 * phi_d,
            rp.slip_h.1 * phi_d,
        ];
    }
    let wk = WheelKinematics {
        steer,
        ky_scale,
        shift,
        vy_shift,
    };
    let w = wheels_rhs(p, d, k, x, c, &wk, &fz, &mut dx, out.as_deref_mut());

    let f_aero = 0.5 * p.rho_air * p.cd_a * vx * vx.abs();
    let f_grade = p.m * G * d.sin_grade;
    let (ax, ay) = match d.roll.as_ref().filter(|_| FULL) {
        None => (
            (w.sum_fx - f_aero - f_grade + c.ext[0]) * d.inv_m,
            (w.sum_fy + c.ext[1]) * d.inv_m,
        ),
        Some(rp) => {
            let fx = w.sum_fx - f_aero - f_grade + c.ext[0];
            let (ax, ay, phi_dd, theta_dd) = rp.body(x, fx, w.sum_fy + c.ext[1]);
            dx[idx::PHI] = x[idx::PHI_DOT];
            dx[idx::PHI_DOT] = phi_dd;
            dx[idx::THETA] = x[idx::THETA_DOT];
            dx[idx::THETA_DOT] = theta_dd;
            (ax, ay)
        }
    };
    let (spsi, cpsi) = sin_cos(psi);
    dx[idx::X] = vx * cpsi - vy * spsi;
    dx[idx::Y] = vx * spsi + vy * cpsi;
    dx[idx::PSI] = r;
    dx[idx::VX] = ax + r * vy;
    dx[idx::VY] = ay - r * vx;
    dx[idx::R] = (w.mz + c.ext[2]) * d.inv_iz;
    dx[idx::AXF] = (ax - x[idx::AXF]) * d.inv_tau_lt;
    dx[idx::AYF] = (ay - x[idx::AYF]) * d.inv_tau_lt;

    let tau_kingpin = p.steering.r_sigma * (w.fx[1] - w.fx[0]);
    let tau_align = w.mal[0] + w.mal[1];
    if !c.stuck {
        steering_rhs(p, x, c, tau_kingpin + tau_align, &w.fy, &mut dx);
    }

    if let Some(o) = out {
        let v_eps = p.low_speed.v_eps;
        o.ax = ax;
        o.ay = ay;
        o.beta = if vx * vx + vy * vy < v_eps * v_eps {
            0.0
        } else {
            // atan2(v_y, max(v_x, v_ε)), first argument of atan2 positive.
            fastmath::atan(vy / vx.max(v_eps))
        };
        o.tau_kingpin = tau_kingpin;
        o.tau_align = tau_align;
        o.mz_long = 0.25 * (p.tf + p.tr) * (-w.fx[0] + w.fx[1] - w.fx[2] + w.fx[3]);
    }
    dx
}

/// The tyre forces of the four wheels and their sums on the body.
struct WheelForces {
    /// Σ F_X,i, body frame [N].
    sum_fx: f64,
    /// Σ F_Y,i, body frame [N].
    sum_fy: f64,
    /// Yaw moment of the tyre forces about the CG (with the aligning
    /// moments when they enter the yaw balance) [N·m].
    mz: f64,
    /// Longitudinal tyre forces F_x,i, wheel frame [N].
    fx: [f64; 4],
    /// Lateral tyre forces F_y,i, wheel frame [N].
    fy: [f64; 4],
    /// Aligning moments M_al,i [N·m].
    mal: [f64; 4],
}

/// Per-wheel steering and tyre modifiers of one right-hand side.
struct WheelKinematics {
    /// `(sin δ_i, cos δ_i)` of the road-wheel angles.
    steer: [(f64, f64); 4],
    /// Load-sensitivity factors `Ky(Fz)/(cKy Fz)`.
    ky_scale: [f64; 4],
    /// Camber as a lateral-slip shift `[rad]`, when the body has camber or steer kinematics.
    shift: Option<[f64; 4]>,
    /// Subtracted from `v_y` for the wheel velocities: the roll-rate term of
    /// CommonRoad's slip velocity when the tyres see it, else 0 (and `v − 0 = v`
    /// exactly, for every `v`).
    vy_shift: [f64; 4],
}

/// The wheel part of the right-hand side: the four tyres in one batch
/// (see `tyre::forces_batch`), the low-speed damping, the transient slips,
/// the wheel spin with rolling resistance and the brake stick model, the
/// motor and brake lags; writes their derivatives into `dx` and the wheel
/// outputs into `out`.  `wk` holds the road-wheel angles and tyre modifiers.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn wheels_rhs<const N: usize>(
    p: &VehicleParams,
    d: &Derived,
    k: &CurveBatch<4>,
    x: &[f64; N],
    c: &StepContext,
    wk: &WheelKinematics,
    fz: &[f64; 4],
    dx: &mut [f64; N],
    mut out: Option<&mut PlantOutputs>,
) -> WheelForces {
    let (vx, vy, r) = (x[idx::VX], x[idx::VY], x[idx::R]);
    let v_eps = p.low_speed.v_eps;
    let v_low = p.low_speed.v_low;
    let (mut sum_fx, mut sum_fy, mut mz) = (0.0, 0.0, 0.0);
    let mut fx_w = [0.0; 4];
    let mut fy_w = [0.0; 4];
    let mut mal_w = [0.0; 4];
    // All four tyres are evaluated in one batch (see `tyre::forces_batch`).
    // Plain loops rather than `array::map`, so that everything inlines into
    // the vectorised integrator.
    let mut kappa_t = [0.0; 4];
    let mut alpha_t = [0.0; 4];
    let mut alpha_eff = [0.0; 4];
    for i in 0..4 {
        kappa_t[i] = x[idx::KAPPA + i];
        alpha_t[i] = x[idx::ALPHA + i];
        alpha_eff[i] = fastmath::atan(alpha_t[i]);
    }
    if let Some(shift) = &wk.shift {
        for i in 0..4 {
            alpha_eff[i] += shift[i];
        }
    }
    let tyre_f = forces_with_coeffs(k, kappa_t, alpha_eff, alpha_t, *fz, wk.ky_scale);
    for i in 0..4 {
        let (xi, yi) = d.pos[i];
        let (s, co) = wk.steer[i];
        let vxi = vx - r * yi;
        let vyi = (vy - wk.vy_shift[i]) + r * xi;
        let vcx = vxi * co + vyi * s;
        let vcy = -vxi * s + vyi * co;
        let omega = x[idx::OMEGA + i];
        let (kappa_t, alpha_t) = (kappa_t[i], alpha_t[i]);
        let vsx = vcx - omega * p.re;
        let abs_vcx = vcx.abs();

        let lifted = fz[i] < FZ_MIN;
        let f = tyre_f[i];
        let (mut fx, mut fy, mal) = (f.fx, f.fy, f.mal);
        if !lifted && abs_vcx < v_low {
            let w = 0.5 * (1.0 + (std::f64::consts::PI * abs_vcx / v_low).cos());
            fx -= w * d.k_low[i].0 * vsx;
            fy -= w * d.k_low[i].1 * vcy;
        }
        fx_w[i] = fx;
        fy_w[i] = fy;
        mal_w[i] = mal;
        let fxb = fx * co - fy * s;
        let fyb = fx * s + fy * co;
        sum_fx += fxb;
        sum_fy += fyb;
        mz += xi * fyb - yi * fxb;
        if p.aligning_moment_in_yaw {
            mz += mal;
        }

        dx[idx::KAPPA + i] = (-vsx - abs_vcx * kappa_t) * d.inv_sigma[i].0;
        dx[idx::ALPHA + i] = (-vcy - abs_vcx * alpha_t) * d.inv_sigma[i].1;
        let tb = wheel_spin_rhs(p, d, x, c, i, fz[i], fx, dx);

        if let Some(o) = out.as_deref_mut() {
            let floor = abs_vcx.max(v_eps);
            o.wheels[i] = super::two_track::WheelOutputs {
                fz: fz[i],
                fx,
                fy,
                mal,
                kappa: (omega * p.re - vcx) / floor,
                // atan2(−v_cy, floor) with floor ≥ v_ε > 0.
                alpha: fastmath::atan(-vcy / floor),
                vcx,
                vcy,
                tb,
                lifted,
            };
        }
    }
    WheelForces {
        sum_fx,
        sum_fy,
        mz,
        fx: fx_w,
        fy: fy_w,
        mal: mal_w,
    }
}

/// Wheel `i`'s spin, motor and brake derivatives (rolling resistance with
/// the smoothed sign, the brake stick model of R-13); returns the brake
/// torque `T_b` acting on the wheel.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn wheel_spin_rhs<const N: usize>(
    p: &VehicleParams,
    d: &Derived,
    x: &[f64; N],
    c: &StepContext,
    i: usize,
    fz: f64,
    fx: f64,
    dx: &mut [f64; N],
) -> f64 {
    let omega = x[idx::OMEGA + i];
    // tanh saturates to ±1 in f64 beyond |x| ≈ 19.1; skip the call there.
    let w_rr = omega / OMEGA_RR;
    let sign_rr = if w_rr.abs() > 20.0 {
        w_rr.signum()
    } else {
        w_rr.tanh()
    };
    let m_rr = p.fr * fz * p.re * sign_rr;
    let tm = x[idx::TM + i];
    let tb_mag = x[idx::TB + i].max(0.0);
    let tb = if c.stick[i] {
        (tm - p.re * fx - m_rr + p.iw * omega / c.tau_stick).clamp(-tb_mag, tb_mag)
    } else {
        tb_mag * omega.signum()
    };
    dx[idx::OMEGA + i] = (tm - tb - p.re * fx - m_rr) * d.inv_iw;
    dx[idx::TM + i] = (c.tm_target[i] - tm) * d.inv_tau_m;
    dx[idx::TB + i] = (c.tb_target[i] - tb_mag) * d.inv_tau_b;
    tb
}

/// The steering derivatives of the three steering modes (not called while
/// a fault holds δ): the kinematic filter, the rate-limited actuator, or
/// the kingpin dynamics of mode D with `tau_tyre = r_σ(F_x2 − F_x1) + M_al1
/// + M_al2` and the front lateral forces `fy`.
#[inline(always)]
fn steering_rhs<const N: usize>(
    p: &VehicleParams,
    x: &[f64; N],
    c: &StepContext,
    tau_tyre: f64,
    fy: &[f64; 4],
    dx: &mut [f64; N],
) {
    let st = &p.steering;
    let delta = x[idx::DELTA];
    match st.mode {
        SteeringMode::Kinematic => {
            if let Some(f) = st.kinematic_filter_hz {
                // δ̈ = ω_n²(δ_cmd − δ) − 2ζω_n δ̇, ζ = 0.7, then the angle limit.
                let wn = 2.0 * std::f64::consts::PI * f;
                let target = c.delta_cmd.clamp(-st.delta_max, st.delta_max);
                let dd = x[idx::DELTA_DOT];
                dx[idx::DELTA] = dd;
                dx[idx::DELTA_DOT] = wn * wn * (target - delta) - 1.4 * wn * dd;
            }
        }
        SteeringMode::Actuator => {
            let lim = st.rate_max.min(c.rate_limit);
            dx[idx::DELTA] = ((c.delta_cmd - delta) / st.tau_actuator).clamp(-lim, lim);
        }
        SteeringMode::Kingpin => {
            let dd = x[idx::DELTA_DOT];
            let over = delta.abs() - st.delta_max;
            let tau_stop = if over > 0.0 {
                st.k_stop * over * delta.signum() + st.c_stop * dd
            } else {
                0.0
            };
            let torque = tau_tyre
                - st.mech_trail * (fy[0] + fy[1])
                - st.tau_friction * (dd / DELTA_DOT_EPS).tanh()
                + c.tau_act
                - tau_stop;
            dx[idx::DELTA] = dd;
            dx[idx::DELTA_DOT] = (torque - st.b_eff * dd) / st.j_eff;
        }
    }
}

/// `(sin x, cos x)` through the branch-free [`fastmath`] functions (the
/// angles here are δ and ψ; ψ is unwrapped and falls back to libm beyond
/// the fast functions' range of 10⁶ rad).
#[inline(always)]
fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= 1e6 {
        (fastmath::sin(x), fastmath::cos(x))
    } else {
        x.sin_cos()
    }
}
