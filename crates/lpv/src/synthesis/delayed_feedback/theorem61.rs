//! Theorem 6.1: delay-dependent robust H∞ state feedback ("Controller 1"),
//! in the book's form (6.26) and in the rigorous form Ω of docs/theory/ch6.md#thm-6-1-j.
//!
//! **Book (6.26)**, `τ = τ̄`, variables `P̄, Q̄, R̄ ≻ 0`, `X`, `ε₁, ε₂ > 0`, `γ²`:
//!
//! ```text
//!       ⎡ Ξ̄   P̄            0    I     P̄A₀ᵀ      P̄Cᵀ │ ε₁H  0    XᵀE₂ᵀ+P̄E₁ᵀ  P̄E₁ᵀ ⎤
//!       ⎢ ∗   τ⁻¹(R̄−2P̄)    0    0     XᵀB₀ᵀ     0   │ 0    0    0           XᵀE₂ᵀ ⎥
//!       ⎢ ∗   ∗           −Q̄    0     0         0   │ 0    0    0           0     ⎥
//!   Λ̄ = ⎢ ∗   ∗            ∗   −γ²I   I         0   │ 0    0    0           0     ⎥ ≺ 0,
//!       ⎢ ∗   ∗            ∗    ∗    −τ⁻¹R̄      0   │ 0    ε₂H  0           0     ⎥
//!       ⎢ ∗   ∗            ∗    ∗     ∗        −I   │ 0    0    0           0     ⎥
//!       ⎣ ∗ … diag(−ε₁I, −ε₂I, −ε₁I, −ε₂I)                                        ⎦
//! ```
//!
//! `Ξ̄ = He(A₀P̄ + B₀X) + Q̄`, `K = X P̄⁻¹`.  Its `γ` is not a proven bound
//! (docs/theory/ch6.md#book-proof): see the parent module.
//!
//! **Jensen (docs/theory/ch6.md#thm-6-1-j)**, variables `P̄, Q̄, W ≻ 0`, `X`, `ε > 0`, `γ²`:
//!
//! ```text
//! ⎡ He(A₀P̄)+Q̄−W  B₀X+W  0      I     τ̄P̄A₀ᵀ   P̄Cᵀ  εH     P̄E₁ᵀ  ⎤
//! ⎢  ∗           −2W    W      0     τ̄XᵀB₀ᵀ  0    0      XᵀE₂ᵀ ⎥
//! ⎢  ∗            ∗    −Q̄−W    0     0       0    0      0     ⎥
//! ⎢  ∗            ∗     ∗     −γ²I   τ̄I      0    0      0     ⎥  ≺ 0,   K = X P̄⁻¹,
//! ⎢  ∗            ∗     ∗      ∗     W−2P̄    0    ετ̄H    0     ⎥
//! ⎢  ∗            ∗     ∗      ∗     ∗      −I    0      0     ⎥
//! ⎢  ∗            ∗     ∗      ∗     ∗       ∗   −εI     0     ⎥
//! ⎣  ∗            ∗     ∗      ∗     ∗       ∗    ∗     −εI    ⎦
//! ```
//!
//! obtained from the analysis LMI by the congruence `diag(P̄, P̄, P̄, I, …)`,
//! `W = P̄RP̄`, `Q̄ = P̄QP̄`, and Lemma 6.3 `−R⁻¹ = −P̄W⁻¹P̄ ⪯ W − 2P̄`.

use faer::Mat;
use lpvev_lmi::{block, Expr, Problem, Star, Zero};

use super::{DelayCertificate, DelayOptions, DelayedDesign, Thm61, UncertainPlant};
use crate::error::LpvError;
use crate::synthesis::state_feedback_quadratic::closed_loop;
use crate::synthesis::{certify, right_divide};

const RECIPE_BOOK: &str = "delay-dependent robust H∞ state feedback (Thm 6.1, book form (6.26))";
const RECIPE_JENSEN: &str = "delay-dependent robust H∞ state feedback (Thm 6.1-J, Jensen)";

/// Relative slack of `γ_cert ≤ γ_lmi` for the Jensen variant (two SDPs
/// solved to about 1e-8 relative accuracy).
const GAMMA_REL_TOL: f64 = 1e-5;

