//! Normal loads: static share plus longitudinal and lateral transfer
//! (docs/theory/simulator.md#loads, R-06).
//!
//! With `L = l_f + l_r`, `χ_f = l_r/L` (AS-04) and `χ_r = 1 − χ_f`:
//!
//! `F_z,1/2 = m g l_r/(2L) − m h a_x,f/(2L) ∓ χ_f m h a_y,f/t_f`,
//! `F_z,3/4 = m g l_f/(2L) + m h a_x,f/(2L) ∓ χ_r m h a_y,f/t_r`,
//!
//! upper sign on the left wheels (1, 3), computed from the filtered accelerations
//! so there is no algebraic loop. `Σ F_z = m g` exactly while no wheel is lifted;
//! loads are clamped at 0.

use crate::params::{VehicleParams, G};

/// Loads `[fl, fr, rl, rr]` `[N]` for filtered accelerations `axf`, `ayf` [m/s²].
/// Road grade θ reduces the normal force to `m g cos θ`.
#[inline]
pub fn normal_loads(p: &VehicleParams, axf: f64, ayf: f64) -> [f64; 4] {
    normal_loads_cos(p, p.grade.cos(), axf, ayf)
}

/// [`normal_loads`] with `cos θ` precomputed.
#[inline(always)]
pub(crate) fn normal_loads_cos(p: &VehicleParams, cos_grade: f64, axf: f64, ayf: f64) -> [f64; 4] {
    let l = p.wheelbase();
    let mg = p.m * G * cos_grade;
    let chi_f = p.lr / l;
    let long = p.m * p.h_cg * axf / (2.0 * l);
    let lat_f = chi_f * p.m * p.h_cg * ayf / p.tf;
    let lat_r = (1.0 - chi_f) * p.m * p.h_cg * ayf / p.tr;
    let front = mg * p.lr / (2.0 * l) - long;
    let rear = mg * p.lf / (2.0 * l) + long;
    [
        (front - lat_f).max(0.0),
        (front + lat_f).max(0.0),
        (rear - lat_r).max(0.0),
        (rear + lat_r).max(0.0),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::presets;

    #[test]
    fn loads_sum_to_weight_and_transfer_has_the_right_sign() {
        let p = presets::car_ch5();
        let f = normal_loads(&p, 2.0, 3.0);
        let sum: f64 = f.iter().sum();
        assert!((sum - p.m * G).abs() < 1e-9 * sum);
        // Accelerating loads the rear; turning left (a_y > 0) loads the right side.
        assert!(f[2] + f[3] > 2.0 * p.fz_static_rear() && f[0] + f[1] < 2.0 * p.fz_static_front());
        assert!(f[1] > f[0] && f[3] > f[2]);
        // Lateral transfer of the front axle: χ_f m h a_y / t_f per side.
        let expected = p.lr / p.wheelbase() * p.m * p.h_cg * 3.0 / p.tf;
        assert!(((f[1] - f[0]) / 2.0 - expected).abs() < 1e-9);
    }
}
