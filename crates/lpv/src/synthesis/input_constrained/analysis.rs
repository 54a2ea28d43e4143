//! How tight the two `γ` of Theorem 7.2 are (docs/theory/ch7.md#tightness).
//!
//! * [`fixed_gain_gammas`]: the same LMI family with the designed gains
//!   fixed, `Hᵢ = Kᵢ Q` (in the solver's input units), minimising `γ₁`
//!   under the Π₂ conditions alone and `γ₂` under the Π₃ conditions alone
//!   (each with its own `Q`, no input bound): the least bounds the gains
//!   earn in the family they were designed in.  `γ₁` is prescribed by the
//!   design, never minimised, so only this analysis says how much of it the
//!   gains need.
//! * [`corner_tightness`]: a `γ` against the exact H∞ norms of the frozen
//!   closed loops `(A + B₁K, E, C, 0)` of the 27 corner plants (`Nₖ = nₖI`,
//!   `nₖ ∈ {−1, 0, 1}`) on a tensor grid of the whole premise rectangle
//!   `(ρ₁, ρ₂)` (the set the vertex conditions cover, which holds the
//!   physical curve `ρ₂ = ρ₁²` and the four vertices), through
//!   [`normalised_tightness`] (the worst re-solved by the bounded-real
//!   LMI, output scaled to a norm of one).

use faer::Mat;
use lpvev_lmi::Settings;

use super::{
    frozen_closed_loop, uncertainty_corners, Channel, Formulation, InputConstraint, UncertainPlant,
    RECIPE,
};
use crate::analysis::{hinf_tightness, Frozen, Tightness};
use crate::error::LpvError;
use crate::lti::StateSpace;
use crate::polytope::SchedulingMap;

/// The least `γ₁`, `γ₂` of fixed gains ([`fixed_gain_gammas`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixedGainGammas {
    /// `min γ₁` under the Π₂ conditions with the gains fixed.
    pub gamma1: f64,
    /// `min γ₂` under the Π₃ conditions with the gains fixed.
    pub gamma2: f64,
}

/// The least `γ₁` and `γ₂` the vertex gains `gains` (units of `u`, one per
/// vertex of `plant.map`) earn in the LMIs of Theorem 7.2 (module docs).
pub fn fixed_gain_gammas(
    plant: &UncertainPlant,
    constraint: &InputConstraint,
    gains: &[Mat<f64>],
    settings: &Settings,
) -> Result<FixedGainGammas, LpvError> {
    let (nx, nu, _, _) = plant.validate()?;
    if gains.len() != plant.vertices.len() {
        return Err(LpvError::Count {
            what: "vertex gains",
            got: gains.len(),
            expected: plant.vertices.len(),
        });
    }
    for (i, k) in gains.iter().enumerate() {
        crate::polytope::check_matrix(i + 1, "K", k, nu, nx)?;
    }
    let solve = |pi2: bool| -> Result<f64, LpvError> {
        let wrap = |e| LpvError::from_lmi(RECIPE, e);
        let mut f = Formulation::build(plant, constraint, Some(gains))?;
        let g = f.lmi.scalar(if pi2 { "γ₁²" } else { "γ₂²" });
        if pi2 {
            f.impose_pi2(&g)?;
        } else {
            f.impose_pi3(&g)?;
        }
        f.lmi.minimise(&g).map_err(wrap)?;
        let sol = f.lmi.solve(settings).map_err(wrap)?;
        let cert = sol.certificate();
        if !cert.holds() {
            return Err(LpvError::CertificateFailed {
                recipe: RECIPE,
                reason: format!(
                    "gains fixed: LMI {:?}",
                    cert.first_failure().map(|e| &e.name)
                ),
            });
        }
        Ok(sol.scalar(&g).map_err(wrap)?.max(0.0).sqrt())
    };
    Ok(FixedGainGammas {
        gamma1: solve(true)?,
        gamma2: solve(false)?,
    })
}

/// The bilinear weights of the premise rectangle at `(s, t) ∈ [0, 1]²`
/// (`s` along `ρ₁`, `t` along `ρ₂`, 0 at `v_max`), in the vertex order of
/// [`SchedulingMap::InverseSpeedRectangle`].
pub fn rectangle_weights(s: f64, t: f64) -> [f64; 4] {
    [(1.0 - s) * (1.0 - t), s * (1.0 - t), (1.0 - s) * t, s * t]
}

