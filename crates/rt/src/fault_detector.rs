//! The chapter-4 online fault detector: the scheduled residual generator
//! (4.16) with the residual evaluation (4.18) and the decision (4.20)
//! (`docs/theory/ch4.md`).
//!
//! The design (Corollary 4.1, `lpvev-lpv`'s `fault_detector`) gives, at
//! the four vertices of the box in `(ρ₁, ρ₂) = (1/vx, 1/vx²)`, the
//! nominal model `Āⱼ` (2×2), `B̄ⱼ` (2×1) and the slack-variable gain data
//! `G₂ⱼ` (2×2), `L̃ⱼ` (2×1).  Per sample, with the steering input `δ`, the
//! measured yaw rate `y` and the measured speed `v̂x`:
//!
//! 1. `v̂x` is clipped to `[v_min, v_max]`; the weights `α̂` are the
//!    bilinear box weights ([`BoxWeights`]) of `(1/v̂x, 1/v̂x²)`;
//! 2. `L(α̂) = G₂(α̂)⁻¹ L̃(α̂)` ([`slack_gain`]), `Ā(α̂)`, `B̄(α̂)` ([`blend`]);
//! 3. the residual `Rₑ = y − C_y x̂` (`C_y = [0 1]`: the yaw rate) goes into
//!    a growing-window mean-square [`Detector`]: `J_k = (1/k) Σ Rₑ²`, alarm
//!    when `k ≥ warm-up` and `J_k > J_th`;
//! 4. `x̂` is propagated over the step `h` with `δ`, `y` held (zero-order
//!    hold), exactly: with `A_L = Ā − L C_y`,
//!    `x̂⁺ = Φ x̂ + Ψ (B̄ δ + L y)`, `Φ = e^{A_L h}`, `Ψ = ∫₀ʰ e^{A_L s} ds`
//!    ([`zoh`]).  Explicit Euler would be unstable: the error poles reach
//!    about −1600 1/s.
//!
//! `h = 0` evaluates without propagating (e.g. the last sample of a log).
//! Errors leave the state unchanged.

use crate::blend::{blend, slack_gain, Mat};
use crate::detector::{Detector, Evaluation};
use crate::error::RtError;
use crate::output_feedback::zoh;
use crate::real::{all_finite, Real};
use crate::weights::BoxWeights;

/// The vertex data of a chapter-4 detector design, vertex order
/// `(a, a²), (b, a²), (a, b²), (b, b²)` with `a = 1/v_max`, `b = 1/v_min`
/// (the order of [`BoxWeights`] and of `lpvev-lpv`'s `SchedulingMap::Box`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaultDetectorData<R: Real> {
    /// Nominal state matrices `Āⱼ`.
    pub a: [Mat<R, 2, 2>; 4],
    /// Nominal input matrices `B̄ⱼ` (steering angle).
    pub b: [Mat<R, 2, 1>; 4],
    /// Slack variables `G₂ⱼ` of the gain `L = G₂⁻¹ L̃`.
    pub g2: [Mat<R, 2, 2>; 4],
    /// Gain numerators `L̃ⱼ`.
    pub l_tilde: [Mat<R, 2, 1>; 4],
    /// Design speed range `[v_min, v_max]` [m/s], `0 < v_min < v_max`.
    pub v_range: (R, R),
}

/// One detector output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaultSample<R: Real> {
    /// Residual `Rₑ = y − r̂` [rad/s].
    pub residual: R,
    /// Evaluation `J_k` [(rad/s)²].
    pub j: R,
    /// Decision (4.20).
    pub alarm: bool,
    /// Estimated yaw rate `r̂` before the step [rad/s].
    pub r_hat: R,
}

/// The detector state (`x̂ = [β̂ r̂]`, the evaluation window) and its data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaultDetector<R: Real> {
    weights: BoxWeights<R, 2, 4>,
    data: FaultDetectorData<R>,
    x: [R; 2],
    eval: Detector<R, 1, 1, 0>,
}

fn data_finite<R: Real>(d: &FaultDetectorData<R>) -> bool {
    d.a.iter()
        .chain(&d.g2)
        .all(|m| m.iter().all(|r| all_finite(r)))
        && d.b
            .iter()
            .chain(&d.l_tilde)
            .all(|m| m.iter().all(|r| all_finite(r)))
}

