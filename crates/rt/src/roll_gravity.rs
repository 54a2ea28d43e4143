//! The roll-gravity correction of a body-fixed lateral accelerometer
//! (docs/theory/kinematic_blend.md#roll).
//!
//! On a rolling body the accelerometer reads `a_m = a_y cos φ + g sin φ`.
//! The roll angle is estimated from a measured roll rate `p_m` by a
//! second-order complementary filter whose low-frequency anchor is the
//! static roll of the reading, `φ_a = K a_m` (`K` the roll gradient per
//! unit of the reading, [`RollGravity::new`]):
//!
//! ```text
//!   φ̂̇ = p_m − b̂ + 2ω (φ_a − φ̂),      b̂̇ = −ω² (φ_a − φ̂),
//! ```
//!
//! so `φ̂ = s²/(s+ω)² · φ + (2ωs+ω²)/(s+ω)² · φ_a`: the integrated roll rate
//! above `ω`, the static roll below it, and a constant gyro bias `b` is
//! estimated (`b̂ → b`) and leaves no steady error.  The corrected
//! acceleration is `(a_m − g sin φ̂)/cos φ̂` ([`RollGravity::corrected`]).
//!
//! [`RollGravity::step`] is the exact zero-order-hold step (inputs held over
//! `h`): the equilibrium of the held inputs is `x* = (φ_a, p_m)`, the system
//! matrix `A = [[−2ω, −1], [ω², 0]]` has the double eigenvalue `−ω` and
//! `(A + ωI)² = 0`, so `x⁺ = x* + e^{−ωh}(I + (A + ωI)h)(x − x*)`.

use crate::error::RtError;
use crate::real::{all_finite, Real};

/// The roll estimate `φ̂` `[rad]`, the roll-rate gyro's bias estimate `b̂`
/// `[rad/s]`, the crossover `ω` `[1/s]`, the roll gradient `K`
/// `[rad per m/s²]` and gravity `g` `[m/s²]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RollGravity<R: Real> {
    crossover: R,
    gradient: R,
    g: R,
    roll: R,
    bias: R,
}

impl<R: Real> RollGravity<R> {
    /// A filter with crossover `ω > 0`, roll gradient `K` (per unit of the
    /// accelerometer's reading, finite; 0 anchors the roll at 0) and
    /// gravity `g > 0`, starting level (`φ̂ = 0`) with bias estimate
    /// `bias0`.  Errors: [`RtError::InvalidData`] for a non-finite or
    /// non-positive `ω` or `g` or a non-finite `K`, [`RtError::NonFinite`]
    /// for a non-finite `bias0`.
    pub fn new(crossover: R, gradient: R, g: R, bias0: R) -> Result<Self, RtError> {
        if !(all_finite(&[crossover, gradient, g]) && crossover > R::ZERO && g > R::ZERO) {
            return Err(RtError::InvalidData);
        }
        if !bias0.is_finite() {
            return Err(RtError::NonFinite);
        }
        Ok(RollGravity {
            crossover,
            gradient,
            g,
            roll: R::ZERO,
            bias: bias0,
        })
    }

    /// The crossover `ω` `[1/s]`.
    pub fn crossover(&self) -> R {
        self.crossover
    }

    /// The roll gradient `K` `[rad per m/s²]`.
    pub fn gradient(&self) -> R {
        self.gradient
    }

    /// The roll estimate `φ̂` `[rad]`, positive when the reading gains `g sin φ`.
    pub fn roll(&self) -> R {
        self.roll
    }

    /// The roll-rate gyro's bias estimate `b̂` `[rad/s]`.
    pub fn bias(&self) -> R {
        self.bias
    }

    /// One exact zero-order-hold step over `h > 0` with the accelerometer's
    /// reading `ay_m` `[m/s²]` and the measured roll rate `p_m` `[rad/s]`
    /// held; returns the new `φ̂`.  Errors: [`RtError::NonFinite`] for a
    /// non-finite input or `h ≤ 0`, [`RtError::Overflow`] for a non-finite
    /// result (the state is then unchanged).
    pub fn step(&mut self, ay_m: R, p_m: R, h: R) -> Result<R, RtError> {
        if !(all_finite(&[ay_m, p_m, h]) && h > R::ZERO) {
            return Err(RtError::NonFinite);
        }
        let w = self.crossover;
        let (roll_eq, bias_eq) = (self.gradient * ay_m, p_m);
        let (d_roll, d_bias) = (self.roll - roll_eq, self.bias - bias_eq);
        let e = (-(w * h)).exp();
        // (I + (A + ωI) h) with A + ωI = [[−ω, −1], [ω², ω]].
        let roll = roll_eq + e * ((R::ONE - w * h) * d_roll - h * d_bias);
        let bias = bias_eq + e * (w * w * h * d_roll + (R::ONE + w * h) * d_bias);
        if !(roll.is_finite() && bias.is_finite()) {
            return Err(RtError::Overflow);
        }
        self.roll = roll;
        self.bias = bias;
        Ok(roll)
    }

