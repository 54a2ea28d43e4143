//! Chapter 4: steering-actuator fault detection with the mixed
//! finite-frequency H−/H∞ detector (Theorems 4.2, 4.4, 4.6, Corollary 4.1;
//! spec Part 4) on the nonlinear EGV with the AFS actuator (`egv_ch4`).
//!
//! Pipeline:
//! 1. design model from the simulator's parameters: `m, lf, lr, Iz` of the
//!    preset, `cf, cr` = its small-slip axle stiffnesses, `Δc = 0.2 c`
//!    (spec Part D), `vx ∈ [1, 10]` m/s, `κ = 0.1`;
//! 2. Corollary 4.1 (maximal `β` at `γ = 100`, the book's `λ`'s and disks)
//!    for the bands 0.1, 0.5 and 10 Hz (Table 4.1), each certified (LMI
//!    margins + frozen-point verification) and re-checked here by a dense
//!    sweep (20 001 frequencies) of the frozen residual system;
//! 3. the detector (4.16) online at 100 Hz with several residual
//!    evaluations side by side ([`DetectorBank`]); fixed thresholds (4.19)
//!    `= factor × max_{t ≥ t_w}` of each statistic over 50 fault-free
//!    **calibration** runs; false alarms (4.20) counted on 50 **other**
//!    fault-free runs (other seeds and manoeuvres; in full mode also on 50
//!    hold-out runs never used while choosing the settings);
//! 4. the two faults of §4.4 from `t_f = 58.3` s (stuck actuator; 95 % of
//!    the commanded angle) on a book-like validation run, and on a
//!    campaign of other varied runs (random steering phase at `t_f`).
//!
//! # The chosen detector
//!
//! The detector (4.16) scheduled on the measured speed `v̂x` fused with the
//! longitudinal accelerometer ([`evaluation::SpeedFusion`], `τ` = 2 s);
//! its residual `Rₑ` through a 1 Hz Butterworth low-pass and a 0.05 Hz
//! high-pass (`R_b`); the sliding-window form of (4.18)
//! `J_T(t) = (1/T) ∫_{t−T}^{t} R_b²` with `T` = 1 s; the fixed threshold
//! (4.19) `J_th` = [`THRESHOLD_FACTOR`] (= 2) × the largest `J_T` over the
//! calibration runs; the decision (4.20).  Every acceptance check uses it.
//! Reported side by side (markdown table, `variants.*`): the book's `J`
//! (4.18) from `t = 0` with the raw `δ_d` and with the servo-model input,
//! and the variant `θ̂(t) = ∫ R_b s / ∫ s²` (window 3 s, `s` = the filtered
//! residual of a complete steering loss; the test `∫ R_b s > θ_th ∫ s²` is
//! an input-dependent threshold, factor [`LOSS_THRESHOLD_FACTOR`] = 1),
//! alone and or-ed with `J_T`.
//!
//! # Root cause of the missed faults (numbers on the seeds of `run`)
//!
//! * The book's `J` (4.18) averages `Rₑ²` from `t = 0`.  Its fault-free
//!   value (≈1.4e-5 (rad/s)²) is almost entirely the gyro: white noise
//!   σ = 0.003 rad/s (9e-6) and bias 0.002 rad/s (4e-6); the model mismatch
//!   alone (ideal sensors, exact speed) is 0.6–1.2e-3 rad/s RMS.  The 95 %
//!   fault adds 2.2–3.4e-3 rad/s RMS — 2–4× the mismatch, so a 5 % loss is
//!   *not* below the model error — but averaged since 0 s it raises
//!   `J(80 s)` by ≈13 %, far below a threshold that covers varied
//!   manoeuvres.  The stuck fault's former 2.05 s came from the former
//!   validation run, whose steering was nearly stationary after `t_f`
//!   (`δ_f = δ_d(t_f) − δ_d` stayed below 0.004 rad until 59 s), plus the
//!   dilution; on the validation run with continued steering even (4.18)
//!   detects it in 0.42 s.
//! * Band-limiting `Rₑ` (the design band is `[−0.5, 0.5]` Hz) and a 1 s
//!   window remove noise and dilution.  Next in line is the scheduling
//!   error: `v̂x = η vx`, `η` uniform in [0.95, 1.05] held 0.1 s (spec Part
//!   D, the book's `α̂ ≠ α`) gives in-band residual bursts in fast steering
//!   swings as large as the 5 % fault: with raw `v̂x`, `J_th` = 3.3e-5, the
//!   95 % fault of the validation run is missed for 8.7 s, and one of 50
//!   evaluation runs had exceeded the calibration maximum by 1.7× in an
//!   earlier manoeuvre family (hence the factor 2).  With the exact speed
//!   `J_th` halves (8.9e-6 · 2).  Fusing `v̂x` with `a_x` (`τ` = 2 s; the
//!   fused speed error is < 1 % RMS, still `α̂ ≠ α`) brings `J_th` to
//!   1.9e-5 and the 95 % fault of the validation run is detected after
//!   1.69 s.
//!
//! # What remains (full run)
//!
//! The validation delays are favourable compared with other manoeuvres.
//! On a campaign of 16 other varied runs with the faults at 58.3 s the
//! chosen `J_T` detects the stuck actuator in 0.32–0.87 s (12 within
//! 0.5 s), but the 95 % fault within 3 s on only 4 runs and not at all by
//! 80 s on 4 (a 5 % loss produces a residual above the fixed threshold only
//! while the steering is strong).  The `θ̂` variant (or-ed with `J_T`)
//! detects it within 3 s on 15 of 16, but raises a false alarm on 1 of 50
//! hold-out runs; no fixed-threshold setting found here does both.
//! * Tried and rejected: normalising `J_T` by the yaw-rate energy (the
//!   worst fault-free ratio is as large as the 5 % fault's); low-pass
//!   filtering `v̂x` alone (τ = 0.2–1 s; its lag on the speed profile made
//!   the tail worse); rescaling `cf, cr` by ±3–5 % (the preset values
//!   already minimise the band-limited residual; mean `θ̂` −0.0004); the
//!   `θ̂` variant as the chosen test: it detects the 95 % fault in 2.7 s but
//!   one of 50 hold-out runs reaches `θ̂` = 0.044 = 1.48 `θ_th` (a 4.4 %
//!   apparent loss), so its factor-1 threshold is not safe.
//!
//! # Deviations from the book (and the spec)
//!
//! * The identified vehicle data are not printed, so the detector is
//!   designed for the simulator's vehicle (values above); the faults are
//!   injected into the simulated actuator instead of recorded data (spec
//!   Part D).
//! * Detector inputs: `δ_d` through the nominal model of the position
//!   servo (first-order lag `τ = 0.05` s with its rate limit, known
//!   actuator dynamics; the book feeds `δ_d` — the book-literal variant's
//!   calibrated `max J` is 5× larger: the servo lag `δ − δ_d ≈ −τ δ̇_d` is
//!   0.003–0.005 rad RMS, as large as the 5 % fault); the scheduling speed
//!   `v̂x` fused with `a_x` (see above; the spec's `v̂x` is kept as the
//!   measurement).
//! * Residual evaluation: band-limited and over the last `T` = 1 s instead
//!   of (4.18) from `t = 0`, which is kept as the variants
//!   `book`/`book_raw_input`.
//! * Threshold factor 2 (spec default 1.0): with factor 1 the expected
//!   number of evaluation runs above the largest of `N` calibration maxima
//!   is `M/(N + 1)` for `M` exchangeable runs (≈1 for 50 + 50), so "no false
//!   alarm" would be luck; the largest evaluation `J_T` is 0.40 `J_th`
//!   (0.80 of the calibration maximum).  The band-limited statistics start
//!   at `t_w` = [`BAND_WARMUP`] = 10 s (filter start-up; (4.18) at 1 s).
//! * Manoeuvres: half of the varied runs, and the validation run, switch to
//!   repeated left/right steering (0.2–0.5 Hz) part-way, because in the
//!   book's test the driver keeps steering after 58.3 s (Fig. 4.10): a gain
//!   loss on a straight road (`δ_d ≈ 0`) is unobservable by any detector.
//!   The validation run (speed 3–7 m/s, slalom 0.35 Hz, 0.08 rad from 40 s)
//!   lies inside the envelope of the varied runs.  The settings above were
//!   chosen on the calibration, evaluation and campaign seeds; the full run
//!   adds 50 hold-out runs on seeds never used for that.
//! * Criteria: stuck within [`STUCK_CRITERION`] = 0.5 s (book:
//!   "immediately"; the delay is bounded by how fast `δ_d` leaves
//!   `δ_d(t_f)`: on campaign runs stuck near a steering extremum it is up to
//!   0.9 s); 95 % fault within [`GAIN_CRITERION`] = 3 s (book: 2 s).
//!
//! # summary.json keys
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `model.{m,lf,lr,iz,cf,cr,dcf,dcr,v_min,v_max,kappa}` | design model | SI |
//! | `table_4_1[k].band_hz` | half-width of the band `[−f, f]` | Hz |
//! | `table_4_1[k].beta` | certified maximal H− index `β*` (Cor 4.1, `γ = 100`) | – |
//! | `table_4_1[k].book_beta` | the book's Table 4.1 value (other vehicle data) | – |
//! | `table_4_1[k].sweep_min_fault_gain` | `min |G_f(jω)|` over the band and the frozen points (dense sweep) | – |
//! | `table_4_1[k].sweep_max_disturbance_gain` | `max |G_d(jω)|` over the band and the frozen points | – |
//! | `table_4_1[k].lmi_margin` | tightest strict-LMI margin (scaled LMIs) | – |
//! | `table_4_1[k].design_s` | wall time of the design incl. verification | s |
//! | `poles.plant_disk_ratio`, `poles.error_disk_ratio` | largest `|λ + ς|/r` over the frozen points (≤ 1 inside) | – |
//! | `evaluation.speed_fusion_s` | time constant of the speed fusion with `a_x` (0: raw `v̂x`) | s |
//! | `evaluation.{lowpass_hz,highpass_hz}` | residual band filter | Hz |
//! | `evaluation.window_s`, `evaluation.loss_window_s` | windows of `J_T` and `θ̂` | s |
//! | `evaluation.loss_gate_radps` | activity gate `s_min` of `θ̂` | rad/s |
//! | `calibration.runs`, `calibration.duration_s` | calibration set of the thresholds (4.19) | –, s |
//! | `false_alarm_runs.runs`, `false_alarm_runs.duration_s` | evaluation set of the false alarms (4.20) | –, s |
//! | `holdout.runs` | hold-out fault-free runs (full mode; 0 in quick mode) | – |
//! | `holdout.false_alarms.{window,loss}` | hold-out runs alarmed by `J_T` (chosen) and by the `θ̂` variant | – |
//! | `holdout.max_over_threshold.{window,loss}` | largest max statistic / threshold on the hold-out set | – |
//! | `chosen_detector` | key of the variant the acceptance checks use | – |
//! | `variants.<v>.threshold` | threshold (4.19) = `factor` × `max_calibration` | (rad/s)² or – |
//! | `variants.<v>.factor`, `variants.<v>.max_calibration` | safety factor; max of the statistic over the calibration runs after `t_w` | –, (rad/s)² or – |
//! | `variants.<v>.warmup_s` | warm-up `t_w` | s |
//! | `variants.<v>.false_alarms` | evaluation runs with at least one alarm | – |
//! | `variants.<v>.eval_runs_above_calibration_max` | evaluation runs exceeding the factor-1 threshold | – |
//! | `variants.<v>.max_eval_over_threshold` | largest max statistic / threshold over the evaluation runs | – |
//! | `faults.t_f` | fault onset | s |
//! | `faults.{stuck,gain95}.<v>.detection_time_s` | first alarm after `t_f` on the validation run (null: none) | s |
//! | `faults.{stuck,gain95}.<v>.delay_s` | detection time − `t_f` (null: none) | s |
//! | `faults.{stuck,gain95}.<v>.alarm_before_fault` | an alarm before `t_f` | bool |
//! | `faults.book_delay_s.{stuck,gain95}` | the book's detection delays (Figs. 4.11–4.12) | s |
//! | `faults.criteria_s.{stuck,gain95}` | acceptance delays of the chosen detector | s |
//! | `faults.validation_fault_free_alarm` | first alarm of the chosen detector on the validation run without fault (null: none) | s |
//! | `faults.campaign.{stuck,gain95}.runs`, `.delays_s` | campaign size and sorted delays of the chosen detector (null: none) | –, s |
//! | `faults.campaign.{stuck,gain95}.median_delay_s` | median delay | s |
//! | `faults.campaign.{stuck,gain95}.within_criterion`, `.criterion_s` | runs detected within the criterion; the criterion | –, s |
//! | `faults.campaign.{stuck,gain95}.early_alarms`, `.missed` | runs alarmed before `t_f`; runs not detected | – |
//! | `faults.campaign.window_or_loss.{stuck,gain95}.*` | the same for the `J_T or θ̂` variant | –, s |
//!
//! `<v>` is one of `book_raw_input` ((4.18) from 0 with the raw `δ_d`),
//! `book` ((4.18) from 0, servo-model input), `window` (`J_T`, the chosen
//! detector), `loss` (`θ̂`) and `window_or_loss` (only `false_alarms`
//! under `variants`).

