//! Simulation scenarios of Section 4.4 on the nonlinear two-track EGV (steering
//! mode A, the position-controlled AFS actuator): band-limited random
//! steering with a random speed profile inside the design range, the
//! detector fed with the driver's command `δ_d`, the measured yaw rate and
//! the chapter-2 perturbed speed `v̂x` (docs/theory/ch4.md#defaults), and the steering
//! faults of the simulator from `t_f`.  Half of the varied runs, and the
//! validation run, switch to repeated left/right steering (a slalom,
//! [`Slalom`]) part-way, as in the book's validation test, where the
//! driver keeps steering after the fault onset (Fig. 4.10).
//!
//! Every detector variant runs online, sample by sample, inside the
//! simulation ([`DetectorBank`]); the record keeps each variant's statistic
//! so that its fixed threshold can be applied afterwards (the decision
//! (4.20) `stat > threshold` for `t ≥ t_w` is the same online or offline).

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
use super::evaluation::{BandFilter, LossCusum, LossEstimator, SpeedFusion, WindowedMeanSquare};
use crate::error::AppError;

/// Plant integration step `[s]`.
pub const PLANT_STEP: f64 = 1e-3;
/// Detector period `[s]` (100 Hz, the book's data rate).
pub const DETECTOR_STEP: f64 = 0.01;

/// One run: manoeuvre, sensor seed and optional fault.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSpec {
    /// Name (CSV file stem).
    pub name: String,
    /// Seed of the steering, speed profile and sensor noise.
    pub seed: u64,
    /// Duration `[s]`.
    pub duration: f64,
    /// RMS of the random road-wheel angle `[rad]`.
    pub steer_rms: f64,
    /// Soft-clip level of the random road-wheel angle `[rad]`.
    pub clip: f64,
    /// Cut-off of the random steering `[Hz]`.
    pub cutoff_hz: f64,
    /// Speed range of the random speed profile [m/s].
    pub speed: (f64, f64),
    /// Fault and its start time.
    pub fault: Option<ScheduledFault>,
    /// Repeated left/right steering from some time on (replaces the random steering).
    pub slalom: Option<Slalom>,
}

/// A sinusoidal left/right steering `A sin(2π f (t − t_s))` from `t_s`,
/// blended in over [`SLALOM_BLEND`] seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slalom {
    /// Start `t_s` `[s]`.
    pub start: f64,
    /// Frequency `f` `[Hz]`.
    pub freq_hz: f64,
    /// Amplitude `A` `[rad]`.
    pub amplitude: f64,
}

/// Blend time from the random steering into a slalom `[s]`.
pub const SLALOM_BLEND: f64 = 2.0;

impl RunSpec {
    /// A member of the family of varied fault-free manoeuvres, drawn from
    /// `seed`: speed window inside [3, 9.5] m/s (the validation run's
    /// range; below 3 m/s the residual of the linear model grows: a
    /// calibration run reaching 1.97 m/s gave `max J` = 5.0e-4 against
    /// ≤ 1.5e-4 for the 49 others), cut-off 0.3–0.5 Hz, RMS
    /// steering 0.02–0.06 rad capped by [`linear_range`] at the window's
    /// top speed (the detector's model is the linear-tyre bicycle); with
    /// probability ½ a slalom from `t_s ∈ [10, 40]` s at 0.2–0.5 Hz with
    /// the same RMS (`A = √2 · RMS`).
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
        let steer_rms = (0.02 + 0.04 * u()).min(rms_cap);
        let cutoff_hz = 0.3 + 0.2 * u();
        let slalom = if u() < 0.5 {
            Some(Slalom {
                start: 10.0 + 30.0 * u(),
                freq_hz: 0.2 + 0.3 * u(),
                amplitude: (std::f64::consts::SQRT_2 * steer_rms).min(clip),
            })
        } else {
            None
        };
        RunSpec {
            name: name.into(),
            seed,
            duration,
            steer_rms,
            clip,
            cutoff_hz,
            speed: (lo, hi),
            fault: None,
            slalom,
        }
    }
}