    /// The lateral acceleration `(ay_m − g sin φ̂)/cos φ̂` `[m/s²]` of the
    /// reading `ay_m` at the current roll estimate.  Errors:
    /// [`RtError::NonFinite`] for a non-finite `ay_m`.
    pub fn corrected(&self, ay_m: R) -> Result<R, RtError> {
        if !ay_m.is_finite() {
            return Err(RtError::NonFinite);
        }
        Ok((ay_m - self.g * self.roll.sin()) / self.roll.cos())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constructor_refuses_bad_data() {
        assert_eq!(
            RollGravity::new(0.0, 0.005, 9.81, 0.0),
            Err(RtError::InvalidData)
        );
        assert_eq!(
            RollGravity::new(1.0, f64::NAN, 9.81, 0.0),
            Err(RtError::InvalidData)
        );
        assert_eq!(
            RollGravity::new(1.0, 0.005, -9.81, 0.0),
            Err(RtError::InvalidData)
        );
        assert_eq!(
            RollGravity::new(1.0, 0.005, 9.81, f64::INFINITY),
            Err(RtError::NonFinite)
        );
    }

    /// The filter's equations integrated by RK4 with a small step: an
    /// independent solution of the same ODE.
    fn rk4(w: f64, k: f64, ay: f64, p: f64, x0: (f64, f64), t: f64) -> (f64, f64) {
        let f = |x: (f64, f64)| {
            let e = k * ay - x.0;
            (p - x.1 + 2.0 * w * e, -w * w * e)
        };
        let n = 20_000;
        let h = t / n as f64;
        let mut x = x0;
        for _ in 0..n {
            let k1 = f(x);
            let k2 = f((x.0 + 0.5 * h * k1.0, x.1 + 0.5 * h * k1.1));
            let k3 = f((x.0 + 0.5 * h * k2.0, x.1 + 0.5 * h * k2.1));
            let k4 = f((x.0 + h * k3.0, x.1 + h * k3.1));
            x.0 += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            x.1 += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        }
        x
    }

    #[test]
    fn step_is_the_exact_solution_of_the_filter() {
        let mut f = RollGravity::new(1.5, 0.006, 9.81, 0.001).unwrap();
        f.step(2.0, 0.03, 0.4).unwrap();
        let start = (f.roll(), f.bias());
        let mut one = f;
        one.step(-3.0, 0.05, 0.7).unwrap();
        let want = rk4(1.5, 0.006, -3.0, 0.05, start, 0.7);
        assert!((one.roll() - want.0).abs() < 1e-12);
        assert!((one.bias() - want.1).abs() < 1e-12);
        let mut ten = f;
        for _ in 0..10 {
            ten.step(-3.0, 0.05, 0.07).unwrap();
        }
        assert!((ten.roll() - one.roll()).abs() < 1e-14);
    }

    #[test]
    fn a_constant_gyro_bias_leaves_no_steady_error() {
        // Steady turn: the true roll K·a_m is constant, the gyro reads only
        // its bias; the estimate converges to the true roll and the bias.
        let (k, ay, b) = (0.006, 4.0, 0.004);
        let mut f = RollGravity::new(2.0, k, 9.81, 0.0).unwrap();
        for _ in 0..2000 {
            f.step(ay, b, 0.01).unwrap();
        }
        assert!((f.roll() - k * ay).abs() < 1e-12);
        assert!((f.bias() - b).abs() < 1e-12);
    }

    #[test]
    fn the_residual_roll_is_the_complementary_high_pass_leak() {
        // Zero reading (anchor 0) under a roll oscillation φ = A sin Ωt: the
        // error φ − φ̂ is φ through (2ωs + ω²)/(s + ω)², of amplitude
        // A ω √(4Ω² + ω²)/(Ω² + ω²) (hand-derived), and the corrected
        // reading g sin φ is left with g times it.
        let (w, g) = (0.5, 9.81);
        let mut f = RollGravity::new(w, 0.0, g, 0.0).unwrap();
        let (amp, om, h) = (0.02, 5.0, 1e-3);
        let mut worst: f64 = 0.0;
        for i in 0..40_000 {
            let t = i as f64 * h;
            let p = amp * om * (om * (t + 0.5 * h)).cos();
            f.step(0.0, p, h).unwrap();
            if t > 30.0 {
                let ay_m = g * (amp * (om * (t + h)).sin()).sin();
                worst = worst.max(f.corrected(ay_m).unwrap().abs());
            }
        }
        let leak = amp * w * (4.0 * om * om + w * w).sqrt() / (om * om + w * w);
        assert!(
            (worst / (g * leak) - 1.0).abs() < 0.02,
            "{worst} vs {}",
            g * leak
        );
    }

    #[test]
    fn a_failed_step_leaves_the_state() {
        let mut f = RollGravity::new(1.0, 0.005, 9.81, 0.0).unwrap();
        f.step(1.0, 0.01, 0.01).unwrap();
        let before = f;
        assert_eq!(f.step(f64::NAN, 0.0, 0.01), Err(RtError::NonFinite));
        assert_eq!(f.step(0.0, 0.0, 0.0), Err(RtError::NonFinite));
        assert_eq!(f.step(1e308, 1e308, 1e300), Err(RtError::Overflow));
        assert_eq!(f, before);
        assert_eq!(f.corrected(f64::INFINITY), Err(RtError::NonFinite));
    }
}
