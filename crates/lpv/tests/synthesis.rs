//! Chapter-1 synthesis recipes against independent truth: hand-solved
//! optima (docs/theory/ch1.md#checks), the H∞ norm of the returned closed loop
//! (Bruinsma–Steinbuch), and the book's Remark 1.6 on the bicycle model.

mod common;

use common::rel_close;
use faer::Mat;
use lpvev_lpv::model::BicycleParams;
use lpvev_lpv::synthesis::observer::error_system;
use lpvev_lpv::synthesis::state_feedback_quadratic::closed_loop;
use lpvev_lpv::synthesis::{
    observer, state_feedback_poly_quadratic, state_feedback_quadratic, DesignOptions, Relaxation,
};
use lpvev_lpv::{PolytopicSystem, SchedulingMap, VertexSystem};

fn mat(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn scalar_plant(b: f64, c: &[&[f64]], d: &[&[f64]], f: &[&[f64]]) -> PolytopicSystem {
    PolytopicSystem::lti(VertexSystem {
        a: mat(&[&[-1.0]]),
        b: mat(&[&[b]]),
        e: mat(&[&[1.0]]),
        c: mat(c),
        d: mat(d),
        f: mat(f),
    })
    .unwrap()
}

#[test]
fn theorem_1_3_hand_cases() {
    let opts = DesignOptions::default();
    // B = 0: γ* = |C E/1 + F| = 1.5 at ω = 0.
    let d = state_feedback_quadratic(&scalar_plant(0.0, &[&[1.0]], &[&[0.0]], &[&[0.5]]), &opts)
        .unwrap();
    assert!(rel_close(d.gamma, 1.5, 1e-5), "{}", d.gamma);
    // y = [x; u]: ‖T‖∞ = √(1 + k²)/(1 − k), minimised at k* = −1, γ* = 1/√2.
    let d = state_feedback_quadratic(
        &scalar_plant(1.0, &[&[1.0], &[0.0]], &[&[0.0], &[1.0]], &[&[0.0], &[0.0]]),
        &opts,
    )
    .unwrap();
    assert!(
        rel_close(d.gamma, std::f64::consts::FRAC_1_SQRT_2, 1e-5),
        "{}",
        d.gamma
    );
    assert!(
        (d.gains[0][(0, 0)] + 1.0).abs() < 1e-3,
        "K = {:?}",
        d.gains[0]
    );
    assert!(d.grid.holds() && d.lmi_margin() > 0.0);
}

#[test]
fn theorem_1_4_hand_cases_for_every_tau() {
    // docs/theory/ch1.md#checks: γ* = 1.5 (the printed +Eᵀ sign would give 0.50–0.71) and
    // the D_u case 1/√2 with K = −1, for τ ∈ {0.01, 0.1, 1}.
    for tau in [0.01, 0.1, 1.0] {
        let opts = DesignOptions {
            taus: vec![tau],
            ..DesignOptions::default()
        };
        let d = state_feedback_poly_quadratic(
            &scalar_plant(0.0, &[&[1.0]], &[&[0.0]], &[&[0.5]]),
            &opts,
        )
        .unwrap();
        assert!(rel_close(d.gamma, 1.5, 1e-5), "τ = {tau}: {}", d.gamma);
        let d = state_feedback_poly_quadratic(
            &scalar_plant(1.0, &[&[1.0], &[0.0]], &[&[0.0], &[1.0]], &[&[0.0], &[0.0]]),
            &opts,
        )
        .unwrap();
        assert!(
            rel_close(d.gamma, std::f64::consts::FRAC_1_SQRT_2, 1e-5),
            "τ = {tau}: {}",
            d.gamma
        );
        assert!((d.gains[0][(0, 0)] + 1.0).abs() < 1e-3);
    }
}

/// `A(k) = [[0, 1], [−k, 0.1]]` (open-loop unstable), `k ∈ [1, 9]`,
/// `|k̇| ≤ ν`, `B = [0, 1]ᵀ`, `E = [1, 0]ᵀ`, `y = [x₁; 0.1 u]` (docs/theory/ch1.md#checks).
fn unstable_oscillator(nu: f64) -> PolytopicSystem {
    let map = SchedulingMap::Box {
        lower: vec![1.0],
        upper: vec![9.0],
    };
    PolytopicSystem::from_premises(map, |k| {
        Ok(VertexSystem {
            a: mat(&[&[0.0, 1.0], &[-k[0], 0.1]]),
            b: mat(&[&[0.0], &[1.0]]),
            e: mat(&[&[1.0], &[0.0]]),
            c: mat(&[&[1.0, 0.0], &[0.0, 0.0]]),
            d: mat(&[&[0.0], &[0.1]]),
            f: mat(&[&[0.0], &[0.0]]),
        })
    })
    .unwrap()
    .with_parameter_rates(&[(-nu, nu)])
    .unwrap()
}

#[test]
fn theorem_1_4_lpv_regression_and_frozen_norms() {
    // docs/theory/ch1.md#checks, with τ = 0.05: γ = 0.376 (ν = 0), 0.380 (ν = 2),
    // 0.401 (ν = 20); every frozen loop at most γ (max frozen 0.3766).
    let opts = DesignOptions {
        taus: vec![0.05],
        ..DesignOptions::default()
    };
    let mut last = 0.0;
    for (nu, want) in [(0.0, 0.376), (2.0, 0.380), (20.0, 0.401)] {
        let sys = unstable_oscillator(nu);
        let d = state_feedback_poly_quadratic(&sys, &opts).unwrap();
        println!(
            "oscillator ν = {nu}: poly-quadratic γ* = {} (reference {want})",
            d.gamma
        );
        assert!(
            (d.gamma - want).abs() < 0.02 * want,
            "ν = {nu}: γ = {}",
            d.gamma
        );
        assert!(d.gamma >= last * (1.0 - 1e-4), "γ must not decrease with ν");
        last = d.gamma;
        if nu == 0.0 {
            // Slowly varying k: the parameter-dependent Lyapunov function pays.
            let quad = state_feedback_quadratic(&sys, &opts).unwrap();
            println!(
                "oscillator: quadratic γ* = {}, poly-quadratic (ν = 0) γ* = {}",
                quad.gamma, d.gamma
            );
            assert!(
                d.gamma < 0.95 * quad.gamma,
                "expected a strict improvement at ν = 0"
            );
        }
        // Independent check of the returned gains: dense frozen sweep.
        for k in 0..=200 {
            let kk = 1.0 + 8.0 * k as f64 / 200.0;
            let eta = sys.weights(&[kk]).unwrap();
            let hinf = closed_loop(&sys, &d.gains, &eta)
                .unwrap()
                .hinf_norm()
                .unwrap();
            assert!(
                hinf <= d.gamma * (1.0 + 1e-6),
                "ν = {nu}, k = {kk}: {hinf} > {}",
                d.gamma
            );
        }
    }
}

#[test]
fn bicycle_poly_quadratic_is_never_worse_than_quadratic() {
    // Remark 1.6 (corrected): W = 0, Qᵢ = Q, M = −Q, small τ reproduce
    // Thm 1.3, so min over τ of the Thm 1.4 optimum ≤ the Thm 1.3 optimum.
    // EGV bicycle (docs/theory/ch2.md#defaults), vx ∈ [1, 10] m/s, |v̇x| ≤ 3 m/s², triangle.
    let sys = BicycleParams::egv()
        .state_feedback_polytope(
            SchedulingMap::InverseSpeedTriangle {
                v_min: 1.0,
                v_max: 10.0,
            },
            1e-3,
        )
        .unwrap()
        .with_parameter_rates(&[(-3.0, 3.0)])
        .unwrap();
    for relaxation in [Relaxation::Standard, Relaxation::Tuan] {
        let opts = DesignOptions {
            relaxation,
            ..DesignOptions::default()
        };
        let quad = state_feedback_quadratic(&sys, &opts).unwrap();
        let pq = state_feedback_poly_quadratic(&sys, &opts).unwrap();
        println!(
            "{relaxation:?}: quadratic γ* = {}, poly-quadratic γ* = {} (τ = {:?})",
            quad.gamma, pq.gamma, pq.tau
        );
        assert!(
            pq.gamma <= quad.gamma * (1.0 + 1e-4),
            "{relaxation:?}: {} > {}",
            pq.gamma,
            quad.gamma
        );
        assert!(quad.grid.holds() && pq.grid.holds());
    }
}

#[test]
fn tuan_relaxation_is_never_worse_than_standard() {
    let sys = BicycleParams::passenger_car()
        .state_feedback_polytope(
            SchedulingMap::InverseSpeedRectangle {
                v_min: 10.0,
                v_max: 30.0,
            },
            1e-3,
        )
        .unwrap();
    let std = state_feedback_quadratic(&sys, &DesignOptions::default()).unwrap();
    let tuan = state_feedback_quadratic(
        &sys,
        &DesignOptions {
            relaxation: Relaxation::Tuan,
            ..DesignOptions::default()
        },
    )
    .unwrap();
    let polya = state_feedback_quadratic(
        &sys,
        &DesignOptions {
            relaxation: Relaxation::Polya { degree: 1 },
            ..DesignOptions::default()
        },
    )
    .unwrap();
    println!(
        "standard {}, Tuan {}, Pólya(1) {}",
        std.gamma, tuan.gamma, polya.gamma
    );
    assert!(tuan.gamma <= std.gamma * (1.0 + 1e-5));
    assert!(polya.gamma <= std.gamma * (1.0 + 1e-5));
}

#[test]
fn observer_hand_case_decoupled_error() {
    // docs/theory/ch1.md#checks: A = diag(−1, −2), C = [1 0], E = [0, 1]ᵀ, H_z = I: w reaches
    // e₂ only and e₁ ≡ 0, so γ* = ‖1/(s + 2)‖∞ = 0.5 for any stabilising L.
    let sys = PolytopicSystem::lti(VertexSystem {
        a: mat(&[&[-1.0, 0.0], &[0.0, -2.0]]),
        b: mat(&[&[0.0], &[0.0]]),
        e: mat(&[&[0.0], &[1.0]]),
        c: mat(&[&[1.0, 0.0]]),
        d: mat(&[&[0.0]]),
        f: mat(&[&[0.0]]),
    })
    .unwrap();
    let d = observer(&sys, &Mat::identity(2, 2), &DesignOptions::default()).unwrap();
    assert!(rel_close(d.gamma, 0.5, 1e-5), "{}", d.gamma);
}

#[test]
fn single_vertex_observer_gamma_is_the_hinf_norm_of_its_error_system() {
    // Hand case with a finite optimal gain: ẋ = −x + w₁, y = x + w₂,
    // H_z = 1.  Error ė = −(1 + l)e + w₁ − l w₂ has ‖T‖∞ = √(1 + l²)/(1 + l)
    // (first order, peak at ω = 0), minimised at l* = 1 with γ* = 1/√2.
    let scalar = PolytopicSystem::lti(VertexSystem {
        a: mat(&[&[-1.0]]),
        b: mat(&[&[0.0]]),
        e: mat(&[&[1.0, 0.0]]),
        c: mat(&[&[1.0]]),
        d: mat(&[&[0.0]]),
        f: mat(&[&[0.0, 1.0]]),
    })
    .unwrap();
    let hz = Mat::identity(1, 1);
    let d = observer(&scalar, &hz, &DesignOptions::default()).unwrap();
    let hinf = error_system(&scalar, &d.gains, &hz, &[1.0])
        .unwrap()
        .hinf_norm()
        .unwrap();
    assert!(
        rel_close(d.gamma, std::f64::consts::FRAC_1_SQRT_2, 1e-6),
        "{}",
        d.gamma
    );
    assert!(
        (d.gains[0][(0, 0)] - 1.0).abs() < 1e-3,
        "L = {:?}",
        d.gains[0]
    );
    assert!(
        rel_close(d.gamma, hinf, 1e-6),
        "γ* = {} vs H∞ {hinf}",
        d.gamma
    );

    // Two states, noise on the measurement, H_z = I: whatever gain the
    // solver returns, γ* must be the H∞ norm of the error system it gives.
    let sys = PolytopicSystem::lti(VertexSystem {
        a: mat(&[&[0.0, 1.0], &[-2.0, -0.5]]),
        b: mat(&[&[0.0], &[1.0]]),
        e: mat(&[&[0.3, 0.0], &[1.0, 0.0]]),
        c: mat(&[&[1.0, 0.0]]),
        d: mat(&[&[0.0]]),
        f: mat(&[&[0.0, 0.2]]),
    })
    .unwrap();
    let hz = Mat::identity(2, 2);
    let d = observer(&sys, &hz, &DesignOptions::default()).unwrap();
    let err = error_system(&sys, &d.gains, &hz, &[1.0]).unwrap();
    let hinf = err.hinf_norm().unwrap();
    assert!(
        rel_close(d.gamma, hinf, 1e-6),
        "γ* = {} vs H∞ {hinf}",
        d.gamma
    );
    // Sign convention (docs/theory/ch1.md#thm-1-5): A − L C is Hurwitz.
    assert!(err.is_stable().unwrap());
}

#[test]
fn bicycle_observer_is_certified_on_the_grid() {
    let sys = BicycleParams::egv()
        .observer_polytope(SchedulingMap::InverseSpeedRectangle {
            v_min: 1.0,
            v_max: 10.0,
        })
        .unwrap();
    let d = observer(&sys, &Mat::identity(2, 2), &DesignOptions::default()).unwrap();
    println!("{d}");
    assert!(d.grid.holds());
    assert!(d.grid.worst_hinf <= d.gamma * (1.0 + 1e-6));
    let l = d.gain(&[5.0]).unwrap();
    assert_eq!((l.nrows(), l.ncols()), (2, 1));
    let tuan = observer(
        &sys,
        &Mat::identity(2, 2),
        &DesignOptions {
            relaxation: Relaxation::Tuan,
            ..DesignOptions::default()
        },
    )
    .unwrap();
    println!("observer γ*: standard {}, Tuan {}", d.gamma, tuan.gamma);
    assert!(tuan.gamma <= d.gamma * (1.0 + 1e-5));
}

#[test]
fn pole_regions_are_imposed_by_the_designs() {
    use lpvev_lpv::analysis::PoleRegion;
    // Thm 1.3 on the unstable oscillator with Re λ < −1: every frozen
    // closed loop (eigenvalues recomputed here) obeys it, and the bound can
    // only get worse than without the region.
    let sys = unstable_oscillator(0.0);
    let free = state_feedback_quadratic(&sys, &DesignOptions::default()).unwrap();
    let region = PoleRegion::Intersection(vec![
        PoleRegion::HalfPlane { alpha: 1.0 },
        PoleRegion::Disk {
            center: 0.0,
            radius: 30.0,
        },
    ]);
    let opts = DesignOptions {
        pole_region: Some(region.clone()),
        ..DesignOptions::default()
    };
    let placed = state_feedback_quadratic(&sys, &opts).unwrap();
    assert!(placed.gamma >= free.gamma * (1.0 - 1e-6));
    for k in 0..=100 {
        let kk = 1.0 + 8.0 * k as f64 / 100.0;
        let eta = sys.weights(&[kk]).unwrap();
        for z in closed_loop(&sys, &placed.gains, &eta)
            .unwrap()
            .poles()
            .unwrap()
        {
            assert!(region.contains(z), "k = {kk}: pole {z:?}");
        }
    }
    assert!(placed.grid.points.iter().all(|p| p.poles_in_region));

    // Observer error poles of the bicycle in a disk around −40.
    let plant = BicycleParams::egv()
        .observer_polytope(SchedulingMap::InverseSpeedTriangle {
            v_min: 1.0,
            v_max: 10.0,
        })
        .unwrap();
    let disk = PoleRegion::Disk {
        center: -40.0,
        radius: 38.0,
    };
    let opts = DesignOptions {
        pole_region: Some(disk.clone()),
        ..DesignOptions::default()
    };
    let hz = Mat::identity(2, 2);
    let d = observer(&plant, &hz, &opts).unwrap();
    for theta in plant.map().grid(201) {
        let eta = plant.weights(&theta).unwrap();
        for z in error_system(&plant, &d.gains, &hz, &eta)
            .unwrap()
            .poles()
            .unwrap()
        {
            assert!(disk.contains(z), "vx = {theta:?}: pole {z:?}");
        }
    }
    // Thm 1.4 refuses a region rather than ignoring it.
    let err = state_feedback_poly_quadratic(&unstable_oscillator(1.0), &opts).unwrap_err();
    assert!(err.to_string().contains("pole_region"), "{err}");
}

#[test]
fn observer_bound_holds_for_a_fast_varying_speed() {
    // The LPV guarantee, not only the frozen one: with vx(t) jumping between
    // 1 and 10 m/s at 2 Hz (arbitrarily fast variation is covered by the
    // common P of Thm 1.5), the simulated error energy from zero initial
    // error obeys ‖z‖₂ < γ*‖w‖₂.  RK4 at 0.1 ms on the error dynamics.
    let plant = BicycleParams::egv()
        .observer_polytope(SchedulingMap::chord_polytope(1.0, 10.0).unwrap())
        .unwrap();
    let hz = Mat::identity(2, 2);
    let d = observer(&plant, &hz, &DesignOptions::default()).unwrap();
    let vx = |t: f64| {
        if (2.0 * t).floor() as i64 % 2 == 0 {
            1.0
        } else {
            10.0
        }
    };
    let w = |t: f64| {
        if t < 6.0 {
            (3.0 * t).sin() + 0.5 * (17.0 * t).sin()
        } else {
            0.0
        }
    };
    let rhs = |t: f64, e: [f64; 2]| -> [f64; 2] {
        let eta = plant.weights(&[vx(t)]).unwrap();
        let sys = error_system(&plant, &d.gains, &hz, &eta).unwrap();
        let (a, b) = (sys.a(), sys.b());
        let wt = w(t);
        [
            a[(0, 0)] * e[0] + a[(0, 1)] * e[1] + b[(0, 0)] * wt,
            a[(1, 0)] * e[0] + a[(1, 1)] * e[1] + b[(1, 0)] * wt,
        ]
    };
    let (dt, t_end) = (1e-4, 10.0);
    let (mut t, mut e) = (0.0, [0.0, 0.0]);
    let (mut ez, mut ew) = (0.0, 0.0);
    while t < t_end {
        let add = |x: [f64; 2], k: [f64; 2], s: f64| [x[0] + s * k[0], x[1] + s * k[1]];
        let k1 = rhs(t, e);
        let k2 = rhs(t + dt / 2.0, add(e, k1, dt / 2.0));
        let k3 = rhs(t + dt / 2.0, add(e, k2, dt / 2.0));
        let k4 = rhs(t + dt, add(e, k3, dt));
        for i in 0..2 {
            e[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        t += dt;
        ez += dt * (e[0] * e[0] + e[1] * e[1]);
        ew += dt * w(t).powi(2);
    }
    let ratio = (ez / ew).sqrt();
    println!("simulated ‖z‖/‖w‖ = {ratio}, γ* = {}", d.gamma);
    assert!(ratio < d.gamma, "{ratio} ≥ γ* = {}", d.gamma);
    assert!(
        ratio > 1e-3 * d.gamma,
        "the disturbance must actually excite the error"
    );
}

#[test]
fn poly_quadratic_design_without_rate_bounds_is_refused() {
    let sys = BicycleParams::egv()
        .state_feedback_polytope(
            SchedulingMap::InverseSpeedTriangle {
                v_min: 1.0,
                v_max: 10.0,
            },
            1e-3,
        )
        .unwrap();
    let err = state_feedback_poly_quadratic(&sys, &DesignOptions::default()).unwrap_err();
    assert!(err.to_string().contains("weight rates"), "{err}");
}

#[test]
fn observer_written_as_the_book_writes_it_converges() {
    // Sign-convention regression (docs/theory/ch1.md#checks): simulate the plant and the
    // observer x̂̇ = A x̂ + B u + L(y − C x̂) separately — not the error
    // system — at a frozen vx = 5 m/s; x − x̂ must decay.
    let plant = BicycleParams::egv()
        .observer_polytope(SchedulingMap::InverseSpeedRectangle {
            v_min: 1.0,
            v_max: 10.0,
        })
        .unwrap();
    let d = observer(&plant, &Mat::identity(2, 2), &DesignOptions::default()).unwrap();
    let v = plant.at(&[5.0]).unwrap();
    let l = d.gain(&[5.0]).unwrap();
    let (mut x, mut xh) = ([0.05, 0.3], [0.0, 0.0]);
    let dt = 1e-4;
    for k in 0..20_000 {
        let t = k as f64 * dt;
        let (u, delta) = (200.0 * (2.0 * t).sin(), 0.05 * (3.0 * t).cos());
        let y = v.c[(0, 0)] * x[0] + v.c[(0, 1)] * x[1];
        let yh = v.c[(0, 0)] * xh[0] + v.c[(0, 1)] * xh[1];
        let xd: Vec<f64> = (0..2)
            .map(|i| {
                v.a[(i, 0)] * x[0] + v.a[(i, 1)] * x[1] + v.b[(i, 0)] * u + v.e[(i, 0)] * delta
            })
            .collect();
        let xhd: Vec<f64> = (0..2)
            .map(|i| {
                v.a[(i, 0)] * xh[0]
                    + v.a[(i, 1)] * xh[1]
                    + v.b[(i, 0)] * u
                    + v.e[(i, 0)] * delta
                    + l[(i, 0)] * (y - yh)
            })
            .collect();
        for i in 0..2 {
            x[i] += dt * xd[i];
            xh[i] += dt * xhd[i];
        }
    }
    let err = ((x[0] - xh[0]).powi(2) + (x[1] - xh[1]).powi(2)).sqrt();
    assert!(err < 1e-6, "estimation error {err} after 2 s");
}

/// Largest entry of the vertex gains.
fn gain_size(d: &lpvev_lpv::synthesis::Design) -> f64 {
    d.gains
        .iter()
        .flat_map(|k| (0..k.ncols()).map(move |j| k[(0, j)].abs()))
        .fold(0.0, f64::max)
}

#[test]
fn state_feedback_without_input_weight_needs_a_disk() {
    // docs/theory/ch1.md#input-weight.  EGV bicycle, vx ∈ [1, 10] m/s.
    use lpvev_lpv::analysis::PoleRegion;
    let map = SchedulingMap::InverseSpeedTriangle {
        v_min: 1.0,
        v_max: 10.0,
    };
    let plant = |w: f64| {
        BicycleParams::egv()
            .state_feedback_polytope(map.clone(), w)
            .unwrap()
    };
    // A negative weight is refused, zero accepted by the model.
    assert!(BicycleParams::egv()
        .state_feedback_polytope(map.clone(), -1e-3)
        .is_err());
    // Without a pole region the optimum degenerates as ρᵤ → 0: the gain
    // grows without bound (cheap control).
    let free: Vec<(f64, f64, f64)> = [1e-2, 1e-4, 1e-6]
        .iter()
        .map(|&w| {
            let d = state_feedback_quadratic(&plant(w), &DesignOptions::default()).unwrap();
            (w, d.gamma, gain_size(&d))
        })
        .collect();
    println!("no region: (ρᵤ, γ*, max |K|) = {free:?}");
    assert!(
        free[2].2 > 100.0 * free[1].2 && free[1].2 > 100.0 * free[0].2,
        "{free:?}"
    );
    // With a disk the gain stays bounded and ρᵤ = 0 is a proper optimum.
    let disk = DesignOptions {
        pole_region: Some(PoleRegion::Disk {
            center: 0.0,
            radius: 50.0,
        }),
        ..DesignOptions::default()
    };
    let with_disk: Vec<(f64, f64, f64)> = [1e-2, 1e-4, 0.0]
        .iter()
        .map(|&w| {
            let d = state_feedback_quadratic(&plant(w), &disk).unwrap();
            assert!(d.grid.holds(), "ρᵤ = {w}");
            (w, d.gamma, gain_size(&d))
        })
        .collect();
    println!("disk 50: (ρᵤ, γ*, max |K|) = {with_disk:?}");
    // Dropping ρᵤ M_z from the performance output can only lower the
    // L₂ gain (every point feasible for ρᵤ > 0 stays feasible).
    assert!(
        with_disk[2].1 <= with_disk[1].1 * (1.0 + 1e-6),
        "{with_disk:?}"
    );
    assert!(
        with_disk[1].1 <= with_disk[0].1 * (1.0 + 1e-6),
        "{with_disk:?}"
    );
    // Bounded: no blow-up at ρᵤ = 0 against ρᵤ = 1e-4.
    assert!(with_disk[2].2 < 10.0 * with_disk[1].2, "{with_disk:?}");
    // The ρᵤ = 0 design against an independent H∞ norm of its frozen loops.
    let sys = plant(0.0);
    let d = state_feedback_quadratic(&sys, &disk).unwrap();
    for k in 0..=40 {
        let vx = 1.0 + 9.0 * k as f64 / 40.0;
        let eta = sys.weights(&[vx]).unwrap();
        let cl = closed_loop(&sys, &d.gains, &eta).unwrap();
        let hinf = cl.hinf_norm().unwrap();
        assert!(
            hinf <= d.gamma * (1.0 + 1e-6),
            "vx = {vx}: {hinf} > {}",
            d.gamma
        );
    }
}
