//! Scheduling weights `η(θ)` from measured parameters — the online
//! counterpart of `lpvev-lpv`'s `SchedulingMap` (same formulas, same vertex
//! order), for the three maps an ECU needs:
//!
//! | type | θ | N | weights |
//! |---|---|---|---|
//! | [`BoxWeights`] | `θ ∈ ℝᵖ` | `2ᵖ` | multilinear, `SchedulingMap::Box` (docs/theory/ch1.md#box-weights) |
//! | [`InverseSpeedWeights`] | `vx` | 2 | `(1 − s, s)`, `SchedulingMap::InverseSpeed` (ch. 5 (5.18)–(5.19)) |
//! | [`ChordWeights`] | `vx` | 3 | `((1−s)², 2s(1−s), s²)`, `SchedulingMap::InverseSpeedTriangle` (ch. 3 (3.4)–(3.6)) |
//!
//! with `a = 1/v_max`, `b = 1/v_min`, `s = (1/vx − a)/(b − a) ∈ [0, 1]`.
//!
//! **Clipping.** A finite parameter outside its range is clipped to the
//! range first (`θⱼ ← min(max(θⱼ, θ̲ⱼ), θ̄ⱼ)`, `vx ← min(max(vx, v_min), v_max)`,
//! so a zero or negative speed gives the `v_min` weights), and the weights
//! are those of the clipped value: always `ηᵢ ≥ 0`, `Σ ηᵢ = 1` up to
//! rounding.  A non-finite parameter returns [`RtError::NonFinite`].

use crate::error::RtError;
use crate::real::Real;

/// Multilinear weights on the box `θ̲ ≤ θ ≤ θ̄` in `P` parameters, `N = 2ᴾ`
/// vertices: `ηᵢ = Πⱼ wⱼ^{bⱼ(i)}`, `wⱼ¹ = (θⱼ − θ̲ⱼ)/(θ̄ⱼ − θ̲ⱼ)`,
/// `wⱼ⁰ = 1 − wⱼ¹`, where bit `j` of the 0-based vertex index `i` is 1 at the
/// upper bound of `θⱼ` (vertex 0 = all lower bounds, vertex 1 = `θ₁` upper).
/// Cost `O(N)` multiplications (tensor product built one parameter at a time).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxWeights<R: Real, const P: usize, const N: usize> {
    lower: [R; P],
    upper: [R; P],
    inv_width: [R; P],
}

impl<R: Real, const P: usize, const N: usize> BoxWeights<R, P, N> {
    /// Errors ([`RtError::InvalidData`]) unless `N = 2ᴾ`, `P ≥ 1` and every
    /// range is finite with `lower < upper` and a finite width whose
    /// reciprocal is finite.
    pub fn new(lower: [R; P], upper: [R; P]) -> Result<Self, RtError> {
        if P == 0 || P >= usize::BITS as usize || N != 1usize << P {
            return Err(RtError::InvalidData);
        }
        let mut inv_width = [R::ZERO; P];
        for j in 0..P {
            let (lo, hi) = (lower[j], upper[j]);
            if !(lo.is_finite() && hi.is_finite() && hi > lo) {
                return Err(RtError::InvalidData);
            }
            let width = hi - lo;
            inv_width[j] = R::ONE / width;
            if !(width.is_finite() && inv_width[j].is_finite()) {
                return Err(RtError::InvalidData);
            }
        }
        Ok(BoxWeights {
            lower,
            upper,
            inv_width,
        })
    }

    /// The weights `η(θ)` of the clipped `θ` (see the module doc).
    pub fn weights(&self, theta: &[R; P]) -> Result<[R; N], RtError> {
        if !crate::real::all_finite(theta) {
            return Err(RtError::NonFinite);
        }
        let mut eta = [R::ZERO; N];
        eta[0] = R::ONE;
        // After parameter j, entries 0..2^{j+1} hold the weights of the first
        // j+1 parameters; entry i + 2^j takes the upper factor of θⱼ.
        let mut len = 1usize;
        for j in 0..P {
            let t = theta[j].clip(self.lower[j], self.upper[j]);
            let w1 = ((t - self.lower[j]) * self.inv_width[j]).clip(R::ZERO, R::ONE);
            let w0 = R::ONE - w1;
            for i in 0..len {
                let e = eta[i];
                eta[i] = e * w0;
                eta[i + len] = e * w1;
            }
            len <<= 1;
        }
        Ok(eta)
    }
}

/// The speed coordinate `s = (1/vx − a)/(b − a)` of the clipped speed.
#[derive(Clone, Copy, Debug, PartialEq)]
struct SpeedCoordinate<R: Real> {
    v_min: R,
    v_max: R,
    a: R,
    inv_ba: R,
}

impl<R: Real> SpeedCoordinate<R> {
    fn new(v_min: R, v_max: R) -> Result<Self, RtError> {
        if !(v_min.is_finite() && v_max.is_finite() && v_min > R::ZERO && v_max > v_min) {
            return Err(RtError::InvalidData);
        }
        let (a, b) = (R::ONE / v_max, R::ONE / v_min);
        let inv_ba = R::ONE / (b - a);
        if !(inv_ba.is_finite() && b.is_finite()) {
            return Err(RtError::InvalidData);
        }
        Ok(SpeedCoordinate {
            v_min,
            v_max,
            a,
            inv_ba,
        })
    }

    #[inline(always)]
    fn s(&self, vx: R) -> Result<R, RtError> {
        if !vx.is_finite() {
            return Err(RtError::NonFinite);
        }
        let v = vx.clip(self.v_min, self.v_max);
        Ok(((R::ONE / v - self.a) * self.inv_ba).clip(R::ZERO, R::ONE))
    }
}

/// Two vertices in `ρ = 1/vx`: `η = (1 − s, s)`, vertex 1 at `v_max`
/// (`SchedulingMap::InverseSpeed`); exact for models affine in `1/vx`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InverseSpeedWeights<R: Real>(SpeedCoordinate<R>);

impl<R: Real> InverseSpeedWeights<R> {
    /// Errors ([`RtError::InvalidData`]) unless `0 < v_min < v_max`, finite.
    pub fn new(v_min: R, v_max: R) -> Result<Self, RtError> {
        SpeedCoordinate::new(v_min, v_max).map(InverseSpeedWeights)
    }

    /// `η(vx)` of the clipped speed.
    pub fn weights(&self, vx: R) -> Result<[R; 2], RtError> {
        let s = self.0.s(vx)?;
        Ok([R::ONE - s, s])
    }
}

/// The chord polytope of chapter 3 in `(1/vx, 1/vx²)`: vertices `(a, a²)`,
/// `((a+b)/2, ab)`, `(b, b²)` with the Bernstein weights
/// `((1−s)², 2s(1−s), s²)` (`SchedulingMap::InverseSpeedTriangle`), exact
/// for models affine in `1/vx` and `1/vx²`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChordWeights<R: Real>(SpeedCoordinate<R>);

impl<R: Real> ChordWeights<R> {
    /// Errors ([`RtError::InvalidData`]) unless `0 < v_min < v_max`, finite.
    pub fn new(v_min: R, v_max: R) -> Result<Self, RtError> {
        SpeedCoordinate::new(v_min, v_max).map(ChordWeights)
    }

    /// `η(vx)` of the clipped speed.
    pub fn weights(&self, vx: R) -> Result<[R; 3], RtError> {
        let s = self.0.s(vx)?;
        let r = R::ONE - s;
        Ok([r * r, (s + s) * r, s * s])
    }
}
