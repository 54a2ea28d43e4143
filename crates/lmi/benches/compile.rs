//! Compile time of a polytopic bounded-real-lemma problem: 4 vertices,
//! n = 10 states, 2 inputs, 2 outputs (55 + 1 scalars, four 14 × 14 LMIs).

use criterion::{criterion_main, Criterion};
use faer::Mat;
use lpvev_lmi::{block, Problem, Settings, Star};
use rand::{rngs::StdRng, Rng, SeedableRng};

fn random(rng: &mut StdRng, r: usize, c: usize) -> Mat<f64> {
    Mat::from_fn(r, c, |_, _| rng.gen_range(-1.0..1.0))
}

/// `(A, B, C, D)` of one vertex.
type Vertex = (Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>);

fn build(vertices: &[Vertex]) -> Problem {
    let (n, m, p) = (
        vertices[0].0.nrows(),
        vertices[0].1.ncols(),
        vertices[0].2.nrows(),
    );
    let mut lmi = Problem::new();
    let pm = lmi.symmetric("P", n);
    let gamma = lmi.scalar("γ");
    for (i, (a, b, c, d)) in vertices.iter().enumerate() {
        let brl = block![
            [(&pm * a).he(), &pm * b, c.transpose().to_owned()],
            [
                Star,
                -gamma.times(&Mat::identity(m, m)),
                d.transpose().to_owned()
            ],
            [Star, Star, -gamma.times(&Mat::identity(p, p))],
        ];
        lmi.negative_definite(&format!("vertex {} bounded-real", i + 1), &brl)
            .expect("well-formed LMI");
    }
    lmi.positive_definite("P ≻ 0", &pm)
        .expect("well-formed LMI");
    lmi.minimise(&gamma).expect("scalar objective");
    lmi
}

fn bench_compile(c: &mut Criterion) {
    let mut rng = StdRng::seed_from_u64(7);
    let (n, m, p) = (10, 2, 2);
    let vertices: Vec<_> = (0..4)
        .map(|_| {
            (
                random(&mut rng, n, n),
                random(&mut rng, n, m),
                random(&mut rng, p, n),
                random(&mut rng, p, m),
            )
        })
        .collect();
    let settings = Settings::default();
    c.bench_function("brl_4_vertices_n10_build", |bch| {
        bch.iter(|| build(&vertices))
    });
    let problem = build(&vertices);
    c.bench_function("brl_4_vertices_n10_compile", |bch| {
        bch.iter(|| problem.compile(&settings).expect("compiles"))
    });
    c.bench_function("brl_4_vertices_n10_build_and_compile", |bch| {
        bch.iter(|| build(&vertices).compile(&settings).expect("compiles"))
    });
}

/// The criterion group of this file (a private module, so that the
/// function the macro generates is not part of an API).
mod group {
    criterion::criterion_group!(benches, super::bench_compile);
}
criterion_main!(group::benches);
