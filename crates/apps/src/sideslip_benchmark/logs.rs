//! The evaluation logs (docs/theory/sideslip_benchmark.md#logs): drives of
//! the roll/pitch simulator with realistic sensors, and the CommonRoad
//! vehicle-3 reference logs with the same sensor errors added.
//!
//! A [`BenchLog`] holds what an on-board estimator sees (measured speed,
//! road-wheel angle from the quantised hand-wheel encoder, gyro yaw rate,
//! accelerometer lateral acceleration) and the true sideslip it is judged
//! against.  The true sideslip never reaches the identification or the
//! designs.

use std::path::Path;

use lpvev_vehicle::closed_loop::Simulation;
use lpvev_vehicle::manoeuvre::{
    random_speed_profile, Manoeuvre, OptimalPreview, PreviewDriver, RandomSteer, RandomSteerConfig,
    SpeedProfile, SteerProfile, Steering,
};
use lpvev_vehicle::rng::Stream;
use lpvev_vehicle::sensors::SensorConfig;
use lpvev_vehicle::VehicleParams;

use crate::error::AppError;

/// One log: measured signals and the true sideslip, sampled alike.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BenchLog {
    /// Name (e.g. `random_s2`, `iso3888_2_18mps`, `sine_1p5hz_20`).
    pub name: String,
    /// Time `[s]`.
    pub t: Vec<f64>,
    /// Measured speed [m/s].
    pub vx: Vec<f64>,
    /// Measured road-wheel angle `[rad]` (encoder angle over the steering ratio).
    pub delta: Vec<f64>,
    /// Measured yaw rate [rad/s].
    pub r: Vec<f64>,
    /// Measured lateral acceleration [m/s²].
    pub ay: Vec<f64>,
    /// Measured roll rate [rad/s] (the roll-rate gyro).
    pub p: Vec<f64>,
    /// True sideslip at the reference point `[rad]` (evaluation only).
    pub beta_true: Vec<f64>,
    /// The sideslip a navigation system logs ([`navigation_sideslip`]),
    /// for the identification with the measured sideslip only.
    pub beta_nav: Vec<f64>,
    /// The sideslip of the GNSS receiver's body-frame velocity as the car
    /// measures it online (the simulator's GPS/INS: 10 Hz, 50 ms latency,
    /// held; [`gnss_sideslip`] for the CommonRoad logs), for the GNSS
    /// trial only (a third sensor).
    pub beta_gnss: Vec<f64>,
    /// True lateral acceleration [m/s²] (for the log table only).
    pub ay_true: Vec<f64>,
    /// True roll angle of the body `[rad]`, positive right side down (the
    /// accelerometer senses `g sin φ`, [`add_sensor_errors`]).
    pub roll_true: Vec<f64>,
}

impl BenchLog {
    /// Largest |true lateral acceleration| [m/s²].
    pub fn peak_ay(&self) -> f64 {
        self.ay_true.iter().fold(0.0, |m, a| m.max(a.abs()))
    }
}

/// The realistic sensors of the benchmark: the simulator's defaults
/// (docs/theory/simulator.md#sensors: gyro σ 0.003 rad/s with a random-walk
/// bias from 0.002 rad/s, accelerometer σ 0.05 m/s² and bias 0.02 m/s²,
/// hand-wheel encoder quantum 0.1°) with the seed `seed`.
pub fn sensors(seed: u64) -> SensorConfig {
    SensorConfig {
        seed,
        ..SensorConfig::default()
    }
}

/// What a drive on the simulator is.
#[derive(Clone, Debug, PartialEq)]
pub enum Drive {
    /// Band-limited random steering (`cutoff_hz`, RMS road-wheel angle
    /// `rms` `[rad]`) with a random speed profile in `speeds` [m/s], for
    /// `duration` `[s]`, manoeuvre and sensor seed `seed`.
    Random {
        /// Cut-off of the steering `[Hz]`.
        cutoff_hz: f64,
        /// RMS road-wheel angle before clipping `[rad]`.
        rms: f64,
        /// Speed range [m/s].
        speeds: (f64, f64),
        /// Duration `[s]`.
        duration: f64,
        /// Seed of the steering, the speed profile and the sensors.
        seed: u64,
    },
    /// The ISO 3888-2 double lane change at entry speed `speed` [m/s]
    /// (planned path, optimal-preview driver, pedal released), μ = 1,
    /// sensor seed `seed`.
    Iso3888 {
        /// Entry speed [m/s].
        speed: f64,
        /// Sensor seed.
        seed: u64,
    },
}

