//! Observers that measure the lateral acceleration as well as the yaw
//! rate (docs/theory/ch1.md#measurements, docs/theory/ch2.md#measurements):
//! the output map against the nonlinear force balance, the `p = 2`
//! certificates against a dense frequency sweep written here, and the
//! sideslip-error pole the second output buys.

// Index loops mirror the matrix formulas of the dense references.
#![allow(clippy::needless_range_loop)]

use faer::Mat;
use lpvev_lpv::model::{BicycleParams, MeasuredOutput, Measurement, MeasurementSet};
use lpvev_lpv::synthesis::sliding_mode_observer::{
    egv_polytope, egv_polytope_with, sliding_mode_observer, LambdaSearch, SmoOptions, SmoProblem,
};
use lpvev_lpv::synthesis::{observer, DesignOptions};
use lpvev_lpv::{PolytopicSystem, SchedulingMap};

const V_MIN: f64 = 1.0;
const V_MAX: f64 = 10.0;

fn set(ay: bool, w_r: f64, w_ay: f64) -> MeasurementSet {
    let mut o = vec![MeasuredOutput {
        quantity: Measurement::YawRate,
        noise_weight: w_r,
    }];
    if ay {
        o.push(MeasuredOutput {
            quantity: Measurement::LateralAcceleration,
            noise_weight: w_ay,
        });
    }
    MeasurementSet::new(o).unwrap()
}

/// The nonlinear lateral force sum over the mass: kinematic slip angles
/// `α_f = δ − atan((v_y + l_f r)/v_x)`, `α_r = −atan((v_y − l_r r)/v_x)`,
/// `v_y = v_x tan β`, saturating tyres `F = F_max tanh(C α / F_max)` (slope
/// `C` at zero slip), the front force turned by `δ`.
fn lateral_acceleration(p: &BicycleParams, vx: f64, beta: f64, r: f64, delta: f64) -> f64 {
    let vy = vx * beta.tan();
    let af = delta - ((vy + p.lf * r) / vx).atan();
    let ar = -((vy - p.lr * r) / vx).atan();
    let tyre = |c: f64, a: f64| {
        let fmax = 0.9 * 9.81 * p.m / 2.0;
        fmax * (c * a / fmax).tanh()
    };
    (tyre(p.cf, af) * delta.cos() + tyre(p.cr, ar)) / p.m
}

#[test]
fn lateral_acceleration_rows_are_the_linearised_force_sum_at_every_vertex() {
    // Independent truth: central differences of the nonlinear force sum at
    // the straight-ahead point, at the speed of each vertex's 1/vx.
    for p in [BicycleParams::egv(), BicycleParams::passenger_car()] {
        let s = set(true, 0.0, 0.0);
        for map in [
            SchedulingMap::chord_polytope(V_MIN, V_MAX).unwrap(),
            SchedulingMap::InverseSpeedRectangle {
                v_min: V_MIN,
                v_max: V_MAX,
            },
        ] {
            let sys = p.observer_polytope_with(map.clone(), &s).unwrap();
            for (vtx, rho) in sys.vertices().iter().zip(map.vertex_premises()) {
                let vx = 1.0 / rho[0];
                let h = 1e-6;
                let d = |f: &dyn Fn(f64) -> f64| (f(h) - f(-h)) / (2.0 * h);
                let want = [
                    d(&|x| lateral_acceleration(&p, vx, x, 0.0, 0.0)),
                    d(&|x| lateral_acceleration(&p, vx, 0.0, x, 0.0)),
                    d(&|x| lateral_acceleration(&p, vx, 0.0, 0.0, x)),
                ];
                let got = [vtx.c[(1, 0)], vtx.c[(1, 1)], vtx.f[(1, 0)]];
                for (g, w) in got.iter().zip(want) {
                    assert!(
                        (g - w).abs() <= 1e-6 * w.abs().max(1.0),
                        "vx = {vx}: {got:?} vs {want:?}"
                    );
                }
                // The yaw row is [0 1] and the yaw moment feeds neither output.
                assert_eq!(
                    (vtx.c[(0, 0)], vtx.c[(0, 1)], vtx.f[(0, 0)]),
                    (0.0, 1.0, 0.0)
                );
                assert_eq!(vtx.d.norm_max(), 0.0);
            }
        }
    }
}

