//! The body of [`super::run`]: checks, CSV traces, figures, markdown and
//! the summary of the chapter.

use lpvev_rt::allocation::{
    allocate, allocate_bounded, feasible_demand, load_fractions, AllocationParams, Allocator,
};
use lpvev_vehicle::log::Trace;
use lpvev_vehicle::manoeuvre::Manoeuvre;
use lpvev_vehicle::presets;
use lpvev_vehicle::VehicleParams;
use rand::{Rng, SeedableRng};
use serde_json::json;

use super::controller::{LateralController, LowerLevel};
use super::model::DesignData;
use super::scenarios::{self, column, Metrics, WHEELS};
use super::{allocation_check, wheel, PROTOTYPE_GAMMA1_STAR, PROTOTYPE_GAMMA2};
use crate::plot::{Figure, Panel, Series};
use crate::{AppError, ChapterOutput, RunOptions};

const CTL: usize = 0;
const UNC: usize = 1;
const REF: usize = 2;
/// The boundary layer of spec A7-20 \[N\].
const SPEC_PHI: f64 = 100.0;

pub(super) fn run(opts: &RunOptions) -> Result<ChapterOutput, AppError> {
    let mut out = ChapterOutput::new(
        "ch7",
        "LPV lateral control of a four-wheel-independently-actuated EV with input constraint and control allocation",
    );
    let data = DesignData::default();
    let grid = if opts.quick { 41 } else { 101 };

    // ---- higher level -------------------------------------------------
    let (g1_star, des) = super::design(&data, grid)?;
    let gains = super::gain_array(&des);
    out.check(
        "design_lmi_certificate",
        des.lmi.holds() && des.lmi_margin() > 0.0,
        format!(
            "{} LMIs, tightest strict margin {:.3e}",
            des.lmi.entries.len(),
            des.lmi_margin()
        ),
    );
    out.check(
        "design_hinf_d_bound",
        des.grid_d.holds() && des.grid_d.worst_hinf <= des.gamma1,
        format!(
            "27 corner plants × {} frozen loops: worst ‖T_dz‖∞ = {:.4} ≤ γ₁ = {:.4}, worst abscissa {:.3}",
            des.grid_d.points.len() / 27,
            des.grid_d.worst_hinf,
            des.gamma1,
            des.grid_d.worst_abscissa
        ),
    );
    out.check(
        "design_hinf_w_bound",
        des.grid_w.holds() && des.grid_w.worst_hinf <= des.gamma2,
        format!(
            "worst ‖T_wz‖∞ = {:.4} ≤ γ₂ = {:.4}",
            des.grid_w.worst_hinf, des.gamma2
        ),
    );
    out.check(
        "design_input_bound_on_ellipsoid",
        des.input_peak <= data.u_max * (1.0 + 1e-6),
        format!(
            "max √(ζ K Q Kᵀ) = {:.2} N·m ≤ u_max = {} N·m",
            des.input_peak, data.u_max
        ),
    );
    let (ex_abs, ex_hd, ex_hw) =
        super::exact_family_check(&data, &des, if opts.quick { 16 } else { 61 })?;
    out.check(
        "design_exact_plant_family",
        ex_abs < 0.0 && ex_hd <= des.gamma1 && ex_hw <= des.gamma2,
        format!(
            "exact bilinear plants: worst Re λ = {ex_abs:.3} 1/s, ‖T_dz‖∞ ≤ {ex_hd:.4}, ‖T_wz‖∞ ≤ {ex_hw:.4}"
        ),
    );
    let rel1 = g1_star / PROTOTYPE_GAMMA1_STAR - 1.0;
    let rel2 = des.gamma2 / PROTOTYPE_GAMMA2 - 1.0;
    out.check(
        "design_gammas_match_prototype",
        rel1.abs() < 0.02 && rel2.abs() < 0.02,
        format!(
            "γ₁* = {g1_star:.4} (prototype {PROTOTYPE_GAMMA1_STAR}, {:+.2} %), γ₂ = {:.4} (prototype {PROTOTYPE_GAMMA2}, {:+.2} %)",
            100.0 * rel1,
            des.gamma2,
            100.0 * rel2
        ),
    );
    let ib = super::input_bound_simulation(&data, &des)?;
    out.check(
        "input_bound_linear_simulation",
        ib.disturbance_max_u_ratio <= 1.0
            && ib.boundary_max_u_ratio <= 1.0 + 1e-9
            && ib.disturbance_max_v_over_zeta <= 1.0
            && ib.boundary_max_v_over_zeta <= 1.0 + 1e-9,
        format!(
            "{} runs: energy-bounded disturbances max |u|/u_max = {:.3e}, ξᵀPξ/ζ ≤ {:.3e}; from the ellipsoid boundary max |u|/u_max = {:.4}, ξᵀPξ/ζ ≤ {:.6}",
            ib.runs,
            ib.disturbance_max_u_ratio,
            ib.disturbance_max_v_over_zeta,
            ib.boundary_max_u_ratio,
            ib.boundary_max_v_over_zeta
        ),
    );

    // ---- allocation ---------------------------------------------------
    let ap = AllocationParams::new(
        data.ls,
        data.lf,
        data.lr,
        data.h_cg,
        [0.0768; 4],
        [0.359, 0.359, 0.319, 0.319],
    );
    let cases = if opts.quick { 300 } else { 1000 };
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let mut qp_err = 0.0f64;
    for _ in 0..cases {
        let f_d = rng.gen_range(-6000.0..3000.0);
        let m_z = rng.gen_range(-3000.0..3000.0);
        let c = load_fractions(&ap, rng.gen_range(-6.0..4.0), rng.gen_range(-6.0..6.0))
            .map_err(|e| AppError::Other(format!("load fractions: {e}")))?;
        let w: [f64; 4] = std::array::from_fn(|_| ap.w0 / rng.gen_range(0.05f64..1.0).powi(2));
        let cf = allocate(&ap, f_d, m_z, &c, &w)
            .map_err(|e| AppError::Other(format!("allocation: {e}")))?;
        let qp = allocation_check::minimise(&ap, f_d, m_z, &c, &w);
        let diff = (0..4).map(|i| (cf[i] - qp[i]).powi(2)).sum::<f64>().sqrt();
        let norm = qp.iter().map(|x| x * x).sum::<f64>().sqrt().max(1.0);
        qp_err = qp_err.max(diff / norm);
    }
    out.check(
        "allocation_equals_qp_minimiser",
        qp_err < 1e-9,
        format!("{cases} random cases: max ‖F_(7.48) − F_QP‖/‖F_QP‖ = {qp_err:.2e} (QP by finite-difference Newton on (7.44))"),
    );
    let w1 = [ap.w0; 4];
    let f709 = allocate(&ap, -4000.0, 1500.0, &[0.25; 4], &w1)
        .map_err(|e| AppError::Other(e.to_string()))?;
    let sum709: f64 = f709.iter().sum();
    let mz709 = data.ls * (-f709[0] + f709[1] - f709[2] + f709[3]);
    out.check(
        "allocation_meets_demands",
        (sum709 + 4000.0).abs() < 0.03 * 4000.0 && (mz709 - 1500.0).abs() < 0.03 * 1500.0,
        format!("F_D = −4000 N, M_z = 1500 N·m, ψ = 1: Σ F_x = {sum709:.1} N, M_z = {mz709:.1} N·m (spec prototype −3990, 1466)"),
    );
    let c710 = [0.27, 0.23, 0.27, 0.23];
    let mut fx3 = Vec::new();
    let mut sums = Vec::new();
    let mut f710_02 = [0.0; 4];
    for k in 0..=19 {
        let psi3 = 1.0 - 0.05 * k as f64;
        let mut w = [ap.w0; 4];
        w[2] = ap.w0 / (psi3 * psi3);
        let f = allocate(&ap, -4000.0, 1500.0, &c710, &w)
            .map_err(|e| AppError::Other(e.to_string()))?;
        if (psi3 - 0.2).abs() < 1e-9 {
            f710_02 = f;
        }
        fx3.push(f[2]);
        sums.push(f.iter().sum::<f64>());
    }
    let monotone = fx3.windows(2).all(|p| p[1].abs() <= p[0].abs());
    // ψ₃ ≥ 0.2 (the first 17 points); at the floor the sum drifts further.
    let sum_ok = sums[..17]
        .iter()
        .all(|s| (s + 4000.0).abs() < 0.02 * 4000.0);
    out.check(
        "allocation_slip_circle_moves_force",
        monotone && sum_ok,
        format!(
            "ψ₃: 1 → 0.05: |F_x3| {:.0} → {:.0} N monotone = {monotone}, Σ F_x within 2 % for ψ₃ ≥ 0.2 = {sum_ok} (at ψ₃ = 0.05: {:.0} N); at ψ₃ = 0.2: F_x1 = {:.0}, F_x3 = {:.0}, Σ = {:.0} N (prototype −2185, −687, −3950)",
            fx3[0].abs(),
            fx3[fx3.len() - 1].abs(),
            sums[sums.len() - 1],
            f710_02[0],
            f710_02[2],
            f710_02.iter().sum::<f64>()
        ),
    );

    // bounded allocation (addition): the exact box minimiser vs FISTA
    let mut box_err = 0.0f64;
    let mut demand_ok = true;
    let box_cases = if opts.quick { 60 } else { 300 };
    for _ in 0..box_cases {
        let f_d = rng.gen_range(-6000.0..3000.0);
        let m_z = rng.gen_range(-3000.0..3000.0);
        let c = load_fractions(&ap, rng.gen_range(-6.0..4.0), rng.gen_range(-6.0..6.0))
            .map_err(|e| AppError::Other(format!("load fractions: {e}")))?;
        let w: [f64; 4] = std::array::from_fn(|_| ap.w0 / rng.gen_range(0.05f64..1.0).powi(2));
        let lo: [f64; 4] = std::array::from_fn(|_| -rng.gen_range(0.0..1500.0));
        let hi: [f64; 4] = std::array::from_fn(|_| rng.gen_range(0.0..800.0));
        let (fd2, mz2) = feasible_demand(&ap, f_d, m_z, &lo, &hi)
            .map_err(|e| AppError::Other(format!("feasible demand: {e}")))?;
        // the limited demand is met exactly by some forces in the box
        let d = mz2 / ap.ls;
        let (sr, sl) = (0.5 * (fd2 + d), 0.5 * (fd2 - d));
        let tol = 1e-9 * (1.0 + f_d.abs() + m_z.abs());
        demand_ok &= sl >= lo[0] + lo[2] - tol
            && sl <= hi[0] + hi[2] + tol
            && sr >= lo[1] + lo[3] - tol
            && sr <= hi[1] + hi[3] + tol;
        let x = allocate_bounded(&ap, fd2, mz2, &c, &w, &lo, &hi)
            .map_err(|e| AppError::Other(format!("bounded allocation: {e}")))?;
        let y = allocation_check::minimise_box(&ap, fd2, mz2, &c, &w, &lo, &hi);
        let diff = (0..4).map(|i| (x[i] - y[i]).powi(2)).sum::<f64>().sqrt();
        let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt().max(1.0);
        box_err = box_err.max(diff / norm);
    }
    out.check(
        "bounded_allocation_equals_box_minimiser",
        box_err < 1e-6 && demand_ok,
        format!("{box_cases} random cases with random boxes: limited demands reachable in the box = {demand_ok}; max ‖F_box − F_FISTA‖/‖F_FISTA‖ = {box_err:.2e} (projected accelerated gradient on (7.44), 20 000 iterations)"),
    );

    // ---- wheel level --------------------------------------------------
    let p_veh = presets::fwia_ch7().with_mass_scaled(1.2);
    let lower = LowerLevel::default();
    let hold = wheel::run(&p_veh, &lower, 0.6, 20.0, 5000.0)?;
    let viol = wheel::run(&p_veh, &lower, 0.6, 20.0, 60000.0)?;
    let reached = hold
        .reach_s
        .is_some_and(|t| t <= hold.predicted_reach_s + 2e-3);
    out.check(
        "smc_conditions_imply_convergence",
        hold.design_margin_n_per_s > 0.0
            && hold.max_omega_dot_in_layer <= wheel::OMEGA_DOT_BOUND
            && hold.min_margin_in_layer_n_per_s > 0.0
            && reached
            && hold.max_sigma_after_reach_n <= 1.05 * lower.phi,
        format!(
            "ramps 5 kN/s: η = (ϑ/R)(L − IΩ) − max|Ḟ_x0| = {:.0} N/s > 0 (Ω = {} rad/s², max |ω̇| in the layer {:.1}); |σ| ≤ Φ at {} ≤ |σ₀|/η = {:.4} s; max |σ| afterwards {:.1} N ≤ 1.05 Φ; max |F_x − F_x0| {:.1} N",
            hold.design_margin_n_per_s,
            wheel::OMEGA_DOT_BOUND,
            hold.max_omega_dot_in_layer,
            seconds_or_never(hold.reach_s),
            hold.predicted_reach_s,
            hold.max_sigma_after_reach_n,
            hold.max_force_error_after_reach_n
        ),
    );
    out.check(
        "smc_violated_conditions_lose_tracking",
        viol.design_margin_n_per_s < 0.0 && viol.max_sigma_after_reach_n > 2.0 * lower.phi,
        format!(
            "ramps 60 kN/s: η = {:.0} N/s < 0, max |σ| after entry {:.0} N > 2Φ",
            viol.design_margin_n_per_s, viol.max_sigma_after_reach_n
        ),
    );

    // ---- boundary-layer loop (why Φ = 250 N rather than A7-20's 100 N) ---
    let (v_lo, v_hi) = data.v_range;
    let layer = wheel::scan_layer_loop(&p_veh, &lower, v_lo, v_hi)?;
    let spec_lower = LowerLevel {
        phi: SPEC_PHI,
        ..lower
    };
    let layer_spec = wheel::scan_layer_loop(&p_veh, &spec_lower, v_lo, v_hi)?;
    out.check(
        "smc_boundary_layer_loop_stable",
        layer.worst_abscissa < 0.0 && layer_spec.worst_abscissa > 0.0,
        format!(
            "linearised layer loop (wheel, tyre relaxation, 10 ms motor lag, observer, ½-period hold) over vx ∈ [{v_lo}, {v_hi}] m/s × F_z ∈ {{0.5, 1, 1.5}} F_z0: Φ = {} N worst Re λ = {:.1} 1/s, min damping {:.3} (stable); A7-20's Φ = {} N: {:+.1} 1/s (min damping {:+.3}) at {:.1} m/s, {:.0} N, {:.1} Hz (unstable)",
            layer.phi_n,
            layer.worst_abscissa,
            layer.min_damping,
            layer_spec.phi_n,
            layer_spec.worst_abscissa,
            layer_spec.min_damping,
            layer_spec.at_speed_mps,
            layer_spec.at_load_n,
            layer_spec.freq_hz
        ),
    );

    // ---- scenarios ----------------------------------------------------
    let s1 = Manoeuvre::ch7_s1(&p_veh, 20f64.to_radians());
    let s2 = Manoeuvre::ch7_s2(&p_veh, 90f64.to_radians());
    let mut summary_scen = serde_json::Map::new();
    let mut scen_metrics = Vec::new();
    let mut variant_metrics = Vec::new();
    let variants = [
        (
            "book",
            LowerLevel {
                phi: SPEC_PHI,
                force_bounds: None,
                ..lower
            },
        ),
        (
            "bounds_only",
            LowerLevel {
                phi: SPEC_PHI,
                ..lower
            },
        ),
        (
            "phi_only",
            LowerLevel {
                force_bounds: None,
                ..lower
            },
        ),
    ];
    for (key, m) in [("s1", &s1), ("s2", &s2)] {
        let lc = LateralController::new(&data, &p_veh, m.mu, &gains, lower)?;
        let peaks = lc.peak_slips();
        let (tc, spin_c) = scenarios::simulate(&data, &p_veh, m, Some(&gains), lower)?;
        let (tu, spin_u) = scenarios::simulate(&data, &p_veh, m, None, lower)?;
        let (rr_c, _) = scenarios::metrics(&data, &p_veh, &tc, m.mu, spin_c, None)?;
        let path = scenarios::desired_path(&column(&tc, "t_s")?, &column(&tc, "vx_mps")?, &rr_c);
        let (_, mc) = scenarios::metrics(&data, &p_veh, &tc, m.mu, spin_c, Some(&path))?;
        let (rr_u, mu_) = scenarios::metrics(&data, &p_veh, &tu, m.mu, spin_u, Some(&path))?;
        let mut vmap = serde_json::Map::new();
        let mut vm = Vec::new();
        let mut book_trace = None;
        for (vname, vl) in variants {
            let (tv, spin_v) = scenarios::simulate(&data, &p_veh, m, Some(&gains), vl)?;
            let (_, mv) = scenarios::metrics(&data, &p_veh, &tv, m.mu, spin_v, None)?;
            vmap.insert(
                vname.into(),
                json!({
                    "phi_n": vl.phi,
                    "force_bounds": vl.force_bounds,
                    "max_slip_circle": mv.max_slip_circle,
                    "rms_yaw_error_radps": mv.rms_yaw_error_radps,
                    "max_abs_beta_rad": mv.max_abs_beta_rad,
                    "torque_hf_rms_nm": mv.torque_hf_rms_nm,
                    "torque_hf_freq_hz": mv.torque_hf_freq_hz,
                    "spin_time_s": mv.spin_time_s,
                }),
            );
            if vname == "book" {
                book_trace = Some(tv);
            }
            vm.push((vname, mv));
        }
        add_csv(&mut out, &format!("{key}_controlled.csv"), &tc, &rr_c, true)?;
        add_csv(
            &mut out,
            &format!("{key}_uncontrolled.csv"),
            &tu,
            &rr_u,
            false,
        )?;
        let book_trace =
            book_trace.ok_or_else(|| AppError::Other("book variant not run".into()))?;
        figures(
            &mut out,
            key,
            &p_veh,
            m.mu,
            &tc,
            &tu,
            &book_trace,
            &rr_c,
            &path,
        )?;
        summary_scen.insert(
            key.into(),
            json!({
                "controlled": mc,
                "uncontrolled": mu_,
                "peak_slips": { "kappa": peaks.0, "alpha_rad": peaks.1 },
                "variants": vmap,
            }),
        );
        scen_metrics.push((mc, mu_));
        variant_metrics.push(vm);
    }
    let (s1c, s1u) = &scen_metrics[0];
    let (s2c, s2u) = &scen_metrics[1];
    out.check(
        "s1_uncontrolled_spins",
        s1u.spin_time_s.is_some_and(|t| t < 4.0),
        format!(
            "uncontrolled: |β| > 0.5 rad at {}, max |β| = {:.2} rad, run stopped (|β| > 1) = {}",
            seconds_or_never(s1u.spin_time_s),
            s1u.max_abs_beta_rad,
            s1u.spun_out
        ),
    );
    out.check(
        "s1_controlled_stable",
        s1c.spin_time_s.is_none() && s1c.max_abs_beta_rad < 0.1,
        format!(
            "controlled: max |β| = {:.3} rad < 0.1, no spin",
            s1c.max_abs_beta_rad
        ),
    );
    out.check(
        "s1_controlled_tracks_yaw_rate",
        s1c.max_abs_yaw_error_radps < 0.5 * s1u.max_abs_yaw_error_radps
            && s1c.rms_yaw_error_radps < 0.5 * s1u.rms_yaw_error_radps,
        format!(
            "max |r − r_r|: controlled {:.3} vs uncontrolled {:.3} rad/s; RMS {:.4} vs {:.4} rad/s (uncontrolled until its spin stop at {:.2} s)",
            s1c.max_abs_yaw_error_radps, s1u.max_abs_yaw_error_radps, s1c.rms_yaw_error_radps, s1u.rms_yaw_error_radps, s1u.t_end_s
        ),
    );
    out.check(
        "s2_controlled_beta_near_zero",
        s2c.max_abs_beta_rad < 0.06,
        format!(
            "controlled max |β| = {:.3} rad < 0.06",
            s2c.max_abs_beta_rad
        ),
    );
    out.check(
        "s2_uncontrolled_understeers",
        s2u.rms_yaw_error_radps > 1.5 * s2c.rms_yaw_error_radps
            && s2u.mean_yaw_deficit_radps > 0.0
            && s2u.mean_yaw_deficit_radps > 2.0 * s2c.mean_yaw_deficit_radps.abs()
            && s2u.max_abs_beta_rad < 0.06
            && s2u.max_path_deviation_m > 5.0 * s2c.max_path_deviation_m,
        format!(
            "RMS(r − r_r): uncontrolled {:.4} vs controlled {:.4} rad/s; mean yaw-rate deficit (understeer > 0) {:.4} vs {:.4} rad/s; β stays small uncontrolled ({:.3} rad < 0.06); the radius grows: distance to the desired path {:.2} vs {:.2} m",
            s2u.rms_yaw_error_radps, s2c.rms_yaw_error_radps, s2u.mean_yaw_deficit_radps, s2c.mean_yaw_deficit_radps, s2u.max_abs_beta_rad,
            s2u.max_path_deviation_m, s2c.max_path_deviation_m
        ),
    );
    out.check(
        "s2_controlled_ends_slower",
        s2c.final_vx_mps < s2u.final_vx_mps,
        format!(
            "final speed: controlled {:.2} vs uncontrolled {:.2} m/s",
            s2c.final_vx_mps, s2u.final_vx_mps
        ),
    );
    for (key, c, u) in [("s1", s1c, s1u), ("s2", s2c, s2u)] {
        let per_wheel: Vec<String> = WHEELS
            .iter()
            .zip(&c.wheels)
            .map(|(w, s)| {
                format!(
                    "{} λ {:.3} (|κ|/κᵖ {:.3}, |α|/αᵖ {:.3})",
                    w.to_uppercase(),
                    s.max_radius,
                    s.max_kappa_ratio,
                    s.max_alpha_ratio
                )
            })
            .collect();
        out.check(
            format!("{key}_controlled_slips_in_stable_region"),
            c.wheels.iter().all(|w| w.max_radius <= 1.0) && u.max_slip_circle > 1.0,
            format!(
                "λ = √((κ/κ^peak)² + (α/α^peak)²) ≤ 1 on every wheel while vx > 2 m/s (peaks of the Magic-Formula curves at each sample's load, by scan): controlled {}; uncontrolled max λ = {:.2} (outside for {:.2} s)",
                per_wheel.join(", "),
                u.max_slip_circle,
                u.wheels.iter().fold(0.0f64, |m, w| m.max(w.time_outside_s))
            ),
        );
    }
    let book_osc: Vec<f64> = variant_metrics
        .iter()
        .map(|vm| vm[0].1.torque_hf_rms_nm)
        .collect();
    let book_circle: Vec<f64> = variant_metrics
        .iter()
        .map(|vm| vm[0].1.max_slip_circle)
        .collect();
    out.check(
        "motor_torque_oscillation_removed",
        s1c.torque_hf_rms_nm < 0.2 * book_osc[0] && s2c.torque_hf_rms_nm < 0.2 * book_osc[1],
        format!(
            "high-pass RMS of the motor torques (worst wheel, > ≈ 9 Hz): S1 {:.1} N·m vs {:.1} N·m at {:.1} Hz with the book's stack (unbounded (7.48), Φ = {SPEC_PHI} N; max λ {:.2}); S2 {:.1} vs {:.1} N·m at {:.1} Hz (max λ {:.2})",
            s1c.torque_hf_rms_nm,
            book_osc[0],
            variant_metrics[0][0].1.torque_hf_freq_hz,
            book_circle[0],
            s2c.torque_hf_rms_nm,
            book_osc[1],
            variant_metrics[1][0].1.torque_hf_freq_hz,
            book_circle[1]
        ),
    );

    // ---- sensitivity amplitudes of spec §5.4/§5.5 --------------------
    let mut sens = serde_json::Map::new();
    let mut sens_ok = true;
    let mut sens_text = Vec::new();
    for (key, m) in [
        ("s1_30deg", Manoeuvre::ch7_s1(&p_veh, 30f64.to_radians())),
        ("s2_60deg", Manoeuvre::ch7_s2(&p_veh, 60f64.to_radians())),
    ] {
        let (tc, spin_c) = scenarios::simulate(&data, &p_veh, &m, Some(&gains), lower)?;
        let (tu, spin_u) = scenarios::simulate(&data, &p_veh, &m, None, lower)?;
        let (_, mc) = scenarios::metrics(&data, &p_veh, &tc, m.mu, spin_c, None)?;
        let (_, mu_) = scenarios::metrics(&data, &p_veh, &tu, m.mu, spin_u, None)?;
        sens_ok &= mc.max_slip_circle <= 1.0
            && mu_.max_slip_circle > 1.0
            && mc.spin_time_s.is_none()
            && mc.max_abs_beta_rad < 0.15
            && mc.rms_yaw_error_radps < mu_.rms_yaw_error_radps;
        sens_text.push(format!(
            "{key}: max λ {:.3} vs {:.2} uncontrolled, RMS(r − r_r) {:.4} vs {:.4} rad/s, max |β| {:.3} vs {:.3} rad",
            mc.max_slip_circle,
            mu_.max_slip_circle,
            mc.rms_yaw_error_radps,
            mu_.rms_yaw_error_radps,
            mc.max_abs_beta_rad,
            mu_.max_abs_beta_rad
        ));
        let pick = |x: &Metrics| {
            json!({
                "max_slip_circle": x.max_slip_circle,
                "rms_yaw_error_radps": x.rms_yaw_error_radps,
                "max_abs_beta_rad": x.max_abs_beta_rad,
                "spin_time_s": x.spin_time_s,
            })
        };
        sens.insert(
            key.into(),
            json!({ "controlled": pick(&mc), "uncontrolled": pick(&mu_) }),
        );
    }
    out.check(
        "sensitivity_amplitudes_in_stable_region",
        sens_ok,
        format!(
            "controlled: λ ≤ 1 on every wheel, no spin, max |β| < 0.15 rad (T7-14), yaw-rate RMS below the uncontrolled car's; uncontrolled λ > 1 — {}",
            sens_text.join("; ")
        ),
    );
    summary_scen.insert("sensitivity".into(), serde_json::Value::Object(sens));

    // ---- summary and markdown -----------------------------------------
    let g: Vec<[f64; 2]> = gains.to_vec();
    let mut summary = json!({
        "design": {
            "gamma1_star": g1_star,
            "gamma1": des.gamma1,
            "gamma2": des.gamma2,
            "gains": g,
            "q": super::rows2(&des.q),
            "lmi_margin": des.lmi_margin(),
            "worst_hinf_d": des.grid_d.worst_hinf,
            "worst_hinf_w": des.grid_w.worst_hinf,
            "exact_worst_abscissa": ex_abs,
            "exact_worst_hinf_d": ex_hd,
            "exact_worst_hinf_w": ex_hw,
            "input_peak_nm": des.input_peak,
            "u_max_nm": data.u_max,
            "zeta": data.zeta,
            "prototype_gamma1_star": PROTOTYPE_GAMMA1_STAR,
            "prototype_gamma2": PROTOTYPE_GAMMA2,
        },
        "input_bound": ib,
        "allocation": {
            "qp_max_rel_error": qp_err,
            "cases": cases,
            "t709_sum_fx_n": sum709,
            "t709_mz_n": mz709,
            "t710_fx1_n": f710_02[0],
            "t710_fx3_n": f710_02[2],
            "t710_sum_fx_n": f710_02.iter().sum::<f64>(),
            "t710_sum_fx_psi005_n": sums[sums.len() - 1],
            "box_max_rel_error": box_err,
            "box_cases": box_cases,
        },
        "wheel": {
            "holds": strip_samples(&hold),
            "violated": strip_samples(&viol),
            "layer_loop": layer,
            "layer_loop_spec_phi": layer_spec,
        },
    });
    if let Some(obj) = summary.as_object_mut() {
        obj.extend(summary_scen);
    }
    out.summary = summary;
    wheel_figure(&mut out, &hold, &viol)?;
    let _ = Allocator::new(ap).map_err(|e| AppError::Other(e.to_string()))?;
    out.markdown =
        markdown(&out, g1_star, &des, &scen_metrics, &variant_metrics, &lower) + &out.markdown;
    Ok(out)
}

