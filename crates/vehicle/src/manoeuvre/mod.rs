//! Manoeuvres as data (docs/theory/simulator.md#manoeuvres): a steering source (open-loop profile
//! or a path
//! for the preview driver), a speed profile, the road friction and the
//! duration; [`ManoeuvreDriver`] turns one into plant inputs step by step.

pub mod driver;
pub mod iso3888;
pub mod path;
pub mod random_steer;
pub mod speed;
pub mod steer;

pub use driver::{DriverModel, OptimalPreview, PreviewDriver};
pub use iso3888::IsoDoubleLaneChange;
pub use path::{Path, Projection};
pub use random_steer::{RandomSteer, RandomSteerConfig};
pub use speed::{random_speed_profile, DriveLayout, SpeedController, SpeedProfile, WheelTorques};
pub use steer::SteerProfile;

use crate::error::VehicleError;
use crate::plant::{PlantInput, VehicleState};
use crate::VehicleParams;

/// Where the steering comes from.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Steering {
    /// A function of time.
    OpenLoop(SteerProfile),
    /// The preview driver follows this path.
    FollowPath(Path),
}

/// One test manoeuvre.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manoeuvre {
    /// Name (log file names, reports).
    pub name: String,
    /// Steering source.
    pub steering: Steering,
    /// Speed profile.
    pub speed: SpeedProfile,
    /// Road friction (uniform).
    pub mu: f64,
    /// Initial speed [m/s].
    pub initial_speed: f64,
    /// Duration `[s]`.
    pub duration: f64,
}

impl Manoeuvre {
    /// J-turn / step steer: ramp to `delta` `[rad]` at `rate` [rad/s] from t = 1 s,
    /// speed held at `v` [m/s].
    pub fn step_steer(v: f64, delta: f64, rate: f64, mu: f64, duration: f64) -> Self {
        Self {
            name: "step_steer".into(),
            steering: Steering::OpenLoop(SteerProfile::Step {
                t0: 1.0,
                amplitude: delta,
                rate,
            }),
            speed: SpeedProfile::Constant(v),
            mu,
            initial_speed: v,
            duration,
        }
    }

    /// ISO 3888-2 double lane change at `v` [m/s] (default 80 km/h), pedal released
    /// at the entry (docs/theory/simulator.md#manoeuvres); the path starts 30 m before the entry.
    pub fn iso_double_lane_change(
        p: &VehicleParams,
        v: f64,
        mu: f64,
    ) -> Result<Self, VehicleError> {
        let layout = IsoDoubleLaneChange {
            width: p.width,
            x0: 30.0,
        };
        Ok(Self {
            name: "iso3888_2".into(),
            steering: Steering::FollowPath(layout.path(30.0)?),
            speed: SpeedProfile::Coast,
            mu,
            initial_speed: v,
            duration: 111.0 / v.max(1.0),
        })
    }

    /// ISO 3888-2 double lane change at `v` [m/s] along the path of smallest
    /// peak curvature through the lanes ([`IsoDoubleLaneChange::plan_path`],
    /// every body corner `margin` `[m]` inside the lane edges), pedal released;
    /// the layout starts at x0 = 30 m. Body length: wheelbase + 1.6 m
    /// ([`IsoDoubleLaneChange::body_length`]). Drive it with
    /// [`PreviewDriver::optimal_preview`] (set through `Simulation::driver_mut`).
    pub fn iso_double_lane_change_planned(
        p: &VehicleParams,
        v: f64,
        mu: f64,
        margin: f64,
    ) -> Result<Self, VehicleError> {
        let layout = IsoDoubleLaneChange {
            width: p.width,
            x0: 30.0,
        };
        let (path, _) = layout.plan_path(IsoDoubleLaneChange::body_length(p), margin, 30.0)?;
        Ok(Self {
            name: "iso3888_2_planned".into(),
            steering: Steering::FollowPath(path),
            speed: SpeedProfile::Coast,
            mu,
            initial_speed: v,
            duration: 111.0 / v.max(1.0),
        })
    }

    /// Chapter-7 open-loop single lane change: `δ_sw = A sin(2π(t − t0)/T)`;
    /// `amplitude_sw` is the hand-wheel amplitude `[rad]` (20° in the chapter).
    pub fn single_lane_change_open_loop(
        p: &VehicleParams,
        amplitude_sw: f64,
        period: f64,
        v: f64,
        mu: f64,
    ) -> Self {
        Self {
            name: "single_lane_change".into(),
            steering: Steering::OpenLoop(
                SteerProfile::SineOnce {
                    t0: 1.0,
                    amplitude: amplitude_sw,
                    period,
                }
                .from_hand_wheel(p.steering_ratio),
            ),
            speed: SpeedProfile::Constant(v),
            mu,
            initial_speed: v,
            duration: period + 4.0,
        }
    }

