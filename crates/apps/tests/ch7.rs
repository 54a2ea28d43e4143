//! Chapter 7 end to end: the certified design, the allocation and wheel
//! checks, and the book's comparative claims on S1 and S2, re-asserted
//! from the summary numbers; plus an independent frequency-sweep check of
//! the design's H∞ bounds.

use lpvev_apps::ch7::{self, exact_plant, model::DesignData};
use lpvev_apps::{ChapterOutput, RunOptions};
use lpvev_lpv::lti::logspace;
use lpvev_lpv::StateSpace;
use std::sync::OnceLock;

fn num(v: &serde_json::Value, path: &str) -> f64 {
    let mut x = v;
    for k in path.split('.') {
        x = &x[k];
    }
    x.as_f64()
        .unwrap_or_else(|| panic!("summary key {path} missing or not a number: {x}"))
}

/// The quick chapter-7 run, made once for the tests of this file.
fn quick_run() -> &'static ChapterOutput {
    static OUT: OnceLock<ChapterOutput> = OnceLock::new();
    OUT.get_or_init(|| {
        let t = std::time::Instant::now();
        let out = ch7::run(&RunOptions { quick: true }).expect("chapter 7 runs");
        eprintln!("ch7 run in {:?}", t.elapsed());
        out
    })
}

#[test]
fn chapter7_quick_run_passes_and_supports_the_claims() {
    let out = quick_run();
    for c in &out.checks {
        eprintln!(
            "{} {}: {}",
            if c.passed { "ok  " } else { "FAIL" },
            c.name,
            c.detail
        );
    }
    assert!(out.passed(), "{}", out.checks_markdown());
    let s = &out.summary;
    // The book's claims about the controlled car are judged on the book's
    // stack (`variants.book`): their verdicts follow from its numbers.
    // lpvev's stack and the uncontrolled car reproduce theirs.
    for c in &out.claims {
        let id = c.id.strip_prefix("ch7.").unwrap();
        let b = |sc: &str, k: &str| num(s, &format!("{sc}.variants.book.{k}"));
        let u = |sc: &str, k: &str| num(s, &format!("{sc}.uncontrolled.{k}"));
        let want = match id {
            "s1_controlled_slips_in_stable_region" | "s2_controlled_slips_in_stable_region" => {
                let sc = &id[..2];
                b(sc, "max_slip_circle") <= 1.0 && u(sc, "max_slip_circle") > 1.0
            }
            "s1_controlled_stable" => {
                s["s1"]["variants"]["book"]["spin_time_s"].is_null()
                    && b("s1", "max_abs_beta_rad") < 0.1
            }
            "s1_controlled_tracks_yaw_rate" => {
                b("s1", "max_abs_yaw_error_radps") < 0.5 * u("s1", "max_abs_yaw_error_radps")
                    && b("s1", "rms_yaw_error_radps") < 0.5 * u("s1", "rms_yaw_error_radps")
            }
            "s2_controlled_beta_near_zero" => b("s2", "max_abs_beta_rad") < 0.06,
            "s2_uncontrolled_understeers" => {
                u("s2", "rms_yaw_error_radps") > 1.5 * b("s2", "rms_yaw_error_radps")
                    && u("s2", "mean_yaw_deficit_radps")
                        > 2.0 * b("s2", "mean_yaw_deficit_radps").abs()
                    && u("s2", "max_abs_beta_rad") < 0.06
                    && u("s2", "max_path_deviation_m") > 5.0 * b("s2", "max_path_deviation_m")
            }
            "s2_controlled_ends_slower" => b("s2", "final_vx_mps") < u("s2", "final_vx_mps"),
            _ => true,
        };
        assert_eq!(c.reproduced, want, "{}: {}", c.id, c.numbers);
    }

    // design: γ₁ prescribed at 1.5 γ₁*, both bounds certified, input bound met
    let g1s = num(s, "design.gamma1_star");
    assert!((num(s, "design.gamma1") / g1s - 1.5).abs() < 1e-12);
    assert!(num(s, "design.worst_hinf_d") <= num(s, "design.gamma1"));
    assert!(num(s, "design.worst_hinf_w") <= num(s, "design.gamma2"));
    assert!(num(s, "design.input_peak_nm") <= 3000.0 * (1.0 + 1e-6));
    assert!(num(s, "input_bound.boundary_max_u_ratio") <= 1.0 + 1e-9);
    assert!(num(s, "allocation.qp_max_rel_error") < 1e-9);
    assert!(num(s, "allocation.box_max_rel_error") < 1e-6);

    // S1: the uncontrolled car spins before 4 s, the controlled one does not
    let spin = num(s, "s1.uncontrolled.spin_time_s");
    assert!(spin < 4.0, "uncontrolled spin at {spin}");
    assert!(s["s1"]["controlled"]["spin_time_s"].is_null());
    assert!(num(s, "s1.controlled.max_abs_beta_rad") < 0.1);
    assert!(num(s, "s1.uncontrolled.max_abs_beta_rad") > 0.5);
    assert!(
        num(s, "s1.controlled.max_abs_yaw_error_radps")
            < num(s, "s1.uncontrolled.max_abs_yaw_error_radps")
    );
    assert!(num(s, "s1.controlled.max_abs_mz_nm") <= 3000.0 + 1e-9);

    // S2: the controlled car keeps β near zero and tracks; uncontrolled understeers
    assert!(num(s, "s2.controlled.max_abs_beta_rad") < 0.06);
    assert!(
        num(s, "s2.uncontrolled.rms_yaw_error_radps") > num(s, "s2.controlled.rms_yaw_error_radps")
    );
    assert!(num(s, "s2.uncontrolled.mean_yaw_deficit_radps") > 0.0);
    assert!(
        num(s, "s2.uncontrolled.max_path_deviation_m")
            > 5.0 * num(s, "s2.controlled.max_path_deviation_m")
    );
    assert!(num(s, "s2.controlled.final_vx_mps") < num(s, "s2.uncontrolled.final_vx_mps"));
}

