//! Chapter-6 delayed state feedback (Thm 6.1, Thm 6.1-J, Cor. 6.1) against
//! independent truth: the plant assembled directly from the cornering
//! stiffnesses, the Nyquist delay margin, a simulation of the linear delayed
//! loop, the Hamiltonian H∞ norm of the delay-free loop, and the prototype
//! values of docs/theory/ch6.md#checks (orientation, ±15 %).

use faer::Mat;
use lpvev_lpv::synthesis::delayed_feedback::{
    delay_analysis, delay_free_least_gain, delay_free_state_feedback, delay_margin,
    delayed_state_feedback, sampled_delay_radius, DelayOptions, Thm61, UncertainPlant,
};
use lpvev_lpv::StateSpace;

const M: f64 = 1500.0;
const IZ: f64 = 2500.0;
const LF: f64 = 1.3;
const LR: f64 = 1.4;
const C0: f64 = 40_000.0;
const CT: f64 = 8_000.0;
const VX: f64 = 25.0;

/// (6.10) built directly from `C_f`, `C_r` (no factorisation).
fn direct(cf: f64, cr: f64) -> (Mat<f64>, Mat<f64>) {
    let a11 = -(cf + cr) / (M * VX);
    let a12 = -1.0 - (LF * cf - LR * cr) / (M * VX * VX);
    let a21 = (LR * cr - LF * cf) / IZ;
    let a22 = -(LF * LF * cf + LR * LR * cr) / (IZ * VX);
    let a = [
        [0.0, VX, VX, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [0.0, 0.0, a11, a12],
        [0.0, 0.0, a21, a22],
    ];
    let b = [0.0, 0.0, cf / (M * VX), LF * cf / IZ];
    (
        Mat::from_fn(4, 4, |i, j| a[i][j]),
        Mat::from_fn(4, 1, |i, _| b[i]),
    )
}

/// H, E₁, E₂ of docs/theory/ch6.md#uncertainty.
fn plant() -> UncertainPlant {
    let (a0, b0) = direct(C0, C0);
    let h = Mat::from_fn(4, 2, |i, j| if i == j + 2 { 1.0 } else { 0.0 });
    let e1r = [
        [
            0.0,
            0.0,
            -(CT + CT) / (M * VX),
            -(LF * CT - LR * CT) / (M * VX * VX),
        ],
        [
            0.0,
            0.0,
            (LR * CT - LF * CT) / IZ,
            -(LF * LF * CT + LR * LR * CT) / (IZ * VX),
        ],
    ];
    let e1 = Mat::from_fn(2, 4, |i, j| e1r[i][j]);
    let e2 = Mat::from_fn(2, 1, |i, _| [CT / (M * VX), LF * CT / IZ][i]);
    UncertainPlant::new(a0, b0, h, e1, e2, Mat::identity(4, 4)).unwrap()
}

fn max_abs_diff(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    let mut d: f64 = 0.0;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            d = d.max((a[(i, j)] - b[(i, j)]).abs());
        }
    }
    d
}

