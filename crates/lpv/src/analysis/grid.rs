//! A-posteriori grid verification of a design (ARCHITECTURE: every design
//! carries it).
//!
//! The frozen-parameter closed loops are evaluated on a dense grid of the
//! scheduling range and at every vertex (`η = eᵢ`, which for the reduced
//! polytopes is not reachable by any `θ` but is covered by the LMIs): each
//! must be stable, its H∞ norm (Bruinsma–Steinbuch) must not exceed the
//! certified bound, and its poles must lie in the pole region if one is
//! given.  For frozen parameters (`θ̇ = 0`, admissible whenever the rate box
//! contains 0) the LPV `L₂` gain bound implies each of these, so a failure
//! means the certificate is wrong.
//!
//! The frozen loops are those of the *polytopic* model `Σ ηᵢ Vᵢ`.  For the
//! two approximate maps (two-vertex chord, Taylor) that is not the physical
//! plant: their remainder must be carried separately (e.g. as a
//! [`crate::polytope::NormBounded`] term) for a guarantee on the vehicle.

use faer::c64;

use crate::error::LpvError;
use crate::lti::StateSpace;
use crate::polytope::PolytopicSystem;

use super::pole_region::PoleRegion;

/// Relative slack of the bound check `‖T‖∞ ≤ γ (1 + BOUND_REL_TOL)` (the
/// SDP solver's accuracy; H∞ norms are computed to 1e-9).
pub const BOUND_REL_TOL: f64 = 1e-6;

/// Most frozen systems evaluated on the tensor grid of a box: with `p`
/// parameters the points per axis are reduced to `⌊MAX_GRID^{1/p}⌋`.
pub const MAX_GRID: usize = 20_000;

/// Where a frozen system was evaluated.
#[derive(Clone, Debug, PartialEq)]
pub enum GridLocation {
    /// At the measured parameters `θ`.
    Theta(Vec<f64>),
    /// At vertex `i` (from 1), `η = eᵢ`.
    Vertex(usize),
}

/// One frozen closed loop.
#[derive(Clone, Debug, PartialEq)]
pub struct GridPoint {
    /// Where the frozen closed loop was evaluated.
    pub location: GridLocation,
    /// `max Re λᵢ`.
    pub spectral_abscissa: f64,
    /// `‖T‖∞` (`+∞` when unstable).
    pub hinf: f64,
    /// All poles in the region (true when no region is checked).
    pub poles_in_region: bool,
    /// The poles of the frozen loop.
    pub poles: Vec<c64>,
}

/// The grid verification of a design.
#[derive(Clone, Debug, PartialEq)]
pub struct GridReport {
    /// Every evaluated frozen loop, grid points first, then the vertices.
    pub points: Vec<GridPoint>,
    /// The certified `γ` the norms are held to (`None`: stability only).
    pub bound: Option<f64>,
    /// The pole region the poles are checked against (`None`: not checked).
    pub region: Option<PoleRegion>,
    /// Largest spectral abscissa over the grid.
    pub worst_abscissa: f64,
    /// Largest frozen H∞ norm over the grid.
    pub worst_hinf: f64,
}

impl GridReport {
    /// Every frozen loop stable, within the bound and with its poles in
    /// the region.
    pub fn holds(&self) -> bool {
        self.failure().is_none()
    }

    /// The first violation, as text.
    pub fn failure(&self) -> Option<String> {
        for p in &self.points {
            if p.spectral_abscissa >= 0.0 {
                return Some(format!(
                    "frozen loop at {:?} is unstable (spectral abscissa {:e})",
                    p.location, p.spectral_abscissa
                ));
            }
            if let Some(g) = self.bound {
                if p.hinf > g * (1.0 + BOUND_REL_TOL) {
                    return Some(format!(
                        "frozen loop at {:?} has H∞ norm {} above the certified γ = {g}",
                        p.location, p.hinf
                    ));
                }
            }
            if !p.poles_in_region {
                let outside: Vec<String> = p
                    .poles
                    .iter()
                    .filter(|&&z| !self.region.as_ref().is_some_and(|r| r.contains(z)))
                    .map(|z| format!("{:.6e}{:+.6e}i", z.re, z.im))
                    .collect();
                return Some(format!(
                    "frozen loop at {:?} has the poles {} outside the region {:?}",
                    p.location,
                    outside.join(", "),
                    self.region
                ));
            }
        }
        None
    }
}

/// Evaluates `frozen(η)` (the closed loop at weights `η`) on `points`
/// values per scheduling parameter (fewer when the tensor grid would exceed
/// [`MAX_GRID`]) and at every vertex.
pub fn verify_on_grid(
    sys: &PolytopicSystem,
    points: usize,
    bound: Option<f64>,
    region: Option<&PoleRegion>,
    frozen: impl Fn(&[f64]) -> Result<StateSpace, LpvError>,
) -> Result<GridReport, LpvError> {
    let n = sys.nvertices();
    let mut locations: Vec<(GridLocation, Vec<f64>)> = Vec::new();
    let p = sys.map().nparameters().max(1) as i32;
    let cap = (MAX_GRID as f64).powf(1.0 / p as f64).floor() as usize;
    for theta in sys.map().grid(points.min(cap.max(2))) {
        let eta = sys.weights(&theta)?;
        locations.push((GridLocation::Theta(theta), eta));
    }
    for i in 0..n {
        let eta = (0..n).map(|k| if k == i { 1.0 } else { 0.0 }).collect();
        locations.push((GridLocation::Vertex(i + 1), eta));
    }
    let mut out = Vec::with_capacity(locations.len());
    for (location, eta) in locations {
        let t = frozen(&eta)?;
        let poles: Vec<c64> = t.poles()?;
        let abscissa = poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
        let hinf = if abscissa < 0.0 && bound.is_some() {
            t.hinf_norm()?
        } else if abscissa < 0.0 {
            f64::NAN
        } else {
            f64::INFINITY
        };
        let poles_in_region = region.is_none_or(|r| poles.iter().all(|&z| r.contains(z)));
        out.push(GridPoint {
            location,
            spectral_abscissa: abscissa,
            hinf,
            poles_in_region,
            poles,
        });
    }
    let worst_abscissa = out
        .iter()
        .map(|p| p.spectral_abscissa)
        .fold(f64::NEG_INFINITY, f64::max);
    let worst_hinf = out
        .iter()
        .map(|p| p.hinf)
        .filter(|h| !h.is_nan())
        .fold(0.0, f64::max);
    Ok(GridReport {
        points: out,
        bound,
        region: region.cloned(),
        worst_abscissa,
        worst_hinf,
    })
}
