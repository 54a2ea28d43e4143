//! Chapter 7 end to end: the certified design, the allocation and wheel
//! checks, and the book's comparative claims on S1 and S2, re-asserted
//! from the summary numbers; plus an independent frequency-sweep check of
//! the design's H∞ bounds.

use lpvev_apps::ch7::{self, exact_plant, model::DesignData};
use lpvev_apps::RunOptions;
use lpvev_lpv::lti::logspace;
use lpvev_lpv::StateSpace;

fn num(v: &serde_json::Value, path: &str) -> f64 {
    let mut x = v;
    for k in path.split('.') {
        x = &x[k];
    }
    x.as_f64()
        .unwrap_or_else(|| panic!("summary key {path} missing or not a number: {x}"))
}

#[test]
fn chapter7_quick_run_passes_and_supports_the_claims() {
    let t = std::time::Instant::now();
    let out = ch7::run(&RunOptions { quick: true }).expect("chapter 7 runs");
    eprintln!("ch7 run in {:?}", t.elapsed());
    for c in &out.checks {
        eprintln!(
            "{} {}: {}",
            if c.passed { "ok  " } else { "FAIL" },
            c.name,
            c.detail
        );
    }
    assert!(out.passed());
    let s = &out.summary;

    // design: γ₁ prescribed at 1.5 γ₁*, both bounds certified, input bound met
    let g1s = num(s, "design.gamma1_star");
    assert!((num(s, "design.gamma1") / g1s - 1.5).abs() < 1e-12);
    assert!(num(s, "design.worst_hinf_d") <= num(s, "design.gamma1"));
    assert!(num(s, "design.worst_hinf_w") <= num(s, "design.gamma2"));
    assert!(num(s, "design.input_peak_nm") <= 3000.0 * (1.0 + 1e-6));
    assert!(num(s, "input_bound.boundary_max_u_ratio") <= 1.0 + 1e-9);
    assert!(num(s, "allocation.qp_max_rel_error") < 1e-9);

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

    // artifacts
    for name in [
        "s1_controlled.csv",
        "s2_uncontrolled.csv",
        "s1_yaw_sideslip.png",
        "s2_trajectory.svg",
        "wheel_smc.png",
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
