//! The fixed-size sliding-mode observer step against `lpvev-lpv`'s offline
//! `SlidingModeObserver` (the implementation the chapter-2 study runs) on
//! the same recorded input, its weights against `SchedulingMap::weights`,
//! and its behaviour on hostile finite inputs.

// Index loops mirror the matrix formulas.
#![allow(clippy::needless_range_loop)]

use lpvev_lpv::model::BicycleParams;
use lpvev_lpv::polytope::{SchedulingMap, WeightError};
use lpvev_lpv::synthesis::sliding_mode_observer::online::{
    SlidingModeObserver as Offline, Switching as OfflineSwitching,
};
use lpvev_lpv::synthesis::sliding_mode_observer::{
    egv_polytope, sliding_mode_observer, LambdaSearch, SlidingModeDesign, SmoOptions, SmoProblem,
};
use lpvev_rt::sliding_mode::{RectangleWeights, SlidingModeData, SlidingModeObserver, Switching};
use lpvev_rt::RtError;

const V_MIN: f64 = 1.0;
const V_MAX: f64 = 10.0;

fn design() -> SlidingModeDesign {
    let params = BicycleParams::egv();
    let sys = egv_polytope(&params, V_MIN, V_MAX).unwrap();
    // z = β: G = [1 0], built from C = [0 1] (same matrix type).
    let mut g = sys.vertices()[0].c.clone();
    g[(0, 0)] = 1.0;
    g[(0, 1)] = 0.0;
    let problem = SmoProblem {
        sys,
        weight_error: Some(WeightError::uniform(4, 0.9, 1.1).unwrap()),
        delta1: 5922.0,
        g,
    };
    let options = SmoOptions {
        lambda: LambdaSearch::Fixed(0.03),
        grid_points: 11,
        ..SmoOptions::default()
    };
    sliding_mode_observer(&problem, &options).unwrap()
}

/// A fixed-size copy of an offline matrix (sizes from the context).
macro_rules! mat {
    ($m:expr) => {{
        let m = &$m;
        core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
    }};
}

fn rt_data(
    d: &SlidingModeDesign,
    h: f64,
    switching: Switching<f64>,
) -> SlidingModeData<f64, 2, 1, 1, 4> {
    let v = d.problem.sys.vertices();
    let unit = |i: usize| {
        let mut e = [0.0; 4];
        e[i] = 1.0;
        e
    };
    SlidingModeData {
        a: core::array::from_fn(|i| mat!(v[i].a)),
        b1: core::array::from_fn(|i| mat!(v[i].b)),
        f: core::array::from_fn(|i| mat!(d.f[i])),
        l_hat: core::array::from_fn(|i| mat!(d.l_hat[i])),
        c: mat!(v[0].c),
        p: mat!(d.p),
        c1: core::array::from_fn(|i| d.c1(&unit(i))),
        c2: core::array::from_fn(|i| d.c2(&unit(i))),
        h,
        switching,
    }
}

/// A deterministic recorded drive: speed sweeping through (and beyond) the
/// design range, sinusoidal steering, a yaw-rate signal with pseudo-random
/// noise and occasional spikes, so that both sides of the dead zone occur.
fn recording(n: usize, h: f64) -> Vec<(f64, f64, f64)> {
    let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
    let mut noise = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    (0..n)
        .map(|k| {
            let t = k as f64 * h;
            let vx = 5.5 + 5.0 * (0.7 * t).sin();
            let delta = 0.05 * (2.0 * t).sin();
            let spike = if k % 500 < 5 { 0.05 } else { 0.0 };
            let r = 0.2 * (2.0 * t - 0.3).sin() + 0.01 * noise() + spike;
            (vx, delta, r)
        })
        .collect()
}