#[test]
fn the_default_set_is_the_yaw_rate_plant_exactly() {
    let p = BicycleParams::egv();
    let map = SchedulingMap::chord_polytope(V_MIN, V_MAX).unwrap();
    let a = p.observer_polytope(map.clone()).unwrap();
    let b = p
        .observer_polytope_with(map, &set(false, 0.0, 0.0))
        .unwrap();
    assert_eq!(a.vertices(), b.vertices());
    let a = egv_polytope(&p, V_MIN, V_MAX).unwrap();
    let b = egv_polytope_with(&p, V_MIN, V_MAX, &set(false, 1.0, 0.0)).unwrap();
    assert_eq!(a.vertices(), b.vertices());
    // Names round-trip; bad sets are refused with the reason.
    for m in Measurement::ALL {
        assert_eq!(m.name().parse::<Measurement>().unwrap(), m);
    }
    assert!("yaw"
        .parse::<Measurement>()
        .unwrap_err()
        .to_string()
        .contains("`yaw`"));
    assert!(MeasurementSet::new(vec![]).is_err());
    assert!(MeasurementSet::from_names(&["yaw_rate", "yaw_rate"], &[0.0, 0.0]).is_err());
    assert!(MeasurementSet::from_names(&["yaw_rate"], &[f64::NAN]).is_err());
    assert!(MeasurementSet::from_names(&["yaw_rate"], &[-1.0]).is_err());
    assert!(MeasurementSet::from_names(&["yaw_rate"], &[]).is_err());
}

// ----- a dense frequency sweep, independent of the Hamiltonian iteration -----

type C = (f64, f64);
fn cmul(a: C, b: C) -> C {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}

/// `σ_max(H (jω I − M)⁻¹ B)`: the complex solve `(jω I − M) X = B` by
/// Gaussian elimination with partial pivoting, then the largest
/// eigenvalue of `Gᴴ G` (`G = H X`) by power iteration.
fn sigma_max(m: &Mat<f64>, b: &Mat<f64>, hz: &Mat<f64>, w: f64) -> f64 {
    let n = m.nrows();
    let nw = b.ncols();
    let nz = hz.nrows();
    let add = |a: C, b: C| (a.0 + b.0, a.1 + b.1);
    let sub = |a: C, b: C| (a.0 - b.0, a.1 - b.1);
    let div = |a: C, b: C| {
        let d = b.0 * b.0 + b.1 * b.1;
        ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
    };
    // Augmented [jωI − M | B].
    let mut t: Vec<Vec<C>> = (0..n)
        .map(|i| {
            (0..n + nw)
                .map(|j| {
                    if j < n {
                        (-m[(i, j)], if i == j { w } else { 0.0 })
                    } else {
                        (b[(i, j - n)], 0.0)
                    }
                })
                .collect()
        })
        .collect();
    for k in 0..n {
        let piv = (k..n)
            .max_by(|&a, &b| {
                let na = t[a][k].0.hypot(t[a][k].1);
                let nb = t[b][k].0.hypot(t[b][k].1);
                na.partial_cmp(&nb).unwrap()
            })
            .unwrap();
        t.swap(k, piv);
        for i in k + 1..n {
            let f = div(t[i][k], t[k][k]);
            for j in k..n + nw {
                let v = cmul(f, t[k][j]);
                t[i][j] = sub(t[i][j], v);
            }
        }
    }
    let mut x = vec![vec![(0.0, 0.0); nw]; n];
    for c in 0..nw {
        for i in (0..n).rev() {
            let mut s = t[i][n + c];
            for j in i + 1..n {
                s = sub(s, cmul(t[i][j], x[j][c]));
            }
            x[i][c] = div(s, t[i][i]);
        }
    }
    let g: Vec<Vec<C>> = (0..nz)
        .map(|i| {
            (0..nw)
                .map(|c| (0..n).fold((0.0, 0.0), |s, k| add(s, cmul((hz[(i, k)], 0.0), x[k][c]))))
                .collect()
        })
        .collect();
    let gg = |v: &[C]| -> Vec<C> {
        let gv: Vec<C> = (0..nz)
            .map(|i| (0..nw).fold((0.0, 0.0), |s, j| add(s, cmul(g[i][j], v[j]))))
            .collect();
        (0..nw)
            .map(|j| {
                (0..nz).fold((0.0, 0.0), |s, i| {
                    add(s, cmul((g[i][j].0, -g[i][j].1), gv[i]))
                })
            })
            .collect()
    };
    let mut v: Vec<C> = (0..nw).map(|j| (1.0, 0.1 * j as f64)).collect();
    let mut lambda = 0.0;
    for _ in 0..200 {
        let y = gg(&v);
        let norm = y.iter().map(|c| c.0 * c.0 + c.1 * c.1).sum::<f64>().sqrt();
        if norm == 0.0 {
            return 0.0;
        }
        let vn = v.iter().map(|c| c.0 * c.0 + c.1 * c.1).sum::<f64>().sqrt();
        lambda = norm / vn;
        v = y.iter().map(|c| (c.0 / norm, c.1 / norm)).collect();
    }
    lambda.sqrt()
}

