//! The book's two simulations (Sections 7.4–7.5; docs/theory/ch7.md#scenarios): S1, a single
//! lane change with hard braking at 100 km/h on μ = 0.6, and S2, a J-turn
//! from 20 km/h on μ = 0.2 with the accelerator pressed at 5 s, both with
//! 1.2 × the nominal mass (A7-25).  Controlled (the stack of
//! [`super::controller`]) and uncontrolled (equal open-loop torque split,
//! A7-26) runs see the same driver inputs.
//!
//! # The stable slip region
//!
//! A wheel is *inside the stable region* at an instant when its combined
//! normalised slip `λ = √((κ/κ^peak)² + (α/α^peak)²) ≤ 1`, with `κ`, `α`
//! the simulator's reported wheel slip ratio and slip angle (trace
//! columns `kappa_w`, `alpha_w_rad`) and `κ^peak`, `α^peak` the arguments
//! of the maxima of the pure-slip Magic-Formula curves `F_x0(κ)`, `F_y0(α)`
//! of that wheel's tyre at its current load (`fz_w_n`) and the road μ;
//! `λ ≤ 1` implies `|κ| ≤ κ^peak` and `|α| ≤ α^peak` (below the peak of
//! both curves, where `∂F/∂slip > 0`).  The peaks are found here by a
//! dense scan of the curves ([`peak_slips_scan`], independent of the
//! golden-section search the controller's weights use), cached per
//! 10 N of load.  The region is evaluated while `vx > 2` m/s: the slip
//! ratio of a car coming to rest (S1's end) is ill-conditioned.
//! (The transient slip states the forces use, `kappa_tr_w` and
//! `atan alpha_tr_w`, give the same controlled maxima within 0.002 in
//! S1 and S2.)

use lpvev_vehicle::closed_loop::Simulation;
use lpvev_vehicle::log::Trace;
use lpvev_vehicle::manoeuvre::Manoeuvre;
use lpvev_vehicle::sensors::SensorConfig;
use lpvev_vehicle::VehicleParams;
use std::collections::HashMap;

use super::controller::{LateralController, LowerLevel};
use super::model::DesignData;
use crate::metrics::rms;
use crate::AppError;

/// Wheel names in the simulator's order (FL, FR, RL, RR).
pub const WHEELS: [&str; 4] = ["fl", "fr", "rl", "rr"];

/// `|β|` above which the car is counted as spun out \[rad\] (docs/theory/ch7.md#scenarios).
pub const SPIN_BETA: f64 = 0.5;

/// One run's traces and metrics.
#[derive(Clone, Debug)]
pub struct Run {
    /// The simulator trace (100 Hz).
    pub trace: Trace,
    /// Desired yaw rate (7.64) with the friction limit, from the run's own
    /// `vx` and the driver's steer command \[rad/s\].
    pub r_ref: Vec<f64>,
    /// The metrics of docs/theory/ch7.md#scenarios.
    pub metrics: Metrics,
}

/// Speed above which the stable slip region is evaluated \[m/s\].
pub const SLIP_WINDOW_VX: f64 = 2.0;

/// The stable-region figures of one wheel over a run (`vx > 2` m/s).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct WheelSlipStats {
    /// `max λ` (≤ 1: inside the stable region throughout).
    pub max_radius: f64,
    /// `max |κ|/κ^peak`.
    pub max_kappa_ratio: f64,
    /// `max |α|/α^peak`.
    pub max_alpha_ratio: f64,
    /// Time with `λ > 1` \[s\].
    pub time_outside_s: f64,
    /// Time of `max λ` \[s\].
    pub t_max_s: f64,
}

/// `(κ^peak, α^peak)` of the pure-slip curves of `tyre` at load `fz` and
/// friction `mu` by a scan (steps 10⁻³ on κ ∈ (0, 1], α ∈ (0, 1.5] rad)
/// refined by a scan of step 10⁻⁶ around the best point.
pub fn peak_slips_scan(tyre: &lpvev_vehicle::tyre::TyreParams, fz: f64, mu: f64) -> (f64, f64) {
    let argmax = |f: &dyn Fn(f64) -> f64, hi: f64| {
        let coarse = (1..=(hi * 1000.0) as usize)
            .map(|k| k as f64 * 1e-3)
            .fold((0.0, f64::NEG_INFINITY), |b, x| {
                let y = f(x);
                if y > b.1 {
                    (x, y)
                } else {
                    b
                }
            })
            .0;
        (0..=2000)
            .map(|k| (coarse - 1e-3 + k as f64 * 1e-6).max(1e-7))
            .fold((coarse, f64::NEG_INFINITY), |b, x| {
                let y = f(x);
                if y > b.1 {
                    (x, y)
                } else {
                    b
                }
            })
            .0
    };
    (
        argmax(&|k| tyre.fx_pure(k, fz, mu), 1.0),
        argmax(&|a| tyre.fy_pure(a, fz, mu), 1.5),
    )
}