/// Designs `K` minimising `γ` of Theorem 6.1 (`variant`) at `τ̄ =
/// options.tau_max`, then certifies it (module docs of the parent).
pub fn delayed_state_feedback(
    plant: &UncertainPlant,
    variant: Thm61,
    options: &DelayOptions,
) -> Result<DelayedDesign, LpvError> {
    options.validate()?;
    let recipe = match variant {
        Thm61::Book => RECIPE_BOOK,
        Thm61::Jensen => RECIPE_JENSEN,
    };
    let wrap = |e| LpvError::from_lmi(recipe, e);
    let (n, m, q, p) = plant.dims();
    let t = options.tau_max;
    let (a0, b0, h, c) = (&plant.a0, &plant.b0, &plant.h, &plant.c);
    let a0t = a0.transpose().to_owned();
    let b0t = b0.transpose().to_owned();
    let e1t = plant.e1.transpose().to_owned();
    let e2t = plant.e2.transpose().to_owned();
    let ct = c.transpose().to_owned();
    let id_n = Mat::<f64>::identity(n, n);
    let id_q = Mat::<f64>::identity(q, q);

    let mut lmi = Problem::new();
    let pb = lmi.symmetric("P̄", n);
    let qb = lmi.symmetric("Q̄", n);
    let x = lmi.full("X", m, n);
    let g2 = lmi.scalar("γ²");
    let xt = x.transpose();
    lmi.positive_definite("P̄ ≻ 0", &pb).map_err(wrap)?;
    lmi.positive_definite("Q̄ ≻ 0", &qb).map_err(wrap)?;
    match variant {
        Thm61::Book => {
            let rb = lmi.symmetric("R̄", n);
            let e1 = lmi.scalar("ε₁");
            let e2 = lmi.scalar("ε₂");
            lmi.positive_definite("R̄ ≻ 0", &rb).map_err(wrap)?;
            lmi.positive_definite("ε₁ > 0", &e1).map_err(wrap)?;
            lmi.positive_definite("ε₂ > 0", &e2).map_err(wrap)?;
            let xi = (a0 * &pb + b0 * &x).he() + &qb;
            let zq = || Mat::<f64>::zeros(n, q);
            #[rustfmt::skip]
            let lambda = block![
                [xi,   &pb,                       Zero,   Expr::identity(n),  &pb * &a0t,        &pb * &ct,          e1.times(h),       zq(),              &xt * &e2t + &pb * &e1t, &pb * &e1t],
                [Star, (1.0 / t) * (&rb - 2.0 * &pb), Zero, Zero,             &xt * &b0t,        Mat::zeros(n, p),   zq(),              zq(),              zq(),                    &xt * &e2t],
                [Star, Star,                      -&qb,   Zero,               Zero,              Mat::zeros(n, p),   zq(),              zq(),              zq(),                    zq()],
                [Star, Star,                      Star,   -g2.times(&id_n),   Expr::identity(n), Mat::zeros(n, p),   zq(),              zq(),              zq(),                    zq()],
                [Star, Star,                      Star,   Star,               -(1.0 / t) * &rb,  Mat::zeros(n, p),   zq(),              e2.times(h),       zq(),                    zq()],
                [Star, Star,                      Star,   Star,               Star,              -Expr::identity(p), Mat::zeros(p, q),  Mat::zeros(p, q),  Mat::zeros(p, q),        Mat::zeros(p, q)],
                [Star, Star,                      Star,   Star,               Star,              Star,               -e1.times(&id_q),  Mat::zeros(q, q),  Mat::zeros(q, q),        Mat::zeros(q, q)],
                [Star, Star,                      Star,   Star,               Star,              Star,               Star,              -e2.times(&id_q),  Mat::zeros(q, q),        Mat::zeros(q, q)],
                [Star, Star,                      Star,   Star,               Star,              Star,               Star,              Star,              -e1.times(&id_q),        Mat::zeros(q, q)],
                [Star, Star,                      Star,   Star,               Star,              Star,               Star,              Star,              Star,                    -e2.times(&id_q)],
            ];
            lmi.negative_definite("Λ̄ (6.26)", &lambda).map_err(wrap)?;
        }
        Thm61::Jensen => {
            let w = lmi.symmetric("W", n);
            let eps = lmi.scalar("ε");
            lmi.positive_definite("W ≻ 0", &w).map_err(wrap)?;
            lmi.positive_definite("ε > 0", &eps).map_err(wrap)?;
            let zq = || Mat::<f64>::zeros(n, q);
            #[rustfmt::skip]
            let omega = block![
                [(a0 * &pb).he() + &qb - &w, b0 * &x + &w, Zero,           Expr::identity(n), t * (&pb * &a0t),  &pb * &ct,          eps.times(h),             &pb * &e1t],
                [Star,                       -2.0 * &w,    &w,             Zero,              t * (&xt * &b0t),  Mat::zeros(n, p),   zq(),                     &xt * &e2t],
                [Star,                       Star,         -(&qb + &w),    Zero,              Zero,              Mat::zeros(n, p),   zq(),                     zq()],
                [Star,                       Star,         Star,           -g2.times(&id_n),  t * Expr::identity(n), Mat::zeros(n, p), zq(),                   zq()],
                [Star,                       Star,         Star,           Star,              &w - 2.0 * &pb,    Mat::zeros(n, p),   eps.times(&(t * h)),      zq()],
                [Star,                       Star,         Star,           Star,              Star,              -Expr::identity(p), Mat::zeros(p, q),         Mat::zeros(p, q)],
                [Star,                       Star,         Star,           Star,              Star,              Star,               -eps.times(&id_q),        Mat::zeros(q, q)],
                [Star,                       Star,         Star,           Star,              Star,              Star,               Star,                     -eps.times(&id_q)],
            ];
            lmi.negative_definite("Ω (Jensen)", &omega).map_err(wrap)?;
        }
    }
    lmi.minimise(&g2).map_err(wrap)?;
    let sol = lmi.solve(&options.design.settings).map_err(wrap)?;
    let gamma_lmi = sol.scalar(&g2).map_err(wrap)?.max(0.0).sqrt();
    let k = right_divide(
        recipe,
        &sol.value(&x).map_err(wrap)?,
        &sol.value(&pb).map_err(wrap)?,
    )?;

    let delay = DelayCertificate::compute(plant, &k, options)?;
    let gamma_cert = delay.analyses[0].gamma;
    if variant == Thm61::Jensen && gamma_cert > gamma_lmi * (1.0 + GAMMA_REL_TOL) {
        return Err(LpvError::CertificateFailed {
            recipe,
            reason: format!("analysis γ_cert = {gamma_cert} exceeds the synthesis γ = {gamma_lmi}"),
        });
    }
    if let Some(why) = delay.failure() {
        return Err(LpvError::CertificateFailed {
            recipe,
            reason: why,
        });
    }
    let sys = plant.polytope()?;
    let design = certify(
        recipe,
        &sys,
        vec![k.clone(), k],
        gamma_cert,
        None,
        sol.certificate().clone(),
        &options.design,
        |eta, gains| closed_loop(&sys, gains, eta),
    )?;
    Ok(DelayedDesign {
        design,
        variant,
        tau_max: t,
        gamma_lmi,
        delay,
    })
}