/// The peak of the sweep over 0 and 2000 log-spaced frequencies 10⁻³…10⁴ rad/s.
fn sweep_peak(m: &Mat<f64>, b: &Mat<f64>, hz: &Mat<f64>) -> f64 {
    (0..=2000)
        .map(|k| {
            if k == 0 {
                0.0
            } else {
                10f64.powf(-3.0 + 7.0 * (k - 1) as f64 / 1999.0)
            }
        })
        .map(|w| sigma_max(m, b, hz, w))
        .fold(0.0, f64::max)
}

fn eig2(m: &Mat<f64>) -> [C; 2] {
    let tr = m[(0, 0)] + m[(1, 1)];
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    let disc = tr * tr / 4.0 - det;
    if disc >= 0.0 {
        [(tr / 2.0 + disc.sqrt(), 0.0), (tr / 2.0 - disc.sqrt(), 0.0)]
    } else {
        [(tr / 2.0, (-disc).sqrt()), (tr / 2.0, -(-disc).sqrt())]
    }
}

/// The slow eigenvalue (largest real part) of `A − L C` at every speed of
/// a 41-point grid, with `A`, `C` rebuilt from the physical model.
fn slow_error_poles(
    p: &BicycleParams,
    s: &MeasurementSet,
    v_min: f64,
    v_max: f64,
    l_at: impl Fn(f64) -> Mat<f64>,
) -> Vec<(f64, f64, f64)> {
    (0..41)
        .map(|k| {
            let vx = v_min + (v_max - v_min) * k as f64 / 40.0;
            let a = p.matrices_at_speed(vx).unwrap().a;
            let c = p.output_map(&[1.0 / vx, 1.0 / (vx * vx)], s).unwrap().c;
            let m = &a - &l_at(vx) * &c;
            let slow = eig2(&m)
                .iter()
                .map(|z| z.0)
                .fold(f64::NEG_INFINITY, f64::max);
            // The open-loop sideslip pole: the β self-dynamics −(C_f + C_r)/(m vx),
            // where the slow pole of a yaw-rate-only observer with a large gain lands.
            (vx, slow, a[(0, 0)])
        })
        .collect()
}

#[test]
fn two_output_luenberger_design_is_certified_by_a_dense_sweep() {
    let p = BicycleParams::egv();
    let map = SchedulingMap::chord_polytope(V_MIN, V_MAX).unwrap();
    let hz = Mat::identity(2, 2);
    let opts = DesignOptions {
        grid_points: 41,
        ..DesignOptions::default()
    };
    let two = set(true, 0.01, 0.1);
    let sys: PolytopicSystem = p.observer_polytope_with(map.clone(), &two).unwrap();
    let d = observer(&sys, &hz, &opts).unwrap();
    assert_eq!((d.gains[0].nrows(), d.gains[0].ncols()), (2, 2));
    // (b) γ* bounds the frozen error systems rebuilt here at 41 speeds,
    // their peak found by the sweep; and the sweep's worst is not far
    // below (the bound is attained within the LPV conservatism).
    let mut worst: f64 = 0.0;
    for k in 0..41 {
        let vx = V_MIN + (V_MAX - V_MIN) * k as f64 / 40.0;
        let eta = map.weights(&[vx]).unwrap();
        let frozen = sys.at_weights(&eta).unwrap();
        let l = d.gain(&[vx]).unwrap();
        let m = &frozen.a - &l * &frozen.c;
        let b = &frozen.e - &l * &frozen.f;
        let peak = sweep_peak(&m, &b, &hz);
        assert!(
            peak <= d.gamma * (1.0 + 1e-6),
            "vx = {vx}: sweep {peak} > γ* {}",
            d.gamma
        );
        worst = worst.max(peak);
    }
    println!("p = 2 observer: γ* = {}, sweep worst {worst}", d.gamma);
    assert!(worst >= 0.2 * d.gamma);
}