mod detector;
pub mod evaluation;
mod scenario;

use std::time::Instant;

use lpvev_lpv::model::BicycleParams;
use lpvev_lpv::synthesis::fault_detector::{
    fault_detector, verify, DetectorDesign, DetectorModel, DetectorSettings, FrozenPoint,
};
use lpvev_vehicle::presets;
use serde_json::json;

use crate::error::AppError;
use crate::output::ChapterOutput;
use crate::plot::{Figure, Panel, Series};
use crate::RunOptions;

pub use detector::{detector_data, OnlineDetector, Sample};
pub use scenario::{
    faults, linear_range, manoeuvre, simulate, simulate_with, ActuatorModel, BankSample,
    DetectorBank, EvaluationSettings, RunRecord, RunSpec, Slalom, DETECTOR_STEP, EVALUATION,
    FADE_IN, PLANT_STEP, SLALOM_BLEND,
};

/// Fault onset of §4.4 `[s]`.
pub const FAULT_TIME: f64 = 58.3;
/// Warm-up `t_w` of the evaluation (spec Part D) `[s]`.
pub const WARMUP: f64 = 1.0;

/// Safety factor on the calibrated threshold, fixed before any evaluation
/// run: `J_th = 2 · max J` over the calibration runs.  With factor 1 the
/// expected number of evaluation runs exceeding the largest of `N`
/// calibration maxima is `M/(N + 1)` for `M` exchangeable runs (≈ 1 for
/// 50 + 50 runs), so "no false alarm" would be luck; the factor-1 count is
/// reported too.
pub const THRESHOLD_FACTOR: f64 = 2.0;

