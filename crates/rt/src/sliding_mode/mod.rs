//! The chapter-2 sliding-mode H∞ observer (2.8) online, with the
//! discontinuous terms (2.16) — the fixed-size, allocation-free counterpart
//! of `lpvev-lpv`'s `sliding_mode_observer::online` (same formulas, same
//! order of operations where it matters, same step):
//!
//! ```text
//!   e_y = y − C x̂,   W = P⁻¹Cᵀ,   L(α̂) = F(α̂)⁻¹ L̂(α̂)               (2.30)
//!   φ₁ + φ₂ = κ W e_y,   κ = (c₁(α̂) + c₂(α̂) x̂ᵀx̂) / (2 e_yᵀe_y)       (2.16)
//!   c₁(α̂) = Σ α̂ᵢ c₁ᵢ,   c₁ᵢ = δ₂²/ψ₃ ‖P B₂ᵢ‖²,
//!   c₂(α̂) = Σ α̂ᵢ c₂ᵢ,   c₂ᵢ = ψ₁(1 + ψ₄) ζᵢ²,
//! ```
//!
//! The vertex constants `c₁ᵢ`, `c₂ᵢ` (a spectral norm each) are computed
//! offline and passed in; `c₁`, `c₂` are linear in `α̂`, so the blend is exact.
//!
//! **Switching** ([`Switching`]): [`Switching::DeadZone`] sets `κ = 0` while
//! `‖e_y‖ ≤ ε_y` (Remark 2.3); [`Switching::BoundaryLayer`] replaces
//! `e_yᵀe_y` by `max(e_yᵀe_y, ε_y²)`; [`Switching::Off`] keeps the Luenberger
//! part only.
//!
//! **Step** (step `h` fixed at construction): linearly implicit in the
//! injection, `x̂⁺ = x̂ + h(f(x̂) + κ W (y − C x̂⁺))` with
//! `f = A(α̂)x̂ + B₁(α̂)u + L(α̂)e_y`, i.e. `(I + hκWC) x̂⁺ = r + hκWy` with
//! `r = x̂ + h f`; stable for every `κ ≥ 0` (κ is of order
//! 10⁶–10⁸ 1/s for the EGV, explicit Euler would diverge), explicit Euler
//! when `κ = 0`.
//!
//! **Exact step for any interval** ([`SlidingModeObserver::step_exact`]),
//! the step of `replay` and `simulate`: the interval `h` is given at each
//! call (a log's row interval), `α̂` is frozen and `u`, `y` are held over
//! it.  The Luenberger part is discretised exactly (zero-order hold), then
//! the injection is taken implicitly over the interval (a splitting):
//!
//! ```text
//!   M = A(α̂) − L(α̂) C,   Φ = e^{M h},   Ψ = ∫₀ʰ e^{M s} ds,
//!   r = Φ x̂ + Ψ (B₁(α̂) u + L(α̂) y),
//!   (I + hκWC) x̂⁺ = r + hκWy    (solved as (I + hκCW) z = y − C r, x̂⁺ = r + hκW z)
//! ```
//!
//! with the dead-zone boundary logic below unchanged (`r` is the step
//! without injection).  *Stable for every `κ ≥ 0` and every `h > 0`:*
//! with frozen `α̂` and `κ` the map `x̂ ↦ x̂⁺` is affine with linear part
//! `T = (I + hκWC)⁻¹ Φ`.  In the norm `‖v‖_P = √(vᵀPv)` of the design's
//! `P ≻ 0`, `W = P⁻¹Cᵀ` gives
//! `P^{½}(I + hκP⁻¹CᵀC)P^{−½} = I + hκ P^{−½}CᵀC P^{−½} ⪰ I` (symmetric),
//! so `‖(I + hκWC)⁻¹‖_P ≤ 1`: the injection never increases the P-norm;
//! and `‖Φ‖_P ≤ e^{−μh} < 1` when `P M + Mᵀ P ≼ −2μP` (`μ > 0`, the
//! Lyapunov inequality of the frozen Luenberger part).  Hence
//! `‖T‖_P ≤ ‖Φ‖_P < 1` for every `κ ≥ 0` and `h > 0`; Euler's
//! `‖I + hM‖_P` exceeds 1 once `h` passes `2/|λ|` for the fastest pole.
//! As `h → 0`, `Φ = I + hM + O(h²)`, `Ψ = hI + O(h²)` and the step tends to
//! the Euler form above.
//!
//! *Deviation in the linear algebra, not in the step:* the offline code
//! factors the `n × n` matrix `I + hκWC`, whose rounding error grows like
//! `ε·hκ` (`hκ ≈ 4·10⁴` on the chapter-2 EGV design: the computed `x̂⁺ − r`
//! leaves the exact direction `W` by ≈ 9·10⁻¹²).  This block solves the
//! equivalent `NY × NY` system `(I + hκCW) z = y − C r`, `x̂⁺ = r + hκW z`
//! (`CW = CP⁻¹Cᵀ ≻ 0`, well conditioned for every `κ`): same `x̂⁺` in exact
//! arithmetic, ≈ 2·10⁻¹⁷ off `W` in f64, and usable in f32.  On a 4000-step
//! recording it reproduces the offline observer to ≤ 1e-12 (dead zone, off)
//! and ≈ 6·10⁻¹¹ (boundary layer, the offline rounding accumulated).
//!
//! In the dead-zone form the injection stops *on the dead-zone
//! boundary*: if the implicit step would end inside `‖e_y⁺‖ < ε_y` while the
//! step without injection ends outside, the result is the point between
//! the two where `‖e_y⁺‖ = ε_y` (smallest root `θ ∈ [0, 1]` of a quadratic;
//! `e_y` is affine in `θ`), as in the offline code.
//!
//! **Scheduled output map** ([`SlidingModeObserver::step_scheduled_output`],
//! [`SlidingModeObserver::step_exact_scheduled_output`]): with a measured
//! lateral acceleration `C` depends on the speed; the step then uses
//! `C(α̂) = Σ α̂ᵢ Cᵢ` and `W(α̂) = P⁻¹C(α̂)ᵀ` in place of the data's `C`, `W`
//! (docs/theory/ch2.md#measurements); the steering feedthrough is removed
//! from `y` first ([`crate::feedthrough`]).
//!
//! **Known inputs outside the model** ([`SlidingModeObserver::add_known_input`]):
//! a known part `w` of the disturbance `ω` (e.g. the yaw moment a feedback
//! applies, through `B₂`) is added after the step, `x̂ ← x̂ + h B(α̂) w`.
//!
//! **Weights** ([`RectangleWeights`]): the chapter-2 map
//! `SchedulingMap::InverseSpeedRectangle` of `lpvev-lpv`, multilinear in
//! `(ρ₁, ρ₂) = (1/vx, 1/vx²)` on the rectangle `[a, b] × [a², b²]`,
//! `a = 1/v_max`, `b = 1/v_min`, canonical vertex order
//! `(a, a²), (b, a²), (a, b²), (b, b²)`.
//!
//! **Saturation, clipping and errors — no panics on finite inputs.**
//! The measured `vx` is clipped to `[v_min, v_max]` (a zero or negative
//! speed gives the `v_min` weights) and `s` to `[0, 1]`, so `α̂ ≥ 0`,
//! `Σ α̂ᵢ = 1`.  A non-finite `α̂`, `u` or `y` returns [`RtError::NonFinite`];
//! a singular blended `F(α̂)` returns [`RtError::Singular`]; a `κ`, a matrix
//! or an `x̂⁺` that overflows returns [`RtError::Overflow`].  Every error
//! leaves `x̂` unchanged, so it stays finite forever.  `x̂` itself is not
//! saturated.

