//! One observer step (2 states, 4 vertices, 1 input, 1 output, weights
//! included) and one controller step (2 states, 4 vertices, 1 input), f64;
//! then the same observer in f32, with the `F(η)⁻¹ L̂(η)` gain, one
//! detector update, and one step of the chapter-2 sliding-mode observer
//! (weights, `F(η)⁻¹ L̂(η)`, the switching gain and the implicit step) in
//! f64 and f32, with the switching terms active and inside the dead zone.

use criterion::{black_box, criterion_main, Criterion};
use lpvev_rt::blend::slack_gain;
use lpvev_rt::controller::Feedback;
use lpvev_rt::detector::{Detector, Evaluation};
use lpvev_rt::observer::{Form, Observer, ObserverData};
use lpvev_rt::sliding_mode::{RectangleWeights, SlidingModeData, SlidingModeObserver, Switching};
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
    let data32 = ObserverData {
        a: data.a.map(|m| m.map(|r| r.map(|v| v as f32))),
        b: data.b.map(|m| m.map(|r| r.map(|v| v as f32))),
        c: data.c.map(|m| m.map(|r| r.map(|v| v as f32))),
        l: data.l.map(|m| m.map(|r| r.map(|v| v as f32))),
        form: Form::Euler { h: 1e-3f32 },
    };
    let mut obs = Observer::new(data, [0.0, 0.0]).unwrap();
    let mut obs_slack = obs;
    let mut obs32 = Observer::new(data32, [0.0, 0.0]).unwrap();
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
    let f = [
        [[1.0, 0.2], [0.1, 1.5]],
        [[1.3, 0.0], [0.2, 0.9]],
        [[1.1, 0.1], [0.0, 1.2]],
        [[0.9, 0.3], [0.1, 1.0]],
    ];
    let l_hat = [
        [[0.4], [2.5]],
        [[0.2], [1.9]],
        [[0.3], [2.1]],
        [[0.5], [1.7]],
    ];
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
    let mut det = Detector::<f64, 1, 1, 1000>::new([[2.0]], 0.05, 100, Evaluation::Rms).unwrap();
    c.bench_function("detector update (1 residual, window 1000)", |bch| {
        bch.iter(|| black_box(det.update(black_box(&[0.01]))))
    });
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

/// The chapter-2 observer with EGV-like vertex data (the design of
/// `examples/ch2_sliding_mode_observer.toml` rounded), dead zone 0.01 rad/s.
fn smo_data() -> SlidingModeData<f64, 2, 1, 1, 4> {
    SlidingModeData {
        a: [
            [[-15.39, -0.947], [6.11, -15.23]],
            [[-153.9, -9.47], [6.11, -152.3]],
            [[-15.39, -0.947], [0.61, -15.23]],
            [[-153.9, -9.47], [0.61, -152.3]],
        ],
        b1: [
            [[6.30], [77.9]],
            [[62.9], [77.9]],
            [[6.30], [77.9]],
            [[62.9], [77.9]],
        ],
        f: [
            [[1.0, 0.1], [0.05, 1.2]],
            [[1.1, 0.0], [0.1, 0.9]],
            [[0.9, 0.1], [0.0, 1.1]],
            [[1.0, 0.2], [0.1, 1.0]],
        ],
        l_hat: [
            [[0.4], [12.5]],
            [[0.2], [9.9]],
            [[0.3], [11.1]],
            [[0.5], [10.7]],
        ],
        c: [[0.0, 1.0]],
        p: [[2.0, 0.1], [0.1, 0.02]],
        c1: [1567.8; 4],
        c2: [0.17, 12.6, 0.22, 13.0],
        h: 1e-3,
        switching: Switching::DeadZone { eps_y: 0.01 },
    }
}

fn bench_smo(c: &mut Criterion) {
    let w = RectangleWeights::new(1.0, 10.0).unwrap();
    let d = smo_data();
    let mut obs = SlidingModeObserver::new(d, [0.0, 0.0]).unwrap();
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
    let m32 = |m: [[f64; 2]; 2]| m.map(|r| r.map(|v| v as f32));
    let v32 = |m: [[f64; 1]; 2]| m.map(|r| r.map(|v| v as f32));
    let d32 = SlidingModeData {
        a: d.a.map(m32),
        b1: d.b1.map(v32),
        f: d.f.map(m32),
        l_hat: d.l_hat.map(v32),
        c: [[0.0f32, 1.0]],
        p: m32(d.p),
        c1: d.c1.map(|v| v as f32),
        c2: d.c2.map(|v| v as f32),
        h: 1e-3f32,
        switching: Switching::DeadZone { eps_y: 0.01f32 },
    };
    let w32 = RectangleWeights::new(1.0f32, 10.0).unwrap();
    let mut obs32 = SlidingModeObserver::new(d32, [0.0, 0.0]).unwrap();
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
