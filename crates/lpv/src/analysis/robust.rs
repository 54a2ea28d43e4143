//! Robust quadratic stability under norm-bounded uncertainty (Petersen's
//! lemma / S-procedure; used with Lemma 2.1 in chapter 2).
//!
//! `ẋ = Σᵢ ηᵢ (Aᵢ + Eᵢ N(t) Fᵢ) x`, `‖N(t)‖ ≤ 1`: for each `N` the matrix
//! is affine in `η`, so the vertices suffice, and
//! `He(P(Aᵢ + Eᵢ N Fᵢ)) ≺ 0 ∀ ‖N‖ ≤ 1` holds iff there is `εᵢ > 0` with
//!
//! ```text
//!   ⎡ Aᵢᵀ P + P Aᵢ + εᵢ Fᵢᵀ Fᵢ    P Eᵢ  ⎤
//!   ⎣           ∗               −εᵢ I ⎦ ≺ 0,     P ≻ 0.
//! ```

use faer::Mat;
use lpvev_lmi::{block, Certificate, Problem, Settings, Star};

use crate::error::LpvError;
use crate::polytope::{NormBounded, PolytopicSystem};

const RECIPE: &str = "robust quadratic stability (norm-bounded uncertainty)";

/// The common Lyapunov matrix, the S-procedure multipliers and the certificate.
#[derive(Clone, Debug)]
pub struct RobustQuadraticStability {
    /// The common Lyapunov matrix `P ≻ 0`.
    pub p: Mat<f64>,
    /// The S-procedure multipliers `εᵢ > 0`, one per vertex.
    pub epsilon: Vec<f64>,
    /// The LMI solver's a-posteriori check.
    pub certificate: Certificate,
}

/// Solves the LMIs above.
pub fn robust_quadratic_stability(
    sys: &PolytopicSystem,
    uncertainty: &NormBounded,
    settings: &Settings,
) -> Result<RobustQuadraticStability, LpvError> {
    let (nx, ..) = sys.dims();
    let wrap = |e| LpvError::from_lmi(RECIPE, e);
    let mut lmi = Problem::new();
    let p = lmi.symmetric("P", nx);
    lmi.positive_definite("P ≻ 0", &p).map_err(wrap)?;
    let mut eps = Vec::new();
    for (i, v) in sys.vertices().iter().enumerate() {
        let (e, f) = (&uncertainty.e()[i], &uncertainty.f()[i]);
        let q = e.ncols();
        let ei = lmi.scalar(&format!("ε{}", i + 1));
        let ftf = f.transpose() * f;
        #[rustfmt::skip]
        let m = block![
            [(&p * &v.a).he() + ei.times(&ftf), &p * e],
            [Star,                              -ei.times(&Mat::identity(q, q))],
        ];
        lmi.negative_definite(&format!("robust Lyapunov, vertex {}", i + 1), &m)
            .map_err(wrap)?;
        eps.push(ei);
    }
    let sol = lmi.solve(settings).map_err(wrap)?;
    Ok(RobustQuadraticStability {
        p: sol.value(&p).map_err(wrap)?,
        epsilon: eps
            .iter()
            .map(|e| sol.scalar(e))
            .collect::<Result<_, _>>()
            .map_err(wrap)?,
        certificate: sol.certificate().clone(),
    })
}
