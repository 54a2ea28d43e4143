//! Simulation scenarios of §4.4 on the nonlinear two-track EGV (steering
//! mode A, the position-controlled AFS actuator): band-limited random
//! steering with a random speed profile inside the design range, the
//! detector fed with the driver's command `δ_d`, the measured yaw rate and
//! the chapter-2 perturbed speed `v̂x` (spec Part D), and the steering
//! faults of the simulator from `t_f`.

use lpvev_lpv::synthesis::fault_detector::DetectorDesign;
use lpvev_vehicle::closed_loop::Simulation;
use lpvev_vehicle::manoeuvre::{
    random_speed_profile, Manoeuvre, RandomSteer, RandomSteerConfig, SpeedProfile, SteerProfile,
    Steering,
};
use lpvev_vehicle::plant::{ScheduledFault, SteeringFault};
use lpvev_vehicle::presets;
use lpvev_vehicle::sensors::SensorConfig;

use super::detector::OnlineDetector;
use crate::error::AppError;

/// Plant integration step [s].
pub const PLANT_STEP: f64 = 1e-3;
/// Detector period [s] (100 Hz, the book's data rate).
pub const DETECTOR_STEP: f64 = 0.01;

/// One run: manoeuvre, sensor seed and optional fault.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    /// Name (CSV file stem).
    pub name: String,
    /// Seed of the steering, speed profile and sensor noise.
    pub seed: u64,
    /// Duration [s].
    pub duration: f64,
    /// RMS of the random road-wheel angle [rad].
    pub steer_rms: f64,
    /// Soft-clip level of the random road-wheel angle [rad].
    pub clip: f64,
    /// Cut-off of the random steering [Hz].
    pub cutoff_hz: f64,
    /// Speed range of the random speed profile [m/s].
    pub speed: (f64, f64),
    /// Fault and its start time.
    pub fault: Option<ScheduledFault>,
}

impl RunSpec {
    /// A member of the family of varied fault-free manoeuvres, drawn from
    /// `seed`: speed window inside [3, 9.5] m/s (the validation run's
    /// range; below 3 m/s the residual of the linear model grows: a
    /// calibration run reaching 1.97 m/s gave `max J` = 5.0e-4 against
    /// ≤ 1.5e-4 for the 49 others), cut-off 0.3–0.5 Hz, RMS
    /// steering 0.02–0.06 rad capped by [`linear_range`] at the window's
    /// top speed (the detector's model is the linear-tyre bicycle).
    pub fn varied(name: impl Into<String>, seed: u64, duration: f64) -> RunSpec {
        let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03;
        let mut u = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let lo = 3.0 + 2.5 * u();
        let hi = (lo + 2.0 + 3.0 * u()).min(9.5);
        let (rms_cap, clip) = linear_range(hi);
        RunSpec {
            name: name.into(),
            seed,
            duration,
            steer_rms: (0.02 + 0.04 * u()).min(rms_cap),
            clip,
            cutoff_hz: 0.3 + 0.2 * u(),
            speed: (lo, hi),
            fault: None,
        }
    }
}

/// Wheelbase of the `egv_ch4` preset [m].
fn wheelbase() -> f64 {
    let p = presets::egv_ch4();
    p.lf + p.lr
}

/// `(RMS cap, clip)` of the road-wheel angle [rad] keeping the kinematic
/// lateral acceleration `v² δ / l` at the top speed `v_top` of a run below
/// 1.5 m/s² RMS and 4 m/s² peak (the linear range of the tyres on a dry
/// road, where the bicycle model of the design holds); the clip is at most
/// the simulator's default 0.28 rad.
pub fn linear_range(v_top: f64) -> (f64, f64) {
    let l = wheelbase();
    let v2 = v_top * v_top;
    (1.5 * l / v2, (4.0 * l / v2).min(0.28))
}