/// Wheelbase of the `egv_ch4` preset [m].
fn wheelbase() -> f64 {
    let p = presets::egv_ch4();
    p.lf + p.lr
}

/// `(RMS cap, clip)` of the road-wheel angle `[rad]` keeping the kinematic
/// lateral acceleration `v² δ / l` at the top speed `v_top` of a run below
/// 1.5 m/s² RMS and 4 m/s² peak (the linear range of the tyres on a dry
/// road, where the bicycle model of the design holds); the clip is at most
/// the simulator's default 0.28 rad.
pub fn linear_range(v_top: f64) -> (f64, f64) {
    let l = wheelbase();
    let v2 = v_top * v_top;
    (1.5 * l / v2, (4.0 * l / v2).min(0.28))
}

/// Settings of the band-limited evaluations (chosen detector).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvaluationSettings {
    /// Low-pass cut-off of the residual filter `[Hz]`.
    pub lowpass_hz: f64,
    /// High-pass cut-off of the residual filter `[Hz]` (gyro bias).
    pub highpass_hz: f64,
    /// Window `T` of the sliding mean square `[s]`.
    pub window_s: f64,
    /// Window `T_θ` of the effectiveness-loss statistic `[s]`.
    pub loss_window_s: f64,
    /// Activity gate `s_min` of the loss statistic [rad/s].
    pub loss_gate: f64,
    /// Time constant of the speed fusion with the accelerometer `[s]` (0: the
    /// detector uses `v̂x` directly).
    pub speed_fusion_s: f64,
    /// Lost fraction `θ₁` the loss CUSUM is tuned to [–].
    pub cusum_theta1: f64,
}

/// The settings used by the chapter (see the module documentation of `ch4`).
pub const EVALUATION: EvaluationSettings = EvaluationSettings {
    lowpass_hz: 1.0,
    highpass_hz: 0.05,
    window_s: 1.0,
    loss_window_s: 3.0,
    loss_gate: 0.03,
    speed_fusion_s: 2.0,
    cusum_theta1: 0.07,
};

/// The signals of one run at the detector rate and the statistics of every
/// detector variant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunRecord {
    /// Time `[s]`.
    pub t: Vec<f64>,
    /// Driver's (desired) road-wheel angle `δ_d` `[rad]`.
    pub delta_d: Vec<f64>,
    /// Actual road-wheel angle `δ` `[rad]`.
    pub delta: Vec<f64>,
    /// The nominal servo model's response to `δ_d` (the detector's input) `[rad]`.
    pub delta_model: Vec<f64>,
    /// True speed [m/s].
    pub vx: Vec<f64>,
    /// Measured speed `v̂x` (the perturbation of docs/theory/ch4.md#defaults) [m/s].
    pub vx_hat: Vec<f64>,
    /// Speed the detector schedules on (`v̂x` fused with `a_x`) [m/s].
    pub vx_detector: Vec<f64>,
    /// Measured yaw rate [rad/s].
    pub r: Vec<f64>,
    /// True yaw rate [rad/s].
    pub r_true: Vec<f64>,
    /// Estimated yaw rate [rad/s].
    pub r_hat: Vec<f64>,
    /// Residual `Rₑ` [rad/s].
    pub residual: Vec<f64>,
    /// Band-limited residual [rad/s].
    pub residual_band: Vec<f64>,
    /// `J(t)` (4.18) from `t = 0`, servo-model input [(rad/s)²].
    pub j_book: Vec<f64>,
    /// `J(t)` (4.18) from `t = 0` of the book-literal detector (raw `δ_d`) [(rad/s)²].
    pub j_book_raw: Vec<f64>,
    /// Sliding-window `J_T(t)` of the band-limited residual [(rad/s)²].
    pub j_window: Vec<f64>,
    /// Effectiveness-loss statistic `θ̂(t)` [–].
    pub theta: Vec<f64>,
    /// Band-limited loss signature `s` (the residual a complete loss would add) [rad/s].
    pub signature_band: Vec<f64>,
    /// Loss CUSUM `g(t)` [(rad/s)²].
    pub cusum: Vec<f64>,
}

