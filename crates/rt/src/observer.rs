//! Gain-scheduled Luenberger observer step (Thm 1.5 form of `lpvev-lpv`,
//! sign convention `e = x − x̂`):
//!
//! ```text
//!   ŷ = C(η) x̂,      ν = y − ŷ   (innovation),
//!   Euler:     x̂⁺ = x̂ + h (A(η) x̂ + B(η) u + L(η) ν)
//!   Discrete:  x̂⁺ =      A_d(η) x̂ + B_d(η) u + L_d(η) ν
//! ```
//!
//! with `M(η) = Σⱼ ηⱼ Mⱼ` for every vertex matrix.  [`Form::Euler`] takes
//! the continuous-time vertex matrices of the design and integrates them
//! with explicit Euler (the spec's fixed step, `h ≤ 1 ms`);
//! [`Form::Discrete`] takes matrices already discretised by the caller
//! (e.g. exact ZOH per vertex, `A_d = e^{A h}`; note that blending ZOH
//! vertex matrices is itself an approximation of the ZOH of `A(η)`).
//!
//! **Errors leave the state unchanged.** A non-finite `η`, `u`, `y` (or
//! supplied gain) returns [`RtError::NonFinite`]; a non-finite `x̂⁺` from
//! finite inputs returns [`RtError::Overflow`].  So `x̂` stays finite forever.
//! `η` is used as given: take it from [`crate::weights`] (on the simplex).

use crate::blend::Mat;
use crate::error::RtError;
use crate::real::{all_finite, Real};

/// How the vertex matrices map `x̂` to `x̂⁺`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Form<R: Real> {
    /// Continuous-time `(Aⱼ, Bⱼ, Lⱼ)`, explicit Euler.
    Euler {
        /// The step `h > 0` (seconds).
        h: R,
    },
    /// Discrete-time `(A_dⱼ, B_dⱼ, L_dⱼ)` supplied by the caller.
    Discrete,
}

/// Vertex data of a polytopic observer with `NX` states, `NU` inputs,
/// `NY` outputs and `NV` vertices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObserverData<R: Real, const NX: usize, const NU: usize, const NY: usize, const NV: usize>
{
    /// `Aⱼ` (`NX × NX`).
    pub a: [Mat<R, NX, NX>; NV],
    /// `Bⱼ` (`NX × NU`).
    pub b: [Mat<R, NX, NU>; NV],
    /// `Cⱼ` (`NY × NX`); repeat one `C` for a constant output matrix.
    pub c: [Mat<R, NY, NX>; NV],
    /// `Lⱼ` (`NX × NY`), the vertex gains of the design.
    pub l: [Mat<R, NX, NY>; NV],
    /// Euler or discrete.
    pub form: Form<R>,
}

/// The observer: vertex data and the estimate `x̂`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observer<R: Real, const NX: usize, const NU: usize, const NY: usize, const NV: usize> {
    data: ObserverData<R, NX, NU, NY, NV>,
    x: [R; NX],
}

fn mats_finite<R: Real, const M: usize, const C: usize>(m: &[Mat<R, M, C>]) -> bool {
    m.iter().all(|g| g.iter().all(|r| all_finite(r)))
}

/// `acc += e · M v`.
#[inline(always)]
fn add_scaled_matvec<R: Real, const M: usize, const C: usize>(
    acc: &mut [R; M],
    e: R,
    m: &Mat<R, M, C>,
    v: &[R; C],
) {
    for (a, row) in acc.iter_mut().zip(m) {
        let mut s = R::ZERO;
        for (&mij, &vj) in row.iter().zip(v) {
            s += mij * vj;
        }
        *a += e * s;
    }
}