    /// Chapter-6 path-based single lane change: `κ(s) = 2πY/L² sin(2π(s − s0)/L)`
    /// on `[s0, s0 + L]` (defaults Y = 3.5 m, L = 100 m, s0 = 50 m, 25 m/s, μ = 0.2).
    pub fn single_lane_change_path(
        offset: f64,
        length: f64,
        s0: f64,
        v: f64,
        mu: f64,
    ) -> Result<Self, VehicleError> {
        let total = s0 + length + 100.0;
        let path = Path::from_curvature(
            |s| {
                if s >= s0 && s <= s0 + length {
                    2.0 * std::f64::consts::PI * offset / (length * length)
                        * (2.0 * std::f64::consts::PI * (s - s0) / length).sin()
                } else {
                    0.0
                }
            },
            total,
            0.05,
        )?;
        Ok(Self {
            name: "single_lane_change_path".into(),
            steering: Steering::FollowPath(path),
            speed: SpeedProfile::Constant(v),
            mu,
            initial_speed: v,
            duration: (total - 20.0) / v,
        })
    }

    /// Chapter-6 double lane change with curvature steps ±κ1, κ1 = 3.5/20²
    /// (docs/theory/simulator.md#manoeuvres).
    pub fn double_lane_change_ch6(v: f64, mu: f64) -> Result<Self, VehicleError> {
        let k1 = 3.5 / 400.0;
        let path = Path::from_curvature(
            |s| match s {
                s if (50.0..70.0).contains(&s) => k1,
                s if (70.0..90.0).contains(&s) => -k1,
                s if (115.0..135.0).contains(&s) => -k1,
                s if (135.0..155.0).contains(&s) => k1,
                _ => 0.0,
            },
            250.0,
            0.05,
        )?;
        Ok(Self {
            name: "double_lane_change_ch6".into(),
            steering: Steering::FollowPath(path),
            speed: SpeedProfile::Constant(v),
            mu,
            initial_speed: v,
            duration: 230.0 / v,
        })
    }

    /// Sine with dwell (FMVSS 126) at 80 km/h; `amplitude_sw` hand-wheel `[rad]`.
    pub fn sine_with_dwell(p: &VehicleParams, amplitude_sw: f64, mu: f64) -> Self {
        let v = 80.0 / 3.6;
        Self {
            name: "sine_with_dwell".into(),
            steering: Steering::OpenLoop(
                SteerProfile::SineWithDwell {
                    t0: 1.0,
                    amplitude: amplitude_sw,
                    frequency: 0.7,
                    dwell: 0.5,
                }
                .from_hand_wheel(p.steering_ratio),
            ),
            speed: SpeedProfile::Coast,
            mu,
            initial_speed: v,
            duration: 6.0,
        }
    }

    /// Slowly increasing steer at 80 km/h (the sine-with-dwell calibration,
    /// docs/theory/simulator.md#manoeuvres):
    /// hand-wheel ramp at `rate_sw` [rad/s] (13.5 °/s) from t = 1 s, speed held.
    /// [`delta_sw_at_ay`] on its trace gives δ_sw,0.3g.
    pub fn slowly_increasing_steer(
        p: &VehicleParams,
        rate_sw: f64,
        mu: f64,
        duration: f64,
    ) -> Self {
        let v = 80.0 / 3.6;
        Self {
            name: "slowly_increasing_steer".into(),
            steering: Steering::OpenLoop(
                SteerProfile::Step {
                    t0: 1.0,
                    amplitude: rate_sw * duration,
                    rate: rate_sw,
                }
                .from_hand_wheel(p.steering_ratio),
            ),
            speed: SpeedProfile::Constant(v),
            mu,
            initial_speed: v,
            duration,
        }
    }

