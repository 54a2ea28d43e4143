//! Speed profiles and the PI speed controller of docs/theory/simulator.md#manoeuvres.
//!
//! `F_D = m [k_p (v_ref − v_x) + k_i ∫(v_ref − v_x) dt]` (k_p = 1 1/s,
//! k_i = 0.1 1/s²), turned into per-wheel torque commands: a drive force is
//! shared equally by the driven motors (`T = F_D R_e/n`), a braking force goes
//! first to the motors down to `t_min`, the rest to the friction brakes in
//! proportion to their limits.

use crate::params::VehicleParams;

/// A reference speed v_ref(t) [m/s], or open-loop pedal settings.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum SpeedProfile {
    /// Hold a constant speed.
    Constant(f64),
    /// Linear ramp from `v0` to `v1` over `[t0, t0 + duration]`, held outside.
    Ramp {
        /// Initial speed [m/s].
        v0: f64,
        /// Final speed [m/s].
        v1: f64,
        /// Ramp start `[s]`.
        t0: f64,
        /// Ramp duration `[s]`.
        duration: f64,
    },
    /// Speed-controlled reference through `(t [s], v [m/s])` breakpoints
    /// (piecewise linear, held outside); e.g. from [`random_speed_profile`].
    Table(Vec<(f64, f64)>),
    /// Pedal released: no torque at all (coasting).
    Coast,
    /// Constant total wheel torque split equally over the four motors [N·m] (open loop).
    Torque(f64),
    /// Open-loop total longitudinal force F_D(t) `[N]`, piecewise linear through
    /// `(t, F)` breakpoints (held outside), split equally over the wheels
    /// (`T_i = R_e F_D/4`, chapter 7's uncontrolled baseline), and cut to 0
    /// for good once v_x drops below `cutoff_speed` [m/s].
    Force {
        /// Breakpoints `(t [s], F_D [N])`, increasing in t.
        points: Vec<(f64, f64)>,
        /// Speed below which the force is released [m/s].
        cutoff_speed: f64,
    },
    /// Hard braking: coast until `t0`, then the given brake torque on every wheel [N·m].
    Brake {
        /// Brake start `[s]`.
        t0: f64,
        /// Brake torque per wheel [N·m].
        torque: f64,
    },
}

impl SpeedProfile {
    /// Reference speed at `t` if the profile is speed-controlled.
    pub fn v_ref(&self, t: f64) -> Option<f64> {
        match *self {
            SpeedProfile::Constant(v) => Some(v),
            SpeedProfile::Ramp {
                v0,
                v1,
                t0,
                duration,
            } => {
                let u = if duration > 0.0 {
                    ((t - t0) / duration).clamp(0.0, 1.0)
                } else if t >= t0 {
                    1.0
                } else {
                    0.0
                };
                Some(v0 + u * (v1 - v0))
            }
            SpeedProfile::Table(ref points) => Some(interpolate(points, t)),
            _ => None,
        }
    }
}

/// Which wheels a drive force goes to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum DriveLayout {
    /// All four in-wheel motors.
    AllWheel,
    /// Front motors only.
    Front,
    /// Rear motors only.
    Rear,
}

/// PI speed controller with anti-windup.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedController {
    /// Proportional gain [1/s].
    pub kp: f64,
    /// Integral gain [1/s²].
    pub ki: f64,
    /// Driven wheels.
    pub layout: DriveLayout,
    integral: f64,
    released: bool,
}

/// A smooth random speed profile in `[v_min, v_max]` (docs/theory/simulator.md#manoeuvres): seeded
/// white
/// noise through the same 4th-order Butterworth as the random steering, at
/// cut-off `cutoff_hz` (0.02 Hz), mapped affinely so that its extremes fill the
/// range, sampled every 0.5 s.
pub fn random_speed_profile(
    v_min: f64,
    v_max: f64,
    cutoff_hz: f64,
    duration: f64,
    seed: u64,
) -> Result<SpeedProfile, crate::error::VehicleError> {
    use super::random_steer::{RandomSteer, RandomSteerConfig};
    if !(v_max > v_min && v_min >= 0.0) {
        return Err(crate::error::VehicleError::InvalidManoeuvre {
            field: "random_speed_profile",
            reason: format!("need 0 <= v_min < v_max, got {v_min}, {v_max}"),
        });
    }
    // A distinct seed space from the steering (the generator draws from the
    // steering stream); large clip keeps the filtered noise linear.
    let raw = RandomSteer::generate(&RandomSteerConfig {
        cutoff_hz,
        rms: 1.0,
        clip: 1e6,
        duration,
        seed: seed ^ 0x5EED_5EED_0000_0009,
    })?;
    let (lo, hi) = raw
        .samples
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let n = (duration / 0.5).ceil() as usize;
    let points = (0..=n)
        .map(|k| {
            let t = k as f64 * 0.5;
            let u = (raw.delta(t) - lo) / (hi - lo).max(1e-12);
            (t, v_min + u * (v_max - v_min))
        })
        .collect();
    Ok(SpeedProfile::Table(points))
}