impl<R: Real, const NX: usize, const NU: usize, const NY: usize, const NV: usize>
    Observer<R, NX, NU, NY, NV>
{
    /// Errors ([`RtError::InvalidData`]) when a matrix entry or `x̂₀` is not
    /// finite, or `h` is not finite and positive.
    pub fn new(data: ObserverData<R, NX, NU, NY, NV>, x0: [R; NX]) -> Result<Self, RtError> {
        let ok = mats_finite(&data.a)
            && mats_finite(&data.b)
            && mats_finite(&data.c)
            && mats_finite(&data.l)
            && all_finite(&x0)
            && match data.form {
                Form::Euler { h } => h.is_finite() && h > R::ZERO,
                Form::Discrete => true,
            };
        if ok {
            Ok(Observer { data, x: x0 })
        } else {
            Err(RtError::InvalidData)
        }
    }

    /// The estimate `x̂`.
    pub fn state(&self) -> &[R; NX] {
        &self.x
    }

    /// Overwrites `x̂` ([`RtError::NonFinite`] and no change if not finite).
    pub fn set_state(&mut self, x: [R; NX]) -> Result<(), RtError> {
        if !all_finite(&x) {
            return Err(RtError::NonFinite);
        }
        self.x = x;
        Ok(())
    }

    /// The vertex data.
    pub fn data(&self) -> &ObserverData<R, NX, NU, NY, NV> {
        &self.data
    }

    /// `ŷ = C(η) x̂`.
    pub fn output(&self, eta: &[R; NV]) -> [R; NY] {
        let mut yh = [R::ZERO; NY];
        for (c, &e) in self.data.c.iter().zip(eta) {
            add_scaled_matvec(&mut yh, e, c, &self.x);
        }
        yh
    }

    /// One step with the blended gain `L(η) = Σ ηⱼ Lⱼ`; returns the
    /// innovation `ν = y − C(η) x̂` of the estimate *before* the step (the
    /// input of [`crate::detector`]).  Cost `NV·NX·(NX+NU+2NY)` multiply-adds.
    pub fn step(&mut self, eta: &[R; NV], u: &[R; NU], y: &[R; NY]) -> Result<[R; NY], RtError> {
        self.step_inner(eta, u, y, None)
    }

    /// One step with a gain supplied by the caller (e.g. `F(η)⁻¹ L̂(η)` from
    /// [`crate::blend::slack_gain`]) in place of `Σ ηⱼ Lⱼ`.
    pub fn step_with_gain(
        &mut self,
        eta: &[R; NV],
        gain: &Mat<R, NX, NY>,
        u: &[R; NU],
        y: &[R; NY],
    ) -> Result<[R; NY], RtError> {
        if !gain.iter().all(|r| all_finite(r)) {
            return Err(RtError::NonFinite);
        }
        self.step_inner(eta, u, y, Some(gain))
    }

    #[inline(always)]
    fn step_inner(
        &mut self,
        eta: &[R; NV],
        u: &[R; NU],
        y: &[R; NY],
        gain: Option<&Mat<R, NX, NY>>,
    ) -> Result<[R; NY], RtError> {
        if !(all_finite(eta) && all_finite(u) && all_finite(y)) {
            return Err(RtError::NonFinite);
        }
        let yh = self.output(eta);
        let mut nu = [R::ZERO; NY];
        for i in 0..NY {
            nu[i] = y[i] - yh[i];
        }
        let d = &self.data;
        let mut f = [R::ZERO; NX];
        for j in 0..NV {
            let e = eta[j];
            add_scaled_matvec(&mut f, e, &d.a[j], &self.x);
            add_scaled_matvec(&mut f, e, &d.b[j], u);
            if gain.is_none() {
                add_scaled_matvec(&mut f, e, &d.l[j], &nu);
            }
        }
        if let Some(g) = gain {
            add_scaled_matvec(&mut f, R::ONE, g, &nu);
        }
        let next = match d.form {
            Form::Euler { h } => {
                let mut n = self.x;
                for (ni, &fi) in n.iter_mut().zip(&f) {
                    *ni += h * fi;
                }
                n
            }
            Form::Discrete => f,
        };
        if !(all_finite(&next) && all_finite(&nu)) {
            return Err(RtError::Overflow);
        }
        self.x = next;
        Ok(nu)
    }
}
