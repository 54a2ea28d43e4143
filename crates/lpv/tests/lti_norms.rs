//! H∞ and H2 norms against hand-solved cases and against each other.

mod common;

use common::{random_stable, rel_close, sweep_max};
use lpvev_lpv::lti::{mat_from_rows, ss};
use lpvev_lpv::StateSpace;
use rand::rngs::StdRng;
use rand::SeedableRng;

fn siso(a: &[&[f64]], b: &[&[f64]], c: &[&[f64]], d: f64) -> StateSpace {
    ss(a, b, c, &[[d]]).unwrap()
}

/// ω²/(s² + 2ζωs + ω²) in controllable canonical form.
fn second_order(zeta: f64, omega: f64) -> StateSpace {
    siso(
        &[&[0.0, 1.0], &[-omega * omega, -2.0 * zeta * omega]],
        &[&[0.0], &[1.0]],
        &[&[omega * omega, 0.0]],
        0.0,
    )
}

#[test]
fn first_order_lag_has_hinf_norm_one_over_a_and_h2_norm_one_over_sqrt_2a() {
    for a in [0.01, 0.5, 1.0, 3.0, 250.0] {
        let g = siso(&[&[-a]], &[&[1.0]], &[&[1.0]], 0.0);
        assert!(rel_close(g.hinf_norm().unwrap(), 1.0 / a, 2e-9), "a = {a}");
        assert!(
            rel_close(g.hinf_norm_bisection(1e-10).unwrap(), 1.0 / a, 1e-9),
            "a = {a}"
        );
        assert!(
            rel_close(g.h2_norm().unwrap(), 1.0 / (2.0 * a).sqrt(), 1e-12),
            "a = {a}"
        );
        assert_eq!(g.linf_peak().unwrap().omega, 0.0);
    }
}

#[test]
fn second_order_resonance_peak() {
    // Peak 1/(2ζ√(1 − ζ²)) at ω√(1 − 2ζ²) for ζ < 1/√2.
    for &(zeta, omega) in &[
        (0.05, 1.0),
        (0.1, 10.0),
        (0.3, 2.0),
        (0.5, 0.1),
        (0.7, 5.0),
        (0.01, 3.0),
    ] {
        let g = second_order(zeta, omega);
        let expected = 1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt());
        let peak = g.linf_peak().unwrap();
        assert!(
            rel_close(peak.value(), expected, 2e-9),
            "ζ = {zeta}: {} vs {expected}",
            peak.value()
        );
        // The peak flattens as ζ → 1/√2: its frequency is well defined only below.
        if zeta <= 0.5 {
            assert!(
                rel_close(peak.omega, omega * (1.0 - 2.0 * zeta * zeta).sqrt(), 1e-4),
                "ζ = {zeta}"
            );
        }
        assert!(rel_close(
            g.hinf_norm_bisection(1e-10).unwrap(),
            expected,
            1e-9
        ));
        // H2 of ω²/(s² + 2ζωs + ω²): ω / (2√ζ)... i.e. ‖G‖₂² = ω/(4ζ).
        assert!(rel_close(
            g.h2_norm().unwrap(),
            (omega / (4.0 * zeta)).sqrt(),
            1e-10
        ));
    }
    // Without a resonance (ζ ≥ 1/√2) the peak is the DC gain 1.
    let g = second_order(0.9, 2.0);
    assert!(rel_close(g.hinf_norm().unwrap(), 1.0, 2e-9));
}

#[test]
fn static_gain_norm_is_its_largest_singular_value() {
    // D = [[3, 0], [4, 0]]: σ̄ = 5.
    let d = mat_from_rows("D", &[[3.0, 0.0], [4.0, 0.0]]).unwrap();
    let g = StateSpace::static_gain(d.clone()).unwrap();
    assert!(rel_close(g.hinf_norm().unwrap(), 5.0, 1e-12));
    assert_eq!(g.h2_norm().unwrap(), f64::INFINITY);
    // The same D with (decoupled) dynamics that are smaller everywhere.
    let g = StateSpace::new(
        mat_from_rows("A", &[[-1.0]]).unwrap(),
        mat_from_rows("B", &[[0.0, 1.0]]).unwrap(),
        mat_from_rows("C", &[[0.0], [0.0]]).unwrap(),
        d,
    )
    .unwrap();
    assert!(rel_close(g.hinf_norm().unwrap(), 5.0, 2e-9));
}

