//! Unit tests of the parent module.

use super::*;

fn speed_maps() -> Vec<SchedulingMap> {
    let (v_min, v_max) = (5.0, 30.0);
    vec![
        SchedulingMap::InverseSpeed { v_min, v_max },
        SchedulingMap::InverseSpeedRectangle { v_min, v_max },
        SchedulingMap::InverseSpeedTrapezoid { v_min, v_max },
        SchedulingMap::InverseSpeedTriangle { v_min, v_max },
        SchedulingMap::InverseSpeedTwoVertex { v_min, v_max },
        SchedulingMap::Taylor { v_min, v_max },
    ]
}

#[test]
fn weights_lie_on_the_simplex_and_interpolate_the_premises() {
    for map in speed_maps() {
        let verts = map.vertex_premises();
        let err = map.premise_error_bound();
        for theta in map.grid(1001) {
            let eta = map.weights(&theta).unwrap();
            assert!(eta.iter().all(|&e| e >= -1e-15), "{map:?} {eta:?}");
            assert!((eta.iter().sum::<f64>() - 1.0).abs() < 1e-14);
            let rho = map.premises(&theta).unwrap();
            for k in 0..rho.len() {
                let interp: f64 = eta.iter().zip(&verts).map(|(e, v)| e * v[k]).sum();
                let tol = err[k] * (1.0 + 1e-9) + 1e-15;
                assert!((interp - rho[k]).abs() <= tol, "{map:?} vx {theta:?} k {k}");
            }
        }
    }
}

#[test]
fn approximation_error_bounds_are_attained() {
    // The bounds are tight: reached at the arc's midpoint (two-vertex) and
    // at the range ends (Taylor).
    for map in speed_maps().into_iter().filter(|m| !m.is_exact()) {
        let verts = map.vertex_premises();
        let worst = map
            .grid(4001)
            .iter()
            .map(|theta| {
                let eta = map.weights(theta).unwrap();
                let rho = map.premises(theta).unwrap();
                let interp: f64 = eta.iter().zip(&verts).map(|(e, v)| e * v[1]).sum();
                (interp - rho[1]).abs()
            })
            .fold(0.0, f64::max);
        let bound = map.premise_error_bound()[1];
        assert!(
            worst <= bound * (1.0 + 1e-9) && worst >= 0.999 * bound,
            "{map:?}: {worst} vs {bound}"
        );
    }
}

#[test]
fn chord_midpoint_is_not_the_middle_vertex() {
    // T3.1 (docs/theory/ch3.md#checks): the middle vertex lies below the chord midpoint.
    let map = SchedulingMap::chord_polytope(1.0, 10.0).unwrap();
    let (a, b) = (0.1, 1.0);
    let v = map.vertex_premises();
    assert!((v[1][0] - 0.55).abs() < 1e-15);
    assert!((v[1][1] - a * b).abs() < 1e-15);
    assert!(v[1][1] < 0.5 * (a * a + b * b));
    assert_eq!(map.weights(&[10.0]).unwrap(), vec![1.0, 0.0, 0.0]);
    assert_eq!(map.weights(&[1.0]).unwrap(), vec![0.0, 0.0, 1.0]);
}

#[test]
fn box_weights_are_kronecker_at_vertices_and_exact_for_multiaffine_data() {
    let map = SchedulingMap::Box {
        lower: vec![-1.0, 2.0, 0.0],
        upper: vec![1.0, 5.0, 0.5],
    };
    let verts = map.vertex_premises();
    for (k, v) in verts.iter().enumerate() {
        let eta = map.weights(v).unwrap();
        for (i, e) in eta.iter().enumerate() {
            assert!((e - if i == k { 1.0 } else { 0.0 }).abs() < 1e-15);
        }
    }
    // f(z) = 1 + z₁ − 2 z₂ z₃ + 3 z₁ z₂ z₃ is multi-affine.
    let f = |z: &[f64]| 1.0 + z[0] - 2.0 * z[1] * z[2] + 3.0 * z[0] * z[1] * z[2];
    for theta in map.grid(7) {
        let eta = map.weights(&theta).unwrap();
        let interp: f64 = eta.iter().zip(&verts).map(|(e, v)| e * f(v)).sum();
        assert!((interp - f(&theta)).abs() < 1e-12);
    }
}

#[test]
fn acc_rate_bounds_match_the_closed_form() {
    // docs/theory/ch1.md#acc-model: vx ∈ [5, 30], v̇x ∈ [−3.5, 2.5]: η̇₁ ∈ [−0.10, 0.14].
    let map = SchedulingMap::Box {
        lower: vec![5.0],
        upper: vec![30.0],
    };
    let r = map.weight_rate_bounds(&[(-3.5, 2.5)]).unwrap();
    assert!((r[0].0 + 0.10).abs() < 1e-15 && (r[0].1 - 0.14).abs() < 1e-15);
    assert!((r[1].0 + 0.14).abs() < 1e-15 && (r[1].1 - 0.10).abs() < 1e-15);
}