#[test]
fn chapter7_wheels_stay_in_the_stable_slip_region() {
    let out = quick_run();
    let s = &out.summary;

    // Stable slip region: every controlled wheel inside (λ ≤ 1) in both
    // scenarios, the uncontrolled car outside, the book's stack outside.
    for sc in ["s1", "s2"] {
        let wheels = s[sc]["controlled"]["wheels"]
            .as_array()
            .expect("per-wheel slip statistics");
        assert_eq!(wheels.len(), 4);
        for (i, w) in wheels.iter().enumerate() {
            let lam = w["max_radius"].as_f64().unwrap();
            assert!(lam <= 1.0 && lam > 0.3, "{sc} wheel {i}: max λ {lam}");
            assert!(w["max_kappa_ratio"].as_f64().unwrap() <= 1.0);
            assert!(w["max_alpha_ratio"].as_f64().unwrap() <= 1.0);
            assert_eq!(w["time_outside_s"].as_f64().unwrap(), 0.0);
        }
        assert!(num(s, &format!("{sc}.uncontrolled.max_slip_circle")) > 1.0);
        assert!(num(s, &format!("{sc}.variants.book.max_slip_circle")) > 1.0);
        // the torque oscillation of the book's stack is gone
        assert!(
            num(s, &format!("{sc}.controlled.torque_hf_rms_nm"))
                < 0.2 * num(s, &format!("{sc}.variants.book.torque_hf_rms_nm"))
        );
        // tracking at least as good as the book's stack, better than none
        assert!(
            num(s, &format!("{sc}.controlled.rms_yaw_error_radps"))
                < num(s, &format!("{sc}.uncontrolled.rms_yaw_error_radps"))
        );
        assert!(
            num(s, &format!("{sc}.controlled.rms_yaw_error_radps"))
                <= 1.05 * num(s, &format!("{sc}.variants.book.rms_yaw_error_radps"))
        );
    }
    for sc in ["s1_30deg", "s2_60deg"] {
        let c = format!("sensitivity.{sc}.controlled");
        let u = format!("sensitivity.{sc}.uncontrolled");
        assert!(num(s, &format!("{c}.max_slip_circle")) <= 1.0);
        assert!(num(s, &format!("{u}.max_slip_circle")) > 1.0);
        assert!(
            num(s, &format!("{c}.rms_yaw_error_radps"))
                < num(s, &format!("{u}.rms_yaw_error_radps"))
        );
    }
    assert!(num(s, "wheel.layer_loop.worst_abscissa") < 0.0);
    assert!(num(s, "wheel.layer_loop_spec_phi.worst_abscissa") > 0.0);
}

