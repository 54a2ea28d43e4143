//! LMI pole regions and D-stability (Chilali & Gahinet, "H∞ design with
//! pole placement constraints: an LMI approach", IEEE TAC 41 (1996)
//! 358–367).
//!
//! An LMI region is `𝒟 = {z : L + M z + Mᵀ z̄ ≺ 0}`; the eigenvalues of `A`
//! lie in `𝒟` iff there is `X ≻ 0` with
//!
//! ```text
//!   L ⊗ X + M ⊗ (A X) + Mᵀ ⊗ (A X)ᵀ ≺ 0,
//! ```
//!
//! (necessary and sufficient for one `A`; with a common `X` over the
//! vertices it certifies every frozen `A(η)`, since the condition is affine
//! in `A`).  The regions offered:
//!
//! | region | set | `L`, `M` |
//! |---|---|---|
//! | [`PoleRegion::HalfPlane`] | `Re z < −α` | `2α`, `1` |
//! | [`PoleRegion::Disk`] | `|z − c| < r` | `[[−r, −c], [−c, −r]]`, `[[0, 1], [0, 0]]` |
//! | [`PoleRegion::Sector`] | `|Im z| < tan(θ)·(−Re z)` | `0`, `[[sin θ, cos θ], [−cos θ, sin θ]]` |
//! | [`PoleRegion::Intersection`] | all of them | block-diagonal |

use faer::{c64, Mat};
use lpvev_lmi::{block, Certificate, Expr, Problem, Settings, Star};

use crate::error::LpvError;
use crate::polytope::PolytopicSystem;

const RECIPE: &str = "D-stability (LMI pole region)";

/// A convex LMI region of the complex plane.
#[derive(Clone, Debug, PartialEq)]
pub enum PoleRegion {
    /// `Re z < −alpha` (decay rate at least `alpha`).
    HalfPlane {
        /// The decay rate α (1/s); may be negative to allow growth.
        alpha: f64,
    },
    /// `|z − center| < radius`, `center` real.
    Disk {
        /// The real centre `q` of the disk.
        center: f64,
        /// The radius `r > 0`.
        radius: f64,
    },
    /// The cone `|Im z| < tan(half_angle)·(−Re z)` around the negative real
    /// axis (damping ratio at least `cos(half_angle)`), `0 < half_angle < π/2`.
    Sector {
        /// Half opening angle θ of the cone, rad.
        half_angle: f64,
    },
    /// The intersection of the regions listed.
    Intersection(Vec<PoleRegion>),
}

impl PoleRegion {
    /// Whether `z` lies in the (open) region.
    pub fn contains(&self, z: c64) -> bool {
        match self {
            PoleRegion::HalfPlane { alpha } => z.re < -alpha,
            PoleRegion::Disk { center, radius } => (z - c64::new(*center, 0.0)).norm() < *radius,
            PoleRegion::Sector { half_angle } => z.im.abs() < half_angle.tan() * (-z.re),
            PoleRegion::Intersection(rs) => rs.iter().all(|r| r.contains(z)),
        }
    }

    /// Checks the region's numbers (finite, `radius > 0`, angle in (0, π/2)).
    pub fn validate(&self) -> Result<(), LpvError> {
        let bad = |field, value, reason| {
            Err(LpvError::Parameter {
                field,
                value,
                reason,
            })
        };
        match self {
            PoleRegion::HalfPlane { alpha } if !alpha.is_finite() => {
                bad("alpha", *alpha, "must be finite")
            }
            PoleRegion::Disk { center, .. } if !center.is_finite() => {
                bad("center", *center, "must be finite")
            }
            PoleRegion::Disk { radius, .. } if !(radius.is_finite() && *radius > 0.0) => {
                bad("radius", *radius, "must be finite and > 0")
            }
            PoleRegion::Sector { half_angle }
                if !(*half_angle > 0.0 && *half_angle < std::f64::consts::FRAC_PI_2) =>
            {
                bad("half_angle", *half_angle, "must lie in (0, π/2)")
            }
            PoleRegion::Intersection(rs) => rs.iter().try_for_each(PoleRegion::validate),
            _ => Ok(()),
        }
    }

    /// The elementary regions (an intersection flattened).
    pub fn leaves(&self) -> Vec<&PoleRegion> {
        match self {
            PoleRegion::Intersection(rs) => rs.iter().flat_map(PoleRegion::leaves).collect(),
            r => vec![r],
        }
    }

    /// The LMIs `L ⊗ X + He(M ⊗ (A X)) ≺ 0` of the region for one `A`
    /// (one per component of an intersection), named after the region.
    pub fn lmis(&self, x: &Expr, a: &Mat<f64>) -> Vec<(String, Expr)> {
        self.lmis_of_product(x, &(a * x))
    }

    /// The same LMIs with the product `A X` given as an expression (affine
    /// in the decision variables, e.g. `A Q + B Y` in a synthesis).
    pub fn lmis_of_product(&self, x: &Expr, ax: &Expr) -> Vec<(String, Expr)> {
        match self {
            PoleRegion::HalfPlane { alpha } => {
                vec![(format!("Re λ < −{alpha}"), ax.he() + (2.0 * alpha) * x)]
            }
            PoleRegion::Disk { center, radius } => {
                let (c, r) = (*center, *radius);
                vec![(
                    format!("|λ − ({c})| < {r}"),
                    block![[-r * x, ax - c * x], [Star, -r * x],],
                )]
            }
            PoleRegion::Sector { half_angle } => {
                let (s, c) = half_angle.sin_cos();
                let sym = ax.he();
                let skew = ax - ax.transpose();
                vec![(
                    format!("|arg(−λ)| < {half_angle}"),
                    block![[s * &sym, c * &skew], [Star, s * &sym],],
                )]
            }
            PoleRegion::Intersection(rs) => {
                rs.iter().flat_map(|r| r.lmis_of_product(x, ax)).collect()
            }
        }
    }
}

/// A common `X ≻ 0` certifying that every frozen `A(η)` has its poles in
/// the region, and the LMI certificate.
#[derive(Clone, Debug)]
pub struct DStability {
    /// The common Lyapunov matrix `X ≻ 0`.
    pub x: Mat<f64>,
    /// The LMI solver's a-posteriori check.
    pub certificate: Certificate,
}

/// Solves the D-stability LMIs with a common `X` over the vertices.
pub fn d_stability(
    sys: &PolytopicSystem,
    region: &PoleRegion,
    settings: &Settings,
) -> Result<DStability, LpvError> {
    region.validate()?;
    let (nx, ..) = sys.dims();
    let wrap = |e| LpvError::from_lmi(RECIPE, e);
    let mut lmi = Problem::new();
    let x = lmi.symmetric("X", nx);
    lmi.positive_definite("X ≻ 0", &x).map_err(wrap)?;
    for (i, v) in sys.vertices().iter().enumerate() {
        for (name, f) in region.lmis(&x, &v.a) {
            lmi.negative_definite(&format!("{name}, vertex {}", i + 1), &f)
                .map_err(wrap)?;
        }
    }
    let sol = lmi.solve(settings).map_err(wrap)?;
    Ok(DStability {
        x: sol.value(&x).map_err(wrap)?,
        certificate: sol.certificate().clone(),
    })
}