#[test]
fn weights_match_the_offline_rectangle_map() {
    let map = SchedulingMap::InverseSpeedRectangle {
        v_min: V_MIN,
        v_max: V_MAX,
    };
    let w = RectangleWeights::new(V_MIN, V_MAX).unwrap();
    for k in 0..=200 {
        let vx = V_MIN + (V_MAX - V_MIN) * k as f64 / 200.0;
        let want = map.weights(&[vx]).unwrap();
        let got = w.weights(vx).unwrap();
        for i in 0..4 {
            assert!(
                (want[i] - got[i]).abs() < 1e-14,
                "vx = {vx}: {want:?} vs {got:?}"
            );
        }
    }
    // Clipping: below v_min (even 0 or negative) gives the v_min weights.
    assert_eq!(w.weights(-3.0).unwrap(), w.weights(V_MIN).unwrap());
    assert_eq!(w.weights(0.0).unwrap(), w.weights(V_MIN).unwrap());
    assert_eq!(w.weights(1e9).unwrap(), w.weights(V_MAX).unwrap());
    assert_eq!(w.weights(f64::NAN), Err(RtError::NonFinite));
    assert!(RectangleWeights::new(2.0, 1.0).is_err());
    assert!(RectangleWeights::new(0.0, 1.0).is_err());
}

#[test]
fn reproduces_the_offline_observer_on_a_recording() {
    let d = design();
    let h = 1e-3;
    let rec = recording(4000, h);
    let weights = RectangleWeights::new(V_MIN, V_MAX).unwrap();
    let map = SchedulingMap::InverseSpeedRectangle {
        v_min: V_MIN,
        v_max: V_MAX,
    };
    let x0 = [0.02, -0.1];
    let eps = 0.01;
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
        let mut rt = SlidingModeObserver::new(rt_data(&d, h, sw), x0).unwrap();
        let mut off = Offline::new(&d, osw, &x0).unwrap();
        let (mut worst, mut injecting, mut quiet) = (0.0_f64, 0usize, 0usize);
        let (mut max_hk, mut xmax) = (0.0_f64, 0.0_f64);
        for &(vx, delta, r) in &rec {
            let alpha = weights.weights(vx).unwrap();
            let alpha_off = map.weights(&[vx.clamp(V_MIN, V_MAX)]).unwrap();
            let s = rt.step(&alpha, &[delta], &[r]).unwrap();
            let info = off.step(h, &alpha_off, &[delta], &[r]).unwrap();
            let xo = off.state();
            for i in 0..2 {
                worst = worst.max((rt.state()[i] - xo[i]).abs());
                xmax = xmax.max(xo[i].abs());
            }
            assert!((s.innovation[0] - info.innovation[0]).abs() <= 1e-12);
            max_hk = max_hk.max(h * info.kappa);
            if info.kappa > 0.0 {
                injecting += 1;
                assert!((s.kappa - info.kappa).abs() <= 1e-9 * info.kappa);
            } else {
                quiet += 1;
                assert_eq!(s.kappa, 0.0);
            }
        }
        // Both sides solve (I + hκWC)x̂⁺ = r + hκWy (hκ up to ≈ 4·10⁴ here).
        // The offline code factors that n × n matrix, whose rounding error
        // grows like ε·hκ; this block solves the well-conditioned 1 × 1
        // form.  `implicit_step_error_is_along_w_only` measures the offline
        // per-step error at ≈ 9·10⁻¹² (this block: ≈ 2·10⁻¹⁷), which the
        // boundary layer (injecting at every step) accumulates to ≈ 6·10⁻¹¹
        // over 4000 steps: its bound is 1e-10, the others' 1e-12.
        let tol = if let Switching::BoundaryLayer { .. } = sw {
            1e-10
        } else {
            1e-12
        };
        eprintln!("{sw:?}: worst {worst:e}, max hκ {max_hk:e}, |x| ≤ {xmax:e}");
        assert!(
            worst <= tol,
            "{sw:?}: worst state difference {worst:e} > {tol:e}"
        );
        if sw != Switching::Off {
            assert!(injecting > 0, "{sw:?}: the switching terms never acted");
        }
        if let Switching::DeadZone { .. } = sw {
            assert!(quiet > 0, "the dead zone was never entered");
        }
    }
}

