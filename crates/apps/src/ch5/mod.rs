//! Chapter 5: robust H∞ gain-scheduled dynamic output-feedback yaw control
//! by differential steering after a steering-motor failure (J-turn, double
//! lane change).
//!
//! * Design ([`model`], `lpvev_lpv::synthesis::output_feedback`): the
//!   two-state model (5.13) `x = [δ, Ω_z]`, `u = ΔM₁`, polytope in `1/vx`
//!   over `[20, 40]` m/s, 40 % cornering-stiffness uncertainty as the
//!   norm-bounded term (5.22), Theorem 5.2 with the regularisation of
//!   docs/theory/ch5.md#regularisation
//!   (pole disk `r_d = 200` rad/s; effort weight `w_u` = [`EFFORT_WEIGHT`]
//!   per kN·m, half the regularisation reference; why, with the measured
//!   numbers: docs/theory/ch5.md#results), `ε₁` line search,
//!   reconstruction (5.41) by SVD.
//!   Certificates: the Theorem 5.2 LMIs, Theorem 5.1 at the reconstructed
//!   `P`, Theorem 5.1 re-solved as an analysis SDP for the reconstructed
//!   controller (its `γ` ≤ the synthesis `γ`), and the frozen closed loops
//!   on a `vx` grid × `λ ∈ {−1, −½, 0, ½, 1}` (Hurwitz, H∞ norm ≤ `γ`).
//! * Simulation ([`sim`]): the simulator's `car_ch5` preset (Table 5.1
//!   values; steering mode D) with `SteeringFault::CompleteFailure`; the
//!   online law (5.42) runs at 1 kHz in `lpvev_rt::output_feedback` on the
//!   tracking error `Ω_z − r_r` (5.43); `ΔM₁` is realised by equal and
//!   opposite front motor forces; speed held by the rear motors.  Each
//!   manoeuvre is run controlled with `C_f, C_r` scaled by `1 + 0.4 λ`,
//!   `λ ∈ {−1, 0, 1}`, and uncontrolled (same failure) at `λ = 0`.
//! * Baseline ([`baseline`]): static yaw-rate feedback on the same
//!   actuator, its gain tuned per manoeuvre by a sweep; the claims compare
//!   the H∞ controller with it at every `λ`.
//!
//! Deviations and assumptions (docs/theory/ch5.md#corrections): the aligning moment is
//! restoring and `κ₁ = a/3` (the book's `+τ_a`, `κ₁ = l²/3` are
//! inconsistent, docs/theory/ch5.md#aligning-moment); the manoeuvres are the simulator's
//! `ch5_j_turn` (δ_h ramp to 1.5°, 20 → 30 m/s, 12 s) and
//! `ch5_double_lane_change` (1.5° sine, two cycles, 25 → 40 m/s, 10 s)
//! — the book prints only their plots; the rear motors alone hold the
//! speed, so their power limit stops the DLC ramp at ≈ 33 m/s (both
//! cars); the gyro is the bias-free σ = 5·10⁻⁴ rad/s sensor of
//! [`sim::GYRO_SIGMA`]; the steering parameters
//! are the preset's (`r_σ` = 0.04 m, `l_s` = 1.0 m, `a` = 0.07 m,
//! `J_eff` = 1.5 kg·m²), not the prototype's of docs/theory/ch5.md#checks, so `γ` differs from the
//! prototype's 0.187.
//!
//! # summary.json keys
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `design.gamma` | certified γ of Theorem 5.2 | – |
//! | `design.epsilon1` | ε₁ of the kept design | – |
//! | `design.sweep` | `[ε₁, γ or null]` of the line search | – |
//! | `design.lmi_min_margin` | smallest strict margin of the Thm 5.2 LMIs (−λmax / λmin) | – |
//! | `design.thm51_a_posteriori_worst_lambda_max` | largest λmax of Thm 5.1 at the reconstructed (P, ε₁, γ) | – |
//! | `design.thm51_p_min_eigenvalue` | λmin of the reconstructed P | – |
//! | `design.thm51_analysis_gamma` | γ of Thm 5.1 re-solved for the reconstructed controller | – |
//! | `design.grid_points` | number of frozen loops checked (vx × λ) | – |
//! | `design.grid_worst_hinf` | largest frozen H∞ norm on the grid | – |
//! | `design.grid_worst_abscissa` | largest closed-loop spectral abscissa on the grid | 1/s |
//! | `design.max_nominal_pole_modulus` | largest |pole| of the nominal frozen loops | rad/s |
//! | `design.max_pole_modulus` | largest |pole| over the grid | rad/s |
//! | `design.pole_disk_radius` | r_d of X5.2 | rad/s |
//! | `design.cond_i_minus_sr` | condition number of I − S R | – |
//! | `design.dk` | D_k | N·m/(rad/s) |
//! | `design.dc_gain` | DC gain `D_k − C_k A_k⁻¹ B_k` of the frozen controller at 40 and 20 m/s | N·m/(rad/s) |
//! | `design.kappa1_m`, `design.kappa2` | κ₁ \[m\], κ₂ \[–\] used | |
//! | `design.solve_time_s` | wall time of design + certificates | s |
//! | `<m>.<case>.rms_tracking_error_radps` | RMS of Ω_z − r_r over the run | rad/s |
//! | `<m>.<case>.peak_tracking_error_radps` | max \|Ω_z − r_r\| | rad/s |
//! | `<m>.<case>.relative_rms_tracking_error` | RMS(Ω_z − r_r)/RMS(r_r) | – |
//! | `<m>.<case>.final_relative_error` | mean \|Ω_z − r_r\|/mean \|r_r\| over the last 1 s (null when r_r ≈ 0 there: DLC) | – |
//! | `<m>.<case>.rms_delta_rad`, `peak_delta_rad` | RMS and peak of the front-wheel angle δ | rad |
//! | `<m>.<case>.corr_delta_delta_h` | correlation coefficient of δ(t) with δ_h(t) | – |
//! | `<m>.<case>.peak_force_cmd_n` | max \|ΔM₁\|/(2 l_s) commanded per front wheel | N |
//! | `<m>.<case>.peak_fx_fl_n`, `peak_fx_fr_n` | max \|F_x\| of the front tyres | N |
//! | `<m>.<case>.force_asymmetry` | max \|F_xfl + F_xfr\| / max \|F_xfr − F_xfl\| (tyre forces; the common part is the front rolling resistance; null without control) | – |
//! | `<m>.<case>.moment_realisation_error` | RMS((F_xfr − F_xfl) l_s − ΔM₁)/RMS(ΔM₁) | – |
//! | `<m>.<case>.peak_r_radps`, `peak_r_ref_radps` | peaks of Ω_z and r_r | rad/s |
//! | `<m>.<case>.final_vx_mps` | speed at the end | m/s |
//! | `<m>.static_sweep.points` | `[k, RMS(λ = −1), RMS(0), RMS(1)]` of the static-feedback sweep (null: diverged) | N·m/(rad/s), rad/s |
//! | `<m>.static_sweep.best_k`, `best_worst_rms_radps` | the gain with the least worst-case RMS error and that error | N·m/(rad/s), rad/s |
//!
//! `<m>` ∈ {`j_turn`, `double_lane_change`}; `<case>` ∈ {`controlled`
//! (λ = 0), `controlled_lambda_m1`, `controlled_lambda_p1`, `static_best`
//! (the best static gain of the sweep, λ = 0), `static_best_lambda_m1`,
//! `static_best_lambda_p1`, `uncontrolled`}.
//!
//! # summary.json keys of the certificate's tightness
//!
//! (docs/theory/ch5.md#tightness; the frozen grid is [`true_peak_grid`] of
//! the verification grid: 161 speeds × 9 values of λ in quick mode)
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `design.gamma_over_true_peak` | γ / the largest exact frozen closed-loop H∞ norm on the dense vx × λ grid | – |
//! | `design.tightness` | that record: `certified` (γ), `true_peak`, `ratio`, `how` (grid, worst loop, bounded-real LMI there) | – |
//! | `design.analysis_gamma_over_true_peak`, `design.analysis_tightness` | the same for the γ of Theorem 5.1 re-solved for the controller | – |