/// Threshold factor of the loss statistic `θ̂` (the spec default 1.0).
pub const LOSS_THRESHOLD_FACTOR: f64 = 1.0;

/// Warm-up of the band-limited statistics `[s]` (filter and window start-up;
/// the steering fades in over [`FADE_IN`]).
pub const BAND_WARMUP: f64 = 10.0;

/// Acceptance: the stuck fault is detected within this delay `[s]` (book: immediately).
pub const STUCK_CRITERION: f64 = 0.5;

/// Acceptance: the 95 % fault is detected within this delay `[s]` (book: 2 s).
pub const GAIN_CRITERION: f64 = 3.0;

/// Table 4.1 of the book: `(band half-width [Hz], β*)`.
pub const BOOK_TABLE_4_1: [(f64, f64); 3] = [(0.1, 0.2049), (0.5, 0.1993), (10.0, 0.0935)];
/// The book's detection delays `[s]` (Fig. 4.11: immediate; Fig. 4.12: 60.3 − 58.3).
pub const BOOK_DELAYS: [(&str, f64); 2] = [("stuck", 0.0), ("gain95", 2.0)];

/// The design model of the `egv_ch4` simulator vehicle:
/// [`DetectorModel::for_vehicle`] of its `m, l_f, l_r, I_z` and small-slip
/// axle stiffnesses.
pub fn design_model() -> DetectorModel {
    let p = presets::egv_ch4();
    let (cf, cr) = p.derived().axle_cornering_stiffness;
    DetectorModel::for_vehicle(&BicycleParams {
        m: p.m,
        iz: p.iz,
        lf: p.lf,
        lr: p.lr,
        cf,
        cr,
    })
}

/// A band-limited design (Corollary 4.1 with the book's settings).
pub fn design(model: &DetectorModel, band_hz: f64) -> Result<DetectorDesign, AppError> {
    let settings = DetectorSettings {
        band: 2.0 * std::f64::consts::PI * band_hz,
        ..DetectorSettings::default()
    };
    fault_detector(model, &settings)
        .map_err(AppError::design(format!("chapter 4, band {band_hz} Hz")))
}

/// Dense sweep (`points` frequencies on `[0, ϖ]`) of `|G_f|` and `|G_d|`
/// at frozen points spread over speed and uncertainty: `(min |G_f|, max |G_d|)`.
pub fn dense_sweep(
    model: &DetectorModel,
    d: &DetectorDesign,
    points: usize,
) -> Result<(f64, f64), AppError> {
    let err = AppError::design("chapter 4 dense sweep");
    let mut lo = f64::INFINITY;
    let mut hi = 0.0f64;
    let corners = [
        (-1.0, -1.0),
        (-1.0, 1.0),
        (1.0, -1.0),
        (1.0, 1.0),
        (0.0, 0.0),
        (0.5, -0.3),
    ];
    for (k, &(n1, m1)) in corners.iter().enumerate() {
        for vx_hat in [1.0, 1.7 + 0.3 * k as f64, 4.5, 10.0] {
            let p = FrozenPoint { vx_hat, n1, m1 };
            let (gf, gd) = verify::residual_channels(model, d, &p)
                .map_err(AppError::design("chapter 4 dense sweep"))?;
            let (f_lo, _) = verify::band_extremes(&gf, d.band, points)
                .map_err(AppError::design("chapter 4 dense sweep"))?;
            let (_, d_hi) = verify::band_extremes(&gd, d.band, points)
                .map_err(AppError::design("chapter 4 dense sweep"))?;
            lo = lo.min(f_lo);
            hi = hi.max(d_hi);
        }
    }
    let _ = err;
    Ok((lo, hi))
}

fn opt(x: Option<f64>) -> serde_json::Value {
    x.map_or(serde_json::Value::Null, |v| json!(v))
}

