//! The generalised KYP lemma (docs/theory/ch3.md#gkyp, #finsler) against independent truths:
//! dense frequency sweeps of the singular values over the band (refined
//! locally around the best grid point), the Bruinsma–Steinbuch band peak,
//! and the H∞ norm.  Tests T0.3, T0.4a–d and T0.5 of docs/theory/ch3.md#checks.

mod common;

use common::random_stable;
use faer::Mat;
use lpvev_lmi::{Expr, Problem, Settings};
use lpvev_lpv::analysis::finite_frequency::{
    finite_frequency_gain, finite_frequency_gain_real, finite_frequency_index, finsler_gain,
    norm_bounded, Band, NormBoundedTerm, Performance, SlackStructure,
};
use lpvev_lpv::StateSpace;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const SWEEP_POINTS: usize = 20_001;

/// Random stable systems of order 2..=6 (D = 0 when `strictly_proper`).
fn systems(seed: u64, count: usize, strictly_proper: bool) -> Vec<StateSpace> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut out = Vec::new();
    while out.len() < count {
        let g = random_stable(&mut rng);
        if !(2..=6).contains(&g.nstates()) {
            continue;
        }
        let g = if strictly_proper {
            let d = Mat::zeros(g.noutputs(), g.ninputs());
            StateSpace::new(g.a().clone(), g.b().clone(), g.c().clone(), d).unwrap()
        } else {
            g
        };
        out.push(g);
    }
    out
}

/// Extreme of `f` over `[lo, hi]`: a dense grid, then a golden-section
/// refinement around the best grid point (`sign = 1` max, `−1` min).
fn sweep_extreme(lo: f64, hi: f64, sign: f64, f: impl Fn(f64) -> f64) -> f64 {
    let h = (hi - lo) / (SWEEP_POINTS - 1) as f64;
    let (mut best_w, mut best) = (lo, sign * f(lo));
    for k in 1..SWEEP_POINTS {
        let w = lo + h * k as f64;
        let v = sign * f(w);
        if v > best {
            best = v;
            best_w = w;
        }
    }
    let (mut a, mut b) = ((best_w - h).max(lo), (best_w + h).min(hi));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..60 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if sign * f(c) > sign * f(d) {
            b = d;
        } else {
            a = c;
        }
        best = best.max(sign * f(0.5 * (a + b)));
    }
    sign * best
}

fn sweep_max(g: &StateSpace, lo: f64, hi: f64) -> f64 {
    sweep_extreme(lo, hi, 1.0, |w| g.sigma_max(w).unwrap())
}

fn sweep_min_sigma(g: &StateSpace, lo: f64, hi: f64) -> f64 {
    sweep_extreme(lo, hi, -1.0, |w| *g.sigma(w).unwrap().last().unwrap())
}

fn rel(x: f64, y: f64) -> f64 {
    (x - y).abs() / x.abs().max(y.abs()).max(1e-300)
}

#[test]
fn low_band_gain_equals_the_band_peak_of_random_systems() {
    let s = Settings::default();
    let mut rng = StdRng::seed_from_u64(0x6b79);
    for (k, g) in systems(0xf1, 12, false).iter().enumerate() {
        let omega = rng.gen_range(0.2..4.0);
        let r = finite_frequency_gain(g, &Band::Low { omega }, &s).unwrap();
        let sweep = sweep_max(g, 0.0, omega);
        let bs = g.hinf_norm_band(0.0, omega).unwrap();
        assert!(
            rel(r.value, sweep) < 1e-5,
            "system {k} (n = {}), ϖ = {omega}: LMI γ* = {} vs sweep {sweep}",
            g.nstates(),
            r.value
        );
        assert!(
            rel(r.value, bs) < 1e-5,
            "system {k}: γ* = {} vs BS {bs}",
            r.value
        );
        let full = g.hinf_norm().unwrap();
        assert!(
            r.value <= full * (1.0 + 1e-6),
            "system {k}: band {} > H∞ {full}",
            r.value
        );
        assert!(r.certificate.holds());
    }
}

