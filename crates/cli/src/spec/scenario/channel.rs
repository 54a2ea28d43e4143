//! The `[channel]` table: the networked channel between the sensors and
//! the designed block (sampling period, delay model, Bernoulli packet loss
//! with a bound on consecutive losses), with a campaign's delay bound.

use lpvev_vehicle::network::{ChannelConfig, DelayModel, DropoutModel};
use serde::{Deserialize, Serialize};

use super::super::quantity::{nonneg, positive, Dim, Quantity};
use super::super::SpecError;
use super::vehicle_error;

/// The delay model of a channel.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum DelaySpec {
    /// τ_k = `delay`.
    Constant {
        /// Delay `[s]`.
        delay: Quantity,
    },
    /// τ_k uniform on [`min`, `max`].
    Uniform {
        /// Lower bound `[s]`.
        min: Quantity,
        /// Upper bound τ_hi `[s]`.
        max: Quantity,
    },
    /// τ_k = `shift` + Exp(`mean`), truncated at `max`.
    ShiftedExponential {
        /// Shift `[s]`.
        shift: Quantity,
        /// Mean of the exponential part `[s]`.
        mean: Quantity,
        /// Upper bound τ_hi `[s]`.
        max: Quantity,
    },
}

/// `delay = "30 ms"` (constant) or a `{ kind = …, … }` table.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum DelayField {
    /// A constant delay `[s]`.
    Constant(Quantity),
    /// A delay model.
    Model(DelaySpec),
}

/// `max_consecutive = 4` or `"unbounded"`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(untagged)]
pub enum Consecutive {
    /// At most this many losses in a row.
    Count(u64),
    /// `"unbounded"`.
    Word(String),
}

/// `[channel]`: sensor → designed block network.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelSpec {
    /// Sampling period `[s]` (default 2.5 ms).
    pub period: Option<Quantity>,
    /// Delay (default constant 30 ms).
    pub delay: Option<DelayField>,
    /// Bernoulli packet-loss probability in [0, 1) (default 0).
    pub dropout: Option<f64>,
    /// Bound on consecutive losses, or `"unbounded"` (default 4).
    pub max_consecutive: Option<Consecutive>,
    /// Seed of the channel streams (default 1).
    pub seed: Option<u64>,
}

impl ChannelSpec {
    /// The channel; `delay_bound` (a campaign's delay axis) replaces the
    /// upper bound τ_hi of the delay model.
    pub fn resolve(&self, delay_bound: Option<f64>) -> Result<ChannelConfig, SpecError> {
        let period = match &self.period {
            Some(q) => positive(q, "channel.period", Dim::Time)?,
            None => 2.5e-3,
        };
        let t = |q: &Quantity, n: &str| nonneg(q, &format!("channel.delay.{n}"), Dim::Time);
        let mut delay = match &self.delay {
            None => DelayModel::Constant(0.030),
            Some(DelayField::Constant(q)) => {
                DelayModel::Constant(nonneg(q, "channel.delay", Dim::Time)?)
            }
            Some(DelayField::Model(DelaySpec::Constant { delay })) => {
                DelayModel::Constant(t(delay, "delay")?)
            }
            Some(DelayField::Model(DelaySpec::Uniform { min, max })) => DelayModel::Uniform {
                lo: t(min, "min")?,
                hi: t(max, "max")?,
            },
            Some(DelayField::Model(DelaySpec::ShiftedExponential { shift, mean, max })) => {
                DelayModel::ShiftedExponential {
                    shift: t(shift, "shift")?,
                    mean: positive(mean, "channel.delay.mean", Dim::Time)?,
                    max: t(max, "max")?,
                }
            }
        };
        if let Some(b) = delay_bound {
            if !(b.is_finite() && b >= 0.0) {
                return Err(SpecError::field(
                    "sweep.delay",
                    format!("{b} s"),
                    "must be >= 0",
                ));
            }
            delay = match delay {
                DelayModel::Constant(_) => DelayModel::Constant(b),
                DelayModel::Uniform { lo, .. } => DelayModel::Uniform {
                    lo: lo.min(b),
                    hi: b,
                },
                DelayModel::ShiftedExponential { shift, mean, .. } => {
                    DelayModel::ShiftedExponential {
                        shift: shift.min(b),
                        mean,
                        max: b,
                    }
                }
            };
        }
        if delay.upper_bound() > 1.0 {
            return Err(SpecError::field(
                "channel.delay",
                format!("{} s", delay.upper_bound()),
                "delay bound must be at most 1 s",
            ));
        }
        let p = self.dropout.unwrap_or(0.0);
        if !(p.is_finite() && (0.0..1.0).contains(&p)) {
            return Err(SpecError::field(
                "channel.dropout",
                format!("{p}"),
                "must lie in [0, 1)",
            ));
        }
        let max_consecutive = match &self.max_consecutive {
            None => 4,
            Some(Consecutive::Count(n)) => usize::try_from(*n).unwrap_or(usize::MAX),
            Some(Consecutive::Word(w)) if w == "unbounded" => usize::MAX,
            Some(Consecutive::Word(w)) => {
                return Err(SpecError::field(
                    "channel.max_consecutive",
                    format!("\"{w}\""),
                    "a count or \"unbounded\"",
                ))
            }
        };
        let cfg = ChannelConfig {
            period,
            delay,
            dropout: if p > 0.0 {
                DropoutModel::Bernoulli { p, max_consecutive }
            } else {
                DropoutModel::None
            },
            seed: self.seed.unwrap_or(1),
        };
        cfg.validate().map_err(|e| vehicle_error("channel", e))?;
        Ok(cfg)
    }
}