/// RK4 of `ẋ = A x + B K x(t − τ)` with a constant delay (history 0 before
/// t = 0 except `x(0) = x0`), returns `max |x|` over the last second
/// relative to `|x0|` and the final norm.
fn simulate_delayed(a: &Mat<f64>, b: &Mat<f64>, k: &Mat<f64>, tau: f64, t_end: f64) -> (f64, f64) {
    let h = 2.5e-4;
    let d = (tau / h).round() as usize;
    let steps = (t_end / h).round() as usize;
    let bk = b * k;
    let mut hist: Vec<[f64; 4]> = Vec::with_capacity(steps + 1);
    let x0 = [0.5, 0.05, 0.0, 0.0];
    hist.push(x0);
    let f = |x: &[f64; 4], xd: &[f64; 4]| -> [f64; 4] {
        let mut o = [0.0; 4];
        for i in 0..4 {
            for j in 0..4 {
                o[i] += a[(i, j)] * x[j] + bk[(i, j)] * xd[j];
            }
        }
        o
    };
    let norm = |x: &[f64; 4]| x.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut tail: f64 = 0.0;
    for s in 0..steps {
        let x = hist[s];
        // Delayed state at t and t + h (the delay is a multiple of h); the
        // midpoint is interpolated linearly.
        let at = |i: isize| -> [f64; 4] {
            if i < 0 {
                [0.0; 4]
            } else {
                hist[i as usize]
            }
        };
        let x_d0 = at(s as isize - d as isize);
        let x_d1 = if d == 0 {
            x_d0
        } else {
            at(s as isize + 1 - d as isize)
        };
        let mid: [f64; 4] = std::array::from_fn(|i| 0.5 * (x_d0[i] + x_d1[i]));
        let add = |x: &[f64; 4], k: &[f64; 4], c: f64| -> [f64; 4] {
            std::array::from_fn(|i| x[i] + c * k[i])
        };
        let k1 = f(&x, &x_d0);
        let k2 = f(&add(&x, &k1, 0.5 * h), &mid);
        let k3 = f(&add(&x, &k2, 0.5 * h), &mid);
        let k4 = f(&add(&x, &k3, h), &x_d1);
        let xn: [f64; 4] =
            std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        if (s as f64) * h > t_end - 1.0 {
            tail = tail.max(norm(&xn));
        }
        hist.push(xn);
    }
    (tail / norm(&x0), norm(&hist[steps]))
}

/// T6.1: A(λ) = A₀ + λ H E₁ and B(λ) = B₀ + λ H E₂ reproduce the plant
/// assembled from C = C₀ + λ C̃ to 1e-12.
#[test]
fn t6_1_uncertainty_factorisation_is_exact() {
    let p = plant();
    for lambda in [-1.0, -0.3, 0.0, 0.7, 1.0] {
        let (a, b) = direct(C0 + lambda * CT, C0 + lambda * CT);
        assert!(max_abs_diff(&p.a(lambda), &a) < 1e-12);
        assert!(max_abs_diff(&p.b(lambda), &b) < 1e-12);
    }
    // The numbers of docs/theory/ch6.md#uncertainty.
    assert!((p.a0[(2, 2)] + 2.13333).abs() < 1e-5 && (p.e1[(1, 3)] + 0.4672).abs() < 1e-9);
}

/// Controller 1 (book form): certified by the rigorous analysis LMI,
/// delay margin above 42.5 ms for every λ, the delayed linear loop decays
/// at 40 ms, and γ matches the prototype of docs/theory/ch6.md#checks.
#[test]
fn theorem_6_1_book_is_certified_by_the_rigorous_analysis() {
    let p = plant();
    let d = delayed_state_feedback(&p, Thm61::Book, &DelayOptions::default()).unwrap();
    let k = d.gain();
    println!(
        "book: γ_lmi = {}, γ_cert = {}, K = {:?}",
        d.gamma_lmi,
        d.gamma_certified(),
        k
    );
    println!("worst delay margin {}", d.delay.worst_delay_margin());
    assert!((d.gamma_lmi / 24.3 - 1.0).abs() < 0.15, "{}", d.gamma_lmi);
    assert!(d.gamma_certified() < d.gamma_lmi * 1.2);
    assert!(d.design.lmi.holds() && d.design.grid.holds());
    for lambda in [-1.0, 0.0, 1.0] {
        let (a, b) = (p.a(lambda), p.b(lambda));
        let omegas: Vec<f64> = (0..=4000)
            .map(|i| 10f64.powf(-3.0 + 7.0 * i as f64 / 4000.0))
            .collect();
        let dm = delay_margin(&a, &b, k, &omegas).unwrap();
        assert!(dm > 0.0425, "λ = {lambda}: delay margin {dm}");
        let (tail, _) = simulate_delayed(&a, &b, k, 0.040, 30.0);
        assert!(
            tail < 0.05,
            "λ = {lambda}: delayed loop does not decay ({tail})"
        );
    }
}

