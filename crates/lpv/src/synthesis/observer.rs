//! Gain-scheduled H∞ Luenberger observer — **Theorem 1.5** and
//! **Corollary 1.1**, (1.38)–(1.45); docs/theory/ch1.md#thm-1-5.
//!
//! Plant `ẋ = Σᵢ ηᵢ (Aᵢ x + Bᵢ u + Eᵢ w)`, measurement
//! `y = Σᵢ ηᵢ (Cᵢ x + Fᵢ w)` (the book has `Fᵢ = 0`), observer
//! `x̂̇ = A x̂ + B u + L(θ)(y − C x̂)`, `L = Σⱼ ηⱼ Lⱼ`.  Library-wide sign
//! convention (docs/theory/ch1.md#thm-1-5): error `e = x − x̂` obeys
//! `ė = Σᵢⱼ ηᵢ ηⱼ ((Aᵢ − Lⱼ Cᵢ) e + (Eᵢ − Lⱼ Fᵢ) w)`, `z = H_z e`.
//! With `Kⱼ = P Lⱼ` and `μ = γ²`:
//!
//! ```text
//!          ⎡ He(P Aᵢ − Kⱼ Cᵢ)   P Eᵢ − Kⱼ Fᵢ    H_zᵀ ⎤
//!   Σᵢⱼ =  ⎢        ∗              −μ I          0   ⎥ ,   min μ  s.t.  P ≻ 0,
//!          ⎣        ∗                ∗          −I   ⎦      Σᵢⱼ ηᵢ ηⱼ Σᵢⱼ ≺ 0 (relaxed).
//! ```
//!
//! The book's form is `Σᵢⱼ + Σⱼᵢ ≺ 0` for `i ≤ j` — [`super::Relaxation::Standard`].
//! A pole region (options) adds `L ⊗ P + He(M ⊗ (P Aᵢ − Kⱼ Cᵢ)ᵀ) ≺ 0`,
//! the Chilali–Gahinet condition for `(A − LC)ᵀ` (same spectrum).
//! Gain recovery `Lⱼ = P⁻¹ Kⱼ`; Corollary 1.1: `γ* = √μ*`.  Any number of
//! outputs: `Cᵢ` is `p × n`, `Lⱼ` is `n × p` (the plant for a measurement
//! set with noise weights is `BicycleParams::observer_polytope_with`,
//! docs/theory/ch1.md#measurements).  Guarantee:
//! `‖z‖₂ < γ‖w‖₂` from zero initial error and asymptotic stability of `e`
//! for arbitrarily fast `θ(t)`.

use faer::Mat;
use lpvev_lmi::{block, Expr, Problem, Star};

use super::{certify, impose_pole_region, left_divide, Design, DesignOptions};
use crate::error::LpvError;
use crate::lti::StateSpace;
use crate::polytope::{blend, PolytopicSystem};

const RECIPE: &str = "gain-scheduled H∞ Luenberger observer (Thm 1.5, Cor 1.1)";

/// Designs `Lⱼ` minimising `γ` from `w` to `z = H_z e`; `hz` is nz × nx
/// (the book takes `H_z = I`).
pub fn observer(
    sys: &PolytopicSystem,
    hz: &Mat<f64>,
    options: &DesignOptions,
) -> Result<Design, LpvError> {
    let (nx, _, nw, ny) = sys.dims();
    if hz.ncols() != nx || hz.nrows() == 0 {
        return Err(LpvError::Shape {
            vertex: 0,
            field: "H_z",
            rows: hz.nrows(),
            cols: hz.ncols(),
            expected: format!("nz×{nx} with nz ≥ 1"),
        });
    }
    let nz = hz.nrows();
    let n = sys.nvertices();
    let wrap = |e| LpvError::from_lmi(RECIPE, e);

    let mut lmi = Problem::new();
    let p = lmi.symmetric("P", nx);
    let k: Vec<Expr> = (0..n)
        .map(|j| lmi.full(&format!("K{}", j + 1), nx, ny))
        .collect();
    let mu = lmi.scalar("μ = γ²");
    lmi.positive_definite("P ≻ 0", &p).map_err(wrap)?;
    let v = sys.vertices();
    let hzt = hz.transpose().to_owned();
    let sigma = |i: usize, j: usize| -> Expr {
        let (a, c, e, f) = (&v[i].a, &v[i].c, &v[i].e, &v[i].f);
        #[rustfmt::skip]
        let m = block![
            [(&p * a - &k[j] * c).he(), &p * e - &k[j] * f,               &hzt],
            [Star,                      -mu.times(&Mat::identity(nw, nw)), Mat::zeros(nw, nz)],
            [Star,                      Star,                              -Expr::identity(nz)],
        ];
        m
    };
    options
        .relaxation
        .impose(&mut lmi, "Σ", n, sigma)
        .map_err(wrap)?;
    impose_pole_region(&mut lmi, options, n, &p, |i, j| {
        (&p * &v[i].a - &k[j] * &v[i].c).transpose()
    })?;
    lmi.minimise(&mu).map_err(wrap)?;
    let sol = lmi.solve(&options.settings).map_err(wrap)?;

    let p_val = sol.value(&p).map_err(wrap)?;
    let gains = k
        .iter()
        .map(|kj| left_divide(RECIPE, &p_val, &sol.value(kj).map_err(wrap)?))
        .collect::<Result<Vec<_>, _>>()?;
    let gamma = sol.scalar(&mu).map_err(wrap)?.max(0.0).sqrt();

    certify(
        RECIPE,
        sys,
        gains,
        gamma,
        None,
        sol.certificate().clone(),
        options,
        |eta, gains| error_system(sys, gains, hz, eta),
    )
}

/// The frozen error system `(A − L C, E − L F, H_z, 0)` at weights `η`.
pub fn error_system(
    sys: &PolytopicSystem,
    gains: &[Mat<f64>],
    hz: &Mat<f64>,
    eta: &[f64],
) -> Result<StateSpace, LpvError> {
    let p = sys.at_weights(eta)?;
    let l = blend(gains, eta);
    Ok(StateSpace::new(
        &p.a - &l * &p.c,
        &p.e - &l * &p.f,
        hz.clone(),
        Mat::zeros(hz.nrows(), p.e.ncols()),
    )?)
}