pub mod baseline;
mod figures;
mod metrics;
pub mod model;
pub mod sim;

use std::time::Instant;

use lpvev_lpv::analysis::Tightness;
use lpvev_lpv::synthesis::output_feedback::tightness::{tightness, true_peak_grid};
use lpvev_lpv::synthesis::output_feedback::{
    output_feedback, OutputFeedbackDesign, OutputFeedbackOptions, OutputFeedbackPlant,
    ANALYSIS_REL_TOL,
};
use lpvev_vehicle::{presets, VehicleParams};
use serde_json::{json, Map, Value};

use crate::error::AppError;
use crate::output::ChapterOutput;
use crate::RunOptions;

use figures::{design_figure, manoeuvre_figure, write_csv};
use metrics::{manoeuvre_checks, sweep_json, sweep_markdown, Metrics};

/// T5.12: relative steady-state yaw-rate error of the J-turn.
pub const MAX_FINAL_RELATIVE_ERROR: f64 = 0.15;
/// Minimal correlation of δ(t) with the driver's δ_h(t).  δ follows the
/// shape of δ_h with a phase lead and about half its amplitude (the direct
/// yaw moment does part of the yawing, and the reference (5.43) with
/// `k_us = 0.001` is more understeering than the car, `K ≈ 2.6·10⁻⁴`),
/// so the correlation is 0.65–0.92 over the runs, against ≈ 0 for the
/// unsteered uncontrolled car.
pub const MIN_DELTA_CORRELATION: f64 = 0.6;