fn eta_text(lower: &LowerLevel) -> String {
    lower
        .force_bounds
        .map_or_else(|| "none".to_string(), |e| format!("{e}"))
}

fn strip_samples(w: &wheel::WheelRun) -> serde_json::Value {
    json!({
        "design_margin_n_per_s": w.design_margin_n_per_s,
        "max_omega_dot_in_layer": w.max_omega_dot_in_layer,
        "posterior_margin_n_per_s": w.posterior_margin_n_per_s,
        "min_margin_in_layer_n_per_s": w.min_margin_in_layer_n_per_s,
        "predicted_reach_s": w.predicted_reach_s,
        "reach_s": w.reach_s,
        "max_sigma_after_reach_n": w.max_sigma_after_reach_n,
        "max_force_error_after_reach_n": w.max_force_error_after_reach_n,
        "phi_n": w.phi_n,
    })
}

/// Formats one metric of a run for the markdown table.
type MetricCell = fn(&Metrics) -> String;

fn markdown(
    out: &ChapterOutput,
    g1_star: f64,
    des: &lpvev_lpv::synthesis::input_constrained::InputConstrainedDesign,
    scen: &[(Metrics, Metrics)],
    variants: &[Vec<(&str, Metrics)>],
    lower: &LowerLevel,
) -> String {
    let mut s = String::from("# Chapter 7 — LPV lateral control of an FWIA EV\n\n");
    s.push_str("## Higher-level design (Theorem 7.2, Lemma 7.3)\n\n");
    s.push_str(&format!(
        "γ₁* = {g1_star:.4}, prescribed γ₁ = 1.5 γ₁* = {:.4}, minimised γ₂ = {:.4}; worst frozen H∞ norms {:.4} (d → z) and {:.4} (w → z); input peak on the ellipsoid {:.1} N·m of u_max = {:.0} N·m.\n\n",
        des.gamma1, des.gamma2, des.grid_d.worst_hinf, des.grid_w.worst_hinf, des.input_peak, des.constraint.u_max
    ));
    s.push_str("| vertex (1/vx, 1/vx²) | k_β [N·m/rad] | k_r [N·m·s/rad] |\n|---|---|---|\n");
    for (i, (k, rho)) in des.gains.iter().zip(des.map.vertex_premises()).enumerate() {
        s.push_str(&format!(
            "| {} ({:.4}, {:.5}) | {:.0} | {:.0} |\n",
            i + 1,
            rho[0],
            rho[1],
            k[(0, 0)],
            k[(0, 1)]
        ));
    }
    s.push_str("\n## Scenarios (controlled vs uncontrolled, same driver inputs)\n\n");
    s.push_str("| metric | S1 ctl | S1 unc | S2 ctl | S2 unc |\n|---|---|---|---|---|\n");
    let rows: [(&str, MetricCell); 13] = [
        ("RMS(r − r_r) [rad/s]", |m| {
            format!("{:.4}", m.rms_yaw_error_radps)
        }),
        ("max \\|r − r_r\\| [rad/s]", |m| {
            format!("{:.3}", m.max_abs_yaw_error_radps)
        }),
        ("max \\|β\\| [rad]", |m| {
            format!("{:.3}", m.max_abs_beta_rad)
        }),
        ("max \\|αᵢ\\| [rad]", |m| {
            format!("{:.3}", m.max_abs_slip_angle_rad)
        }),
        ("max \\|κᵢ\\| (vx > 2 m/s)", |m| {
            format!("{:.3}", m.max_abs_slip_ratio)
        }),
        ("max λ FL / FR / RL / RR (vx > 2 m/s)", |m| {
            let w: Vec<String> = m
                .wheels
                .iter()
                .map(|w| format!("{:.2}", w.max_radius))
                .collect();
            w.join(" / ")
        }),
        ("time with some λ > 1 [s]", |m| {
            format!(
                "{:.2}",
                m.wheels.iter().fold(0.0f64, |a, w| a.max(w.time_outside_s))
            )
        }),
        ("motor-torque high-pass RMS [N·m] @ [Hz]", |m| {
            format!("{:.1} @ {:.1}", m.torque_hf_rms_nm, m.torque_hf_freq_hz)
        }),
        ("max a_sum [g]", |m| format!("{:.2}", m.max_asum_g)),
        ("share of the driver's force allocated", |m| {
            m.driver_force_ratio
                .map_or("—".into(), |r| format!("{:.0} %", 100.0 * r))
        }),
        ("spin-out (\\|β\\| > 0.5) [s]", |m| {
            m.spin_time_s.map_or("—".into(), |t| format!("{t:.2}"))
        }),
        ("final Y [m] / vx [m/s]", |m| {
            format!("{:.1} / {:.2}", m.final_y_m, m.final_vx_mps)
        }),
        ("max distance to desired path [m]", |m| {
            format!("{:.2}", m.max_path_deviation_m)
        }),
    ];
    for (name, f) in rows {
        s.push_str(&format!(
            "| {name} | {} | {} | {} | {} |\n",
            f(&scen[0].0),
            f(&scen[0].1),
            f(&scen[1].0),
            f(&scen[1].1)
        ));
    }
    s.push_str(&format!("\nS1: without control the rear wheels lock under the equal brake split and the car spins; the controlled car keeps β small and follows the desired yaw rate. S2: on μ = 0.2 the uncontrolled car understeers (large yaw-rate error, small β) and its driven inner wheels spin up; the controlled car tracks the friction-limited reference, keeps β near zero and ends slower because the bounded allocation cuts the driving force to what the tyres give inside the slip circle. Stable region: λ = √((κ/κ^peak)² + (α/α^peak)²) ≤ 1 with the peaks of each tyre's Magic-Formula curves at its load; the controlled wheels stay inside in both scenarios (force bounds at λ = η = {}), the uncontrolled ones do not.\n\n", eta_text(lower)));
    s.push_str("### Lower-level variants (controlled, same design)\n\n| stack | S1 max λ | S1 RMS(r − r_r) | S1 torque HF RMS [N·m] | S2 max λ | S2 RMS(r − r_r) | S2 torque HF RMS [N·m] |\n|---|---|---|---|---|---|---|\n");
    let mut all: Vec<(String, &Metrics, &Metrics)> = vec![(
        format!(
            "this stack: bounds η = {}, Φ = {} N",
            eta_text(lower),
            lower.phi
        ),
        &scen[0].0,
        &scen[1].0,
    )];
    let names = [
        ("book", "book: unbounded (7.48), Φ = 100 N"),
        ("bounds_only", "bounds, Φ = 100 N"),
        ("phi_only", "unbounded (7.48), Φ = 250 N"),
    ];
    for (k, (name, _)) in variants[0].iter().enumerate() {
        let label = names
            .iter()
            .find(|(n, _)| n == name)
            .map_or(name.to_string(), |(_, l)| l.to_string());
        all.push((label, &variants[0][k].1, &variants[1][k].1));
    }
    for (label, a, b) in all {
        s.push_str(&format!(
            "| {label} | {:.2} | {:.4} | {:.1} | {:.2} | {:.4} | {:.1} |\n",
            a.max_slip_circle,
            a.rms_yaw_error_radps,
            a.torque_hf_rms_nm,
            b.max_slip_circle,
            b.rms_yaw_error_radps,
            b.torque_hf_rms_nm
        ));
    }
    s.push_str("\nThe book's allocation keeps asking saturated tyres for the driver's force, so the wheels pass their peak slip and the slip weights switch in a relay cycle; with Φ = 100 N the linearised boundary-layer loop is also unstable below ≈ 5.5 m/s and barely damped below 8 m/s (S2 runs at 5–8.5 m/s). Both cause the motor-torque oscillation; the bounds keep the slips inside, Φ = 250 N stabilises the layer loop.\n\n## Checks\n\n");
    s.push_str(&out.checks_markdown());
    s
}