/// `certified` against the largest frozen H∞ norm of `channel` over the 27
/// corner plants × a `points × points` grid of the premise rectangle
/// (module docs); the map must be the rectangle.
pub fn corner_tightness(
    plant: &UncertainPlant,
    gains: &[Mat<f64>],
    channel: Channel,
    certified: f64,
    points: usize,
    settings: &Settings,
) -> Result<Tightness, LpvError> {
    let SchedulingMap::InverseSpeedRectangle { v_min, v_max } = plant.map else {
        return Err(LpvError::Unsupported {
            what: "corner tightness sweep",
            reason: "needs the inverse-speed rectangle map",
        });
    };
    let points = points.max(2);
    let (a, b) = (1.0 / v_max, 1.0 / v_min);
    let mut systems = Vec::with_capacity(27 * points * points);
    for n in uncertainty_corners() {
        let sys = plant.corner(n, channel)?;
        for i in 0..points {
            for j in 0..points {
                let (s, t) = (
                    i as f64 / (points - 1) as f64,
                    j as f64 / (points - 1) as f64,
                );
                let eta = rectangle_weights(s, t);
                let (r1, r2) = (a + s * (b - a), a * a + t * (b * b - a * a));
                systems.push(Frozen {
                    label: format!(
                        "N = ({}, {}, {}), ρ₁ = 1/({:.2} m/s), ρ₂ = 1/({:.2} m/s)²",
                        n[0],
                        n[1],
                        n[2],
                        1.0 / r1,
                        1.0 / r2.sqrt()
                    ),
                    system: frozen_closed_loop(&sys, gains, &eta)?,
                });
            }
        }
    }
    let what = match channel {
        Channel::D => "d → z",
        Channel::W => "w → z",
    };
    let grid = format!(
        "channel {what}: 27 corner plants × {points}×{points} premise grid of the rectangle \
         [1/{v_max}, 1/{v_min}] × [1/{v_max}², 1/{v_min}²] (vertices included)"
    );
    normalised_tightness(certified, &grid, systems, settings)
}

/// [`hinf_tightness`] on the systems with their output scaled by one over
/// the largest exact norm (a known factor of every norm), so that the
/// bounded-real LMI of the worst one is solved at a norm of one: unscaled,
/// a norm of order 10 leaves its certificate at the solver's residual.  The
/// result is in the original units; `how` names the factor.
pub fn normalised_tightness(
    certified: f64,
    grid: &str,
    systems: Vec<Frozen>,
    settings: &Settings,
) -> Result<Tightness, LpvError> {
    let mut peak: f64 = 0.0;
    let mut at = String::new();
    for f in &systems {
        let g = f.system.hinf_norm()?;
        if g > peak {
            (peak, at) = (g, f.label.clone());
        }
    }
    if !(peak.is_finite() && peak > 0.0) {
        return Err(LpvError::CertificateFailed {
            recipe: RECIPE,
            reason: format!("{grid}: the largest frozen H∞ norm is {peak}"),
        });
    }
    let scale = 1.0 / peak;
    let scaled = systems
        .into_iter()
        .map(|f| {
            let s = &f.system;
            Ok(Frozen {
                label: f.label,
                system: StateSpace::new(
                    s.a().clone(),
                    s.b().clone(),
                    faer::Scale(scale) * s.c(),
                    faer::Scale(scale) * s.d(),
                )?,
            })
        })
        .collect::<Result<Vec<_>, LpvError>>()?;
    let count = scaled.len();
    let scaled_grid = format!("{grid}, output scaled by {scale:.6e}");
    match hinf_tightness(certified * scale, &scaled_grid, scaled, settings) {
        Ok(mut t) => {
            t.true_peak /= scale;
            t.certified = certified;
            Ok(t)
        }
        // A worst system whose bounded-real LMI the solver cannot certify
        // (a lightly damped off-curve corner): the exact norms alone, and
        // `how` says so with the solver's message.
        Err(e) => Ok(Tightness::new(
            certified,
            peak,
            format!(
                "{grid}: exact H∞ norm (Bruinsma–Steinbuch) of {count} frozen systems; worst at {at}: {peak:.6}; \
                 the bounded-real LMI of that system was not certified ({e})"
            ),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On the physical curve `ρ₂ = ρ₁²` the tensor weights equal the map's
    /// own weights (a second implementation), and they sum to one inside.
    #[test]
    fn rectangle_weights_agree_with_the_map_on_the_curve() {
        let map = SchedulingMap::InverseSpeedRectangle {
            v_min: 5.0,
            v_max: 35.0,
        };
        let (a, b) = (1.0 / 35.0, 1.0 / 5.0);
        for v in [5.0, 7.5, 12.0, 20.0, 35.0] {
            let (r1, r2) = (1.0 / v, 1.0 / (v * v));
            let w = rectangle_weights((r1 - a) / (b - a), (r2 - a * a) / (b * b - a * a));
            let m = map.weights(&[v]).unwrap();
            for k in 0..4 {
                assert!((w[k] - m[k]).abs() < 1e-12, "v = {v}: {w:?} vs {m:?}");
            }
        }
        assert!((rectangle_weights(0.3, 0.8).iter().sum::<f64>() - 1.0).abs() < 1e-15);
    }
}
