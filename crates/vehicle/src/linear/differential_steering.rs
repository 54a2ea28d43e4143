//! Chapter-5 differential-steering design model (5.13)–(5.14).
//!
//! `x = [δ, r]ᵀ`, `u = ΔM_1 = (F_x,fr − F_x,fl) l_s`:
//!
//! ```text
//! A = [ s_a κ1 C_f/b_eff     −s_a κ1 C_f l_f/(v_x b_eff) ]     B = [ κ2/b_eff ]
//!     [ C_f l_f/I_z          −(C_f l_f² + C_r l_r²)/(v_x I_z) ]       [ 1/I_z    ]
//! ```
//!
//! with `κ2 = r_σ/l_s` and the aligning-moment coefficient κ1 (5.8). The book
//! prints `κ1 = l²/3` and `s_a = +1`; the physically consistent brush model gives
//! `κ1 = l/3` (pneumatic trail, `l` the half contact length) and the restoring
//! sign `s_a = −1` used by the simulator (spec ch5 §A.2).

use super::LinearModel;
use crate::params::VehicleParams;

/// Model of the chapter-5 steering dynamics.
pub type DifferentialSteering = LinearModel<2, 1>;

/// Which κ1 to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kappa1Mode {
    /// κ1 = l²/3 as printed (formula-reproduction tests).
    Book,
    /// κ1 = l/3, the brush-model pneumatic trail (default, matches the plant).
    Physical,
}

/// Sign of the aligning moment in the steering equation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AligningSign {
    /// s_a = +1 (book, destabilising).
    Book,
    /// s_a = −1 (restoring, matches the plant).
    Restoring,
}

/// Builds (5.14) at speed `vx` with axle stiffnesses `cf`, `cr` [N/rad].
pub fn differential_steering(
    p: &VehicleParams,
    vx: f64,
    cf: f64,
    cr: f64,
    kappa1: Kappa1Mode,
    sign: AligningSign,
) -> DifferentialSteering {
    let l = p.tyre_front.half_contact_length;
    let k1 = match kappa1 {
        Kappa1Mode::Book => l * l / 3.0,
        Kappa1Mode::Physical => l / 3.0,
    };
    let sa = match sign {
        AligningSign::Book => 1.0,
        AligningSign::Restoring => -1.0,
    };
    let b = p.steering.b_eff;
    let ls = 0.5 * p.tf;
    let k2 = p.steering.r_sigma / ls;
    LinearModel {
        a: [
            [sa * k1 * cf / b, -sa * k1 * cf * p.lf / (vx * b)],
            [
                cf * p.lf / p.iz,
                -(cf * p.lf * p.lf + cr * p.lr * p.lr) / (vx * p.iz),
            ],
        ],
        b: [[k2 / b], [1.0 / p.iz]],
        states: ["delta [rad]", "r [rad/s]"],
        inputs: ["delta_m1 [N*m]"],
    }
}
