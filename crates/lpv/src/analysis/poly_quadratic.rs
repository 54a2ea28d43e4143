//! Poly-quadratic stability with slack variables, Theorem 1.2
//! (1.13)–(1.17) in the implementable form of docs/theory/ch1.md#thm-1-2.
//!
//! `V = xᵀ P(θ) x`, `P(θ) = Σᵢ ηᵢ (Pᵢ + X)`, rates `η̇ᵢ ∈ [φᵢ₁, φᵢ₂]`.  By
//! Finsler's lemma on `V̇` subject to `A(η)x − ẋ = 0` with the multiplier
//! `[−M; −G]`, the system is stable for all admissible `(θ, θ̇)` if
//!
//! ```text
//!   Pᵢ + X ≻ 0,
//!   ⎡ D_v − M Aᵢ − Aᵢᵀ Mᵀ          ∗    ⎤
//!   ⎣ Pᵢ + X + Mᵀ − G Aᵢ      G + Gᵀ ⎦ ≺ 0,    i ∈ 𝕀_N, v ∈ 𝒱,
//! ```
//!
//! with `D_v` the vertices of `Ṗ` ([`super::rate_vertices`]).  The book's
//! printed `Θ_kl` is not sufficient (docs/theory/ch1.md#thm-1-2) and is not offered.
//! Never more conservative than Theorem 1.1 (Remark 1.5: `X = 0`, `Pᵢ = P`,
//! `M = −P`, `G = −εI`).

use faer::Mat;
use lpvev_lmi::{block, Certificate, Expr, Problem, Settings, Star};

use super::rate_vertices::{RateVertex, RateVertices};
use crate::error::LpvError;
use crate::polytope::PolytopicSystem;

const RECIPE: &str = "poly-quadratic stability (Thm 1.2)";

/// The parameter-dependent Lyapunov matrix `Pᵢ + X` per vertex, the slacks
/// and the LMI certificate.
#[derive(Clone, Debug)]
pub struct PolyQuadraticStability {
    /// `Pᵢ + X` (each ≻ 0), vertex order.
    pub lyapunov: Vec<Mat<f64>>,
    /// The Finsler multiplier `M` (nx×nx) on `A(η)x − ẋ = 0`.
    pub m: Mat<f64>,
    /// The Finsler multiplier `G` (nx×nx) on `ẋ`.
    pub g: Mat<f64>,
    /// The LMI solver's a-posteriori check.
    pub certificate: Certificate,
}

/// `D_v = Σ_{k<N} cₖ (Pₖ + X − P_N) + c_N X` as an expression.
pub(crate) fn rate_vertex_expr(v: &RateVertex, p: &[Expr], x: &Expr) -> Expr {
    let n = p.len();
    let mut d = v.c_last * x;
    for (k, &c) in v.c.iter().enumerate() {
        if c != 0.0 {
            d = d + c * (&p[k] + x - &p[n - 1]);
        }
    }
    d
}

/// Solves Theorem 1.2; needs the weight-rate bounds of `sys`
/// ([`PolytopicSystem::with_parameter_rates`]).
pub fn poly_quadratic_stability(
    sys: &PolytopicSystem,
    rate_vertices: RateVertices,
    settings: &Settings,
) -> Result<PolyQuadraticStability, LpvError> {
    let rates = sys.weight_rates().ok_or(LpvError::Unsupported {
        what: "weight rates",
        reason: "poly-quadratic analysis needs the bounds on η̇ (with_parameter_rates)",
    })?;
    let (nx, ..) = sys.dims();
    let wrap = |e| LpvError::from_lmi(RECIPE, e);
    let mut lmi = Problem::new();
    let x = lmi.symmetric("X", nx);
    let p: Vec<Expr> = (0..sys.nvertices())
        .map(|i| lmi.symmetric(&format!("P{}", i + 1), nx))
        .collect();
    let m = lmi.full("M", nx, nx);
    let g = lmi.full("G", nx, nx);
    for (i, pi) in p.iter().enumerate() {
        lmi.positive_definite(&format!("P{} + X ≻ 0", i + 1), &(pi + &x))
            .map_err(wrap)?;
    }
    for (vi, v) in rate_vertices.enumerate(rates).iter().enumerate() {
        let d = rate_vertex_expr(v, &p, &x);
        for (i, vert) in sys.vertices().iter().enumerate() {
            let a = &vert.a;
            #[rustfmt::skip]
            let l = block![
                [&d - (&m * a).he(),              Star],
                [&p[i] + &x + m.transpose() - &g * a, g.he()],
            ];
            lmi.negative_definite(&format!("L(i={}, v={})", i + 1, vi + 1), &l)
                .map_err(wrap)?;
        }
    }
    let sol = lmi.solve(settings).map_err(wrap)?;
    let value = |e: &Expr| sol.value(e).map_err(wrap);
    Ok(PolyQuadraticStability {
        lyapunov: p
            .iter()
            .map(|pi| value(&(pi + &x)))
            .collect::<Result<_, _>>()?,
        m: value(&m)?,
        g: value(&g)?,
        certificate: sol.certificate().clone(),
    })
}
