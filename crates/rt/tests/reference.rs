//! Every runtime step against an independent dense implementation written
//! here with `Vec<f64>`, and the weights against `lpvev-lpv`'s
//! `SchedulingMap::weights` (the offline code the gains were designed with).

// Index loops mirror the matrix formulas of the dense references.
#![allow(clippy::needless_range_loop)]

use lpvev_lpv::polytope::SchedulingMap;
use lpvev_rt::blend::{blend, blend_checked, slack_gain, solve};
use lpvev_rt::controller::Feedback;
use lpvev_rt::detector::{Detector, Evaluation};
use lpvev_rt::observer::{Form, Observer, ObserverData};
use lpvev_rt::weights::{BoxWeights, ChordWeights, InverseSpeedWeights};
use lpvev_rt::{Mat, RtError};

type Dense = Vec<Vec<f64>>;

fn dense<const M: usize, const C: usize>(m: &Mat<f64, M, C>) -> Dense {
    m.iter().map(|r| r.to_vec()).collect()
}

fn matvec(m: &Dense, v: &[f64]) -> Vec<f64> {
    m.iter()
        .map(|r| r.iter().zip(v).map(|(a, b)| a * b).sum())
        .collect()
}

fn dense_blend(ms: &[Dense], eta: &[f64]) -> Dense {
    let (r, c) = (ms[0].len(), ms[0][0].len());
    let mut out = vec![vec![0.0; c]; r];
    for (m, e) in ms.iter().zip(eta) {
        for i in 0..r {
            for j in 0..c {
                out[i][j] += e * m[i][j];
            }
        }
    }
    out
}

/// Gauss–Jordan with full pivoting (a different algorithm from the runtime's).
fn dense_solve(f: &Dense, y: &Dense) -> Dense {
    let n = f.len();
    let m = y[0].len();
    let mut a: Dense = f
        .iter()
        .zip(y)
        .map(|(fr, yr)| fr.iter().chain(yr).copied().collect())
        .collect();
    let mut perm: Vec<usize> = (0..n).collect();
    for k in 0..n {
        let (mut pi, mut pj) = (k, k);
        for i in k..n {
            for j in k..n {
                if a[i][j].abs() > a[pi][pj].abs() {
                    (pi, pj) = (i, j);
                }
            }
        }
        a.swap(k, pi);
        for row in a.iter_mut() {
            row.swap(k, pj);
        }
        perm.swap(k, pj);
        let p = a[k][k];
        for v in a[k].iter_mut() {
            *v /= p;
        }
        for i in 0..n {
            if i != k {
                let g = a[i][k];
                for j in 0..n + m {
                    a[i][j] -= g * a[k][j];
                }
            }
        }
    }
    let mut x = vec![vec![0.0; m]; n];
    for k in 0..n {
        x[perm[k]] = a[k][n..].to_vec();
    }
    x
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

// ---------------------------------------------------------------- weights

#[test]
fn box_weights_match_scheduling_map_box_in_vertex_order() {
    let lower = [5.0, -1.0, 0.2];
    let upper = [30.0, 2.0, 0.9];
    let rt1 = BoxWeights::<f64, 1, 2>::new([lower[0]], [upper[0]]).unwrap();
    let rt2 = BoxWeights::<f64, 2, 4>::new([lower[0], lower[1]], [upper[0], upper[1]]).unwrap();
    let rt3 = BoxWeights::<f64, 3, 8>::new(lower, upper).unwrap();
    for p in 1..=3 {
        let map = SchedulingMap::Box {
            lower: lower[..p].to_vec(),
            upper: upper[..p].to_vec(),
        };
        for theta in map.grid(9) {
            let want = map.weights(&theta).unwrap();
            let got: Vec<f64> = match p {
                1 => rt1.weights(&[theta[0]]).unwrap().to_vec(),
                2 => rt2.weights(&[theta[0], theta[1]]).unwrap().to_vec(),
                _ => rt3
                    .weights(&[theta[0], theta[1], theta[2]])
                    .unwrap()
                    .to_vec(),
            };
            assert_eq!(got.len(), want.len());
            for (g, w) in got.iter().zip(&want) {
                assert!(
                    (g - w).abs() < 1e-14,
                    "p {p} θ {theta:?}: {got:?} vs {want:?}"
                );
            }
        }
    }
}

#[test]
fn speed_weights_match_inverse_speed_and_chord_polytope() {
    let (v_min, v_max) = (5.0, 30.0);
    let two = SchedulingMap::InverseSpeed { v_min, v_max };
    let chord = SchedulingMap::chord_polytope(v_min, v_max).unwrap();
    let rt_two = InverseSpeedWeights::new(v_min, v_max).unwrap();
    let rt_chord = ChordWeights::new(v_min, v_max).unwrap();
    for theta in two.grid(501) {
        let (a, b) = (
            two.weights(&theta).unwrap(),
            rt_two.weights(theta[0]).unwrap(),
        );
        assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-14));
        let (a, b) = (
            chord.weights(&theta).unwrap(),
            rt_chord.weights(theta[0]).unwrap(),
        );
        assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-14));
    }
}

