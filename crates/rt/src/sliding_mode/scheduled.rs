//! The sliding-mode step with a scheduled output map `C(α̂) = Σ α̂ᵢ Cᵢ`
//! (a measurement set with the lateral acceleration,
//! docs/theory/ch2.md#measurements): `W(α̂) = P⁻¹C(α̂)ᵀ` per step, otherwise
//! the step of the module doc.  The known-input feedthrough `D(α̂)u` is
//! removed from `y` by the caller ([`crate::feedthrough`]).

use super::{matvec, SlidingModeObserver, SmoStep};
use crate::blend::{blend, solve, Mat};
use crate::error::RtError;
use crate::real::{all_finite, Real};

impl<R: Real, const NX: usize, const NU: usize, const NY: usize, const NV: usize>
    SlidingModeObserver<R, NX, NU, NY, NV>
{
    /// [`Self::step`] (the Euler form of `data.h`) with the output map
    /// `C(α̂) = Σ α̂ᵢ cᵢ` (see [`Self::step_exact_scheduled_output`]).
    pub fn step_scheduled_output(
        &mut self,
        alpha_hat: &[R; NV],
        c: &[Mat<R, NY, NX>; NV],
        u: &[R; NU],
        y: &[R; NY],
    ) -> Result<SmoStep<R, NY>, RtError> {
        self.scheduled(alpha_hat, c, u, y, None)
    }

    /// [`Self::step_exact`] with the output map `C(α̂) = Σ α̂ᵢ cᵢ` in place of
    /// the data's constant `C`: the innovation `e_y = y − C(α̂)x̂`, the
    /// zero-order hold of `A(α̂) − L(α̂)C(α̂)` and the injection along
    /// `W(α̂) = P⁻¹C(α̂)ᵀ`.  Errors as [`Self::step_exact`];
    /// [`RtError::NonFinite`] for a non-finite `cᵢ`, [`RtError::Singular`]
    /// when `P` cannot be solved with.  Cost: the step plus one `NX × NX`
    /// solve.
    pub fn step_exact_scheduled_output(
        &mut self,
        alpha_hat: &[R; NV],
        c: &[Mat<R, NY, NX>; NV],
        u: &[R; NU],
        y: &[R; NY],
        h: R,
    ) -> Result<SmoStep<R, NY>, RtError> {
        if !(h.is_finite() && h > R::ZERO) {
            return Err(RtError::InvalidData);
        }
        self.scheduled(alpha_hat, c, u, y, Some((h, [R::ZERO; NX])))
    }

    /// [`Self::step_exact_scheduled_output`] with a *known* input `w`
    /// through `B(α̂)` held over the interval, as
    /// [`Self::step_exact_with_known_input`] has it.  Errors as both.
    #[allow(clippy::too_many_arguments)]
    pub fn step_exact_scheduled_output_with_known_input<const NW: usize>(
        &mut self,
        alpha_hat: &[R; NV],
        c: &[Mat<R, NY, NX>; NV],
        u: &[R; NU],
        y: &[R; NY],
        h: R,
        b: &[Mat<R, NX, NW>; NV],
        w: &[R; NW],
    ) -> Result<SmoStep<R, NY>, RtError> {
        let bw = super::held_known_input(alpha_hat, h, b, w)?;
        self.scheduled(alpha_hat, c, u, y, Some((h, bw)))
    }

    fn scheduled(
        &mut self,
        alpha_hat: &[R; NV],
        c: &[Mat<R, NY, NX>; NV],
        u: &[R; NU],
        y: &[R; NY],
        exact: Option<(R, [R; NX])>,
    ) -> Result<SmoStep<R, NY>, RtError> {
        if !(all_finite(alpha_hat) && c.iter().all(|m| m.iter().all(|r| all_finite(r)))) {
            return Err(RtError::NonFinite);
        }
        let cb = blend(c, alpha_hat);
        let mut ct = [[R::ZERO; NY]; NX];
        for i in 0..NX {
            for j in 0..NY {
                ct[i][j] = cb[j][i];
            }
        }
        let w = solve(&self.data.p, &ct)?;
        let mut cw = [[R::ZERO; NY]; NY];
        for i in 0..NY {
            let cwi = matvec(&w_t(&w), &cb[i]);
            cw[i] = cwi;
        }
        if !cw.iter().all(|r| all_finite(r)) {
            return Err(RtError::Overflow);
        }
        // The constant-`C` step with `C`, `W`, `CW` replaced for this step
        // (the data are `Copy` arrays; restored whatever the outcome).
        let saved = (self.data.c, self.w, self.cw);
        self.data.c = cb;
        self.w = w;
        self.cw = cw;
        let step = self.step_inner(alpha_hat, u, y, exact);
        (self.data.c, self.w, self.cw) = saved;
        step
    }
}

/// `Wᵀ` (so that row `i` of `C W` is `Wᵀ cᵢ`).
fn w_t<R: Real, const NX: usize, const NY: usize>(w: &Mat<R, NX, NY>) -> Mat<R, NY, NX> {
    let mut t = [[R::ZERO; NX]; NY];
    for i in 0..NX {
        for j in 0..NY {
            t[j][i] = w[i][j];
        }
    }
    t
}