/// One wheel's normalised slips at one sample: `(t, λ, κ/κ^peak, α/α^peak)`.
pub type SlipSample = (f64, f64, f64, f64);

/// The normalised slips of every wheel at every sample of the window
/// (module docs); other samples are `NaN` (a gap in a plot).
pub fn normalised_slips(
    params: &VehicleParams,
    trace: &Trace,
    mu: f64,
) -> Result<[Vec<SlipSample>; 4], AppError> {
    let t = column(trace, "t_s")?;
    let vx = column(trace, "vx_mps")?;
    let mut cache: HashMap<(usize, i64), (f64, f64)> = HashMap::new();
    let mut out: [Vec<SlipSample>; 4] = Default::default();
    for (i, w) in WHEELS.iter().enumerate() {
        let kappa = column(trace, &format!("kappa_{w}"))?;
        let alpha = column(trace, &format!("alpha_{w}_rad"))?;
        let fz = column(trace, &format!("fz_{w}_n"))?;
        let axle = usize::from(i >= 2);
        for k in 0..t.len() {
            if vx[k] <= SLIP_WINDOW_VX || fz[k] < 100.0 {
                out[i].push((t[k], f64::NAN, f64::NAN, f64::NAN));
                continue;
            }
            let key = (axle, (fz[k] / 10.0).round() as i64);
            let (kp, ap) = *cache
                .entry(key)
                .or_insert_with(|| peak_slips_scan(params.tyre(i), key.1 as f64 * 10.0, mu));
            let (rk, ra) = (kappa[k] / kp, alpha[k] / ap);
            out[i].push((t[k], rk.hypot(ra), rk, ra));
        }
    }
    Ok(out)
}

/// Per-wheel stable-region statistics of a trace (module docs).
pub fn slip_region(
    params: &VehicleParams,
    trace: &Trace,
    mu: f64,
) -> Result<[WheelSlipStats; 4], AppError> {
    let series = normalised_slips(params, trace, mu)?;
    let mut out = [WheelSlipStats {
        max_radius: 0.0,
        max_kappa_ratio: 0.0,
        max_alpha_ratio: 0.0,
        time_outside_s: 0.0,
        t_max_s: 0.0,
    }; 4];
    for (o, s) in out.iter_mut().zip(&series) {
        for k in 0..s.len() {
            let (t, lam, rk, ra) = s[k];
            if !lam.is_finite() {
                continue;
            }
            o.max_kappa_ratio = o.max_kappa_ratio.max(rk.abs());
            o.max_alpha_ratio = o.max_alpha_ratio.max(ra.abs());
            if lam > o.max_radius {
                o.max_radius = lam;
                o.t_max_s = t;
            }
            if lam > 1.0 && k > 0 {
                o.time_outside_s += t - s[k - 1].0;
            }
        }
    }
    Ok(out)
}

/// High-frequency content of the motor torques: per wheel, the RMS of
/// `T − T̄` with `T̄` the centred 0.11 s moving average (content above
/// ≈ 9 Hz) while `vx > 2` m/s, and the frequency of the largest line of
/// its spectrum.  Returns `(max RMS over wheels [N·m], its frequency [Hz])`.
pub fn torque_oscillation(trace: &Trace) -> Result<(f64, f64), AppError> {
    let t = column(trace, "t_s")?;
    let vx = column(trace, "vx_mps")?;
    let h = if t.len() > 1 { t[1] - t[0] } else { 0.01 };
    let half = 5usize;
    let mut best = (0.0f64, 0.0f64);
    for w in WHEELS {
        let tm = column(trace, &format!("tm_{w}_nm"))?;
        let res: Vec<f64> = (half..tm.len().saturating_sub(half))
            .filter(|&k| vx[k] > SLIP_WINDOW_VX)
            .map(|k| tm[k] - tm[k - half..=k + half].iter().sum::<f64>() / (2 * half + 1) as f64)
            .collect();
        if res.len() < 8 {
            continue;
        }
        let r = rms(&res);
        if r > best.0 {
            // largest line of the spectrum (direct DFT, 0.25 Hz steps up to Nyquist)
            let n = res.len() as f64;
            let mut peak = (0.0, 0.0);
            let mut f = 0.25;
            while f < 0.5 / h {
                let (mut c, mut s) = (0.0, 0.0);
                for (k, x) in res.iter().enumerate() {
                    let ph = 2.0 * std::f64::consts::PI * f * k as f64 * h;
                    c += x * ph.cos();
                    s += x * ph.sin();
                }
                let a = (c * c + s * s).sqrt() / n;
                if a > peak.0 {
                    peak = (a, f);
                }
                f += 0.25;
            }
            best = (r, peak.1);
        }
    }
    Ok(best)
}

