//! Gain-scheduled static feedback with saturation:
//!
//! ```text
//!   u = sat( K(η) z ),   K(η) = Σⱼ ηⱼ Kⱼ,   satᵢ(v) = min(max(v, u̲ᵢ), ūᵢ),
//! ```
//!
//! with `z = x` (state feedback, Thms 1.3/1.4 of `lpvev-lpv`: `u = K(θ) x`),
//! `z = x̂` (observer-based, feed [`crate::observer::Observer::state`]) or
//! `z = y` (static output feedback) — the step is the same.  Use `±∞`
//! bounds for no saturation.  A non-finite `η` or `z` returns
//! [`RtError::NonFinite`]; an overflowing `K(η) z` returns
//! [`RtError::Overflow`] (it is not saturated: the caller decides the fallback).

use crate::blend::Mat;
use crate::error::RtError;
use crate::real::{all_finite, Real};

/// The output of one controller step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Control<R: Real, const NU: usize> {
    /// `u = sat(K(η) z)`.
    pub u: [R; NU],
    /// Whether any channel was clipped.
    pub saturated: bool,
}

/// `NV` vertex gains `Kⱼ` (`NU × NZ`) and per-channel bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Feedback<R: Real, const NU: usize, const NZ: usize, const NV: usize> {
    k: [Mat<R, NU, NZ>; NV],
    lower: [R; NU],
    upper: [R; NU],
}

impl<R: Real, const NU: usize, const NZ: usize, const NV: usize> Feedback<R, NU, NZ, NV> {
    /// Errors ([`RtError::InvalidData`]) for a non-finite gain entry, a NaN
    /// bound or `lower > upper`.
    pub fn new(k: [Mat<R, NU, NZ>; NV], lower: [R; NU], upper: [R; NU]) -> Result<Self, RtError> {
        let gains_ok = k.iter().all(|g| g.iter().all(|r| all_finite(r)));
        let bounds_ok = lower.iter().zip(&upper).all(|(&l, &u)| l <= u);
        if gains_ok && bounds_ok {
            Ok(Feedback { k, lower, upper })
        } else {
            Err(RtError::InvalidData)
        }
    }

    /// Unsaturated feedback (`±∞` bounds).
    pub fn unbounded(k: [Mat<R, NU, NZ>; NV]) -> Result<Self, RtError> {
        let inf = R::ONE / R::ZERO;
        Self::new(k, [-inf; NU], [inf; NU])
    }

    /// One step `u = sat(Σⱼ ηⱼ Kⱼ z)`, cost `NV·NU·NZ` multiply-adds.
    pub fn step(&self, eta: &[R; NV], z: &[R; NZ]) -> Result<Control<R, NU>, RtError> {
        if !(all_finite(eta) && all_finite(z)) {
            return Err(RtError::NonFinite);
        }
        let mut v = [R::ZERO; NU];
        for (g, &e) in self.k.iter().zip(eta) {
            for (vi, row) in v.iter_mut().zip(g) {
                let mut s = R::ZERO;
                for (&gij, &zj) in row.iter().zip(z) {
                    s += gij * zj;
                }
                *vi += e * s;
            }
        }
        if !all_finite(&v) {
            return Err(RtError::Overflow);
        }
        let mut saturated = false;
        let mut u = [R::ZERO; NU];
        for i in 0..NU {
            u[i] = v[i].clip(self.lower[i], self.upper[i]);
            saturated |= u[i] != v[i];
        }
        Ok(Control { u, saturated })
    }
}
