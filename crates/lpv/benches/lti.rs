//! Criterion bench of the LTI numerics on random stable systems
//! (n = 4, 16, 32; m = p = 2; seeded `StdRng`): H∞ norm (Bruinsma–Steinbuch),
//! H2 norm, Lyapunov (Bartels–Stewart), CARE (Schur method), `expm`, ZOH
//! `c2d` and a 200-point frequency response.  The comparison with
//! python-control / SciPy is `bench/lti_compare.py` (with the example
//! `lti_bench`).
//!
//! ```sh
//! cargo bench -p lpvev-lpv --bench lti -- --warm-up-time 1 --measurement-time 3
//! ```

use criterion::{black_box, criterion_main, Criterion};
use faer::Mat;
use lpvev_lpv::lti::{care, expm, logspace, lyap, StateSpace};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// A random stable system: `A = S − (‖S‖_F + 0.1) I` with `S` uniform in
/// `[−1, 1]/√n`, so every eigenvalue has real part ≤ −0.1.
fn random_stable(rng: &mut StdRng, n: usize, m: usize, p: usize) -> StateSpace {
    let scale = 1.0 / (n as f64).sqrt();
    let s = Mat::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0) * scale);
    let shift = s.norm_l2() + 0.1;
    let a = Mat::from_fn(n, n, |i, j| s[(i, j)] - if i == j { shift } else { 0.0 });
    let b = Mat::from_fn(n, m, |_, _| rng.gen_range(-1.0..1.0));
    let c = Mat::from_fn(p, n, |_, _| rng.gen_range(-1.0..1.0));
    let d = Mat::zeros(p, m);
    match StateSpace::new(a, b, c, d) {
        Ok(sys) => sys,
        Err(e) => panic!("random system: {e}"),
    }
}

fn bench(cr: &mut Criterion) {
    let mut rng = StdRng::seed_from_u64(20261213);
    let omega = logspace(-2.0, 3.0, 200);
    for n in [4usize, 16, 32] {
        let sys = random_stable(&mut rng, n, 2, 2);
        let (a, b, c) = (sys.a().clone(), sys.b().clone(), sys.c().clone());
        let bbt = &b * b.transpose();
        let q = c.transpose() * &c + Mat::<f64>::identity(n, n);
        let r = Mat::<f64>::identity(2, 2);
        let ah = Mat::from_fn(n, n, |i, j| a[(i, j)] * 0.01);
        let mut g = cr.benchmark_group(format!("lti_n{n}_m2_p2"));
        g.bench_function("hinf", |bch| bch.iter(|| black_box(&sys).hinf_norm()));
        g.bench_function("h2", |bch| bch.iter(|| black_box(&sys).h2_norm()));
        g.bench_function("lyap", |bch| bch.iter(|| lyap(black_box(&a), &bbt)));
        g.bench_function("care", |bch| bch.iter(|| care(black_box(&a), &b, &q, &r)));
        g.bench_function("expm", |bch| bch.iter(|| expm(black_box(&ah))));
        g.bench_function("c2d", |bch| bch.iter(|| black_box(&sys).c2d_zoh(0.01)));
        g.bench_function("freqresp_200", |bch| {
            bch.iter(|| {
                omega
                    .iter()
                    .map(|&w| black_box(&sys).freqresp(w))
                    .collect::<Result<Vec<_>, _>>()
            })
        });
        g.finish();
    }
}

/// The criterion group of this file (a private module, so that the
/// function the macro generates is not part of an API).
mod group {
    criterion::criterion_group!(benches, super::bench);
}
criterion_main!(group::benches);
