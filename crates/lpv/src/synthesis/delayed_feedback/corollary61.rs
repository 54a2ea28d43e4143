//! Corollary 6.1: delay-free robust H∞ state feedback ("Controller 2"),
//! (6.29)–(6.32) with the `(1,2)`-block fix of docs/theory/ch6.md#cor-6-1 (`I`, not `P̄₁`):
//!
//! ```text
//! ⎡ He(A₀P̄₁ + B₀X₁)  I      P̄₁Cᵀ  ε₃H    X₁ᵀE₂ᵀ + P̄₁E₁ᵀ ⎤
//! ⎢  ∗              −γ₁²I   0     0      0              ⎥
//! ⎢  ∗               ∗     −I     0      0              ⎥ ≺ 0,   P̄₁ ≻ 0,  ε₃ > 0,  K = X₁P̄₁⁻¹.
//! ⎢  ∗               ∗      ∗    −ε₃I    0              ⎥
//! ⎣  ∗               ∗      ∗     ∗     −ε₃I            ⎦
//! ```
//!
//! The bounded-real lemma of `A(λ) + B(λ)K` after the congruence with
//! `P̄₁ = P⁻¹`, the uncertainty bounded by Lemma 6.2: robust stability and
//! `‖z‖₂ < γ₁‖w‖₂` for all `|λ| ≤ 1` without delay.
//!
//! Selecting Controller 2 (the book does not say how, docs/theory/ch6.md#controller-2):
//! minimising `γ₁` ([`delay_free_state_feedback`]) gives very large gains;
//! [`delay_free_least_gain`] solves (6.32) at a prescribed `γ₁` (default
//! `1.03 γ₁,min`) minimising `μ` with `[μ X₁; X₁ᵀ P̄₁] ⪰ 0`, `P̄₁ ⪰ 10⁻⁶ I`
//! (so `K P̄₁ Kᵀ ≤ μ`).

use faer::Mat;
use lpvev_lmi::{block, Expr, Problem, Star};

use super::UncertainPlant;
use crate::error::LpvError;
use crate::synthesis::state_feedback_quadratic::closed_loop;
use crate::synthesis::{certify, right_divide, Design, DesignOptions};

const RECIPE_MIN: &str = "delay-free robust H∞ state feedback (Cor 6.1, min γ₁)";
const RECIPE_LEAST: &str = "delay-free robust H∞ state feedback (Cor 6.1, least gain at γ₁)";

/// Floor of `P̄₁` in the least-gain problem (docs/theory/ch6.md#controller-2).
const P_FLOOR: f64 = 1e-6;

/// (6.32) minimising `γ₁`.
pub fn delay_free_state_feedback(
    plant: &UncertainPlant,
    options: &DesignOptions,
) -> Result<Design, LpvError> {
    solve(plant, None, options)
}

/// (6.32) at the prescribed `gamma1`, least gain (module docs).
pub fn delay_free_least_gain(
    plant: &UncertainPlant,
    gamma1: f64,
    options: &DesignOptions,
) -> Result<Design, LpvError> {
    crate::model::positive("gamma1", gamma1)?;
    solve(plant, Some(gamma1), options)
}