/// Scalar metrics of docs/theory/ch7.md#scenarios.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// RMS of `r − r_r` over the run \[rad/s\].
    pub rms_yaw_error_radps: f64,
    /// `max |r − r_r|` \[rad/s\].
    pub max_abs_yaw_error_radps: f64,
    /// `max |β|` \[rad\].
    pub max_abs_beta_rad: f64,
    /// `max |αᵢ|` over the wheels \[rad\].
    pub max_abs_slip_angle_rad: f64,
    /// Mean of `sign(r_r)(r_r − r)` where `|r_r| > 0.02` rad/s: positive
    /// when the car turns less than desired (understeer) \[rad/s\].
    pub mean_yaw_deficit_radps: f64,
    /// `max |κᵢ|` over the wheels while `vx > 2` m/s.
    pub max_abs_slip_ratio: f64,
    /// `max λ` over the wheels while `vx > 2` m/s (≤ 1: inside the stable
    /// region, module docs).
    pub max_slip_circle: f64,
    /// The stable-region statistics per wheel (FL, FR, RL, RR).
    pub wheels: [WheelSlipStats; 4],
    /// High-pass RMS of the motor torques, worst wheel \[N·m\].
    pub torque_hf_rms_nm: f64,
    /// Frequency of its largest spectral line \[Hz\].
    pub torque_hf_freq_hz: f64,
    /// `Σ F_D' / Σ F_D` over the samples with `|F_D| > 100 N`: the share of
    /// the driver's force the bounded allocation passed on (`None`
    /// uncontrolled).
    pub driver_force_ratio: Option<f64>,
    /// `max a_sum/g`.
    pub max_asum_g: f64,
    /// First time with `|β| > 0.5` rad \[s\], `None` if never.
    pub spin_time_s: Option<f64>,
    /// Whether the run was stopped because `|β| > 1` rad.
    pub spun_out: bool,
    /// Final lateral position `Y` \[m\].
    pub final_y_m: f64,
    /// Final speed \[m/s\].
    pub final_vx_mps: f64,
    /// Simulated time \[s\].
    pub t_end_s: f64,
    /// `max |M_z|` commanded \[N·m\] (0 uncontrolled).
    pub max_abs_mz_nm: f64,
    /// Largest distance from the desired path (A7-29) at equal times \[m\].
    pub max_path_deviation_m: f64,
}

/// Runs one manoeuvre controlled (`gains` given) or uncontrolled.
pub fn simulate(
    data: &DesignData,
    params: &VehicleParams,
    manoeuvre: &Manoeuvre,
    gains: Option<&[[f64; 2]; 4]>,
    lower: LowerLevel,
) -> Result<(Trace, bool), AppError> {
    let what = format!(
        "{} ({})",
        manoeuvre.name,
        if gains.is_some() {
            "controlled"
        } else {
            "uncontrolled"
        }
    );
    let mut sim = Simulation::new(params.clone(), manoeuvre.clone(), 1e-3)
        .map_err(AppError::simulation(what.clone()))?
        .with_sensors(SensorConfig::ideal())
        .stop_on_spin(true);
    if let Some(g) = gains {
        let c = LateralController::new(data, params, manoeuvre.mu, g, lower)?;
        sim = sim.with_controller(Box::new(c));
    }
    let summary = sim.run().map_err(AppError::simulation(what))?;
    Ok((sim.trace().clone(), summary.spun_out))
}

/// A trace column, or an error naming it.
pub fn column(trace: &Trace, name: &str) -> Result<Vec<f64>, AppError> {
    trace
        .column(name)
        .ok_or_else(|| AppError::Other(format!("trace has no column `{name}`")))
}

/// The desired path (A7-29): `ψ̇_d = r_r`, `Ẋ_d = vx cos ψ_d`,
/// `Ẏ_d = vx sin ψ_d` along the given samples (trapezoidal rule).
pub fn desired_path(t: &[f64], vx: &[f64], r_ref: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let (mut x, mut y, mut psi) = (0.0, 0.0, 0.0);
    let mut xs = Vec::with_capacity(t.len());
    let mut ys = Vec::with_capacity(t.len());
    for k in 0..t.len() {
        if k > 0 {
            let h = t[k] - t[k - 1];
            let psi_new = psi + 0.5 * h * (r_ref[k] + r_ref[k - 1]);
            x += 0.5 * h * (vx[k] * psi_new.cos() + vx[k - 1] * psi.cos());
            y += 0.5 * h * (vx[k] * psi_new.sin() + vx[k - 1] * psi.sin());
            psi = psi_new;
        }
        xs.push(x);
        ys.push(y);
    }
    (xs, ys)
}