#[test]
fn a_peak_outside_the_band_does_not_count() {
    // Two lightly damped modes at 1 and 6 rad/s: the global peak (at 6)
    // lies outside |ω| ≤ 3.
    let a = Mat::from_fn(4, 4, |i, j| match (i, j) {
        (0, 1) | (2, 3) => 1.0,
        (1, 0) => -1.0,
        (1, 1) => -0.4,
        (3, 2) => -36.0,
        (3, 3) => -0.3,
        _ => 0.0,
    });
    let b = Mat::from_fn(4, 1, |i, _| if i % 2 == 1 { 1.0 } else { 0.0 });
    let c = Mat::from_fn(1, 4, |_, j| [1.0, 0.0, 20.0, 0.0][j]);
    let g = StateSpace::new(a, b, c, Mat::zeros(1, 1)).unwrap();
    let band = finite_frequency_gain(&g, &Band::Low { omega: 3.0 }, &Settings::default()).unwrap();
    let sweep = sweep_max(&g, 0.0, 3.0);
    let full = g.hinf_norm().unwrap();
    assert!(rel(band.value, sweep) < 1e-5, "{} vs {sweep}", band.value);
    assert!(
        full > 2.0 * band.value,
        "global peak {full} should dominate {}",
        band.value
    );
    let entire = finite_frequency_gain(&g, &Band::Entire, &Settings::default()).unwrap();
    assert!(rel(entire.value, full) < 1e-5, "{} vs {full}", entire.value);
}

#[test]
fn gain_is_non_decreasing_in_the_band_and_reaches_the_hinf_norm() {
    let s = Settings::default();
    for g in systems(0xa7, 4, false) {
        let mut last = 0.0;
        for omega in [0.1, 0.5, 1.0, 3.0, 10.0, 100.0] {
            let v = finite_frequency_gain(&g, &Band::Low { omega }, &s)
                .unwrap()
                .value;
            assert!(v >= last * (1.0 - 1e-6), "ϖ = {omega}: {v} < {last}");
            last = v;
        }
        let entire = finite_frequency_gain(&g, &Band::Entire, &s).unwrap().value;
        let hinf = g.hinf_norm().unwrap();
        assert!(rel(entire, hinf) < 1e-5, "BRL {entire} vs H∞ {hinf}");
        assert!(last <= entire * (1.0 + 1e-6));
    }
}

#[test]
fn middle_and_high_bands_match_sweeps() {
    let s = Settings::default();
    for (k, g) in systems(0x3d, 6, false).iter().enumerate() {
        let (w1, w2) = (0.5, 2.0);
        let mid = finite_frequency_gain(
            g,
            &Band::Middle {
                omega1: w1,
                omega2: w2,
            },
            &s,
        )
        .unwrap();
        let sweep = sweep_max(g, w1, w2);
        assert!(
            rel(mid.value, sweep) < 1e-5,
            "system {k}: middle {} vs {sweep}",
            mid.value
        );
        let real = finite_frequency_gain_real(
            g,
            &Band::Middle {
                omega1: w1,
                omega2: w2,
            },
            &s,
        )
        .unwrap();
        assert!(
            real.value >= mid.value * (1.0 - 1e-6),
            "real {} < Hermitian {}",
            real.value,
            mid.value
        );
        let high = finite_frequency_gain(g, &Band::High { omega: 1.5 }, &s).unwrap();
        let bs = g.hinf_norm_band(1.5, f64::INFINITY).unwrap();
        let sweep_hi = sweep_max(g, 1.5, 200.0).max(g.sigma_max(f64::INFINITY).unwrap());
        assert!(
            rel(high.value, bs) < 1e-5,
            "system {k}: high {} vs BS {bs}",
            high.value
        );
        assert!(sweep_hi <= high.value * (1.0 + 1e-6));
    }
}

#[test]
fn hminus_index_equals_the_band_minimum_for_square_and_tall_systems() {
    let s = Settings::default();
    let mut tested = 0;
    for g in systems(0x51, 30, false) {
        let omega = 1.0;
        let r = finite_frequency_index(&g, &Band::Low { omega }, &s).unwrap();
        if g.noutputs() < g.ninputs() {
            assert!(r.value < 1e-4, "wide G certified β = {}", r.value);
            continue;
        }
        let sweep = sweep_min_sigma(&g, 0.0, omega);
        // β² carries the absolute strictness margin (1e-8) of the solver.
        let err = (r.value * r.value - sweep * sweep).abs();
        assert!(
            err < 1e-4 * sweep * sweep + 1e-7,
            "β* = {} vs sweep {sweep}",
            r.value
        );
        tested += 1;
        if tested == 6 {
            break;
        }
    }
    assert!(tested >= 4);
}