/// Runs the chapter-4 application (see the module documentation).
pub fn run(opts: &RunOptions) -> Result<ChapterOutput, AppError> {
    let mut out = ChapterOutput::new(
        "ch4",
        "Steering-actuator fault detection with the mixed finite-frequency H−/H∞ detector",
    );
    let model = design_model();

    // ---- Table 4.1: maximal β per band, certified and re-swept.
    let sweep_points = if opts.quick { 4001 } else { 20_001 };
    let mut table = Vec::new();
    let mut designs = Vec::new();
    for &(band_hz, book) in &BOOK_TABLE_4_1 {
        let t0 = Instant::now();
        let d = design(&model, band_hz)?;
        let secs = t0.elapsed().as_secs_f64();
        let (min_f, max_d) = dense_sweep(&model, &d, sweep_points)?;
        out.check(
            format!("certificate_{band_hz}hz"),
            d.lmi_margin() > 0.0 && d.lmi.holds(),
            format!(
                "LMI margin {:.3e}; {} frozen points verified",
                d.lmi_margin(),
                d.verification.points.len()
            ),
        );
        out.check(
            format!("h_minus_sweep_{band_hz}hz"),
            min_f >= d.beta,
            format!(
                "min |G_f| over the band = {min_f:.4} ≥ β* = {:.4} ({sweep_points} frequencies)",
                d.beta
            ),
        );
        out.check(
            format!("h_inf_sweep_{band_hz}hz"),
            max_d <= d.gamma,
            format!("max |G_d| over the band = {max_d:.4} ≤ γ = {}", d.gamma),
        );
        table.push(json!({
            "band_hz": band_hz,
            "beta": d.beta,
            "book_beta": book,
            "sweep_min_fault_gain": min_f,
            "sweep_max_disturbance_gain": max_d,
            "lmi_margin": d.lmi_margin(),
            "design_s": secs,
        }));
        designs.push(d);
    }
    let betas: Vec<f64> = designs.iter().map(|d| d.beta).collect();
    out.check(
        "beta_decreases_with_band",
        betas[0] >= betas[1] * (1.0 - 1e-4) && betas[1] > betas[2],
        format!(
            "β*(0.1 Hz) = {:.4}, β*(0.5 Hz) = {:.4}, β*(10 Hz) = {:.4}",
            betas[0], betas[1], betas[2]
        ),
    );
    let d = designs.swap_remove(1);
    let v = &d.verification;
    out.check(
        "two_disk_d_stability",
        v.worst_disks.0 <= 1.0 && v.worst_disks.1 <= 1.0 && v.worst_lyapunov < 0.0,
        format!(
            "largest |λ + ς|/r: plant {:.4}, error {:.4}; Lyapunov derivative λmax {:.3e}",
            v.worst_disks.0, v.worst_disks.1, v.worst_lyapunov
        ),
    );

    // ---- Thresholds (4.19) from calibration runs, false alarms on other runs.
    let (n_cal, n_eval, n_campaign, n_holdout) = if opts.quick {
        (50, 50, 4, 0)
    } else {
        (50, 50, 16, 50)
    };
    let dur_free = 65.0;
    let mut cal_max = [0.0f64; 4];
    for k in 0..n_cal {
        let spec = RunSpec::varied(format!("calibration_{k}"), 1000 + k as u64, dur_free);
        let rec = simulate(&d, &spec)?;
        for (v, m) in VARIANTS.iter().zip(cal_max.iter_mut()) {
            *m = m.max(rec.max_after(v.stat(&rec), v.warmup));
        }
    }
    let thresholds: [f64; 4] = std::array::from_fn(|i| VARIANTS[i].factor * cal_max[i]);
    let mut false_alarms = [0usize; 5];
    let mut above_cal = [0usize; 4];
    let mut worst = [0.0f64; 4];
    for k in 0..n_eval {
        let spec = RunSpec::varied(format!("evaluation_{k}"), 5000 + k as u64, dur_free);
        let rec = simulate(&d, &spec)?;
        let mut any = [false; 4];
        for (i, v) in VARIANTS.iter().enumerate() {
            let m = rec.max_after(v.stat(&rec), v.warmup);
            worst[i] = worst[i].max(m / thresholds[i]);
            any[i] = m > thresholds[i];
            if any[i] {
                false_alarms[i] += 1;
            }
            if m > cal_max[i] {
                above_cal[i] += 1;
            }
        }
        if any[WINDOW] || any[LOSS] {
            false_alarms[COMBINED] += 1;
        }
    }
    // Hold-out set (full mode): seeds never used while choosing the settings.
    let mut holdout_alarms = [0usize; 2];
    let mut holdout_worst = [0.0f64; 2];
    for k in 0..n_holdout {
        let spec = RunSpec::varied(format!("holdout_{k}"), 20_000 + k as u64, dur_free);
        let rec = simulate(&d, &spec)?;
        for (j, i) in [WINDOW, LOSS].into_iter().enumerate() {
            let m = rec.max_after(VARIANTS[i].stat(&rec), VARIANTS[i].warmup);
            holdout_worst[j] = holdout_worst[j].max(m / thresholds[i]);
            holdout_alarms[j] += usize::from(m > thresholds[i]);
        }
    }
    out.check(
        "no_false_alarms",
        false_alarms[CHOSEN] == 0 && n_eval >= 50 && n_cal >= 50,
        format!(
            "chosen detector (band-limited J_T, fixed threshold): {} of {n_eval} fault-free evaluation runs alarmed; thresholds from {n_cal} other runs: J_th = {} × {:.3e} (variant θ_th = {} × {:.4}); largest max/threshold: J_T {:.3}, θ̂ {:.3}",
            false_alarms[CHOSEN],
            VARIANTS[WINDOW].factor,
            cal_max[WINDOW],
            VARIANTS[LOSS].factor,
            cal_max[LOSS],
            worst[WINDOW],
            worst[LOSS]
        ),
    );

    if n_holdout > 0 {
        out.check(
            "no_false_alarms_holdout",
            holdout_alarms[0] == 0,
            format!(
                "chosen detector J_T: {} of {n_holdout} hold-out fault-free runs (seeds never used while choosing the settings) alarmed, largest max J_T/J_th = {:.3}; variant θ̂: {} alarmed, largest max θ̂/θ_th = {:.3}",
                holdout_alarms[0], holdout_worst[0], holdout_alarms[1], holdout_worst[1]
            ),
        );
    }

    // ---- Fault scenarios: the book-like validation run and a campaign.
    let alarm = |rec: &RunRecord, i: usize, from: f64| -> Option<f64> {
        if i == COMBINED {
            let a = alarm_of(rec, WINDOW, thresholds[WINDOW], from);
            let b = alarm_of(rec, LOSS, thresholds[LOSS], from);
            match (a, b) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            }
        } else {
            alarm_of(rec, i, thresholds[i], from)
        }
    };
    let validation = validation_spec();
    let free = simulate(&d, &validation)?;
    let free_alarm: Vec<Option<f64>> = (0..5).map(|i| alarm(&free, i, 0.0)).collect();
    let mut fault_json = serde_json::Map::new();
    let mut records = Vec::new();
    for (name, f) in faults(FAULT_TIME) {
        let spec = RunSpec {
            name: name.into(),
            fault: Some(f),
            ..validation.clone()
        };
        let rec = simulate(&d, &spec)?;
        let mut per = serde_json::Map::new();
        let mut times = [None; 5];
        for (i, key) in VARIANT_KEYS.iter().enumerate() {
            let early = alarm(&rec, i, 0.0).is_some_and(|t| t < FAULT_TIME);
            let t = alarm(&rec, i, FAULT_TIME);
            times[i] = t;
            per.insert(
                (*key).into(),
                json!({
                    "detection_time_s": opt(t),
                    "delay_s": opt(t.map(|t| t - FAULT_TIME)),
                    "alarm_before_fault": early,
                }),
            );
        }
        fault_json.insert(name.into(), serde_json::Value::Object(per));
        let early = alarm(&rec, CHOSEN, 0.0).is_some_and(|t| t < FAULT_TIME);
        records.push((name, rec, times, early));
    }
    // Campaign: the same faults on other varied runs (random phase of the
    // steering at t_f; half of them without a slalom).
    let mut campaign: Vec<(&str, Vec<f64>)> = vec![("stuck", Vec::new()), ("gain95", Vec::new())];
    // The same for the `J_T or θ̂` variant.
    let mut campaign_or: Vec<Vec<f64>> = vec![Vec::new(), Vec::new()];
    for k in 0..n_campaign {
        let base = RunSpec::varied(format!("campaign_{k}"), 7000 + k as u64, 80.0);
        for (j, (_, f)) in faults(FAULT_TIME).into_iter().enumerate() {
            let rec = simulate(
                &d,
                &RunSpec {
                    fault: Some(f),
                    ..base.clone()
                },
            )?;
            let delay = |i: usize| {
                if alarm(&rec, i, 0.0).is_some_and(|t| t < FAULT_TIME) {
                    f64::NEG_INFINITY
                } else {
                    alarm(&rec, i, FAULT_TIME).map_or(f64::INFINITY, |t| t - FAULT_TIME)
                }
            };
            campaign[j].1.push(delay(CHOSEN));
            campaign_or[j].push(delay(COMBINED));
        }
    }
    let stats = |v: &[f64], within: f64| {
        let mut s = v.to_vec();
        s.sort_by(f64::total_cmp);
        let finite = |x: f64| {
            if x.is_finite() {
                json!((x * 1000.0).round() / 1000.0)
            } else {
                serde_json::Value::Null
            }
        };
        json!({
            "runs": s.len(),
            "delays_s": s.iter().map(|x| finite(*x)).collect::<Vec<_>>(),
            "median_delay_s": finite(s[s.len() / 2]),
            "within_criterion": s.iter().filter(|x| **x >= 0.0 && **x <= within).count(),
            "criterion_s": within,
            "early_alarms": s.iter().filter(|x| **x == f64::NEG_INFINITY).count(),
            "missed": s.iter().filter(|x| **x == f64::INFINITY).count(),
        })
    };
    let campaign_json = json!({
        "stuck": stats(&campaign[0].1, STUCK_CRITERION),
        "gain95": stats(&campaign[1].1, GAIN_CRITERION),
        "window_or_loss": {
            "stuck": stats(&campaign_or[0], STUCK_CRITERION),
            "gain95": stats(&campaign_or[1], GAIN_CRITERION),
        },
    });

    let delay_of = |k: usize| records[k].2[CHOSEN].map(|t| t - FAULT_TIME);
    let (stuck_delay, gain_delay) = (delay_of(0), delay_of(1));
    out.check(
        "stuck_detected_immediately",
        !records[0].3 && stuck_delay.is_some_and(|x| x <= STUCK_CRITERION),
        format!(
            "chosen detector: alarm {} after the onset at {FAULT_TIME} s (criterion ≤ {STUCK_CRITERION} s; book: immediate); campaign: {} of {} runs within {STUCK_CRITERION} s",
            stuck_delay.map_or("never".into(), |x| format!("{x:.2} s")),
            campaign_json["stuck"]["within_criterion"],
            n_campaign
        ),
    );
    out.check(
        "gain95_detected",
        !records[1].3 && gain_delay.is_some_and(|x| x <= GAIN_CRITERION),
        format!(
            "chosen detector: alarm {} after the onset (criterion ≤ {GAIN_CRITERION} s; book: 2 s); campaign: {} of {} runs within {GAIN_CRITERION} s",
            gain_delay.map_or("never".into(), |x| format!("{x:.2} s")),
            campaign_json["gain95"]["within_criterion"],
            n_campaign
        ),
    );
    let (early, missed): (usize, usize) =
        campaign
            .iter()
            .flat_map(|c| c.1.iter())
            .fold((0, 0), |(e, m), x| {
                (
                    e + usize::from(*x == f64::NEG_INFINITY),
                    m + usize::from(*x == f64::INFINITY),
                )
            });
    // Reported, not a criterion: the validation run is one manoeuvre; the
    // campaign shows how the delays spread over others.
    out.check(
        "campaign_no_alarm_before_onset",
        early == 0,
        format!(
            "chosen detector on {n_campaign} other runs × 2 faults: {early} alarms before the onset; reported: {missed} faults not detected by 80 s; delays [s] stuck {}, 95 % {} (variant J_T or θ̂: 95 % {})",
            campaign_json["stuck"]["delays_s"],
            campaign_json["gain95"]["delays_s"],
            campaign_json["window_or_loss"]["gain95"]["delays_s"]
        ),
    );
    out.check(
        "validation_fault_free_no_alarm",
        free_alarm[CHOSEN].is_none(),
        format!(
            "same manoeuvre without fault: max J_T/J_th = {:.3}, max θ̂/θ_th = {:.3}",
            free.max_after(&free.j_window, BAND_WARMUP) / thresholds[WINDOW],
            free.max_after(&free.theta, BAND_WARMUP) / thresholds[LOSS]
        ),
    );

    // ---- Files.
    for (name, rec, _, _) in &records {
        out.add_csv(
            format!("fault_{name}.csv"),
            &[
                ("t_s", &rec.t),
                ("delta_d_rad", &rec.delta_d),
                ("delta_rad", &rec.delta),
                ("delta_model_rad", &rec.delta_model),
                ("vx_mps", &rec.vx),
                ("vx_hat_mps", &rec.vx_hat),
                ("vx_detector_mps", &rec.vx_detector),
                ("r_meas_radps", &rec.r),
                ("r_hat_radps", &rec.r_hat),
                ("residual_radps", &rec.residual),
                ("residual_band_radps", &rec.residual_band),
                ("j_book_rad2ps2", &rec.j_book),
                ("j_book_raw_input_rad2ps2", &rec.j_book_raw),
                ("j_window_rad2ps2", &rec.j_window),
                ("theta_loss", &rec.theta),
            ],
        )?;
    }
    let bands: Vec<f64> = BOOK_TABLE_4_1.iter().map(|b| b.0).collect();
    let book: Vec<f64> = BOOK_TABLE_4_1.iter().map(|b| b.1).collect();
    out.add_csv(
        "table_4_1.csv",
        &[("band_hz", &bands), ("beta", &betas), ("book_beta", &book)],
    )?;
    figures(&mut out, &model, &d, &records, &thresholds)?;

    // ---- Markdown and summary.
    let mut md = String::new();
    md.push_str("## Chapter 4 — mixed H−/H∞ steering-actuator fault detector\n\n");
    md.push_str("Table 4.1 — maximal β (Corollary 4.1, γ = 100), certified, and the dense frequency sweep of the frozen residual system:\n\n");
    md.push_str("| band [Hz] | [−0.1, 0.1] | [−0.5, 0.5] | [−10, 10] |\n|---|---|---|---|\n");
    let row = |label: &str, f: &dyn Fn(usize) -> String| {
        let label = label.replace('|', "\\|");
        format!("| {label} | {} | {} | {} |\n", f(0), f(1), f(2))
    };
    md.push_str(&row("β* (this vehicle)", &|k| format!("{:.4}", betas[k])));
    md.push_str(&row("β* (book)", &|k| format!("{:.4}", book[k])));
    md.push_str(&row("min |G_f| on the band (sweep)", &|k| {
        format!(
            "{:.4}",
            table[k]["sweep_min_fault_gain"]
                .as_f64()
                .unwrap_or(f64::NAN)
        )
    }));
    md.push_str(&row("max |G_d| on the band (sweep)", &|k| {
        format!(
            "{:.4}",
            table[k]["sweep_max_disturbance_gain"]
                .as_f64()
                .unwrap_or(f64::NAN)
        )
    }));
    md.push_str(&format!(
        "\nβ* decreases as the band widens, as in Table 4.1. The 0.5 Hz design is used online.\n\n\
         Residual evaluations, thresholds (4.19) = factor × max over {n_cal} fault-free calibration runs of {dur_free} s, \
         false alarms (4.20) on {n_eval} other fault-free runs, and the validation run (book-like: random steering, then \
         left/right steering from 40 s; faults from {FAULT_TIME} s). The chosen detector is the band-limited \
         sliding-window J_T with a fixed threshold; the others are reported side by side:\n\n"
    ));
    md.push_str("| evaluation | threshold | factor | false alarms | stuck delay [s] | 95 % delay [s] |\n|---|---|---|---|---|---|\n");
    for (i, key) in VARIANT_KEYS.iter().enumerate() {
        let (th, fac, fa) = if i == COMBINED {
            (
                "J_T and θ̂ rows".to_string(),
                "–".to_string(),
                false_alarms[CHOSEN],
            )
        } else {
            (
                format!("{:.3e}", thresholds[i]),
                format!("{}", VARIANTS[i].factor),
                false_alarms[i],
            )
        };
        let dl = |k: usize| {
            records[k].2[i].map_or("not detected".into(), |t| format!("{:.2}", t - FAULT_TIME))
        };
        md.push_str(&format!(
            "| {} (`{key}`) | {th} | {fac} | {fa} of {n_eval} | {} | {} |\n",
            VARIANT_LABELS[i],
            dl(0),
            dl(1)
        ));
    }
    md.push_str(&format!(
        "\nBook: stuck detected immediately, 95 % fault 2 s after the onset. Fault campaign on {n_campaign} other varied runs \
         (the steering phase at the onset is random, half of the runs have no slalom): chosen detector J_T — stuck delays {}, \
         95 % delays {}; variant J_T or θ̂ — 95 % delays {} (s, sorted; null = not detected by 80 s). \
         The validation run's 95 % delay is favourable compared with the campaign: the 5 % loss is detected quickly only \
         while the steering is strong; the θ̂ variant detects it on more runs, {}.\n",
        campaign_json["stuck"]["delays_s"],
        campaign_json["gain95"]["delays_s"],
        campaign_json["window_or_loss"]["gain95"]["delays_s"],
        if n_holdout > 0 {
            format!(
                "but raised a false alarm on {} of {n_holdout} hold-out runs (the chosen J_T on {})",
                holdout_alarms[1], holdout_alarms[0]
            )
        } else {
            "its hold-out false alarms are counted in full mode".to_string()
        }
    ));
    md.push('\n');
    md.push_str(&out.markdown);
    out.markdown = md;
    let variants_json: serde_json::Map<String, serde_json::Value> = VARIANT_KEYS
        .iter()
        .enumerate()
        .map(|(i, key)| {
            let v = if i == COMBINED {
                json!({ "false_alarms": false_alarms[COMBINED] })
            } else {
                json!({
                    "threshold": thresholds[i],
                    "factor": VARIANTS[i].factor,
                    "max_calibration": cal_max[i],
                    "warmup_s": VARIANTS[i].warmup,
                    "false_alarms": false_alarms[i],
                    "eval_runs_above_calibration_max": above_cal[i],
                    "max_eval_over_threshold": worst[i],
                })
            };
            ((*key).to_string(), v)
        })
        .collect();
    out.summary = json!({
        "model": {
            "m": model.m, "lf": model.lf, "lr": model.lr, "iz": model.iz,
            "cf": model.cf, "cr": model.cr, "dcf": model.dcf, "dcr": model.dcr,
            "v_min": model.v_min, "v_max": model.v_max, "kappa": model.kappa,
        },
        "table_4_1": table,
        "poles": {
            "plant_disk_ratio": v.worst_disks.0,
            "error_disk_ratio": v.worst_disks.1,
        },
        "evaluation": {
            "speed_fusion_s": EVALUATION.speed_fusion_s,
            "lowpass_hz": EVALUATION.lowpass_hz,
            "highpass_hz": EVALUATION.highpass_hz,
            "window_s": EVALUATION.window_s,
            "loss_window_s": EVALUATION.loss_window_s,
            "loss_gate_radps": EVALUATION.loss_gate,
        },
        "calibration": { "runs": n_cal, "duration_s": dur_free },
        "false_alarm_runs": { "runs": n_eval, "duration_s": dur_free },
        "holdout": {
            "runs": n_holdout,
            "false_alarms": { "window": holdout_alarms[0], "loss": holdout_alarms[1] },
            "max_over_threshold": { "window": holdout_worst[0], "loss": holdout_worst[1] },
        },
        "chosen_detector": VARIANT_KEYS[CHOSEN],
        "variants": variants_json,
        "faults": {
            "t_f": FAULT_TIME,
            "stuck": fault_json.get("stuck"),
            "gain95": fault_json.get("gain95"),
            "book_delay_s": { "stuck": BOOK_DELAYS[0].1, "gain95": BOOK_DELAYS[1].1 },
            "criteria_s": { "stuck": STUCK_CRITERION, "gain95": GAIN_CRITERION },
            "validation_fault_free_alarm": opt(free_alarm[CHOSEN]),
            "campaign": campaign_json,
        },
    });
    Ok(out)
}