#[test]
fn chapter7_slip_radius_recomputed_from_the_traces_matches_the_summary() {
    let out = quick_run();
    let s = &out.summary;

    // Independent recomputation of λ from the CSV traces, with the
    // tyre's golden-section peaks instead of the chapter's scan.
    let p = lpvev_vehicle::presets::fwia_ch7().with_mass_scaled(1.2);
    for (sc, mu) in [("s1", 0.6), ("s2", 0.2)] {
        let f = out
            .files
            .iter()
            .find(|f| f.name == format!("{sc}_controlled.csv"))
            .unwrap();
        let text = String::from_utf8_lossy(&f.bytes);
        let mut lines = text.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        for (i, w) in ["fl", "fr", "rl", "rr"].iter().enumerate() {
            let (ck, ca, cz) = (
                col(&format!("kappa_{w}")),
                col(&format!("alpha_{w}_rad")),
                col(&format!("fz_{w}_n")),
            );
            let mut lam_max = 0.0f64;
            for r in rows.iter().filter(|r| r[col("vx_mps")] > 2.0) {
                let fz = r[cz];
                let kp = p.tyre(i).peak_slip_x(fz, mu);
                let ap = p.tyre(i).peak_slip_y(fz, mu);
                lam_max = lam_max.max((r[ck] / kp).hypot(r[ca] / ap));
            }
            let reported = s[sc]["controlled"]["wheels"][i]["max_radius"]
                .as_f64()
                .unwrap();
            assert!(lam_max <= 1.0, "{sc} {w}: recomputed max λ {lam_max}");
            assert!(
                (lam_max - reported).abs() < 2e-3 * reported.max(1.0),
                "{sc} {w}: recomputed {lam_max} vs reported {reported}"
            );
        }
    }
}

#[test]
fn chapter7_writes_its_traces_and_figures() {
    let out = quick_run();

    // artifacts
    for name in [
        "s1_controlled.csv",
        "s2_uncontrolled.csv",
        "s1_yaw_sideslip.png",
        "s2_trajectory.svg",
        "wheel_smc.png",
        "s1_slips.png",
        "s2_slip_plane.png",
        "s2_torques.png",
    ] {
        assert!(out.files.iter().any(|f| f.name == name), "missing {name}");
    }
    let csv = out
        .files
        .iter()
        .find(|f| f.name == "s1_controlled.csv")
        .unwrap();
    let header = String::from_utf8_lossy(&csv.bytes)
        .lines()
        .next()
        .unwrap_or_default()
        .to_string();
    assert!(
        header.starts_with("t_s,")
            && header.contains("r_ref_radps")
            && header.contains("mz_cmd_nm")
    );
}

#[test]
fn design_bounds_hold_on_a_dense_frequency_sweep_of_the_exact_plants() {
    // Independent of the Hamiltonian H∞ computation: max σ̄ over a dense
    // log grid, for the exact bilinear plants at a few speeds.
    let data = DesignData::default();
    let (_, d) = ch7::design(&data, 21).unwrap();
    let c = data.plant().c;
    let w = logspace(-2.0, 3.0, 2000);
    for &v in &[5.0, 12.0, 27.78, 35.0] {
        let k = d.gain(&[v]).unwrap();
        for &(nc, nm) in &[
            (-1.0, -1.0),
            (-1.0, 1.0),
            (1.0, -1.0),
            (1.0, 1.0),
            (0.0, 0.0),
        ] {
            let (a, b1, b2) = exact_plant(&data, v, nc, nm);
            let acl = &a + &b1 * &k;
            let td = StateSpace::new(
                acl.clone(),
                faer::Mat::identity(2, 2),
                c.clone(),
                faer::Mat::zeros(2, 2),
            )
            .unwrap();
            let tw = StateSpace::new(acl, b2, c.clone(), faer::Mat::zeros(2, 1)).unwrap();
            for (sys, bound) in [(&td, d.gamma1), (&tw, d.gamma2)] {
                let peak = sys.sigma_sweep(&w).unwrap().into_iter().fold(0.0, f64::max);
                assert!(
                    peak <= bound,
                    "v {v}, N ({nc}, {nm}): sweep {peak} > γ {bound}"
                );
            }
        }
    }
}

