//! Sensors (R-17, AS-13), sampled every plant step unless stated, each with
//! its own seeded noise stream:
//!
//! * yaw-rate gyro `r_m = r + b_r + n_r`, bias `b_r = b_0 +` random walk
//!   (`σ_rw √h` per step), optional first-order low-pass;
//! * accelerometers `a_m = a + b + n`;
//! * wheel speeds `ω_m = ω R_e/R_i + n` with the load-dependent rolling
//!   radius `R_i = R_e + s_R (F_z,i − F_z0,i)` (`s_R = 0` by default), and
//!   `v̂_x = R_e (1 + ε_R) mean(ω_m)` over a chosen set of wheels with a
//!   persistent radius calibration error `ε_R` (0 by default); the slip and
//!   steer-kinematics error emerges from the plant
//!   (docs/theory/simulator.md#wheel-speed-vx);
//! * the chapter-2 "uncertain v_x": `v̂_x = v_x (1 + u_k)`, `u_k ~ U[−0.05, 0.05]`
//!   redrawn every 0.1 s and held (Simulink "Uniform Random Number");
//! * GPS/INS at 10 Hz with 50 ms latency: body-frame v_x, v_y, position and
//!   heading with white noise; `β_m = v_y,m/v_x,m` for `v_x,m > 0.5 m/s`, else 0;
//! * hand-wheel encoder, `δ_sw = i_s δ` quantised to 0.1°.
//!
//! Not modelled yet: sensor latency other than GPS, wheel-encoder period
//! counting, per-sensor rates below the plant rate (except GPS).

use std::collections::VecDeque;

use crate::manoeuvre::PathErrors;
use crate::plant::Plant;
use crate::rng::{source, Stream};

/// Gyro settings.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GyroConfig {
    /// White-noise standard deviation [rad/s] (0.003).
    pub sigma: f64,
    /// Initial bias b_0 [rad/s] (0.002).
    pub bias0: f64,
    /// Bias random walk [rad/s/√s] (1e-4).
    pub bias_walk: f64,
    /// Optional first-order low-pass cut-off `[Hz]` (chapter 3 filtered the yaw rate).
    pub lowpass_hz: Option<f64>,
}

/// Which wheels the wheel-speed v_x estimate averages.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum VxFromWheels {
    /// Mean of all four.
    MeanAll,
    /// Mean of the front wheels.
    MeanFront,
    /// Mean of the rear wheels.
    MeanRear,
}

/// GPS/INS settings.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GpsConfig {
    /// Output rate `[Hz]` (10).
    pub rate_hz: f64,
    /// Latency `[s]` (0.05).
    pub latency: f64,
    /// Velocity noise σ [m/s] (0.03).
    pub sigma_v: f64,
    /// Position noise σ `[m]` (0.02 RTK, 1.5 standalone).
    pub sigma_pos: f64,
    /// Heading noise σ `[rad]` (0.2°).
    pub sigma_psi: f64,
}

/// All sensor settings; `Default` gives the AS-13 values.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorConfig {
    /// Global seed of the sensor noise streams.
    pub seed: u64,
    /// Yaw-rate gyro.
    pub gyro: GyroConfig,
    /// Accelerometer noise σ [m/s²] (0.05).
    pub accel_sigma: f64,
    /// Accelerometer bias [m/s²] (0.02).
    pub accel_bias: f64,
    /// Wheel-speed noise σ [rad/s] (0.05).
    pub wheel_sigma: f64,
    /// Wheels used for v̂_x.
    pub vx_from_wheels: VxFromWheels,
    /// Persistent relative error `ε_R` of the rolling radius the wheel-speed
    /// v̂_x is converted with, `R_e (1 + ε_R)` (0; docs/theory/simulator.md#wheel-speed-vx).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub wheel_radius_error: f64,
    /// Load sensitivity `s_R = ∂R/∂F_z` of the true rolling radius [m/N]
    /// (0; about `−1/(3 k_t)` for a radial tyre, docs/theory/simulator.md#wheel-speed-vx).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub wheel_radius_per_load: f64,
    /// Half width of the chapter-2 uniform factor (0.05).
    pub vx_factor_half_width: f64,
    /// Hold time of that factor `[s]` (0.1).
    pub vx_factor_hold: f64,
    /// GPS/INS.
    pub gps: GpsConfig,
    /// Hand-wheel encoder quantum `[rad]` (0.1°).
    pub encoder_quantum: f64,
}