/// `w_u` of X5.1 per kN·m.  The reference 0.1 leaves a J-turn
/// steady-state error of 17 % with this vehicle (T5.12 asks < 15 % and
/// says to lower `w_u` otherwise).
pub const EFFORT_WEIGHT: f64 = 0.05;

/// The design options of the run (`quick`: 4 values of ε₁, 41 speeds).
pub fn design_options(quick: bool) -> OutputFeedbackOptions {
    let mut o = OutputFeedbackOptions {
        effort_weight: EFFORT_WEIGHT,
        ..OutputFeedbackOptions::default()
    };
    if quick {
        o.epsilons = vec![1.0, 10f64.sqrt(), 10.0, 1000f64.sqrt()];
        o.grid_points = 41;
    }
    o
}

/// Runs the chapter: design and certificates, the two manoeuvres, files.
pub fn run(opts: &RunOptions) -> Result<ChapterOutput, AppError> {
    let mut out = ChapterOutput::new(
        "ch5",
        "Robust H∞ dynamic output-feedback yaw control with differential steering",
    );
    let params = presets::car_ch5();
    let plant = model::design_plant(&params)?;
    let options = design_options(opts.quick);
    let t0 = Instant::now();
    let design =
        output_feedback(&plant, &options).map_err(AppError::design("chapter 5, Theorem 5.2"))?;
    let solve_time = t0.elapsed().as_secs_f64();
    let tight = design_tightness(&plant, &design, &options)?;
    let mut summary = Map::new();
    summary.insert(
        "design".into(),
        design_summary(&design, &params, &options, solve_time, &tight),
    );
    design_checks(&mut out, &design, &options);
    check_tightness(&mut out, &design, &tight);
    out.add_figure("ch5_design", &design_figure(&design, tight.0.true_peak))?;

    let mut md = format!(
        "## Chapter 5 — robust H∞ dynamic output-feedback yaw control\n\n\
         Design: γ = {:.4} at ε₁ = {:.3} (Theorem 5.2, w_u = {} per kN·m, pole disk {} rad/s); \
         Theorem 5.1 re-solved for the reconstructed controller gives γ = {:.4}; \
         worst frozen H∞ norm over {} grid loops {:.4}; D_k = {:.3e} N·m/(rad/s), DC gain K(0) = {:.3e} (40 m/s), \
         {:.3e} (20 m/s) N·m/(rad/s).\n\n\
         **How tight the certificate is** (docs/theory/ch5.md#tightness): the true worst frozen H∞ norm is {:.5} ({}); \
         γ is `gamma_over_true_peak` = {:.3} times it, the analysis γ {:.3} times.\n\n\
         | manoeuvre | case | RMS(Ω_z − r_r) [deg/s] | peak [deg/s] | RMS/RMS(r_r) | final rel. error | corr(δ, δ_h) | peak F_x cmd [N] |\n\
         |---|---|---|---|---|---|---|---|\n",
        design.gamma,
        design.epsilon1,
        options.effort_weight,
        options.pole_disk.unwrap_or(f64::INFINITY),
        design.analysis.gamma,
        design.grid.points.len(),
        design.grid.worst_hinf,
        design.controller.dk[(0, 0)],
        baseline::dc_gain(&design.controller, 0),
        baseline::dc_gain(&design.controller, 1),
        tight.0.true_peak,
        tight.0.how,
        tight.0.ratio,
        tight.1.ratio,
    );
    let mut sweeps = Vec::new();
    for (name, manoeuvre) in sim::manoeuvres() {
        let scaled = |lambda: f64| -> VehicleParams {
            let u = params.cornering_uncertainty * lambda;
            params
                .clone()
                .with_axle_stiffness(params.cf() * (1.0 + u), params.cr() * (1.0 + u))
        };
        let k = Some(&design.controller);
        let ctrl = sim::simulate(&params, &manoeuvre, k, &format!("{name}, controlled"))?;
        let minus = sim::simulate(&scaled(-1.0), &manoeuvre, k, &format!("{name}, λ = −1"))?;
        let plus = sim::simulate(&scaled(1.0), &manoeuvre, k, &format!("{name}, λ = +1"))?;
        let unc = sim::simulate(&params, &manoeuvre, None, &format!("{name}, uncontrolled"))?;
        let cars = [scaled(-1.0), params.clone(), scaled(1.0)];
        let sweep = baseline::sweep(&cars, &manoeuvre, name)?;
        let [s_minus, s_nom, s_plus] = &sweep.best_runs;
        let cases = [
            ("controlled", &ctrl),
            ("controlled_lambda_m1", &minus),
            ("controlled_lambda_p1", &plus),
            ("static_best", s_nom),
            ("static_best_lambda_m1", s_minus),
            ("static_best_lambda_p1", s_plus),
            ("uncontrolled", &unc),
        ];
        let mut block = Map::new();
        let mut metrics = Vec::new();
        for (case, r) in cases {
            let m = Metrics::of(r, &params);
            md.push_str(&format!(
                "| {name} | {case} | {:.3} | {:.3} | {:.3} | {} | {:.3} | {:.0} |\n",
                m.rms_err.to_degrees(),
                m.peak_err.to_degrees(),
                m.rel_rms_err,
                if m.final_rel_err.is_finite() {
                    format!("{:.3}", m.final_rel_err)
                } else {
                    "–".to_string()
                },
                m.corr_delta,
                m.peak_force_cmd
            ));
            block.insert(case.into(), m.to_json());
            metrics.push((case, m));
        }
        block.insert("static_sweep".into(), sweep_json(&sweep));
        manoeuvre_checks(&mut out, name, &metrics);
        summary.insert(name.into(), Value::Object(block));
        write_csv(&mut out, name, &ctrl, &minus, &plus, &unc)?;
        out.add_figure(
            &format!("ch5_{name}"),
            &manoeuvre_figure(
                name,
                &ctrl,
                &minus,
                &plus,
                &unc,
                (s_nom, sweep.best_point().k),
            ),
        )?;
        sweeps.push((name, sweep));
    }
    md.push_str(&sweep_markdown(&sweeps));
    md.push_str(
        "\nThe uncontrolled car (same failure, no yaw moment) barely turns, so its relative error is \
         about 1 by construction; the comparison of the claims is the best static yaw-rate feedback \
         on the same actuator. The commanded front forces are equal and opposite by construction; \
         `moment_realisation_error` in summary.json measures how well the tyre forces realise the \
         commanded yaw moment.\n\n",
    );
    out.markdown = md + &out.markdown;
    out.summary = Value::Object(summary);
    Ok(out)
}