/// Piecewise-linear interpolation through `(t, y)` points, held outside.
pub fn interpolate(points: &[(f64, f64)], t: f64) -> f64 {
    match points {
        [] => 0.0,
        [(t0, y0), ..] if t <= *t0 => *y0,
        _ => {
            for w in points.windows(2) {
                let ((ta, ya), (tb, yb)) = (w[0], w[1]);
                if t <= tb {
                    let u = if tb > ta { (t - ta) / (tb - ta) } else { 1.0 };
                    return ya + u * (yb - ya);
                }
            }
            points[points.len() - 1].1
        }
    }
}

impl Default for SpeedController {
    fn default() -> Self {
        Self {
            kp: 1.0,
            ki: 0.1,
            layout: DriveLayout::AllWheel,
            integral: 0.0,
            released: false,
        }
    }
}

/// Per-wheel motor commands `u_i` and brake torques [N·m].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelTorques {
    /// Motor commands (the motor applies `k·u`).
    pub motor: [f64; 4],
    /// Brake torque magnitudes [N·m].
    pub brake: [f64; 4],
}

impl SpeedController {
    /// Torques for the profile at time `t` and speed `vx`, advancing the
    /// integrator by `dt` `[s]`.
    pub fn update(
        &mut self,
        p: &VehicleParams,
        profile: &SpeedProfile,
        t: f64,
        vx: f64,
        dt: f64,
    ) -> WheelTorques {
        match *profile {
            SpeedProfile::Coast => WheelTorques::default(),
            SpeedProfile::Torque(total) => WheelTorques {
                motor: [total / (4.0 * p.motor.gain); 4],
                brake: [0.0; 4],
            },
            SpeedProfile::Force {
                ref points,
                cutoff_speed,
            } => {
                if vx < cutoff_speed {
                    self.released = true;
                }
                let f = if self.released {
                    0.0
                } else {
                    interpolate(points, t)
                };
                WheelTorques {
                    motor: [f * p.re / (4.0 * p.motor.gain); 4],
                    brake: [0.0; 4],
                }
            }
            SpeedProfile::Brake { t0, torque } => WheelTorques {
                motor: [0.0; 4],
                brake: if t >= t0 { [torque; 4] } else { [0.0; 4] },
            },
            _ => {
                let v_ref = profile.v_ref(t).unwrap_or(vx);
                let err = v_ref - vx;
                let f_try = p.m * (self.kp * err + self.ki * (self.integral + err * dt));
                let (torques, saturated) = self.distribute(p, f_try);
                // Anti-windup: integrate only while the actuators can follow.
                if !saturated {
                    self.integral += err * dt;
                }
                torques
            }
        }
    }

    /// Splits a total longitudinal force `[N]` over the wheels; reports saturation.
    pub fn distribute(&self, p: &VehicleParams, force: f64) -> (WheelTorques, bool) {
        let mut out = WheelTorques::default();
        let driven: &[usize] = match self.layout {
            DriveLayout::AllWheel => &[0, 1, 2, 3],
            DriveLayout::Front => &[0, 1],
            DriveLayout::Rear => &[2, 3],
        };
        let torque = force * p.re;
        let saturated;
        if torque >= 0.0 {
            let per = torque / driven.len() as f64;
            let t = per.min(p.motor.t_max);
            saturated = per > p.motor.t_max;
            for &i in driven {
                out.motor[i] = t / p.motor.gain;
            }
        } else {
            let per = torque / 4.0;
            let regen = per.max(p.motor.t_min);
            let rest = -(torque - 4.0 * regen);
            let cap: f64 = (0..4).map(|i| p.brake_max(i)).sum();
            for i in 0..4 {
                out.motor[i] = regen / p.motor.gain;
                if cap > 0.0 {
                    out.brake[i] = rest * p.brake_max(i) / cap;
                }
            }
            saturated = rest > cap;
        }
        (out, saturated)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_and_random_profile() {
        let pts = [(0.0, 1.0), (2.0, 3.0)];
        assert_eq!(interpolate(&pts, -1.0), 1.0);
        assert_eq!(interpolate(&pts, 1.0), 2.0);
        assert_eq!(interpolate(&pts, 5.0), 3.0);
        let a = random_speed_profile(1.0, 10.0, 0.02, 200.0, 4).unwrap();
        assert_eq!(a, random_speed_profile(1.0, 10.0, 0.02, 200.0, 4).unwrap());
        let SpeedProfile::Table(p) = a else {
            panic!("table expected")
        };
        let (lo, hi) = p
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), q| (a.min(q.1), b.max(q.1)));
        assert!(lo >= 1.0 - 1e-9 && hi <= 10.0 + 1e-9 && hi - lo > 8.0);
        assert!(random_speed_profile(5.0, 1.0, 0.02, 10.0, 1).is_err());
    }
}
