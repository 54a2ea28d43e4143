//! The kinematic blend of a sideslip estimate
//! (docs/theory/kinematic_blend.md).
//!
//! The lateral velocity obeys the model-free kinematics
//! `v̇_y = a_y − v_x r` (rigid body, planar, the accelerometer at the
//! reference point); only its integration constant is unknown, and the
//! integration drifts with every sensor bias.  An observer of the
//! single-track model knows the constant but not the fast part (its tyre
//! law is wrong on a foreign car).  The blend keeps the kinematic part
//! above the crossover `k` and the observer's estimate `β̂ₐ` below it:
//!
//! ```text
//!   v̇_y = a_y − v_x r + k (v_x β̂ₐ − v_y),      β̂ = v_y / v_x,
//! ```
//!
//! a complementary filter, `v_y = k/(s+k)·(v_x β̂ₐ) + 1/(s+k)·(a_y − v_x r)`.
//! Its error obeys `ė = −k e + k v_x eₐ + n` (`eₐ` the observer's sideslip
//! error, `n` the kinematic channel's sensor error), so the `L₂` gains are
//! exactly 1 from `v_x eₐ` and `1/k` from `n`, both reached at `ω = 0`.
//!
//! [`KinematicBlend::step`] is the exact zero-order-hold step of these
//! equations over `h` (inputs held): with `φ = e^{−kh}`,
//! `v_y⁺ = φ v_y + (1 − φ)(v_x β̂ₐ + (a_y/s − v_x r)/k)`, `s` the
//! accelerometer's kinematic scale ([`KinematicBlend::with_scale`], 1 by
//! default: docs/theory/kinematic_blend.md#scale).  The speed is
//! clipped below at `v_min` (the kinematics mean nothing near standstill).

use crate::error::RtError;
use crate::real::{all_finite, Real};

/// The blend's state `v_y`, its crossover `k` `[1/s]` and the lowest speed
/// used `v_min` `[m/s]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KinematicBlend<R: Real> {
    crossover: R,
    v_min: R,
    scale: R,
    vy: R,
}

impl<R: Real> KinematicBlend<R> {
    /// A blend with crossover `k > 0` and speed floor `v_min > 0`, starting
    /// from the sideslip `beta0` at the speed `vx0`.  Errors:
    /// [`RtError::InvalidData`] for a non-finite or non-positive `k` or
    /// `v_min`, [`RtError::NonFinite`] for a non-finite `beta0` or `vx0`.
    pub fn new(crossover: R, v_min: R, beta0: R, vx0: R) -> Result<Self, RtError> {
        if !(all_finite(&[crossover, v_min]) && crossover > R::ZERO && v_min > R::ZERO) {
            return Err(RtError::InvalidData);
        }
        if !all_finite(&[beta0, vx0]) {
            return Err(RtError::NonFinite);
        }
        let vy = beta0 * Self::speed(vx0, v_min);
        if !vy.is_finite() {
            return Err(RtError::Overflow);
        }
        Ok(KinematicBlend {
            crossover,
            v_min,
            scale: R::ONE,
            vy,
        })
    }

    /// The blend with the accelerometer's kinematic scale `s > 0`
    /// (docs/theory/kinematic_blend.md#scale): the step integrates
    /// `a_y / s`.  The default is 1.  Errors: [`RtError::InvalidData`] for
    /// a non-finite or non-positive `s`.
    pub fn with_scale(mut self, scale: R) -> Result<Self, RtError> {
        if !(scale.is_finite() && scale > R::ZERO) {
            return Err(RtError::InvalidData);
        }
        self.scale = scale;
        Ok(self)
    }

    /// The accelerometer's kinematic scale `s` (1 unless set).
    pub fn scale(&self) -> R {
        self.scale
    }

    fn speed(vx: R, v_min: R) -> R {
        speed_floor(vx, v_min)
    }

    /// The crossover `k` `[1/s]`.
    pub fn crossover(&self) -> R {
        self.crossover
    }

    /// The blended lateral velocity `v_y` `[m/s]`.
    pub fn lateral_velocity(&self) -> R {
        self.vy
    }

    /// The blended sideslip `v_y / max(v_x, v_min)` at the speed `vx`.
    /// Errors: [`RtError::NonFinite`] for a non-finite `vx`,
    /// [`RtError::Overflow`] for a non-finite quotient (a tiny `v_min`).
    pub fn sideslip(&self, vx: R) -> Result<R, RtError> {
        sideslip_at(self.vy, vx, self.v_min)
    }

