//! The same closed loop — weights, `F⁻¹L̂` gain, observer, detector,
//! controller — run in `f32` and `f64`: the two agree to 1e-5.

use lpvev_rt::blend::slack_gain;
use lpvev_rt::controller::Feedback;
use lpvev_rt::detector::{Detector, Evaluation};
use lpvev_rt::observer::{Form, Observer, ObserverData};
use lpvev_rt::weights::{BoxWeights, ChordWeights, InverseSpeedWeights};
use lpvev_rt::{Mat, Real};

fn m<R: Real, const M: usize, const C: usize>(x: [[f64; C]; M]) -> Mat<R, M, C> {
    x.map(|row| row.map(R::from_f64))
}

/// Per sample: `(x̂₁, x̂₂, J, u, η₁ of the chord map)`.
fn run<R: Real>() -> Vec<[f64; 5]> {
    let r = R::from_f64;
    let bx = BoxWeights::<R, 2, 4>::new([r(5.0), r(0.3)], [r(30.0), r(1.0)]).unwrap();
    let chord = ChordWeights::new(r(5.0), r(30.0)).unwrap();
    let two = InverseSpeedWeights::new(r(5.0), r(30.0)).unwrap();
    let data = ObserverData {
        a: [
            m([[-2.0, 0.5], [-1.0, -3.0]]),
            m([[-2.5, 0.4], [-1.2, -2.0]]),
            m([[-1.5, 0.6], [-0.8, -3.5]]),
            m([[-3.0, 0.3], [-1.1, -2.5]]),
        ],
        b: [
            m([[1.0], [0.5]]),
            m([[1.1], [0.4]]),
            m([[0.9], [0.6]]),
            m([[1.2], [0.3]]),
        ],
        c: [m([[0.0, 1.0]]); 4],
        l: [m([[0.3], [2.0]]); 4],
        form: Form::Euler { h: r(1e-3) },
    };
    let f = [m([[1.0, 0.2], [0.1, 1.5]]), m([[1.3, 0.0], [0.2, 0.9]])];
    let l_hat = [m([[0.4], [2.5]]), m([[0.2], [1.9]])];
    let mut obs = Observer::new(data, [r(0.1), r(-0.1)]).unwrap();
    let mut det = Detector::<R, 1, 1, 200>::new(m([[2.0]]), r(0.05), 100, Evaluation::Rms).unwrap();
    let ctl = Feedback::new(
        [
            m([[-1.0, -2.0]]),
            m([[-1.5, -2.5]]),
            m([[-0.8, -1.5]]),
            m([[-1.2, -3.0]]),
        ],
        [r(-0.2)],
        [r(0.2)],
    )
    .unwrap();
    let mut out = Vec::new();
    let mut u = [R::ZERO];
    for k in 0..2000 {
        let t = k as f64 * 1e-3;
        let vx = 5.0 + 12.0 * t;
        let eta = bx.weights(&[r(vx), r(0.3 + 0.3 * t)]).unwrap();
        let gain = slack_gain(&f, &l_hat, &two.weights(r(vx)).unwrap()).unwrap();
        let y = [r(0.2 * (5.0 * t).sin())];
        let nu = if k % 2 == 0 {
            obs.step(&eta, &u, &y).unwrap()
        } else {
            obs.step_with_gain(&eta, &gain, &u, &y).unwrap()
        };
        let dec = det.update(&nu).unwrap();
        u = ctl.step(&eta, obs.state()).unwrap().u;
        let x = obs.state();
        out.push([
            x[0].to_f64(),
            x[1].to_f64(),
            dec.j.to_f64(),
            u[0].to_f64(),
            chord.weights(r(vx)).unwrap()[0].to_f64(),
        ]);
    }
    out
}

#[test]
fn f32_and_f64_agree_to_1e_5() {
    let (a, b) = (run::<f32>(), run::<f64>());
    let worst = a
        .iter()
        .zip(&b)
        .flat_map(|(p, q)| p.iter().zip(q).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max);
    eprintln!("largest f32/f64 difference {worst:.2e}");
    assert!(worst < 1e-5, "largest f32/f64 difference {worst}");
    assert!(
        b.iter().any(|s| s[0].abs() > 1e-3),
        "the run is not trivial"
    );
}