/// Thm 6.1-J: a sound synthesis; the analysis LMI certifies at most its γ.
#[test]
fn theorem_6_1_jensen_is_sound() {
    let p = plant();
    let d = delayed_state_feedback(&p, Thm61::Jensen, &DelayOptions::default()).unwrap();
    println!(
        "jensen: γ_lmi = {}, γ_cert = {}, K = {:?}",
        d.gamma_lmi,
        d.gamma_certified(),
        d.gain()
    );
    assert!((d.gamma_lmi / 76.2 - 1.0).abs() < 0.15, "{}", d.gamma_lmi);
    assert!(d.gamma_certified() <= d.gamma_lmi * (1.0 + 1e-5));
    assert!(d.delay.worst_delay_margin() > 0.0425);
}

/// Controller 2: Cor. 6.1 certified delay-free (Hamiltonian H∞ norm below
/// γ₁ at every λ), but its delay margin is below 40 ms: the delayed linear
/// loop grows, the lifted sampled loop at D = 16 is unstable and the
/// rigorous analysis LMI at 40 ms is infeasible — consistent truths.
#[test]
fn corollary_6_1_fails_with_40_ms() {
    let p = plant();
    let opts = DelayOptions::default();
    let dmin = delay_free_state_feedback(&p, &opts.design).unwrap();
    println!("γ₁,min = {}, K = {:?}", dmin.gamma, dmin.gains[0]);
    assert!((dmin.gamma / 13.6 - 1.0).abs() < 0.15, "{}", dmin.gamma);
    let d2 = delay_free_least_gain(&p, 1.03 * dmin.gamma, &opts.design).unwrap();
    let k = &d2.gains[0];
    println!("least gain K = {k:?}");
    let omegas: Vec<f64> = (0..=4000)
        .map(|i| 10f64.powf(-3.0 + 7.0 * i as f64 / 4000.0))
        .collect();
    for lambda in [-1.0, 0.0, 1.0] {
        let (a, b) = (p.a(lambda), p.b(lambda));
        let cl = StateSpace::new(
            &a + &b * k,
            Mat::identity(4, 4),
            Mat::identity(4, 4),
            Mat::zeros(4, 4),
        )
        .unwrap();
        let norm = cl.hinf_norm().unwrap();
        assert!(norm < d2.gamma, "λ = {lambda}: {norm} ≥ {}", d2.gamma);
        let dm = delay_margin(&a, &b, k, &omegas).unwrap();
        println!("λ = {lambda}: delay margin {dm}");
        assert!(dm > 0.0 && dm < 0.040, "{dm}");
        let (tail, _) = simulate_delayed(&a, &b, k, 0.040, 10.0);
        assert!(
            tail > 1.0,
            "λ = {lambda}: delayed loop should grow ({tail})"
        );
        assert!(sampled_delay_radius(&a, &b, k, 2.5e-3, 16).unwrap() > 1.0);
        let (tail0, _) = simulate_delayed(&a, &b, k, 0.0, 10.0);
        assert!(tail0 < 0.05, "{tail0}");
    }
    let err = delay_analysis(&p, k, 0.040, &opts.design.settings).unwrap_err();
    assert!(err.is_infeasible(), "{err}");
}

#[test]
fn bad_shapes_are_named() {
    let e = UncertainPlant::new(
        Mat::zeros(4, 4),
        Mat::zeros(3, 1),
        Mat::zeros(4, 2),
        Mat::zeros(2, 4),
        Mat::zeros(2, 1),
        Mat::identity(4, 4),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("B0"), "{e}");
}