/// Index of the chosen detector in [`VARIANT_KEYS`]: the band-limited
/// sliding-window `J_T` with its fixed threshold.
pub const CHOSEN: usize = WINDOW;
const WINDOW: usize = 2;
const LOSS: usize = 3;
const COMBINED: usize = 4;

/// Keys of the detector variants in `summary.json` (`variants.<key>`, `faults.<fault>.<key>`).
pub const VARIANT_KEYS: [&str; 5] = ["book_raw_input", "book", "window", "loss", "window_or_loss"];
const VARIANT_LABELS: [&str; 5] = [
    "(4.18) from t = 0, raw δ_d (book-literal)",
    "(4.18) from t = 0, servo-model input",
    "chosen: band-limited J_T, T = 1 s, fixed threshold",
    "variant: loss statistic θ̂ (input-dependent threshold)",
    "variant: J_T or θ̂",
];

/// A single-statistic variant: which trace, its warm-up and threshold factor.
struct Variant {
    warmup: f64,
    factor: f64,
    pick: fn(&RunRecord) -> &[f64],
}

impl Variant {
    fn stat<'a>(&self, r: &'a RunRecord) -> &'a [f64] {
        (self.pick)(r)
    }
}

const VARIANTS: [Variant; 4] = [
    Variant {
        warmup: WARMUP,
        factor: THRESHOLD_FACTOR,
        pick: |r| &r.j_book_raw,
    },
    Variant {
        warmup: WARMUP,
        factor: THRESHOLD_FACTOR,
        pick: |r| &r.j_book,
    },
    Variant {
        warmup: BAND_WARMUP,
        factor: THRESHOLD_FACTOR,
        pick: |r| &r.j_window,
    },
    Variant {
        warmup: BAND_WARMUP,
        factor: LOSS_THRESHOLD_FACTOR,
        pick: |r| &r.theta,
    },
];