#[test]
fn finsler_form_with_free_slacks_is_exact_and_the_observer_structure_is_sufficient() {
    let s = Settings::default();
    // The free slacks make the optimum a limit (unbounded slack directions);
    // a 1e-6 margin keeps the returned point strictly feasible in f64.
    let fs = Settings {
        strict_margin: 1e-6,
        ..Settings::default()
    };
    for (k, g) in systems(0x77, 6, true).iter().enumerate() {
        let band = Band::Low { omega: 1.2 };
        let kyp = finite_frequency_gain(g, &band, &s).unwrap().value;
        let full = finsler_gain(g, &band, Performance::Hinf, SlackStructure::Full, &fs).unwrap();
        assert!(
            rel(full.value, kyp) < 1e-4,
            "system {k}: Finsler {} vs GKYP {kyp}",
            full.value
        );
        let obs = finsler_gain(g, &band, Performance::Hinf, SlackStructure::Observer, &fs).unwrap();
        assert!(
            obs.value >= kyp * (1.0 - 1e-6),
            "system {k}: structured {} < exact {kyp}",
            obs.value
        );
        if g.noutputs() >= g.ninputs() {
            let beta = finite_frequency_index(g, &band, &s).unwrap().value;
            let fb =
                finsler_gain(g, &band, Performance::Hminus, SlackStructure::Full, &fs).unwrap();
            assert!(
                (fb.value - beta).abs() < 1e-4 * beta.max(1e-3),
                "H−: Finsler {} vs {beta}",
                fb.value
            );
        }
    }
}

#[test]
fn norm_bounded_elimination_covers_the_worst_uncertainty() {
    // Ω = −c I, one term: NB feasible iff c > min_φ λmax(φ⁻¹ĜĜᵀ + φĤᵀĤ)
    // = 2‖Ĝ‖‖Ĥ‖ for rank-one data; the worst M = u vᵀ attains it.
    let mut rng = StdRng::seed_from_u64(0x0b);
    for _ in 0..5 {
        let n = 4;
        let g = Mat::from_fn(n, 2, |_, _| rng.gen_range(-1.0..1.0));
        let h = Mat::from_fn(2, n, |_, _| rng.gen_range(-1.0..1.0));
        // Worst-case eigenvalue bound by a 1-D search over φ.
        let ggt = &g * g.transpose();
        let hth = h.transpose() * &h;
        let lam = |phi: f64| {
            let m = Mat::from_fn(n, n, |i, j| ggt[(i, j)] / phi + phi * hth[(i, j)]);
            m.self_adjoint_eigenvalues(faer::Side::Lower)
                .unwrap()
                .into_iter()
                .fold(f64::MIN, f64::max)
        };
        let mut need = f64::INFINITY;
        for k in 0..4000 {
            let phi = 10f64.powf(-3.0 + 6.0 * k as f64 / 3999.0);
            need = need.min(lam(phi));
        }
        for (c, feasible) in [(need * 1.01, true), (need * 0.9, false)] {
            let mut lmi = Problem::new();
            let phi = lmi.scalar("φ");
            let omega = Expr::from(Mat::from_fn(n, n, |i, j| if i == j { -c } else { 0.0 }));
            let nb = norm_bounded(
                &omega,
                &[NormBoundedTerm {
                    g: Expr::from(&g),
                    h: h.clone(),
                    phi,
                }],
            )
            .unwrap();
            lmi.negative_definite("NB", &nb).unwrap();
            let ok = lmi.solve(&Settings::default()).is_ok();
            assert_eq!(ok, feasible, "c = {c}, bound {need}");
            if feasible {
                // Sampled uncertainties keep Ω + He(Ĝ M Ĥ) negative definite.
                for _ in 0..50 {
                    let m = Mat::from_fn(2, 2, |_, _| rng.gen_range(-1.0..1.0));
                    let nrm = m.singular_values().unwrap().into_iter().fold(0.0, f64::max);
                    let m = Mat::from_fn(2, 2, |i, j| m[(i, j)] / nrm);
                    let x = &g * &m * &h;
                    let t = Mat::from_fn(n, n, |i, j| {
                        (if i == j { -c } else { 0.0 }) + x[(i, j)] + x[(j, i)]
                    });
                    let top = t
                        .self_adjoint_eigenvalues(faer::Side::Lower)
                        .unwrap()
                        .into_iter()
                        .fold(f64::MIN, f64::max);
                    assert!(top < 0.0, "sampled M violates: {top}");
                }
            }
        }
    }
}
