//! The chapter-5 design model from the simulator's parameters: the
//! constants of [`lpvev_lpv::model::differential_steering`] (the model
//! (5.13)–(5.14) and its factorisation (5.22)) read off a
//! [`VehicleParams`] with the physical `κ₁` and the restoring aligning
//! moment, and the yaw-rate reference (5.43).

use lpvev_lpv::model::DifferentialSteeringParams;
use lpvev_lpv::synthesis::output_feedback::OutputFeedbackPlant;
use lpvev_vehicle::linear::{AligningSign, Kappa1Mode};
use lpvev_vehicle::VehicleParams;

use crate::error::AppError;

/// Lower end of the speed polytope \[m/s\] (Table 5.1).
pub const VX_MIN: f64 = 20.0;
/// Upper end of the speed polytope \[m/s\] (Table 5.1).
pub const VX_MAX: f64 = 40.0;
/// Stability factor of the yaw-rate reference (5.43) \[s²/m²\] (Table 5.1).
pub const K_US: f64 = 0.001;

/// The physical modes used for design and simulation (docs/theory/ch5.md#aligning-moment).
pub const KAPPA1: Kappa1Mode = Kappa1Mode::Physical;
/// Restoring aligning moment, as in the simulator's brush/MF tyre.
pub const SIGN: AligningSign = AligningSign::Restoring;

/// `κ₁` \[m\] of the mode in use (the pneumatic trail `a/3`).
pub fn kappa1(p: &VehicleParams) -> f64 {
    let l = p.tyre_front.half_contact_length;
    match KAPPA1 {
        Kappa1Mode::Physical => l / 3.0,
        Kappa1Mode::Book => l * l / 3.0,
    }
}

/// `κ₂ = r_σ/l_s` with `l_s` half the front track.
pub fn kappa2(p: &VehicleParams) -> f64 {
    p.steering.r_sigma / (0.5 * p.tf)
}

fn sign_value() -> f64 {
    match SIGN {
        AligningSign::Book => 1.0,
        AligningSign::Restoring => -1.0,
    }
}

/// The design-model constants of a vehicle: `I_z, l_f, l_r, b`, `κ₁`,
/// `κ₂` of the modes in use ([`KAPPA1`], [`SIGN`]), the nominal axle
/// stiffnesses and the preset's stiffness uncertainty.
pub fn design_params(p: &VehicleParams) -> DifferentialSteeringParams {
    DifferentialSteeringParams {
        iz: p.iz,
        lf: p.lf,
        lr: p.lr,
        b_eff: p.steering.b_eff,
        kappa1: kappa1(p),
        kappa2: kappa2(p),
        aligning_sign: sign_value(),
        cf: p.cf(),
        cr: p.cr(),
        uncertainty: p.cornering_uncertainty,
    }
}

/// The polytopic design plant (5.23) with `y = z = Ω_z` on the book's
/// speed range `[VX_MIN, VX_MAX]`.
pub fn design_plant(p: &VehicleParams) -> Result<OutputFeedbackPlant, AppError> {
    design_plant_in(p, VX_MIN, VX_MAX)
}

/// The polytopic design plant (5.23) with `y = z = Ω_z` on the speed range
/// `[v_min, v_max]` (vertices at `v_max`, `v_min`; `0 < v_min < v_max`):
/// [`DifferentialSteeringParams::design_plant`] of [`design_params`].
pub fn design_plant_in(
    p: &VehicleParams,
    v_min: f64,
    v_max: f64,
) -> Result<OutputFeedbackPlant, AppError> {
    design_params(p)
        .design_plant(v_min, v_max)
        .map_err(AppError::design("chapter 5 design plant"))
}

/// The desired yaw rate (5.43) `r_r = vx δ_h / (L (1 + k_us vx²))` \[rad/s\].
pub fn yaw_rate_reference(p: &VehicleParams, vx: f64, delta_h: f64) -> f64 {
    vx * delta_h / ((p.lf + p.lr) * (1.0 + K_US * vx * vx))
}

#[cfg(test)]
mod tests {
    use super::*;
    use lpvev_vehicle::linear::differential_steering;
    use lpvev_vehicle::presets;

    /// The lpv model is the simulator's linear model, bit for bit.
    #[test]
    fn design_params_reproduce_the_vehicle_linear_model_exactly() {
        let p = presets::car_ch5();
        let m = design_params(&p);
        for (vx, c) in [(20.0, 0.7), (27.3, 1.0), (40.0, 1.3)] {
            let (cf, cr) = (p.cf() * c, p.cr() * c);
            let want = differential_steering(&p, vx, cf, cr, KAPPA1, SIGN);
            let (a, b) = m.matrices(vx, cf, cr);
            for i in 0..2 {
                for j in 0..2 {
                    assert_eq!(a[(i, j)], want.a[i][j], "vx {vx}");
                }
                assert_eq!(b[(i, 0)], want.b[i][0], "vx {vx}");
            }
        }
    }

    /// T5.1: the polytope with the uncertainty factorisation reproduces the
    /// model (5.14) rebuilt at any speed and stiffness of the box.
    #[test]
    fn polytope_reproduces_the_model_at_random_points() {
        let p = presets::car_ch5();
        let plant = design_plant(&p).unwrap();
        let (cf0, cr0) = (p.cf(), p.cr());
        for k in 0..25 {
            let lambda = -1.0 + 2.0 * ((k * 7) % 25) as f64 / 24.0;
            let vx = VX_MIN + (VX_MAX - VX_MIN) * ((k * 11) % 25) as f64 / 24.0;
            let u = p.cornering_uncertainty;
            let m = differential_steering(
                &p,
                vx,
                cf0 * (1.0 + u * lambda),
                cr0 * (1.0 + u * lambda),
                KAPPA1,
                SIGN,
            );
            let eta = plant.map().weights(&[vx]).unwrap();
            let a = plant.a_at(&eta, lambda);
            for i in 0..2 {
                for j in 0..2 {
                    let want = m.a[i][j];
                    assert!(
                        (a[(i, j)] - want).abs() <= 1e-12 * want.abs().max(1.0),
                        "vx {vx} λ {lambda}: {} vs {want}",
                        a[(i, j)]
                    );
                }
            }
        }
    }
}