impl Default for SensorConfig {
    fn default() -> Self {
        Self {
            seed: 1,
            gyro: GyroConfig {
                sigma: 0.003,
                bias0: 0.002,
                bias_walk: 1e-4,
                lowpass_hz: None,
            },
            accel_sigma: 0.05,
            accel_bias: 0.02,
            wheel_sigma: 0.05,
            vx_from_wheels: VxFromWheels::MeanAll,
            wheel_radius_error: 0.0,
            wheel_radius_per_load: 0.0,
            vx_factor_half_width: 0.05,
            vx_factor_hold: 0.1,
            gps: GpsConfig {
                rate_hz: 10.0,
                latency: 0.05,
                sigma_v: 0.03,
                sigma_pos: 0.02,
                sigma_psi: 0.2f64.to_radians(),
            },
            encoder_quantum: 0.1f64.to_radians(),
        }
    }
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl SensorConfig {
    /// The wheel-speed v̂_x of the book's car (docs/theory/simulator.md#wheel-speed-vx):
    /// all four wheels, the conversion radius `ε_R = +2 %` off and the rolling
    /// radius falling with the load as `s_R = −1/(3 k_t)` for the tyre vertical
    /// stiffness `k_t` [N/m]; the rest as `self`.
    pub fn with_wheel_speed_errors(self, k_tyre: f64) -> Self {
        Self {
            vx_from_wheels: VxFromWheels::MeanAll,
            wheel_radius_error: 0.02,
            wheel_radius_per_load: -1.0 / (3.0 * k_tyre),
            ..self
        }
    }

    /// Noise-free sensors (every σ, bias and factor 0; GPS without latency).
    pub fn ideal() -> Self {
        let d = Self::default();
        Self {
            gyro: GyroConfig {
                sigma: 0.0,
                bias0: 0.0,
                bias_walk: 0.0,
                lowpass_hz: None,
            },
            accel_sigma: 0.0,
            accel_bias: 0.0,
            wheel_sigma: 0.0,
            wheel_radius_error: 0.0,
            wheel_radius_per_load: 0.0,
            vx_factor_half_width: 0.0,
            gps: GpsConfig {
                latency: 0.0,
                sigma_v: 0.0,
                sigma_pos: 0.0,
                sigma_psi: 0.0,
                ..d.gps
            },
            encoder_quantum: 0.0,
            ..d
        }
    }
}

/// True signals at the sampling instant (for state-feedback designs and metrics).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Truth {
    /// Time `[s]`.
    pub t: f64,
    /// Inertial pose X `[m]`, Y `[m]`, ψ `[rad]`.
    pub pose: (f64, f64, f64),
    /// v_x [m/s].
    pub vx: f64,
    /// v_y [m/s].
    pub vy: f64,
    /// r [rad/s].
    pub r: f64,
    /// β `[rad]`.
    pub beta: f64,
    /// a_x, a_y [m/s²].
    pub accel: (f64, f64),
    /// δ `[rad]`.
    pub delta: f64,
    /// Wheel speeds [rad/s].
    pub omega: [f64; 4],
    /// Normal loads `[N]`.
    pub fz: [f64; 4],
    /// Longitudinal tyre forces `[N]`.
    pub fx: [f64; 4],
    /// Path errors, when the manoeuvre follows a path.
    pub path: Option<PathErrors>,
}

/// One sample of every sensor.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Measurement {
    /// Sampling time `[s]`.
    pub t: f64,
    /// Yaw rate [rad/s].
    pub r: f64,
    /// Roll rate of the sprung mass [rad/s], from a roll-rate gyro with the
    /// yaw-rate gyro's noise, bias and filter settings (its own streams);
    /// the planar body reads its noise and bias only.
    pub p: f64,
    /// Longitudinal acceleration [m/s²].
    pub ax: f64,
    /// Lateral acceleration [m/s²].
    pub ay: f64,
    /// Wheel speeds [rad/s].
    pub omega: [f64; 4],
    /// v_x from the wheel speeds [m/s].
    pub vx_wheel: f64,
    /// Chapter-2 v_x with the uniform random factor [m/s].
    pub vx_factor: f64,
    /// GPS v_x, v_y [m/s] (held between GPS updates).
    pub v_gps: (f64, f64),
    /// The age of the held GPS sample: the time since it was measured `[s]`
    /// (its latency when it arrives; infinite before the first sample).
    pub gps_age: f64,
    /// GPS pose X, Y `[m]`, ψ `[rad]`.
    pub pose_gps: (f64, f64, f64),
    /// Measured sideslip `v_y,m/v_x,m` `[rad]`.
    pub beta_gps: f64,
    /// Hand-wheel angle `[rad]`.
    pub delta_sw: f64,
    /// The driver's commands of this step (reference signals for a controller:
    /// δ_d of chapter 5, F_D of chapter 7); filled in by the closed loop.
    pub driver: DriverCommand,
    /// The truth at the same instant.
    pub truth: Truth,
}

