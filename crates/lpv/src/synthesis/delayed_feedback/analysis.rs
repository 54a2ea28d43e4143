//! The rigorous delay-dependent analysis LMI of docs/theory/ch6.md#thm-6-1-j for a given gain
//! (used as the certificate of every delayed design, T6.3(d) of docs/theory/ch6.md#checks).
//!
//! Lyapunov–Krasovskii functional
//! `V = xᵀPx + ∫_{t−τ̄}^t xᵀQx ds + τ̄ ∫_{−τ̄}^0 ∫_{t+θ}^t ẋᵀRẋ ds dθ`; splitting
//! the last integral at `t − τ(t)` and applying Jensen's inequality to both
//! pieces gives, with `ξ = [x; x(t−τ); x(t−τ̄); w]`,
//! `V̇ + zᵀz − γ²wᵀw ≤ ξᵀ(Ψ + τ̄² 𝓜ᵀR𝓜)ξ`, `𝓜 = [Ā, B̄K, 0, I]`, valid for any
//! piecewise-continuous `τ(t) ∈ [0, τ̄]` (no bound on `τ̇`: the ZOH saw-tooth
//! of (6.17) is covered).  A Schur complement on `τ̄²𝓜ᵀR𝓜` (written as
//! `R·R⁻¹·R`) and Lemma 6.2 on the uncertainty, with `ε` on the `Ψ_u` side
//! so that the LMI stays linear in `(P, Q, R, ε, γ²)`:
//!
//! ```text
//! ⎡ He(PA₀)+Q−R  PB₀K+R  0     P     τ̄A₀ᵀR     Cᵀ  PH    εE₁ᵀ   ⎤
//! ⎢   ∗          −2R     R     0     τ̄KᵀB₀ᵀR   0   0     εKᵀE₂ᵀ ⎥
//! ⎢   ∗           ∗     −Q−R   0     0         0   0     0      ⎥
//! ⎢   ∗           ∗      ∗    −γ²I   τ̄R        0   0     0      ⎥  ≺ 0,
//! ⎢   ∗           ∗      ∗     ∗    −R         0   τ̄RH   0      ⎥
//! ⎢   ∗           ∗      ∗     ∗     ∗        −I   0     0      ⎥
//! ⎢   ∗           ∗      ∗     ∗     ∗         ∗  −εI    0      ⎥
//! ⎣   ∗           ∗      ∗     ∗     ∗         ∗   ∗    −εI     ⎦
//! ```
//!
//! `P, Q, R ≻ 0`, `ε > 0`, minimise `γ²`.  Feasibility proves robust
//! asymptotic stability and `‖z‖₂ < γ‖w‖₂` (zero initial function) for
//! every `|λ| ≤ 1` and every delay `τ(t) ∈ [0, τ̄]`.

use faer::Mat;
use lpvev_lmi::{block, Certificate, Expr, Problem, Settings, Star, Zero};

use super::UncertainPlant;
use crate::error::LpvError;

const RECIPE: &str = "delay-dependent robust H∞ analysis (Thm 6.1-J analysis LMI, Jensen)";

/// The result of the analysis LMI at one delay bound.
#[derive(Clone, Debug, PartialEq)]
pub struct DelayAnalysis {
    /// The delay bound `τ̄` `[s]`.
    pub tau_max: f64,
    /// The certified `L₂` gain `γ_cert` (minimised).
    pub gamma: f64,
    /// The LMI certificate at the returned point.
    pub lmi: Certificate,
}

/// Minimises `γ` of the analysis LMI (docs/theory/ch6.md#thm-6-1-j) for `u = K x(t − τ(t))`,
/// `0 ≤ τ(t) ≤ tau_max`; `Err` (infeasible) when no certificate exists.
pub fn delay_analysis(
    plant: &UncertainPlant,
    k: &Mat<f64>,
    tau_max: f64,
    settings: &Settings,
) -> Result<DelayAnalysis, LpvError> {
    let (n, m, q, p) = plant.dims();
    super::check_gain(k, m, n)?;
    crate::model::positive("tau_max", tau_max)?;
    let wrap = |e| LpvError::from_lmi(RECIPE, e);
    let t = tau_max;
    let (a0, b0, h, c) = (&plant.a0, &plant.b0, &plant.h, &plant.c);
    let b0k = b0 * k;
    let a0t = a0.transpose().to_owned();
    let b0kt = b0k.transpose().to_owned();
    let e1t = plant.e1.transpose().to_owned();
    let e2kt = (&plant.e2 * k).transpose().to_owned();
    let ct = c.transpose().to_owned();

    let mut lmi = Problem::new();
    let pm = lmi.symmetric("P", n);
    let qm = lmi.symmetric("Q", n);
    let rm = lmi.symmetric("R", n);
    let eps = lmi.scalar("ε");
    let g2 = lmi.scalar("γ²");
    let id_q = Mat::<f64>::identity(q, q);
    #[rustfmt::skip]
    let big = block![
        [(&pm * a0).he() + &qm - &rm, &pm * &b0k + &rm,  Zero,        &pm,                        t * (&a0t * &rm),  &ct,                  &pm * h,            eps.times(&e1t)],
        [Star,                        -2.0 * &rm,        &rm,         Zero,                       t * (&b0kt * &rm), Mat::zeros(n, p),     Mat::zeros(n, q),   eps.times(&e2kt)],
        [Star,                        Star,              -(&qm + &rm), Zero,                      Zero,              Mat::zeros(n, p),     Mat::zeros(n, q),   Mat::zeros(n, q)],
        [Star,                        Star,              Star,        -g2.times(&Mat::identity(n, n)), t * &rm,      Mat::zeros(n, p),     Mat::zeros(n, q),   Mat::zeros(n, q)],
        [Star,                        Star,              Star,        Star,                       -&rm,              Mat::zeros(n, p),     t * (&rm * h),      Mat::zeros(n, q)],
        [Star,                        Star,              Star,        Star,                       Star,              -Expr::identity(p),   Mat::zeros(p, q),   Mat::zeros(p, q)],
        [Star,                        Star,              Star,        Star,                       Star,              Star,                 -eps.times(&id_q),  Mat::zeros(q, q)],
        [Star,                        Star,              Star,        Star,                       Star,              Star,                 Star,               -eps.times(&id_q)],
    ];
    lmi.negative_definite("analysis LMI (Thm 6.1-J)", &big)
        .map_err(wrap)?;
    lmi.positive_definite("P ≻ 0", &pm).map_err(wrap)?;
    lmi.positive_definite("Q ≻ 0", &qm).map_err(wrap)?;
    lmi.positive_definite("R ≻ 0", &rm).map_err(wrap)?;
    lmi.positive_definite("ε > 0", &eps).map_err(wrap)?;
    lmi.minimise(&g2).map_err(wrap)?;
    let sol = lmi.solve(settings).map_err(wrap)?;
    let gamma = sol.scalar(&g2).map_err(wrap)?.max(0.0).sqrt();
    Ok(DelayAnalysis {
        tau_max,
        gamma,
        lmi: sol.certificate().clone(),
    })
}
