//! The observer blocks with two measured outputs (yaw rate and lateral
//! acceleration, docs/theory/ch1.md#measurements, docs/theory/ch2.md#measurements):
//! the Luenberger step with the steering feedthrough against a dense
//! formula written here, on the vertex data of a `p = 2` design of
//! `lpvev-lpv`; the sliding-mode step with a scheduled `C(α̂)` against
//! `lpvev-lpv`'s offline observer on a recording.

// Index loops mirror the matrix formulas.
#![allow(clippy::needless_range_loop)]

use faer::Mat as FMat;
use lpvev_lpv::model::{BicycleParams, MeasuredOutput, Measurement, MeasurementSet};
use lpvev_lpv::synthesis::sliding_mode_observer::online::{
    SlidingModeObserver as Offline, Switching as OfflineSwitching,
};
use lpvev_lpv::synthesis::sliding_mode_observer::{
    egv_polytope_with, sliding_mode_observer, LambdaSearch, SmoOptions, SmoProblem,
};
use lpvev_lpv::synthesis::{observer, DesignOptions};
use lpvev_lpv::SchedulingMap;
use lpvev_rt::feedthrough::remove_feedthrough;
use lpvev_rt::observer::{Form, Observer, ObserverData};
use lpvev_rt::sliding_mode::{RectangleWeights, SlidingModeData, SlidingModeObserver, Switching};
use lpvev_rt::weights::ChordWeights;
use lpvev_rt::RtError;

const V_MIN: f64 = 1.0;
const V_MAX: f64 = 10.0;

fn two_outputs(w_r: f64, w_ay: f64) -> MeasurementSet {
    MeasurementSet::new(vec![
        MeasuredOutput {
            quantity: Measurement::YawRate,
            noise_weight: w_r,
        },
        MeasuredOutput {
            quantity: Measurement::LateralAcceleration,
            noise_weight: w_ay,
        },
    ])
    .unwrap()
}

macro_rules! mat {
    ($m:expr) => {{
        let m = &$m;
        core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
    }};
}

fn blend_dense(ms: &[FMat<f64>], eta: &[f64]) -> Vec<Vec<f64>> {
    let (r, c) = (ms[0].nrows(), ms[0].ncols());
    let mut out = vec![vec![0.0; c]; r];
    for (m, e) in ms.iter().zip(eta) {
        for i in 0..r {
            for j in 0..c {
                out[i][j] += e * m[(i, j)];
            }
        }
    }
    out
}

fn mv(m: &[Vec<f64>], v: &[f64]) -> Vec<f64> {
    m.iter()
        .map(|r| r.iter().zip(v).map(|(a, b)| a * b).sum())
        .collect()
}

/// A drive: speed sweeping the range, steering and a yaw moment, and
/// measurements of the yaw rate and the lateral acceleration.
fn recording(n: usize, h: f64) -> Vec<(f64, f64, f64, f64, f64)> {
    (0..n)
        .map(|k| {
            let t = k as f64 * h;
            let vx = 5.5 + 5.0 * (0.7 * t).sin();
            let delta = 0.05 * (2.0 * t).sin();
            let mz = 200.0 * (0.9 * t).cos();
            let r = 0.2 * (2.0 * t - 0.3).sin() + if k % 500 < 5 { 0.05 } else { 0.0 };
            let ay = vx * r + 0.3 * (5.0 * t).sin();
            (vx, delta, mz, r, ay)
        })
        .collect()
}

#[test]
fn luenberger_step_with_two_outputs_and_feedthrough_matches_the_dense_formula() {
    // The vertex data of a p = 2 Thm 1.5 design (u = [M_z, δ], the steering
    // known: its feedthrough D_δ into a_y is removed before the step).
    let p = BicycleParams::egv();
    let map = SchedulingMap::chord_polytope(V_MIN, V_MAX).unwrap();
    let sys = p
        .observer_polytope_with(map, &two_outputs(0.01, 0.1))
        .unwrap();
    let opts = DesignOptions {
        grid_points: 21,
        ..DesignOptions::default()
    };
    let d = observer(&sys, &FMat::identity(2, 2), &opts).unwrap();
    let v = sys.vertices();
    let b: Vec<FMat<f64>> = v
        .iter()
        .map(|x| FMat::from_fn(2, 2, |i, j| if j == 0 { x.b[(i, 0)] } else { x.e[(i, 0)] }))
        .collect();
    let dd: Vec<FMat<f64>> = v
        .iter()
        .map(|x| FMat::from_fn(2, 2, |i, j| if j == 0 { x.d[(i, 0)] } else { x.f[(i, 0)] }))
        .collect();
    let h = 1e-4;
    let data = ObserverData::<f64, 2, 2, 2, 3> {
        a: core::array::from_fn(|i| mat!(v[i].a)),
        b: core::array::from_fn(|i| mat!(b[i])),
        c: core::array::from_fn(|i| mat!(v[i].c)),
        l: core::array::from_fn(|i| mat!(d.gains[i])),
        form: Form::Euler { h },
    };
    let dv: [[[f64; 2]; 2]; 3] = core::array::from_fn(|i| mat!(dd[i]));
    let weights = ChordWeights::new(V_MIN, V_MAX).unwrap();
    let mut obs = Observer::new(data, [0.01, 0.0]).unwrap();
    let mut x = vec![0.01, 0.0];
    let cs: Vec<FMat<f64>> = v.iter().map(|x| x.c.clone()).collect();
    let as_: Vec<FMat<f64>> = v.iter().map(|x| x.a.clone()).collect();
    for &(vx, delta, mz, r, ay) in &recording(2000, h) {
        let eta = weights.weights(vx).unwrap();
        let u = [mz, delta];
        let y = remove_feedthrough(&dv, &eta, &u, &[r, ay]).unwrap();
        let nu = obs.step(&eta, &u, &y).unwrap();
        // Dense: ν = y − C x̂ − D u, x̂⁺ = x̂ + h (A x̂ + B u + L ν).
        let (a, bb, c, dm, l) = (
            blend_dense(&as_, &eta),
            blend_dense(&b, &eta),
            blend_dense(&cs, &eta),
            blend_dense(&dd, &eta),
            blend_dense(&d.gains, &eta),
        );
        let (cx, du) = (mv(&c, &x), mv(&dm, &u));
        let nu_ref: Vec<f64> = (0..2).map(|i| [r, ay][i] - cx[i] - du[i]).collect();
        let (ax, bu, ln) = (mv(&a, &x), mv(&bb, &u), mv(&l, &nu_ref));
        let next: Vec<f64> = (0..2).map(|i| x[i] + h * (ax[i] + bu[i] + ln[i])).collect();
        for i in 0..2 {
            assert!((nu[i] - nu_ref[i]).abs() <= 1e-12 * (1.0 + nu_ref[i].abs()));
            assert!((obs.state()[i] - next[i]).abs() <= 1e-12 * (1.0 + next[i].abs()));
        }
        x = obs.state().to_vec();
    }
    // Bad inputs are flagged and change nothing.
    let eta = weights.weights(5.0).unwrap();
    assert_eq!(
        remove_feedthrough(&dv, &eta, &[f64::NAN, 0.0], &[0.0, 0.0]),
        Err(RtError::NonFinite)
    );
    assert_eq!(
        remove_feedthrough(&dv, &eta, &[0.0, 1e308], &[0.0, -1e308]),
        Err(RtError::Overflow)
    );
}

