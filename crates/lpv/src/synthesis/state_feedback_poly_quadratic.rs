//! Poly-quadratic gain-scheduled state feedback with slack `M` and scalar
//! `τ` — **Theorem 1.4**, (1.33)–(1.35), in the implementable form of
//! docs/theory/ch1.md#thm-1-4 (corrections 1–5: `W` in the (2,1) block, the `Ṗ`
//! vertex sets of docs/theory/ch1.md#rate-vertices, `−Eᵢᵀ` signs, `τ` fixed and searched).
//!
//! Lyapunov matrix `P(θ) = M⁻¹ Q(θ) M⁻ᵀ`, `Q(θ) = Σᵢ ηᵢ (Qᵢ + W)`, so
//! `M Ṗ Mᵀ = Q̇` lies in the hull of the `D_v` (option E or S).  With
//! `𝒜ᵢⱼ = Aᵢ Mᵀ + Bᵢ Yⱼ`:
//!
//! ```text
//!               ⎡ D_v − He(𝒜ᵢⱼ)          ∗            ∗       ∗   ⎤
//!   Ξᵢⱼ(D_v) =  ⎢ Qᵢ + W + M − τ𝒜ᵢⱼ    τ(M + Mᵀ)       ∗       ∗   ⎥
//!               ⎢ −Eᵢᵀ                 −τ Eᵢᵀ        −γ I      ∗   ⎥
//!               ⎣ Cᵢ Mᵀ + Dᵢ Yⱼ          0             Fᵢ    −γ I ⎦
//!
//!   min γ  s.t.  Qᵢ + W ≻ 0,   Σᵢⱼ ηᵢ ηⱼ Ξᵢⱼ(D_v) ≺ 0 (relaxed) for every v.
//! ```
//!
//! Gain recovery `Kⱼ = Yⱼ M⁻ᵀ` (solve `M Kⱼᵀ = Yⱼᵀ`).  Guarantee:
//! poly-quadratic stability and `‖y‖₂ < γ‖w‖₂` for all `θ(t)` within the
//! rate bounds.  Remark 1.6 (corrected: `W = 0`, `Qᵢ = Q`, `M = −Q`,
//! `Yⱼ → −Yⱼ`, small `τ`) makes it never worse than Thm 1.3.

use faer::Mat;
use lpvev_lmi::{block, Expr, Problem, Star};

use super::state_feedback_quadratic::closed_loop;
use super::{certify, right_divide, Design, DesignOptions};
use crate::analysis::poly_quadratic::rate_vertex_expr;
use crate::error::LpvError;
use crate::polytope::PolytopicSystem;

const RECIPE: &str = "gain-scheduled state feedback, poly-quadratic (Thm 1.4)";

/// Designs `Kⱼ` for each `τ` of `options.taus` and keeps the smallest `γ`;
/// needs the weight-rate bounds of `sys`.  `Err(Infeasible)` if no `τ` works.
pub fn state_feedback_poly_quadratic(
    sys: &PolytopicSystem,
    options: &DesignOptions,
) -> Result<Design, LpvError> {
    if options.pole_region.is_some() {
        return Err(LpvError::Unsupported {
            what: "pole_region",
            reason: "not supported by Thm 1.4 (its Lyapunov matrix is not common); use Thm 1.3",
        });
    }
    if options.taus.is_empty() {
        return Err(LpvError::Count {
            what: "values of τ",
            got: 0,
            expected: 1,
        });
    }
    let mut best: Option<Design> = None;
    let mut last_err = None;
    for &tau in &options.taus {
        match design_at_tau(sys, tau, options) {
            Ok(d) if best.as_ref().is_none_or(|b| d.gamma < b.gamma) => best = Some(d),
            Ok(_) => {}
            Err(e) if e.is_infeasible() || matches!(e, LpvError::Lmi { .. }) => last_err = Some(e),
            Err(e) => return Err(e),
        }
    }
    best.ok_or_else(|| {
        last_err.unwrap_or(LpvError::Count {
            what: "values of τ",
            got: 0,
            expected: 1,
        })
    })
}

/// Thm 1.4 at one fixed `τ > 0`.
pub fn design_at_tau(
    sys: &PolytopicSystem,
    tau: f64,
    options: &DesignOptions,
) -> Result<Design, LpvError> {
    if !(tau.is_finite() && tau > 0.0) {
        return Err(LpvError::Parameter {
            field: "τ",
            value: tau,
            reason: "must be finite and > 0",
        });
    }
    let rates = sys.weight_rates().ok_or(LpvError::Unsupported {
        what: "weight rates",
        reason: "Thm 1.4 needs the bounds on η̇ (with_parameter_rates)",
    })?;
    let (nx, nu, nw, ny) = sys.dims();
    let n = sys.nvertices();
    let wrap = |e| LpvError::from_lmi(RECIPE, e);

    let mut lmi = Problem::new();
    let w = lmi.symmetric("W", nx);
    let q: Vec<Expr> = (0..n)
        .map(|i| lmi.symmetric(&format!("Q{}", i + 1), nx))
        .collect();
    let m = lmi.full("M", nx, nx);
    let y: Vec<Expr> = (0..n)
        .map(|j| lmi.full(&format!("Y{}", j + 1), nu, nx))
        .collect();
    let gamma = lmi.scalar("γ");
    for (i, qi) in q.iter().enumerate() {
        lmi.positive_definite(&format!("Q{} + W ≻ 0", i + 1), &(qi + &w))
            .map_err(wrap)?;
    }
    let v = sys.vertices();
    let mt = m.transpose();
    for (vi, rv) in options.rate_vertices.enumerate(rates).iter().enumerate() {
        let d_v = rate_vertex_expr(rv, &q, &w);
        let xi = |i: usize, j: usize| -> Expr {
            let (a, b, e, c, d, f) = (&v[i].a, &v[i].b, &v[i].e, &v[i].c, &v[i].d, &v[i].f);
            let cal_a = a * &mt + b * &y[j];
            let et = e.transpose().to_owned();
            #[rustfmt::skip]
            let block = block![
                [&d_v - cal_a.he(),                 Star,              Star,                                 Star],
                [&q[i] + &w + &m - tau * &cal_a,    tau * m.he(),      Star,                                 Star],
                [-Expr::from(&et),                  -tau * Expr::from(&et), -gamma.times(&Mat::identity(nw, nw)), Star],
                [c * &mt + d * &y[j],               Mat::zeros(ny, nx), f,                                   -gamma.times(&Mat::identity(ny, ny))],
            ];
            block
        };
        options
            .relaxation
            .impose(&mut lmi, &format!("Ξ(v={})", vi + 1), n, xi)
            .map_err(wrap)?;
    }
    lmi.minimise(&gamma).map_err(wrap)?;
    let sol = lmi.solve(&options.settings).map_err(wrap)?;

    let m_val = sol.value(&m).map_err(wrap)?;
    // Kⱼ = Yⱼ M⁻ᵀ
    let mt_val = m_val.transpose().to_owned();
    let gains = y
        .iter()
        .map(|yj| right_divide(RECIPE, &sol.value(yj).map_err(wrap)?, &mt_val))
        .collect::<Result<Vec<_>, _>>()?;
    let gamma_val = sol.scalar(&gamma).map_err(wrap)?;

    certify(
        RECIPE,
        sys,
        gains,
        gamma_val,
        Some(tau),
        sol.certificate().clone(),
        options,
        |eta, gains| closed_loop(sys, gains, eta),
    )
}
