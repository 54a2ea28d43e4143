//! A lossy, delaying channel for packets of any type.
//!
//! * **Sampling.** The sender samples at `t_k = k h_s` (at the first plant step
//!   with `t ≥ k h_s` when `h_s` is not a multiple of the plant step; the packet
//!   carries that step's time as its timestamp).
//! * **Delay.** Packet `k` arrives after `τ_k ∈ [τ_lo, τ_hi]`: constant,
//!   uniform, or shifted exponential truncated at its bound.
//! * **Dropouts.** Bernoulli with probability `p_drop`; after `N_max` consecutive
//!   drops the next packet is delivered (the bound chapter 6 assumes).
//! * **Receiver.** Keeps the newest packet by sample timestamp (late, older
//!   packets are discarded) and holds it (ZOH). The age of the data in use is
//!   `τ(t) = t − t_k*`, bounded by `τ_hi + N_max h_s + h_s` (+ one plant step
//!   when the sampling grid is not aligned with it).

use std::collections::VecDeque;

use crate::error::{check_nonneg, check_positive, check_range, VehicleError};
use crate::rng::{source, Stream};

/// Distribution of the per-packet delay `[s]`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum DelayModel {
    /// τ_k = τ.
    Constant(f64),
    /// τ_k ~ U[lo, hi].
    Uniform {
        /// Lower bound `[s]`.
        lo: f64,
        /// Upper bound `[s]`.
        hi: f64,
    },
    /// τ_k = shift + Exp(mean), truncated at `max`.
    ShiftedExponential {
        /// Shift `[s]`.
        shift: f64,
        /// Mean of the exponential part `[s]`.
        mean: f64,
        /// Upper bound `[s]`.
        max: f64,
    },
}

impl DelayModel {
    /// Upper bound τ_hi `[s]`.
    pub fn upper_bound(&self) -> f64 {
        match *self {
            DelayModel::Constant(t) => t,
            DelayModel::Uniform { hi, .. } => hi,
            DelayModel::ShiftedExponential { max, .. } => max,
        }
    }
}

/// Packet-loss process.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum DropoutModel {
    /// Every packet arrives.
    None,
    /// Each packet is lost with probability `p`; at most `max_consecutive`
    /// losses in a row (`usize::MAX` for no bound).
    Bernoulli {
        /// Loss probability.
        p: f64,
        /// Bound N_max on consecutive losses (in a file: omitted = no bound).
        #[serde(default = "unbounded", skip_serializing_if = "is_unbounded")]
        max_consecutive: usize,
    },
}

fn unbounded() -> usize {
    usize::MAX
}

fn is_unbounded(n: &usize) -> bool {
    *n == usize::MAX
}

/// Channel settings; `Default` is the chapter-6 set (h_s = 2.5 ms, 30 ms
/// constant delay, p_drop = 0.1, N_max = 4).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelConfig {
    /// Sampling period h_s `[s]`.
    pub period: f64,
    /// Delay model.
    pub delay: DelayModel,
    /// Dropout model.
    pub dropout: DropoutModel,
    /// Global seed of the delay and dropout streams.
    pub seed: u64,
}

impl Default for ChannelConfig {
    fn default() -> Self {
        Self {
            period: 2.5e-3,
            delay: DelayModel::Constant(0.030),
            dropout: DropoutModel::Bernoulli {
                p: 0.1,
                max_consecutive: 4,
            },
            seed: 1,
        }
    }
}

impl ChannelConfig {
    /// Checks the settings, naming the bad field.
    pub fn validate(&self) -> Result<(), VehicleError> {
        check_positive("channel.period", self.period)?;
        match self.delay {
            DelayModel::Constant(t) => {
                check_nonneg("channel.delay", t)?;
            }
            DelayModel::Uniform { lo, hi } => {
                check_nonneg("channel.delay.lo", lo)?;
                check_range("channel.delay.hi", hi, lo, f64::MAX, "must be >= lo")?;
            }
            DelayModel::ShiftedExponential { shift, mean, max } => {
                check_nonneg("channel.delay.shift", shift)?;
                check_positive("channel.delay.mean", mean)?;
                check_range(
                    "channel.delay.max",
                    max,
                    shift,
                    f64::MAX,
                    "must be >= shift",
                )?;
            }
        }
        if let DropoutModel::Bernoulli { p, .. } = self.dropout {
            check_range(
                "channel.dropout.p",
                p,
                0.0,
                1.0,
                "must be a probability in [0, 1]",
            )?;
        }
        Ok(())
    }

