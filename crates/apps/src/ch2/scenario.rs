//! The two simulated tests of Section 2.4 on the nonlinear EGV (the book's
//! measured drives are not published; docs/theory/ch2.md#benchmark describes the synthetic
//! replacement).
//!
//! * **Test 1** (Figs. 2.4–2.7): from standstill, 200 s, frequent
//!   left/right steering with road-wheel peaks of about 16° (0.28 rad;
//!   the book's Fig. 2.4 is the *front-wheel* angle) at low speed, speed up
//!   to about 9 m/s.  A driver keeps the lateral acceleration moderate, so
//!   the steering amplitude is limited to `L a_y,max/v_ref²` at speed (the
//!   book: "the tires are working in the linear areas").
//! * **Test 2** (Figs. 2.8–2.10): the record starts while the car is
//!   already driving and turning (non-zero measured initial state), steering
//!   within about ±0.2 rad; both observers start from `x̂ = 0`.  It is
//!   simulated from a 10 s lead-in that is not part of the record.
//!
//! The speed estimate is either the wheel-speed `v̂x` of the book's car
//! (slip-correlated and persistent, docs/theory/simulator.md#wheel-speed-vx)
//! or the simulator's chapter-2 sensor `v̂x = vx (1 + u)`,
//! `u ~ U[−0.05, 0.05]` redrawn every 0.1 s ([`VxSource`]); the record keeps
//! both.  The reference sideslip is the GPS ratio `v_y/v_x` (0 below
//! 0.5 m/s), as in the book.

use std::cell::RefCell;
use std::rc::Rc;

use lpvev_vehicle::closed_loop::{ControlOutput, Controller, Simulation};
use lpvev_vehicle::manoeuvre::{Manoeuvre, RandomSteer, SpeedProfile, SteerProfile, Steering};
use lpvev_vehicle::sensors::{Measurement, SensorConfig};
use lpvev_vehicle::VehicleParams;

use crate::error::AppError;

/// Which of the two tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Test {
    /// From standstill, large steering.
    One,
    /// Non-zero initial state, observers from zero.
    Two,
}

impl Test {
    /// `test1` / `test2`.
    pub fn key(self) -> &'static str {
        match self {
            Test::One => "test1",
            Test::Two => "test2",
        }
    }
}

/// Which speed measurement schedules the observers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VxSource {
    /// `R_e (1 + ε_R) mean(ω_m)` of the four wheels (the book's car).
    WheelSpeeds,
    /// `v_x (1 + u)`, `u ~ U[−0.05, 0.05]` held 0.1 s.
    RandomFactor,
}

impl VxSource {
    /// `wheel_speeds` / `random_factor`.
    pub fn key(self) -> &'static str {
        match self {
            VxSource::WheelSpeeds => "wheel_speeds",
            VxSource::RandomFactor => "random_factor",
        }
    }

    /// The measurement of a sample.
    pub fn of(self, s: &Sample) -> f64 {
        match self {
            VxSource::WheelSpeeds => s.vx_wheel,
            VxSource::RandomFactor => s.vx_factor,
        }
    }
}

/// The settings of the tests (every assumption of docs/theory/ch2.md#defaults, #benchmark in one
/// place).
#[derive(Clone, Debug, PartialEq)]
pub struct TestConfig {
    /// Recorded duration `[s]` (200, as the book's figures).
    pub duration: f64,
    /// Lead-in of test 2 before the record starts `[s]` (10).
    pub lead_in: f64,
    /// Plant and observer step `[s]` (1 ms).
    pub h: f64,
    /// Largest lateral acceleration the driver accepts [m/s²] (4).
    pub ay_max: f64,
    /// Road-wheel steering peak `[rad]` of test 1 (0.28 ≈ 16°) and test 2 (0.18).
    pub delta_peak: [f64; 2],
    /// Road friction (1, good road).
    pub mu: f64,
    /// The speed measurement that schedules the observers (`vx_meas`).
    pub vx_source: VxSource,
}

impl Default for TestConfig {
    fn default() -> Self {
        TestConfig {
            duration: 200.0,
            lead_in: 10.0,
            h: 1e-3,
            ay_max: 4.0,
            delta_peak: [0.28, 0.18],
            mu: 1.0,
            vx_source: VxSource::WheelSpeeds,
        }
    }
}

/// One recorded sample (at the plant rate).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Time from the start of the record `[s]`.
    pub t: f64,
    /// Measured road-wheel angle `δ_sw/i_s` `[rad]` (encoder).
    pub delta: f64,
    /// Measured yaw rate [rad/s] (gyro).
    pub r_meas: f64,
    /// The speed that schedules the observers, `v̂x` of the configured
    /// [`VxSource`] [m/s].
    pub vx_meas: f64,
    /// Speed from the wheel speeds [m/s].
    pub vx_wheel: f64,
    /// Speed with the uniform random factor [m/s].
    pub vx_factor: f64,
    /// GPS sideslip `v_y/v_x` `[rad]` (the book's "measured" sideslip).
    pub beta_meas: f64,
    /// True speed [m/s].
    pub vx: f64,
    /// True sideslip `[rad]`.
    pub beta: f64,
    /// True yaw rate [rad/s].
    pub r: f64,
}