impl<R: Real> FaultDetector<R> {
    /// From the design data, the threshold `J_th` (`+∞`: never alarms) and
    /// the warm-up in samples.  Errors ([`RtError::InvalidData`]) for a
    /// non-finite entry, a speed range that is not `0 < v_min < v_max`
    /// (finite), or a negative or NaN threshold.
    pub fn new(
        data: FaultDetectorData<R>,
        threshold: R,
        warmup_samples: u64,
    ) -> Result<Self, RtError> {
        let (lo, hi) = data.v_range;
        if !(data_finite(&data) && lo.is_finite() && hi.is_finite() && lo > R::ZERO && hi > lo) {
            return Err(RtError::InvalidData);
        }
        let (ra, rb) = (R::ONE / hi, R::ONE / lo);
        let weights = BoxWeights::new([ra, ra * ra], [rb, rb * rb])?;
        let eval = Detector::new(
            [[R::ONE]],
            threshold,
            warmup_samples,
            Evaluation::MeanSquare,
        )?;
        Ok(FaultDetector {
            weights,
            data,
            x: [R::ZERO; 2],
            eval,
        })
    }

    /// The state estimate `x̂ = [β̂ r̂]`.
    pub fn state(&self) -> [R; 2] {
        self.x
    }

    /// Samples evaluated so far.
    pub fn count(&self) -> u64 {
        self.eval.count()
    }

    /// Back to `x̂ = 0` and an empty evaluation.
    pub fn reset(&mut self) {
        self.x = [R::ZERO; 2];
        self.eval.reset();
    }

    /// One sample: steering input `δ` `[rad]` (the actuator's response the
    /// detector compares with), measured yaw rate `y` [rad/s] and speed
    /// `v̂x` [m/s]; then `x̂` is propagated over `h ≥ 0` `[s]`.
    pub fn step(&mut self, delta: R, y: R, vx_hat: R, h: R) -> Result<FaultSample<R>, RtError> {
        if !(delta.is_finite() && y.is_finite() && vx_hat.is_finite() && h.is_finite()) {
            return Err(RtError::NonFinite);
        }
        if h < R::ZERO {
            return Err(RtError::InvalidData);
        }
        let d = &self.data;
        let v = vx_hat.clip(d.v_range.0, d.v_range.1);
        let alpha = self.weights.weights(&[R::ONE / v, R::ONE / (v * v)])?;
        let l = slack_gain(&d.g2, &d.l_tilde, &alpha)?;
        let a = blend(&d.a, &alpha);
        let b = blend(&d.b, &alpha);
        let r_hat = self.x[1];
        let mut eval = self.eval;
        let dec = eval.update(&[y - r_hat])?;
        let mut next = self.x;
        if h > R::ZERO {
            // Ā − L C_y with C_y = [0 1].
            let mut acl = a;
            acl[0][1] -= l[0][0];
            acl[1][1] -= l[1][0];
            let (phi, psi) = zoh(&acl, h);
            let f = [b[0][0] * delta + l[0][0] * y, b[1][0] * delta + l[1][0] * y];
            for (i, n) in next.iter_mut().enumerate() {
                *n = phi[i][0] * self.x[0]
                    + phi[i][1] * self.x[1]
                    + psi[i][0] * f[0]
                    + psi[i][1] * f[1];
            }
            if !all_finite(&next) {
                return Err(RtError::Overflow);
            }
        }
        self.eval = eval;
        self.x = next;
        Ok(FaultSample {
            residual: dec.residual[0],
            j: dec.j,
            alarm: dec.alarm,
            r_hat,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data() -> FaultDetectorData<f64> {
        let a = [[-50.0, -1.0], [10.0, -60.0]];
        FaultDetectorData {
            a: [a; 4],
            b: [[[20.0], [60.0]]; 4],
            g2: [[[1.0, 0.0], [0.0, 1.0]]; 4],
            l_tilde: [[[1.0], [40.0]]; 4],
            v_range: (1.0, 10.0),
        }
    }

    #[test]
    fn bad_inputs_leave_the_state_unchanged() {
        let mut d = FaultDetector::new(data(), 1.0, 0).unwrap();
        d.step(0.02, 0.1, 5.0, 0.01).unwrap();
        let before = d;
        assert_eq!(d.step(f64::NAN, 0.1, 5.0, 0.01), Err(RtError::NonFinite));
        assert_eq!(d.step(0.0, 0.1, 5.0, -1.0), Err(RtError::InvalidData));
        assert_eq!(d, before);
        assert_eq!(d.count(), 1);
        // h = 0 evaluates without propagating.
        let x = d.state();
        d.step(0.0, 0.1, 5.0, 0.0).unwrap();
        assert_eq!(d.state(), x);
        assert_eq!(d.count(), 2);
        d.reset();
        assert_eq!((d.state(), d.count()), ([0.0; 2], 0));
    }

    #[test]
    fn invalid_data_is_refused() {
        let mut bad = data();
        bad.g2[2][1][0] = f64::INFINITY;
        assert_eq!(FaultDetector::new(bad, 1.0, 0), Err(RtError::InvalidData));
        let mut bad = data();
        bad.v_range = (2.0, 2.0);
        assert_eq!(FaultDetector::new(bad, 1.0, 0), Err(RtError::InvalidData));
        assert_eq!(
            FaultDetector::new(data(), -1.0, 0),
            Err(RtError::InvalidData)
        );
    }
}
