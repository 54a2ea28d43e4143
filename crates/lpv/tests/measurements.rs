//! Observers that measure the lateral acceleration as well as the yaw
//! rate (docs/theory/ch1.md#measurements, docs/theory/ch2.md#measurements):
//! the output map against the nonlinear force balance, the `p = 2`
//! certificates against a dense frequency sweep written here, and the
//! sideslip-error pole the second output buys.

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

/// `σ_max(H (jω I − M)⁻¹ B)` for a 2-state system: the 2 × 2 complex
/// inverse by hand, then the largest eigenvalue of `Gᴴ G` by power
/// iteration on the (small) Hermitian matrix.
fn sigma_max(m: &Mat<f64>, b: &Mat<f64>, hz: &Mat<f64>, w: f64) -> f64 {
    let a11 = (-m[(0, 0)], w);
    let a12 = (-m[(0, 1)], 0.0);
    let a21 = (-m[(1, 0)], 0.0);
    let a22 = (-m[(1, 1)], w);
    let det = {
        let p = cmul(a11, a22);
        let q = cmul(a12, a21);
        (p.0 - q.0, p.1 - q.1)
    };
    let n2 = det.0 * det.0 + det.1 * det.1;
    let inv_det = (det.0 / n2, -det.1 / n2);
    let inv = [
        [cmul(a22, inv_det), cmul((-a12.0, -a12.1), inv_det)],
        [cmul((-a21.0, -a21.1), inv_det), cmul(a11, inv_det)],
    ];
    let (nz, nw) = (hz.nrows(), b.ncols());
    // G = H inv B (nz × nw).
    let mut g = vec![vec![(0.0, 0.0); nw]; nz];
    for i in 0..nz {
        for j in 0..nw {
            let mut s = (0.0, 0.0);
            for k in 0..2 {
                for l in 0..2 {
                    let t = cmul(inv[k][l], (hz[(i, k)] * b[(l, j)], 0.0));
                    s = (s.0 + t.0, s.1 + t.1);
                }
            }
            g[i][j] = s;
        }
    }
    // Gᴴ G (nw × nw), power iteration from a dense start.
    let gg = |x: &[C]| -> Vec<C> {
        let gx: Vec<C> = (0..nz)
            .map(|i| {
                (0..nw).fold((0.0, 0.0), |s, j| {
                    let t = cmul(g[i][j], x[j]);
                    (s.0 + t.0, s.1 + t.1)
                })
            })
            .collect();
        (0..nw)
            .map(|j| {
                (0..nz).fold((0.0, 0.0), |s, i| {
                    let t = cmul((g[i][j].0, -g[i][j].1), gx[i]);
                    (s.0 + t.0, s.1 + t.1)
                })
            })
            .collect()
    };
    let mut x: Vec<C> = (0..nw).map(|j| (1.0, 0.1 * j as f64)).collect();
    let mut lambda = 0.0;
    for _ in 0..200 {
        let y = gg(&x);
        let norm = y.iter().map(|c| c.0 * c.0 + c.1 * c.1).sum::<f64>().sqrt();
        if norm == 0.0 {
            return 0.0;
        }
        let xn = x.iter().map(|c| c.0 * c.0 + c.1 * c.1).sum::<f64>().sqrt();
        lambda = norm / xn;
        x = y.iter().map(|c| (c.0 / norm, c.1 / norm)).collect();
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
