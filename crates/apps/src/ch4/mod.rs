//! Chapter 4: steering-actuator fault detection with the mixed
//! finite-frequency H−/H∞ detector (Theorems 4.2, 4.4, 4.6, Corollary 4.1;
//! docs/theory/ch4.md) on the nonlinear EGV with the AFS actuator (`egv_ch4`).
//!
//! Pipeline:
//! 1. design model from the simulator's parameters: `m, lf, lr, Iz` of the
//!    preset, `cf, cr` = its small-slip axle stiffnesses, `Δc = 0.2 c`
//!    (docs/theory/ch4.md#defaults), `vx ∈ [1, 10]` m/s, `κ = 0.1`;
//! 2. Corollary 4.1 (maximal `β` at `γ = 100`, the book's `λ`'s and disks)
//!    for the bands 0.1, 0.5 and 10 Hz (Table 4.1), each certified (LMI
//!    margins + frozen-point verification) and re-checked here by a dense
//!    sweep (20 001 frequencies) of the frozen residual system;
//! 3. the detector (4.16) online at 100 Hz with several residual
//!    evaluations side by side ([`DetectorBank`]); fixed thresholds (4.19)
//!    `= factor × max_{t ≥ t_w}` of each statistic over 100 fault-free
//!    **calibration** runs; false alarms (4.20) counted on 50 **other**
//!    fault-free runs and, in full mode, on 100 **hold-out** runs on seeds
//!    never used while choosing a setting;
//! 4. the two faults of Section 4.4 from `t_f = 58.3` s (stuck actuator; 95 % of
//!    the commanded angle) on a book-like validation run, and on the
//!    **campaign** of other varied manoeuvres (random steering phase at
//!    `t_f`; 32 in full mode, 8 in quick mode), whose detection rates decide
//!    the detection claims (docs/theory/ch4.md#campaign).
//!
//! # The chosen detector
//!
//! The detector (4.16) scheduled on the measured speed `v̂x` fused with the
//! longitudinal accelerometer ([`evaluation::SpeedFusion`], `τ` = 2 s);
//! its residual `Rₑ` through a 1 Hz Butterworth low-pass and a 0.05 Hz
//! high-pass (`R_b`); the sliding-window form of (4.18)
//! `J_T(t) = (1/T) ∫_{t−T}^{t} R_b²` with `T` = 1 s; the fixed threshold
//! (4.19) `J_th` = [`THRESHOLD_FACTOR`] (= 2) × the largest `J_T` over the
//! calibration runs; the decision (4.20).  The book-form detection claims
//! use it.
//! Reported side by side (markdown table, `variants.*`): the book's `J`
//! (4.18) from `t = 0` with the raw `δ_d` and with the servo-model input,
//! and the variant `θ̂(t) = ∫ R_b s / ∫ s²` (window 3 s, `s` = the filtered
//! residual of a complete steering loss; the test `∫ R_b s > θ_th ∫ s²` is
//! an input-dependent threshold, factor [`LOSS_THRESHOLD_FACTOR`] = 1),
//! alone and or-ed with `J_T`, and the loss CUSUM
//! `g_k = max(0, g_{k−1} + s_k (R_b − θ₁ s_k/2))` (`θ₁` = 0.07, factor
//! [`CUSUM_THRESHOLD_FACTOR`]), alone and or-ed with `J_T`: the detector
//! beyond the book ([`BEYOND`], docs/theory/ch4.md#loss-cusum).
//!
//! # Steps
//!
//! [`run`] runs the steps in this order, each in its own file: identify
//! and design (`design`: the design model, Table 4.1 with its certificates
//! and dense sweeps), calibrate (`thresholds`: the thresholds (4.19) and
//! the false alarms (4.20) of every variant in `variants`), simulate
//! (`faults`: the validation runs with and without fault, the campaign,
//! the detection checks), tabulate (`report`: CSV files, markdown,
//! `summary.json`) and plot (`figures`).  The online detector is
//! `lpvev_rt::fault_detector` ([`OnlineDetector`]).
//!
//! Why the book's evaluation misses the 95 % fault on varied manoeuvres,
//! and what the chosen evaluation still misses, is discussed with its
//! numbers in `docs/theory/ch4.md`; the generated report gives the numbers
//! of each run.
//!
//! # Deviations from the book
//!
//! The detector is designed for the simulator's vehicle (the book's
//! identified data are not printed) and fed the nominal actuator
//! response; these and the other changes, with the numbers behind them,
//! are in docs/theory/ch4.md#corrections and docs/theory/ch4.md#results.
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
//! | `table_4_1[k].tightness` | `β* / min |G_f|` (≤ 1; docs/theory/ch4.md#tightness) | – |
//! | `table_4_1[k].lmi_margin` | tightest strict-LMI margin (scaled LMIs) | – |
//! | `table_4_1[k].design_s` | wall time of the design incl. verification | s |
//! | `poles.plant_disk_ratio`, `poles.error_disk_ratio` | largest `|λ + ς|/r` over the frozen points (≤ 1 inside) | – |
//! | `evaluation.speed_fusion_s` | time constant of the speed fusion with `a_x` (0: raw `v̂x`) | s |
//! | `evaluation.{lowpass_hz,highpass_hz}` | residual band filter | Hz |
//! | `evaluation.window_s`, `evaluation.loss_window_s` | windows of `J_T` and `θ̂` | s |
//! | `evaluation.loss_gate_radps` | activity gate `s_min` of `θ̂` | rad/s |
//! | `evaluation.cusum_theta1` | lost fraction `θ₁` the loss CUSUM is tuned to | – |
//! | `calibration.runs`, `calibration.duration_s` | calibration set of the thresholds (4.19) | –, s |
//! | `false_alarm_runs.runs`, `false_alarm_runs.duration_s` | evaluation set of the false alarms (4.20) | –, s |
//! | `holdout.runs` | hold-out fault-free runs (full mode; 0 in quick mode), also counted for false alarms | – |
//! | `chosen_detector`, `beyond_detector` | keys of the variants of the book-form and the beyond-the-book detection claims | – |
//! | `variants.<v>.false_alarms` | fault-free runs (evaluation + hold-out) with at least one alarm | – |
//! | `variants.<v>.false_alarms_evaluation`, `.false_alarms_holdout` | the same per set | – |
//! | `variants.<v>.threshold` | threshold (4.19) = `factor` × `max_calibration` (single statistics) | (rad/s)² or – |
//! | `variants.<v>.factor`, `variants.<v>.max_calibration` | safety factor; max of the statistic over the calibration runs after `t_w` | –, (rad/s)² or – |
//! | `variants.<v>.warmup_s` | warm-up `t_w` | s |
//! | `variants.<v>.free_runs_above_calibration_max` | fault-free runs exceeding the factor-1 threshold | – |
//! | `variants.<v>.max_free_over_threshold` | largest max statistic / threshold over the fault-free runs | – |
//! | `faults.t_f` | fault onset | s |
//! | `faults.{stuck,gain95}.<v>.detection_time_s` | first alarm after `t_f` on the validation run (null: none) | s |
//! | `faults.{stuck,gain95}.<v>.delay_s` | detection time − `t_f` (null: none) | s |
//! | `faults.{stuck,gain95}.<v>.alarm_before_fault` | an alarm before `t_f` | bool |
//! | `faults.book_delay_s.{stuck,gain95}` | the book's detection delays (Figs. 4.11–4.12) | s |
//! | `faults.criteria_s.{stuck,gain95}` | acceptance delays | s |
//! | `faults.validation_fault_free_alarm` | first alarm of the chosen detector on the validation run without fault (null: none) | s |
//! | `faults.campaign.runs`, `.first_seed`, `.fault_free_runs` | campaign manoeuvres per fault, their first seed, fault-free runs counting false alarms | – |
//! | `faults.campaign.required_rate`, `.criteria_s.{stuck,gain95}` | share of the manoeuvres a detection claim needs within the criterion; the criteria | –, s |
//! | `faults.campaign.{stuck,gain95}.<v>.delays_s` | sorted delays (null: early alarm, listed first, or missed) | s |
//! | `faults.campaign.{stuck,gain95}.<v>.within_criterion`, `.detection_rate` | manoeuvres detected within the criterion; their share | – |
//! | `faults.campaign.{stuck,gain95}.<v>.median_delay_s`, `.worst_delay_s` | median and largest delay (null: a missed one decides it) | s |
//! | `faults.campaign.{stuck,gain95}.<v>.early_alarms`, `.missed`, `.false_alarms` | manoeuvres alarmed before `t_f`; not detected by 80 s; fault-free runs alarmed | – |
//! | `faults.campaign.gain95_signature_rms_3s_radps` | per manoeuvre, RMS of the loss signature `s` over the 3 s after `t_f` | rad/s |
//! | `faults.campaign.gain95_signature_rms_needed_radps` | the RMS a noise-free residual needs to lift `g` from 0 to its threshold in 3 s | rad/s |
//!
//! `<v>` is one of `book_raw_input` ((4.18) from 0 with the raw `δ_d`),
//! `book` ((4.18) from 0, servo-model input), `window` (`J_T`, the chosen
//! detector), `loss` (`θ̂`), `loss_cusum` (`g`), `window_or_loss` and
//! `window_or_cusum` (the detector beyond the book).
//!
//! # summary.json keys of the certificates' tightness
//!
//! (docs/theory/ch4.md#tightness; the frozen grid is `TRUE_PEAK_GRID` of
//! `lpvev_lpv::synthesis::fault_detector::tightness`: 41 speeds × 5 values
//! of `N₁` × 5 of `m₁`)
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `table_4_1[k].gamma` | the fixed H∞ level `γ` of Corollary 4.1 | – |
//! | `table_4_1[k].gamma_over_true_peak`, `.gamma_tightness` | `γ` / the true band peak of `|G_d|` over the frozen grid; the record (`certified`, `true_peak`, `ratio`, `how`) | – |
//! | `table_4_1[k].least_gamma` | the least `γ` of Thm 4.6 (4.49) with the designed `G₂ᵢ`, `L̃ᵢ` fixed | – |
//! | `table_4_1[k].least_gamma_over_true_peak`, `.least_gamma_tightness` | that `γ` / the same true peak; its record | – |
//! | `table_4_1[k].true_min_over_beta`, `.beta_tightness` | the true band minimum of `|G_f|` over the frozen grid / `β*` (≥ 1); its record (`certified` = `β*`, `true_peak` = the true minimum) | – |
//! | `table_4_1[k].tightness_s` | wall time of the sweep, the cross-checks and the least `γ` | s |

