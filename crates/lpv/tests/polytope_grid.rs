//! The weighted vertex system against the exact model on a dense speed grid.
//!
//! Truth is the model evaluated directly at `vx` (the force balance, via
//! `matrices_at_speed`), never the polytope: wherever the polytope is exact
//! (rectangle, trapezoid, triangle/chord, the 1/vx polytope, the ACC box),
//! `Σ ηᵢ(vx) (Aᵢ, Bᵢ)` must equal `(A(vx), B(vx))` to rounding; for the
//! two approximate polytopes (two-vertex chord, Taylor) the error must stay
//! within `premise error bound × ‖∂A/∂ρ₂‖` and come close to it.

use faer::Mat;
use lpvev_lpv::model::{AccParams, BicycleMatrices, BicycleParams};
use lpvev_lpv::{PolytopicSystem, SchedulingMap, VertexSystem};

const GRID: usize = 2001;

fn max_abs_diff(x: &Mat<f64>, y: &Mat<f64>) -> f64 {
    let mut m = 0.0f64;
    for j in 0..x.ncols() {
        for i in 0..x.nrows() {
            m = m.max((x[(i, j)] - y[(i, j)]).abs());
        }
    }
    m
}

fn speed_maps(v_min: f64, v_max: f64) -> Vec<SchedulingMap> {
    vec![
        SchedulingMap::InverseSpeedRectangle { v_min, v_max },
        SchedulingMap::InverseSpeedTrapezoid { v_min, v_max },
        SchedulingMap::InverseSpeedTriangle { v_min, v_max },
        SchedulingMap::InverseSpeedTwoVertex { v_min, v_max },
        SchedulingMap::Taylor { v_min, v_max },
    ]
}

#[test]
fn bicycle_polytopes_reproduce_the_model_or_bound_the_error() {
    for p in [BicycleParams::egv(), BicycleParams::passenger_car()] {
        let (v_min, v_max) = (if p == BicycleParams::egv() { 1.0 } else { 10.0 }, 30.0);
        // ∂A/∂ρ₂ has the single entry (C_r l_r − C_f l_f)/m at (1, 2).
        let a_rho2 = ((p.cr * p.lr - p.cf * p.lf) / p.m).abs();
        for map in speed_maps(v_min, v_max) {
            let sys = p.state_feedback_polytope(map.clone(), 1e-3).unwrap();
            let bound = map.premise_error_bound()[1] * a_rho2;
            let (mut worst_a, mut worst_b, mut scale) = (0.0f64, 0.0f64, 0.0f64);
            for k in 0..GRID {
                let vx = v_min + (v_max - v_min) * k as f64 / (GRID - 1) as f64;
                let frozen = sys.at(&[vx]).unwrap();
                let BicycleMatrices { a, b1, b2 } = p.matrices_at_speed(vx).unwrap();
                worst_a = worst_a.max(max_abs_diff(&frozen.a, &a));
                worst_b = worst_b
                    .max(max_abs_diff(&frozen.b, &b1))
                    .max(max_abs_diff(&frozen.e, &b2));
                scale = scale.max(a.norm_max()).max(b2.norm_max());
            }
            let rounding = 1e-13 * scale;
            assert!(worst_b <= rounding, "{map:?}: B error {worst_b}");
            if map.is_exact() {
                assert!(
                    worst_a <= rounding,
                    "{map:?}: A error {worst_a:e} on an exact polytope"
                );
            } else {
                assert!(
                    worst_a <= bound + rounding,
                    "{map:?}: A error {worst_a} > bound {bound}"
                );
                assert!(
                    worst_a >= 0.99 * bound,
                    "{map:?}: bound {bound} not tight ({worst_a})"
                );
            }
        }
    }
}

