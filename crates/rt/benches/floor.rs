//! The step benchmarks of `step.rs` timed as the fastest of many batches:
//! `BATCHES` batches of `STEPS` calls each, per block the least and the
//! median time per call over the batches, in ns.  On a shared machine the
//! least batch is the one another process disturbed least, so it moves
//! far less between runs than a mean (criterion's figures of `step.rs`).
//!
//! `cargo bench -p lpvev-rt --bench floor`

use std::hint::black_box;
use std::time::Instant;

use lpvev_rt::blend::slack_gain;
use lpvev_rt::observer::Observer;
use lpvev_rt::sliding_mode::{RectangleWeights, SlidingModeObserver};
use lpvev_rt::weights::BoxWeights;

mod blocks;

const BATCHES: usize = 400;
const STEPS: usize = 2000;

/// `(least, median)` time per call of `f` over the batches, in ns.
fn floor(mut f: impl FnMut()) -> (f64, f64) {
    for _ in 0..STEPS * 20 {
        f();
    }
    let mut per: Vec<f64> = (0..BATCHES)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..STEPS {
                f();
            }
            t.elapsed().as_nanos() as f64 / STEPS as f64
        })
        .collect();
    per.sort_by(f64::total_cmp);
    (per[0], per[BATCHES / 2])
}

fn main() {
    // `cargo bench` passes `--bench`; a filter argument selects blocks.
    let filter: Option<String> = std::env::args().skip(1).find(|a| !a.starts_with("--"));
    let report = |name: &str, f: &mut dyn FnMut()| {
        if filter.as_ref().is_some_and(|p| !name.contains(p.as_str())) {
            return;
        }
        let (least, median) = floor(f);
        println!("{name:<58} least {least:7.2} ns   median {median:7.2} ns");
    };
    let map = blocks::box_map();
    let map32 = BoxWeights::<f32, 2, 4>::new([5.0, 0.3], [30.0, 1.0]).unwrap();
    let mut obs = Observer::new(blocks::observer_data(), [0.0, 0.0]).unwrap();
    let mut obs_slack = obs;
    let mut obs32 = Observer::new(blocks::observer_data32(), [0.0, 0.0]).unwrap();
    report("observer step (f64, with weights)", &mut || {
        let eta = map.weights(black_box(&[12.0, 0.7])).unwrap_or([0.25; 4]);
        let _ = black_box(obs.step(&eta, black_box(&[0.1]), black_box(&[0.02])));
    });
    report("observer step (f32, with weights)", &mut || {
        let eta = map32.weights(black_box(&[12.0, 0.7])).unwrap_or([0.25; 4]);
        let _ = black_box(obs32.step(&eta, black_box(&[0.1]), black_box(&[0.02])));
    });
    let (f, l_hat) = blocks::slack();
    report(
        "observer step with F(η)⁻¹L̂(η) (f64, with weights)",
        &mut || {
            let eta = map.weights(black_box(&[12.0, 0.7])).unwrap_or([0.25; 4]);
            let gain = slack_gain(&f, &l_hat, &eta).unwrap_or([[0.0], [0.0]]);
            let _ = black_box(obs_slack.step_with_gain(
                &eta,
                &gain,
                black_box(&[0.1]),
                black_box(&[0.02]),
            ));
        },
    );
    let mut det = blocks::detector();
    report("detector update (1 residual, window 1000)", &mut || {
        let _ = black_box(det.update(black_box(&[0.01])));
    });
    let k = blocks::feedback();
    report("controller step (f64, with weights)", &mut || {
        let eta = map.weights(black_box(&[12.0, 0.7])).unwrap_or([0.25; 4]);
        let _ = black_box(k.step(&eta, black_box(&[0.05, -0.01])));
    });
    let w = RectangleWeights::new(1.0, 10.0).unwrap();
    let mut smo = SlidingModeObserver::new(blocks::smo_data(), [0.0, 0.0]).unwrap();
    report("sliding-mode step, switching active (f64)", &mut || {
        let _ = smo.set_state([0.01, 0.1]);
        let eta = w.weights(black_box(6.0)).unwrap_or([0.25; 4]);
        let _ = black_box(smo.step(&eta, black_box(&[0.02]), black_box(&[0.2])));
    });
    report("sliding-mode step, in the dead zone (f64)", &mut || {
        let _ = smo.set_state([0.01, 0.1]);
        let eta = w.weights(black_box(6.0)).unwrap_or([0.25; 4]);
        let _ = black_box(smo.step(&eta, black_box(&[0.02]), black_box(&[0.105])));
    });
    let w32 = RectangleWeights::new(1.0f32, 10.0).unwrap();
    let mut smo32 = SlidingModeObserver::new(blocks::smo_data32(), [0.0, 0.0]).unwrap();
    report("sliding-mode step, switching active (f32)", &mut || {
        let _ = smo32.set_state([0.01, 0.1]);
        let eta = w32.weights(black_box(6.0)).unwrap_or([0.25; 4]);
        let _ = black_box(smo32.step(&eta, black_box(&[0.02]), black_box(&[0.2])));
    });
}
