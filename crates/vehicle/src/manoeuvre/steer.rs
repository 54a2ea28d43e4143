//! Open-loop steering profiles (docs/theory/simulator.md#manoeuvres), as data.  All angles are the
//! front road-wheel angle δ `[rad]`; a hand-wheel profile is divided by the
//! steering ratio once, at the input boundary ([`SteerProfile::from_hand_wheel`]).

use super::random_steer::RandomSteer;

/// A road-wheel steering angle as a function of time.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum SteerProfile {
    /// δ = 0.
    Straight,
    /// Ramp at `rate` [rad/s] from `t0` `[s]` to `amplitude` `[rad]`, then held (J-turn / step steer, docs/theory/simulator.md#manoeuvres).
    Step {
        /// Start `[s]`.
        t0: f64,
        /// Final angle `[rad]`.
        amplitude: f64,
        /// Ramp rate [rad/s] (∞ for an ideal step).
        rate: f64,
    },
    /// One sine period `A sin(2π(t − t0)/T)` for `t0 ≤ t ≤ t0 + T` (single lane change,
    /// docs/theory/simulator.md#manoeuvres).
    SineOnce {
        /// Start `[s]`.
        t0: f64,
        /// Amplitude `[rad]`.
        amplitude: f64,
        /// Period T `[s]`.
        period: f64,
    },
    /// `cycles` periods of `A sin(2π(t − t0)/T)` from `t0`, 0 outside.
    Sine {
        /// Start `[s]`.
        t0: f64,
        /// Amplitude `[rad]`.
        amplitude: f64,
        /// Period T `[s]`.
        period: f64,
        /// Number of periods.
        cycles: f64,
    },
    /// Sine with dwell (FMVSS 126, docs/theory/simulator.md#manoeuvres): `A sin(2πf(t − t0))`, held
    /// at −A for `dwell`
    /// from the second peak, then the last quarter-cycle back to 0.
    SineWithDwell {
        /// Beginning of steer `[s]`.
        t0: f64,
        /// Amplitude `[rad]` (sign gives the initial direction).
        amplitude: f64,
        /// Frequency `[Hz]` (0.7).
        frequency: f64,
        /// Dwell `[s]` (0.5).
        dwell: f64,
    },
    /// Band-limited random steering (docs/theory/simulator.md#manoeuvres).
    Random(RandomSteer),
}

impl SteerProfile {
    /// Road-wheel angle δ(t) `[rad]`.
    pub fn delta(&self, t: f64) -> f64 {
        use std::f64::consts::PI;
        match self {
            SteerProfile::Straight => 0.0,
            SteerProfile::Step {
                t0,
                amplitude,
                rate,
            } => {
                if t < *t0 {
                    0.0
                } else {
                    let ramp = rate.abs() * (t - t0);
                    amplitude.signum() * ramp.min(amplitude.abs())
                }
            }
            SteerProfile::SineOnce {
                t0,
                amplitude,
                period,
            } => {
                if t < *t0 || t > t0 + period {
                    0.0
                } else {
                    amplitude * (2.0 * PI * (t - t0) / period).sin()
                }
            }
            SteerProfile::Sine {
                t0,
                amplitude,
                period,
                cycles,
            } => {
                if t < *t0 || t > t0 + cycles * period {
                    0.0
                } else {
                    amplitude * (2.0 * PI * (t - t0) / period).sin()
                }
            }
            SteerProfile::SineWithDwell {
                t0,
                amplitude,
                frequency,
                dwell,
            } => {
                let tau = t - t0;
                let t_peak2 = 0.75 / frequency;
                if tau < 0.0 {
                    0.0
                } else if tau < t_peak2 {
                    amplitude * (2.0 * PI * frequency * tau).sin()
                } else if tau < t_peak2 + dwell {
                    -amplitude
                } else if tau < t_peak2 + dwell + 0.25 / frequency {
                    amplitude * (2.0 * PI * frequency * (tau - dwell)).sin()
                } else {
                    0.0
                }
            }
            SteerProfile::Random(r) => r.delta(t),
        }
    }

    /// Converts a profile stated in hand-wheel angle to road-wheel angle (÷ i_s).
    pub fn from_hand_wheel(self, steering_ratio: f64) -> Self {
        let k = 1.0 / steering_ratio;
        match self {
            SteerProfile::Step {
                t0,
                amplitude,
                rate,
            } => SteerProfile::Step {
                t0,
                amplitude: amplitude * k,
                rate: rate * k,
            },
            SteerProfile::SineOnce {
                t0,
                amplitude,
                period,
            } => SteerProfile::SineOnce {
                t0,
                amplitude: amplitude * k,
                period,
            },
            SteerProfile::Sine {
                t0,
                amplitude,
                period,
                cycles,
            } => SteerProfile::Sine {
                t0,
                amplitude: amplitude * k,
                period,
                cycles,
            },
            SteerProfile::SineWithDwell {
                t0,
                amplitude,
                frequency,
                dwell,
            } => SteerProfile::SineWithDwell {
                t0,
                amplitude: amplitude * k,
                frequency,
                dwell,
            },
            other => other,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_with_dwell_shape() {
        let p = SteerProfile::SineWithDwell {
            t0: 1.0,
            amplitude: 0.1,
            frequency: 0.7,
            dwell: 0.5,
        };
        assert!((p.delta(1.0 + 0.25 / 0.7) - 0.1).abs() < 1e-12);
        assert!((p.delta(1.0 + 0.75 / 0.7 + 0.3) + 0.1).abs() < 1e-12);
        // Continuous at the end of the dwell and back to 0 at COS.
        let t_end_dwell = 1.0 + 0.75 / 0.7 + 0.5;
        assert!((p.delta(t_end_dwell + 1e-9) + 0.1).abs() < 1e-6);
        let cos = t_end_dwell + 0.25 / 0.7;
        assert!(p.delta(cos - 1e-9).abs() < 1e-6 && p.delta(cos + 0.1) == 0.0);
    }

    #[test]
    fn step_ramps_and_holds() {
        let p = SteerProfile::Step {
            t0: 1.0,
            amplitude: -0.02,
            rate: 0.1,
        };
        assert_eq!(p.delta(0.5), 0.0);
        assert!((p.delta(1.1) + 0.01).abs() < 1e-12);
        assert!((p.delta(5.0) + 0.02).abs() < 1e-12);
    }
}