/// Writes a scenario trace with the documented columns.
fn add_csv(
    out: &mut ChapterOutput,
    name: &str,
    tr: &Trace,
    r_ref: &[f64],
    controlled: bool,
) -> Result<(), AppError> {
    let mut names: Vec<String> = [
        "t_s",
        "x_m",
        "y_m",
        "psi_rad",
        "vx_mps",
        "r_radps",
        "beta_rad",
        "ax_mps2",
        "ay_mps2",
        "asum_g",
        "delta_sw_rad",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for w in WHEELS {
        for q in ["kappa_{}", "alpha_{}_rad", "fx_{}_n", "fz_{}_n", "tm_{}_nm"] {
            names.push(q.replace("{}", w));
        }
    }
    if controlled {
        names.push("mz_cmd_nm".into());
        names.push("fd_driver_n".into());
        names.push("fd_alloc_n".into());
        names.push("mz_alloc_nm".into());
        for w in WHEELS {
            for q in [
                "fx0_{}_n",
                "fx_hat_{}_n",
                "psi_{}",
                "um_{}_nm",
                "fx_lo_{}_n",
                "fx_hi_{}_n",
            ] {
                names.push(q.replace("{}", w));
            }
        }
    }
    let mut cols: Vec<(String, Vec<f64>)> = Vec::new();
    for n in &names {
        cols.push((n.clone(), column(tr, n)?));
    }
    cols.insert(6, ("r_ref_radps".into(), r_ref.to_vec()));
    let fx: Vec<Vec<f64>> = WHEELS
        .iter()
        .map(|w| column(tr, &format!("fx_{w}_n")))
        .collect::<Result<_, _>>()?;
    let ls = DesignData::default().ls;
    let mz_ach: Vec<f64> = (0..fx[0].len())
        .map(|k| ls * (-fx[0][k] + fx[1][k] - fx[2][k] + fx[3][k]))
        .collect();
    cols.push(("mz_tyres_nm".into(), mz_ach));
    let refs: Vec<(&str, &[f64])> = cols
        .iter()
        .map(|(n, v)| (n.as_str(), v.as_slice()))
        .collect();
    out.add_csv(name, &refs)
}

fn series(label: &str, t: &[f64], y: &[f64], colour: usize) -> Series {
    Series::trace(label, t, y).colour(colour)
}

#[allow(clippy::too_many_arguments)]
fn figures(
    out: &mut ChapterOutput,
    key: &str,
    params: &VehicleParams,
    mu: f64,
    tc: &Trace,
    tu: &Trace,
    book: &Trace,
    rr_c: &[f64],
    path: &(Vec<f64>, Vec<f64>),
) -> Result<(), AppError> {
    let name = if key == "s1" {
        "S1 lane change with braking, μ = 0.6"
    } else {
        "S2 J-turn, μ = 0.2"
    };
    let t_c = column(tc, "t_s")?;
    let t_u = column(tu, "t_s")?;
    let c = |n: &str| column(tc, n);
    let u = |n: &str| column(tu, n);
    // yaw rate and sideslip
    let fig = Figure::new(format!("{name}: yaw rate and sideslip"))
        .panel(
            Panel::new("t [s]", "r [rad/s]")
                .title("yaw rate: reference vs controlled vs uncontrolled")
                .series(
                    Series::dashed(
                        "reference r_r",
                        t_c.iter().copied().zip(rr_c.iter().copied()),
                    )
                    .colour(REF),
                )
                .series(series("controlled", &t_c, &c("r_radps")?, CTL))
                .series(series("uncontrolled", &t_u, &u("r_radps")?, UNC)),
        )
        .panel(
            Panel::new("t [s]", "β [rad]")
                .title("sideslip angle")
                .series(series("controlled", &t_c, &c("beta_rad")?, CTL))
                .series(series("uncontrolled", &t_u, &u("beta_rad")?, UNC)),
        );
    out.add_figure(&format!("{key}_yaw_sideslip"), &fig)?;
    // the stable slip region: λ(t), slips with the peaks, the slip plane
    let lam_c = scenarios::normalised_slips(params, tc, mu)?;
    let lam_u = scenarios::normalised_slips(params, tu, mu)?;
    let (kp_f, ap_f) = scenarios::peak_slips_scan(params.tyre(0), params.fz_static_front(), mu);
    let (_, ap_r) = scenarios::peak_slips_scan(params.tyre(2), params.fz_static_rear(), mu);
    let mut fig = Figure::new(format!("{name}: slips and the stable region λ ≤ 1"));
    for (run, lam, clip) in [
        ("controlled", &lam_c, None),
        ("uncontrolled (axis clipped at 3)", &lam_u, Some(3.0)),
    ] {
        let mut p = Panel::new("t [s]", "λ [-]")
            .title(format!(
                "λ = √((κ/κ^peak)² + (α/α^peak)²) per wheel, {run}, vx > 2 m/s"
            ))
            .hline(1.0, "stable-region boundary λ = 1");
        for (i, w) in WHEELS.iter().enumerate() {
            p = p.series(
                Series::line(w.to_uppercase(), lam[i].iter().map(|s| (s.0, s.1))).colour(i + 3),
            );
        }
        p = match clip {
            Some(c) => p.y_range(0.0, c),
            None => p.y_range(0.0, 1.2),
        };
        fig = fig.panel(p);
    }
    for (what, col, unit, lines) in [
        (
            "slip ratio κ",
            "kappa_{}",
            "κ [-]",
            vec![(kp_f, "±κ^peak (all wheels)")],
        ),
        (
            "slip angle α",
            "alpha_{}_rad",
            "α [rad]",
            vec![(ap_f, "±α^peak front"), (ap_r, "±α^peak rear")],
        ),
    ] {
        for (run, tr, t) in [("controlled", tc, &t_c), ("uncontrolled", tu, &t_u)] {
            let mut p = Panel::new("t [s]", unit).title(format!("{what}, {run}"));
            let (t0, t1) = (t[0], t[t.len() - 1]);
            for (j, (at, label)) in lines.iter().enumerate() {
                // both signs in one dashed series (a NaN gap between them)
                let pts = [
                    (t0, *at),
                    (t1, *at),
                    (f64::NAN, f64::NAN),
                    (t0, -*at),
                    (t1, -*at),
                ];
                p = p.series(Series::dashed(*label, pts).colour(if j == 0 { 0 } else { 7 }));
            }
            for (i, w) in WHEELS.iter().enumerate() {
                p = p.series(series(
                    &w.to_uppercase(),
                    t,
                    &column(tr, &col.replace("{}", w))?,
                    i + 3,
                ));
            }
            if run == "uncontrolled" {
                let lim = 3.0 * lines[0].0;
                p = p
                    .y_range(-lim, lim)
                    .title(format!("{what}, {run} (axis clipped at ±3 × peak)"));
            } else {
                let lim = 1.3 * lines[0].0;
                p = p.y_range(-lim, lim);
            }
            fig = fig.panel(p);
        }
    }
    out.add_figure(&format!("{key}_slips"), &fig.size(900, 230))?;
    let mut fig = Figure::new(format!(
        "{} (μ = {mu}): normalised slips, stable region = unit disc",
        key.to_uppercase()
    ));
    for (run, lam) in [("controlled", &lam_c), ("uncontrolled", &lam_u)] {
        let mut p = Panel::new("κ/κ^peak [-]", "α/α^peak [-]")
            .title(format!("{run} (vx > 2 m/s; axes clipped at ±2)"))
            .circle(0.0, 0.0, 1.0, "λ = 1")
            .equal_aspect()
            .x_range(-2.0, 2.0)
            .y_range(-2.0, 2.0);
        for (i, w) in WHEELS.iter().enumerate() {
            p = p.series(
                Series::line(w.to_uppercase(), lam[i].iter().map(|s| (s.2, s.3))).colour(i + 3),
            );
        }
        fig = fig.panel(p);
    }
    out.add_figure(&format!("{key}_slip_plane"), &fig.size(640, 560))?;
    // torques
    let mut fig = Figure::new(format!("{name}: wheel torques and yaw moment"));
    for (run, tr) in [
        ("controlled", tc),
        ("uncontrolled", tu),
        ("book's stack: unbounded (7.48), Φ = 100 N (A7-20)", book),
    ] {
        let t = column(tr, "t_s")?;
        let mut p = Panel::new("t [s]", "T [N·m]").title(format!("motor torques, {run}"));
        for (i, w) in WHEELS.iter().enumerate() {
            p = p.series(series(
                &w.to_uppercase(),
                &t,
                &column(tr, &format!("tm_{w}_nm"))?,
                i + 3,
            ));
        }
        fig = fig.panel(p);
    }
    let fx: Vec<Vec<f64>> = WHEELS
        .iter()
        .map(|w| c(&format!("fx_{w}_n")))
        .collect::<Result<_, _>>()?;
    let ls = DesignData::default().ls;
    let mz_ach: Vec<f64> = (0..fx[0].len())
        .map(|k| ls * (-fx[0][k] + fx[1][k] - fx[2][k] + fx[3][k]))
        .collect();
    fig = fig.panel(
        Panel::new("t [s]", "M_z [N·m]")
            .title("yaw moment, controlled: commanded (7.39) vs from the tyre forces")
            .series(series("commanded", &t_c, &c("mz_cmd_nm")?, CTL))
            .series(
                Series::dashed("from tyre forces", t_c.iter().copied().zip(mz_ach)).colour(REF),
            ),
    );
    out.add_figure(&format!("{key}_torques"), &fig)?;
    // trajectory and driver inputs
    let fig = Figure::new(format!("{name}: trajectories")).panel(
        Panel::new("X [m]", "Y [m]")
            .series(
                Series::dashed(
                    "desired (integrated r_r)",
                    path.0.iter().copied().zip(path.1.iter().copied()),
                )
                .colour(REF),
            )
            .series(Series::line("controlled", c("x_m")?.into_iter().zip(c("y_m")?)).colour(CTL))
            .series(Series::line("uncontrolled", u("x_m")?.into_iter().zip(u("y_m")?)).colour(UNC)),
    );
    out.add_figure(&format!("{key}_trajectory"), &fig)?;
    let deg: Vec<f64> = c("delta_sw_rad")?.iter().map(|d| d.to_degrees()).collect();
    let fig = Figure::new(format!("{name}: driver input, speed, acceleration"))
        .panel(Panel::new("t [s]", "δ_sw [deg]").series(series(
            "hand-wheel angle",
            &t_c,
            &deg,
            REF,
        )))
        .panel(
            Panel::new("t [s]", "vx [m/s]")
                .series(series("controlled", &t_c, &c("vx_mps")?, CTL))
                .series(series("uncontrolled", &t_u, &u("vx_mps")?, UNC)),
        )
        .panel(
            Panel::new("t [s]", "a_sum [g]")
                .series(series("controlled", &t_c, &c("asum_g")?, CTL))
                .series(series("uncontrolled", &t_u, &u("asum_g")?, UNC)),
        );
    out.add_figure(&format!("{key}_inputs"), &fig)
}

fn wheel_figure(
    out: &mut ChapterOutput,
    hold: &wheel::WheelRun,
    viol: &wheel::WheelRun,
) -> Result<(), AppError> {
    let mut fig =
        Figure::new("Tyre-force observer (7.53) and sliding-mode law (7.61), quarter car, μ = 0.6");
    for (title, w) in [
        ("gain conditions (7.62) hold: ramps 5 kN/s", hold),
        ("violated: ramps 60 kN/s", viol),
    ] {
        let pick = |j: usize| w.samples.iter().map(move |s| (s[0], s[j]));
        fig = fig.panel(
            Panel::new("t [s]", "F_x [N]")
                .title(title)
                .series(Series::dashed("reference F_x0", pick(1)).colour(REF))
                .series(Series::line("estimate F̂_x", pick(2)).colour(CTL))
                .series(Series::line("tyre force F_x", pick(3)).colour(UNC)),
        );
    }
    out.add_figure("wheel_smc", &fig)
}

/// `"2.610 s"`, or `"never"` for an event that did not happen.
fn seconds_or_never(t: Option<f64>) -> String {
    t.map_or_else(|| "never".to_owned(), |t| format!("{t:.3} s"))
}
