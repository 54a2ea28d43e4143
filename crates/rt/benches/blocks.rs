//! The online blocks the step benchmarks time (`step.rs` with criterion,
//! `floor.rs` as the fastest of many batches): one definition of each.

use lpvev_rt::controller::Feedback;
use lpvev_rt::detector::{Detector, Evaluation};
use lpvev_rt::observer::{Form, ObserverData};
use lpvev_rt::sliding_mode::{SlidingModeData, Switching};
use lpvev_rt::weights::BoxWeights;

/// The 4-vertex box of the observer and controller benchmarks.
pub fn box_map() -> BoxWeights<f64, 2, 4> {
    BoxWeights::new([5.0, 0.3], [30.0, 1.0]).unwrap()
}

/// An observer of 2 states, 1 input, 1 output, 4 vertices (Euler, 1 ms).
pub fn observer_data() -> ObserverData<f64, 2, 1, 1, 4> {
    ObserverData {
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
    }
}

/// [`observer_data`] in f32.
pub fn observer_data32() -> ObserverData<f32, 2, 1, 1, 4> {
    let d = observer_data();
    ObserverData {
        a: d.a.map(|m| m.map(|r| r.map(|v| v as f32))),
        b: d.b.map(|m| m.map(|r| r.map(|v| v as f32))),
        c: d.c.map(|m| m.map(|r| r.map(|v| v as f32))),
        l: d.l.map(|m| m.map(|r| r.map(|v| v as f32))),
        form: Form::Euler { h: 1e-3f32 },
    }
}

/// The slack `Fⱼ` and `L̂ⱼ` of the `F(η)⁻¹ L̂(η)` gain.
pub type Slack = ([[[f64; 2]; 2]; 4], [[[f64; 1]; 2]; 4]);

/// The slack `Fⱼ` and `L̂ⱼ` of the `F(η)⁻¹ L̂(η)` gain.
pub fn slack() -> Slack {
    (
        [
            [[1.0, 0.2], [0.1, 1.5]],
            [[1.3, 0.0], [0.2, 0.9]],
            [[1.1, 0.1], [0.0, 1.2]],
            [[0.9, 0.3], [0.1, 1.0]],
        ],
        [
            [[0.4], [2.5]],
            [[0.2], [1.9]],
            [[0.3], [2.1]],
            [[0.5], [1.7]],
        ],
    )
}

/// A detector of one residual, window 1000.
pub fn detector() -> Detector<f64, 1, 1, 1000> {
    Detector::new([[2.0]], 0.05, 100, Evaluation::Rms).unwrap()
}

/// A state feedback of 2 states, 4 vertices, |u| ≤ 0.2.
pub fn feedback() -> Feedback<f64, 1, 2, 4> {
    Feedback::new(
        [
            [[-1.0, -2.0]],
            [[-1.5, -2.5]],
            [[-0.8, -1.5]],
            [[-1.2, -3.0]],
        ],
        [-0.2],
        [0.2],
    )
    .unwrap()
}

/// The chapter-2 observer with EGV-like vertex data (the design of
/// `examples/ch2_sliding_mode_observer.toml` rounded), dead zone 0.01 rad/s.
pub fn smo_data() -> SlidingModeData<f64, 2, 1, 1, 4> {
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

/// [`smo_data`] in f32.
pub fn smo_data32() -> SlidingModeData<f32, 2, 1, 1, 4> {
    let d = smo_data();
    let m32 = |m: [[f64; 2]; 2]| m.map(|r| r.map(|v| v as f32));
    let v32 = |m: [[f64; 1]; 2]| m.map(|r| r.map(|v| v as f32));
    SlidingModeData {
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
    }
}