/// (c) The slow (sideslip-error) pole of `A − L C`, recomputed here from
/// the physical model at 41 speeds, against the open-loop sideslip pole
/// `−(C_f + C_r)/(m vx)`:
///
/// * plain H∞ designs: the yaw-rate-only design's slow pole tracks the
///   open-loop pole (within 15 % at every speed: `β̂` is in effect the
///   model's `β`); the `[r, a_y]` design's is faster than the open-loop
///   pole at `v_max`, where that pole is slowest;
/// * with the error poles required left of the fastest open-loop sideslip
///   pole (`Re λ < −(C_f + C_r)/(m v_min)`, a pole region), the `[r, a_y]`
///   design's slow pole is faster than the open-loop one at every speed,
///   at a `γ*` below 1 % of the yaw-rate-only design's with the same region.
fn sideslip_error_pole_is_moved(p: &BicycleParams, v_min: f64, v_max: f64) {
    use lpvev_lpv::analysis::PoleRegion;
    let map = SchedulingMap::chord_polytope(v_min, v_max).unwrap();
    let hz = Mat::identity(2, 2);
    let plain = DesignOptions {
        grid_points: 41,
        ..DesignOptions::default()
    };
    let placed = DesignOptions {
        pole_region: Some(PoleRegion::HalfPlane {
            alpha: (p.cf + p.cr) / (p.m * v_min),
        }),
        ..plain.clone()
    };
    let two = set(true, 0.01, 0.1);
    let r_only = set(false, 0.01, 0.0);
    let design = |s: &MeasurementSet, o: &DesignOptions| {
        observer(&p.observer_polytope_with(map.clone(), s).unwrap(), &hz, o).unwrap()
    };
    let poles = |s: &MeasurementSet, d: &lpvev_lpv::synthesis::Design| {
        slow_error_poles(p, s, v_min, v_max, |v| d.gain(&[v]).unwrap())
    };
    let (d2, d1) = (design(&two, &plain), design(&r_only, &plain));
    let (two_poles, r_poles) = (poles(&two, &d2), poles(&r_only, &d1));
    for (&(vx, slow2, open), &(_, slow1, _)) in two_poles.iter().zip(&r_poles) {
        println!("vx = {vx:5.2}: open-loop β pole {open:9.3}, slow error pole r-only {slow1:9.3}, r + a_y {slow2:9.3}");
        assert!(
            (slow1 - open).abs() <= 0.15 * open.abs(),
            "vx = {vx}: r-only {slow1} vs {open}"
        );
    }
    let &(_, slow_top, open_top) = two_poles.last().unwrap();
    assert!(
        slow_top < open_top,
        "v_max: {slow_top} not faster than {open_top}"
    );

    let (p2, p1) = (design(&two, &placed), design(&r_only, &placed));
    for (vx, slow, open) in poles(&two, &p2) {
        assert!(
            slow < open,
            "region, vx = {vx}: {slow} not faster than {open}"
        );
    }
    println!(
        "with the region: γ* r + a_y {}, r only {}",
        p2.gamma, p1.gamma
    );
    assert!(p2.gamma < 0.01 * p1.gamma);
}

#[test]
fn lateral_acceleration_moves_the_sideslip_error_pole() {
    sideslip_error_pole_is_moved(&BicycleParams::egv(), V_MIN, V_MAX);
    sideslip_error_pole_is_moved(&BicycleParams::passenger_car(), 5.0, 30.0);
}

