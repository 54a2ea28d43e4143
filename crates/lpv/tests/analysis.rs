//! LMI analysis against independent truth: hand-solved cases
//! (docs/theory/ch1.md#checks), eigenvalues, and Bruinsma–Steinbuch H∞ norms.

mod common;

use common::{random_stable, rel_close};
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};
use lpvev_lmi::Settings;
use lpvev_lpv::analysis::{
    d_stability, l2_gain, poly_quadratic_stability, quadratic_stability, PoleRegion, RateVertices,
};
use lpvev_lpv::{PolytopicSystem, SchedulingMap, StateSpace, VertexSystem};
use rand::rngs::StdRng;
use rand::SeedableRng;

fn m2(rows: [[f64; 2]; 2]) -> Mat<f64> {
    Mat::from_fn(2, 2, |i, j| rows[i][j])
}

/// Vertices with only `A` set (one input, one disturbance, one output, all zero).
fn autonomous(a: Vec<Mat<f64>>, lower: f64, upper: f64) -> PolytopicSystem {
    let n = a[0].nrows();
    let verts = a
        .into_iter()
        .map(|a| VertexSystem {
            a,
            b: Mat::zeros(n, 1),
            e: Mat::zeros(n, 1),
            c: Mat::zeros(1, n),
            d: Mat::zeros(1, 1),
            f: Mat::zeros(1, 1),
        })
        .collect();
    PolytopicSystem::new(
        verts,
        SchedulingMap::Box {
            lower: vec![lower],
            upper: vec![upper],
        },
    )
    .unwrap()
}

fn max_eig(m: &Mat<f64>) -> f64 {
    let s = Mat::from_fn(m.nrows(), m.ncols(), |i, j| 0.5 * (m[(i, j)] + m[(j, i)]));
    *s.self_adjoint_eigenvalues(faer::Side::Lower)
        .unwrap()
        .last()
        .unwrap()
}

#[test]
fn theorem_1_1_hand_case_is_feasible_iff_a_below_two() {
    // A₁ = [[−1, a], [0, −1]], A₂ = Aᵀ₁: feasible iff |a| < 2 (docs/theory/ch1.md#checks);
    // for a ≥ 2 the midpoint has the eigenvalue −1 + a/2 ≥ 0.
    let s = Settings::default();
    let sys = |a: f64| {
        autonomous(
            vec![m2([[-1.0, a], [0.0, -1.0]]), m2([[-1.0, 0.0], [a, -1.0]])],
            0.0,
            1.0,
        )
    };
    let ok = quadratic_stability(&sys(1.99), &s).unwrap();
    for v in sys(1.99).vertices() {
        // Independent recheck of the certificate.
        let lyap = v.a.transpose() * &ok.p + &ok.p * &v.a;
        assert!(max_eig(&lyap) < 0.0);
    }
    let err = quadratic_stability(&sys(2.01), &s).unwrap_err();
    assert!(err.is_infeasible(), "{err}");
    assert!(quadratic_stability(&sys(2.5), &s)
        .unwrap_err()
        .is_infeasible());
}

#[test]
fn theorem_1_1_single_vertex_is_the_hurwitz_test() {
    let s = Settings::default();
    let stable = autonomous(vec![m2([[0.0, 1.0], [-2.0, -0.3]]); 2], 0.0, 1.0);
    assert!(quadratic_stability(&stable, &s).is_ok());
    let unstable = autonomous(vec![m2([[0.0, 1.0], [2.0, -0.3]]); 2], 0.0, 1.0);
    assert!(quadratic_stability(&unstable, &s)
        .unwrap_err()
        .is_infeasible());
}

/// `A(k) = [[0, 1], [−k, −0.2]]`, `k ∈ [1, 9]`, `|k̇| ≤ ν` (docs/theory/ch1.md#checks).
fn rate_example(nu: f64) -> PolytopicSystem {
    autonomous(
        vec![
            m2([[0.0, 1.0], [-1.0, -0.2]]),
            m2([[0.0, 1.0], [-9.0, -0.2]]),
        ],
        1.0,
        9.0,
    )
    .with_parameter_rates(&[(-nu, nu)])
    .unwrap()
}

