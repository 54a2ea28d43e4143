//! One observer step (2 states, 4 vertices, 1 input, 1 output, weights
//! included) and one controller step (2 states, 4 vertices, 1 input), f64.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use lpvev_rt::controller::Feedback;
use lpvev_rt::observer::{Form, Observer, ObserverData};
use lpvev_rt::weights::BoxWeights;

fn bench(c: &mut Criterion) {
    let map = BoxWeights::<f64, 2, 4>::new([5.0, 0.3], [30.0, 1.0]).unwrap();
    let data = ObserverData {
        a: [
            [[-2.0, 0.5], [-1.0, -3.0]],
            [[-2.5, 0.4], [-1.2, -2.0]],
            [[-1.5, 0.6], [-0.8, -3.5]],
            [[-3.0, 0.3], [-1.1, -2.5]],
        ],
        b: [
            [[1.0], [0.5]],
            [[1.1], [0.4]],
            [[0.9], [0.6]],
            [[1.2], [0.3]],
        ],
        c: [[[0.0, 1.0]]; 4],
        l: [
            [[0.3], [2.0]],
            [[0.2], [1.8]],
            [[0.4], [2.2]],
            [[0.1], [1.5]],
        ],
        form: Form::Euler { h: 1e-3 },
    };
    let mut obs = Observer::new(data, [0.0, 0.0]).unwrap();
    c.bench_function(
        "observer step (2 states, 4 vertices, with weights)",
        |bch| {
            bch.iter(|| {
                let eta = map.weights(black_box(&[12.0, 0.7])).unwrap_or([0.25; 4]);
                black_box(obs.step(&eta, black_box(&[0.1]), black_box(&[0.02])))
            })
        },
    );
    let k = Feedback::new(
        [
            [[-1.0, -2.0]],
            [[-1.5, -2.5]],
            [[-0.8, -1.5]],
            [[-1.2, -3.0]],
        ],
        [-0.2],
        [0.2],
    )
    .unwrap();
    c.bench_function(
        "controller step (2 states, 4 vertices, with weights)",
        |bch| {
            bch.iter(|| {
                let eta = map.weights(black_box(&[12.0, 0.7])).unwrap_or([0.25; 4]);
                black_box(k.step(&eta, black_box(&[0.05, -0.01])))
            })
        },
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
