//! **Theorem 5.2** (synthesis by the linearising change of variables), as
//! corrected in docs/theory/ch5.md#thm-5-2, for a **fixed** `ε₁` (the block `ε₁ R H`
//! is bilinear otherwise; the caller line-searches `ε₁`):
//!
//! ```text
//!   Ξᵢⱼ = ⎡ He(A₀ᵢS + BĈⱼ)   Âᵢⱼᵀ + A₀ᵢ + BD̂C₁     B₁    SC₂ᵀ   w_u Ĉⱼᵀ      ε₁H    SE₁ᵢᵀ ⎤
//!         ⎢       ∗          He(RA₀ᵢ + B̂ⱼC₁)     RB₁    C₂ᵀ    w_u C₁ᵀD̂ᵀ    ε₁RH   E₁ᵢᵀ  ⎥
//!         ⎣       ∗                ∗          diag(−γ²I, −I, −I, −ε₁I, −ε₁I)                 ⎦
//!
//!   Ξᵢᵢ ≺ 0,  Ξᵢⱼ + Ξⱼᵢ ≺ 0 (i < j),  [S I; I R] ≻ 0 (5.40c, missing in the book),
//!   R ⪯ r_max I,  S ⪯ r_max I,
//! ```
//!
//! with the control-effort column `w_u` (X5.1 of docs/theory/ch5.md#regularisation, absent when
//! `w_u = 0`,
//! which is the book) and optionally the pole disk `|s| < r_d` of every
//! frozen nominal loop (X5.2, Chilali–Gahinet, for all four `(i, j)`):
//! `[−r_d 𝒳, 𝒯ᵢⱼ; ∗, −r_d 𝒳] ≺ 0`, `𝒳 = [S I; I R]`,
//! `𝒯ᵢⱼ = [A₀ᵢS + BĈⱼ, A₀ᵢ + BD̂C₁; Âᵢⱼ, RA₀ᵢ + B̂ⱼC₁]` `= F₁ᵀ P Āᵢⱼ F₁`.
//! `Ξᵢⱼ = Γᵀ Π̄ᵢⱼ Γ` with `Γ = diag(F₁, I, …)` independent of `(i, j)`,
//! so the relaxation of Theorem 5.1 carries over.

use faer::Mat;
use lpvev_lmi::{block, Certificate, Expr, LmiError, Problem, Settings, Star};

use super::change_of_variables::Hats;
use super::plant::OutputFeedbackPlant;
use crate::error::LpvError;
use crate::synthesis::Relaxation;

pub(crate) const RECIPE: &str = "robust H∞ dynamic output feedback (Thm 5.2)";

/// What is asked of `γ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GammaObjective {
    /// Minimise `γ²` (with the regularisations; the book's plain problem
    /// has no useful optimum, docs/theory/ch5.md#thm-5-2 finding 3).
    Minimise,
    /// Feasibility at this `γ` (the book calls `γ` "prescribed").
    Prescribed(f64),
}

/// The data of one fixed-`ε₁` synthesis problem.
pub(crate) struct Theorem52Problem<'a> {
    pub plant: &'a OutputFeedbackPlant,
    pub epsilon1: f64,
    pub effort_weight: f64,
    pub pole_disk: Option<f64>,
    pub r_max: f64,
    pub gamma: GammaObjective,
}

/// The solution of one fixed-`ε₁` problem.
pub(crate) struct Theorem52Solution {
    pub hats: Hats,
    pub gamma: f64,
    pub certificate: Certificate,
}