#[test]
fn box_rate_bounds_contain_sampled_rates_and_are_reached() {
    use rand::{Rng, SeedableRng};
    let map = SchedulingMap::Box {
        lower: vec![0.0, 1.0],
        upper: vec![2.0, 3.0],
    };
    let rates = [(-1.0, 0.5), (-0.2, 0.8)];
    let bounds = map.weight_rate_bounds(&rates).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let mut seen = [(f64::INFINITY, f64::NEG_INFINITY); 4];
    let h = 1e-6;
    for _ in 0..20000 {
        let th = [rng.gen_range(0.0..2.0), rng.gen_range(1.0..3.0)];
        let td = [
            rng.gen_range(rates[0].0..rates[0].1),
            rng.gen_range(rates[1].0..rates[1].1),
        ];
        let e0 = map.weights(&th).unwrap();
        let th1 = [
            (th[0] + h * td[0]).clamp(0.0, 2.0),
            (th[1] + h * td[1]).clamp(1.0, 3.0),
        ];
        let e1 = map.weights(&th1).unwrap();
        for i in 0..4 {
            let d = (e1[i] - e0[i]) / h;
            assert!(d >= bounds[i].0 - 1e-6 && d <= bounds[i].1 + 1e-6);
            seen[i] = (seen[i].0.min(d), seen[i].1.max(d));
        }
    }
    for i in 0..4 {
        assert!(seen[i].0 < bounds[i].0 * 0.8 || bounds[i].0 == 0.0);
        assert!(seen[i].1 > bounds[i].1 * 0.8 || bounds[i].1 == 0.0);
    }
}

#[test]
fn speed_slopes_match_finite_differences_and_rate_bounds_hold() {
    for map in speed_maps() {
        let rates = map.weight_rate_bounds(&[(-3.0, 2.0)]).unwrap();
        for theta in map.grid(301) {
            let vx = theta[0];
            let h = 1e-6 * vx;
            let (lo, hi) = ((vx - h).max(5.0), (vx + h).min(30.0));
            let e0 = map.weights(&[lo]).unwrap();
            let e1 = map.weights(&[hi]).unwrap();
            let g = map.weight_slopes_in_speed(vx);
            for i in 0..g.len() {
                let fd = (e1[i] - e0[i]) / (hi - lo);
                assert!(
                    (fd - g[i]).abs() < 1e-5 * (1.0 + g[i].abs()),
                    "{map:?} vx {vx} i {i}: {fd} vs {}",
                    g[i]
                );
                for vdot in [-3.0, 2.0] {
                    let r = g[i] * vdot;
                    assert!(r >= rates[i].0 && r <= rates[i].1);
                }
            }
        }
    }
    // Closed form for the 1/vx map: η̇₁ = v̇x/(vx²(b − a)).
    let map = SchedulingMap::InverseSpeed {
        v_min: 5.0,
        v_max: 30.0,
    };
    let r = map.weight_rate_bounds(&[(-3.0, 2.0)]).unwrap();
    let ba = 1.0 / 5.0 - 1.0 / 30.0;
    let exact = (-3.0 / (25.0 * ba), 2.0 / (25.0 * ba));
    assert!((r[0].0 - exact.0).abs() < 3e-3 * exact.0.abs());
    assert!((r[0].1 - exact.1).abs() < 3e-3 * exact.1.abs());
    assert!(r[0].0 <= exact.0 && r[0].1 >= exact.1);
}

#[test]
fn bad_ranges_and_parameters_are_named() {
    let err = SchedulingMap::InverseSpeed {
        v_min: 10.0,
        v_max: 5.0,
    }
    .weights(&[7.0])
    .unwrap_err();
    assert!(err.to_string().contains("v_max"), "{err}");
    let map = SchedulingMap::InverseSpeed {
        v_min: 5.0,
        v_max: 10.0,
    };
    assert!(map
        .weights(&[11.0])
        .unwrap_err()
        .to_string()
        .contains("outside"));
    assert!(map.weights(&[f64::NAN]).is_err());
    assert!(matches!(
        map.weights(&[5.0, 6.0]),
        Err(LpvError::Count { .. })
    ));
    // θ exactly at the bound (up to rounding) is accepted.
    assert_eq!(
        map.weights(&[10.0 * (1.0 + 1e-15)]).unwrap(),
        vec![1.0, 0.0]
    );
}
