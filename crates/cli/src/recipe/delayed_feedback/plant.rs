//! The chapter-6 plant of a `delayed_feedback` design (the path-following
//! model of `lpvev_lpv::model` at a speed, with the norm-bounded cornering
//! stiffness uncertainty) and the delay-margin check of a gain over a
//! speed range.

use faer::Mat;
use lpvev_lpv::synthesis::delayed_feedback::{delay_margin, omega_grid, UncertainPlant};
use lpvev_vehicle::VehicleParams;

use crate::error::CliError;
use crate::recipe::detailed::failed;

/// Frozen speeds of the chapter-6 range verification.
pub const RANGE_SPEEDS: usize = 11;

/// The chapter-6 uncertain plant of `p` at the speed `vx`
/// (`lpvev_lpv::model::PathFollowingParams::design_plant`, as the chapter
/// application builds it).
pub fn ch6_plant(p: &VehicleParams, vx: f64) -> Result<UncertainPlant, CliError> {
    lpvev_apps::ch6::design::plant_at(p, vx).map_err(failed)
}

/// `(vx, delay margin, λ)` of the gain `k` on [`RANGE_SPEEDS`] frozen
/// speeds of `range` × `λ ∈ {−1, 0, 1}` (0 when `A + BK` is not Hurwitz).
pub fn ch6_range_check(
    p: &VehicleParams,
    range: (f64, f64),
    k: &Mat<f64>,
) -> Result<Vec<(f64, f64, f64)>, CliError> {
    let omegas = omega_grid(4000);
    let mut out = Vec::new();
    for i in 0..RANGE_SPEEDS {
        let vx = range.0 + (range.1 - range.0) * i as f64 / (RANGE_SPEEDS - 1) as f64;
        let plant = ch6_plant(p, vx)?;
        for lambda in [-1.0, 0.0, 1.0] {
            let m = delay_margin(&plant.a(lambda), &plant.b(lambda), k, &omegas).map_err(failed)?;
            out.push((vx, m, lambda));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chapter_6_plant_at_25_mps_is_the_chapter_application_s() {
        let p = lpvev_vehicle::presets::car_ch6();
        let (want, _) = lpvev_apps::ch6::design::plant(&p).unwrap();
        let got = ch6_plant(&p, lpvev_apps::ch6::design::DESIGN_SPEED).unwrap();
        for lambda in [-1.0, 0.0, 0.5, 1.0] {
            let (a, b) = (
                got.a(lambda) - want.a(lambda),
                got.b(lambda) - want.b(lambda),
            );
            assert!(a.norm_max() < 1e-12 && b.norm_max() < 1e-12, "λ {lambda}");
        }
        // Another speed gives another plant.
        let other = ch6_plant(&p, 15.0).unwrap();
        assert!((other.a(0.0) - want.a(0.0)).norm_max() > 1e-3);
    }

    #[test]
    fn the_range_check_rejects_a_gain_that_does_not_stabilise() {
        // K = 0: the path-following errors have open-loop integrators,
        // so A + BK is not Hurwitz and the margin is 0 at every speed.
        let p = lpvev_vehicle::presets::car_ch6();
        let checks = ch6_range_check(&p, (20.0, 30.0), &Mat::zeros(1, 4)).unwrap();
        assert_eq!(checks.len(), 3 * RANGE_SPEEDS);
        assert!(checks.iter().all(|c| c.1 == 0.0), "{checks:?}");
    }
}
