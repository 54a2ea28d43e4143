//! The H∞ algorithms on systems built to be awkward: nearly undamped modes,
//! widely separated time scales, several resonances, a peak just above the
//! feedthrough, discrete time.

mod common;

use common::{rel_close, sweep_max};
use faer::Mat;
use lpvev_lpv::lti::{mat_from_rows, ss};
use lpvev_lpv::{LtiError, StateSpace};

/// Block-diagonal sum of second-order modes `kᵢ ωᵢ²/(s² + 2ζᵢωᵢs + ωᵢ²)`.
fn modes(modes: &[(f64, f64, f64)], d: f64) -> StateSpace {
    let n = 2 * modes.len();
    let mut a = Mat::zeros(n, n);
    let mut b = Mat::zeros(n, 1);
    let mut c = Mat::zeros(1, n);
    for (i, &(zeta, omega, gain)) in modes.iter().enumerate() {
        a[(2 * i, 2 * i + 1)] = 1.0;
        a[(2 * i + 1, 2 * i)] = -omega * omega;
        a[(2 * i + 1, 2 * i + 1)] = -2.0 * zeta * omega;
        b[(2 * i + 1, 0)] = 1.0;
        c[(0, 2 * i)] = gain * omega * omega;
    }
    StateSpace::new(a, b, c, Mat::from_fn(1, 1, |_, _| d)).unwrap()
}

#[test]
fn nearly_undamped_modes() {
    for zeta in [1e-3, 1e-5, 1e-7, 1e-9] {
        let g = modes(&[(zeta, 3.0, 1.0)], 0.0);
        let expected = 1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt());
        let bs = g.hinf_norm().unwrap();
        assert!(
            rel_close(bs, expected, 1e-8),
            "ζ = {zeta}: {bs} vs {expected}"
        );
        let bisection = g.hinf_norm_bisection(1e-11).unwrap();
        assert!(
            rel_close(bisection, expected, 1e-8),
            "ζ = {zeta}: bisection {bisection}"
        );
    }
}

#[test]
fn separated_time_scales_and_several_resonances() {
    // Resonances at 1e-2, 1 and 1e3 rad/s; the middle one is the highest.
    let g = modes(
        &[(0.05, 1e-2, 1.0), (0.01, 1.0, 1.0), (0.02, 1e3, 1.0)],
        0.0,
    );
    let peak = g.linf_peak().unwrap();
    assert!(rel_close(peak.omega, 1.0, 1e-3), "peak at {}", peak.omega);
    let bisection = g.hinf_norm_bisection(1e-11).unwrap();
    assert!(
        rel_close(peak.value(), bisection, 1e-8),
        "BS {peak:?} vs bisection {bisection}"
    );
    // Each outer resonance is the peak of a band around it: compare with a
    // fine log sweep of the band (the sweep must not exceed the bound).
    for (lo, hi) in [(5e-3, 2e-2), (5e2, 2e3)] {
        let band = g.peak_band(lo, hi).unwrap();
        let grid: Vec<f64> = (0..=4000)
            .map(|i| lo * (hi / lo).powf(i as f64 / 4000.0))
            .collect();
        let sweep = sweep_max(&g, &grid);
        assert!(
            sweep <= band.upper,
            "band [{lo}, {hi}]: sweep {sweep} above {band:?}"
        );
        assert!(
            sweep >= 0.999 * band.value(),
            "band [{lo}, {hi}]: sweep {sweep} vs {band:?}"
        );
        assert!(
            band.omega > lo && band.omega < hi,
            "an interior peak: {band:?}"
        );
        assert!(band.value() < peak.value());
    }
}

#[test]
fn peak_just_above_the_feedthrough() {
    // G = 1 + ε/(s + 1) with tiny ε: ‖G‖∞ = 1 + ε at ω = 0, barely above
    // σ̄(D) = 1, so R = γ²I − DᵀD is nearly singular along the iteration.
    for eps in [1e-3, 1e-6, 1e-8] {
        let g = ss(&[[-1.0]], &[[1.0]], &[[eps]], &[[1.0]]).unwrap();
        assert!(
            rel_close(g.hinf_norm().unwrap(), 1.0 + eps, 2e-9),
            "ε = {eps}"
        );
        assert!(
            rel_close(g.hinf_norm_bisection(1e-11).unwrap(), 1.0 + eps, 1e-9),
            "ε = {eps}"
        );
    }
}

#[test]
fn mimo_peak_with_crossing_singular_values() {
    // diag(1/(s + 1), 2/(s² + 0.2 s + 1)): σ̄ switches channel; the
    // resonant channel peaks at 2/(2·0.1·√(1 − 0.01)).
    let a = mat_from_rows("A", &[[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, -0.2]]).unwrap();
    let b = mat_from_rows("B", &[[1.0, 0.0], [0.0, 0.0], [0.0, 1.0]]).unwrap();
    let c = mat_from_rows("C", &[[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]]).unwrap();
    let g = StateSpace::new(a, b, c, Mat::zeros(2, 2)).unwrap();
    let expected = 2.0 / (2.0 * 0.1 * (1.0f64 - 0.01).sqrt());
    assert!(rel_close(g.hinf_norm().unwrap(), expected, 2e-9));
    assert!(rel_close(
        g.hinf_norm_bisection(1e-11).unwrap(),
        expected,
        1e-9
    ));
}

#[test]
fn discrete_time_systems_are_refused_by_the_continuous_analyses() {
    let g = StateSpace::new_discrete(
        mat_from_rows("A", &[[0.5]]).unwrap(),
        mat_from_rows("B", &[[1.0]]).unwrap(),
        mat_from_rows("C", &[[1.0]]).unwrap(),
        mat_from_rows("D", &[[0.0]]).unwrap(),
        0.01,
    )
    .unwrap();
    assert!(g.is_stable().unwrap());
    for result in [
        g.hinf_norm(),
        g.h2_norm(),
        g.hinf_norm_band(0.0, 1.0),
        g.sigma_max(1.0),
    ] {
        assert!(matches!(result, Err(LtiError::DiscreteTime { .. })));
    }
}