impl RunRecord {
    /// Largest `x(t)` for `t ≥ t_w`.
    pub fn max_after(&self, x: &[f64], warmup: f64) -> f64 {
        self.t
            .iter()
            .zip(x)
            .filter(|(t, _)| **t >= warmup - 1e-9)
            .map(|(_, j)| *j)
            .fold(0.0, f64::max)
    }

    /// First time `t ≥ max(from, t_w)` with `x(t) > threshold` (the decision (4.20)).
    pub fn first_above(&self, x: &[f64], threshold: f64, from: f64, warmup: f64) -> Option<f64> {
        let from = from.max(warmup);
        self.t
            .iter()
            .zip(x)
            .find(|(t, x)| **t >= from - 1e-9 && **x > threshold)
            .map(|(t, _)| *t)
    }
}

/// Every detector variant, stepped together on the same measurements.
pub struct DetectorBank {
    main: OnlineDetector,
    raw: OnlineDetector,
    signature: OnlineDetector,
    filter_r: BandFilter,
    filter_s: BandFilter,
    window: WindowedMeanSquare,
    loss: LossEstimator,
    cusum: LossCusum,
    speed: Option<SpeedFusion>,
    h: f64,
}

/// One step of [`DetectorBank`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BankSample {
    /// Residual `Rₑ` [rad/s].
    pub residual: f64,
    /// Band-limited residual [rad/s].
    pub residual_band: f64,
    /// Estimated yaw rate [rad/s].
    pub r_hat: f64,
    /// `J(t)` (4.18), servo-model input.
    pub j_book: f64,
    /// `J(t)` (4.18), raw `δ_d`.
    pub j_book_raw: f64,
    /// `J_T(t)`.
    pub j_window: f64,
    /// `θ̂(t)`.
    pub theta: f64,
    /// Band-limited loss signature `s` [rad/s].
    pub signature_band: f64,
    /// Loss CUSUM `g(t)`.
    pub cusum: f64,
    /// Speed the detector scheduled on [m/s].
    pub vx_used: f64,
}

impl DetectorBank {
    /// The variants of `design` at step `h` `[s]`.
    pub fn new(design: &DetectorDesign, h: f64, e: &EvaluationSettings) -> Result<Self, AppError> {
        let n = |s: f64| ((s / h).round() as usize).max(1);
        Ok(DetectorBank {
            main: OnlineDetector::new(design, h, f64::INFINITY, 0.0)?,
            raw: OnlineDetector::new(design, h, f64::INFINITY, 0.0)?,
            signature: OnlineDetector::new(design, h, f64::INFINITY, 0.0)?,
            filter_r: BandFilter::new(e.lowpass_hz, e.highpass_hz, h)?,
            filter_s: BandFilter::new(e.lowpass_hz, e.highpass_hz, h)?,
            window: WindowedMeanSquare::new(n(e.window_s))?,
            loss: LossEstimator::new(n(e.loss_window_s), e.loss_gate)?,
            cusum: LossCusum::new(e.cusum_theta1)?,
            speed: if e.speed_fusion_s > 0.0 {
                Some(SpeedFusion::new(e.speed_fusion_s)?)
            } else {
                None
            },
            h,
        })
    }

    /// One step: time, servo-model angle, raw `δ_d`, measured yaw rate,
    /// speed and longitudinal acceleration.
    pub fn step(
        &mut self,
        t: f64,
        delta_model: f64,
        delta_d: f64,
        y: f64,
        vx_meas: f64,
        ax: f64,
    ) -> Result<BankSample, AppError> {
        let vx_hat = match &mut self.speed {
            Some(f) => f.step(vx_meas, ax, self.h),
            None => vx_meas,
        };
        let m = self.main.step(t, delta_model, y, vx_hat)?;
        let raw = self.raw.step(t, delta_d, y, vx_hat)?;
        // The residual a complete loss (δ_f = −δ) would add: the error
        // system driven by −δ, i.e. the detector with y = 0.
        let sig = self.signature.step(t, delta_model, 0.0, vx_hat)?;
        let rb = self.filter_r.step(m.residual);
        let sb = self.filter_s.step(sig.residual);
        Ok(BankSample {
            residual: m.residual,
            residual_band: rb,
            r_hat: m.r_hat,
            j_book: m.j,
            j_book_raw: raw.j,
            j_window: self.window.step(rb),
            theta: self.loss.step(rb, sb),
            signature_band: sb,
            cusum: self.cusum.step(rb, sb),
            vx_used: vx_hat,
        })
    }
}