/// The driver's commands at a sampling instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriverCommand {
    /// Road-wheel angle command δ_d `[rad]`.
    pub delta_cmd: f64,
    /// Motor commands `u_i`.
    pub motor: [f64; 4],
    /// Brake torques [N·m].
    pub brake: [f64; 4],
    /// Total longitudinal force requested `F_D = Σ k u_i / R_e` `[N]` (motors only).
    pub force: f64,
}

#[derive(Clone, Copy, Debug, Default)]
struct GpsSample {
    v: (f64, f64),
    pose: (f64, f64, f64),
    /// The time it was measured (`None`: no sample yet).
    t: Option<f64>,
}

/// The sensor set with its noise streams and held outputs.
#[derive(Clone, Debug)]
pub struct SensorSuite {
    cfg: SensorConfig,
    gyro: Stream,
    roll_gyro: Stream,
    accel: Stream,
    wheel: Stream,
    factor: Stream,
    gps: Stream,
    gyro_bias: f64,
    gyro_filtered: Option<f64>,
    roll_gyro_bias: f64,
    roll_gyro_filtered: Option<f64>,
    factor_value: f64,
    factor_next: f64,
    gps_next: f64,
    gps_queue: VecDeque<(f64, GpsSample)>,
    gps_held: GpsSample,
}

impl SensorSuite {
    /// Sensors with the given configuration.
    pub fn new(cfg: SensorConfig) -> Self {
        let s = cfg.seed;
        Self {
            gyro: Stream::new(s, source::GYRO),
            roll_gyro: Stream::new(s, source::ROLL_GYRO),
            accel: Stream::new(s, source::ACCEL),
            wheel: Stream::new(s, source::WHEEL),
            factor: Stream::new(s, source::VX_FACTOR),
            gps: Stream::new(s, source::GPS),
            gyro_bias: cfg.gyro.bias0,
            gyro_filtered: None,
            roll_gyro_bias: cfg.gyro.bias0,
            roll_gyro_filtered: None,
            factor_value: 0.0,
            factor_next: 0.0,
            gps_next: 0.0,
            gps_queue: VecDeque::new(),
            gps_held: GpsSample::default(),
            cfg,
        }
    }

    /// The settings.
    pub fn config(&self) -> &SensorConfig {
        &self.cfg
    }

