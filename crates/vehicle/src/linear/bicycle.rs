//! Two-degree-of-freedom bicycle model (book (1.52)–(1.53), (6.7), (7.7)).
//!
//! `x = [β, r]ᵀ`, `u = [δ, M_z]ᵀ`:
//!
//! ```text
//! A(v_x) = [ −(C_f + C_r)/(m v_x)       (C_r l_r − C_f l_f)/(m v_x²) − 1 ]
//!          [ (C_r l_r − C_f l_f)/I_z    −(C_f l_f² + C_r l_r²)/(I_z v_x)  ]
//! B(v_x) = [ C_f/(m v_x)   0     ]
//!          [ C_f l_f/I_z   1/I_z ]
//! ```
//!
//! Steady state (closed form): `r/δ = v/(L(1 + K v²))`,
//! `β/δ = (l_r/L − m l_f v²/(L² C_r))/(1 + K v²)`,
//! `K = m(l_r C_r − l_f C_f)/(L² C_f C_r)`.

use super::LinearModel;
use crate::params::VehicleParams;

/// The bicycle model at one speed.
pub type Bicycle = LinearModel<2, 2>;

/// Builds `A(v_x)`, `B(v_x)` with the axle stiffnesses `cf`, `cr` [N/rad]
/// (pass `p.cf()`, `p.cr()` for the nominal plant).
pub fn bicycle(p: &VehicleParams, vx: f64, cf: f64, cr: f64) -> Bicycle {
    let (m, iz, lf, lr) = (p.m, p.iz, p.lf, p.lr);
    LinearModel {
        a: [
            [
                -(cf + cr) / (m * vx),
                (cr * lr - cf * lf) / (m * vx * vx) - 1.0,
            ],
            [
                (cr * lr - cf * lf) / iz,
                -(cf * lf * lf + cr * lr * lr) / (iz * vx),
            ],
        ],
        b: [[cf / (m * vx), 0.0], [cf * lf / iz, 1.0 / iz]],
        states: ["beta [rad]", "r [rad/s]"],
        inputs: ["delta [rad]", "mz [N*m]"],
    }
}

/// Closed-form steady-state gains of the bicycle model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SteadyState {
    /// Yaw-rate gain r/δ [1/s].
    pub yaw_rate_gain: f64,
    /// Sideslip gain β/δ.
    pub sideslip_gain: f64,
    /// Stability factor K [s²/m²].
    pub stability_factor: f64,
}

/// `r/δ`, `β/δ` and K at speed `v` [m/s] for axle stiffnesses `cf`, `cr`.
pub fn bicycle_steady_state(p: &VehicleParams, v: f64, cf: f64, cr: f64) -> SteadyState {
    let l = p.wheelbase();
    let k = p.m * (p.lr * cr - p.lf * cf) / (l * l * cf * cr);
    let den = 1.0 + k * v * v;
    SteadyState {
        yaw_rate_gain: v / (l * den),
        sideslip_gain: (p.lr / l - p.m * p.lf * v * v / (l * l * cr)) / den,
        stability_factor: k,
    }
}

/// Steady state when the tyres carry a pneumatic trail `t_p` `[m]` whose aligning
/// moments act on the body (the plant with `aligning_moment_in_yaw`): the slip
/// kinematics keep `l_f`, `l_r`, but the lateral forces act at `l_f − t_p` and
/// `l_r + t_p`. Moment balance gives `F_yf = m v r l_r'/L`, `F_yr = m v r l_f'/L`, so
/// `r/δ = v/(L(1 + K' v²))`, `K' = m(l_r' C_r − l_f' C_f)/(L² C_f C_r)`, and
/// `β/δ = (r/δ)(l_r/v − m v l_f'/(L C_r))`. With `t_p = 0` this is [`bicycle_steady_state`].
pub fn bicycle_steady_state_with_trail(
    p: &VehicleParams,
    v: f64,
    cf: f64,
    cr: f64,
    trail: f64,
) -> SteadyState {
    let l = p.wheelbase();
    let (lf_m, lr_m) = (p.lf - trail, p.lr + trail);
    let k = p.m * (lr_m * cr - lf_m * cf) / (l * l * cf * cr);
    let r_gain = v / (l * (1.0 + k * v * v));
    SteadyState {
        yaw_rate_gain: r_gain,
        sideslip_gain: r_gain * (p.lr / v - p.m * v * lf_m / (l * cr)),
        stability_factor: k,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::presets;

    /// Golden values of V-10 (docs/theory/simulator.md#validation), and the closed form agrees with
    /// −A⁻¹B.
    #[test]
    fn steady_state_golden_values_and_matrix_consistency() {
        let cases = [
            (
                presets::fwia_ch7(),
                [4.4534, 6.7073, 7.1274],
                [-0.3563, -2.0793, -3.6112],
            ),
            (
                presets::car_ch5(),
                [3.6108, 6.7164, 9.0226],
                [0.1795, -0.7425, -2.0226],
            ),
            (
                presets::car_ch6(),
                [3.5225, 6.1433, 7.5949],
                [-0.1429, -1.7884, -3.7595],
            ),
        ];
        for (p, r_gold, b_gold) in cases {
            for (k, v) in [10.0, 20.0, 30.0].into_iter().enumerate() {
                let ss = bicycle_steady_state(&p, v, p.cf(), p.cr());
                assert!(
                    (ss.yaw_rate_gain / r_gold[k] - 1.0).abs() < 1e-4,
                    "{} {v}",
                    p.name
                );
                assert!(
                    (ss.sideslip_gain / b_gold[k] - 1.0).abs() < 1e-3,
                    "{} {v}",
                    p.name
                );
                let x = bicycle(&p, v, p.cf(), p.cr())
                    .steady_state(&[1.0, 0.0])
                    .unwrap();
                assert!((x[0] - ss.sideslip_gain).abs() < 1e-9);
                assert!((x[1] - ss.yaw_rate_gain).abs() < 1e-9);
            }
        }
    }

    /// Chapter-7 eigenvalues at 20 m/s: −2.28 ± 1.54j.
    #[test]
    fn ch7_eigenvalues() {
        let p = presets::fwia_ch7();
        let a = bicycle(&p, 20.0, p.cf(), p.cr()).a;
        let tr = a[0][0] + a[1][1];
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        let re = tr / 2.0;
        let im = (det - re * re).sqrt();
        assert!(
            (re + 2.28).abs() < 0.01 && (im - 1.54).abs() < 0.01,
            "{re} {im}"
        );
    }
}