#[test]
fn weights_lie_on_the_simplex_and_clip_outside_the_range() {
    let bx = BoxWeights::<f64, 2, 4>::new([5.0, -1.0], [30.0, 2.0]).unwrap();
    let two = InverseSpeedWeights::new(5.0, 30.0).unwrap();
    let chord = ChordWeights::new(5.0, 30.0).unwrap();
    let simplex = |eta: &[f64]| {
        eta.iter().all(|&e| e >= 0.0) && (eta.iter().sum::<f64>() - 1.0).abs() < 1e-14
    };
    for i in -40..=80 {
        let v = i as f64; // −40 … 80 m/s: covers v ≤ 0 and v > v_max
        for j in -10..=10 {
            let t = j as f64 * 0.5;
            let eta = bx.weights(&[v, t]).unwrap();
            assert!(simplex(&eta), "{v} {t} {eta:?}");
            let clipped = bx
                .weights(&[v.clamp(5.0, 30.0), t.clamp(-1.0, 2.0)])
                .unwrap();
            assert_eq!(eta, clipped);
        }
        assert!(simplex(&two.weights(v).unwrap()));
        assert!(simplex(&chord.weights(v).unwrap()));
        assert_eq!(
            chord.weights(v).unwrap(),
            chord.weights(v.clamp(5.0, 30.0)).unwrap()
        );
    }
    assert_eq!(two.weights(1e300).unwrap(), [1.0, 0.0]);
    assert_eq!(chord.weights(-1e300).unwrap(), [0.0, 0.0, 1.0]);
    assert_eq!(chord.weights(0.0).unwrap(), [0.0, 0.0, 1.0]);
}

#[test]
fn non_finite_parameters_and_bad_ranges_are_flagged() {
    let bx = BoxWeights::<f64, 2, 4>::new([0.0, 0.0], [1.0, 1.0]).unwrap();
    assert_eq!(bx.weights(&[f64::NAN, 0.5]), Err(RtError::NonFinite));
    assert_eq!(bx.weights(&[0.5, f64::INFINITY]), Err(RtError::NonFinite));
    let two = InverseSpeedWeights::new(5.0, 30.0).unwrap();
    assert_eq!(two.weights(f64::NEG_INFINITY), Err(RtError::NonFinite));
    assert_eq!(
        BoxWeights::<f64, 2, 3>::new([0.0, 0.0], [1.0, 1.0]),
        Err(RtError::InvalidData)
    );
    assert_eq!(
        BoxWeights::<f64, 1, 2>::new([1.0], [1.0]),
        Err(RtError::InvalidData)
    );
    assert_eq!(
        BoxWeights::<f64, 1, 2>::new([-f64::MAX], [f64::MAX]),
        Err(RtError::InvalidData)
    );
    assert_eq!(ChordWeights::new(0.0, 30.0), Err(RtError::InvalidData));
    assert_eq!(
        InverseSpeedWeights::new(30.0, 5.0),
        Err(RtError::InvalidData)
    );
    assert_eq!(
        InverseSpeedWeights::new(5.0, f64::NAN),
        Err(RtError::InvalidData)
    );
}

// ---------------------------------------------------------------- blending

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

fn random<const M: usize, const C: usize>(seed: &mut u64) -> Mat<f64, M, C> {
    let mut m = [[0.0; C]; M];
    for row in m.iter_mut() {
        for v in row.iter_mut() {
            *v = lcg(seed);
        }
    }
    m
}

#[test]
fn blend_matches_the_dense_sum() {
    let mut seed = 1;
    let gains: [Mat<f64, 2, 3>; 4] = core::array::from_fn(|_| random(&mut seed));
    let eta = [0.1, 0.2, 0.3, 0.4];
    let got = blend(&gains, &eta);
    let want = dense_blend(&gains.iter().map(dense).collect::<Vec<_>>(), &eta);
    assert_eq!(dense(&got), want);
    assert_eq!(
        blend_checked(&gains, &[f64::NAN, 0.0, 0.0, 1.0]),
        Err(RtError::NonFinite)
    );
}