impl Theorem52Problem<'_> {
    // The vertex indices (i, j) are the mathematics here.
    #[allow(clippy::needless_range_loop)]
    pub(crate) fn solve(&self, settings: &Settings) -> Result<Theorem52Solution, LpvError> {
        let wrap = |e| LpvError::from_lmi(RECIPE, e);
        let plant = self.plant;
        let (n, m, _, ny, _, _) = plant.dims();
        let nv = plant.nvertices();

        let mut lmi = Problem::new();
        let r = lmi.symmetric("R", n);
        let s = lmi.symmetric("S", n);
        let a_hat: Vec<Vec<Expr>> = (0..nv)
            .map(|i| {
                (0..nv)
                    .map(|j| lmi.full(&format!("Â{}{}", i + 1, j + 1), n, n))
                    .collect()
            })
            .collect();
        let b_hat: Vec<Expr> = (0..nv)
            .map(|j| lmi.full(&format!("B̂{}", j + 1), n, ny))
            .collect();
        let c_hat: Vec<Expr> = (0..nv)
            .map(|j| lmi.full(&format!("Ĉ{}", j + 1), m, n))
            .collect();
        let d_hat = lmi.full("D̂", m, ny);
        let mu = match self.gamma {
            GammaObjective::Minimise => lmi.scalar("γ²"),
            GammaObjective::Prescribed(g) => {
                if !(g.is_finite() && g > 0.0) {
                    return Err(LpvError::Parameter {
                        field: "gamma",
                        value: g,
                        reason: "a prescribed γ must be finite and > 0",
                    });
                }
                Expr::scalar(g * g)
            }
        };
        let ident = |k: usize| Mat::<f64>::identity(k, k);
        let vars = Vars {
            r,
            s,
            a_hat,
            b_hat,
            c_hat,
            d_hat,
        };
        let xi = |i: usize, j: usize| self.xi(&vars, &mu, i, j);
        Relaxation::Standard
            .impose(&mut lmi, "Ξ", nv, xi)
            .map_err(wrap)?;
        let Vars {
            r,
            s,
            a_hat,
            b_hat,
            c_hat,
            d_hat,
        } = &vars;
        let coupling = block![[s, Expr::identity(n)], [Star, r]];
        lmi.positive_definite("[S I; I R] ≻ 0 (5.40c)", &coupling)
            .map_err(wrap)?;
        let rmax = Expr::from(faer::Scale(self.r_max) * ident(n));
        lmi.negative_semidefinite("R ⪯ r_max I", &(r - &rmax))
            .map_err(wrap)?;
        lmi.negative_semidefinite("S ⪯ r_max I", &(s - &rmax))
            .map_err(wrap)?;
        if let Some(rd) = self.pole_disk {
            self.pole_disk_lmis(&mut lmi, &vars, &coupling, rd)
                .map_err(wrap)?;
        }
        if matches!(self.gamma, GammaObjective::Minimise) {
            lmi.minimise(&mu).map_err(wrap)?;
        }
        let sol = lmi.solve(settings).map_err(wrap)?;
        let val = |e: &Expr| sol.value(e).map_err(wrap);
        let hats = Hats {
            a: a_hat
                .iter()
                .map(|row| row.iter().map(val).collect::<Result<Vec<_>, _>>())
                .collect::<Result<Vec<_>, _>>()?,
            b: b_hat.iter().map(val).collect::<Result<Vec<_>, _>>()?,
            c: c_hat.iter().map(val).collect::<Result<Vec<_>, _>>()?,
            d: val(d_hat)?,
            r: val(r)?,
            s: val(s)?,
        };
        let gamma = match self.gamma {
            GammaObjective::Minimise => sol.scalar(&mu).map_err(wrap)?.max(0.0).sqrt(),
            GammaObjective::Prescribed(g) => g,
        };
        Ok(Theorem52Solution {
            hats,
            gamma,
            certificate: sol.certificate().clone(),
        })
    }
    /// `Ξᵢⱼ` of (5.40a) (with the effort channel `w·u` when
    /// `effort_weight > 0`).
    fn xi(&self, vars: &Vars, mu: &Expr, i: usize, j: usize) -> Expr {
        let plant = self.plant;
        let (_, m, nd, _, nz, q) = plant.dims();
        let (b, b1, c1, c2, h) = (plant.b(), plant.b1(), plant.c1(), plant.c2(), plant.h());
        let eps = self.epsilon1;
        let w = self.effort_weight;
        let Vars {
            r,
            s,
            a_hat,
            b_hat,
            c_hat,
            d_hat,
        } = vars;
        let ident = |k: usize| Mat::<f64>::identity(k, k);
        let c1t = c1.transpose().to_owned();
        let c2t = c2.transpose().to_owned();
        let a0 = plant.a0(i);
        let e1t = plant.e1(i).transpose().to_owned();
        let s_row_2 = a_hat[i][j].transpose() + Expr::from(a0) + b * d_hat * c1;
        let top = a0 * s + b * &c_hat[j];
        let bottom = r * a0 + &b_hat[j] * c1;
        let gd = -mu.times(&ident(nd));
        if w > 0.0 {
            #[rustfmt::skip]
            let x = block![
                [top.he(), s_row_2,     Expr::from(b1), s * &c2t,         c_hat[j].transpose().scale(w),  Expr::from(faer::Scale(eps) * h), s * &e1t],
                [Star,     bottom.he(), r * b1,        Expr::from(&c2t),  (&c1t * d_hat.transpose()).scale(w), (r * h).scale(eps), Expr::from(&e1t)],
                [Star,     Star,        gd,             Mat::zeros(nd, nz), Mat::zeros(nd, m), Mat::zeros(nd, q), Mat::zeros(nd, q)],
                [Star,     Star,        Star,           -Expr::identity(nz), Mat::zeros(nz, m), Mat::zeros(nz, q), Mat::zeros(nz, q)],
                [Star,     Star,        Star,           Star,              -Expr::identity(m), Mat::zeros(m, q), Mat::zeros(m, q)],
                [Star,     Star,        Star,           Star,              Star,              Expr::from(faer::Scale(-eps) * ident(q)), Mat::zeros(q, q)],
                [Star,     Star,        Star,           Star,              Star,              Star, Expr::from(faer::Scale(-eps) * ident(q))],
            ];
            x
        } else {
            #[rustfmt::skip]
            let x = block![
                [top.he(), s_row_2,     Expr::from(b1), s * &c2t,         Expr::from(faer::Scale(eps) * h), s * &e1t],
                [Star,     bottom.he(), r * b1,        Expr::from(&c2t),  (r * h).scale(eps), Expr::from(&e1t)],
                [Star,     Star,        gd,             Mat::zeros(nd, nz), Mat::zeros(nd, q), Mat::zeros(nd, q)],
                [Star,     Star,        Star,           -Expr::identity(nz), Mat::zeros(nz, q), Mat::zeros(nz, q)],
                [Star,     Star,        Star,           Star,              Expr::from(faer::Scale(-eps) * ident(q)), Mat::zeros(q, q)],
                [Star,     Star,        Star,           Star,              Star, Expr::from(faer::Scale(-eps) * ident(q))],
            ];
            x
        }
    }

    /// The closed-loop poles in the disk `|s| < r_d` at every vertex pair.
    // The vertex indices (i, j) are the mathematics here.
    #[allow(clippy::needless_range_loop)]
    fn pole_disk_lmis(
        &self,
        lmi: &mut Problem,
        vars: &Vars,
        coupling: &Expr,
        rd: f64,
    ) -> Result<(), LmiError> {
        let plant = self.plant;
        let nv = plant.nvertices();
        let (b, c1) = (plant.b(), plant.c1());
        let Vars {
            r,
            s,
            a_hat,
            b_hat,
            c_hat,
            d_hat,
        } = vars;
        for i in 0..nv {
            for j in 0..nv {
                let a0 = plant.a0(i);
                let t = block![
                    [a0 * s + b * &c_hat[j], Expr::from(a0) + b * d_hat * c1],
                    [&a_hat[i][j], r * a0 + &b_hat[j] * c1],
                ];
                let x = coupling.scale(-rd);
                let d = block![[&x, t], [Star, &x]];
                lmi.negative_definite(&format!("disk |s| < r_d, Ā{}{}", i + 1, j + 1), &d)?;
            }
        }
        Ok(())
    }
}

/// The decision variables of Theorem 5.2.
struct Vars {
    r: Expr,
    s: Expr,
    a_hat: Vec<Vec<Expr>>,
    b_hat: Vec<Expr>,
    c_hat: Vec<Expr>,
    d_hat: Expr,
}