#[test]
fn inverse_speed_polytope_is_exact_for_models_affine_in_one_over_vx() {
    // A chapter-5-like model A(vx) = A₀ + A₁/vx on vx ∈ [20, 40].
    let a0 = Mat::from_fn(2, 2, |i, j| [[0.3, -1.0], [2.0, -0.5]][i][j]);
    let a1 = Mat::from_fn(2, 2, |i, j| [[-40.0, 8.0], [0.0, -70.0]][i][j]);
    let model = |rho1: f64| VertexSystem {
        a: Mat::from_fn(2, 2, |i, j| a0[(i, j)] + rho1 * a1[(i, j)]),
        b: Mat::from_fn(2, 1, |i, _| [0.0, 1.0][i]),
        e: Mat::from_fn(2, 1, |i, _| [1.0, rho1][i]),
        c: Mat::identity(2, 2),
        d: Mat::zeros(2, 1),
        f: Mat::zeros(2, 1),
    };
    let map = SchedulingMap::InverseSpeed {
        v_min: 20.0,
        v_max: 40.0,
    };
    let sys = PolytopicSystem::from_premises(map, |rho| Ok(model(rho[0]))).unwrap();
    for k in 0..GRID {
        let vx = 20.0 + 20.0 * k as f64 / (GRID - 1) as f64;
        let frozen = sys.at(&[vx]).unwrap();
        let truth = model(1.0 / vx);
        assert!(max_abs_diff(&frozen.a, &truth.a) < 1e-13);
        assert!(max_abs_diff(&frozen.e, &truth.e) < 1e-15);
    }
    let h = sys.weights(&[40.0]).unwrap();
    assert_eq!(h, vec![1.0, 0.0]);
}

#[test]
fn acc_box_is_exact() {
    let p = AccParams::default();
    let sys = p.polytope().unwrap();
    for k in 0..GRID {
        let vx = 5.0 + 25.0 * k as f64 / (GRID - 1) as f64;
        let frozen = sys.at(&[vx]).unwrap();
        let truth = p.vertex_at_speed(vx).unwrap();
        assert!(max_abs_diff(&frozen.a, &truth.a) < 1e-16);
        assert_eq!(frozen.b, truth.b);
    }
}

#[test]
fn vertex_systems_are_validated() {
    let good = AccParams::default().vertex_at_speed(10.0).unwrap();
    let mut bad = good.clone();
    bad.e = Mat::zeros(3, 1);
    let err = PolytopicSystem::new(
        vec![good.clone(), bad],
        SchedulingMap::Box {
            lower: vec![0.0],
            upper: vec![1.0],
        },
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("vertex 2") && err.to_string().contains("`E`"),
        "{err}"
    );
    let mut nan = good.clone();
    nan.a[(0, 1)] = f64::NAN;
    let err = PolytopicSystem::lti(nan).unwrap_err();
    assert!(err.to_string().contains("non-finite"), "{err}");
    let err = PolytopicSystem::new(
        vec![good],
        SchedulingMap::Box {
            lower: vec![0.0],
            upper: vec![1.0],
        },
    )
    .unwrap_err();
    assert!(err.to_string().contains("got 1, expected 2"), "{err}");
}

#[test]
fn two_vertex_polytope_plus_its_remainder_is_the_exact_model() {
    // docs/theory/ch1.md#polytope-two-vertex: A(vx) = Σ ηᵢ Aᵢ + E_Δ N₂ F_Δ,
    // N₂ = 1 − 8 s(1 − s) ∈ [−1, 1].
    let p = BicycleParams::egv();
    let (v_min, v_max) = (1.0, 10.0);
    let sys = p
        .observer_polytope(SchedulingMap::InverseSpeedTwoVertex { v_min, v_max })
        .unwrap();
    let rem = p.two_vertex_remainder(&sys).unwrap();
    let (e, f) = (&rem.e()[0], &rem.f()[0]);
    let (a, b) = (1.0 / v_max, 1.0 / v_min);
    for k in 0..GRID {
        let vx = v_min + (v_max - v_min) * k as f64 / (GRID - 1) as f64;
        let s = (1.0 / vx - a) / (b - a);
        let n2 = 1.0 - 8.0 * s * (1.0 - s);
        assert!(n2.abs() <= 1.0 + 1e-15);
        let frozen = sys.at(&[vx]).unwrap();
        let model = &frozen.a + faer::Scale(n2) * (e * f);
        let truth = p.matrices_at_speed(vx).unwrap().a;
        assert!(
            max_abs_diff(&model, &truth) < 1e-12 * truth.norm_max(),
            "vx = {vx}"
        );
    }
}