/// Largest `γ / true peak` the `gamma_within_factor_of_true_peak` check
/// accepts (docs/theory/ch5.md#tightness).
pub const TIGHT_FACTOR: f64 = 2.0;

/// The synthesis and analysis `γ` against the true worst frozen closed
/// loop on [`true_peak_grid`] of the design's verification grid
/// (docs/theory/ch5.md#tightness).
pub fn design_tightness(
    plant: &OutputFeedbackPlant,
    design: &OutputFeedbackDesign,
    options: &OutputFeedbackOptions,
) -> Result<(Tightness, Tightness), AppError> {
    let (speeds, levels) = true_peak_grid(options.grid_points);
    tightness(plant, design, speeds, levels, &options.settings)
        .map_err(AppError::design("chapter 5, true worst frozen closed loop"))
}

/// The check that can fail: γ is sound against the true worst frozen loop
/// and at most [`TIGHT_FACTOR`] above it; the verification grid's worst
/// (a subset of the dense grid) does not exceed the dense grid's.
fn check_tightness(out: &mut ChapterOutput, d: &OutputFeedbackDesign, t: &(Tightness, Tightness)) {
    let (synthesis, analysis) = t;
    out.check(
        "gamma_within_factor_of_true_peak",
        synthesis.within(TIGHT_FACTOR, 1e-6)
            && analysis.true_peak <= analysis.certified * (1.0 + 1e-6)
            && d.grid.worst_hinf <= synthesis.true_peak * (1.0 + 1e-9),
        format!(
            "γ = {:.5}, true peak {:.5}: gamma_over_true_peak = {:.3} ≤ {TIGHT_FACTOR}; analysis γ {:.5} (ratio {:.3}); \
             verification grid worst {:.5}; {}",
            synthesis.certified,
            synthesis.true_peak,
            synthesis.ratio,
            analysis.certified,
            analysis.ratio,
            d.grid.worst_hinf,
            synthesis.how
        ),
    );
}

