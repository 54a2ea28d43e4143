//! Shared helpers of the lpv integration tests.
#![allow(dead_code)]

use faer::Mat;
use lpvev_lpv::StateSpace;
use rand::rngs::StdRng;
use rand::Rng;

/// A random stable system: n ∈ 1..=8, m, p ∈ 1..=3, entries uniform in
/// [−1, 1]; `A` is shifted left so that its spectral abscissa is
/// −margin with margin uniform in [0.05, 1]; `D` is zero one time in three.
pub fn random_stable(rng: &mut StdRng) -> StateSpace {
    let n = rng.gen_range(1..=8);
    let m = rng.gen_range(1..=3);
    let p = rng.gen_range(1..=3);
    let mut entry =
        |rows: usize, cols: usize| Mat::from_fn(rows, cols, |_, _| rng.gen_range(-1.0..1.0));
    let mut a = entry(n, n);
    let b = entry(n, m);
    let c = entry(p, n);
    let d = entry(p, m);
    let zero_d = rng.gen_bool(1.0 / 3.0);
    let d = if zero_d { Mat::zeros(p, m) } else { d };
    let abscissa = StateSpace::new(a.clone(), b.clone(), c.clone(), d.clone())
        .unwrap()
        .spectral_abscissa()
        .unwrap();
    let margin = rng.gen_range(0.05..1.0);
    for i in 0..n {
        a[(i, i)] -= abscissa + margin;
    }
    StateSpace::new(a, b, c, d).unwrap()
}

/// `|x − y| ≤ tol·max(|x|, |y|)`.
pub fn rel_close(x: f64, y: f64, tol: f64) -> bool {
    (x - y).abs() <= tol * x.abs().max(y.abs())
}

/// `max σ̄(G(jω))` over `grid`.
pub fn sweep_max(g: &StateSpace, grid: &[f64]) -> f64 {
    g.sigma_sweep(grid).unwrap().into_iter().fold(0.0, f64::max)
}