#[test]
fn implicit_step_error_is_along_w_only() {
    // The exact implicit step moves x̂ from the free step r only along
    // W = P⁻¹Cᵀ: (x̂⁺ − r) × W = 0 in the plane.  Measure how far each
    // implementation is from that exact invariant on the recording.
    let d = design();
    let h = 1e-3;
    let rec = recording(1500, h);
    let weights = RectangleWeights::new(V_MIN, V_MAX).unwrap();
    let sw = Switching::BoundaryLayer { eps_y: 0.01 };
    let osw = OfflineSwitching::BoundaryLayer { eps_y: 0.01 };
    let mut rt = SlidingModeObserver::new(rt_data(&d, h, sw), [0.02, -0.1]).unwrap();
    let w = *rt.injection_direction();
    let wn = (w[0][0] * w[0][0] + w[1][0] * w[1][0]).sqrt();
    let cross = |a: [f64; 2], b: [f64; 2]| {
        (a[0] * w[1][0] - a[1] * w[0][0] - (b[0] * w[1][0] - b[1] * w[0][0])).abs() / wn
    };
    let (mut e_rt, mut e_off) = (0.0_f64, 0.0_f64);
    for &(vx, u, y) in &rec {
        let alpha = weights.weights(vx).unwrap();
        let x = *rt.state();
        let mut free = SlidingModeObserver::new(rt_data(&d, h, Switching::Off), x).unwrap();
        free.step(&alpha, &[u], &[y]).unwrap();
        let mut off = Offline::new(&d, osw, &x).unwrap();
        off.step(h, &alpha, &[u], &[y]).unwrap();
        rt.step(&alpha, &[u], &[y]).unwrap();
        let o = off.state();
        e_rt = e_rt.max(cross(*rt.state(), *free.state()));
        e_off = e_off.max(cross([o[0], o[1]], *free.state()));
    }
    eprintln!("off-W component: this block {e_rt:e}, offline {e_off:e}");
    assert!(e_rt <= 1e-15, "{e_rt:e}");
    assert!(e_rt <= e_off);
}

#[test]
fn dead_zone_step_ends_on_the_boundary() {
    // A large residual with hκ ≫ 1: the step stops at ‖e_y‖ = ε_y, on the
    // same side as the step without injection.
    let d = design();
    let (h, eps) = (1e-3, 0.01);
    let x0 = [0.03, -0.2];
    let alpha = [0.1, 0.2, 0.3, 0.4];
    for y in [-0.15, -0.28] {
        let mut dz =
            SlidingModeObserver::new(rt_data(&d, h, Switching::DeadZone { eps_y: eps }), x0)
                .unwrap();
        let mut free = SlidingModeObserver::new(rt_data(&d, h, Switching::Off), x0).unwrap();
        let s = dz.step(&alpha, &[0.02], &[y]).unwrap();
        free.step(&alpha, &[0.02], &[y]).unwrap();
        assert!(s.kappa * h > 100.0);
        let e = y - dz.state()[1];
        assert!((e.abs() - eps).abs() < 1e-12, "e_y⁺ = {e}");
        assert_eq!(e.signum(), (y - free.state()[1]).signum());
    }
}

#[test]
fn never_panics_and_errors_leave_the_state_alone() {
    let d = design();
    let h = 1e-3;
    let weights = RectangleWeights::new(V_MIN, V_MAX).unwrap();
    let mut seed: u64 = 88172645463325252;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    for sw in [
        Switching::DeadZone { eps_y: 1e-3 },
        Switching::BoundaryLayer { eps_y: 1e-3 },
        Switching::Off,
    ] {
        let mut o = SlidingModeObserver::new(rt_data(&d, h, sw), [0.0, 0.0]).unwrap();
        for _ in 0..3000 {
            // Finite values over 600 orders of magnitude, either sign.
            let mut val = || {
                let bits = next();
                let mag = 10f64.powi((bits % 601) as i32 - 300);
                if bits & (1 << 40) == 0 {
                    mag
                } else {
                    -mag
                }
            };
            let (vx, u, y) = (val(), val(), val());
            let before = *o.state();
            let alpha = weights.weights(vx).unwrap();
            match o.step(&alpha, &[u], &[y]) {
                Ok(_) => assert!(o.state().iter().all(|x| x.is_finite())),
                Err(_) => assert_eq!(*o.state(), before),
            }
        }
        let before = *o.state();
        assert_eq!(
            o.step(&[0.25; 4], &[f64::NAN], &[0.0]),
            Err(RtError::NonFinite)
        );
        assert_eq!(
            o.step(&[0.25; 4], &[0.0], &[f64::INFINITY]),
            Err(RtError::NonFinite)
        );
        assert_eq!(*o.state(), before);
    }
    // Invalid constructor data.
    let mut bad = rt_data(&d, h, Switching::DeadZone { eps_y: 0.0 });
    assert!(SlidingModeObserver::new(bad, [0.0; 2]).is_err());
    bad.switching = Switching::Off;
    bad.h = -1.0;
    assert!(SlidingModeObserver::new(bad, [0.0; 2]).is_err());
    bad.h = h;
    bad.c1[0] = -1.0;
    assert!(SlidingModeObserver::new(bad, [0.0; 2]).is_err());
}

