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
//! with the bicycle entries `a_ij`, `b_i` of [`super::bicycle`].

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
