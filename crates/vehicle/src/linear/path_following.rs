//! Chapter-6 path-following model (6.9)–(6.10).
//!
//! `x = [e, e_ψ, β, r]ᵀ` (lateral error, heading error, sideslip, yaw rate),
//! `u = δ_f`, disturbance `w = [d_1, −ρ v_x, d_2, d_3]ᵀ` entering through `I_4`:
//!
//! ```text
//! A = [ 0  v_x  v_x  0   ]      B = [ 0  ]
//!     [ 0  0    0    1   ]          [ 0  ]
//!     [ 0  0    a11  a12 ]          [ b1 ]
//!     [ 0  0    a21  a22 ]          [ b2 ]
//! ```
//!
//! with the bicycle entries `a_ij`, `b_i` of [`super::bicycle()`].

use super::{bicycle, LinearModel};
use crate::params::VehicleParams;

/// The 4-state path-following model.
pub type PathFollowing = LinearModel<4, 1>;

/// Builds (6.10) at speed `vx` with axle stiffnesses `cf`, `cr` [N/rad].
pub fn path_following(p: &VehicleParams, vx: f64, cf: f64, cr: f64) -> PathFollowing {
    let bi = bicycle(p, vx, cf, cr);
    let a = bi.a;
    LinearModel {
        a: [
            [0.0, vx, vx, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [0.0, 0.0, a[0][0], a[0][1]],
            [0.0, 0.0, a[1][0], a[1][1]],
        ],
        b: [[0.0], [0.0], [bi.b[0][0]], [bi.b[1][0]]],
        states: ["e [m]", "e_psi [rad]", "beta [rad]", "r [rad/s]"],
        inputs: ["delta_f [rad]"],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::presets;

    /// (6.10) at 25 m/s for the chapter-6 car: kinematic rows and the bicycle block.
    #[test]
    fn structure_and_bicycle_block() {
        let p = presets::car_ch6();
        let m = path_following(&p, 25.0, p.cf(), p.cr());
        let (cf, cr, mass, iz) = (40_000.0, 40_000.0, 1500.0, 2500.0);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
        assert_eq!(m.a[0], [0.0, 25.0, 25.0, 0.0]);
        assert_eq!(m.a[1], [0.0, 0.0, 0.0, 1.0]);
        assert!(close(m.a[2][2], -(cf + cr) / (mass * 25.0)));
        assert!(close(
            m.a[2][3],
            -1.0 - (1.3 * cf - 1.4 * cr) / (mass * 625.0)
        ));
        assert!(close(m.a[3][2], (1.4 * cr - 1.3 * cf) / iz));
        assert!(close(m.a[3][3], -(1.69 * cf + 1.96 * cr) / (iz * 25.0)));
        assert!(close(m.b[2][0], cf / (mass * 25.0)) && close(m.b[3][0], 1.3 * cf / iz));
    }
}