#[test]
fn theorem_1_2_has_the_rate_threshold_of_the_spec() {
    // docs/theory/ch1.md#checks: no common P (Thm 1.1 fails); the corrected
    // Thm 1.2 is feasible for ν ≤ 0.45 and infeasible for ν ≥ 0.46.  The
    // book-as-printed LMI stays feasible at ν = 1e4 although a rate-4
    // switching k(t) is unstable (Floquet multiplier 1.017): ν = 1 must fail.
    let s = Settings::default();
    assert!(quadratic_stability(&rate_example(0.0), &s)
        .unwrap_err()
        .is_infeasible());
    for option in [RateVertices::Exact, RateVertices::Split] {
        let pq = poly_quadratic_stability(&rate_example(0.40), option, &s).unwrap();
        for p in &pq.lyapunov {
            assert!(max_eig(&(-p)) < 0.0, "Pᵢ + X must be positive definite");
        }
        for nu in [0.50, 1.0] {
            let err = poly_quadratic_stability(&rate_example(nu), option, &s).unwrap_err();
            assert!(err.is_infeasible(), "ν = {nu}: {err}");
        }
    }
}

#[test]
fn theorem_1_2_rate_threshold_by_bisection() {
    // Feasibility is monotone in ν; bisection must land in the
    // bracket 0.456–0.459 (docs/theory/ch1.md#checks, found with CVXPY + Clarabel).
    let s = Settings::default();
    let feasible =
        |nu: f64| poly_quadratic_stability(&rate_example(nu), RateVertices::Exact, &s).is_ok();
    for nu in [0.1, 0.2, 0.3] {
        assert!(feasible(nu), "ν = {nu}");
    }
    let (mut lo, mut hi) = (0.40, 0.50);
    for _ in 0..10 {
        let mid = 0.5 * (lo + hi);
        if feasible(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    println!("Thm 1.2 rate threshold ν* ∈ [{lo}, {hi}]");
    assert!(lo > 0.45 && hi < 0.465, "threshold in [{lo}, {hi}]");
}

#[test]
fn theorem_1_2_is_never_more_conservative_than_theorem_1_1() {
    // Remark 1.5, at any rate bound.
    let s = Settings::default();
    let sys = autonomous(
        vec![
            m2([[-1.0, 1.5], [0.0, -1.0]]),
            m2([[-1.0, 0.0], [1.5, -1.0]]),
        ],
        0.0,
        1.0,
    )
    .with_parameter_rates(&[(-100.0, 100.0)])
    .unwrap();
    assert!(quadratic_stability(&sys, &s).is_ok());
    assert!(poly_quadratic_stability(&sys, RateVertices::Exact, &s).is_ok());
}

#[test]
fn l2_gain_of_one_vertex_is_the_hinf_norm() {
    let mut rng = StdRng::seed_from_u64(0x12);
    for _ in 0..8 {
        let g = random_stable(&mut rng);
        let v = VertexSystem {
            a: g.a().clone(),
            b: Mat::zeros(g.nstates(), 1),
            e: g.b().clone(),
            c: g.c().clone(),
            d: Mat::zeros(g.noutputs(), 1),
            f: g.d().clone(),
        };
        let bound = l2_gain(&PolytopicSystem::lti(v).unwrap(), &Settings::default()).unwrap();
        let hinf = g.hinf_norm().unwrap();
        assert!(
            rel_close(bound.gamma, hinf, 1e-6),
            "LMI {} vs H∞ {hinf}",
            bound.gamma
        );
    }
}

#[test]
fn l2_gain_of_a_polytope_bounds_every_frozen_norm() {
    let s = Settings::default();
    let make = |k: f64| VertexSystem {
        a: m2([[0.0, 1.0], [-k, -2.0]]),
        b: Mat::zeros(2, 1),
        e: Mat::from_fn(2, 1, |i, _| [0.0, 1.0][i]),
        c: Mat::from_fn(1, 2, |_, j| [1.0, 0.0][j]),
        d: Mat::zeros(1, 1),
        f: Mat::zeros(1, 1),
    };
    let map = SchedulingMap::Box {
        lower: vec![1.0],
        upper: vec![4.0],
    };
    let sys = PolytopicSystem::from_premises(map, |rho| Ok(make(rho[0]))).unwrap();
    let bound = l2_gain(&sys, &s).unwrap().gamma;
    let mut worst = 0.0f64;
    for k in 0..=300 {
        let kk = 1.0 + 3.0 * k as f64 / 300.0;
        let v = make(kk);
        let g = StateSpace::new(v.a, v.e, v.c, v.f).unwrap();
        worst = worst.max(g.hinf_norm().unwrap());
    }
    // At k = 1 the norm is 1/k = 1 (no resonance for damping ratio ≥ 1/√2).
    assert!(
        bound >= worst * (1.0 - 1e-7),
        "bound {bound} < frozen {worst}"
    );
    assert!(
        bound < 3.0 * worst,
        "bound {bound} implausibly loose (frozen {worst})"
    );
}

#[test]
fn d_stability_matches_the_eigenvalues_of_one_matrix() {
    // A with eigenvalues −2 ± 3j and −5 (block-diagonal, then rotated).
    let a0 = Mat::from_fn(3, 3, |i, j| {
        [[-2.0, 3.0, 0.0], [-3.0, -2.0, 0.0], [0.0, 0.0, -5.0]][i][j]
    });
    let t = Mat::from_fn(3, 3, |i, j| {
        [[1.0, 0.5, 0.0], [0.0, 1.0, -0.3], [0.2, 0.0, 1.0]][i][j]
    });
    let a = &t * &a0 * t.partial_piv_lu().solve(Mat::<f64>::identity(3, 3));
    let eig: Vec<c64> = a.eigenvalues().unwrap();
    let sys = autonomous(vec![a.clone(), a], 0.0, 1.0);
    let regions = [
        PoleRegion::HalfPlane { alpha: 1.5 },
        PoleRegion::HalfPlane { alpha: 2.5 },
        PoleRegion::Disk {
            center: -3.0,
            radius: 3.5,
        },
        PoleRegion::Disk {
            center: -3.0,
            radius: 3.0,
        },
        PoleRegion::Sector { half_angle: 1.1 },
        PoleRegion::Sector { half_angle: 0.9 },
        PoleRegion::Intersection(vec![
            PoleRegion::HalfPlane { alpha: 1.0 },
            PoleRegion::Sector { half_angle: 1.2 },
        ]),
        PoleRegion::Intersection(vec![
            PoleRegion::HalfPlane { alpha: 1.0 },
            PoleRegion::Disk {
                center: 0.0,
                radius: 4.0,
            },
        ]),
    ];
    // tan(1.1) = 1.96 > 3/2 > tan(0.9) = 1.26; |−2 ± 3j + 3| = √10 = 3.16;
    // |−2 ± 3j| = 3.61 < 4 but |−5| = 5 > 4.
    for region in regions {
        let inside = eig.iter().all(|&z| region.contains(z));
        let lmi = d_stability(&sys, &region, &Settings::default());
        assert_eq!(
            lmi.is_ok(),
            inside,
            "{region:?}: eigenvalues {eig:?}, LMI {lmi:?}"
        );
        if !inside {
            assert!(lmi.unwrap_err().is_infeasible());
        }
    }
}

#[test]
fn bad_region_parameters_are_named() {
    let sys = autonomous(vec![m2([[-1.0, 0.0], [0.0, -1.0]]); 2], 0.0, 1.0);
    let err = d_stability(
        &sys,
        &PoleRegion::Disk {
            center: 0.0,
            radius: -1.0,
        },
        &Settings::default(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("radius"), "{err}");
}

#[test]
fn robust_stability_of_a_scalar_is_the_small_gain_bound() {
    // ẋ = (−1 + δ N(t)) x, |N| ≤ 1: quadratically stable iff δ < 1
    // (P = 1 gives −2 + 2δN < 0; at δ = 1, N = 1 gives ẋ = 0).
    use lpvev_lpv::analysis::robust_quadratic_stability;
    use lpvev_lpv::polytope::NormBounded;
    let sys = autonomous(vec![Mat::from_fn(1, 1, |_, _| -1.0); 2], 0.0, 1.0);
    let s = Settings::default();
    for (delta, ok) in [(0.5, true), (0.99, true), (1.01, false), (2.0, false)] {
        let unc = NormBounded::common(
            Mat::from_fn(1, 1, |_, _| 1.0),
            Mat::from_fn(1, 1, |_, _| delta),
            &sys,
        )
        .unwrap();
        let r = robust_quadratic_stability(&sys, &unc, &s);
        assert_eq!(r.is_ok(), ok, "δ = {delta}: {r:?}");
    }
}

#[test]
fn weight_error_bounds_follow_the_definitions() {
    use lpvev_lpv::polytope::WeightError;
    let w = WeightError::new(vec![0.9, 0.8], vec![1.05, 1.3]).unwrap();
    let d3 = w.delta3();
    assert!(
        (d3[0] - 0.1).abs() < 1e-15 && (d3[1] - 0.3).abs() < 1e-15,
        "{d3:?}"
    );
    assert!((w.delta2(2.0) - 2.6).abs() < 1e-15);
    // ζᵢ = δ₃ᵢ ‖Aᵢ‖₂; ‖diag(3, −4)‖₂ = 4.
    let sys = autonomous(
        vec![m2([[3.0, 0.0], [0.0, -4.0]]), m2([[1.0, 0.0], [0.0, 1.0]])],
        0.0,
        1.0,
    );
    let z = w.zeta(&sys).unwrap();
    assert!((z[0] - 0.4).abs() < 1e-12 && (z[1] - 0.3).abs() < 1e-12);
    assert!(WeightError::new(vec![1.2], vec![1.1])
        .unwrap_err()
        .to_string()
        .contains("k upper"));
}