    /// Worst-case age of the data at the receiver, `τ_hi + (N_max + 1) h_s` `[s]`.
    pub fn age_bound(&self) -> f64 {
        let n = match self.dropout {
            DropoutModel::None => 0,
            DropoutModel::Bernoulli {
                max_consecutive, ..
            } => max_consecutive,
        };
        self.delay.upper_bound() + (n as f64 + 1.0) * self.period
    }
}

/// What the channel did so far.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ChannelStats {
    /// Packets sampled.
    pub sent: usize,
    /// Packets lost.
    pub dropped: usize,
    /// Longest run of consecutive losses.
    pub max_consecutive_drops: usize,
    /// Sum of the delays of the packets not lost `[s]`.
    pub delay_sum: f64,
    /// Largest age of the data in use seen at the receiver `[s]`.
    pub max_age: f64,
    /// Packets discarded at the receiver because a newer one was already held.
    pub out_of_order: usize,
}

impl ChannelStats {
    /// Measured loss rate.
    pub fn dropout_rate(&self) -> f64 {
        self.dropped as f64 / self.sent.max(1) as f64
    }
    /// Mean delay of the delivered packets `[s]`.
    pub fn mean_delay(&self) -> f64 {
        self.delay_sum / (self.sent - self.dropped).max(1) as f64
    }
}

#[derive(Clone, Debug)]
struct Packet<T> {
    sampled: f64,
    arrives: f64,
    value: T,
}

/// The channel; see the module documentation.
#[derive(Clone, Debug)]
pub struct Channel<T> {
    cfg: ChannelConfig,
    delay_rng: Stream,
    drop_rng: Stream,
    next_sample: f64,
    consecutive: usize,
    in_flight: VecDeque<Packet<T>>,
    held: Option<(f64, T)>,
    last_delay: f64,
    last_dropped: bool,
    stats: ChannelStats,
}

const EPS: f64 = 1e-9;

impl<T: Clone> Channel<T> {
    /// A channel with validated settings.
    pub fn new(cfg: ChannelConfig) -> Result<Self, VehicleError> {
        cfg.validate()?;
        Ok(Self {
            delay_rng: Stream::new(cfg.seed, source::NET_DELAY),
            drop_rng: Stream::new(cfg.seed, source::NET_DROP),
            cfg,
            next_sample: 0.0,
            consecutive: 0,
            in_flight: VecDeque::new(),
            held: None,
            last_delay: 0.0,
            last_dropped: false,
            stats: ChannelStats::default(),
        })
    }

    /// The settings.
    pub fn config(&self) -> &ChannelConfig {
        &self.cfg
    }

    /// Statistics so far.
    pub fn stats(&self) -> &ChannelStats {
        &self.stats
    }

    /// Delay drawn for the latest sampled packet `[s]`, and whether it was lost.
    pub fn last_packet(&self) -> (f64, bool) {
        (self.last_delay, self.last_dropped)
    }

    fn draw_delay(&mut self) -> f64 {
        match self.cfg.delay {
            DelayModel::Constant(t) => t,
            DelayModel::Uniform { lo, hi } => self.delay_rng.uniform(lo, hi),
            DelayModel::ShiftedExponential { shift, mean, max } => {
                let u = self.delay_rng.uniform(0.0, 1.0);
                (shift - mean * (1.0 - u).ln()).min(max)
            }
        }
    }

    /// Called at every plant step `t`: samples `value()` when a sampling
    /// instant is due. Returns whether a packet was sampled.
    pub fn offer(&mut self, t: f64, value: impl FnOnce() -> T) -> bool {
        if t + EPS < self.next_sample {
            return false;
        }
        while self.next_sample <= t + EPS {
            self.next_sample += self.cfg.period;
        }
        self.stats.sent += 1;
        let delay = self.draw_delay();
        let lost = match self.cfg.dropout {
            DropoutModel::None => false,
            DropoutModel::Bernoulli { p, max_consecutive } => {
                let draw = self.drop_rng.bernoulli(p);
                draw && self.consecutive < max_consecutive
            }
        };
        self.last_delay = delay;
        self.last_dropped = lost;
        if lost {
            self.consecutive += 1;
            self.stats.dropped += 1;
            self.stats.max_consecutive_drops =
                self.stats.max_consecutive_drops.max(self.consecutive);
        } else {
            self.consecutive = 0;
            self.stats.delay_sum += delay;
            self.in_flight.push_back(Packet {
                sampled: t,
                arrives: t + delay,
                value: value(),
            });
        }
        true
    }