use crate::blend::{blend, solve, Mat};
use crate::error::RtError;
use crate::output_feedback::zoh;
use crate::real::{all_finite, Real};

mod rectangle;
mod scheduled;
mod switching;

pub use rectangle::RectangleWeights;
pub use switching::{Switching, SwitchingForm, UnknownSwitchingForm};

/// Vertex data of the observer: `NX` states, `NU` known inputs, `NY`
/// outputs, `NV` vertices (same order as the weights).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingModeData<
    R: Real,
    const NX: usize,
    const NU: usize,
    const NY: usize,
    const NV: usize,
> {
    /// `Aᵢ`.
    pub a: [Mat<R, NX, NX>; NV],
    /// `B₁ᵢ` (known input).
    pub b1: [Mat<R, NX, NU>; NV],
    /// Slack matrices `Fᵢ`.
    pub f: [Mat<R, NX, NX>; NV],
    /// `L̂ᵢ`.
    pub l_hat: [Mat<R, NX, NY>; NV],
    /// The constant output matrix `C`.
    pub c: Mat<R, NY, NX>,
    /// The Lyapunov matrix `P ≻ 0` (only `W = P⁻¹Cᵀ` is kept).
    pub p: Mat<R, NX, NX>,
    /// `c₁ᵢ = δ₂²/ψ₃ ‖P B₂ᵢ‖²` (≥ 0).
    pub c1: [R; NV],
    /// `c₂ᵢ = ψ₁(1 + ψ₄) ζᵢ²` (≥ 0).
    pub c2: [R; NV],
    /// The step `h > 0` (seconds).
    pub h: R,
    /// The switching form.
    pub switching: Switching<R>,
}