#[test]
fn sliding_mode_step_with_a_scheduled_output_reproduces_the_offline_observer() {
    let params = BicycleParams::egv();
    let sys = egv_polytope_with(&params, V_MIN, V_MAX, &two_outputs(1.0, 1.0)).unwrap();
    let problem = SmoProblem {
        sys,
        weight_error: None,
        delta1: 5922.0,
        g: FMat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.0 }),
    };
    let options = SmoOptions {
        lambda: LambdaSearch::Fixed(0.1),
        decay_rate: 5.0,
        grid_points: 11,
        ..SmoOptions::default()
    };
    let d = sliding_mode_observer(&problem, &options).unwrap();
    let v = d.problem.sys.vertices();
    let unit = |i: usize| {
        let mut e = [0.0; 4];
        e[i] = 1.0;
        e
    };
    let h = 1e-3;
    let cv: [[[f64; 2]; 2]; 4] = core::array::from_fn(|i| mat!(v[i].c));
    let dv: [[[f64; 1]; 2]; 4] = core::array::from_fn(|i| mat!(v[i].d));
    let weights = RectangleWeights::new(V_MIN, V_MAX).unwrap();
    let map = SchedulingMap::InverseSpeedRectangle {
        v_min: V_MIN,
        v_max: V_MAX,
    };
    let eps = 0.05;
    for (sw, osw) in [
        (
            Switching::DeadZone { eps_y: eps },
            OfflineSwitching::DeadZone { eps_y: eps },
        ),
        (
            Switching::BoundaryLayer { eps_y: eps },
            OfflineSwitching::BoundaryLayer { eps_y: eps },
        ),
        (Switching::Off, OfflineSwitching::Off),
    ] {
        let data = SlidingModeData::<f64, 2, 1, 2, 4> {
            a: core::array::from_fn(|i| mat!(v[i].a)),
            b1: core::array::from_fn(|i| mat!(v[i].b)),
            f: core::array::from_fn(|i| mat!(d.f[i])),
            l_hat: core::array::from_fn(|i| mat!(d.l_hat[i])),
            c: cv[0],
            p: mat!(d.p),
            c1: core::array::from_fn(|i| d.c1(&unit(i))),
            c2: core::array::from_fn(|i| d.c2(&unit(i))),
            h,
            switching: sw,
        };
        let x0 = [0.02, -0.1];
        let mut rt = SlidingModeObserver::new(data, x0).unwrap();
        let mut off = Offline::new(&d, osw, &x0).unwrap();
        let (mut worst, mut injecting, mut xmax) = (0.0_f64, 0usize, 0.0_f64);
        for &(vx, delta, _, r, ay) in &recording(3000, h) {
            let alpha = weights.weights(vx).unwrap();
            let alpha_off = map.weights(&[vx.clamp(V_MIN, V_MAX)]).unwrap();
            let y = remove_feedthrough(&dv, &alpha, &[delta], &[r, ay]).unwrap();
            let s = rt.step_scheduled_output(&alpha, &cv, &[delta], &y).unwrap();
            let info = off.step(h, &alpha_off, &[delta], &[r, ay]).unwrap();
            for i in 0..2 {
                worst = worst.max((rt.state()[i] - off.state()[i]).abs());
                xmax = xmax.max(off.state()[i].abs());
                assert!((s.innovation[i] - info.innovation[i]).abs() <= 1e-12);
            }
            if info.kappa > 0.0 {
                injecting += 1;
            }
        }
        eprintln!("{sw:?}: worst {worst:e}, |x| ≤ {xmax:e}, injecting {injecting}");
        assert!(worst <= 1e-12 * (1.0 + xmax), "{sw:?}: worst {worst:e}");
        if sw != Switching::Off {
            assert!(injecting > 0, "{sw:?}: the switching terms never acted");
        }
    }
}