    /// Samples every sensor at the plant's current time; `dt` is the time since
    /// the previous sample `[s]`.
    pub fn sample(&mut self, plant: &Plant, path: Option<PathErrors>, dt: f64) -> Measurement {
        let c = &self.cfg;
        let s = plant.state();
        let o = plant.outputs();
        let p = plant.params();
        let t = plant.time();
        let eps = 1e-9;
        let truth = Truth {
            t,
            pose: (s.x(), s.y(), s.psi()),
            vx: s.vx(),
            vy: s.vy(),
            r: s.r(),
            beta: o.beta,
            accel: (o.ax, o.ay),
            delta: s.delta(),
            omega: [0, 1, 2, 3].map(|i| s.omega(i)),
            fz: o.wheels.map(|w| w.fz),
            fx: o.wheels.map(|w| w.fx),
            path,
        };

        let r = gyro(
            &c.gyro,
            (&mut self.gyro, &mut self.gyro_bias, &mut self.gyro_filtered),
            s.r(),
            dt,
        );
        let p_roll = gyro(
            &c.gyro,
            (
                &mut self.roll_gyro,
                &mut self.roll_gyro_bias,
                &mut self.roll_gyro_filtered,
            ),
            s.roll_rate(),
            dt,
        );
        // The accelerometers are fixed to the sprung mass: on the rolling,
        // pitching body they sense gravity along their tilted axes
        // (docs/theory/simulator.md#sensors); φ = θ = 0 on the planar body.
        let (phi, theta) = (s.roll(), s.pitch());
        let g = crate::params::G;
        let fx = o.ax * theta.cos() - g * theta.sin();
        let fy = o.ay * phi.cos() + g * phi.sin();
        let ax = fx + c.accel_bias + c.accel_sigma * self.accel.normal();
        let ay = fy + c.accel_bias + c.accel_sigma * self.accel.normal();
        let fz0 = [p.fz_static_front(), p.fz_static_rear()];
        let omega = [0, 1, 2, 3].map(|i| {
            // A real tyre of rolling radius R_i turns at ω R_e/R_i for the
            // plant's wheel-centre speed R_e ω.
            let radius =
                (p.re + c.wheel_radius_per_load * (o.wheels[i].fz - fz0[i / 2])).max(0.5 * p.re);
            s.omega(i) * p.re / radius + c.wheel_sigma * self.wheel.normal()
        });
        let used: &[usize] = match c.vx_from_wheels {
            VxFromWheels::MeanAll => &[0, 1, 2, 3],
            VxFromWheels::MeanFront => &[0, 1],
            VxFromWheels::MeanRear => &[2, 3],
        };
        let vx_wheel =
            p.re * (1.0 + c.wheel_radius_error) * used.iter().map(|&i| omega[i]).sum::<f64>()
                / used.len() as f64;

        if t + eps >= self.factor_next {
            let w = c.vx_factor_half_width;
            self.factor_value = if w > 0.0 {
                self.factor.uniform(-w, w)
            } else {
                0.0
            };
            self.factor_next += c.vx_factor_hold;
        }
        let vx_factor = s.vx() * (1.0 + self.factor_value);

        if t + eps >= self.gps_next {
            let g = &c.gps;
            let sample = GpsSample {
                v: (
                    s.vx() + g.sigma_v * self.gps.normal(),
                    s.vy() + g.sigma_v * self.gps.normal(),
                ),
                pose: (
                    s.x() + g.sigma_pos * self.gps.normal(),
                    s.y() + g.sigma_pos * self.gps.normal(),
                    s.psi() + g.sigma_psi * self.gps.normal(),
                ),
                t: Some(t),
            };
            self.gps_queue.push_back((t + g.latency, sample));
            self.gps_next += 1.0 / g.rate_hz;
        }
        while let Some(&(ready, sample)) = self.gps_queue.front() {
            if ready <= t + eps {
                self.gps_held = sample;
                self.gps_queue.pop_front();
            } else {
                break;
            }
        }
        let (vxg, vyg) = self.gps_held.v;
        let beta_gps = if vxg > 0.5 { vyg / vxg } else { 0.0 };
        let mut delta_sw = p.steering_ratio * s.delta();
        if c.encoder_quantum > 0.0 {
            delta_sw = (delta_sw / c.encoder_quantum).round() * c.encoder_quantum;
        }
        Measurement {
            t,
            r,
            p: p_roll,
            ax,
            ay,
            omega,
            vx_wheel,
            vx_factor,
            v_gps: self.gps_held.v,
            gps_age: self.gps_held.t.map_or(f64::INFINITY, |tm| t - tm),
            pose_gps: self.gps_held.pose,
            beta_gps,
            delta_sw,
            driver: DriverCommand::default(),
            truth,
        }
    }
}

/// One gyro sample of the rate `rate` (docs/theory/simulator.md#sensors):
/// the random-walk bias advanced over `dt`, white noise, and the optional
/// first-order filter, on the gyro's own stream, bias and filter state.
fn gyro(
    c: &GyroConfig,
    (noise, bias, filtered): (&mut Stream, &mut f64, &mut Option<f64>),
    rate: f64,
    dt: f64,
) -> f64 {
    *bias += c.bias_walk * dt.sqrt() * noise.normal();
    let raw = rate + *bias + c.sigma * noise.normal();
    match c.lowpass_hz {
        Some(fc) => {
            let a = 1.0 - (-2.0 * std::f64::consts::PI * fc * dt).exp();
            let f = filtered.get_or_insert(raw);
            *f += a * (raw - *f);
            *f
        }
        None => raw,
    }
}
