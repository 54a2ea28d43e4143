//! Quarter-car simulation of one driven wheel with the tyre-force
//! observer (7.53) and the sliding-mode law (7.61) at 1 kHz — the check
//! that the gain conditions (7.62) imply convergence of the sliding
//! variable `σ = F̂ − F_x0` into the boundary layer (T7-12, docs/theory/ch7.md#checks).
//!
//! Plant: wheel spin `I ω̇ = T − F_x R_T` and body `m_q v̇ = F_x` (a quarter
//! of the vehicle mass), `F_x = F_x0,tyre(κ)` from the simulator's pure-slip
//! Magic Formula at the static load, `κ = (ω R_T − v)/max(v, 0.5)`,
//! integrated by RK4 at 0.1 ms; ideal actuator (`T = k u_m`), the
//! conditions being stated for it.
//!
//! The conditions are checked the way a designer can: with the bound
//! `|ω̇| ≤ Ω = 30 rad/s²` of A7-20 (docs/theory/ch7.md#a7-20) and the reference's largest slope,
//! `η = (ϑ/R_T)(L − IΩ) − max|Ḟ_x0|`; the run then confirms that `|ω̇| ≤ Ω`
//! held inside the layer.  (During the reaching phase the law itself sets
//! `I ω̇ ≈ −L sat(σ/Φ)`, so `L > I|ω̇|` cannot be read pointwise there: the
//! book's argument treats `ω̇` as an exogenous bounded signal.)

use lpvev_rt::wheel_force::{gain_margin, ForceObserver, SlidingModeTorque};
use lpvev_vehicle::VehicleParams;

use super::controller::LowerLevel;
use crate::AppError;

/// The bound `Ω` on `|ω̇|` assumed in (7.62) (A7-20, docs/theory/ch7.md#motor-law) \[rad/s²\].
pub const OMEGA_DOT_BOUND: f64 = 30.0;

/// Outcome of one quarter-car run.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct WheelRun {
    /// `η = (ϑ/R_T)(L − IΩ) − max|Ḟ_x0|` \[N/s\] (> 0: (7.62) holds).
    pub design_margin_n_per_s: f64,
    /// `(ϑ/R_T)(L − I max|ω̇|) − max|Ḟ_x0|` with the `max |ω̇|` observed in
    /// the layer: (7.62) checked a posteriori on the run \[N/s\].
    pub posterior_margin_n_per_s: f64,
    /// `max |ω̇|` after the first entry into the layer \[rad/s²\].
    pub max_omega_dot_in_layer: f64,
    /// `min (ϑ/R_T)(L − I|ω̇|) − |Ḟ_x0|` along the run after the first
    /// entry, with the plant's `ω̇` \[N/s\].
    pub min_margin_in_layer_n_per_s: f64,
    /// Predicted reaching-time bound `|σ(0)|/η` \[s\] (∞ if `η ≤ 0`).
    pub predicted_reach_s: f64,
    /// First time with `|σ| ≤ Φ` \[s\].
    pub reach_s: Option<f64>,
    /// `max |σ|` after the first entry into the layer \[N\].
    pub max_sigma_after_reach_n: f64,
    /// `max |F_x − F_x0|` after the first entry (true tracking error) \[N\].
    pub max_force_error_after_reach_n: f64,
    /// `Φ` \[N\].
    pub phi_n: f64,
    /// Time, `F_x0`, `F̂`, `F_x`, `u_m` at 1 kHz.
    pub samples: Vec<[f64; 5]>,
}

/// The reference force `F_x0(t)`: `f0` until 0.3 s, a ramp of slope
/// `rate` \[N/s\] to −1200 N (braking), from 0.8 s a ramp to +600 N (driving).
pub fn reference(t: f64, f0: f64, rate: f64) -> f64 {
    let seg = |from: f64, to: f64, t0: f64, t: f64| {
        let step = rate * (t - t0).max(0.0);
        if to > from {
            (from + step).min(to)
        } else {
            (from - step).max(to)
        }
    };
    if t < 0.8 {
        seg(f0, -1200.0, 0.3, t)
    } else {
        seg(seg(f0, -1200.0, 0.3, 0.8), 600.0, 0.8, t)
    }
}