    /// Constant-radius circle (ISO 4138 style, docs/theory/simulator.md#manoeuvres): radius
    /// `radius` `[m]`, speed
    /// ramped at `accel` [m/s²] from `v0` to `v1`.
    pub fn constant_radius(
        radius: f64,
        v0: f64,
        v1: f64,
        accel: f64,
        mu: f64,
    ) -> Result<Self, VehicleError> {
        if !(accel > 0.0 && v1 > v0 && radius > 0.0) {
            return Err(VehicleError::InvalidManoeuvre {
                field: "constant_radius",
                reason: format!(
                    "need radius > 0, accel > 0, v1 > v0; got {radius}, {accel}, {v0}, {v1}"
                ),
            });
        }
        let duration = (v1 - v0) / accel + 5.0;
        let length = 0.5 * (v0 + v1) * duration + 20.0 * v1;
        let lead_in = 10.0;
        let path = Path::from_curvature(
            |s| if s < lead_in { 0.0 } else { 1.0 / radius },
            length,
            0.05,
        )?;
        Ok(Self {
            name: "constant_radius".into(),
            steering: Steering::FollowPath(path),
            speed: SpeedProfile::Ramp {
                v0,
                v1,
                t0: 5.0,
                duration: (v1 - v0) / accel,
            },
            mu,
            initial_speed: v0,
            duration,
        })
    }

    /// Chapter-7 scenario S1 (A7-27): 100 km/h, μ = 0.6, hand-wheel
    /// `A sin(2π(t − 1)/3)` for t ∈ [1, 4] s (A = 20° default), F_D ramped to
    /// −5500 N over 0.2 s from t = 1 s and held, released below 2 m/s; 6 s.
    /// Use with `presets::fwia_ch7().with_mass_scaled(1.2)`.
    pub fn ch7_s1(p: &VehicleParams, amplitude_sw: f64) -> Self {
        Self {
            name: "ch7_s1".into(),
            steering: Steering::OpenLoop(
                SteerProfile::SineOnce {
                    t0: 1.0,
                    amplitude: amplitude_sw,
                    period: 3.0,
                }
                .from_hand_wheel(p.steering_ratio),
            ),
            speed: SpeedProfile::Force {
                points: vec![(1.0, 0.0), (1.2, -5500.0)],
                cutoff_speed: 2.0,
            },
            mu: 0.6,
            initial_speed: 27.78,
            duration: 6.0,
        }
    }

    /// Chapter-7 scenario S2 (A7-28): 20 km/h, μ = 0.2, hand-wheel ramp from
    /// 0 at 2 s to `amplitude_sw` (90° default) at 2.5 s, F_D ramped from 0 at
    /// 5 s to +1200 N at 5.5 s; 12 s.
    pub fn ch7_s2(p: &VehicleParams, amplitude_sw: f64) -> Self {
        Self {
            name: "ch7_s2".into(),
            steering: Steering::OpenLoop(
                SteerProfile::Step {
                    t0: 2.0,
                    amplitude: amplitude_sw,
                    rate: amplitude_sw.abs() / 0.5,
                }
                .from_hand_wheel(p.steering_ratio),
            ),
            speed: SpeedProfile::Force {
                points: vec![(5.0, 0.0), (5.5, 1200.0)],
                cutoff_speed: 0.0,
            },
            mu: 0.2,
            initial_speed: 5.556,
            duration: 12.0,
        }
    }

    /// Chapter-5 double lane change (docs/theory/simulator.md#manoeuvres): driver command
    /// (front-wheel
    /// equivalent) `δ_d = 1.5° sin(2π(t − 1)/2.5)` for t ∈ [1, 6] s, speed
    /// ramped 25 → 40 m/s over 8 s from t = 1 s; 10 s. Run it in steering mode D
    /// with a `complete_failure` fault: δ_d then reaches the plant only through
    /// the controller (`Measurement::driver.delta_cmd` is its reference).
    pub fn ch5_double_lane_change(mu: f64) -> Self {
        Self {
            name: "ch5_dlc".into(),
            steering: Steering::OpenLoop(SteerProfile::Sine {
                t0: 1.0,
                amplitude: 1.5f64.to_radians(),
                period: 2.5,
                cycles: 2.0,
            }),
            speed: SpeedProfile::Ramp {
                v0: 25.0,
                v1: 40.0,
                t0: 1.0,
                duration: 8.0,
            },
            mu,
            initial_speed: 25.0,
            duration: 10.0,
        }
    }

    /// Chapter-5 J-turn (docs/theory/simulator.md#manoeuvres): δ_d ramps to 1.5° over 0.5 s at t =
    /// 1 s and is
    /// held; speed 20 → 30 m/s over 10 s; 12 s; steering mode D.
    pub fn ch5_j_turn(mu: f64) -> Self {
        Self {
            name: "ch5_j_turn".into(),
            steering: Steering::OpenLoop(SteerProfile::Step {
                t0: 1.0,
                amplitude: 1.5f64.to_radians(),
                rate: 1.5f64.to_radians() / 0.5,
            }),
            speed: SpeedProfile::Ramp {
                v0: 20.0,
                v1: 30.0,
                t0: 1.0,
                duration: 10.0,
            },
            mu,
            initial_speed: 20.0,
            duration: 12.0,
        }
    }