fn check_solve<const N: usize>(seed: &mut u64) {
    let mut f: Mat<f64, N, N> = random(seed);
    for i in 0..N {
        f[i][i] += 0.5; // keeps the random draws comfortably non-singular
    }
    let y: Mat<f64, N, 3> = random(seed);
    let x = solve(&f, &y).unwrap();
    let want = dense_solve(&dense(&f), &dense(&y));
    for i in 0..N {
        for j in 0..3 {
            assert!(
                close(x[i][j], want[i][j], 1e-11),
                "N {N}: {x:?} vs {want:?}"
            );
        }
    }
}

#[test]
fn solve_matches_dense_gauss_jordan_for_n_up_to_4() {
    let mut seed = 7;
    for _ in 0..200 {
        check_solve::<1>(&mut seed);
        check_solve::<2>(&mut seed);
        check_solve::<3>(&mut seed);
        check_solve::<4>(&mut seed);
    }
    // A zero leading entry needs the row exchange.
    let x = solve(&[[0.0, 1.0], [2.0, 0.0]], &[[3.0], [4.0]]).unwrap();
    assert_eq!(x, [[2.0], [3.0]]);
}

#[test]
fn singular_and_non_finite_systems_are_flagged() {
    let y = [[1.0], [1.0]];
    assert_eq!(solve(&[[1.0, 2.0], [2.0, 4.0]], &y), Err(RtError::Singular));
    assert_eq!(solve(&[[0.0, 0.0], [0.0, 0.0]], &y), Err(RtError::Singular));
    assert_eq!(
        solve(&[[1.0, 2.0], [1.0, 2.0 + 1e-17]], &y),
        Err(RtError::Singular)
    );
    assert_eq!(
        solve(&[[1.0, 0.0], [0.0, f64::NAN]], &y),
        Err(RtError::NonFinite)
    );
    assert_eq!(
        solve(&[[1.0, 0.0], [0.0, 1.0]], &[[f64::INFINITY], [0.0]]),
        Err(RtError::NonFinite)
    );
    assert_eq!(
        solve(&[[1e-10, 0.0], [0.0, 1e-10]], &[[1e300], [0.0]]),
        Err(RtError::Overflow)
    );
}

#[test]
fn slack_gain_is_f_inverse_l_hat_of_the_blends() {
    let mut seed = 11;
    let mut f: [Mat<f64, 3, 3>; 3] = core::array::from_fn(|_| random(&mut seed));
    for fi in f.iter_mut() {
        for k in 0..3 {
            fi[k][k] += 3.0;
        }
    }
    let l_hat: [Mat<f64, 3, 2>; 3] = core::array::from_fn(|_| random(&mut seed));
    let eta = ChordWeights::new(5.0, 30.0).unwrap().weights(11.0).unwrap();
    let got = slack_gain(&f, &l_hat, &eta).unwrap();
    let fd = dense_blend(&f.iter().map(dense).collect::<Vec<_>>(), &eta);
    let ld = dense_blend(&l_hat.iter().map(dense).collect::<Vec<_>>(), &eta);
    let want = dense_solve(&fd, &ld);
    for i in 0..3 {
        for j in 0..2 {
            assert!(close(got[i][j], want[i][j], 1e-12));
        }
    }
    assert_eq!(
        slack_gain(&f, &l_hat, &[f64::NAN, 0.5, 0.5]),
        Err(RtError::NonFinite)
    );
}

// ---------------------------------------------------------------- observer

fn vehicle_like(form: Form<f64>) -> ObserverData<f64, 2, 1, 1, 4> {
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
        c: [[[0.0, 1.0]], [[0.1, 1.0]], [[0.0, 0.9]], [[0.05, 1.1]]],
        l: [
            [[0.3], [2.0]],
            [[0.2], [1.8]],
            [[0.4], [2.2]],
            [[0.1], [1.5]],
        ],
        form,
    }
}