/// What one step used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoStep<R: Real, const NY: usize> {
    /// `e_y = y − C x̂` before the step.
    pub innovation: [R; NY],
    /// The switching gain `κ` (0 inside the dead zone).
    pub kappa: R,
}

/// The observer: its data, `W = P⁻¹Cᵀ` and the estimate `x̂`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingModeObserver<
    R: Real,
    const NX: usize,
    const NU: usize,
    const NY: usize,
    const NV: usize,
> {
    data: SlidingModeData<R, NX, NU, NY, NV>,
    w: Mat<R, NX, NY>,
    cw: Mat<R, NY, NY>,
    x: [R; NX],
}

fn finite<R: Real, const M: usize, const C: usize>(m: &Mat<R, M, C>) -> bool {
    m.iter().all(|r| all_finite(r))
}

fn matvec<R: Real, const M: usize, const C: usize>(m: &Mat<R, M, C>, v: &[R; C]) -> [R; M] {
    let mut out = [R::ZERO; M];
    for (o, row) in out.iter_mut().zip(m) {
        let mut s = R::ZERO;
        for (&mij, &vj) in row.iter().zip(v) {
            s += mij * vj;
        }
        *o = s;
    }
    out
}

/// `B(α̂) w` of a known input held over the exact step `h`:
/// [`RtError::InvalidData`] for an `h` that is not finite and positive,
/// [`RtError::NonFinite`] for a non-finite `α̂`, `B` or `w`,
/// [`RtError::Overflow`] for a non-finite product.
fn held_known_input<R: Real, const NX: usize, const NW: usize, const NV: usize>(
    alpha_hat: &[R; NV],
    h: R,
    b: &[Mat<R, NX, NW>; NV],
    w: &[R; NW],
) -> Result<[R; NX], RtError> {
    if !(h.is_finite() && h > R::ZERO) {
        return Err(RtError::InvalidData);
    }
    if !(all_finite(alpha_hat) && all_finite(w) && b.iter().all(finite)) {
        return Err(RtError::NonFinite);
    }
    let bw = matvec(&blend(b, alpha_hat), w);
    if !all_finite(&bw) {
        return Err(RtError::Overflow);
    }
    Ok(bw)
}

fn dot<R: Real, const N: usize>(a: &[R; N], b: &[R; N]) -> R {
    let mut s = R::ZERO;
    for i in 0..N {
        s += a[i] * b[i];
    }
    s
}