/// The signals of one run at the detector rate.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunRecord {
    /// Time [s].
    pub t: Vec<f64>,
    /// Driver's (desired) road-wheel angle `δ_d` [rad].
    pub delta_d: Vec<f64>,
    /// Actual road-wheel angle `δ` [rad].
    pub delta: Vec<f64>,
    /// True speed [m/s].
    pub vx: Vec<f64>,
    /// Speed used by the detector `v̂x` [m/s].
    pub vx_hat: Vec<f64>,
    /// Measured yaw rate [rad/s].
    pub r: Vec<f64>,
    /// Estimated yaw rate [rad/s].
    pub r_hat: Vec<f64>,
    /// Residual `Rₑ` [rad/s].
    pub residual: Vec<f64>,
    /// `J(t)` [(rad/s)²].
    pub j: Vec<f64>,
    /// Alarm flags.
    pub alarm: Vec<bool>,
    /// `J(t)` of the book-literal detector fed with the raw `δ_d`.
    pub j_raw: Vec<f64>,
    /// Alarm flags of the book-literal detector.
    pub alarm_raw: Vec<bool>,
}

impl RunRecord {
    /// Largest `J(t)` for `t ≥ t_w`.
    pub fn max_j_after(&self, warmup: f64) -> f64 {
        self.t
            .iter()
            .zip(&self.j)
            .filter(|(t, _)| **t >= warmup - 1e-9)
            .map(|(_, j)| *j)
            .fold(0.0, f64::max)
    }

    /// First alarm time at or after `from` [s].
    pub fn first_alarm_after(&self, from: f64) -> Option<f64> {
        first(&self.t, &self.alarm, from)
    }

    /// [`RunRecord::max_j_after`] of the book-literal detector.
    pub fn max_j_raw_after(&self, warmup: f64) -> f64 {
        self.t
            .iter()
            .zip(&self.j_raw)
            .filter(|(t, _)| **t >= warmup - 1e-9)
            .map(|(_, j)| *j)
            .fold(0.0, f64::max)
    }

    /// [`RunRecord::first_alarm_after`] of the book-literal detector.
    pub fn first_alarm_raw_after(&self, from: f64) -> Option<f64> {
        first(&self.t, &self.alarm_raw, from)
    }
}

fn first(t: &[f64], alarm: &[bool], from: f64) -> Option<f64> {
    t.iter()
        .zip(alarm)
        .find(|(t, a)| **a && **t >= from - 1e-9)
        .map(|(t, _)| *t)
}

/// Length of the smooth fade-in of the random steering [s]: the car
/// starts straight, so a random sequence that starts at a large angle
/// would make the rate-limited actuator lag `δ_d` for its first second
/// (a start-up artefact of the scenario, not a property of the detector).
pub const FADE_IN: f64 = 3.0;

/// The nominal actuator response to `δ_d` (the `egv_ch4` servo data: a
/// first-order lag `τ` with the rate limit), advanced by `h` with the
/// exact step of the lag and the rate limit applied to the increment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorModel {
    /// Time constant `τ` [s].
    pub tau: f64,
    /// Rate limit [rad/s].
    pub rate_max: f64,
    /// Current modelled angle [rad].
    pub delta: f64,
}

impl ActuatorModel {
    /// One step of length `h` with the command `delta_d`.
    pub fn step(&mut self, delta_d: f64, h: f64) -> f64 {
        let target = delta_d + (self.delta - delta_d) * (-h / self.tau).exp();
        let lim = self.rate_max * h;
        self.delta += (target - self.delta).clamp(-lim, lim);
        self.delta
    }
}