#[test]
fn two_output_sliding_mode_design_is_certified_by_a_dense_sweep() {
    let p = BicycleParams::egv();
    let two = set(true, 1.0, 1.0);
    let sys = egv_polytope_with(&p, V_MIN, V_MAX, &two).unwrap();
    let problem = SmoProblem {
        sys: sys.clone(),
        weight_error: None,
        delta1: 0.0,
        g: Mat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.0 }),
    };
    let options = SmoOptions {
        lambda: LambdaSearch::Fixed(0.1),
        decay_rate: 5.0,
        grid_points: 41,
        ..SmoOptions::default()
    };
    let d = sliding_mode_observer(&problem, &options).unwrap();
    let map = sys.map().clone();
    let mut worst: f64 = 0.0;
    for k in 0..41 {
        let vx = V_MIN + (V_MAX - V_MIN) * k as f64 / 40.0;
        let alpha = map.weights(&[vx]).unwrap();
        let frozen = sys.at_weights(&alpha).unwrap();
        let l = d.gain(&alpha).unwrap();
        assert_eq!((l.nrows(), l.ncols()), (2, 2));
        let m = &frozen.a - &l * &frozen.c;
        // Exact weights: the only channel is the noise, −L D v.
        let b = -(&l * &frozen.f);
        let peak = sweep_peak(&m, &b, &problem.g);
        assert!(
            peak <= d.gamma * (1.0 + 1e-6),
            "vx = {vx}: sweep {peak} > γ* {}",
            d.gamma
        );
        // The decay rate holds for every frozen error system.
        assert!(eig2(&m)
            .iter()
            .all(|z| z.0 < -options.decay_rate * (1.0 - 1e-6)));
        worst = worst.max(peak);
    }
    println!(
        "p = 2 sliding-mode observer: γ* = {}, sweep worst {worst}",
        d.gamma
    );
    // Uncertain weights with a vertex-dependent C are refused with the reason.
    let uncertain = SmoProblem {
        weight_error: Some(
            lpvev_lpv::polytope::WeightError::new(vec![0.9; 4], vec![1.1; 4]).unwrap(),
        ),
        ..problem
    };
    let err = sliding_mode_observer(&uncertain, &options).unwrap_err();
    assert!(err.to_string().contains("exact weights"), "{err}");
}

#[test]
fn two_output_finite_frequency_design_is_certified_by_a_dense_band_sweep() {
    use lpvev_lpv::analysis::finite_frequency::Band;
    use lpvev_lpv::synthesis::finite_frequency_observer::{
        finite_frequency_observer_with, FfObserverOptions, UncertainBicycle,
    };
    let m = UncertainBicycle {
        m: 880.0,
        lf: 1.082,
        lr: 0.808,
        iz: 1000.0,
        cf: 55_000.0,
        cr: 80_000.0,
        dcf: 11_000.0,
        dcr: 16_000.0,
    };
    let omega = 0.8 * std::f64::consts::PI;
    let opts = FfObserverOptions {
        band: Band::Low { omega },
        grid_speeds: 10,
        grid_uncertainty: 3,
        ..FfObserverOptions::default()
    };
    let two = set(true, 0.01, 0.1);
    let d = finite_frequency_observer_with(&m, V_MIN, V_MAX, &opts, &two).unwrap();
    assert_eq!((d.gains[0].nrows(), d.gains[0].ncols()), (2, 2));
    // The augmented system rebuilt here from the force balance with the
    // stiffnesses c̄ = c + Δc N: ė = (Ā − L C̄)e + (A − Ā − L(C − C̄))x
    // + (B − B̄ − L(D − D̄))δ − L W v, ẋ = A x + B δ, z = e_β.
    let ay = |cf: f64, cr: f64, vx: f64| {
        (
            [-(cf + cr) / m.m, (cr * m.lr - cf * m.lf) / (m.m * vx)],
            cf / m.m,
        )
    };
    // The online block's vertex outputs: the nominal rows at the vertex speeds.
    let rho = [1.0 / V_MAX, 0.5 * (1.0 / V_MAX + 1.0 / V_MIN), 1.0 / V_MIN];
    for (o, r1) in d.vertex_output_maps().iter().zip(rho) {
        let (row, dd) = ay(m.cf, m.cr, 1.0 / r1);
        assert_eq!(
            (o.c[(0, 0)], o.c[(0, 1)], o.d_delta[(0, 0)]),
            (0.0, 1.0, 0.0)
        );
        for (g, w) in [
            (o.c[(1, 0)], row[0]),
            (o.c[(1, 1)], row[1]),
            (o.d_delta[(1, 0)], dd),
        ] {
            assert!((g - w).abs() <= 1e-12 * w.abs().max(1.0), "{g} vs {w}");
        }
    }
    let g = Mat::from_fn(1, 4, |_, j| if j == 0 { 1.0 } else { 0.0 });
    let mut worst: f64 = 0.0;
    for k in 0..21 {
        let vx = V_MIN + (V_MAX - V_MIN) * k as f64 / 20.0;
        let l = d.gain(vx).unwrap();
        for n in [-1.0, -0.5, 0.0, 0.5, 1.0] {
            let (abar, bbar) = m.matrices(vx, 0.0);
            let (a, b) = m.matrices(vx, n);
            let (cbar, dbar) = ay(m.cf, m.cr, vx);
            let (ct, dt) = ay(m.cf + m.dcf * n, m.cr + m.dcr * n, vx);
            let cb = Mat::from_fn(2, 2, |i, j| if i == 0 { [0.0, 1.0][j] } else { cbar[j] });
            let dc = Mat::from_fn(2, 2, |i, j| if i == 0 { 0.0 } else { ct[j] - cbar[j] });
            let lcb = &l * &cb;
            let ldc = &l * &dc;
            let aa = Mat::from_fn(4, 4, |i, j| match (i < 2, j < 2) {
                (true, true) => abar[(i, j)] - lcb[(i, j)],
                (true, false) => a[(i, j - 2)] - abar[(i, j - 2)] - ldc[(i, j - 2)],
                (false, true) => 0.0,
                (false, false) => a[(i - 2, j - 2)],
            });
            let bb = Mat::from_fn(4, 3, |i, j| match (i < 2, j) {
                (true, 0) => b[(i, 0)] - bbar[(i, 0)] - l[(i, 1)] * (dt - dbar),
                (true, 1) => -l[(i, 0)] * 0.01,
                (true, _) => -l[(i, 1)] * 0.1,
                (false, 0) => b[(i - 2, 0)],
                (false, _) => 0.0,
            });
            let peak = (0..=400)
                .map(|q| sigma_max(&aa, &bb, &g, omega * q as f64 / 400.0))
                .fold(0.0, f64::max);
            assert!(
                peak <= d.gamma * (1.0 + 1e-6),
                "vx = {vx}, N = {n}: {peak} > γ* {}",
                d.gamma
            );
            worst = worst.max(peak);
        }
    }
    // The design's own frozen check (Bruinsma–Steinbuch on the band, a
    // coarser grid) finds no larger peak than this sweep's worst.
    println!(
        "p = 2 finite-frequency observer: γ* = {}, band sweep worst {worst}, design's frozen worst {}",
        d.gamma,
        d.worst_band_gain()
    );
    assert!(d.worst_band_gain() <= worst * (1.0 + 1e-3));
}

