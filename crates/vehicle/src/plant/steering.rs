//! Steering-actuator faults, scheduled by time.
//!
//! A fault acts from its start time on: `stuck` freezes δ at δ(t_f) (and δ̇ = 0
//! in mode D); `gain_loss(k)` gives `δ_cmd,eff = k δ_cmd`; `bias(b)` gives
//! `δ_cmd,eff = δ_cmd + b`; `complete_failure` sets the mode-D actuator torque
//! to 0 (chapter 5); `rate_limit(x)` adds a rate limit |δ̇| ≤ x. Chapter 4
//! injects `stuck` (case 1) or `gain_loss(0.95)` (case 2) at t_f = 58.3 s.

/// One kind of steering fault.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum SteeringFault {
    /// The road-wheel angle is frozen at its value when the fault starts.
    Stuck,
    /// Effectiveness loss: `δ_cmd,eff = k δ_cmd`.
    GainLoss(f64),
    /// Offset: `δ_cmd,eff = δ_cmd + b` `[rad]`.
    Bias(f64),
    /// The steering motor delivers no torque (mode D: τ_act = 0).
    CompleteFailure,
    /// Additional rate limit |δ̇| ≤ x [rad/s].
    RateLimit(f64),
}

/// A fault and the time it starts `[s]`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduledFault {
    /// Start time t_f `[s]`.
    pub at: f64,
    /// The fault.
    pub fault: SteeringFault,
}

/// The effect of all active faults on one step's steering inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SteeringCommand {
    /// Effective road-wheel command `[rad]`.
    pub delta_cmd: f64,
    /// Effective actuator torque [N·m].
    pub tau_act: f64,
    /// Whether δ is frozen.
    pub stuck: bool,
    /// Tightest extra rate limit [rad/s] (∞ if none).
    pub rate_limit: f64,
}

/// Applies the faults active at time `t` to the raw commands.
pub fn apply_faults(
    faults: &[ScheduledFault],
    t: f64,
    delta_cmd: f64,
    tau_act: f64,
) -> SteeringCommand {
    let mut c = SteeringCommand {
        delta_cmd,
        tau_act,
        stuck: false,
        rate_limit: f64::INFINITY,
    };
    for f in faults.iter().filter(|f| t >= f.at) {
        match f.fault {
            SteeringFault::Stuck => c.stuck = true,
            SteeringFault::GainLoss(k) => c.delta_cmd *= k,
            SteeringFault::Bias(b) => c.delta_cmd += b,
            SteeringFault::CompleteFailure => c.tau_act = 0.0,
            SteeringFault::RateLimit(x) => c.rate_limit = c.rate_limit.min(x.abs()),
        }
    }
    c
}
