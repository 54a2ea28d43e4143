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
//! sign `s_a = −1` used by the simulator (docs/theory/ch5.md#aligning-moment).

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::presets;

    /// Chapter-5 vertex matrices of the independent prototype (docs/theory/ch5.md#checks), with the
    /// chapter's own defaults l = 0.10 m, r_σ = 0.05 m, l_s = 0.80 m.
    #[test]
    fn reproduces_chapter5_reference_vertices() {
        let mut p = presets::car_ch5();
        p.tyre_front.half_contact_length = 0.10;
        p.steering.r_sigma = 0.05;
        p.tf = 1.6;
        let (cf, cr) = (p.cf(), p.cr());
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-4 * b.abs().max(1.0);
        let book40 = differential_steering(&p, 40.0, cf, cr, Kappa1Mode::Book, AligningSign::Book);
        let book20 = differential_steering(&p, 20.0, cf, cr, Kappa1Mode::Book, AligningSign::Book);
        let phys40 = differential_steering(
            &p,
            40.0,
            cf,
            cr,
            Kappa1Mode::Physical,
            AligningSign::Restoring,
        );
        let phys20 = differential_steering(
            &p,
            20.0,
            cf,
            cr,
            Kappa1Mode::Physical,
            AligningSign::Restoring,
        );
        for (m, a) in [
            (&book40, [[2.6667, -0.08667], [52.0, -3.65]]),
            (&book20, [[2.6667, -0.17333], [52.0, -7.3]]),
            (&phys40, [[-26.667, 0.86667], [52.0, -3.65]]),
            (&phys20, [[-26.667, 1.7333], [52.0, -7.3]]),
        ] {
            for i in 0..2 {
                for j in 0..2 {
                    assert!(close(m.a[i][j], a[i][j]), "{:?} vs {:?}", m.a, a);
                }
            }
            assert!(close(m.b[0][0], 6.25e-4) && close(m.b[1][0], 5e-4));
        }
    }
}
