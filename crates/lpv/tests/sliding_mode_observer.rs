//! Chapter 2, Theorem 2.4 / Corollary 2.1 on the EGV (docs/theory/ch2.md#defaults,
//! `vx ∈ [1, 10]` m/s, `C = [0 1]`, `D = 1`, `G = [1 0]`): the regression
//! values of docs/theory/ch2.md#checks (independent cvxpy + Clarabel runs, 2 % tolerance)
//! and properties of the certificate.

use faer::Mat;
use lpvev_lpv::model::BicycleParams;
use lpvev_lpv::polytope::WeightError;
use lpvev_lpv::synthesis::sliding_mode_observer::{
    egv_polytope, sliding_mode_observer, LambdaSearch, SmoOptions, SmoProblem,
};

fn problem(uncertain: bool) -> SmoProblem {
    let sys = egv_polytope(&BicycleParams::egv(), 1.0, 10.0).unwrap();
    SmoProblem {
        sys,
        weight_error: uncertain.then(|| WeightError::uniform(4, 0.9, 1.1).unwrap()),
        delta1: 5922.0,
        g: Mat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.0 }),
    }
}

fn fixed(lambda: f64) -> SmoOptions {
    SmoOptions {
        lambda: LambdaSearch::Fixed(lambda),
        grid_points: 41,
        ..SmoOptions::default()
    }
}

fn close(got: f64, want: f64, rel: f64) -> bool {
    (got - want).abs() <= rel * want
}

#[test]
fn observer1_with_psi4_fixed_matches_the_reference_values() {
    for (lambda, want) in [(0.1, 1.292), (0.03, 0.726), (0.01, 0.725)] {
        let d = sliding_mode_observer(&problem(true), &fixed(lambda)).unwrap();
        println!("λ = {lambda}: γ* = {}", d.gamma);
        assert!(
            close(d.gamma, want, 0.02),
            "λ = {lambda}: γ* = {} vs {want}",
            d.gamma
        );
        assert!(
            (d.psi[1] - 2.0 * d.psi[0]).abs() < 1e-9 * d.psi[1],
            "ψ₂ = (1 + 1/ψ₄)ψ₁ with ψ₄ = 1"
        );
        assert!(d.psi[2] >= 1e-3 * (1.0 - 1e-9));
        assert!(d.lmi_margin() > 0.0 && d.grid.holds());
        assert_eq!(d.k_corners, 17);
    }
}

#[test]
fn observer1_with_psi4_free_reaches_the_lower_bound_and_blows_up_psi4() {
    let o = SmoOptions {
        psi4: None,
        psi3_min: 1e-6,
        ..fixed(0.01)
    };
    let d = sliding_mode_observer(&problem(true), &o).unwrap();
    println!("ψ₄ free: γ* = {}, ψ₄ = {}", d.gamma, d.psi4);
    assert!(close(d.gamma, 0.651, 0.02), "γ* = {}", d.gamma);
    // The solver drives ψ₂ − ψ₁ to its floor: ψ₄ huge (docs/theory/ch2.md#practical-settings).
    assert!(d.psi4 > 1e3, "ψ₄ = {}", d.psi4);
}

#[test]
fn lambda_one_is_infeasible_for_observer1_and_observer2_matches() {
    assert!(sliding_mode_observer(&problem(true), &fixed(1.0)).is_err());
    let d2 = sliding_mode_observer(&problem(false), &fixed(1.0)).unwrap();
    println!("Observer 2, λ = 1: γ* = {}", d2.gamma);
    assert!(close(d2.gamma, 19.3, 0.02), "γ* = {}", d2.gamma);
    // Reduced form: no ψ₁/ψ₂, no ψ₅, one k corner.
    assert!(d2.psi5.is_empty() && d2.psi[0] == 0.0 && d2.k_corners == 1);
}

#[test]
fn the_lambda_search_is_no_worse_than_its_grid_and_the_certificate_is_independent() {
    let o = SmoOptions {
        grid_points: 41,
        ..SmoOptions::default()
    };
    let d = sliding_mode_observer(&problem(true), &o).unwrap();
    let grid_best = d
        .lambda_trials
        .iter()
        .take(6)
        .map(|t| t.1)
        .fold(f64::INFINITY, f64::min);
    assert!(d.gamma <= grid_best * (1.0 + 1e-9));
    assert!(d.lambda_trials.len() > 6, "Nelder–Mead refinement ran");
    // Independent check at speeds off the verification grid and at random
    // k in the box (not only the corners): the frozen H∞ norm ≤ γ*.
    let sys = &d.problem.sys;
    let mut worst: f64 = 0.0;
    for (s, vx) in [1.03, 2.7, 4.44, 7.9, 9.97].iter().enumerate() {
        let alpha = sys.weights(&[*vx]).unwrap();
        for r in 0..8 {
            let k: Vec<f64> = (0..4)
                .map(|i| 0.9 + 0.2 * (((s * 31 + r * 17 + i * 7) % 13) as f64 / 12.0))
                .collect();
            let h = d
                .frozen_error_system(&alpha, &k)
                .unwrap()
                .hinf_norm()
                .unwrap();
            worst = worst.max(h);
        }
    }
    assert!(worst <= d.gamma * (1.0 + 1e-6), "{worst} > {}", d.gamma);
}