fn design_summary(
    d: &OutputFeedbackDesign,
    p: &VehicleParams,
    o: &OutputFeedbackOptions,
    solve_time: f64,
    (tight, analysed): &(Tightness, Tightness),
) -> Value {
    let margin = d.lmi.strict_margin();
    let record = |t: &Tightness| serde_json::to_value(t).unwrap_or(Value::Null);
    json!({
        "gamma_over_true_peak": tight.ratio,
        "tightness": record(tight),
        "analysis_gamma_over_true_peak": analysed.ratio,
        "analysis_tightness": record(analysed),
        "gamma": d.gamma,
        "epsilon1": d.epsilon1,
        "sweep": d.sweep.iter().map(|s| json!([s.epsilon1, s.gamma])).collect::<Vec<_>>(),
        "lmi_min_margin": margin,
        "thm51_a_posteriori_worst_lambda_max": d.a_posteriori.worst(),
        "thm51_p_min_eigenvalue": d.a_posteriori.p_min_eigenvalue,
        "thm51_analysis_gamma": d.analysis.gamma,
        "grid_points": d.grid.points.len(),
        "grid_worst_hinf": d.grid.worst_hinf,
        "grid_worst_abscissa": d.grid.worst_abscissa,
        "max_nominal_pole_modulus": d.max_nominal_pole_modulus,
        "max_pole_modulus": d.max_pole_modulus,
        "pole_disk_radius": o.pole_disk,
        "cond_i_minus_sr": d.reconstruction.cond_i_minus_sr,
        "dk": d.controller.dk[(0, 0)],
        "dc_gain": [baseline::dc_gain(&d.controller, 0), baseline::dc_gain(&d.controller, 1)],
        "kappa1_m": model::kappa1(p),
        "kappa2": model::kappa2(p),
        "solve_time_s": solve_time,
    })
}

fn design_checks(out: &mut ChapterOutput, d: &OutputFeedbackDesign, o: &OutputFeedbackOptions) {
    out.check(
        "thm52_lmi_certificate",
        d.lmi.holds(),
        format!("{} constraints re-checked in f64", d.lmi.entries.len()),
    );
    out.check(
        "thm51_at_reconstructed_p",
        d.a_posteriori.holds(),
        format!(
            "worst λmax {:.3e} < 0, λmin(P) {:.3e} > 0",
            d.a_posteriori.worst(),
            d.a_posteriori.p_min_eigenvalue
        ),
    );
    out.check(
        "thm51_analysis_gamma_le_synthesis_gamma",
        d.analysis.gamma <= d.gamma * (1.0 + ANALYSIS_REL_TOL),
        format!(
            "analysis γ {:.6} ≤ synthesis γ {:.6}",
            d.analysis.gamma, d.gamma
        ),
    );
    out.check(
        "grid_frozen_loops_stable_and_below_gamma",
        d.grid.holds() && d.grid.worst_hinf <= d.gamma * (1.0 + 1e-6),
        format!(
            "{} loops (vx × λ), worst H∞ {:.5} ≤ γ {:.5}, worst abscissa {:.3}",
            d.grid.points.len(),
            d.grid.worst_hinf,
            d.gamma,
            d.grid.worst_abscissa
        ),
    );
    if let Some(r) = o.pole_disk {
        out.check(
            "nominal_poles_in_disk",
            d.max_nominal_pole_modulus < r,
            format!(
                "max |pole| {:.1} < {r} rad/s (a bound on the controller's speed, which the uncontrolled car \
                 meets as well: it re-verifies the certificate's region; what the controller achieves is \
                 checked by the γ tightness and judged by the claims)",
                d.max_nominal_pole_modulus
            ),
        );
    }
}