/// Length of the smooth fade-in of the random steering `[s]`: the car
/// starts straight, so a random sequence that starts at a large angle
/// would make the rate-limited actuator lag `δ_d` for its first second
/// (a start-up artefact of the scenario, not a property of the detector).
pub const FADE_IN: f64 = 3.0;

/// The nominal actuator response to `δ_d` (the `egv_ch4` servo data: a
/// first-order lag `τ` with the rate limit), advanced by `h` with the
/// exact step of the lag and the rate limit applied to the increment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActuatorModel {
    /// Time constant `τ` `[s]`.
    pub tau: f64,
    /// Rate limit [rad/s].
    pub rate_max: f64,
    /// Current modelled angle `[rad]`.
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

/// The manoeuvre of `spec` (random steering with a fade-in, optional slalom).
pub fn manoeuvre(spec: &RunSpec) -> Result<Manoeuvre, AppError> {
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
    if let Some(sl) = spec.slalom {
        let rate = lpvev_vehicle::manoeuvre::random_steer::RATE_HZ;
        for (k, v) in steer.samples.iter_mut().enumerate() {
            let t = k as f64 / rate;
            if t < sl.start {
                continue;
            }
            let u = ((t - sl.start) / SLALOM_BLEND).min(1.0);
            let w = u * u * (3.0 - 2.0 * u);
            let sine =
                sl.amplitude * (2.0 * std::f64::consts::PI * sl.freq_hz * (t - sl.start)).sin();
            *v = (1.0 - w) * *v + w * sine;
        }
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

/// Runs `spec` on the `egv_ch4` preset (default sensors seeded by the run)
/// with every detector variant of `design` ([`DetectorBank`]).
pub fn simulate(design: &DetectorDesign, spec: &RunSpec) -> Result<RunRecord, AppError> {
    let sensors = SensorConfig {
        seed: spec.seed,
        ..SensorConfig::default()
    };
    simulate_with(design, spec, &sensors, &EVALUATION)
}

/// [`simulate`] with a given sensor configuration and evaluation settings.
pub fn simulate_with(
    design: &DetectorDesign,
    spec: &RunSpec,
    sensors: &SensorConfig,
    evaluation: &EvaluationSettings,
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
        .with_sensors(sensors.clone())
        .with_log_rate(Some(1.0));
    if let Some(f) = spec.fault {
        sim = sim.with_faults(vec![f]);
    }
    let mut bank = DetectorBank::new(design, DETECTOR_STEP, evaluation)?;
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
        let s = bank.step(y.t, delta_m, y.driver.delta_cmd, y.r, y.vx_factor, y.ax)?;
        rec.t.push(y.t);
        rec.delta_d.push(y.driver.delta_cmd);
        rec.delta.push(y.truth.delta);
        rec.delta_model.push(delta_m);
        rec.vx.push(y.truth.vx);
        rec.vx_hat.push(y.vx_factor);
        rec.vx_detector.push(s.vx_used);
        rec.r.push(y.r);
        rec.r_true.push(y.truth.r);
        rec.r_hat.push(s.r_hat);
        rec.residual.push(s.residual);
        rec.residual_band.push(s.residual_band);
        rec.j_book.push(s.j_book);
        rec.j_book_raw.push(s.j_book_raw);
        rec.j_window.push(s.j_window);
        rec.theta.push(s.theta);
        rec.signature_band.push(s.signature_band);
        rec.cusum.push(s.cusum);
    }
    Ok(rec)
}

/// The two faults of Section 4.4 from `t_f`: stuck actuator, and 95 % of the
/// commanded angle (docs/theory/ch4.md#book-results: a 5 % loss, not a 95 % loss).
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