mod design;
mod detector;
pub mod evaluation;
mod faults;
mod figures;
mod report;
mod scenario;
mod thresholds;
mod variants;

use crate::error::AppError;
use crate::output::ChapterOutput;
use crate::RunOptions;

pub use design::{dense_sweep, design, design_model};
pub use detector::{detector_data, OnlineDetector, Sample};
pub use scenario::{
    faults, linear_range, manoeuvre, simulate, simulate_with, ActuatorModel, BankSample,
    DetectorBank, EvaluationSettings, RunRecord, RunSpec, Slalom, DETECTOR_STEP, EVALUATION,
    FADE_IN, PLANT_STEP, SLALOM_BLEND,
};
pub use variants::{BEYOND, CHOSEN, VARIANT_KEYS};

/// Fault onset of Section 4.4 `[s]`.
pub const FAULT_TIME: f64 = 58.3;
/// Warm-up `t_w` of the evaluation (docs/theory/ch4.md#defaults) `[s]`.
pub const WARMUP: f64 = 1.0;

/// Safety factor on the calibrated threshold, fixed before any evaluation
/// run: `J_th = 2 · max J` over the calibration runs.  With factor 1 the
/// expected number of evaluation runs exceeding the largest of `N`
/// calibration maxima is `M/(N + 1)` for `M` exchangeable runs (≈ 1 for
/// 50 + 50 runs), so "no false alarm" would be luck; the factor-1 count is
/// reported too.
pub const THRESHOLD_FACTOR: f64 = 2.0;

