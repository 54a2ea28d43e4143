//! The scheduling weights of the chapter-2 rectangle in `(1/vx, 1/vx²)`:
//! the online counterpart of `SchedulingMap::InverseSpeedRectangle` of
//! `lpvev-lpv` (module doc of [`super`], "Weights").

use crate::error::RtError;
use crate::real::Real;

/// The weights of the chapter-2 rectangle in `(1/vx, 1/vx²)` (see the
/// module doc), 4 vertices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RectangleWeights<R: Real> {
    v_min: R,
    v_max: R,
    a: R,
    b: R,
}

impl<R: Real> RectangleWeights<R> {
    /// Errors ([`RtError::InvalidData`]) unless `0 < v_min < v_max` are
    /// finite.
    pub fn new(v_min: R, v_max: R) -> Result<Self, RtError> {
        if !(v_min.is_finite() && v_max.is_finite() && v_min > R::ZERO && v_max > v_min) {
            return Err(RtError::InvalidData);
        }
        let (a, b) = (R::ONE / v_max, R::ONE / v_min);
        if !(b > a && (b * b).is_finite()) {
            return Err(RtError::InvalidData);
        }
        Ok(RectangleWeights { v_min, v_max, a, b })
    }

    /// `α̂(vx)` of the clipped `vx`; [`RtError::NonFinite`] for a non-finite
    /// `vx`.
    pub fn weights(&self, vx: R) -> Result<[R; 4], RtError> {
        if !vx.is_finite() {
            return Err(RtError::NonFinite);
        }
        let (a, b) = (self.a, self.b);
        let v = vx.clip(self.v_min, self.v_max);
        let s = ((R::ONE / v - a) / (b - a)).clip(R::ZERO, R::ONE);
        let rho1 = a + s * (b - a);
        let rho2 = rho1 * rho1;
        let w1 = (rho1 - a) / (b - a);
        let w2 = ((rho2 - a * a) / (b * b - a * a)).clip(R::ZERO, R::ONE);
        Ok([
            (R::ONE - w1) * (R::ONE - w2),
            w1 * (R::ONE - w2),
            (R::ONE - w1) * w2,
            w1 * w2,
        ])
    }
}