#[test]
fn band_peak_of_the_resonance() {
    let g = second_order(0.1, 1.0);
    let full = g.linf_peak().unwrap();
    // A band containing the resonance finds it …
    assert!(rel_close(
        g.hinf_norm_band(0.5, 2.0).unwrap(),
        full.value(),
        2e-9
    ));
    // … a band below it peaks at its upper end, a band above at its lower end.
    assert!(rel_close(
        g.hinf_norm_band(0.0, 0.5).unwrap(),
        g.sigma_max(0.5).unwrap(),
        1e-8
    ));
    assert!(rel_close(
        g.hinf_norm_band(2.0, f64::INFINITY).unwrap(),
        g.sigma_max(2.0).unwrap(),
        1e-8
    ));
    // The whole axis is the full norm.
    assert!(rel_close(
        g.hinf_norm_band(0.0, f64::INFINITY).unwrap(),
        full.value(),
        1e-12
    ));
}

#[test]
fn band_peak_below_the_feedthrough() {
    // High-pass-like G = 1 − 1/(s + 1) = s/(s + 1): σ̄ rises to |D| = 1 at ∞,
    // so on [0, 1] the peak 1/√2 is below σ̄(D) (γ < σ̄(D): R indefinite).
    let g = siso(&[&[-1.0]], &[&[1.0]], &[&[-1.0]], 1.0);
    assert!(rel_close(
        g.hinf_norm_band(0.0, 1.0).unwrap(),
        0.5f64.sqrt(),
        1e-8
    ));
    assert!(rel_close(g.hinf_norm().unwrap(), 1.0, 2e-9));
}

/// Bruinsma–Steinbuch, bisection and a dense sweep on random systems.
#[test]
fn three_hinf_algorithms_agree_on_random_systems() {
    let mut rng = StdRng::seed_from_u64(0x1f_2024);
    for k in 0..40 {
        let g = random_stable(&mut rng);
        let peak = g.linf_peak().unwrap();
        let bs = peak.value();
        let bisection = g.hinf_norm_bisection(1e-11).unwrap();
        let (sweep, _) = g.hinf_lower_bound_sweep(3000).unwrap();
        assert!(
            rel_close(bs, bisection, 1e-8),
            "system {k}: BS {bs} vs bisection {bisection}"
        );
        assert!(
            sweep <= peak.upper * (1.0 + 1e-12),
            "system {k}: sweep {sweep} above the norm {bs}"
        );
        assert!(
            sweep >= 0.97 * bs,
            "system {k}: sweep {sweep} far below the norm {bs}"
        );
        assert!(rel_close(
            g.sigma_max(peak.omega).unwrap(),
            peak.lower,
            1e-14
        ));
        assert!(
            peak.iterations <= 20,
            "system {k}: {} iterations",
            peak.iterations
        );

        // The band version over a band around the peak, and over a band
        // that excludes it, against a sweep of that band.
        let w = if peak.omega.is_finite() && peak.omega > 0.0 {
            peak.omega
        } else {
            1.0
        };
        for (lo, hi) in [(0.5 * w, 2.0 * w), (2.0 * w, 10.0 * w), (0.0, 0.3 * w)] {
            let band = g.peak_band(lo, hi).unwrap();
            let grid: Vec<f64> = (0..=2000)
                .map(|i| lo + (hi - lo) * i as f64 / 2000.0)
                .collect();
            let sweep = sweep_max(&g, &grid);
            assert!(
                sweep <= band.upper * (1.0 + 1e-12),
                "system {k} band [{lo}, {hi}]"
            );
            assert!(
                sweep >= 0.99 * band.value(),
                "system {k} band [{lo}, {hi}]: sweep {sweep} vs {}",
                band.value()
            );
            assert!(band.omega >= lo && band.omega <= hi);
            assert!(band.value() <= bs * (1.0 + 2e-9));
        }
    }
}

