//! With the `clarabel` feature, the built-in solver and Clarabel agree on the
//! bounded-real-lemma optimum γ* of random stable systems to 1e-6 relative.
#![cfg(feature = "clarabel")]

mod common;

use common::{random, spectral_abscissa};
use faer::Mat;
use lpvev_lmi::{Backend, Settings};
use rand::{rngs::StdRng, Rng, SeedableRng};

fn brl_gamma(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, d: &Mat<f64>, backend: Backend) -> f64 {
    common::brl_gamma(a, b, c, d, &Settings::with_backend(backend))
        .unwrap_or_else(|e| panic!("{backend:?}: {e}"))
}

#[test]
fn builtin_and_clarabel_agree_on_gamma_star() {
    let mut rng = StdRng::seed_from_u64(17);
    let mut compared = 0;
    while compared < 12 {
        let n = rng.gen_range(2..=6);
        let (m, p) = (rng.gen_range(1..=3), rng.gen_range(1..=3));
        let a0 = random(&mut rng, n, n);
        let shift = spectral_abscissa(&a0) + rng.gen_range(0.2..1.5);
        let a = &a0 - faer::Scale(shift) * Mat::<f64>::identity(n, n);
        assert!(spectral_abscissa(&a) < 0.0);
        let b = random(&mut rng, n, m);
        let c = random(&mut rng, p, n);
        let d = if rng.gen_bool(0.5) {
            random(&mut rng, p, m)
        } else {
            Mat::zeros(p, m)
        };
        let g_builtin = brl_gamma(&a, &b, &c, &d, Backend::Builtin);
        let g_clarabel = brl_gamma(&a, &b, &c, &d, Backend::Clarabel);
        let rel = (g_builtin - g_clarabel).abs() / g_clarabel.abs();
        assert!(
            rel <= 1e-6,
            "n={n}: builtin {g_builtin} vs clarabel {g_clarabel} ({rel:.1e})"
        );
        compared += 1;
    }
}