/// T6.3(e): the L₂ gain claimed by the analysis LMI holds for a
/// time-varying network delay.  Linear plant at λ ∈ {−1, 0, 1}, a 2 s
/// constant burst of w along the top right-singular vector of T(0), then
/// 20 s of w = 0; the state is sampled every 2.5 ms, delayed 30 ms and only
/// every 5th packet delivered (age 30 … 42.5 ms, the worst deterministic
/// case), held in between.  ∫zᵀz / ∫wᵀw must stay below γ_cert(42.5 ms)².
#[test]
fn time_domain_l2_gain_under_network_delay() {
    let p = plant();
    let d = delayed_state_feedback(&p, Thm61::Book, &DelayOptions::default()).unwrap();
    let k = d.gain().clone();
    let gamma = d.delay.analyses[1].gamma;
    assert_eq!(d.delay.analyses[1].tau_max, 0.0425);
    for lambda in [-1.0, 0.0, 1.0] {
        let (a, b) = (p.a(lambda), p.b(lambda));
        let acl = &a + &b * &k;
        // T(0) = −(A + BK)⁻¹; top right-singular vector by power iteration on TᵀT.
        use faer::linalg::solvers::Solve;
        let t0 = (-&acl).partial_piv_lu().solve(Mat::<f64>::identity(4, 4));
        let tt = t0.transpose() * &t0;
        let mut v = [1.0, 1.0, 1.0, 1.0];
        for _ in 0..200 {
            let nv: [f64; 4] = std::array::from_fn(|i| (0..4).map(|j| tt[(i, j)] * v[j]).sum());
            let n = nv.iter().map(|x| x * x).sum::<f64>().sqrt();
            v = std::array::from_fn(|i| nv[i] / n);
        }
        let h = 2.5e-4;
        let (period, delay) = (10usize, 120usize); // 2.5 ms, 30 ms in steps
        let steps = (22.0 / h) as usize;
        let mut x = [0.0; 4];
        let mut samples: Vec<[f64; 4]> = Vec::new();
        let mut held: Option<[f64; 4]> = None;
        let (mut zz, mut ww) = (0.0, 0.0);
        let mut max_age_steps = 0usize;
        let mut last_sample_step = 0usize;
        for s in 0..steps {
            if s % period == 0 {
                samples.push(x);
            }
            // Packet k (sampled at step k·period) arrives at k·period + delay
            // and is delivered only when k is a multiple of 5.
            if s >= delay && (s - delay) % (5 * period) == 0 {
                held = Some(samples[(s - delay) / period]);
                last_sample_step = s - delay;
            }
            if held.is_some() {
                max_age_steps = max_age_steps.max(s - last_sample_step);
            }
            let u: f64 = held.map_or(0.0, |xs| (0..4).map(|j| k[(0, j)] * xs[j]).sum());
            let w = if (s as f64) * h < 2.0 { v } else { [0.0; 4] };
            let f = |x: &[f64; 4]| -> [f64; 4] {
                std::array::from_fn(|i| {
                    (0..4).map(|j| a[(i, j)] * x[j]).sum::<f64>() + b[(i, 0)] * u + w[i]
                })
            };
            let add = |x: &[f64; 4], k: &[f64; 4], c: f64| -> [f64; 4] {
                std::array::from_fn(|i| x[i] + c * k[i])
            };
            let k1 = f(&x);
            let k2 = f(&add(&x, &k1, 0.5 * h));
            let k3 = f(&add(&x, &k2, 0.5 * h));
            let k4 = f(&add(&x, &k3, h));
            x = std::array::from_fn(|i| {
                x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
            zz += h * x.iter().map(|v| v * v).sum::<f64>();
            ww += h * w.iter().map(|v| v * v).sum::<f64>();
        }
        let ratio = (zz / ww).sqrt();
        println!("λ = {lambda}: ‖z‖/‖w‖ = {ratio:.3} (γ_cert = {gamma:.3}), max age {} ms, final |x| {:e}",
            max_age_steps as f64 * h * 1e3, x.iter().map(|v| v * v).sum::<f64>().sqrt());
        assert!(max_age_steps as f64 * h <= 0.0425 + 1e-9);
        assert!(ratio < gamma, "λ = {lambda}: {ratio} ≥ {gamma}");
        assert!(x.iter().map(|v| v * v).sum::<f64>().sqrt() < 1e-3 * ratio);
    }
}