/// The speed reference `(t, v)` of a test, in record time.
pub fn speed_points(test: Test) -> Vec<(f64, f64)> {
    match test {
        Test::One => vec![
            (0.0, 0.0),
            (8.0, 3.0),
            (40.0, 4.0),
            (60.0, 7.0),
            (80.0, 9.0),
            (110.0, 9.0),
            (130.0, 5.0),
            (160.0, 3.5),
            (180.0, 6.0),
            (200.0, 2.0),
        ],
        Test::Two => vec![
            (-10.0, 4.0),
            (0.0, 5.0),
            (30.0, 7.0),
            (60.0, 9.0),
            (90.0, 6.0),
            (120.0, 4.0),
            (150.0, 8.0),
            (180.0, 6.0),
            (200.0, 5.0),
        ],
    }
}

fn interpolate(points: &[(f64, f64)], t: f64) -> f64 {
    if t <= points[0].0 {
        return points[0].1;
    }
    for w in points.windows(2) {
        if t <= w[1].0 {
            let f = (t - w[0].0) / (w[1].0 - w[0].0);
            return w[0].1 + f * (w[1].1 - w[0].1);
        }
    }
    points[points.len() - 1].1
}

/// The road-wheel steering of a test at record time `t` `[rad]`: a
/// deterministic multi-sine with frequent reversals (0.05–0.3 Hz, well
/// inside the book's low-frequency range), scaled to the peak and limited to
/// `L a_y,max / v_ref²` by the driver.
pub fn steering(test: Test, cfg: &TestConfig, wheelbase: f64, t: f64) -> f64 {
    use std::f64::consts::TAU;
    let shape = match test {
        Test::One => {
            0.15 + 0.55 * (TAU * 0.07 * t).sin()
                + 0.3 * (TAU * 0.19 * t + 1.0).sin()
                + 0.15 * (TAU * 0.31 * t + 2.0).sin()
        }
        Test::Two => {
            0.1 + 0.55 * (TAU * 0.05 * t + 0.8).sin()
                + 0.35 * (TAU * 0.13 * t + 2.1).sin()
                + 0.1 * (TAU * 0.27 * t).sin()
        }
    };
    let peak = cfg.delta_peak[if test == Test::One { 0 } else { 1 }];
    let v = interpolate(&speed_points(test), t).max(0.5);
    let limit = (wheelbase * cfg.ay_max / (v * v)).min(peak);
    limit * (shape / 1.15).clamp(-1.0, 1.0)
}

/// Records every measurement the closed loop delivers.
struct Recorder {
    h: f64,
    offset: f64,
    steering_ratio: f64,
    vx_source: VxSource,
    out: Rc<RefCell<Vec<Sample>>>,
}

impl Controller for Recorder {
    fn period(&self) -> f64 {
        self.h
    }
    fn update(&mut self, t: f64, y: &Measurement, _age: f64) -> ControlOutput {
        let t = t - self.offset;
        if t >= -1e-9 {
            let mut sample = Sample {
                t,
                delta: y.delta_sw / self.steering_ratio,
                r_meas: y.r,
                vx_meas: 0.0,
                vx_wheel: y.vx_wheel,
                vx_factor: y.vx_factor,
                beta_meas: y.beta_gps,
                vx: y.truth.vx,
                beta: y.truth.beta,
                r: y.truth.r,
            };
            sample.vx_meas = self.vx_source.of(&sample);
            self.out.borrow_mut().push(sample);
        }
        ControlOutput::default()
    }
}

/// Simulates a test on the vehicle `params` with the sensor `seed`
/// (noise and the `v̂x` factor) and returns the record.
pub fn simulate(
    test: Test,
    cfg: &TestConfig,
    params: &VehicleParams,
    seed: u64,
) -> Result<Vec<Sample>, AppError> {
    simulate_with(
        test,
        cfg,
        params,
        SensorConfig {
            seed,
            ..SensorConfig::default()
        },
    )
}

/// [`simulate`] with explicit sensor settings.
pub fn simulate_with(
    test: Test,
    cfg: &TestConfig,
    params: &VehicleParams,
    sensors: SensorConfig,
) -> Result<Vec<Sample>, AppError> {
    let seed = sensors.seed;
    let offset = if test == Test::Two { cfg.lead_in } else { 0.0 };
    let total = cfg.duration + offset;
    let wheelbase = params.lf + params.lr;
    let n = (total * lpvev_vehicle::manoeuvre::random_steer::RATE_HZ).ceil() as usize + 2;
    let samples = (0..n)
        .map(|k| {
            steering(
                test,
                cfg,
                wheelbase,
                k as f64 / lpvev_vehicle::manoeuvre::random_steer::RATE_HZ - offset,
            )
        })
        .collect();
    let speed = SpeedProfile::Table(
        speed_points(test)
            .into_iter()
            .map(|(t, v)| (t + offset, v))
            .collect(),
    );
    let initial_speed = interpolate(&speed_points(test), -offset);
    let m = Manoeuvre {
        name: format!("ch2_{}", test.key()),
        steering: Steering::OpenLoop(SteerProfile::Random(RandomSteer { samples })),
        speed,
        mu: cfg.mu,
        initial_speed,
        duration: total,
    };
    let out = Rc::new(RefCell::new(Vec::new()));
    let rec = Recorder {
        h: cfg.h,
        offset,
        steering_ratio: params.steering_ratio,
        vx_source: cfg.vx_source,
        out: out.clone(),
    };
    let what = format!("chapter 2 {} (seed {seed})", test.key());
    let mut sim = Simulation::new(params.clone(), m, cfg.h)
        .map_err(AppError::simulation(what.clone()))?
        .with_sensors(sensors)
        .with_controller(Box::new(rec))
        .with_log_rate(Some(1.0));
    sim.run().map_err(AppError::simulation(what))?;
    drop(sim);
    let v = out.borrow().clone();
    Ok(v)
}