fn manoeuvre(spec: &RunSpec) -> Result<Manoeuvre, AppError> {
    let sim_err = AppError::simulation(format!("manoeuvre of {}", spec.name));
    let steer = RandomSteer::generate(&RandomSteerConfig {
        cutoff_hz: spec.cutoff_hz,
        rms: spec.steer_rms,
        clip: spec.clip,
        duration: spec.duration,
        seed: spec.seed,
    })
    .map_err(sim_err)?;
    let speed =
        random_speed_profile(spec.speed.0, spec.speed.1, 0.02, spec.duration, spec.seed).map_err(
            AppError::simulation(format!("speed profile of {}", spec.name)),
        )?;
    let mut steer = steer;
    let n_fade = (FADE_IN * lpvev_vehicle::manoeuvre::random_steer::RATE_HZ) as usize;
    for (k, v) in steer.samples.iter_mut().take(n_fade).enumerate() {
        let u = k as f64 / n_fade as f64;
        *v *= u * u * (3.0 - 2.0 * u);
    }
    let v0 = match &speed {
        SpeedProfile::Table(p) => p.first().map_or(spec.speed.0, |p| p.1),
        _ => spec.speed.0,
    };
    Ok(Manoeuvre {
        name: spec.name.clone(),
        steering: Steering::OpenLoop(SteerProfile::Random(steer)),
        speed,
        mu: 1.0,
        initial_speed: v0,
        duration: spec.duration,
    })
}

/// Runs `spec` on the `egv_ch4` preset with two copies of the detector of
/// `design`: the chosen one, fed with `δ_d` through the nominal actuator
/// model ([`ActuatorModel`]), with threshold `thresholds.0`, and the
/// book-literal one fed with the raw `δ_d`, threshold `thresholds.1`
/// (`+∞` for calibration runs); warm-up `warmup` [s].
pub fn simulate(
    design: &DetectorDesign,
    spec: &RunSpec,
    thresholds: (f64, f64),
    warmup: f64,
) -> Result<RunRecord, AppError> {
    let m = manoeuvre(spec)?;
    let params = presets::egv_ch4();
    let mut actuator = ActuatorModel {
        tau: params.steering.tau_actuator,
        rate_max: params.steering.rate_max,
        delta: 0.0,
    };
    let mut sim = Simulation::new(params, m, PLANT_STEP)
        .map_err(AppError::simulation(spec.name.clone()))?
        .with_sensors(SensorConfig {
            seed: spec.seed,
            ..SensorConfig::default()
        })
        .with_log_rate(Some(1.0));
    if let Some(f) = spec.fault {
        sim = sim.with_faults(vec![f]);
    }
    let mut det = OnlineDetector::new(design, DETECTOR_STEP, thresholds.0, warmup)?;
    let mut raw = OnlineDetector::new(design, DETECTOR_STEP, thresholds.1, warmup)?;
    let every = (DETECTOR_STEP / PLANT_STEP).round() as usize;
    let n = (spec.duration / PLANT_STEP).round() as usize;
    let mut rec = RunRecord::default();
    for k in 0..n {
        sim.step()
            .map_err(AppError::simulation(spec.name.clone()))?;
        let y = sim.measurement();
        let delta_m = actuator.delta;
        actuator.step(y.driver.delta_cmd, PLANT_STEP);
        if k % every != 0 {
            continue;
        }
        let s = det.step(y.t, delta_m, y.r, y.vx_factor)?;
        let s_raw = raw.step(y.t, y.driver.delta_cmd, y.r, y.vx_factor)?;
        rec.j_raw.push(s_raw.j);
        rec.alarm_raw.push(s_raw.alarm);
        rec.t.push(y.t);
        rec.delta_d.push(y.driver.delta_cmd);
        rec.delta.push(y.truth.delta);
        rec.vx.push(y.truth.vx);
        rec.vx_hat.push(y.vx_factor);
        rec.r.push(y.r);
        rec.r_hat.push(s.r_hat);
        rec.residual.push(s.residual);
        rec.j.push(s.j);
        rec.alarm.push(s.alarm);
    }
    Ok(rec)
}

/// The two faults of §4.4 from `t_f`: stuck actuator, and 95 % of the
/// commanded angle (spec §4.13: a 5 % loss, not a 95 % loss).
pub fn faults(t_f: f64) -> [(&'static str, ScheduledFault); 2] {
    [
        (
            "stuck",
            ScheduledFault {
                at: t_f,
                fault: SteeringFault::Stuck,
            },
        ),
        (
            "gain95",
            ScheduledFault {
                at: t_f,
                fault: SteeringFault::GainLoss(0.95),
            },
        ),
    ]
}