    /// The newest delivered packet at time `t` and its age `t − t_k*` `[s]`
    /// (ZOH: the same packet until a newer one arrives); `None` before the first.
    pub fn receive(&mut self, t: f64) -> Option<(&T, f64)> {
        let mut k = 0;
        while k < self.in_flight.len() {
            if self.in_flight[k].arrives <= t + EPS {
                let p = self.in_flight.remove(k).expect("index checked");
                let newer = self.held.as_ref().is_none_or(|(ts, _)| p.sampled > *ts);
                if newer {
                    self.held = Some((p.sampled, p.value));
                } else {
                    self.stats.out_of_order += 1;
                }
            } else {
                k += 1;
            }
        }
        let (ts, v) = self.held.as_ref()?;
        let age = t - ts;
        if age > self.stats.max_age {
            self.stats.max_age = age;
        }
        Some((v, age))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drive(cfg: ChannelConfig, h: f64, t_end: f64) -> (Channel<f64>, Vec<f64>) {
        let mut ch = Channel::new(cfg).unwrap();
        let mut ages = Vec::new();
        for k in 0..(t_end / h).round() as usize {
            let t = k as f64 * h;
            ch.offer(t, || t);
            if let Some((v, age)) = ch.receive(t) {
                assert!((t - v - age).abs() < 1e-12);
                ages.push(age);
            }
        }
        (ch, ages)
    }

    /// V-08: no drops and constant delay give an age of exactly τ plus the
    /// sampling phase.
    #[test]
    fn constant_delay_age_is_delay_plus_phase() {
        let cfg = ChannelConfig {
            dropout: DropoutModel::None,
            ..Default::default()
        };
        let h = 0.5e-3;
        let (_, ages) = drive(cfg, h, 1.0);
        for a in &ages {
            assert!(*a >= 0.030 - 1e-9 && *a <= 0.030 + 2.5e-3 - h + 1e-9, "{a}");
        }
    }

    /// Delay, dropout rate and consecutive-drop bound match the configuration;
    /// the age never exceeds τ_hi + (N_max + 1) h_s; same seed, same trace.
    #[test]
    fn statistics_match_configuration() {
        let cfg = ChannelConfig {
            delay: DelayModel::Uniform { lo: 0.0, hi: 0.030 },
            dropout: DropoutModel::Bernoulli {
                p: 0.1,
                max_consecutive: 4,
            },
            ..Default::default()
        };
        let h = 0.5e-3;
        let (ch, ages) = drive(cfg.clone(), h, 200.0);
        let s = ch.stats();
        println!(
            "sent {}, dropout rate {:.4}, mean delay {:.5} s, max consecutive {}, max age {:.4} s (bound {:.4})",
            s.sent,
            s.dropout_rate(),
            s.mean_delay(),
            s.max_consecutive_drops,
            s.max_age,
            cfg.age_bound()
        );
        // Forced deliveries after 4 drops make the rate a bit below p: p(1 − p⁴…).
        assert!(
            (s.dropout_rate() - 0.1).abs() < 0.005,
            "{}",
            s.dropout_rate()
        );
        assert!((s.mean_delay() - 0.015).abs() < 2e-4);
        assert_eq!(s.max_consecutive_drops, 4);
        assert!(s.max_age <= cfg.age_bound() + 1e-9);
        assert!(
            s.out_of_order > 0,
            "uniform delays must reorder some packets"
        );
        let (_, again) = drive(cfg, h, 200.0);
        assert_eq!(ages, again);
    }

    #[test]
    fn bad_probability_is_named() {
        let cfg = ChannelConfig {
            dropout: DropoutModel::Bernoulli {
                p: 1.5,
                max_consecutive: 4,
            },
            ..Default::default()
        };
        let e = Channel::<f64>::new(cfg).unwrap_err().to_string();
        assert!(e.contains("channel.dropout.p") && e.contains("1.5"), "{e}");
    }
}