impl<R: Real, const NX: usize, const NU: usize, const NY: usize, const NV: usize>
    SlidingModeObserver<R, NX, NU, NY, NV>
{
    /// Errors ([`RtError::InvalidData`]) for non-finite data or `x̂₀`, a
    /// negative `c₁ᵢ`/`c₂ᵢ`, `h` or `ε_y` not finite and positive, or a
    /// singular `P`.
    pub fn new(data: SlidingModeData<R, NX, NU, NY, NV>, x0: [R; NX]) -> Result<Self, RtError> {
        let eps_ok = data.switching.is_valid();
        let ok = data.a.iter().all(finite)
            && data.b1.iter().all(finite)
            && data.f.iter().all(finite)
            && data.l_hat.iter().all(finite)
            && finite(&data.c)
            && finite(&data.p)
            && data
                .c1
                .iter()
                .chain(&data.c2)
                .all(|&c| c.is_finite() && c >= R::ZERO)
            && all_finite(&x0)
            && data.h.is_finite()
            && data.h > R::ZERO
            && eps_ok;
        if !ok {
            return Err(RtError::InvalidData);
        }
        let mut ct = [[R::ZERO; NY]; NX];
        for i in 0..NX {
            for j in 0..NY {
                ct[i][j] = data.c[j][i];
            }
        }
        let w = solve(&data.p, &ct).map_err(|_| RtError::InvalidData)?;
        let mut cw = [[R::ZERO; NY]; NY];
        for i in 0..NY {
            for j in 0..NY {
                let mut s = R::ZERO;
                for k in 0..NX {
                    s += data.c[i][k] * w[k][j];
                }
                cw[i][j] = s;
            }
        }
        if !finite(&cw) {
            return Err(RtError::InvalidData);
        }
        Ok(SlidingModeObserver { data, w, cw, x: x0 })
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

    /// The data.
    pub fn data(&self) -> &SlidingModeData<R, NX, NU, NY, NV> {
        &self.data
    }

    /// `W = P⁻¹Cᵀ`.
    pub fn injection_direction(&self) -> &Mat<R, NX, NY> {
        &self.w
    }

    /// One step with weights `α̂` (from the *measured* scheduling
    /// parameters), known input `u` and measurement `y`; see the module doc.
    pub fn step(
        &mut self,
        alpha_hat: &[R; NV],
        u: &[R; NU],
        y: &[R; NY],
    ) -> Result<SmoStep<R, NY>, RtError> {
        self.step_inner(alpha_hat, u, y, None)
    }

    /// One exact step over the interval `h > 0` (module doc, "Exact step
    /// for any interval"): the zero-order hold of the linear part with
    /// `α̂` frozen and `u`, `y` held, then the switching injection
    /// implicit over the interval; `data.h` is not used.  Errors as
    /// [`Self::step`], and [`RtError::InvalidData`] for an `h` that is not
    /// finite and positive.
    pub fn step_exact(
        &mut self,
        alpha_hat: &[R; NV],
        u: &[R; NU],
        y: &[R; NY],
        h: R,
    ) -> Result<SmoStep<R, NY>, RtError> {
        if !(h.is_finite() && h > R::ZERO) {
            return Err(RtError::InvalidData);
        }
        self.step_inner(alpha_hat, u, y, Some((h, [R::ZERO; NX])))
    }

    /// [`Self::step_exact`] with a *known* input `w` through `B(α̂)` (e.g.
    /// the known part of the disturbance `ω` of (2.8) through `B₂`) held
    /// over the interval like `u`: it enters the zero-order hold,
    /// `r = Φ x̂ + Ψ (B₁ u + L y + B w)`, instead of the explicit
    /// [`Self::add_known_input`] of the Euler form.  [`RtError::NonFinite`]
    /// for a non-finite `B` or `w`.
    pub fn step_exact_with_known_input<const NW: usize>(
        &mut self,
        alpha_hat: &[R; NV],
        u: &[R; NU],
        y: &[R; NY],
        h: R,
        b: &[Mat<R, NX, NW>; NV],
        w: &[R; NW],
    ) -> Result<SmoStep<R, NY>, RtError> {
        let bw = held_known_input(alpha_hat, h, b, w)?;
        self.step_inner(alpha_hat, u, y, Some((h, bw)))
    }

    /// The step; `exact`: `Some((h, B w))` for the zero-order hold of the
    /// linear part over `h` with the extra held input `B w`, `None` for
    /// the Euler form of `data.h`.
    fn step_inner(
        &mut self,
        alpha_hat: &[R; NV],
        u: &[R; NU],
        y: &[R; NY],
        exact: Option<(R, [R; NX])>,
    ) -> Result<SmoStep<R, NY>, RtError> {
        if !(all_finite(alpha_hat) && all_finite(u) && all_finite(y)) {
            return Err(RtError::NonFinite);
        }
        let d = &self.data;
        let h = match exact {
            Some((h, _)) => h,
            None => d.h,
        };
        let a = blend(&d.a, alpha_hat);
        let b1 = blend(&d.b1, alpha_hat);
        let l = solve(&blend(&d.f, alpha_hat), &blend(&d.l_hat, alpha_hat))?;
        let cx = matvec(&d.c, &self.x);
        let mut ey = [R::ZERO; NY];
        for i in 0..NY {
            ey[i] = y[i] - cx[i];
        }
        let bu = matvec(&b1, u);
        let rhs = match exact {
            None => self.euler_free(&a, &l, &ey, &bu, h),
            Some((_, bw)) => self.zoh_free(a, &l, y, &bu, &bw, h),
        };
        let n2 = dot(&ey, &ey);
        let mut c1 = R::ZERO;
        let mut c2 = R::ZERO;
        for i in 0..NV {
            c1 += alpha_hat[i] * d.c1[i];
            c2 += alpha_hat[i] * d.c2[i];
        }
        let c = c1 + c2 * dot(&self.x, &self.x);
        let kappa = d.switching.gain(c, n2);
        if !kappa.is_finite() {
            return Err(RtError::Overflow);
        }
        let next = if kappa > R::ZERO {
            self.inject(&rhs, y, h * kappa)?
        } else {
            rhs
        };
        if !(all_finite(&next) && all_finite(&ey)) {
            return Err(RtError::Overflow);
        }
        self.x = next;
        Ok(SmoStep {
            innovation: ey,
            kappa,
        })
    }

    /// The Euler step without injection, `r = x̂ + h (A x̂ + B₁ u + L e_y)`
    /// (`bu = B₁ u`).
    #[inline(always)]
    fn euler_free(
        &self,
        a: &Mat<R, NX, NX>,
        l: &Mat<R, NX, NY>,
        ey: &[R; NY],
        bu: &[R; NX],
        h: R,
    ) -> [R; NX] {
        let ax = matvec(a, &self.x);
        let le = matvec(l, ey);
        let mut rhs = [R::ZERO; NX];
        for i in 0..NX {
            let f0 = ax[i] + bu[i] + le[i];
            rhs[i] = self.x[i] + h * f0;
        }
        rhs
    }

    /// The exact step of the Luenberger part without injection,
    /// `r = Φ x̂ + Ψ (B₁u + L y + B w)`, `Φ = e^{(A − LC)h}`,
    /// `Ψ = ∫₀ʰ e^{(A − LC)s} ds` (`bu = B₁ u`, `bw = B w`).
    #[inline(always)]
    fn zoh_free(
        &self,
        a: Mat<R, NX, NX>,
        l: &Mat<R, NX, NY>,
        y: &[R; NY],
        bu: &[R; NX],
        bw: &[R; NX],
        h: R,
    ) -> [R; NX] {
        let c = &self.data.c;
        let mut m = a;
        for i in 0..NX {
            for j in 0..NX {
                let mut s = R::ZERO;
                for k in 0..NY {
                    s += l[i][k] * c[k][j];
                }
                m[i][j] -= s;
            }
        }
        let (phi, psi) = zoh(&m, h);
        let ly = matvec(l, y);
        let mut g = [R::ZERO; NX];
        for i in 0..NX {
            g[i] = bu[i] + ly[i] + bw[i];
        }
        let px = matvec(&phi, &self.x);
        let pg = matvec(&psi, &g);
        let mut rhs = [R::ZERO; NX];
        for i in 0..NX {
            rhs[i] = px[i] + pg[i];
        }
        rhs
    }

    /// The injection implicit over the step from the free step `rhs`,
    /// `hk = hκ > 0`: `(I + hκWC)x̂⁺ = r + hκWy`, solved as
    /// `x̂⁺ = r + hκW z`, `(I + hκCW) z = y − C r` (`CW = CP⁻¹Cᵀ ≻ 0`: well
    /// conditioned); in the dead-zone form stopped on the boundary.
    #[inline(always)]
    fn inject(&self, rhs: &[R; NX], y: &[R; NY], hk: R) -> Result<[R; NX], RtError> {
        let d = &self.data;
        let cr = matvec(&d.c, rhs);
        let mut m = [[R::ZERO; NY]; NY];
        let mut r = [[R::ZERO; 1]; NY];
        for i in 0..NY {
            for j in 0..NY {
                m[i][j] = hk * self.cw[i][j];
            }
            m[i][i] += R::ONE;
            r[i][0] = y[i] - cr[i];
        }
        let z = solve(&m, &r).map_err(|e| match e {
            RtError::NonFinite => RtError::Overflow,
            other => other,
        })?;
        let mut zv = [R::ZERO; NY];
        for i in 0..NY {
            zv[i] = hk * z[i][0];
        }
        let wz = matvec(&self.w, &zv);
        let mut implicit = [R::ZERO; NX];
        for i in 0..NX {
            implicit[i] = rhs[i] + wz[i];
        }
        Ok(match d.switching {
            Switching::DeadZone { eps_y } => stop_at_dead_zone(rhs, &implicit, &d.c, y, eps_y),
            _ => implicit,
        })
    }
}

impl<R: Real, const NX: usize, const NU: usize, const NY: usize, const NV: usize>
    SlidingModeObserver<R, NX, NU, NY, NV>
{
    /// Adds the effect `x̂ ← x̂ + h (Σ α̂ⱼ Bⱼ) w` of a *known* input `w` that
    /// the step does not model — e.g. the known part of the disturbance `ω`
    /// of (2.8) through `B₂` (a yaw moment a feedback applies) — with the
    /// step's `h`, explicitly like the model part of the step; call it
    /// after [`Self::step`] with the same `α̂`.  Errors
    /// ([`RtError::NonFinite`] for a non-finite `α̂`, `B` or `w`,
    /// [`RtError::Overflow`] for a non-finite result) leave `x̂` unchanged.
    pub fn add_known_input<const NW: usize>(
        &mut self,
        alpha_hat: &[R; NV],
        b: &[Mat<R, NX, NW>; NV],
        w: &[R; NW],
    ) -> Result<(), RtError> {
        if !(all_finite(alpha_hat) && all_finite(w) && b.iter().all(finite)) {
            return Err(RtError::NonFinite);
        }
        let bw = matvec(&blend(b, alpha_hat), w);
        let mut next = self.x;
        for i in 0..NX {
            next[i] += self.data.h * bw[i];
        }
        if !all_finite(&next) {
            return Err(RtError::Overflow);
        }
        self.x = next;
        Ok(())
    }
}

/// The point between `free` (no injection) and `implicit` where
/// `‖y − C x̂‖ = ε_y`, or `free` / `implicit` when the boundary is not
/// crossed (module doc).
fn stop_at_dead_zone<R: Real, const NX: usize, const NY: usize>(
    free: &[R; NX],
    implicit: &[R; NX],
    c: &Mat<R, NY, NX>,
    y: &[R; NY],
    eps_y: R,
) -> [R; NX] {
    let cf = matvec(c, free);
    let ci = matvec(c, implicit);
    let mut e0 = [R::ZERO; NY];
    let mut e1 = [R::ZERO; NY];
    for i in 0..NY {
        e0[i] = y[i] - cf[i];
        e1[i] = y[i] - ci[i];
    }
    let eps2 = eps_y * eps_y;
    if dot(&e0, &e0) <= eps2 {
        return *free;
    }
    if dot(&e1, &e1) >= eps2 {
        return *implicit;
    }
    let mut dd = [R::ZERO; NY];
    for i in 0..NY {
        dd[i] = e1[i] - e0[i];
    }
    let a = dot(&dd, &dd);
    let b = dot(&e0, &dd);
    let c0 = dot(&e0, &e0) - eps2;
    let disc = b * b - a * c0;
    let disc = if disc > R::ZERO { disc } else { R::ZERO };
    let theta = if a > R::ZERO {
        ((-b - disc.sqrt()) / a).clip(R::ZERO, R::ONE)
    } else {
        R::ONE
    };
    let mut out = [R::ZERO; NX];
    for i in 0..NX {
        out[i] = free[i] + theta * (implicit[i] - free[i]);
    }
    out
}

#[cfg(test)]
mod tests;
