//! Unit tests of the parent module.

use super::*;

fn params() -> AllocationParams<f64> {
    AllocationParams::new(
        0.8,
        1.0,
        1.0,
        0.5,
        [0.0768; 4],
        [0.359, 0.359, 0.319, 0.319],
    )
}

#[test]
fn loads_sum_to_one_and_shift_the_right_way() {
    let p = params();
    let c0 = load_fractions(&p, 0.0, 0.0).unwrap();
    assert!(c0.iter().all(|&c| (c - 0.25).abs() < 1e-15));
    let c = load_fractions(&p, 3.0, 4.0).unwrap();
    assert!((c.iter().sum::<f64>() - 1.0).abs() < 1e-14);
    // a_x > 0 unloads the front (1, 2); a_y > 0 unloads the left (1, 3).
    assert!(c[0] + c[1] < 0.5 && c[0] < c[1] && c[2] < c[3]);
}

#[test]
fn yaw_moment_alone_pushes_right_wheels_forward() {
    // T7-13: M_z > 0, F_D = 0 ⇒ F_x2, F_x4 > 0 and F_x1, F_x3 < 0.
    let p = params();
    let f = allocate(&p, 0.0, 1000.0, &[0.25; 4], &[0.01; 4]).unwrap();
    assert!(
        f[1] > 0.0 && f[3] > 0.0 && f[0] < 0.0 && f[2] < 0.0,
        "{f:?}"
    );
}

/// Projected gradient on the box, an independent minimiser of (7.44).
fn projected_gradient(
    p: &AllocationParams<f64>,
    f_d: f64,
    m_z: f64,
    c: &[f64; 4],
    w: &[f64; 4],
    lo: &[f64; 4],
    hi: &[f64; 4],
) -> [f64; 4] {
    let b2 = [-p.ls, p.ls, -p.ls, p.ls];
    let grad = |x: &[f64; 4]| -> [f64; 4] {
        let s: f64 = x.iter().sum();
        let mz: f64 = (0..4).map(|k| b2[k] * x[k]).sum();
        core::array::from_fn(|k| {
            w[k] * x[k]
                + p.w_star * (x[k] - c[k] * f_d)
                + p.r1 * (s - f_d)
                + p.r2 * b2[k] * (mz - m_z)
        })
    };
    // step 1/L with L ≥ λ_max(M) (Gershgorin bound)
    let lmax = 4.0 * (p.r1 + p.r2 * p.ls * p.ls) + p.w_star + w.iter().cloned().fold(0.0, f64::max);
    let mut x = [0.0; 4];
    for _ in 0..200_000 {
        let g = grad(&x);
        for k in 0..4 {
            x[k] = (x[k] - g[k] / lmax).clamp(lo[k], hi[k]);
        }
    }
    x
}

#[test]
fn bounded_allocation_is_the_box_minimiser() {
    let p = params();
    let c = load_fractions(&p, -4.0, 3.0).unwrap();
    let cases = [
        (
            -4000.0,
            1500.0,
            [0.01, 0.2, 0.01, 4.0],
            [-900.0, -1200.0, -400.0, -800.0],
            [300.0, 300.0, 100.0, 300.0],
        ),
        (
            1200.0,
            600.0,
            [4.0, 0.01, 0.5, 0.01],
            [-100.0, -500.0, -300.0, -500.0],
            [50.0, 400.0, 300.0, 250.0],
        ),
        (-2000.0, -800.0, [0.01; 4], [-600.0; 4], [600.0; 4]),
    ];
    for (f_d, m_z, w, lo, hi) in cases {
        let x = allocate_bounded(&p, f_d, m_z, &c, &w, &lo, &hi).unwrap();
        let y = projected_gradient(&p, f_d, m_z, &c, &w, &lo, &hi);
        for k in 0..4 {
            assert!(x[k] >= lo[k] && x[k] <= hi[k]);
            assert!(
                (x[k] - y[k]).abs() < 1e-6 * (1.0 + y[k].abs()),
                "{x:?} vs {y:?}"
            );
        }
    }
    // inactive bounds: exactly (7.48)
    let w = [0.01; 4];
    let free = allocate(&p, -1000.0, 300.0, &c, &w).unwrap();
    let x = allocate_bounded(&p, -1000.0, 300.0, &c, &w, &[-1e4; 4], &[1e4; 4]).unwrap();
    assert_eq!(free, x);
}

#[test]
fn bounded_allocation_in_f32_matches_f64() {
    let p64 = params();
    let p32 = AllocationParams::<f32>::new(
        0.8,
        1.0,
        1.0,
        0.5,
        [0.0768; 4],
        [0.359, 0.359, 0.319, 0.319],
    );
    let (lo, hi) = (
        [-900.0, -1200.0, -400.0, -800.0],
        [300.0, 300.0, 100.0, 300.0],
    );
    let w = [0.01, 0.2, 0.01, 4.0];
    let c = [0.3, 0.3, 0.2, 0.2];
    let x = allocate_bounded(&p64, -4000.0, 1500.0, &c, &w, &lo, &hi).unwrap();
    let f = |a: [f64; 4]| a.map(|v| v as f32);
    let y = allocate_bounded(&p32, -4000.0, 1500.0, &f(c), &f(w), &f(lo), &f(hi)).unwrap();
    for k in 0..4 {
        assert!(
            (x[k] - y[k] as f64).abs() < 1e-3 * (1.0 + x[k].abs()),
            "{x:?} vs {y:?}"
        );
    }
}

#[test]
fn feasible_demand_prefers_the_yaw_moment() {
    let p = params();
    let lo = [-500.0, -800.0, -300.0, -900.0];
    let hi = [100.0, 200.0, 50.0, 150.0];
    // reachable: unchanged
    assert_eq!(
        feasible_demand(&p, -1000.0, 200.0, &lo, &hi).unwrap(),
        (-1000.0, 200.0)
    );
    // too much braking with a yaw moment: M_z kept, F_D limited
    let (f, m) = feasible_demand(&p, -5000.0, 400.0, &lo, &hi).unwrap();
    assert_eq!(m, 400.0);
    // most braking with S_R − S_L = 500 N: S_L = −800 (its floor), S_R = −300
    assert!((f + 1100.0).abs() < 1e-9, "{f}");
    // an unreachable moment is limited to hi_R − lo_L
    let (_, m) = feasible_demand(&p, 0.0, 1e5, &lo, &hi).unwrap();
    assert!((m - p.ls * (350.0 + 800.0)).abs() < 1e-9);
    assert!(feasible_demand(&p, 0.0, 0.0, &hi, &lo).is_err());
}

#[test]
fn margin_is_floored_and_finite() {
    let psi = slip_circle_margin(1.0, 2.0, 0.08, 0.3, 0.05);
    assert_eq!(psi, 0.05);
    assert!(slip_weight(psi, 0.01, 2).is_finite());
    assert!(load_fractions(&params(), f64::NAN, 0.0).is_err());
}