fn alarm_of(rec: &RunRecord, i: usize, threshold: f64, from: f64) -> Option<f64> {
    let v = &VARIANTS[i];
    rec.first_above(v.stat(rec), threshold, from, v.warmup)
}

/// The validation run of §4.4 (80 s, speed 3–7 m/s, random steering at
/// the RMS cap of [`linear_range`] for 7 m/s, then repeated left/right
/// steering from 40 s at 0.35 Hz with the same RMS, so that the driver
/// keeps steering after `t_f` with angles of the size of Fig. 4.10's).
pub fn validation_spec() -> RunSpec {
    let (rms_cap, clip) = scenario::linear_range(7.0);
    RunSpec {
        name: "validation".into(),
        seed: 9001,
        duration: 80.0,
        steer_rms: rms_cap,
        clip,
        cutoff_hz: 0.5,
        speed: (3.0, 7.0),
        fault: None,
        slalom: Some(scenario::Slalom {
            start: 40.0,
            freq_hz: 0.35,
            amplitude: (std::f64::consts::SQRT_2 * rms_cap).min(clip),
        }),
    }
}

fn figures(
    out: &mut ChapterOutput,
    model: &DetectorModel,
    d: &DetectorDesign,
    records: &[(&str, RunRecord, [Option<f64>; 5], bool)],
    thresholds: &[f64; 4],
) -> Result<(), AppError> {
    for (name, rec, times, _) in records {
        let title = match *name {
            "stuck" => "Case 1: stuck steering actuator from 58.3 s",
            _ => "Case 2: actuator delivers 95 % of the commanded angle from 58.3 s",
        };
        let t_end = rec.t.last().copied().unwrap_or(80.0);
        let within = |x: &[f64], lo: f64, hi: f64| -> Vec<(f64, f64)> {
            rec.t
                .iter()
                .zip(x)
                .filter(|(t, _)| **t >= lo && **t <= hi)
                .map(|(t, x)| (*t, *x))
                .collect()
        };
        let zoom = |x: &[f64]| within(x, 50.0, t_end);
        let scaled = |x: &[f64], th: f64| -> Vec<f64> { x.iter().map(|v| v / th).collect() };
        let cap = 4.0;
        let clip = |v: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
            v.into_iter().map(|(t, x)| (t, x.min(cap))).collect()
        };
        let jw = scaled(&rec.j_window, thresholds[WINDOW]);
        let th = scaled(&rec.theta, thresholds[LOSS]);
        let jb = scaled(&rec.j_book, thresholds[1]);
        // The alarm as a solid coloured line (the reference lines share one colour).
        let alarm_line = |p: Panel, t: Option<f64>| match t {
            Some(t) => p.series(
                Series::line(
                    format!(
                        "alarm of the chosen detector {t:.2} s (delay {:.2} s)",
                        t - FAULT_TIME
                    ),
                    vec![(t, 0.0), (t, cap * 1.05)],
                )
                .colour(3),
            ),
            None => p,
        };
        let stats_panel = |lo: f64, hi: f64, title: String| {
            let p = Panel::new("t [s]", "statistic / its threshold")
                .title(title)
                .series(Series::line(
                    "chosen: J_T / J_th (band-limited, T = 1 s)",
                    clip(within(&jw, lo, hi)),
                ))
                .series(Series::line(
                    "variant: θ̂ / θ_th (loss statistic)",
                    clip(within(&th, lo, hi)),
                ))
                .series(Series::dashed(
                    "book J (4.18) / its threshold",
                    clip(within(&jb, lo, hi)),
                ))
                .hline(1.0, "threshold")
                .vline(FAULT_TIME, "fault onset 58.3 s")
                .x_range(lo, hi)
                .y_range(0.0, cap * 1.05);
            alarm_line(p, times[CHOSEN])
        };
        let p_stats = stats_panel(
            50.0,
            t_end,
            format!(
                "chosen detector J_T (J_th = {:.2e} (rad/s)²); variant θ̂ (θ_th = {:.3}); ratios clipped at {cap}",
                thresholds[WINDOW], thresholds[LOSS]
            ),
        );
        let p_zoom = stats_panel(
            FAULT_TIME - 1.0,
            FAULT_TIME + 6.0,
            "zoom on the onset".to_string(),
        );
        let p_res = Panel::new("t [s]", "Rₑ [rad/s]")
            .series(Series::line("residual Rₑ = r − r̂", zoom(&rec.residual)))
            .series(Series::line(
                "band-limited residual",
                zoom(&rec.residual_band),
            ))
            .vline(FAULT_TIME, "fault onset")
            .x_range(50.0, t_end);
        let p_delta = Panel::new("t [s]", "δ [rad]")
            .series(Series::line("commanded δ_d", zoom(&rec.delta_d)))
            .series(Series::dashed("actual δ", zoom(&rec.delta)))
            .vline(FAULT_TIME, "fault onset")
            .x_range(50.0, t_end);
        let j5: Vec<f64> = rec.j_book.iter().map(|j| j * 1e5).collect();
        let p_book = Panel::new("t [s]", "J(t) [10⁻⁵ (rad/s)²]")
            .title("the book's J (4.18) from t = 0 over the whole run (servo-model input, fixed threshold)")
            .series(Series::trace("J(t) (4.18)", &rec.t, &j5))
            .hline(thresholds[1] * 1e5, "its threshold")
            .vline(FAULT_TIME, "fault onset");
        let p_book = match times[1] {
            Some(t) => p_book.vline(t, format!("its alarm {t:.2} s")),
            None => p_book,
        };
        let fig = Figure::new(title)
            .panel(p_stats)
            .panel(p_zoom)
            .panel(p_res)
            .panel(p_delta)
            .panel(p_book);
        out.add_figure(&format!("fault_{name}"), &fig)?;
    }
    // Pole map: plant poles in disk 1, error poles in disk 2.
    let mut plant = Vec::new();
    let mut error = Vec::new();
    for k in 0..=30 {
        let vx = model.v_min + (model.v_max - model.v_min) * k as f64 / 30.0;
        for (n1, m1) in [
            (-1.0, -1.0),
            (1.0, 1.0),
            (0.0, 0.0),
            (-1.0, 1.0),
            (1.0, -1.0),
        ] {
            let p = FrozenPoint { vx_hat: vx, n1, m1 };
            let (ap, _) = model
                .uncertain_plant(&p)
                .map_err(AppError::design("pole map"))?;
            let (an, _) = model.nominal(vx).map_err(AppError::design("pole map"))?;
            let l = d.gain(vx).map_err(AppError::design("pole map"))?;
            let ae = &an - &l * lpvev_lpv::synthesis::fault_detector::model::c_y();
            for (m, dst) in [(&ap, &mut plant), (&ae, &mut error)] {
                if let Ok(ev) = m.eigenvalues() {
                    dst.extend(ev.iter().map(|l: &faer::c64| (l.re, l.im)));
                }
            }
        }
    }
    let [s1, r1, s2, r2] = d.disks;
    let zoom_lo = plant
        .iter()
        .chain(&error)
        .map(|p| p.0)
        .fold(0.0f64, f64::min)
        * 1.1;
    let zoom_im = plant
        .iter()
        .chain(&error)
        .map(|p| p.1.abs())
        .fold(1.0f64, f64::max)
        * 1.5;
    let fig =
        Figure::new("Pole map of the 0.5 Hz design over v̂x ∈ [1, 10] m/s and the uncertainty set")
            .panel(
                Panel::new("Re λ [1/s]", "Im λ [1/s]")
                    .title("the two disks of Theorem 4.2")
                    .series(Series::crosses("plant poles (disk 1)", plant.clone()))
                    .series(Series::points(
                        "error poles λ(Ā − L C_y) (disk 2)",
                        error.clone(),
                    ))
                    .circle(-s1, 0.0, r1, "disk 1: centre −1000, radius 1000")
                    .circle(-s2, 0.0, r2, "disk 2: centre −800, radius 800")
                    .equal_aspect(),
            )
            .panel(
                Panel::new("Re λ [1/s]", "Im λ [1/s]")
                    .title("zoom on the poles")
                    .series(Series::crosses("plant poles", plant))
                    .series(Series::points("error poles", error))
                    .x_range(zoom_lo, -0.02 * zoom_lo)
                    .y_range(-zoom_im, zoom_im),
            );
    out.add_figure("pole_map", &fig)?;
    Ok(())
}