    /// One exact zero-order-hold step over `h > 0` with the observer's
    /// sideslip `beta_anchor`, the measured lateral acceleration `ay`
    /// `[m/s²]`, yaw rate `r` `[rad/s]` and speed `vx` `[m/s]` held;
    /// returns the new `v_y`.  Errors: [`RtError::NonFinite`] for a
    /// non-finite input or `h ≤ 0`, [`RtError::Overflow`] for a non-finite
    /// result (the state is then unchanged).
    pub fn step(&mut self, beta_anchor: R, ay: R, r: R, vx: R, h: R) -> Result<R, RtError> {
        if !(all_finite(&[beta_anchor, ay, r, vx, h]) && h > R::ZERO) {
            return Err(RtError::NonFinite);
        }
        let v = Self::speed(vx, self.v_min);
        let phi = (-(self.crossover * h)).exp();
        let target = v * beta_anchor + (ay / self.scale - v * r) / self.crossover;
        let vy = phi * self.vy + (R::ONE - phi) * target;
        if !vy.is_finite() {
            return Err(RtError::Overflow);
        }
        self.vy = vy;
        Ok(vy)
    }
}

/// `max(v_x, v_min)`: the speed the kinematics use.
pub(crate) fn speed_floor<R: Real>(vx: R, v_min: R) -> R {
    if vx > v_min {
        vx
    } else {
        v_min
    }
}

/// The sideslip `v_y / max(v_x, v_min)` of a lateral velocity.  Errors:
/// [`RtError::NonFinite`] for a non-finite `vx`, [`RtError::Overflow`] for
/// a non-finite quotient.
pub(crate) fn sideslip_at<R: Real>(vy: R, vx: R, v_min: R) -> Result<R, RtError> {
    if !vx.is_finite() {
        return Err(RtError::NonFinite);
    }
    let beta = vy / speed_floor(vx, v_min);
    if beta.is_finite() {
        Ok(beta)
    } else {
        Err(RtError::Overflow)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constructor_refuses_bad_data() {
        assert_eq!(
            KinematicBlend::new(0.0, 5.0, 0.0, 10.0),
            Err(RtError::InvalidData)
        );
        assert_eq!(
            KinematicBlend::new(2.0, -1.0, 0.0, 10.0),
            Err(RtError::InvalidData)
        );
        assert_eq!(
            KinematicBlend::new(f64::NAN, 5.0, 0.0, 10.0),
            Err(RtError::InvalidData)
        );
        assert_eq!(
            KinematicBlend::new(2.0, 5.0, f64::INFINITY, 10.0),
            Err(RtError::NonFinite)
        );
    }

    #[test]
    fn step_is_the_exact_solution_of_the_filter() {
        // Hand-derived: with held inputs, v_y(t) = T + (v_y0 − T) e^{−kt},
        // T = vx β_a + (a_y − vx r)/k; one step of h equals ten steps of h/10.
        let mut one = KinematicBlend::new(2.0, 5.0, 0.01, 20.0).unwrap();
        let mut ten = one;
        one.step(0.02, 1.5, 0.05, 20.0, 0.1).unwrap();
        for _ in 0..10 {
            ten.step(0.02, 1.5, 0.05, 20.0, 0.01).unwrap();
        }
        let t = 20.0 * 0.02 + (1.5 - 20.0 * 0.05) / 2.0;
        let want = t + (0.2 - t) * (-0.2f64).exp();
        assert!((one.lateral_velocity() - want).abs() < 1e-15);
        assert!((ten.lateral_velocity() - want).abs() < 1e-14);
    }

    #[test]
    fn a_failed_step_leaves_the_state() {
        let mut b = KinematicBlend::new(2.0, 5.0, 0.01, 20.0).unwrap();
        let before = b;
        assert_eq!(
            b.step(f64::NAN, 0.0, 0.0, 20.0, 0.01),
            Err(RtError::NonFinite)
        );
        assert_eq!(b.step(0.0, 0.0, 0.0, 20.0, 0.0), Err(RtError::NonFinite));
        assert_eq!(
            b.step(0.0, 1e308, -1e308, 1e308, 1e-3),
            Err(RtError::Overflow)
        );
        assert_eq!(b, before);
    }

    #[test]
    fn the_scale_divides_the_reading() {
        // A reading s·a_y with scale s integrates as a_y with scale 1.
        let mut a = KinematicBlend::new(2.0, 5.0, 0.01, 20.0).unwrap();
        let mut b = a.with_scale(1.25).unwrap();
        a.step(0.02, 1.2, 0.05, 20.0, 0.01).unwrap();
        b.step(0.02, 1.5, 0.05, 20.0, 0.01).unwrap();
        assert!((a.lateral_velocity() - b.lateral_velocity()).abs() < 1e-15);
        assert_eq!(a.with_scale(0.0), Err(RtError::InvalidData));
        assert_eq!(a.with_scale(f64::NAN), Err(RtError::InvalidData));
    }

    #[test]
    fn speed_is_floored_at_v_min() {
        let b = KinematicBlend::new(2.0_f32, 5.0, 0.1, 1.0).unwrap();
        assert_eq!(b.lateral_velocity(), 0.5);
        assert_eq!(b.sideslip(0.0), Ok(0.1));
        assert_eq!(b.sideslip(f32::NAN), Err(RtError::NonFinite));
    }
}