#[test]
fn f32_tracks_f64() {
    let d = design();
    let h = 1e-3;
    let rec = recording(2000, h);
    let d64 = rt_data(&d, h, Switching::BoundaryLayer { eps_y: 0.01 });
    let cast = |m: &[[f64; 2]; 2]| m.map(|r| r.map(|v| v as f32));
    let d32 = SlidingModeData::<f32, 2, 1, 1, 4> {
        a: d64.a.map(|m| cast(&m)),
        b1: d64.b1.map(|m| m.map(|r| r.map(|v| v as f32))),
        f: d64.f.map(|m| cast(&m)),
        l_hat: d64.l_hat.map(|m| m.map(|r| r.map(|v| v as f32))),
        c: d64.c.map(|r| r.map(|v| v as f32)),
        p: cast(&d64.p),
        c1: d64.c1.map(|v| v as f32),
        c2: d64.c2.map(|v| v as f32),
        h: h as f32,
        switching: Switching::BoundaryLayer { eps_y: 0.01 },
    };
    let w64 = RectangleWeights::new(V_MIN, V_MAX).unwrap();
    let w32 = RectangleWeights::new(V_MIN as f32, V_MAX as f32).unwrap();
    let mut o64 = SlidingModeObserver::new(d64, [0.0; 2]).unwrap();
    let mut o32 = SlidingModeObserver::new(d32, [0.0; 2]).unwrap();
    let mut worst = 0.0_f64;
    for &(vx, u, y) in &rec {
        o64.step(&w64.weights(vx).unwrap(), &[u], &[y]).unwrap();
        o32.step(&w32.weights(vx as f32).unwrap(), &[u as f32], &[y as f32])
            .unwrap();
        for i in 0..2 {
            worst = worst.max((o64.state()[i] - o32.state()[i] as f64).abs());
        }
    }
    assert!(worst < 1e-3, "f32 vs f64: {worst:e}");
}

#[test]
fn a_known_input_adds_h_b_w_and_errors_leave_the_state_alone() {
    // Hand-derived: x̂ ← x̂ + h (Σ α̂ⱼ B₂ⱼ) w with the design's B₂ⱼ (the
    // yaw moment), computed here entry by entry.
    let d = design();
    let h = 1e-3;
    let mut obs = SlidingModeObserver::new(
        rt_data(&d, h, Switching::DeadZone { eps_y: 0.01 }),
        [0.01, 0.1],
    )
    .unwrap();
    let v = d.problem.sys.vertices();
    let b2: [[[f64; 1]; 2]; 4] = core::array::from_fn(|j| mat!(v[j].e));
    let w = RectangleWeights::new(V_MIN, V_MAX).unwrap();
    let alpha = w.weights(4.0).unwrap();
    obs.step(&alpha, &[0.02], &[0.1]).unwrap();
    let x = *obs.state();
    let mz = 850.0;
    obs.add_known_input(&alpha, &b2, &[mz]).unwrap();
    for i in 0..2 {
        let b: f64 = (0..4).map(|j| alpha[j] * b2[j][i][0]).sum();
        let want = x[i] + h * b * mz;
        assert!((obs.state()[i] - want).abs() <= 1e-15 * (1.0 + want.abs()));
    }
    assert!(obs.state()[1] > x[1], "a positive yaw moment raises r̂");
    let keep = *obs.state();
    assert_eq!(
        obs.add_known_input(&alpha, &b2, &[f64::NAN]),
        Err(RtError::NonFinite)
    );
    assert_eq!(
        obs.add_known_input(&[f64::INFINITY, 0.0, 0.0, 0.0], &b2, &[1.0]),
        Err(RtError::NonFinite)
    );
    let huge = [[[1e300], [1e300]]; 4];
    assert_eq!(
        obs.add_known_input(&alpha, &huge, &[1e300]),
        Err(RtError::Overflow)
    );
    assert_eq!(*obs.state(), keep);
}
