//! Quadratic stability, Theorem 1.1 (1.10)–(1.12), docs/theory/ch1.md#thm-1-1.
//!
//! `ẋ = Σᵢ ηᵢ(θ) Aᵢ x` is quadratically stable — for arbitrarily fast
//! `θ(t)` — if there is one `P` with
//!
//! ```text
//!   P ≻ 0,    Aᵢᵀ P + P Aᵢ ≺ 0,   i ∈ 𝕀_N.
//! ```

use faer::Mat;
use lpvev_lmi::{Certificate, Problem, Settings};

use crate::error::LpvError;
use crate::polytope::PolytopicSystem;

const RECIPE: &str = "quadratic stability (Thm 1.1)";

/// A common Lyapunov matrix and the LMI certificate.
#[derive(Clone, Debug)]
pub struct QuadraticStability {
    /// `P ≻ 0` with `Aᵢᵀ P + P Aᵢ ≺ 0` at every vertex.
    pub p: Mat<f64>,
    /// The LMI solver's a-posteriori check.
    pub certificate: Certificate,
}

/// Solves Theorem 1.1 on the vertices' `A`; `Err(Infeasible)` when no
/// common quadratic Lyapunov function exists (to the solver's margin).
pub fn quadratic_stability(
    sys: &PolytopicSystem,
    settings: &Settings,
) -> Result<QuadraticStability, LpvError> {
    let (nx, ..) = sys.dims();
    let mut lmi = Problem::new();
    let p = lmi.symmetric("P", nx);
    let wrap = |e| LpvError::from_lmi(RECIPE, e);
    lmi.positive_definite("P ≻ 0", &p).map_err(wrap)?;
    for (i, v) in sys.vertices().iter().enumerate() {
        lmi.negative_definite(&format!("A{0}ᵀP + PA{0} ≺ 0", i + 1), &(&p * &v.a).he())
            .map_err(wrap)?;
    }
    let sol = lmi.solve(settings).map_err(wrap)?;
    Ok(QuadraticStability {
        p: sol.value(&p).map_err(wrap)?,
        certificate: sol.certificate().clone(),
    })
}