#[test]
fn h2_norm_matches_both_gramians_and_the_frequency_integral() {
    let mut rng = StdRng::seed_from_u64(7);
    for k in 0..20 {
        let g = random_stable(&mut rng);
        let g = StateSpace::new(
            g.a().clone(),
            g.b().clone(),
            g.c().clone(),
            faer::Mat::zeros(g.noutputs(), g.ninputs()),
        )
        .unwrap();
        let h2 = g.h2_norm().unwrap();
        // tr(Bᵀ Q B) with the observability Gramian.
        let q = g.observability_gramian().unwrap();
        let btqb = g.b().transpose() * &q * g.b();
        let dual: f64 = (0..btqb.nrows()).map(|i| btqb[(i, i)]).sum::<f64>().sqrt();
        assert!(rel_close(h2, dual, 1e-9), "system {k}: {h2} vs {dual}");
        // (1/π) ∫₀^∞ ‖G(jω)‖_F² dω by the substitution ω = tan θ and the
        // trapezoidal rule on θ ∈ [0, π/2] (smooth, ends vanish as G ~ 1/ω).
        let steps = 20000;
        let mut integral = 0.0;
        for i in 1..steps {
            let theta = std::f64::consts::FRAC_PI_2 * i as f64 / steps as f64;
            let w = theta.tan();
            let h = g.freqresp(w).unwrap();
            let fro2: f64 = (0..h.ncols())
                .map(|j| (0..h.nrows()).map(|r| h[(r, j)].norm_sqr()).sum::<f64>())
                .sum();
            integral += fro2 * (1.0 + w * w);
        }
        let h = g.freqresp(0.0).unwrap();
        let f0: f64 = (0..h.ncols())
            .map(|j| (0..h.nrows()).map(|r| h[(r, j)].norm_sqr()).sum::<f64>())
            .sum();
        // At θ = π/2, ‖G(jω)‖_F² (1 + ω²) → ‖CB‖_F².
        let cb = g.c() * g.b();
        let f_end = cb.norm_l2().powi(2);
        integral = (integral + 0.5 * (f0 + f_end)) * std::f64::consts::FRAC_PI_2 / steps as f64;
        let quad = (integral / std::f64::consts::PI).sqrt();
        assert!(
            rel_close(h2, quad, 1e-6),
            "system {k}: {h2} vs quadrature {quad}"
        );
    }
}

#[test]
fn lyapunov_residual_on_random_stable_matrices() {
    let mut rng = StdRng::seed_from_u64(11);
    for _ in 0..20 {
        let g = random_stable(&mut rng);
        let q = g.b() * g.b().transpose();
        let x = lpvev_lpv::lti::lyap(g.a(), &q).unwrap();
        assert!(lpvev_lpv::lti::lyap_residual(g.a(), &x, &q) < 1e-13);
        // X ⪰ 0 for a Hurwitz A and Q ⪰ 0.
        let min_eig = x
            .self_adjoint_eigenvalues(faer::Side::Lower)
            .unwrap()
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        assert!(min_eig >= -1e-12 * x.norm_l2());
    }
}

#[test]
fn unstable_systems_have_infinite_norms() {
    let g = siso(
        &[&[0.0, 1.0], &[1.0, -1.0]],
        &[&[0.0], &[1.0]],
        &[&[1.0, 0.0]],
        0.0,
    );
    assert_eq!(g.hinf_norm().unwrap(), f64::INFINITY);
    assert_eq!(g.h2_norm().unwrap(), f64::INFINITY);
    assert!(g.linf_peak().unwrap().value().is_finite());
}