/// Threshold factor of the loss statistic `θ̂` (the default 1.0 of docs/theory/ch4.md#residual).
pub const LOSS_THRESHOLD_FACTOR: f64 = 1.0;

/// Threshold factor of the loss CUSUM `g` (chosen with its `θ₁` on the
/// development seeds, docs/theory/ch4.md#loss-cusum).
pub const CUSUM_THRESHOLD_FACTOR: f64 = 1.75;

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

fn opt(x: Option<f64>) -> serde_json::Value {
    x.map_or(serde_json::Value::Null, |v| serde_json::json!(v))
}

/// Runs the chapter-4 application (see the module documentation): design
/// and verify (Table 4.1), calibrate the thresholds and count false
/// alarms, simulate the faults, then tabulate and plot.
pub fn run(opts: &RunOptions) -> Result<ChapterOutput, AppError> {
    let mut out = ChapterOutput::new(
        "ch4",
        "Steering-actuator fault detection with the mixed finite-frequency H−/H∞ detector",
    );
    let model = design_model();
    let (table, mut designs) = design::table_4_1(&mut out, &model, opts.quick)?;
    let betas: Vec<f64> = designs.iter().map(|d| d.beta).collect();
    let d = designs.swap_remove(1);
    let v = &d.verification;
    out.check(
        "two_disk_d_stability",
        v.worst_disks.0 <= 1.0 && v.worst_disks.1 <= 1.0 && v.worst_lyapunov < 0.0,
        format!(
            "largest |λ + ς|/r: plant {:.4}, error {:.4}; Lyapunov derivative λmax {:.3e} (a constraint the \
             design model's own poles meet as well, so it re-verifies the certificate's region and does not \
             measure what the detector adds: the true-peak and true-minimum checks above do)",
            v.worst_disks.0, v.worst_disks.1, v.worst_lyapunov
        ),
    );
    let counts = thresholds::RunCounts::new(opts.quick);
    let cal = thresholds::calibrate(&d, counts)?;
    thresholds::check(&mut out, &cal);
    let fr = faults::simulate_faults(&d, &cal.thresholds, counts.n_campaign)?;
    faults::check(&mut out, &fr, &cal);
    report::files(&mut out, &fr, &betas)?;
    figures::figures(&mut out, &model, &d, &fr.records, &cal.thresholds)?;
    report::markdown(&mut out, &table, &cal, &fr);
    out.summary = report::summary(&model, table, v, &cal, &fr);
    Ok(out)
}

/// The validation run of Section 4.4 (80 s, speed 3–7 m/s, random steering at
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
