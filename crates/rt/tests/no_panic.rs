//! No finite input panics: arbitrary finite values (any magnitude, any
//! sign, subnormals) into every constructor and step; after any sequence of
//! calls, successful or not, the observer state is finite.

use lpvev_rt::blend::{blend_checked, slack_gain, solve};
use lpvev_rt::controller::Feedback;
use lpvev_rt::detector::{Detector, Evaluation};
use lpvev_rt::kinematic::KinematicBlend;
use lpvev_rt::observer::{Form, Observer, ObserverData};
use lpvev_rt::weights::{BoxWeights, ChordWeights, InverseSpeedWeights};
use proptest::prelude::*;

fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        -10.0f64..10.0,
        prop::num::f64::NORMAL | prop::num::f64::SUBNORMAL | prop::num::f64::ZERO,
    ]
}

fn mat<const M: usize, const C: usize>() -> impl Strategy<Value = [[f64; C]; M]> {
    prop::array::uniform::<_, M>(prop::array::uniform::<_, C>(finite()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn weights_never_panic(lo in finite(), hi in finite(), t1 in finite(), t2 in finite()) {
        if let Ok(b) = BoxWeights::<f64, 2, 4>::new([lo, lo], [hi, hi]) {
            let eta = b.weights(&[t1, t2]).unwrap();
            prop_assert!(eta.iter().all(|&e| (0.0..=1.0).contains(&e)));
        }
        if let Ok(s) = InverseSpeedWeights::new(lo, hi) {
            let eta = s.weights(t1).unwrap();
            prop_assert!(eta.iter().all(|&e| (0.0..=1.0).contains(&e)));
        }
        if let Ok(s) = ChordWeights::new(lo as f32, hi as f32) {
            match s.weights(t1 as f32) {
                Ok(eta) => prop_assert!(eta.iter().all(|&e| (0.0..=1.0).contains(&e))),
                // a huge f64 rounds to ±∞ in f32
                Err(_) => prop_assert!(!(t1 as f32).is_finite()),
            }
        }
    }

    #[test]
    fn blending_and_solving_never_panic(
        f in prop::array::uniform::<_, 2>(mat::<3, 3>()),
        l in prop::array::uniform::<_, 2>(mat::<3, 2>()),
        e1 in finite(), e2 in finite(),
    ) {
        let _ = blend_checked(&l, &[e1, e2]);
        let _ = solve(&f[0], &l[0]);
        if let Ok(x) = slack_gain(&f, &l, &[e1, e2]) {
            prop_assert!(x.iter().flatten().all(|v| v.is_finite()));
        }
        let f32s = f.map(|m| m.map(|r| r.map(|v| v as f32)));
        let l32 = l.map(|m| m.map(|r| r.map(|v| v as f32)));
        let _ = slack_gain(&f32s, &l32, &[e1 as f32, e2 as f32]);
    }

    #[test]
    fn steps_never_panic_and_the_estimate_stays_finite(
        a in prop::array::uniform::<_, 2>(mat::<2, 2>()),
        b in prop::array::uniform::<_, 2>(mat::<2, 1>()),
        l in prop::array::uniform::<_, 2>(mat::<2, 1>()),
        k in prop::array::uniform::<_, 2>(mat::<1, 2>()),
        h in finite(), lo in finite(), hi in finite(), th in finite(),
        samples in prop::collection::vec((finite(), finite(), finite(), finite()), 1..40),
    ) {
        let c = [[[0.0, 1.0]]; 2];
        let form = if h > 0.0 { Form::Euler { h } } else { Form::Discrete };
        let Ok(mut obs) = Observer::new(ObserverData { a, b, c, l, form }, [0.0; 2]) else {
            return Ok(());
        };
        let det = Detector::<f64, 1, 1, 8>::new([[1.0]], th.abs(), 2, Evaluation::Rms);
        let mut det = det.unwrap();
        let mut cum = Detector::<f64, 1, 1, 0>::new([[1.0]], th.abs(), 0, Evaluation::MeanSquare)
            .unwrap();
        let ctl = Feedback::new(k, [lo.min(hi)], [lo.max(hi)]).unwrap();
        for (e, u, y, z) in samples {
            let eta = [e, 1.0 - e];
            if let Ok(nu) = obs.step(&eta, &[u], &[y]) {
                let _ = det.update(&nu);
                let _ = cum.update(&nu);
            }
            let _ = obs.step_with_gain(&eta, &[[z], [u]], &[u], &[y]);
            if let Ok(cmd) = ctl.step(&eta, &[z, y]) {
                prop_assert!(cmd.u[0] >= lo.min(hi) && cmd.u[0] <= lo.max(hi));
            }
            prop_assert!(obs.state().iter().all(|v| v.is_finite()));
        }
    }

    #[test]
    fn kinematic_blend_never_panics(
        k in finite(), v_min in finite(), beta0 in finite(), vx0 in finite(),
        samples in prop::collection::vec((finite(), finite(), finite(), finite(), finite()), 1..40),
    ) {
        let Ok(mut b) = KinematicBlend::new(k, v_min, beta0, vx0) else {
            return Ok(());
        };
        for (beta, ay, r, vx, h) in samples {
            let before = b;
            if b.step(beta, ay, r, vx, h).is_err() {
                prop_assert_eq!(b, before);
            }
            prop_assert!(b.lateral_velocity().is_finite());
            if let Ok(beta) = b.sideslip(vx) {
                prop_assert!(beta.is_finite());
            }
        }
        let Ok(mut b32) = KinematicBlend::new(k as f32, v_min as f32, beta0 as f32, vx0 as f32) else {
            return Ok(());
        };
        let _ = b32.step(1.0, 1e30, -1e30, 1e30, 1.0);
        prop_assert!(b32.lateral_velocity().is_finite());
    }
}
