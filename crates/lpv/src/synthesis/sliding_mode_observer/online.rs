//! The observer (2.8) online: weights from the measured scheduling
//! parameters, `L(α̂) = F(α̂)⁻¹ L̂(α̂)` (2.30), the discontinuous terms
//! (2.16) with the dead zone of Remark 2.3, and a fixed-step integrator
//! (docs/theory/ch2.md#online).
//!
//! ```text
//!   e_y = y − C(α̂) x̂ − D(α̂) u,   W(α̂) = P⁻¹C(α̂)ᵀ   (docs/theory/ch2.md#measurements),
//!   φ₁ = c₁(α̂)/(2 e_yᵀe_y) W e_y,   φ₂ = c₂(α̂) x̂ᵀx̂/(2 e_yᵀe_y) W e_y,
//!   c₁ = δ₂²/ψ₃ Σ α̂ᵢ‖PB₂ᵢ‖²,        c₂ = ψ₁(1 + ψ₄) Σ α̂ᵢ ζᵢ²,
//! ```
//!
//! switched off when `‖e_y‖ ≤ ε_y` ([`Switching::DeadZone`], the book's
//! Remark 2.3), or with `e_yᵀe_y` replaced by `max(e_yᵀe_y, ε_y²)`
//! ([`Switching::BoundaryLayer`], the continuous variant of docs/theory/ch2.md#switching).
//!
//! **Integration.** Both forms are an output injection `φ₁ + φ₂ = κ W e_y`
//! with a scalar gain `κ = (c₁ + c₂x̂ᵀx̂)/(2 max(e_yᵀe_y, ·))` that is very
//! large (for the EGV, `δ₂ ≈ 6.5 kN·m`, `‖PB₂‖ ≈ 10⁻³‖P‖`,
//! `ψ₃ = 10⁻³` and `‖e_y‖ ≈ 10⁻²` give `κ` of order 10⁶–10⁸ 1/s):
//! explicit Euler would need `h κ CW < 2`, far below a microsecond.  The
//! step is therefore linearly
//! implicit in the injection — `x̂⁺ = x̂ + h(f(x̂) + κ W (y − C x̂⁺))`,
//! `f = A(α̂)x̂ + B₁(α̂)u + L(α̂)e_y`, one `n × n` solve — which is stable for
//! every `κ ≥ 0` and reduces to explicit Euler when `κ = 0`.
//!
//! **Dead zone within a step.**  With `hκ ≫ 1` the implicit step lands on
//! `e_y⁺ ≈ 0`, whereas the continuous-time observer stops injecting when
//! `‖e_y‖` reaches `ε_y`: the residual is driven to the boundary of the
//! dead zone, not through it.  The step therefore stops the injection on
//! the boundary (the point between the step without injection and the
//! implicit one where `‖e_y⁺‖ = ε_y`).  Snapping to `e_y = 0` instead
//! moves `x̂` by a full `ε_y` along `P⁻¹Cᵀ` at every exit of the dead zone:
//! for the chapter-2 Observer 1 (β/r ratio of `P⁻¹Cᵀ` ≈ 0.5) about 5 mrad
//! of sideslip per gyro-noise excursion.

use faer::Mat;

use super::{spectral_norm, SlidingModeDesign};
use crate::error::LpvError;

/// How the discontinuous terms treat small residuals (Remark 2.3): the
/// online block's type in `f64` (`lpvev_rt::sliding_mode::Switching`), so
/// the offline observer, the online block and the design files share one
/// definition and one gain rule ([`Switching::gain`]).
pub type Switching = lpvev_rt::sliding_mode::Switching<f64>;

/// What one step used, for logging.
#[derive(Clone, Debug, PartialEq)]
pub struct StepInfo {
    /// `e_y = y − C x̂` before the step.
    pub innovation: Vec<f64>,
    /// The switching gain `κ` (0 inside the dead zone).
    pub kappa: f64,
}

/// The observer (2.8) with the vertex data of a [`SlidingModeDesign`].
#[derive(Clone, Debug)]
pub struct SlidingModeObserver {
    n: usize,
    ny: usize,
    a: Vec<Mat<f64>>,
    b1: Vec<Mat<f64>>,
    f: Vec<Mat<f64>>,
    l_hat: Vec<Mat<f64>>,
    c: Mat<f64>,
    w: Mat<f64>,
    /// `Cᵢ` and `P` when `C` depends on the vertex (`W(α̂) = P⁻¹C(α̂)ᵀ`
    /// per step), `None` for a constant `C`.
    scheduled_c: Option<(Vec<Mat<f64>>, Mat<f64>)>,
    /// The known-input feedthrough `Dᵢ` (vertex field `d`) when some entry
    /// is non-zero.
    feedthrough: Option<Vec<Mat<f64>>>,
    pb2_sq: Vec<f64>,
    zeta_sq: Vec<f64>,
    delta2_sq_over_psi3: f64,
    c2_scale: f64,
    switching: Switching,
    x: Mat<f64>,
}

