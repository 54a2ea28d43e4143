//! The book's two simulations (§7.4–7.5; spec §5.4–§5.6): S1, a single
//! lane change with hard braking at 100 km/h on μ = 0.6, and S2, a J-turn
//! from 20 km/h on μ = 0.2 with the accelerator pressed at 5 s, both with
//! 1.2 × the nominal mass (A7-25).  Controlled (the stack of
//! [`super::controller`]) and uncontrolled (equal open-loop torque split,
//! A7-26) runs see the same driver inputs.

use lpvev_vehicle::closed_loop::Simulation;
use lpvev_vehicle::log::Trace;
use lpvev_vehicle::manoeuvre::Manoeuvre;
use lpvev_vehicle::sensors::SensorConfig;
use lpvev_vehicle::VehicleParams;

use super::controller::{LateralController, LowerLevel};
use super::model::DesignData;
use crate::metrics::rms;
use crate::AppError;

/// Wheel names in the simulator's order (FL, FR, RL, RR).
pub const WHEELS: [&str; 4] = ["fl", "fr", "rl", "rr"];

/// `|β|` above which the car is counted as spun out \[rad\] (spec §5.6).
pub const SPIN_BETA: f64 = 0.5;

/// One run's traces and metrics.
#[derive(Clone, Debug)]
pub struct Run {
    /// The simulator trace (100 Hz).
    pub trace: Trace,
    /// Desired yaw rate (7.64) with the friction limit, from the run's own
    /// `vx` and the driver's steer command \[rad/s\].
    pub r_ref: Vec<f64>,
    /// The metrics of spec §5.6.
    pub metrics: Metrics,
}

/// Scalar metrics of spec §5.6.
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
    /// `max |κᵢ|` over the wheels while `vx > 5` m/s.
    pub max_abs_slip_ratio: f64,
    /// `max √((κ/κ^peak)² + (α/α^peak)²)` over wheels while `vx > 5` m/s
    /// (≤ 1: inside the stable slip circle).
    pub max_slip_circle: f64,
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

/// Metrics of one trace; `peaks` are `(κ^peak, α^peak)` per wheel and
/// `path` the desired path sampled on the same time grid.
pub fn metrics(
    data: &DesignData,
    trace: &Trace,
    mu: f64,
    peaks: &([f64; 4], [f64; 4]),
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
    let moving: Vec<bool> = vx.iter().map(|&v| v > 5.0).collect();
    let (mut max_alpha, mut max_kappa, mut max_circle) = (0.0f64, 0.0f64, 0.0f64);
    for (i, w) in WHEELS.iter().enumerate() {
        let kappa = column(trace, &format!("kappa_{w}"))?;
        let alpha = column(trace, &format!("alpha_{w}_rad"))?;
        max_alpha = max_alpha.max(maxabs(&alpha));
        for k in 0..t.len() {
            if moving[k] {
                max_kappa = max_kappa.max(kappa[k].abs());
                let c = (kappa[k] / peaks.0[i]).hypot(alpha[k] / peaks.1[i]);
                max_circle = max_circle.max(c);
            }
        }
    }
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