/// Metrics of one trace of the vehicle `params`; `path` is the desired
/// path sampled on the same time grid.
pub fn metrics(
    data: &DesignData,
    params: &VehicleParams,
    trace: &Trace,
    mu: f64,
    spun_out: bool,
    path: Option<&(Vec<f64>, Vec<f64>)>,
) -> Result<(Vec<f64>, Metrics), AppError> {
    let t = column(trace, "t_s")?;
    let vx = column(trace, "vx_mps")?;
    let r = column(trace, "r_radps")?;
    let beta = column(trace, "beta_rad")?;
    let delta = column(trace, "delta_cmd_rad")?;
    let asum = column(trace, "asum_g")?;
    let x = column(trace, "x_m")?;
    let y = column(trace, "y_m")?;
    let r_ref: Vec<f64> = vx
        .iter()
        .zip(&delta)
        .map(|(&v, &d)| data.yaw_reference(v, d, Some(mu)))
        .collect();
    let err: Vec<f64> = r.iter().zip(&r_ref).map(|(a, b)| a - b).collect();
    let maxabs = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let moving: Vec<bool> = vx.iter().map(|&v| v > SLIP_WINDOW_VX).collect();
    let (mut max_alpha, mut max_kappa) = (0.0f64, 0.0f64);
    for w in WHEELS.iter() {
        let kappa = column(trace, &format!("kappa_{w}"))?;
        let alpha = column(trace, &format!("alpha_{w}_rad"))?;
        max_alpha = max_alpha.max(maxabs(&alpha));
        for k in 0..t.len() {
            if moving[k] {
                max_kappa = max_kappa.max(kappa[k].abs());
            }
        }
    }
    let wheels = slip_region(params, trace, mu)?;
    let max_circle = wheels.iter().fold(0.0f64, |m, w| m.max(w.max_radius));
    let (torque_hf_rms_nm, torque_hf_freq_hz) = torque_oscillation(trace)?;
    let driver_force_ratio = match (trace.column("fd_driver_n"), trace.column("fd_alloc_n")) {
        (Some(d), Some(a)) => {
            let (sd, sa) = d
                .iter()
                .zip(&a)
                .filter(|(d, _)| d.abs() > 100.0)
                .fold((0.0, 0.0), |(x, y), (d, a)| (x + d, y + a));
            (sd != 0.0).then(|| sa / sd)
        }
        _ => None,
    };
    let spin_time_s = t
        .iter()
        .zip(&beta)
        .find(|(_, b)| b.abs() > SPIN_BETA)
        .map(|(&t, _)| t);
    let max_abs_mz_nm = trace.column("mz_cmd_nm").map(|m| maxabs(&m)).unwrap_or(0.0);
    let max_path_deviation_m = match path {
        Some((xd, yd)) => (0..t.len().min(xd.len()))
            .map(|k| (x[k] - xd[k]).hypot(y[k] - yd[k]))
            .fold(0.0, f64::max),
        None => 0.0,
    };
    let deficit: Vec<f64> = r_ref
        .iter()
        .zip(&r)
        .filter(|(rr, _)| rr.abs() > 0.02)
        .map(|(rr, r)| rr.signum() * (rr - r))
        .collect();
    let mean_yaw_deficit_radps = if deficit.is_empty() {
        0.0
    } else {
        deficit.iter().sum::<f64>() / deficit.len() as f64
    };
    let last = |v: &[f64]| v.last().copied().unwrap_or(f64::NAN);
    let m = Metrics {
        rms_yaw_error_radps: rms(&err),
        max_abs_yaw_error_radps: maxabs(&err),
        max_abs_beta_rad: maxabs(&beta),
        mean_yaw_deficit_radps,
        max_abs_slip_angle_rad: max_alpha,
        max_abs_slip_ratio: max_kappa,
        max_slip_circle: max_circle,
        wheels,
        torque_hf_rms_nm,
        torque_hf_freq_hz,
        driver_force_ratio,
        max_asum_g: maxabs(&asum),
        spin_time_s,
        spun_out,
        final_y_m: last(&y),
        final_vx_mps: last(&vx),
        t_end_s: last(&t),
        max_abs_mz_nm,
        max_path_deviation_m,
    };
    Ok((r_ref, m))
}