impl SlidingModeObserver {
    /// The observer of `design` from the estimate `x0` (length `n`).
    pub fn new(
        design: &SlidingModeDesign,
        switching: Switching,
        x0: &[f64],
    ) -> Result<Self, LpvError> {
        let v = design.problem.sys.vertices();
        let (n, _, _, ny) = design.problem.sys.dims();
        if x0.len() != n {
            return Err(LpvError::Count {
                what: "initial estimate x̂₀",
                got: x0.len(),
                expected: n,
            });
        }
        if let Some(&bad) = x0.iter().find(|x| !x.is_finite()) {
            return Err(LpvError::Parameter {
                field: "x̂₀",
                value: bad,
                reason: "must be finite",
            });
        }
        if let (false, Some(eps_y)) = (switching.is_valid(), switching.eps_y()) {
            return Err(LpvError::Parameter {
                field: "eps_y",
                value: eps_y,
                reason: "must be finite and > 0",
            });
        }
        let c = v[0].c.clone();
        let w = super::super::left_divide(
            "sliding-mode observer (2.16)",
            &design.p,
            &c.transpose().to_owned(),
        )?;
        Ok(SlidingModeObserver {
            n,
            ny,
            a: v.iter().map(|x| x.a.clone()).collect(),
            b1: v.iter().map(|x| x.b.clone()).collect(),
            f: design.f.clone(),
            l_hat: design.l_hat.clone(),
            c,
            w,
            scheduled_c: (!v.iter().all(|x| x.c == v[0].c))
                .then(|| (v.iter().map(|x| x.c.clone()).collect(), design.p.clone())),
            feedthrough: v
                .iter()
                .any(|x| x.d.norm_max() != 0.0)
                .then(|| v.iter().map(|x| x.d.clone()).collect()),
            pb2_sq: v
                .iter()
                .map(|x| spectral_norm(&(&design.p * &x.e)).powi(2))
                .collect(),
            zeta_sq: design.zeta.iter().map(|z| z * z).collect(),
            delta2_sq_over_psi3: if design.psi[2] > 0.0 {
                design.delta2 * design.delta2 / design.psi[2]
            } else {
                0.0
            },
            c2_scale: design.psi[0] * (1.0 + design.psi4),
            switching,
            x: Mat::from_fn(n, 1, |i, _| x0[i]),
        })
    }

    /// The estimate `x̂`.
    pub fn state(&self) -> Vec<f64> {
        (0..self.n).map(|i| self.x[(i, 0)]).collect()
    }

    /// `φ₁` and `φ₂` of (2.16) at the current `x̂` for a residual `e_y`
    /// (without dead zone or boundary layer; zero when `e_y = 0`).
    pub fn switching_terms(
        &self,
        alpha_hat: &[f64],
        e_y: &[f64],
    ) -> Result<(Vec<f64>, Vec<f64>), LpvError> {
        self.check(alpha_hat, e_y.len())?;
        let ey = Mat::from_fn(self.ny, 1, |i, _| e_y[i]);
        let n2 = ey.squared_norm_l2();
        if n2 == 0.0 {
            return Ok((vec![0.0; self.n], vec![0.0; self.n]));
        }
        let (c1, c2) = self.c12(alpha_hat);
        let we = match &self.scheduled_c {
            Some((cv, p)) => {
                let c = crate::polytope::blend(cv, alpha_hat);
                let w = super::super::left_divide(
                    "sliding-mode observer (2.16)",
                    p,
                    &c.transpose().to_owned(),
                )?;
                &w * &ey
            }
            None => &self.w * &ey,
        };
        let xx = self.x.squared_norm_l2();
        let col = |s: f64| (0..self.n).map(|i| s * we[(i, 0)]).collect();
        Ok((col(c1 / (2.0 * n2)), col(c2 * xx / (2.0 * n2))))
    }

    fn c12(&self, alpha_hat: &[f64]) -> (f64, f64) {
        let c1 = self.delta2_sq_over_psi3
            * alpha_hat
                .iter()
                .zip(&self.pb2_sq)
                .map(|(a, s)| a * s)
                .sum::<f64>();
        let c2 = self.c2_scale
            * alpha_hat
                .iter()
                .zip(&self.zeta_sq)
                .map(|(a, s)| a * s)
                .sum::<f64>();
        (c1, c2)
    }

    fn check(&self, alpha_hat: &[f64], ny: usize) -> Result<(), LpvError> {
        if alpha_hat.len() != self.a.len() {
            return Err(LpvError::Count {
                what: "weights α̂",
                got: alpha_hat.len(),
                expected: self.a.len(),
            });
        }
        if ny != self.ny {
            return Err(LpvError::Count {
                what: "measurement y",
                got: ny,
                expected: self.ny,
            });
        }
        if let Some(&bad) = alpha_hat.iter().find(|a| !a.is_finite()) {
            return Err(LpvError::Parameter {
                field: "α̂",
                value: bad,
                reason: "must be finite",
            });
        }
        Ok(())
    }

