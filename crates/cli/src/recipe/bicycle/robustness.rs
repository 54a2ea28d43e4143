//! The `[uncertainty]` robustness check of a bicycle-layout design: the
//! frozen closed loop (a state feedback) or the frozen observer error
//! system (an observer, with every measured output) at every corner of
//! the deviation box and every grid speed.

use faer::Mat;
use lpvev_lpv::analysis::Frozen;
use lpvev_lpv::model::BicycleParams;
use lpvev_lpv::{SchedulingMap, StateSpace};

use super::{failed, Parts, ROBUST_GRID};
use crate::error::CliError;
use crate::recipe::design_file::{OnlineKind, RobustnessJson};
use crate::spec::design::Uncertainty;

/// Frozen-parameter robustness check at every corner of the deviation box
/// and every grid speed (module doc of `spec::design::UncertaintySpec`).
///
/// With `A_p, B_p, E_p` the perturbed plant at `vx`, `C_p, D_p` its output
/// map and `A_n, E_n, C_n, D_n` the nominal polytopic model at `η(vx)`:
/// * state feedback: `ẋ = (A_p + B_p K(η)) x + E_p δ`, `z = (C + D K) x`;
/// * observer (plant + nominal observer, `e = x − x̂`, `y = C x + D δ`):
///   `d/dt [x; e] = [A_p 0; A_p − A_n − L(C_p − C_n)  A_n − L C_n] [x; e]
///   + [E_p; E_p − E_n − L(D_p − D_n)] δ` (`E_n`, `D_n` dropped when the
///   steering is unknown), `z = H_z e`.
pub fn check(
    nominal: &BicycleParams,
    parts: &Parts,
    u: &Uncertainty,
) -> Result<RobustnessJson, CliError> {
    let mut worst_a = f64::NEG_INFINITY;
    let mut worst_h: f64 = 0.0;
    let systems = corner_systems(nominal, parts, u, ROBUST_GRID)?;
    let points = systems.len();
    for f in systems {
        let sys = f.system;
        let abscissa = sys
            .spectral_abscissa()
            .map_err(|e| CliError::DesignFailed(e.to_string()))?;
        worst_a = worst_a.max(abscissa);
        if abscissa < 0.0 {
            let h = sys
                .hinf_norm()
                .map_err(|e| CliError::DesignFailed(e.to_string()))?;
            worst_h = worst_h.max(h);
        } else {
            worst_h = f64::INFINITY;
        }
    }
    Ok(RobustnessJson {
        uncertainty: *u,
        points,
        worst_spectral_abscissa: worst_a,
        worst_hinf: worst_h,
        holds: worst_a < 0.0,
    })
}

/// The frozen systems of the check: every corner of the deviation box
/// (cornering stiffness outer, mass inner) × `points` grid speeds, labelled
/// with the corner and the speed.
pub fn corner_systems(
    nominal: &BicycleParams,
    parts: &Parts,
    u: &Uncertainty,
    points: usize,
) -> Result<Vec<Frozen>, CliError> {
    let corners = |d: f64| {
        if d > 0.0 {
            vec![1.0 - d, 1.0 + d]
        } else {
            vec![1.0]
        }
    };
    let map: &SchedulingMap = parts.plant.map();
    let mut out = Vec::new();
    for &cs in &corners(u.cornering_stiffness) {
        for &ms in &corners(u.mass) {
            let p = BicycleParams {
                cf: nominal.cf * cs,
                cr: nominal.cr * cs,
                m: nominal.m * ms,
                iz: nominal.iz * ms,
                ..*nominal
            };
            for theta in map.grid(points) {
                out.push(Frozen {
                    label: format!("vx = {:.3} m/s, C_f, C_r × {cs}, m, I_z × {ms}", theta[0]),
                    system: frozen(&p, parts, &theta)?,
                });
            }
        }
    }
    Ok(out)
}

/// The frozen system of the perturbed plant `p` at the grid point `theta`.
fn frozen(p: &BicycleParams, parts: &Parts, theta: &[f64]) -> Result<StateSpace, CliError> {
    let Parts {
        plant,
        design,
        kind,
        hz,
        steering_known,
        input_weight: weight,
        measurements,
        ..
    } = parts;
    let vx = theta[0];
    let eta = plant.map().weights(theta).map_err(failed)?;
    let n = plant.at_weights(&eta).map_err(failed)?;
    let pm = p.matrices_at_speed(vx).map_err(failed)?;
    let gain = design.gain(theta).map_err(failed)?;
    match kind {
        OnlineKind::StateFeedback => {
            let c = Mat::from_fn(3, 2, |i, j| if i == j { 1.0 } else { 0.0 });
            let d = Mat::from_fn(3, 1, |i, _| if i == 2 { *weight } else { 0.0 });
            StateSpace::new(
                &pm.a + &pm.b1 * &gain,
                pm.b2.clone(),
                &c + &d * &gain,
                Mat::zeros(3, 1),
            )
        }
        OnlineKind::Observer => {
            let out = p
                .output_map(&[1.0 / vx, 1.0 / (vx * vx)], measurements)
                .map_err(failed)?;
            let ny = out.c.nrows();
            // The steering column of the nominal model's E and F (zero when
            // the observer does not know δ).
            let known = if *steering_known { 1.0 } else { 0.0 };
            let en = Mat::from_fn(2, 1, |i, _| known * n.e[(i, 0)]);
            let dn = Mat::from_fn(ny, 1, |i, _| known * n.f[(i, 0)]);
            let ae = &n.a - &gain * &n.c;
            let ax = &pm.a - &n.a - &gain * (&out.c - &n.c);
            let be = &pm.b2 - &en - &gain * (&out.d_delta - &dn);
            let a = Mat::from_fn(4, 4, |i, j| match (i < 2, j < 2) {
                (true, true) => pm.a[(i, j)],
                (true, false) => 0.0,
                (false, true) => ax[(i - 2, j)],
                (false, false) => ae[(i - 2, j - 2)],
            });
            let b = Mat::from_fn(
                4,
                1,
                |i, _| if i < 2 { pm.b2[(i, 0)] } else { be[(i - 2, 0)] },
            );
            let c = Mat::from_fn(
                hz.nrows(),
                4,
                |i, j| if j < 2 { 0.0 } else { hz[(i, j - 2)] },
            );
            StateSpace::new(a, b, c, Mat::zeros(hz.nrows(), 1))
        }
    }
    .map_err(|e| CliError::DesignFailed(e.to_string()))
}