/// Runs `drive` on the simulator with the vehicle `p` (1 kHz, logged at
/// 100 Hz) and the benchmark's sensors.
pub fn simulate(p: &VehicleParams, drive: &Drive) -> Result<BenchLog, AppError> {
    let (name, manoeuvre, seed, preview) = match *drive {
        Drive::Random {
            cutoff_hz,
            rms,
            speeds,
            duration,
            seed,
        } => {
            let name = format!("random_s{seed}");
            let steer = RandomSteer::generate(&RandomSteerConfig {
                cutoff_hz,
                rms,
                clip: 3.0 * rms,
                duration,
                seed,
            })
            .map_err(AppError::simulation(&name))?;
            let speed = random_speed_profile(speeds.0, speeds.1, 0.02, duration, seed)
                .map_err(AppError::simulation(&name))?;
            let v0 = match &speed {
                SpeedProfile::Table(pts) => pts.first().map_or(speeds.0, |q| q.1),
                _ => speeds.0,
            };
            let m = Manoeuvre {
                name: name.clone(),
                steering: Steering::OpenLoop(SteerProfile::Random(steer)),
                speed,
                mu: 1.0,
                initial_speed: v0,
                duration,
            };
            (name, m, seed, false)
        }
        Drive::Iso3888 { speed, seed } => {
            let name = format!("iso3888_2_{speed:.0}mps");
            let m = Manoeuvre::iso_double_lane_change_planned(p, speed, 1.0, 0.05)
                .map_err(AppError::simulation(&name))?;
            (name, m, seed, true)
        }
    };
    let mut sim = Simulation::new(p.clone(), manoeuvre, 1e-3)
        .map_err(AppError::simulation(&name))?
        .with_sensors(sensors(seed))
        .with_log_rate(Some(100.0));
    if preview {
        sim.driver_mut().preview = PreviewDriver::optimal_preview(OptimalPreview::default());
    }
    sim.run().map_err(AppError::simulation(&name))?;
    let tr = sim.trace();
    let col = |c: &str| {
        tr.column(c)
            .ok_or_else(|| AppError::Other(format!("{name}: the trace has no column `{c}`")))
    };
    let ratio = p.steering_ratio;
    let beta_true = col("beta_rad")?;
    let vx = col("vx_wheel_mps")?;
    let beta_nav = navigation_sideslip(&beta_true, &vx, &sensors(seed));
    let beta_gnss = col("beta_meas_rad")?;
    Ok(BenchLog {
        t: col("t_s")?,
        vx,
        delta: col("delta_sw_meas_rad")?
            .into_iter()
            .map(|d| d / ratio)
            .collect(),
        r: col("r_meas_radps")?,
        ay: col("ay_meas_mps2")?,
        p: col("p_meas_radps")?,
        beta_true,
        beta_nav,
        beta_gnss,
        ay_true: col("ay_mps2")?,
        roll_true: col("roll_rad")?,
        name,
    })
}

/// Reads one CommonRoad reference log (columns `t_s`, `delta_rad`,
/// `vx_mps`, `r_radps`, `beta_rad`, `ay_mps2`, optionally `roll_rad` and
/// `roll_rate_radps`, …) and adds the errors of
/// the sensors `cfg` ([`add_sensor_errors`]).
pub fn commonroad(
    path: &Path,
    steering_ratio: f64,
    cfg: &SensorConfig,
) -> Result<BenchLog, AppError> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| AppError::Other(format!("{shown}: cannot read: {e}")))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| AppError::Other(format!("{shown}: empty file")))?
        .split(',')
        .map(str::trim)
        .collect();
    let wanted = [
        "t_s",
        "delta_rad",
        "vx_mps",
        "r_radps",
        "beta_rad",
        "ay_mps2",
        "roll_rad",
        "roll_rate_radps",
    ];
    // Every column is required but the roll angle and rate (0 without
    // them, marked by the index `usize::MAX`).
    let idx = wanted
        .iter()
        .map(|w| {
            let found = header.iter().position(|h| h == w);
            match (found, *w) {
                (None, "roll_rad" | "roll_rate_radps") => Ok(usize::MAX),
                (None, _) => Err(AppError::Other(format!(
                    "{shown}: the header has no column `{w}`"
                ))),
                (Some(i), _) => Ok(i),
            }
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); wanted.len()];
    for (row, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split(',').collect();
        for (k, &i) in idx.iter().enumerate() {
            if i == usize::MAX {
                cols[k].push(0.0);
                continue;
            }
            let cell = cells.get(i).map_or("", |c| c.trim());
            let v: f64 = cell
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| {
                    AppError::Other(format!(
                        "{shown}: row {} column `{}`: `{cell}` is not a finite number",
                        row + 2,
                        wanted[k]
                    ))
                })?;
            cols[k].push(v);
        }
    }
    let name = path
        .file_stem()
        .map_or_else(|| shown.clone(), |s| s.to_string_lossy().into_owned());
    let mut log = BenchLog {
        name,
        t: cols[0].clone(),
        vx: cols[2].clone(),
        delta: cols[1].clone(),
        r: cols[3].clone(),
        ay: cols[5].clone(),
        beta_true: cols[4].clone(),
        beta_nav: Vec::new(),
        beta_gnss: Vec::new(),
        ay_true: cols[5].clone(),
        roll_true: cols[6].clone(),
        p: cols[7].clone(),
    };
    log.beta_gnss = gnss_sideslip(&log.t, &log.vx, &log.beta_true, cfg);
    add_sensor_errors(&mut log, cfg, steering_ratio);
    log.beta_nav = navigation_sideslip(&log.beta_true, &log.vx, cfg);
    Ok(log)
}