    /// Band-limited random steering at constant speed `v` (chapters 2–4).
    pub fn random_steer(config: &RandomSteerConfig, v: f64, mu: f64) -> Result<Self, VehicleError> {
        Ok(Self {
            name: "random_steer".into(),
            steering: Steering::OpenLoop(SteerProfile::Random(RandomSteer::generate(config)?)),
            speed: SpeedProfile::Constant(v),
            mu,
            initial_speed: v,
            duration: config.duration,
        })
    }
}

/// Linear fit `a_y = slope δ_sw + intercept` over `lo < a_y ≤ hi` [m/s²];
/// returns `(hand-wheel angle at ay_target, slope)`. The FMVSS 126 calibration
/// uses `(0, 0.3 g]` and `ay_target = 0.3 g`. `None` if fewer than 10 samples
/// lie in the window or the slope is 0.
pub fn delta_sw_at_ay(
    delta_sw: &[f64],
    ay: &[f64],
    window: (f64, f64),
    ay_target: f64,
) -> Option<(f64, f64)> {
    let pts: Vec<(f64, f64)> = delta_sw
        .iter()
        .zip(ay)
        .filter(|(_, a)| **a > window.0 && **a <= window.1)
        .map(|(d, a)| (*d, *a))
        .collect();
    if pts.len() < 10 {
        return None;
    }
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / sxx;
    let intercept = my - slope * mx;
    (slope != 0.0).then(|| ((ay_target - intercept) / slope, slope))
}

/// Path-tracking quantities of the current pose (logged as `s_path_m` …).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PathErrors {
    /// Arc length of the CG projection `[m]`.
    pub s: f64,
    /// Lateral error e (CG left of path positive) `[m]`.
    pub e: f64,
    /// Heading error `wrap(ψ − ψ_p)` `[rad]`.
    pub e_psi: f64,
    /// Path curvature at s* [1/m].
    pub kappa: f64,
}

/// Runs a [`Manoeuvre`]: steering (profile or preview driver) and speed control.
#[derive(Clone, Debug)]
pub struct ManoeuvreDriver {
    /// The manoeuvre.
    pub manoeuvre: Manoeuvre,
    /// Preview driver (used with [`Steering::FollowPath`]).
    pub preview: PreviewDriver,
    /// Speed controller.
    pub speed: SpeedController,
    hint: usize,
}

impl ManoeuvreDriver {
    /// A driver with the default preview and PI gains.
    pub fn new(manoeuvre: Manoeuvre) -> Self {
        Self {
            manoeuvre,
            preview: PreviewDriver::default(),
            speed: SpeedController::default(),
            hint: 0,
        }
    }

    /// The initial state of the manoeuvre (straight, free-rolling, at the initial speed).
    pub fn initial_state(&self, p: &VehicleParams) -> VehicleState {
        VehicleState::straight(self.manoeuvre.initial_speed, p.re)
    }

    /// Driver input at time `t` for the true state `s`, advancing by `dt`.
    pub fn input(&mut self, p: &VehicleParams, t: f64, s: &VehicleState, dt: f64) -> PlantInput {
        let mut u = PlantInput::coast(self.manoeuvre.mu);
        u.delta_cmd = match &self.manoeuvre.steering {
            Steering::OpenLoop(profile) => profile.delta(t),
            Steering::FollowPath(path) => self.preview.steer_state(
                p,
                path,
                (s.x(), s.y(), s.psi()),
                (s.vx(), s.vy(), s.r()),
                dt,
            ),
        };
        let w = self.speed.update(p, &self.manoeuvre.speed, t, s.vx(), dt);
        u.t_cmd = w.motor;
        u.t_brk_cmd = w.brake;
        u
    }

    /// Path errors of the CG if the manoeuvre follows a path.
    pub fn path_errors(&mut self, s: &VehicleState) -> Option<PathErrors> {
        match &self.manoeuvre.steering {
            Steering::FollowPath(path) => {
                let pr = path.project(s.x(), s.y(), self.hint);
                self.hint = pr.index;
                Some(PathErrors {
                    s: pr.s,
                    e: pr.e,
                    e_psi: path::wrap_angle(s.psi() - pr.psi),
                    kappa: pr.kappa,
                })
            }
            Steering::OpenLoop(_) => None,
        }
    }
}