fn solve(
    plant: &UncertainPlant,
    gamma1: Option<f64>,
    options: &DesignOptions,
) -> Result<Design, LpvError> {
    let recipe = if gamma1.is_some() {
        RECIPE_LEAST
    } else {
        RECIPE_MIN
    };
    let wrap = |e| LpvError::from_lmi(recipe, e);
    let (n, m, q, p) = plant.dims();
    let (a0, b0, h, c) = (&plant.a0, &plant.b0, &plant.h, &plant.c);
    let e1t = plant.e1.transpose().to_owned();
    let e2t = plant.e2.transpose().to_owned();
    let ct = c.transpose().to_owned();
    let id_q = Mat::<f64>::identity(q, q);

    let mut lmi = Problem::new();
    let pb = lmi.symmetric("P̄₁", n);
    let x = lmi.full("X₁", m, n);
    let e3 = lmi.scalar("ε₃");
    let xt = x.transpose();
    let g2 = match gamma1 {
        Some(g) => Expr::scalar(g * g),
        None => lmi.scalar("γ₁²"),
    };
    #[rustfmt::skip]
    let big = block![
        [(a0 * &pb + b0 * &x).he(), Expr::identity(n),              &pb * &ct,          e3.times(h),        &xt * &e2t + &pb * &e1t],
        [Star,                      -g2.times(&Mat::identity(n, n)), Mat::zeros(n, p),  Mat::zeros(n, q),   Mat::zeros(n, q)],
        [Star,                      Star,                            -Expr::identity(p), Mat::zeros(p, q),  Mat::zeros(p, q)],
        [Star,                      Star,                            Star,              -e3.times(&id_q),   Mat::zeros(q, q)],
        [Star,                      Star,                            Star,              Star,               -e3.times(&id_q)],
    ];
    lmi.negative_definite("(6.32)", &big).map_err(wrap)?;
    lmi.positive_definite("ε₃ > 0", &e3).map_err(wrap)?;
    if gamma1.is_some() {
        let mu = lmi.scalar("μ");
        let gain = block![[&mu, &x], [Star, &pb]];
        lmi.positive_semidefinite("[μ X₁; X₁ᵀ P̄₁] ⪰ 0", &gain)
            .map_err(wrap)?;
        let floor = &pb - Expr::constant(&(P_FLOOR * Mat::<f64>::identity(n, n)));
        lmi.positive_semidefinite("P̄₁ ⪰ 10⁻⁶ I", &floor)
            .map_err(wrap)?;
        lmi.minimise(&mu).map_err(wrap)?;
    } else {
        lmi.positive_definite("P̄₁ ≻ 0", &pb).map_err(wrap)?;
        lmi.minimise(&g2).map_err(wrap)?;
    }
    let sol = lmi.solve(&options.settings).map_err(wrap)?;
    let gamma = match gamma1 {
        Some(g) => g,
        None => sol.scalar(&g2).map_err(wrap)?.max(0.0).sqrt(),
    };
    let k = right_divide(
        recipe,
        &sol.value(&x).map_err(wrap)?,
        &sol.value(&pb).map_err(wrap)?,
    )?;
    let sys = plant.polytope()?;
    certify(
        recipe,
        &sys,
        vec![k.clone(), k],
        gamma,
        None,
        sol.certificate().clone(),
        options,
        |eta, gains| closed_loop(&sys, gains, eta),
    )
}

/// The least `γ₁` (6.32) certifies for the given gain `k`: the same LMI
/// with `X₁ = K P̄₁` (linear in `P̄₁` once `K` is fixed), `P̄₁ ≻ 0`,
/// `ε₃ > 0`, minimising `γ₁²` (docs/theory/ch6.md#tightness).  For a design
/// at a prescribed `γ₁` ([`delay_free_least_gain`]) this is the bound its
/// gain actually earns in the LMI family it was designed in.
pub fn delay_free_analysis(
    plant: &UncertainPlant,
    k: &Mat<f64>,
    settings: &lpvev_lmi::Settings,
) -> Result<f64, LpvError> {
    const RECIPE_ANALYSIS: &str = "delay-free robust H∞ analysis (Cor 6.1 with K fixed, min γ₁)";
    let wrap = |e| LpvError::from_lmi(RECIPE_ANALYSIS, e);
    let (n, m, q, p) = plant.dims();
    super::check_gain(k, m, n)?;
    let acl = &plant.a0 + &plant.b0 * k;
    let ecl_t = (&plant.e1 + &plant.e2 * k).transpose().to_owned();
    let ct = plant.c.transpose().to_owned();
    let id_q = Mat::<f64>::identity(q, q);
    let mut lmi = Problem::new();
    let pb = lmi.symmetric("P̄₁", n);
    let e3 = lmi.scalar("ε₃");
    let g2 = lmi.scalar("γ₁²");
    #[rustfmt::skip]
    let big = block![
        [(&acl * &pb).he(), Expr::identity(n),               &pb * &ct,          e3.times(&plant.h), &pb * &ecl_t],
        [Star,              -g2.times(&Mat::identity(n, n)), Mat::zeros(n, p),   Mat::zeros(n, q),   Mat::zeros(n, q)],
        [Star,              Star,                            -Expr::identity(p), Mat::zeros(p, q),   Mat::zeros(p, q)],
        [Star,              Star,                            Star,               -e3.times(&id_q),   Mat::zeros(q, q)],
        [Star,              Star,                            Star,               Star,               -e3.times(&id_q)],
    ];
    lmi.negative_definite("(6.32), K fixed", &big)
        .map_err(wrap)?;
    lmi.positive_definite("ε₃ > 0", &e3).map_err(wrap)?;
    lmi.positive_definite("P̄₁ ≻ 0", &pb).map_err(wrap)?;
    lmi.minimise(&g2).map_err(wrap)?;
    let sol = lmi.solve(settings).map_err(wrap)?;
    let cert = sol.certificate();
    if !cert.holds() {
        return Err(LpvError::CertificateFailed {
            recipe: RECIPE_ANALYSIS,
            reason: format!("LMI {:?}", cert.first_failure().map(|e| &e.name)),
        });
    }
    Ok(sol.scalar(&g2).map_err(wrap)?.max(0.0).sqrt())
}