/// `x̂⁺` by the dense formula: blend every matrix first, then apply.
fn dense_observer_step(
    d: &ObserverData<f64, 2, 1, 1, 4>,
    gain: Option<Dense>,
    eta: &[f64],
    x: &[f64],
    u: &[f64],
    y: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let a = dense_blend(&d.a.iter().map(dense).collect::<Vec<_>>(), eta);
    let b = dense_blend(&d.b.iter().map(dense).collect::<Vec<_>>(), eta);
    let c = dense_blend(&d.c.iter().map(dense).collect::<Vec<_>>(), eta);
    let l = gain.unwrap_or_else(|| dense_blend(&d.l.iter().map(dense).collect::<Vec<_>>(), eta));
    let nu: Vec<f64> = y.iter().zip(matvec(&c, x)).map(|(y, c)| y - c).collect();
    // DiscreteBlend: the gains act on the measurement, not the innovation.
    let drive: &[f64] = match d.form {
        Form::DiscreteBlend => y,
        _ => &nu,
    };
    let f: Vec<f64> = (0..x.len())
        .map(|i| matvec(&a, x)[i] + matvec(&b, u)[i] + matvec(&l, drive)[i])
        .collect();
    let next = match d.form {
        Form::Euler { h } => x.iter().zip(&f).map(|(x, f)| x + h * f).collect(),
        Form::Discrete | Form::DiscreteBlend => f,
    };
    (next, nu)
}

#[test]
fn observer_step_matches_the_dense_formula_euler_and_discrete() {
    let map = BoxWeights::<f64, 2, 4>::new([5.0, 0.3], [30.0, 1.0]).unwrap();
    for form in [Form::Euler { h: 1e-2 }, Form::Discrete, Form::DiscreteBlend] {
        let data = vehicle_like(form);
        let mut obs = Observer::new(data, [0.3, -0.2]).unwrap();
        let mut x = vec![0.3, -0.2];
        for k in 0..100 {
            let t = k as f64 * 0.01;
            let eta = map.weights(&[5.0 + 25.0 * t, 0.3 + 0.7 * t]).unwrap();
            let (u, y) = ([t.sin()], [0.5 * (3.0 * t).cos()]);
            let nu = obs.step(&eta, &u, &y).unwrap();
            let (next, nu_ref) = dense_observer_step(&data, None, &eta, &x, &u, &y);
            assert!(close(nu[0], nu_ref[0], 1e-13));
            for i in 0..2 {
                assert!(close(obs.state()[i], next[i], 1e-12), "{form:?} k {k}");
            }
            x = obs.state().to_vec();
        }
    }
}

#[test]
fn observer_step_with_a_supplied_gain_uses_it_instead_of_the_blend() {
    let data = vehicle_like(Form::Euler { h: 1e-3 });
    let mut obs = Observer::new(data, [1.0, 2.0]).unwrap();
    let eta = [0.4, 0.3, 0.2, 0.1];
    let gain = [[0.7], [-1.3]];
    obs.step_with_gain(&eta, &gain, &[0.2], &[0.9]).unwrap();
    let (next, _) =
        dense_observer_step(&data, Some(dense(&gain)), &eta, &[1.0, 2.0], &[0.2], &[0.9]);
    assert!(close(obs.state()[0], next[0], 1e-14) && close(obs.state()[1], next[1], 1e-14));
}

#[test]
fn observer_errors_leave_the_estimate_unchanged() {
    let data = vehicle_like(Form::Discrete);
    let mut obs = Observer::new(data, [1.0, 2.0]).unwrap();
    let eta = [0.25; 4];
    assert_eq!(obs.step(&eta, &[f64::NAN], &[0.0]), Err(RtError::NonFinite));
    assert_eq!(
        obs.step(&eta, &[0.0], &[f64::INFINITY]),
        Err(RtError::NonFinite)
    );
    assert_eq!(
        obs.step(&[f64::NAN, 0.0, 0.0, 1.0], &[0.0], &[0.0]),
        Err(RtError::NonFinite)
    );
    assert_eq!(
        obs.step_with_gain(&eta, &[[f64::NAN], [0.0]], &[0.0], &[0.0]),
        Err(RtError::NonFinite)
    );
    assert_eq!(obs.step(&eta, &[f64::MAX], &[0.0]), Err(RtError::Overflow));
    assert_eq!(obs.set_state([f64::NAN, 0.0]), Err(RtError::NonFinite));
    assert_eq!(obs.state(), &[1.0, 2.0]);
    let mut bad = data;
    bad.a[2][1][0] = f64::NAN;
    assert_eq!(
        Observer::new(bad, [0.0; 2]).err(),
        Some(RtError::InvalidData)
    );
    let bad = vehicle_like(Form::Euler { h: 0.0 });
    assert_eq!(
        Observer::new(bad, [0.0; 2]).err(),
        Some(RtError::InvalidData)
    );
}

// ---------------------------------------------------------------- detector