    /// One step of length `h` with weights `α̂` (from the *measured*
    /// scheduling parameters), known input `u` and measurement `y`.  On an
    /// error the estimate is unchanged.
    pub fn step(
        &mut self,
        h: f64,
        alpha_hat: &[f64],
        u: &[f64],
        y: &[f64],
    ) -> Result<StepInfo, LpvError> {
        self.check(alpha_hat, y.len())?;
        let nu = self.b1[0].ncols();
        if u.len() != nu {
            return Err(LpvError::Count {
                what: "known input u",
                got: u.len(),
                expected: nu,
            });
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(LpvError::Parameter {
                field: "h",
                value: h,
                reason: "must be finite and > 0",
            });
        }
        if let Some(&bad) = u.iter().chain(y).find(|x| !x.is_finite()) {
            return Err(LpvError::Parameter {
                field: "u or y",
                value: bad,
                reason: "must be finite",
            });
        }
        let blend = crate::polytope::blend;
        let a = blend(&self.a, alpha_hat);
        let b1 = blend(&self.b1, alpha_hat);
        let l = super::super::left_divide(
            "sliding-mode observer (2.30)",
            &blend(&self.f, alpha_hat),
            &blend(&self.l_hat, alpha_hat),
        )?;
        let um = Mat::from_fn(nu, 1, |i, _| u[i]);
        // The innovation `y − C(α̂)x̂ − D(α̂)u` (docs/theory/ch2.md#measurements): the
        // measurement with the known-input part removed, then the constant-`C` step.
        let mut ym = Mat::from_fn(self.ny, 1, |i, _| y[i]);
        if let Some(d) = &self.feedthrough {
            ym = &ym - &blend(d, alpha_hat) * &um;
        }
        let scheduled = match &self.scheduled_c {
            Some((cv, p)) => {
                let c = blend(cv, alpha_hat);
                let w = super::super::left_divide(
                    "sliding-mode observer (2.16)",
                    p,
                    &c.transpose().to_owned(),
                )?;
                Some((c, w))
            }
            None => None,
        };
        let (c_now, w_now) = match &scheduled {
            Some((c, w)) => (c, w),
            None => (&self.c, &self.w),
        };
        let ey = &ym - c_now * &self.x;
        let f0 = &a * &self.x + &b1 * &um + &l * &ey;
        let n2 = ey.squared_norm_l2();
        let (c1, c2) = self.c12(alpha_hat);
        let c = c1 + c2 * self.x.squared_norm_l2();
        let kappa = self.switching.gain(c, n2);
        let rhs = &self.x + faer::Scale(h) * &f0;
        let next = if kappa > 0.0 {
            let hk = h * kappa;
            let m = Mat::<f64>::identity(self.n, self.n) + faer::Scale(hk) * (w_now * c_now);
            let free = rhs.clone();
            let rhs = rhs + faer::Scale(hk) * (w_now * &ym);
            let implicit = super::super::left_divide("sliding-mode observer step", &m, &rhs)?;
            match self.switching {
                Switching::DeadZone { eps_y } => {
                    stop_at_dead_zone(&free, &implicit, c_now, &ym, eps_y)
                }
                _ => implicit,
            }
        } else {
            rhs
        };
        if (0..self.n).any(|i| !next[(i, 0)].is_finite()) {
            return Err(LpvError::Parameter {
                field: "x̂⁺",
                value: f64::NAN,
                reason: "the step overflowed",
            });
        }
        self.x = next;
        Ok(StepInfo {
            innovation: (0..self.ny).map(|i| ey[(i, 0)]).collect(),
            kappa,
        })
    }
}

/// The dead zone's continuous-time semantics within one step: the injection
/// acts only while `‖e_y‖ > ε_y`, so it moves the estimate from the
/// step without injection (`free`) towards the implicit solution
/// (`implicit`) only until `‖y − C x̂‖ = ε_y`.  Returns `free` when it is
/// already inside the dead zone, `implicit` when that is still outside,
/// and otherwise the point `free + θ (implicit − free)` on the boundary
/// (smallest `θ ∈ [0, 1]` with `‖e_y(θ)‖ = ε_y`; `e_y` is affine in `θ`).
fn stop_at_dead_zone(
    free: &Mat<f64>,
    implicit: &Mat<f64>,
    c: &Mat<f64>,
    y: &Mat<f64>,
    eps_y: f64,
) -> Mat<f64> {
    let e0 = y - c * free;
    let e1 = y - c * implicit;
    let eps2 = eps_y * eps_y;
    if e0.squared_norm_l2() <= eps2 {
        return free.clone();
    }
    if e1.squared_norm_l2() >= eps2 {
        return implicit.clone();
    }
    // ‖e0 + θ d‖² = ε²,  d = e1 − e0: a θ² + 2 b θ + (‖e0‖² − ε²) = 0, root in (0, 1).
    let d = &e1 - &e0;
    let a = d.squared_norm_l2();
    let b: f64 = (0..d.nrows()).map(|i| e0[(i, 0)] * d[(i, 0)]).sum();
    let c0 = e0.squared_norm_l2() - eps2;
    let disc = (b * b - a * c0).max(0.0);
    let theta = if a > 0.0 {
        ((-b - disc.sqrt()) / a).clamp(0.0, 1.0)
    } else {
        1.0
    };
    free + faer::Scale(theta) * (implicit - free)
}
