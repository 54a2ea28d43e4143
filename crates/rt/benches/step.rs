//! One observer step (2 states, 4 vertices, 1 input, 1 output, weights
//! included) and one controller step (2 states, 4 vertices, 1 input), f64;
//! then the same observer in f32, with the `F(η)⁻¹ L̂(η)` gain, one
//! detector update, and one step of the chapter-2 sliding-mode observer
//! (weights, `F(η)⁻¹ L̂(η)`, the switching gain and the implicit step) in
//! f64 and f32, with the switching terms active and inside the dead zone.
//! The blocks are those of `blocks.rs`; `floor.rs` times the same calls as
//! the fastest of many batches, which a shared machine disturbs less.

use criterion::{black_box, criterion_main, Criterion};
use lpvev_rt::blend::slack_gain;
use lpvev_rt::observer::Observer;
use lpvev_rt::sliding_mode::{RectangleWeights, SlidingModeObserver};
use lpvev_rt::weights::BoxWeights;

mod blocks;

fn bench(c: &mut Criterion) {
    let map = blocks::box_map();
    let mut obs = Observer::new(blocks::observer_data(), [0.0, 0.0]).unwrap();
    let mut obs_slack = obs;
    let mut obs32 = Observer::new(blocks::observer_data32(), [0.0, 0.0]).unwrap();
    let map32 = BoxWeights::<f32, 2, 4>::new([5.0, 0.3], [30.0, 1.0]).unwrap();
    c.bench_function(
        "observer step (2 states, 4 vertices, with weights)",
        |bch| {
            bch.iter(|| {
                let eta = map.weights(black_box(&[12.0, 0.7])).unwrap_or([0.25; 4]);
                black_box(obs.step(&eta, black_box(&[0.1]), black_box(&[0.02])))
            })
        },
    );
    c.bench_function(
        "observer step f32 (2 states, 4 vertices, with weights)",
        |bch| {
            bch.iter(|| {
                let eta = map32.weights(black_box(&[12.0, 0.7])).unwrap_or([0.25; 4]);
                black_box(obs32.step(&eta, black_box(&[0.1]), black_box(&[0.02])))
            })
        },
    );
    let (f, l_hat) = blocks::slack();
    c.bench_function(
        "observer step with F(η)⁻¹L̂(η) (2 states, 4 vertices)",
        |bch| {
            bch.iter(|| {
                let eta = map.weights(black_box(&[12.0, 0.7])).unwrap_or([0.25; 4]);
                let gain = slack_gain(&f, &l_hat, &eta).unwrap_or([[0.0], [0.0]]);
                black_box(obs_slack.step_with_gain(
                    &eta,
                    &gain,
                    black_box(&[0.1]),
                    black_box(&[0.02]),
                ))
            })
        },
    );
    let mut det = blocks::detector();
    c.bench_function("detector update (1 residual, window 1000)", |bch| {
        bch.iter(|| black_box(det.update(black_box(&[0.01]))))
    });
    let k = blocks::feedback();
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

fn bench_smo(c: &mut Criterion) {
    let w = RectangleWeights::new(1.0, 10.0).unwrap();
    let mut obs = SlidingModeObserver::new(blocks::smo_data(), [0.0, 0.0]).unwrap();
    // y far from C x̂: κ > 0, the implicit step (and the dead-zone stop).
    c.bench_function(
        "sliding-mode observer step, switching active (f64)",
        |bch| {
            bch.iter(|| {
                let _ = obs.set_state([0.01, 0.1]);
                let eta = w.weights(black_box(6.0)).unwrap_or([0.25; 4]);
                black_box(obs.step(&eta, black_box(&[0.02]), black_box(&[0.2])))
            })
        },
    );
    c.bench_function(
        "sliding-mode observer step, in the dead zone (f64)",
        |bch| {
            bch.iter(|| {
                let _ = obs.set_state([0.01, 0.1]);
                let eta = w.weights(black_box(6.0)).unwrap_or([0.25; 4]);
                black_box(obs.step(&eta, black_box(&[0.02]), black_box(&[0.105])))
            })
        },
    );
    let w32 = RectangleWeights::new(1.0f32, 10.0).unwrap();
    let mut obs32 = SlidingModeObserver::new(blocks::smo_data32(), [0.0, 0.0]).unwrap();
    c.bench_function(
        "sliding-mode observer step, switching active (f32)",
        |bch| {
            bch.iter(|| {
                let _ = obs32.set_state([0.01, 0.1]);
                let eta = w32.weights(black_box(6.0)).unwrap_or([0.25; 4]);
                black_box(obs32.step(&eta, black_box(&[0.02]), black_box(&[0.2])))
            })
        },
    );
}

/// The criterion group of this file (a private module, so that the
/// function the macro generates is not part of an API).
mod group {
    criterion::criterion_group!(benches, super::bench, super::bench_smo);
}
criterion_main!(group::benches);
