//! Scenario logs from the nonlinear simulator and the offline replay of
//! the scheduled observer through them (as the book validates on recorded
//! data, Figs 3.11–3.14).
//!
//! The observer `x̂̇ = Ā(vx)x̂ + B̄(vx)δ + L(vx)(y − Cx̂)` is propagated
//! between samples with the exact zero-order-hold discretisation of the
//! frozen matrices (docs/theory/ch3.md#runtime: its error poles reach ≈ −10³ s⁻¹, where
//! explicit Euler at 100 Hz is unstable).

use faer::Mat;
use lpvev_lpv::lti::expm;
use lpvev_lpv::synthesis::finite_frequency_observer::FfObserverDesign;
use lpvev_vehicle::closed_loop::Simulation;
use lpvev_vehicle::manoeuvre::{Manoeuvre, Steering};
use lpvev_vehicle::sensors::SensorConfig;
use lpvev_vehicle::VehicleParams;

use super::identification::Log;
use crate::error::AppError;

/// A simulated run: the measured log and the simulator's truth.
#[derive(Clone, Debug, Default)]
pub struct Run {
    /// Measured signals (GPS speed and sideslip, gyro yaw rate, hand-wheel
    /// angle / steering ratio).
    pub log: Log,
    /// True sideslip at the CG `[rad]`.
    pub beta_true: Vec<f64>,
    /// True yaw rate [rad/s].
    pub r_true: Vec<f64>,
    /// True speed [m/s].
    pub vx_true: Vec<f64>,
    /// Speed from the wheel speeds [m/s] (docs/theory/simulator.md#wheel-speed-vx).
    pub vx_wheel: Vec<f64>,
    /// Speed with the chapter-2 uniform random factor [m/s].
    pub vx_factor: Vec<f64>,
}

impl Run {
    /// The measured log with its speed replaced by `vx` (same length).
    pub fn log_with_speed(&self, vx: &[f64]) -> Log {
        Log {
            vx: vx.to_vec(),
            ..self.log.clone()
        }
    }
}

/// Runs `manoeuvre` on the simulator (1 kHz, logged at 100 Hz) with the
/// given sensors and extracts the log.
pub fn simulate(
    p: &VehicleParams,
    name: &str,
    steering: Steering,
    speed: lpvev_vehicle::manoeuvre::SpeedProfile,
    initial_speed: f64,
    duration: f64,
    sensors: SensorConfig,
) -> Result<Run, AppError> {
    let m = Manoeuvre {
        name: name.into(),
        steering,
        speed,
        mu: 1.0,
        initial_speed,
        duration,
    };
    let mut sim = Simulation::new(p.clone(), m, 1e-3)
        .map_err(AppError::simulation(name))?
        .with_sensors(sensors);
    sim.run().map_err(AppError::simulation(name))?;
    let tr = sim.trace();
    let col = |c: &str| {
        tr.column(c)
            .ok_or_else(|| AppError::Other(format!("{name}: the trace has no column `{c}`")))
    };
    let ratio = p.steering_ratio;
    Ok(Run {
        log: Log {
            t: col("t_s")?,
            vx: col("vx_gps_mps")?,
            delta: col("delta_sw_meas_rad")?
                .into_iter()
                .map(|d| d / ratio)
                .collect(),
            beta: col("beta_meas_rad")?,
            r: col("r_meas_radps")?,
        },
        beta_true: col("beta_rad")?,
        r_true: col("r_radps")?,
        vx_true: col("vx_mps")?,
        vx_wheel: col("vx_wheel_mps")?,
        vx_factor: col("vx_factor_mps")?,
    })
}

/// The observer's `(β̂, ω̂)` along `log` (`open_loop` sets `L = 0`: the
/// nominal model alone, the baseline without measurement feedback).
pub fn replay(
    d: &FfObserverDesign,
    log: &Log,
    open_loop: bool,
) -> Result<(Vec<f64>, Vec<f64>), AppError> {
    let n = log.t.len();
    let mut beta = Vec::with_capacity(n);
    let mut r = Vec::with_capacity(n);
    let mut x = [0.0f64, 0.0];
    let design = |e| AppError::Design {
        what: "chapter 3 observer replay".into(),
        source: e,
    };
    for k in 0..n {
        beta.push(x[0]);
        r.push(x[1]);
        if k + 1 == n {
            break;
        }
        let h = log.t[k + 1] - log.t[k];
        let v = log.vx[k];
        let (a, b) = d.nominal(v).map_err(design)?;
        let l = if open_loop {
            Mat::zeros(2, 1)
        } else {
            d.gain(v).map_err(design)?
        };
        // [F G; 0 0]·h with F = Ā − LC, G = [B̄ L], C = [0 1].
        let m = Mat::from_fn(4, 4, |i, j| {
            if i >= 2 {
                return 0.0;
            }
            h * match j {
                0 => a[(i, 0)],
                1 => a[(i, 1)] - l[(i, 0)],
                2 => b[(i, 0)],
                _ => l[(i, 0)],
            }
        });
        let e = expm(&m);
        let u = [log.delta[k], log.r[k]];
        let nx = [
            e[(0, 0)] * x[0] + e[(0, 1)] * x[1] + e[(0, 2)] * u[0] + e[(0, 3)] * u[1],
            e[(1, 0)] * x[0] + e[(1, 1)] * x[1] + e[(1, 2)] * u[0] + e[(1, 3)] * u[1],
        ];
        if !(nx[0].is_finite() && nx[1].is_finite()) {
            return Err(AppError::Other(format!(
                "observer replay diverged at t = {}",
                log.t[k]
            )));
        }
        x = nx;
    }
    Ok((beta, r))
}
