//! The chapter-7 design model against the golden numbers of docs/theory/ch7.md (T7-01 …
//! T7-04) and the exactness of the uncertainty decomposition.

use approx::assert_relative_eq;
use lpvev_apps::ch7::exact_plant;
use lpvev_apps::ch7::model::{inverse_midpoint, DesignData};

fn close(m: &faer::Mat<f64>, want: &[[f64; 2]], tol: f64) {
    for (i, row) in want.iter().enumerate() {
        for (j, &w) in row.iter().enumerate() {
            assert!(
                (m[(i, j)] - w).abs() <= tol * w.abs().max(1.0),
                "({i},{j}): {} vs {w}",
                m[(i, j)]
            );
        }
    }
}

#[test]
fn decomposition_matches_the_spec_golden_values() {
    // golden values of docs/theory/ch7.md#decomposition (A7-01, A7-02, Table 7.1)
    let d = DesignData::default();
    let (q0, qt) = inverse_midpoint(d.m_range);
    let (j0, jt) = inverse_midpoint(d.iz_range);
    assert_relative_eq!(1.0 / q0, 1028.571, max_relative = 1e-6);
    assert_relative_eq!(1.0 / qt, 7200.0, max_relative = 1e-9);
    assert_relative_eq!(1.0 / j0, 1371.429, max_relative = 1e-6);
    assert_relative_eq!(1.0 / jt, 9600.0, max_relative = 1e-9);
    let (b1, b1t) = d.b1();
    assert_relative_eq!(b1[(1, 0)], 7.291667e-4, max_relative = 1e-6);
    assert_relative_eq!(b1t[(1, 0)], 1.041667e-4, max_relative = 1e-6);
    let [a, at, b2, b2t] = d.decomposition(0.2, 0.04);
    close(&a, &[[-9.530556, -0.878333], [2.28125, -7.147917]], 1e-6);
    close(&at, &[[-4.047222, 0.051667], [0.96875, -3.035417]], 1e-5);
    assert_relative_eq!(b2[(0, 0)], 4.461111, max_relative = 1e-6);
    assert_relative_eq!(b2[(1, 0)], 16.729167, max_relative = 1e-6);
    assert_relative_eq!(b2t[(0, 0)], 1.894444, max_relative = 1e-6);
    assert_relative_eq!(b2t[(1, 0)], 7.104167, max_relative = 1e-6);
    let v = 35.0;
    let [a, at, b2, b2t] = d.decomposition(1.0 / v, 1.0 / (v * v));
    close(&a, &[[-1.361508, -0.997517], [2.28125, -1.021131]], 1e-6);
    close(&at, &[[-0.578175, 0.001054], [0.96875, -0.433631]], 1e-4);
    assert_relative_eq!(b2[(0, 0)], 0.637302, max_relative = 1e-6);
    assert_relative_eq!(b2t[(0, 0)], 0.270635, max_relative = 1e-5);
}

#[test]
fn decomposition_is_exact_for_the_bilinear_family() {
    // T7-03: A(v; N_c, N_m) = A† + Ã N† with N† from docs/theory/ch7.md#decomposition, |N†| ≤ 1.
    let d = DesignData::default();
    let (c, nu) = (d.c_rel, 1.0 / 7.0);
    for &v in &[5.0, 11.0, 23.0, 35.0] {
        let [a, at, b2, b2t] = d.decomposition(1.0 / v, 1.0 / (v * v));
        for i in 0..=20 {
            for j in 0..=20 {
                let nc = -1.0 + 0.1 * i as f64;
                let nm = -1.0 + 0.1 * j as f64;
                let nd = (c * nc + nu * nm + c * nu * (nc * nm - 1.0)) / (c + nu);
                assert!(nd.abs() <= 1.0 + 1e-12);
                let (ae, _, b2e) = exact_plant(&d, v, nc, nm);
                for r in 0..2 {
                    for k in 0..2 {
                        let rep = a[(r, k)] + at[(r, k)] * nd;
                        assert!((ae[(r, k)] - rep).abs() < 1e-9 * ae[(r, k)].abs().max(1.0));
                    }
                    let rep = b2[(r, 0)] + b2t[(r, 0)] * nd;
                    assert!((b2e[(r, 0)] - rep).abs() < 1e-9 * b2e[(r, 0)].abs().max(1.0));
                }
            }
        }
    }
}

#[test]
fn bicycle_steady_state_and_poles_match_the_closed_forms() {
    // T7-01 at 20 m/s: r/δ = 6.7073 1/s and the closed form of β/δ.
    let d = DesignData::default();
    let v = 20.0;
    let (a, _, b2) = d.bicycle(d.cf0, d.cr0, 900.0, 1200.0, v);
    // x_ss = −A⁻¹ B₂ (2 × 2 inverse by hand)
    let det = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)];
    let beta = -(a[(1, 1)] * b2[(0, 0)] - a[(0, 1)] * b2[(1, 0)]) / det;
    let r = -(-a[(1, 0)] * b2[(0, 0)] + a[(0, 0)] * b2[(1, 0)]) / det;
    let l = d.l();
    let k = d.k_us();
    assert_relative_eq!(k, 1.227e-3, max_relative = 1e-3);
    assert_relative_eq!(r, v / (l * (1.0 + k * v * v)), max_relative = 1e-9);
    assert_relative_eq!(r, 6.7073, max_relative = 1e-4);
    let beta_cf = (d.lr / l - 900.0 * d.lf * v * v / (l * l * d.cr0)) / (1.0 + k * v * v);
    assert_relative_eq!(beta, beta_cf, max_relative = 1e-9);
    assert_relative_eq!(beta, -2.0793, max_relative = 1e-4);
    // eigenvalues −2.28 ± 1.54j
    let tr = a[(0, 0)] + a[(1, 1)];
    let disc = tr * tr / 4.0 - det;
    assert!(disc < 0.0);
    assert!((tr / 2.0 + 2.28).abs() < 0.01 && ((-disc).sqrt() - 1.54).abs() < 0.01);
    // the reference (7.64) is this steady state; the friction limit caps it
    assert_relative_eq!(d.yaw_reference(v, 1.0, None), r, max_relative = 1e-12);
    assert_relative_eq!(
        d.yaw_reference(v, 1.0, Some(0.2)),
        0.85 * 0.2 * 9.81 / v,
        max_relative = 1e-12
    );
}

#[test]
fn scheduling_weights_match_the_spec_example() {
    // T7-04 at 20 m/s; chapter-2 vertex order (ρmax,ρmax), (ρ1min,ρ2max), (ρ1max,ρ2min), (min,min)
    // is the reverse of lpv's rectangle order.
    let d = DesignData::default();
    let w = d.map().weights(&[20.0]).unwrap();
    let want = [0.837402, 0.119629, 0.037598, 0.005371];
    for (a, b) in w.iter().zip(want) {
        assert!((a - b).abs() < 1e-6, "{w:?}");
    }
}
