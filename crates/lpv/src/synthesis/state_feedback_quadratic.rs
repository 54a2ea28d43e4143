//! Quadratic gain-scheduled state feedback with an `L₂` gain —
//! **Theorem 1.3**, (1.26)–(1.32); docs/theory/ch1.md#thm-1-3.
//!
//! Plant `ẋ = Σᵢ ηᵢ (Aᵢ x + Bᵢ u + Eᵢ w)`, `y = Σᵢ ηᵢ (Cᵢ x + Dᵢ u + Fᵢ w)`
//! (`Dᵢ`: the extension of docs/theory/ch1.md#thm-1-3), law `u = Σⱼ ηⱼ Kⱼ x`.
//! From the bounded-real lemma (1.31) by the congruence `diag(Q, I, I)`,
//! `Q = P⁻¹`, `Yⱼ = Kⱼ Q`:
//!
//! ```text
//!          ⎡ He(Aᵢ Q + Bᵢ Yⱼ)      ∗       ∗   ⎤
//!   Πᵢⱼ =  ⎢       Eᵢᵀ           −γ I      ∗   ⎥ ,     min γ  s.t.  Q ≻ 0,
//!          ⎣ Cᵢ Q + Dᵢ Yⱼ          Fᵢ     −γ I ⎦       Σᵢ Σⱼ ηᵢ ηⱼ Πᵢⱼ ≺ 0 (relaxed).
//! ```
//!
//! With a pole region `L + Mz + Mᵀz̄ ≺ 0` (options), also
//! `L ⊗ Q + He(M ⊗ (Aᵢ Q + Bᵢ Yⱼ))` relaxed the same way (Chilali &
//! Gahinet 1996), which places the poles of every frozen `A(η) + B(η)K(η)`.
//!
//! Gain recovery `Kⱼ = Yⱼ Q⁻¹` (a linear solve).  Guarantee: quadratic
//! stability and `‖y‖₂ < γ‖w‖₂` for arbitrarily fast `θ(t)`.

use faer::Mat;
use lpvev_lmi::{block, Expr, Problem, Star};

use super::{certify, impose_pole_region, right_divide, Design, DesignOptions};
use crate::error::LpvError;
use crate::lti::StateSpace;
use crate::polytope::{blend, PolytopicSystem};

const RECIPE: &str = "gain-scheduled state feedback, quadratic (Thm 1.3)";

/// Designs `Kⱼ` minimising the quadratic `L₂`-gain bound `γ`.
pub fn state_feedback_quadratic(
    sys: &PolytopicSystem,
    options: &DesignOptions,
) -> Result<Design, LpvError> {
    let (nx, nu, nw, ny) = sys.dims();
    let n = sys.nvertices();
    let wrap = |e| LpvError::from_lmi(RECIPE, e);

    let mut lmi = Problem::new();
    let q = lmi.symmetric("Q", nx);
    let y: Vec<Expr> = (0..n)
        .map(|j| lmi.full(&format!("Y{}", j + 1), nu, nx))
        .collect();
    let gamma = lmi.scalar("γ");
    lmi.positive_definite("Q ≻ 0", &q).map_err(wrap)?;
    let v = sys.vertices();
    let pi = |i: usize, j: usize| -> Expr {
        let (a, b, e, c, d, f) = (&v[i].a, &v[i].b, &v[i].e, &v[i].c, &v[i].d, &v[i].f);
        #[rustfmt::skip]
        let m = block![
            [(a * &q + b * &y[j]).he(),  Star,                                  Star],
            [e.transpose().to_owned(),   -gamma.times(&Mat::identity(nw, nw)),  Star],
            [c * &q + d * &y[j],         f,                                     -gamma.times(&Mat::identity(ny, ny))],
        ];
        m
    };
    options
        .relaxation
        .impose(&mut lmi, "Π", n, pi)
        .map_err(wrap)?;
    impose_pole_region(&mut lmi, options, n, &q, |i, j| {
        &v[i].a * &q + &v[i].b * &y[j]
    })?;
    lmi.minimise(&gamma).map_err(wrap)?;
    let sol = lmi.solve(&options.settings).map_err(wrap)?;

    let q_val = sol.value(&q).map_err(wrap)?;
    let gains = y
        .iter()
        .map(|yj| right_divide(RECIPE, &sol.value(yj).map_err(wrap)?, &q_val))
        .collect::<Result<Vec<_>, _>>()?;
    let gamma_val = sol.scalar(&gamma).map_err(wrap)?;

    certify(
        RECIPE,
        sys,
        gains,
        gamma_val,
        None,
        sol.certificate().clone(),
        options,
        |eta, gains| closed_loop(sys, gains, eta),
    )
}

/// The frozen closed loop `(A + B K, E, C + D K, F)` at weights `η`, with
/// `K = Σⱼ ηⱼ Kⱼ` — equal to the double sum `Σᵢⱼ ηᵢ ηⱼ (Aᵢ + Bᵢ Kⱼ)`.
pub fn closed_loop(
    sys: &PolytopicSystem,
    gains: &[Mat<f64>],
    eta: &[f64],
) -> Result<StateSpace, LpvError> {
    let p = sys.at_weights(eta)?;
    let k = blend(gains, eta);
    Ok(StateSpace::new(
        &p.a + &p.b * &k,
        p.e.clone(),
        &p.c + &p.d * &k,
        p.f.clone(),
    )?)
}
