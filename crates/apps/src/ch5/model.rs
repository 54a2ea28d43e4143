//! The chapter-5 design model (5.13)–(5.22) from the simulator's
//! parameters: `A₀ᵢ`, `B` from `lpvev_vehicle::linear::differential_steering`
//! at the polytope vertices `vx ∈ {v_max, v_min}` with the nominal axle
//! stiffnesses, and the norm-bounded factorisation (5.22)
//!
//! ```text
//!   H = [1 0 0; 0 1 1],   E₁ᵢ = [s_a κ₁ φ₁, −s_a κ₁ l_f φ₁ ϑᵢ;  l_f φ₂, −l_f² φ₂ ϑᵢ;  0, −l_r² φ₃ ϑᵢ],
//!   φ₁ = C̃_f/b_eff,  φ₂ = C̃_f/I_z,  φ₃ = C̃_r/I_z,  C̃ = 0.4 C₀ (Table 5.1: 40 %).
//! ```

use faer::Mat;
use lpvev_lpv::synthesis::output_feedback::OutputFeedbackPlant;
use lpvev_lpv::SchedulingMap;
use lpvev_vehicle::linear::{differential_steering, AligningSign, Kappa1Mode};
use lpvev_vehicle::VehicleParams;

use crate::error::AppError;

/// Lower end of the speed polytope \[m/s\] (Table 5.1).
pub const VX_MIN: f64 = 20.0;
/// Upper end of the speed polytope \[m/s\] (Table 5.1).
pub const VX_MAX: f64 = 40.0;
/// Stability factor of the yaw-rate reference (5.43) \[s²/m²\] (Table 5.1).
pub const K_US: f64 = 0.001;

/// The physical modes used for design and simulation (spec §A.2 defaults).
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

fn to_mat<const N: usize, const M: usize>(a: &[[f64; M]; N]) -> Mat<f64> {
    Mat::from_fn(N, M, |i, j| a[i][j])
}

/// The polytopic design plant (5.23) with `y = z = Ω_z` on the book's
/// speed range `[VX_MIN, VX_MAX]`.
pub fn design_plant(p: &VehicleParams) -> Result<OutputFeedbackPlant, AppError> {
    design_plant_in(p, VX_MIN, VX_MAX)
}

/// The polytopic design plant (5.23) with `y = z = Ω_z` on the speed range
/// `[v_min, v_max]` (vertices at `v_max`, `v_min`; `0 < v_min < v_max`).
pub fn design_plant_in(
    p: &VehicleParams,
    v_min: f64,
    v_max: f64,
) -> Result<OutputFeedbackPlant, AppError> {
    let (cf0, cr0) = (p.cf(), p.cr());
    let unc = p.cornering_uncertainty;
    let (cft, crt) = (unc * cf0, unc * cr0);
    let (phi1, phi2, phi3) = (cft / p.steering.b_eff, cft / p.iz, crt / p.iz);
    let (sa, k1) = (sign_value(), kappa1(p));
    let mut a0 = Vec::new();
    let mut e1 = Vec::new();
    let mut b = None;
    for vx in [v_max, v_min] {
        let th = 1.0 / vx;
        let m = differential_steering(p, vx, cf0, cr0, KAPPA1, SIGN);
        a0.push(to_mat(&m.a));
        b = Some(to_mat(&m.b));
        e1.push(Mat::from_fn(3, 2, |r, c| match (r, c) {
            (0, 0) => sa * k1 * phi1,
            (0, 1) => -sa * k1 * p.lf * phi1 * th,
            (1, 0) => p.lf * phi2,
            (1, 1) => -p.lf * p.lf * phi2 * th,
            (2, 1) => -p.lr * p.lr * phi3 * th,
            _ => 0.0,
        }));
    }
    let b = b.unwrap_or_else(|| Mat::zeros(2, 1));
    let c = Mat::from_fn(1, 2, |_, j| if j == 1 { 1.0 } else { 0.0 });
    let h = Mat::from_fn(2, 3, |r, c| match (r, c) {
        (0, 0) | (1, 1) | (1, 2) => 1.0,
        _ => 0.0,
    });
    OutputFeedbackPlant::new(
        a0,
        b,
        Mat::identity(2, 2),
        c.clone(),
        c,
        h,
        e1,
        SchedulingMap::InverseSpeed { v_min, v_max },
    )
    .map_err(AppError::design("chapter 5 design plant"))
}

/// The desired yaw rate (5.43) `r_r = vx δ_h / (L (1 + k_us vx²))` \[rad/s\].
pub fn yaw_rate_reference(p: &VehicleParams, vx: f64, delta_h: f64) -> f64 {
    vx * delta_h / ((p.lf + p.lr) * (1.0 + K_US * vx * vx))
}

#[cfg(test)]
mod tests {
    use super::*;
    use lpvev_vehicle::presets;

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