/// Runs 1.5 s of the quarter car at speed `v0` on friction `mu` with the
/// reference of [`reference()`] (`f0` = −600 N, slope `rate`).
pub fn run(
    params: &VehicleParams,
    lower: &LowerLevel,
    mu: f64,
    v0: f64,
    rate: f64,
) -> Result<WheelRun, AppError> {
    let err = |e: lpvev_rt::RtError| AppError::Runtime {
        what: "quarter-car wheel".into(),
        message: e.to_string(),
    };
    let (iw, rt, k) = (params.iw, params.re, params.motor.gain);
    let tyre = params.tyre(0);
    let fz = params.fz_static_front();
    let mq = params.m / 4.0;
    let mut obs = ForceObserver::new(iw, rt, k, lower.theta, 1e-3).map_err(err)?;
    let smc = SlidingModeTorque {
        rt,
        k,
        l_gain: lower.l_gain,
        phi: lower.phi,
        t_min: params.motor.t_min,
        t_max: params.motor.t_max,
        omega_guard: lower.omega_guard,
    };
    smc.validate().map_err(err)?;
    let force = |omega: f64, v: f64| {
        let kappa = (omega * rt - v) / v.abs().max(0.5);
        tyre.fx_pure(kappa, fz, mu)
    };
    let rhs = |s: [f64; 2], torque: f64| {
        let f = force(s[0], s[1]);
        [(torque - f * rt) / iw, f / mq]
    };
    let f0 = -600.0;
    let mut s = [v0 / rt, v0];
    obs.reset(s[0]);
    let h = 1e-4;
    let sub = 10;
    let mut samples = Vec::new();
    let mut min_margin = f64::INFINITY;
    let mut max_wdot = 0.0f64;
    let mut max_slope = 0.0f64;
    let mut reach: Option<f64> = None;
    let (mut max_sigma, mut max_ferr) = (0.0f64, 0.0f64);
    let mut sigma0 = None;
    for n in 0..1500 {
        let t = n as f64 * 1e-3;
        let fx0 = reference(t, f0, rate);
        let fx0_dot = (reference(t + 1e-3, f0, rate) - fx0) / 1e-3;
        let f_hat = obs.estimate(s[0]);
        let u = smc.command(f_hat, fx0, s[0]).map_err(err)?;
        obs.propagate(s[0], u).map_err(err)?;
        let sigma = f_hat - fx0;
        let f_true = force(s[0], s[1]);
        sigma0.get_or_insert(sigma.abs());
        let omega_dot = rhs(s, k * u)[0];
        max_slope = max_slope.max(fx0_dot.abs());
        if reach.is_none() && sigma.abs() <= lower.phi {
            reach = Some(t);
        }
        if reach.is_some() {
            min_margin = min_margin.min(gain_margin(
                lower.theta,
                rt,
                lower.l_gain,
                iw,
                omega_dot,
                fx0_dot,
            ));
            max_wdot = max_wdot.max(omega_dot.abs());
            max_sigma = max_sigma.max(sigma.abs());
            max_ferr = max_ferr.max((f_true - fx0).abs());
        }
        samples.push([t, fx0, f_hat, f_true, u]);
        for _ in 0..sub {
            let torque = k * u;
            let k1 = rhs(s, torque);
            let k2 = rhs([s[0] + 0.5 * h * k1[0], s[1] + 0.5 * h * k1[1]], torque);
            let k3 = rhs([s[0] + 0.5 * h * k2[0], s[1] + 0.5 * h * k2[1]], torque);
            let k4 = rhs([s[0] + h * k3[0], s[1] + h * k3[1]], torque);
            for j in 0..2 {
                s[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
    }
    let design = gain_margin(
        lower.theta,
        rt,
        lower.l_gain,
        iw,
        OMEGA_DOT_BOUND,
        max_slope,
    );
    let predicted = if design > 0.0 {
        sigma0.unwrap_or(0.0) / design
    } else {
        f64::INFINITY
    };
    Ok(WheelRun {
        design_margin_n_per_s: design,
        posterior_margin_n_per_s: gain_margin(
            lower.theta,
            rt,
            lower.l_gain,
            iw,
            max_wdot,
            max_slope,
        ),
        max_omega_dot_in_layer: max_wdot,
        min_margin_in_layer_n_per_s: min_margin,
        predicted_reach_s: predicted,
        reach_s: reach,
        max_sigma_after_reach_n: max_sigma,
        max_force_error_after_reach_n: max_ferr,
        phi_n: lower.phi,
        samples,
    })
}

/// Inside the boundary layer the law (7.61) is linear,
/// `T_cmd = R_T F̂ − (L/Φ)(F̂ − F_x0)`, and the wheel loop it closes is a
/// linear system: wheel `I ω̇ = T − R_T F_x`, tyre force with the
/// relaxation length `σ_κ` (`(σ_κ/v) Ḟ_x = K_x (R_T ω − v)/v − F_x`,
/// `K_x` the slip stiffness at load `F_z`, independent of μ for this
/// tyre), motor lag `τ_m Ṫ = T_cmd − T`, the sample-and-hold delay of half
/// a control period (first-order Padé, output `u` = the command being
/// applied), and the observer as implemented: it assumes the commanded
/// torque acts, `dF̂/dt = ϑ((u − I ω̇)/R_T − F̂) = ϑ(F_x + (u − T)/R_T − F̂)`.  (7.62) is a reaching
/// condition for an ideal actuator and says nothing about this loop: its
/// gain `ϑL/(R_TΦ)` must stay compatible with `τ_m` and the tyre mode.
///
/// Returns the poles \[1/s\] of that loop at speed `v` \[m/s\] and load `fz`.
pub fn layer_loop_poles(
    params: &VehicleParams,
    lower: &LowerLevel,
    v: f64,
    fz: f64,
    period: f64,
) -> Result<Vec<faer::c64>, AppError> {
    let (iw, rt) = (params.iw, params.re);
    let tyre = params.tyre(0);
    let kw = tyre.kx(fz, 1.0) * rt / v;
    let tr = tyre.sigma_kappa / v;
    let tm = params.motor.tau;
    let g = lower.l_gain / lower.phi;
    let th = lower.theta;
    let tau = 0.5 * period;
    // states ω, F_x, T, F̂, Padé state
    let mut a = faer::Mat::<f64>::zeros(5, 5);
    a[(0, 1)] = -rt / iw;
    a[(0, 2)] = 1.0 / iw;
    a[(1, 0)] = kw / tr;
    a[(1, 1)] = -1.0 / tr;
    a[(2, 2)] = -1.0 / tm;
    a[(2, 3)] = -(rt - g) / tm;
    a[(2, 4)] = 2.0 / tm;
    // F̂' = ϑ(F_x + (y − T)/R_T − F̂), y = 2p − (R_T − g)F̂ (Padé output)
    a[(3, 1)] = th;
    a[(3, 2)] = -th / rt;
    a[(3, 3)] = -th - th * (rt - g) / rt;
    a[(3, 4)] = 2.0 * th / rt;
    a[(4, 3)] = 2.0 / tau * (rt - g);
    a[(4, 4)] = -2.0 / tau;
    let ss = lpvev_lpv::StateSpace::new(
        a,
        faer::Mat::zeros(5, 1),
        faer::Mat::zeros(1, 5),
        faer::Mat::zeros(1, 1),
    )
    .map_err(|e| AppError::Other(format!("boundary-layer loop: {e}")))?;
    ss.poles()
        .map_err(|e| AppError::Other(format!("boundary-layer loop poles: {e}")))
}

/// The least stable pole of [`layer_loop_poles`] over a speed × load grid.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct LayerLoopScan {
    /// `Φ` \[N\].
    pub phi_n: f64,
    /// Largest real part \[1/s\] (< 0: the linearised layer loop is stable).
    pub worst_abscissa: f64,
    /// Its speed \[m/s\].
    pub at_speed_mps: f64,
    /// Its load \[N\].
    pub at_load_n: f64,
    /// Its frequency \[Hz\].
    pub freq_hz: f64,
    /// Smallest damping ratio `−Re λ/|λ|` of the oscillatory poles.
    pub min_damping: f64,
}

/// Scans `v ∈ [v_lo, v_hi]` (33 points) × loads `{0.5, 1, 1.5} F_z,static`
/// (the rear static load of `params`).
pub fn scan_layer_loop(
    params: &VehicleParams,
    lower: &LowerLevel,
    v_lo: f64,
    v_hi: f64,
) -> Result<LayerLoopScan, AppError> {
    let fz0 = params.fz_static_rear();
    let mut out = LayerLoopScan {
        phi_n: lower.phi,
        worst_abscissa: f64::NEG_INFINITY,
        at_speed_mps: 0.0,
        at_load_n: 0.0,
        freq_hz: 0.0,
        min_damping: f64::INFINITY,
    };
    for k in 0..=32 {
        let v = v_lo + (v_hi - v_lo) * k as f64 / 32.0;
        for s in [0.5, 1.0, 1.5] {
            for p in layer_loop_poles(params, lower, v, s * fz0, 1e-3)? {
                if p.im.abs() > 1e-9 {
                    out.min_damping = out.min_damping.min(-p.re / p.re.hypot(p.im));
                }
                if p.re > out.worst_abscissa {
                    out.worst_abscissa = p.re;
                    out.at_speed_mps = v;
                    out.at_load_n = s * fz0;
                    out.freq_hz = p.im.abs() / (2.0 * std::f64::consts::PI);
                }
            }
        }
    }
    Ok(out)
}