/// The sideslip of a GNSS receiver's body-frame velocity as the
/// simulator's GPS/INS measures it (docs/theory/simulator.md#sensors): at
/// `cfg.gps.rate_hz` from the first row, the true velocity
/// `(v_x, v_x tan β)` (`vx` the true speed) plus white noise `σ_v` on each
/// component (the GPS stream of `cfg.seed`), available `cfg.gps.latency`
/// later and held; `β = v_y/v_x` of the held sample (0 before the first
/// one or below 0.5 m/s, as the simulator's).
pub fn gnss_sideslip(t: &[f64], vx: &[f64], beta: &[f64], cfg: &SensorConfig) -> Vec<f64> {
    let mut gps = Stream::new(cfg.seed, lpvev_vehicle::rng::source::GPS);
    let g = &cfg.gps;
    let eps = 1e-9;
    let mut next = t.first().copied().unwrap_or(0.0);
    let mut queue: std::collections::VecDeque<(f64, (f64, f64))> = Default::default();
    let mut held = (0.0, 0.0);
    let mut out = Vec::with_capacity(t.len());
    for k in 0..t.len() {
        if t[k] + eps >= next {
            let v = (
                vx[k] + g.sigma_v * gps.normal(),
                vx[k] * beta[k].tan() + g.sigma_v * gps.normal(),
            );
            queue.push_back((t[k] + g.latency, v));
            next += 1.0 / g.rate_hz;
        }
        while let Some(&(ready, v)) = queue.front() {
            if ready <= t[k] + eps {
                held = v;
                queue.pop_front();
            } else {
                break;
            }
        }
        out.push(if held.0 > 0.5 { held.1 / held.0 } else { 0.0 });
    }
    out
}

/// The sideslip a navigation system (GPS/INS) logs for the
/// identification, as the book's Step 1 collects it: the true sideslip plus
/// the white noise `σ_v / v_x` of its velocity (`cfg.gps.sigma_v`, the
/// speed floored at 1 m/s), on its own stream of `cfg.seed`, at the log's
/// rate and time-aligned (post-processed, no latency, no hold).
pub fn navigation_sideslip(beta_true: &[f64], vx: &[f64], cfg: &SensorConfig) -> Vec<f64> {
    let mut nav = Stream::new(cfg.seed, lpvev_vehicle::rng::source::NAVIGATION);
    beta_true
        .iter()
        .zip(vx)
        .map(|(b, v)| b + cfg.gps.sigma_v / v.max(1.0) * nav.normal())
        .collect()
}

/// Adds the errors of the sensors `cfg` to a noise-free log, with the
/// simulator's models (docs/theory/simulator.md#sensors) and its seeded
/// streams: gyro white noise plus a random-walk bias from `bias0` (the
/// yaw-rate gyro, and the roll-rate gyro on its own stream),
/// accelerometer on the rolling body (`a_y cos φ + g sin φ`, as the
/// simulator's, docs/theory/simulator.md#sensors) with white noise plus bias, the road-wheel angle through the
/// hand-wheel encoder (`steering_ratio`, quantum `encoder_quantum`), and
/// the speed through four wheel-speed sensors (noise `wheel_sigma` over the
/// radius 0.344 m of the CommonRoad vehicle, averaged).
pub fn add_sensor_errors(log: &mut BenchLog, cfg: &SensorConfig, steering_ratio: f64) {
    use lpvev_vehicle::rng::source;
    let mut gyro = Stream::new(cfg.seed, source::GYRO);
    let mut roll_gyro = Stream::new(cfg.seed, source::ROLL_GYRO);
    let mut roll_bias = cfg.gyro.bias0;
    let mut accel = Stream::new(cfg.seed, source::ACCEL);
    let mut wheel = Stream::new(cfg.seed, source::WHEEL);
    let mut bias = cfg.gyro.bias0;
    let re = 0.344;
    for k in 0..log.t.len() {
        let dt = if k == 0 { 0.0 } else { log.t[k] - log.t[k - 1] };
        bias += cfg.gyro.bias_walk * dt.sqrt() * gyro.normal();
        log.r[k] += bias + cfg.gyro.sigma * gyro.normal();
        roll_bias += cfg.gyro.bias_walk * dt.sqrt() * roll_gyro.normal();
        log.p[k] += roll_bias + cfg.gyro.sigma * roll_gyro.normal();
        let phi = log.roll_true[k];
        log.ay[k] = log.ay[k] * phi.cos()
            + lpvev_vehicle::params::G * phi.sin()
            + cfg.accel_bias
            + cfg.accel_sigma * accel.normal();
        let q = cfg.encoder_quantum;
        let sw = log.delta[k] * steering_ratio;
        let sw = if q > 0.0 { (sw / q).round() * q } else { sw };
        log.delta[k] = sw / steering_ratio;
        let noise: f64 = (0..4).map(|_| wheel.normal()).sum::<f64>() / 4.0;
        log.vx[k] += re * cfg.wheel_sigma * noise;
    }
}
