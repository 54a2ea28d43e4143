//! The `[[faults]]` tables: scheduled steering faults (stuck, gain loss,
//! bias, motor failure, extra rate limit), each with its start time and,
//! by kind, its value.

use lpvev_vehicle::plant::{ScheduledFault, SteeringFault};
use serde::{Deserialize, Serialize};

use super::super::quantity::{nonneg, Dim, Quantity};
use super::super::SpecError;

/// The kind of a steering fault.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultKind {
    /// Road-wheel angle frozen (no `value`).
    Stuck,
    /// Effectiveness loss, `value` = remaining gain in [0, 1].
    GainLoss,
    /// Offset of the command, `value` `[rad]` in [−1.2, 1.2].
    Bias,
    /// The steering motor delivers no torque (steering mode D; no `value`).
    #[serde(alias = "complete_failure")]
    Failure,
    /// Extra rate limit, `value` [rad/s] > 0.
    RateLimit,
}

/// One `[[faults]]` table.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// Start time `[s]`.
    pub at: Quantity,
    /// `stuck`, `gain_loss`, `bias`, `failure`, `rate_limit`.
    pub kind: FaultKind,
    /// The fault's number (see [`FaultKind`]); unit by kind.
    pub value: Option<Quantity>,
}

impl FaultSpec {
    pub(super) fn resolve(&self, i: usize) -> Result<ScheduledFault, SpecError> {
        let field = |name: &str| format!("faults[{i}].{name}");
        let at = nonneg(&self.at, &field("at"), Dim::Time)?;
        let value = |dim| -> Result<(f64, &Quantity), SpecError> {
            let q = self.value.as_ref().ok_or_else(|| {
                SpecError::field(
                    &field("value"),
                    "(missing)",
                    format!("{:?} needs a value", self.kind),
                )
            })?;
            Ok((q.si(&field("value"), dim)?, q))
        };
        let no_value = || -> Result<(), SpecError> {
            match &self.value {
                Some(q) => Err(SpecError::field(
                    &field("value"),
                    q.as_written(),
                    format!("{:?} takes no value", self.kind),
                )),
                None => Ok(()),
            }
        };
        let fault = match self.kind {
            FaultKind::Stuck => {
                no_value()?;
                SteeringFault::Stuck
            }
            FaultKind::Failure => {
                no_value()?;
                SteeringFault::CompleteFailure
            }
            FaultKind::GainLoss => {
                let (k, q) = value(Dim::Ratio)?;
                if !(0.0..=1.0).contains(&k) {
                    return Err(SpecError::field(
                        &field("value"),
                        q.as_written(),
                        "gain must lie in [0, 1]",
                    ));
                }
                SteeringFault::GainLoss(k)
            }
            FaultKind::Bias => SteeringFault::Bias(value(Dim::Angle)?.0),
            FaultKind::RateLimit => {
                let (r, q) = value(Dim::AngularRate)?;
                if r <= 0.0 {
                    return Err(SpecError::field(
                        &field("value"),
                        q.as_written(),
                        "must be > 0",
                    ));
                }
                SteeringFault::RateLimit(r)
            }
        };
        Ok(ScheduledFault { at, fault })
    }
}
