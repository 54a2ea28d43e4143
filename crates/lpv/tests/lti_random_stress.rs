//! Bruinsma–Steinbuch against bisection on many random systems, including
//! poles close to the imaginary axis, larger orders and badly scaled data.

mod common;

use common::rel_close;
use faer::Mat;
use lpvev_lpv::StateSpace;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn random_system(rng: &mut StdRng) -> StateSpace {
    let n = rng.gen_range(1..=16);
    let m = rng.gen_range(1..=4);
    let p = rng.gen_range(1..=4);
    // Entries spread over a few decades in one system out of three.
    let spread = if rng.gen_bool(1.0 / 3.0) { 3.0 } else { 0.0 };
    let mut entry = |rows: usize, cols: usize| {
        Mat::from_fn(rows, cols, |_, _| {
            rng.gen_range(-1.0..1.0) * 10f64.powf(rng.gen_range(-spread..=spread) / 2.0)
        })
    };
    let mut a = entry(n, n);
    let (b, c) = (entry(n, m), entry(p, n));
    let d = entry(p, m);
    let d = if rng.gen_bool(0.5) {
        d
    } else {
        Mat::zeros(p, m)
    };
    let abscissa = StateSpace::new(a.clone(), b.clone(), c.clone(), d.clone())
        .unwrap()
        .spectral_abscissa()
        .unwrap();
    // Margins down to 1e-4 of the scale: lightly damped modes.
    let margin = 10f64.powf(rng.gen_range(-4.0..0.0)) * a.norm_l2().max(1e-3);
    for i in 0..n {
        a[(i, i)] -= abscissa + margin;
    }
    StateSpace::new(a, b, c, d).unwrap()
}

#[test]
fn bruinsma_steinbuch_agrees_with_bisection_on_300_random_systems() {
    let mut rng = StdRng::seed_from_u64(2024);
    let mut worst = 0.0f64;
    for k in 0..300 {
        let g = random_system(&mut rng);
        let peak = g.linf_peak().unwrap();
        let bisection = g.hinf_norm_bisection(1e-11).unwrap();
        let err = (peak.value() - bisection).abs() / bisection;
        worst = worst.max(err);
        assert!(
            rel_close(peak.value(), bisection, 1e-8),
            "system {k} (n = {}): BS {peak:?} vs bisection {bisection}",
            g.nstates()
        );
        assert!(rel_close(
            g.sigma_max(peak.omega).unwrap(),
            peak.lower,
            1e-12
        ));
    }
    eprintln!("worst relative difference {worst:e}");
}
