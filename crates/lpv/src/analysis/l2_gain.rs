//! Quadratic `L₂`-gain bound of a polytopic system (the bounded-real lemma
//! (1.31) with a common `P`, docs/theory/ch1.md#thm-1-3).
//!
//! For `ẋ = A(η)x + E(η)w`, `y = C(η)x + F(η)w` (the `u` channel unused),
//! `‖y‖₂ < γ‖w‖₂` for arbitrarily fast `θ(t)` if there is `P ≻ 0` with
//!
//! ```text
//!   ⎡ Aᵢᵀ P + P Aᵢ   P Eᵢ    Cᵢᵀ ⎤
//!   ⎢      ∗         −γ I    Fᵢᵀ ⎥ ≺ 0,   i ∈ 𝕀_N,
//!   ⎣      ∗          ∗     −γ I ⎦
//! ```
//!
//! affine in the vertex data, so the vertices suffice.  With one vertex
//! `γ*` is the H∞ norm.

use faer::Mat;
use lpvev_lmi::{block, Certificate, Problem, Settings, Star};

use crate::error::LpvError;
use crate::polytope::PolytopicSystem;

const RECIPE: &str = "L2-gain bound (bounded-real lemma)";

/// The certified bound and its Lyapunov matrix.
#[derive(Clone, Debug)]
pub struct L2Gain {
    /// The minimised bound `γ*` on the `w → y` L₂ gain.
    pub gamma: f64,
    /// The common Lyapunov matrix `P ≻ 0` at `γ*`.
    pub p: Mat<f64>,
    /// The LMI solver's a-posteriori check of the LMIs at `(γ*, P)`.
    pub certificate: Certificate,
}

/// Minimises `γ` over the LMIs above.
pub fn l2_gain(sys: &PolytopicSystem, settings: &Settings) -> Result<L2Gain, LpvError> {
    let (nx, _, nw, ny) = sys.dims();
    let wrap = |e| LpvError::from_lmi(RECIPE, e);
    let mut lmi = Problem::new();
    let p = lmi.symmetric("P", nx);
    let gamma = lmi.scalar("γ");
    lmi.positive_definite("P ≻ 0", &p).map_err(wrap)?;
    for (i, v) in sys.vertices().iter().enumerate() {
        #[rustfmt::skip]
        let brl = block![
            [(&p * &v.a).he(), &p * &v.e,                           v.c.transpose().to_owned()],
            [Star,             -gamma.times(&Mat::identity(nw, nw)), v.f.transpose().to_owned()],
            [Star,             Star,                                -gamma.times(&Mat::identity(ny, ny))],
        ];
        lmi.negative_definite(&format!("bounded real, vertex {}", i + 1), &brl)
            .map_err(wrap)?;
    }
    lmi.minimise(&gamma).map_err(wrap)?;
    let sol = lmi.solve(settings).map_err(wrap)?;
    Ok(L2Gain {
        gamma: sol.scalar(&gamma).map_err(wrap)?,
        p: sol.value(&p).map_err(wrap)?,
        certificate: sol.certificate().clone(),
    })
}