/// Quarter car at low speed with the 10 ms motor lag and the tyre's
/// longitudinal relaxation, the observer (7.53) and the law (7.61) at
/// 1 kHz from `lpvev-rt`: returns the standard deviation of the actual
/// torque over 0.5–1.5 s while tracking a constant 150 N on μ = 0.2 at
/// 5 m/s and half the static rear load (the least damped point of the
/// chapter's scan).
/// A nonlinear, discrete-time confirmation of the linearised layer-loop
/// analysis of the chapter (not the same model: Magic-Formula force,
/// sampled controller, exact observer discretisation).
fn quarter_car_torque_std(phi: f64) -> f64 {
    use lpvev_rt::wheel_force::{ForceObserver, SlidingModeTorque};
    let p = lpvev_vehicle::presets::fwia_ch7().with_mass_scaled(1.2);
    let (iw, rt, tau_m) = (p.iw, p.re, p.motor.tau);
    let tyre = p.tyre(2).clone();
    let (fz, mu, mq, sigma) = (0.5 * p.fz_static_rear(), 0.2, p.m / 4.0, tyre.sigma_kappa);
    let smc = SlidingModeTorque {
        rt,
        k: 1.0,
        l_gain: 100.0,
        phi,
        t_min: p.motor.t_min,
        t_max: p.motor.t_max,
        omega_guard: 0.5,
    };
    let mut obs = ForceObserver::new(iw, rt, 1.0, 100.0, 1e-3).unwrap();
    // state: ω, v, κ_t (relaxed slip), T (actual torque)
    let v0 = 5.0;
    let mut s = [v0 / rt, v0, 0.0, 0.0];
    obs.reset(s[0]);
    let rhs = |s: [f64; 4], u: f64| {
        let f = tyre.fx_pure(s[2], fz, mu);
        [
            (s[3] - f * rt) / iw,
            f / mq,
            ((s[0] * rt - s[1]) - s[1].abs() * s[2]) / sigma,
            (u - s[3]) / tau_m,
        ]
    };
    let mut torques = Vec::new();
    for n in 0..1500 {
        let f_hat = obs.estimate(s[0]);
        let u = smc.command(f_hat, 150.0, s[0]).unwrap();
        obs.propagate(s[0], u).unwrap();
        let h = 1e-4;
        for _ in 0..10 {
            let k1 = rhs(s, u);
            let a =
                |k: &[f64; 4], c: f64| std::array::from_fn::<f64, 4, _>(|j| s[j] + c * h * k[j]);
            let k2 = rhs(a(&k1, 0.5), u);
            let k3 = rhs(a(&k2, 0.5), u);
            let k4 = rhs(a(&k3, 1.0), u);
            for j in 0..4 {
                s[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
        if n >= 500 {
            torques.push(s[3]);
        }
    }
    let mean = torques.iter().sum::<f64>() / torques.len() as f64;
    (torques.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / torques.len() as f64).sqrt()
}

#[test]
fn boundary_layer_of_the_spec_oscillates_at_low_speed_and_the_chosen_one_does_not() {
    let spec = quarter_car_torque_std(100.0);
    let chosen = quarter_car_torque_std(lpvev_apps::ch7::controller::LowerLevel::default().phi);
    eprintln!("torque std: Φ = 100 N {spec:.2} N·m, chosen {chosen:.3} N·m");
    assert!(spec > 5.0, "Φ = 100 N: torque std {spec}");
    assert!(
        chosen < 0.1 * spec,
        "chosen Φ: torque std {chosen} vs {spec}"
    );
}

#[test]
fn a_force_bound_radius_outside_the_circle_is_rejected_by_name() {
    use lpvev_apps::ch7::controller::{LateralController, LowerLevel};
    let data = DesignData::default();
    let p = lpvev_vehicle::presets::fwia_ch7();
    let gains = [[1000.0, -5000.0]; 4];
    for eta in [1.5, 0.0, f64::NAN] {
        let lower = LowerLevel {
            force_bounds: Some(eta),
            ..LowerLevel::default()
        };
        match LateralController::new(&data, &p, 0.6, &gains, lower) {
            Err(e) => assert!(e.to_string().contains("force_bounds"), "{e}"),
            Ok(_) => panic!("η = {eta} accepted"),
        }
    }
    assert!(LateralController::new(&data, &p, 0.6, &gains, LowerLevel::default()).is_ok());
}
