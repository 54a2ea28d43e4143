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

/// How the discontinuous terms treat small residuals (Remark 2.3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Switching<R: Real> {
    /// `φ₁ = φ₂ = 0` while `‖e_y‖ ≤ ε_y` (the book).
    DeadZone {
        /// `ε_y > 0`, in the units of `y`.
        eps_y: R,
    },
    /// `e_yᵀe_y → max(e_yᵀe_y, ε_y²)` (continuous).
    BoundaryLayer {
        /// `ε_y > 0`.
        eps_y: R,
    },
    /// No switching terms.
    Off,
}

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
        let eps_ok = match data.switching {
            Switching::DeadZone { eps_y } | Switching::BoundaryLayer { eps_y } => {
                eps_y.is_finite() && eps_y > R::ZERO
            }
            Switching::Off => true,
        };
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
        let mut rhs = [R::ZERO; NX];
        match exact {
            None => {
                let ax = matvec(&a, &self.x);
                let le = matvec(&l, &ey);
                for i in 0..NX {
                    let f0 = ax[i] + bu[i] + le[i];
                    rhs[i] = self.x[i] + h * f0;
                }
            }
            Some((_, bw)) => {
                // r = Φ x̂ + Ψ (B₁u + L y + B w), Φ = e^{(A − LC)h}.
                let mut m = a;
                for i in 0..NX {
                    for j in 0..NX {
                        let mut s = R::ZERO;
                        for k in 0..NY {
                            s += l[i][k] * d.c[k][j];
                        }
                        m[i][j] -= s;
                    }
                }
                let (phi, psi) = zoh(&m, h);
                let ly = matvec(&l, y);
                let mut g = [R::ZERO; NX];
                for i in 0..NX {
                    g[i] = bu[i] + ly[i] + bw[i];
                }
                let px = matvec(&phi, &self.x);
                let pg = matvec(&psi, &g);
                for i in 0..NX {
                    rhs[i] = px[i] + pg[i];
                }
            }
        }
        let n2 = dot(&ey, &ey);
        let mut c1 = R::ZERO;
        let mut c2 = R::ZERO;
        for i in 0..NV {
            c1 += alpha_hat[i] * d.c1[i];
            c2 += alpha_hat[i] * d.c2[i];
        }
        let two = R::ONE + R::ONE;
        let c = c1 + c2 * dot(&self.x, &self.x);
        let kappa = match d.switching {
            Switching::Off => R::ZERO,
            Switching::DeadZone { eps_y } => {
                if n2.sqrt() > eps_y {
                    c / (two * n2)
                } else {
                    R::ZERO
                }
            }
            Switching::BoundaryLayer { eps_y } => {
                let den = if n2 > eps_y * eps_y {
                    n2
                } else {
                    eps_y * eps_y
                };
                c / (two * den)
            }
        };
        if !kappa.is_finite() {
            return Err(RtError::Overflow);
        }
        let next = if kappa > R::ZERO {
            let hk = h * kappa;
            // (I + hκWC)x̂⁺ = r + hκWy  ⇔  x̂⁺ = r + hκW z,
            // (I + hκCW) z = y − C r  (CW = CP⁻¹Cᵀ ≻ 0: well conditioned).
            let cr = matvec(&d.c, &rhs);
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
            match d.switching {
                Switching::DeadZone { eps_y } => stop_at_dead_zone(&rhs, &implicit, &d.c, y, eps_y),
                _ => implicit,
            }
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
mod tests {
    use super::*;

    /// A design-like observer whose frozen Luenberger part satisfies
    /// `P M + Mᵀ P = −2Q ≺ 0` by construction: `M = −P⁻¹Q` with a fast
    /// mode (`Q` up to 4·10⁴), `C = [0 1]`, `F = I`, `L̂ = L`, `A = M + L C`.
    fn data(
        switching: Switching<f64>,
        c1: f64,
    ) -> (SlidingModeData<f64, 2, 1, 1, 4>, [[f64; 2]; 2]) {
        let p = [[2.0, 0.3], [0.3, 1.0]];
        let q = [[40.0, 5.0], [5.0, 40_000.0]];
        let det = p[0][0] * p[1][1] - p[0][1] * p[1][0];
        let pinv = [
            [p[1][1] / det, -p[0][1] / det],
            [-p[1][0] / det, p[0][0] / det],
        ];
        let m: [[f64; 2]; 2] = core::array::from_fn(|i| {
            core::array::from_fn(|j| -(pinv[i][0] * q[0][j] + pinv[i][1] * q[1][j]))
        });
        let l = [[-500.0], [2000.0]];
        let c = [[0.0, 1.0]];
        let a: [[f64; 2]; 2] =
            core::array::from_fn(|i| core::array::from_fn(|j| m[i][j] + l[i][0] * c[0][j]));
        (
            SlidingModeData {
                a: [a; 4],
                b1: [[[3.0], [7.0]]; 4],
                f: [[[1.0, 0.0], [0.0, 1.0]]; 4],
                l_hat: [l; 4],
                c,
                p,
                c1: [c1; 4],
                c2: [0.0; 4],
                h: 1e-3,
                switching,
            },
            p,
        )
    }

    fn p_norm(p: &[[f64; 2]; 2], e: [f64; 2]) -> f64 {
        (e[0] * (p[0][0] * e[0] + p[0][1] * e[1]) + e[1] * (p[1][0] * e[0] + p[1][1] * e[1])).sqrt()
    }

    #[test]
    fn the_exact_step_contracts_the_p_norm_for_every_gain_and_interval() {
        // Truth derived in the module doc: with y = C x_eq, u held and
        // x_eq the model's equilibrium (A x_eq + B₁ u = 0), x_eq is a fixed
        // point and e = x̂ − x_eq obeys e⁺ = (I + hκWC)⁻¹ Φ e, so ‖e‖_P
        // never grows, for any κ ≥ 0 and h > 0.  Euler grows it at 10 ms.
        let alpha = [0.25; 4];
        let u = [0.02];
        for c1 in [0.0, 1e2, 1e6, 1e10] {
            let (d, p) = data(Switching::BoundaryLayer { eps_y: 1e-3 }, c1);
            let a = d.a[0];
            let bu = [d.b1[0][0][0] * u[0], d.b1[0][1][0] * u[0]];
            let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
            let xe = [
                -(a[1][1] * bu[0] - a[0][1] * bu[1]) / det,
                -(-a[1][0] * bu[0] + a[0][0] * bu[1]) / det,
            ];
            let y = [xe[1]];
            for h in [1e-5, 1e-3, 1e-2, 0.1, 1.0] {
                let mut o = SlidingModeObserver::new(d, [xe[0] + 0.3, xe[1] - 0.2]).unwrap();
                let mut prev = p_norm(&p, [0.3, -0.2]);
                for _ in 0..200 {
                    o.step_exact(&alpha, &u, &y, h).unwrap();
                    let x = o.state();
                    let now = p_norm(&p, [x[0] - xe[0], x[1] - xe[1]]);
                    assert!(
                        now <= prev * (1.0 + 1e-12) + 1e-15,
                        "c1 {c1} h {h}: {now} > {prev}"
                    );
                    prev = now;
                }
            }
            let mut euler = SlidingModeObserver::new(
                SlidingModeData { h: 1e-2, ..d },
                [xe[0] + 0.3, xe[1] - 0.2],
            )
            .unwrap();
            let grew = (0..50).any(|_| {
                euler.step(&alpha, &u, &y).is_err() || {
                    let x = euler.state();
                    p_norm(&p, [x[0] - xe[0], x[1] - xe[1]]) > 1.0
                }
            });
            assert!(
                grew || c1 >= 1e6,
                "Euler at 10 ms should not contract without a large κ (c1 {c1})"
            );
        }
    }

    #[test]
    fn without_switching_the_exact_step_is_the_zoh_luenberger_observer() {
        // Independent truth: the ZOH Luenberger step of crate::observer
        // with the same A, B₁, C and L = F⁻¹L̂ (= L̂ here), and B₂ w
        // entering like a column of B: the same held-input solution.
        let (d, _) = data(Switching::Off, 0.0);
        let b2 = [[[0.5], [-4.0]]; 4];
        let od = crate::observer::ObserverData {
            a: d.a,
            b: core::array::from_fn(|j| {
                [[d.b1[j][0][0], b2[j][0][0]], [d.b1[j][1][0], b2[j][1][0]]]
            }),
            c: [d.c; 4],
            l: d.l_hat,
            form: crate::observer::Form::Euler { h: 1e-3 },
        };
        let mut lo = crate::observer::Observer::new(od, [0.1, 0.2]).unwrap();
        let mut so = SlidingModeObserver::new(d, [0.1, 0.2]).unwrap();
        let alpha = [0.1, 0.2, 0.3, 0.4];
        for (k, h) in [1e-3, 1e-2, 3e-5, 0.02].into_iter().enumerate() {
            let (u, w, y) = (0.01 * k as f64, 2.0 - k as f64, 0.05 * k as f64);
            lo.step_exact(&alpha, &[u, w], &[y], h).unwrap();
            so.step_exact_with_known_input(&alpha, &[u], &[y], h, &b2, &[w])
                .unwrap();
            for i in 0..2 {
                assert!(
                    (lo.state()[i] - so.state()[i]).abs() <= 1e-12 * (1.0 + lo.state()[i].abs())
                );
            }
        }
    }

    #[test]
    fn for_short_intervals_the_exact_step_tends_to_the_euler_form() {
        // Φ = I + hM + O(h²), Ψ = hI + O(h²): the two steps differ by O(h²)
        // (ratio ≈ 4 when h halves), in the dead zone and outside it.
        let (d, _) = data(Switching::DeadZone { eps_y: 1e-4 }, 1e3);
        let alpha = [0.25; 4];
        let mut prev = f64::NAN;
        for h in [1e-6, 5e-7, 2.5e-7] {
            let mut e = SlidingModeObserver::new(SlidingModeData { h, ..d }, [0.1, 0.3]).unwrap();
            let mut x = SlidingModeObserver::new(d, [0.1, 0.3]).unwrap();
            e.step(&alpha, &[0.01], &[0.2]).unwrap();
            x.step_exact(&alpha, &[0.01], &[0.2], h).unwrap();
            let diff = (e.state()[0] - x.state()[0]).abs() + (e.state()[1] - x.state()[1]).abs();
            if prev.is_finite() {
                let ratio = prev / diff;
                assert!((3.0..5.0).contains(&ratio), "h {h}: ratio {ratio}");
            }
            prev = diff;
        }
        let mut x = SlidingModeObserver::new(d, [0.1, 0.3]).unwrap();
        assert_eq!(
            x.step_exact(&alpha, &[0.0], &[0.0], 0.0),
            Err(RtError::InvalidData)
        );
        assert_eq!(*x.state(), [0.1, 0.3]);
    }
}