/// `J_k` from the whole history by the definition.
fn dense_j(history: &[f64], window: usize, rms: bool) -> f64 {
    let n = if window == 0 {
        history.len()
    } else {
        history.len().min(window)
    };
    let ms = history[history.len() - n..].iter().sum::<f64>() / n as f64;
    if rms {
        ms.sqrt()
    } else {
        ms
    }
}

fn check_detector<const W: usize>(evaluation: Evaluation) {
    let v = [[1.0, -0.5], [0.2, 2.0], [0.0, 1.0]];
    let threshold = 0.3;
    let mut det = Detector::<f64, 3, 2, W>::new(v, threshold, 10, evaluation).unwrap();
    let mut history = Vec::new();
    for k in 0..500 {
        let t = k as f64 * 0.01;
        let fault = if k >= 250 { 0.8 } else { 0.0 };
        let nu = [0.1 * (7.0 * t).sin() + fault, 0.05 * (3.0 * t).cos()];
        let dec = det.update(&nu).unwrap();
        let r = matvec(&dense(&v), &nu);
        assert!(r
            .iter()
            .zip(&dec.residual)
            .all(|(a, b)| close(*a, *b, 1e-15)));
        history.push(r.iter().map(|x| x * x).sum::<f64>());
        let j = dense_j(&history, W, evaluation == Evaluation::Rms);
        assert!(close(dec.j, j, 1e-12), "W {W} k {k}: {} vs {j}", dec.j);
        assert_eq!(dec.alarm, k + 1 >= 10 && j > threshold, "W {W} k {k}");
    }
    assert_eq!(det.count(), 500);
}

#[test]
fn detector_matches_the_windowed_and_growing_evaluations() {
    for e in [Evaluation::MeanSquare, Evaluation::Rms] {
        check_detector::<0>(e);
        check_detector::<1>(e);
        check_detector::<25>(e);
        check_detector::<1000>(e);
    }
}

#[test]
fn detector_raises_no_alarm_before_the_warm_up_and_rejects_bad_samples() {
    let mut det = Detector::<f64, 1, 1, 4>::new([[1.0]], 0.5, 3, Evaluation::Rms).unwrap();
    assert!(!det.update(&[10.0]).unwrap().alarm);
    assert!(!det.update(&[10.0]).unwrap().alarm);
    assert_eq!(det.update(&[f64::NAN]), Err(RtError::NonFinite));
    assert_eq!(det.update(&[1e200]), Err(RtError::Overflow));
    assert_eq!(det.count(), 2);
    assert!(det.update(&[10.0]).unwrap().alarm);
    det.reset();
    assert_eq!(det.count(), 0);
    assert_eq!(
        Detector::<f64, 1, 1, 4>::new([[1.0]], -1.0, 0, Evaluation::Rms).err(),
        Some(RtError::InvalidData)
    );
}

// ---------------------------------------------------------------- controller

#[test]
fn controller_step_matches_the_dense_formula_and_saturates() {
    let mut seed = 3;
    let k: [Mat<f64, 2, 3>; 4] = core::array::from_fn(|_| random(&mut seed));
    let ctl = Feedback::new(k, [-0.3, -1.0], [0.3, 1.0]).unwrap();
    let free = Feedback::unbounded(k).unwrap();
    let map = BoxWeights::<f64, 2, 4>::new([5.0, 0.0], [30.0, 1.0]).unwrap();
    let kd: Vec<Dense> = k.iter().map(dense).collect();
    let mut saw_saturation = false;
    for i in 0..50 {
        let z = [lcg(&mut seed), lcg(&mut seed), lcg(&mut seed)];
        let eta = map.weights(&[5.0 + i as f64, 0.02 * i as f64]).unwrap();
        let want = matvec(&dense_blend(&kd, &eta), &z);
        let c = ctl.step(&eta, &z).unwrap();
        let f = free.step(&eta, &z).unwrap();
        assert!(!f.saturated);
        for j in 0..2 {
            let bound = [0.3, 1.0][j];
            assert!(close(f.u[j], want[j], 1e-14));
            assert!(close(c.u[j], want[j].clamp(-bound, bound), 1e-14));
        }
        let clipped = want[0].abs() > 0.3 || want[1].abs() > 1.0;
        assert_eq!(c.saturated, clipped);
        saw_saturation |= clipped;
    }
    assert!(saw_saturation);
    assert_eq!(
        ctl.step(&[0.25; 4], &[f64::NAN, 0.0, 0.0]),
        Err(RtError::NonFinite)
    );
    assert_eq!(
        Feedback::new(k, [1.0, 0.0], [0.0, 1.0]).err(),
        Some(RtError::InvalidData)
    );
}