#[test]
fn measurement_names_and_weights_never_panic_and_are_accepted_exactly_when_valid() {
    // Random lists of names (valid, mutated, arbitrary bytes) and weights
    // (including NaN, ±∞, negative): `from_names` returns Ok exactly when
    // the lengths agree, every name is known, none repeats and every weight
    // is finite and ≥ 0; it never panics.
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};
    let mut rng = StdRng::seed_from_u64(0x5eed);
    let pool = [
        "yaw_rate",
        "lateral_acceleration",
        "Yaw_rate",
        "yaw_rate ",
        "",
        "a_y",
        "é",
    ];
    for _ in 0..20_000 {
        let n = rng.gen_range(0..4);
        let names: Vec<String> = (0..n)
            .map(|_| {
                if rng.gen_bool(0.8) {
                    pool[rng.gen_range(0..pool.len())].to_owned()
                } else {
                    let bytes: Vec<u8> = (0..rng.gen_range(0..12)).map(|_| rng.gen()).collect();
                    String::from_utf8_lossy(&bytes).into_owned()
                }
            })
            .collect();
        let nw = if rng.gen_bool(0.9) {
            n
        } else {
            rng.gen_range(0..4)
        };
        let weights: Vec<f64> = (0..nw)
            .map(|_| match rng.gen_range(0..6) {
                0 => f64::NAN,
                1 => f64::INFINITY,
                2 => -rng.gen::<f64>(),
                3 => 0.0,
                _ => rng.gen::<f64>() * 10.0,
            })
            .collect();
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        let got = MeasurementSet::from_names(&refs, &weights);
        let known = |s: &str| s == "yaw_rate" || s == "lateral_acceleration";
        let distinct = (0..n).all(|i| (0..i).all(|j| names[i] != names[j]));
        let valid = n >= 1
            && nw == n
            && names.iter().all(|s| known(s))
            && distinct
            && weights.iter().all(|w| w.is_finite() && *w >= 0.0);
        assert_eq!(got.is_ok(), valid, "{names:?} {weights:?}: {got:?}");
        if let Ok(s) = got {
            assert_eq!(s.len(), n);
            for (o, (name, w)) in s.outputs().iter().zip(names.iter().zip(&weights)) {
                assert_eq!((o.quantity.name(), o.noise_weight), (name.as_str(), *w));
            }
        }
    }
}
