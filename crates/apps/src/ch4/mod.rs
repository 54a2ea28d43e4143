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
//! 3. threshold (4.19) `J_th = max_{t ≥ t_w} J(t)` over a **calibration**
//!    set of fault-free runs; false alarms (4.20) counted on a **separate**
//!    evaluation set of fault-free runs (other seeds, other manoeuvres);
//! 4. the two faults of §4.4 from `t_f = 58.3` s (stuck actuator; 95 % of
//!    the commanded angle) on a validation manoeuvre, detection times.
//!
//! Deviations from the book: the identified vehicle data are not printed,
//! so the detector is designed for the simulator's vehicle (values above);
//! the faults are injected into the simulated actuator instead of recorded
//! data (spec Part D); the threshold carries the safety factor [`THRESHOLD_FACTOR`] = 2 (spec default 1.0);
//! the detector's input is `δ_d` passed through the nominal model of the
//! position servo (first-order lag `τ = 0.05` s with its rate limit) —
//! the book feeds `δ_d` directly.  Both are run side by side on every
//! simulation (each with its own threshold from the same calibration runs)
//! and reported, so the effect of this choice is visible in the summary:
//! with the raw `δ_d`, the servo lag alone (`δ − δ_d ≈ −τ δ̇_d`, about
//! 0.003–0.005 rad RMS on these manoeuvres) is as large as the 5 % fault.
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
//! | `threshold.j_th` | `J_th` (4.19) = `factor` × `max_j_calibration` | (rad/s)² |
//! | `threshold.factor` | safety factor [`THRESHOLD_FACTOR`] | – |
//! | `threshold.max_j_calibration` | `max_{t ≥ t_w} J(t)` over the calibration runs | (rad/s)² |
//! | `threshold.max_j_calibration_raw_input` | the same for the book-literal detector | (rad/s)² |
//! | `threshold.j_th_raw_input` | the same for the book-literal detector fed with the raw `δ_d` | (rad/s)² |
//! | `threshold.warmup_s` | warm-up `t_w` | s |
//! | `threshold.calibration_runs`, `threshold.calibration_duration_s` | size of the calibration set | –, s |
//! | `false_alarms.runs`, `false_alarms.duration_s` | size of the evaluation set | –, s |
//! | `false_alarms.count` | evaluation runs with at least one alarm | – |
//! | `false_alarms.count_above_factor_1` | evaluation runs whose `max J` exceeds `max_j_calibration` | – |
//! | `false_alarms.count_raw_input` | the same for the book-literal detector (its own threshold) | – |
//! | `false_alarms.max_j_over_threshold` | largest `max J / J_th` over the evaluation runs | – |
//! | `faults.t_f` | fault onset | s |
//! | `faults.{stuck,gain95}.detection_time_s` | first alarm time (null: none) | s |
//! | `faults.{stuck,gain95}.delay_s` | detection time − `t_f` (null: none) | s |
//! | `faults.{stuck,gain95}.j_end` | `J` at the end of the run | (rad/s)² |
//! | `faults.{stuck,gain95}.alarm_before_fault` | an alarm before `t_f` | bool |
//! | `faults.{stuck,gain95}.raw_input_detection_time_s` | first alarm of the book-literal detector after `t_f` (null: none) | s |
//! | `faults.{stuck,gain95}.raw_input_alarm_before_fault` | an alarm of the book-literal detector before `t_f` | bool |
//! | `faults.book_delay_s.{stuck,gain95}` | the book's detection delays (Figs. 4.11–4.12) | s |
//! | `faults.fault_free_max_j_over_threshold` | same manoeuvre without fault | – |
//! | `faults.gain95_j_end_over_fault_free` | `J` at the end with the 95 % fault / without | – |

mod detector;
mod scenario;

use std::time::Instant;

use lpvev_lpv::synthesis::fault_detector::{
    fault_detector, verify, DetectorDesign, DetectorModel, DetectorSettings, FrozenPoint,
};
use lpvev_vehicle::presets;
use serde_json::json;

use crate::error::AppError;
use crate::output::ChapterOutput;
use crate::plot::{Figure, Panel, Series};
use crate::RunOptions;

pub use detector::{OnlineDetector, Sample};
pub use scenario::{
    faults, linear_range, simulate, ActuatorModel, RunRecord, RunSpec, DETECTOR_STEP, FADE_IN,
    PLANT_STEP,
};

/// Fault onset of §4.4 [s].
pub const FAULT_TIME: f64 = 58.3;
/// Warm-up `t_w` of the evaluation (spec Part D) [s].
pub const WARMUP: f64 = 1.0;

/// Safety factor on the calibrated threshold, fixed before any evaluation
/// run: `J_th = 2 · max J` over the calibration runs.  With factor 1 the
/// expected number of evaluation runs exceeding the largest of `N`
/// calibration maxima is `M/(N + 1)` for `M` exchangeable runs (≈ 1 for
/// 50 + 50 runs), so "no false alarm" would be luck; the factor-1 count is
/// reported too.
pub const THRESHOLD_FACTOR: f64 = 2.0;

/// Table 4.1 of the book: `(band half-width [Hz], β*)`.
pub const BOOK_TABLE_4_1: [(f64, f64); 3] = [(0.1, 0.2049), (0.5, 0.1993), (10.0, 0.0935)];
/// The book's detection delays [s] (Fig. 4.11: immediate; Fig. 4.12: 60.3 − 58.3).
pub const BOOK_DELAYS: [(&str, f64); 2] = [("stuck", 0.0), ("gain95", 2.0)];

/// The design model of the `egv_ch4` simulator vehicle.
pub fn design_model() -> DetectorModel {
    let p = presets::egv_ch4();
    let (cf, cr) = p.derived().axle_cornering_stiffness;
    DetectorModel {
        m: p.m,
        lf: p.lf,
        lr: p.lr,
        iz: p.iz,
        cf,
        cr,
        dcf: 0.2 * cf,
        dcr: 0.2 * cr,
        v_min: 1.0,
        v_max: 10.0,
        kappa: 0.1,
    }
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

    // ---- Threshold from calibration runs, false alarms on other runs.
    let (n_cal, n_eval, dur_free) = if opts.quick {
        (6, 6, 30.0)
    } else {
        (50, 50, 65.0)
    };
    let (mut j_th, mut j_th_raw) = (0.0f64, 0.0f64);
    for k in 0..n_cal {
        let spec = RunSpec::varied(format!("calibration_{k}"), 1000 + k as u64, dur_free);
        let rec = simulate(&d, &spec, (f64::INFINITY, f64::INFINITY), WARMUP)?;
        j_th = j_th.max(rec.max_j_after(WARMUP));
        j_th_raw = j_th_raw.max(rec.max_j_raw_after(WARMUP));
    }
    let (j_max_cal, j_max_cal_raw) = (j_th, j_th_raw);
    j_th *= THRESHOLD_FACTOR;
    j_th_raw *= THRESHOLD_FACTOR;
    let thresholds = (j_th, j_th_raw);
    let mut over_factor_1 = 0usize;
    let (mut false_alarms, mut false_alarms_raw) = (0usize, 0usize);
    let mut worst_ratio = 0.0f64;
    for k in 0..n_eval {
        let spec = RunSpec::varied(format!("evaluation_{k}"), 5000 + k as u64, dur_free);
        let rec = simulate(&d, &spec, thresholds, WARMUP)?;
        if rec.first_alarm_after(0.0).is_some() {
            false_alarms += 1;
        }
        if rec.first_alarm_raw_after(0.0).is_some() {
            false_alarms_raw += 1;
        }
        worst_ratio = worst_ratio.max(rec.max_j_after(WARMUP) / j_th);
        if rec.max_j_after(WARMUP) > j_max_cal {
            over_factor_1 += 1;
        }
    }
    out.check(
        "no_false_alarms",
        false_alarms == 0,
        format!("{false_alarms} of {n_eval} fault-free evaluation runs alarmed (J_th = {THRESHOLD_FACTOR} × {j_max_cal:.4e} from {n_cal} other runs; largest max J/J_th = {worst_ratio:.3}; {over_factor_1} runs above the factor-1 threshold)"),
    );

    // ---- Fault scenarios.
    let (rms_cap, clip) = scenario::linear_range(9.0);
    let validation = RunSpec {
        name: "validation".into(),
        seed: 9001,
        duration: 80.0,
        steer_rms: rms_cap,
        clip,
        cutoff_hz: 0.5,
        speed: (3.0, 9.0),
        fault: None,
    };
    let free = simulate(&d, &validation, thresholds, WARMUP)?;
    let mut fault_json = serde_json::Map::new();
    let mut records = Vec::new();
    for (name, f) in faults(FAULT_TIME) {
        let spec = RunSpec {
            name: name.into(),
            fault: Some(f),
            ..validation.clone()
        };
        let rec = simulate(&d, &spec, thresholds, WARMUP)?;
        let t_det = rec.first_alarm_after(FAULT_TIME);
        let early = rec.first_alarm_after(0.0).is_some_and(|t| t < FAULT_TIME);
        let t_raw = rec.first_alarm_raw_after(FAULT_TIME);
        fault_json.insert(
            name.into(),
            json!({
                "detection_time_s": opt(t_det),
                "delay_s": opt(t_det.map(|t| t - FAULT_TIME)),
                "j_end": rec.j.last().copied().unwrap_or(f64::NAN),
                "alarm_before_fault": early,
                "raw_input_detection_time_s": opt(t_raw),
                "raw_input_alarm_before_fault": rec.first_alarm_raw_after(0.0).is_some_and(|t| t < FAULT_TIME),
            }),
        );
        records.push((name, rec, t_det, early));
    }
    // Checks on the faults.
    let (_, stuck, t_stuck, early_stuck) = &records[0];
    let _ = stuck;
    out.check(
        "stuck_detected_quickly",
        !early_stuck && t_stuck.is_some_and(|t| t - FAULT_TIME <= 5.0),
        format!(
            "alarm at {:?} s (fault at {FAULT_TIME} s; book: immediate)",
            t_stuck
        ),
    );
    let (_, _, t_gain, early_gain) = &records[1];
    let j_ratio_gain = records[1].1.j.last().copied().unwrap_or(0.0)
        / free.j.last().copied().unwrap_or(f64::INFINITY);
    out.check(
        "gain95_raises_j",
        !early_gain && j_ratio_gain > 1.1,
        format!(
            "J(80 s) with the fault / without = {j_ratio_gain:.3}; alarm at {t_gain:?} s (fault at {FAULT_TIME} s; book: 60.3 s)"
        ),
    );
    let free_ratio = free.max_j_after(WARMUP) / j_th;
    out.check(
        "validation_fault_free_no_alarm",
        free.first_alarm_after(0.0).is_none(),
        format!("same manoeuvre without fault: max J/J_th = {free_ratio:.3}"),
    );

    // ---- Files.
    for (name, rec, _, _) in &records {
        let alarm: Vec<f64> = rec
            .alarm
            .iter()
            .map(|&a| if a { 1.0 } else { 0.0 })
            .collect();
        out.add_csv(
            format!("fault_{name}.csv"),
            &[
                ("t_s", &rec.t),
                ("delta_d_rad", &rec.delta_d),
                ("delta_rad", &rec.delta),
                ("vx_mps", &rec.vx),
                ("vx_hat_mps", &rec.vx_hat),
                ("r_meas_radps", &rec.r),
                ("r_hat_radps", &rec.r_hat),
                ("residual_radps", &rec.residual),
                ("j_rad2ps2", &rec.j),
                ("alarm", &alarm),
            ],
        )?;
    }
    let bands: Vec<f64> = BOOK_TABLE_4_1.iter().map(|b| b.0).collect();
    let book: Vec<f64> = BOOK_TABLE_4_1.iter().map(|b| b.1).collect();
    out.add_csv(
        "table_4_1.csv",
        &[("band_hz", &bands), ("beta", &betas), ("book_beta", &book)],
    )?;
    figures(&mut out, &model, &d, &records, j_th)?;

    // ---- Markdown and summary.
    let mut md = String::new();
    md.push_str("## Chapter 4 — mixed H−/H∞ steering-actuator fault detector\n\n");
    md.push_str("Table 4.1 — maximal β (Corollary 4.1, γ = 100), certified, and the dense frequency sweep of the frozen residual system:\n\n");
    md.push_str("| band [Hz] | [−0.1, 0.1] | [−0.5, 0.5] | [−10, 10] |\n|---|---|---|---|\n");
    let row = |label: &str, f: &dyn Fn(usize) -> String| {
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
         Threshold J_th = {j_th:.4e} (rad/s)² = {THRESHOLD_FACTOR} × max of J(t), t ≥ {WARMUP} s, over {n_cal} fault-free calibration runs of {dur_free} s; \
         {false_alarms} false alarms on {n_eval} other fault-free runs with other seeds and manoeuvres (largest max J/J_th = {worst_ratio:.3}; \
         {over_factor_1} of them exceed the factor-1 threshold). The book-literal detector (raw δ_d, no servo model) needs \
         max J = {j_max_cal_raw:.3e} on the same calibration runs, {:.1}× more, and raised {false_alarms_raw} false alarms with its own threshold.\n\n",
        j_max_cal_raw / j_max_cal
    ));
    md.push_str("| fault from 58.3 s | detection time [s] | delay [s] | book delay [s] | book-literal detector [s] |\n|---|---|---|---|---|\n");
    for ((name, _, t, _), (_, book_delay)) in records.iter().zip(BOOK_DELAYS) {
        let raw = fault_json
            .get(*name)
            .and_then(|f| f["raw_input_detection_time_s"].as_f64());
        md.push_str(&format!(
            "| {name} | {} | {} | {book_delay} | {} |\n",
            t.map_or("not detected".into(), |t| format!("{t:.2}")),
            t.map_or("–".into(), |t| format!("{:.2}", t - FAULT_TIME)),
            raw.map_or("not detected".into(), |t| format!("{t:.2}")),
        ));
    }
    md.push_str(&format!(
        "\nThe 95 % fault raises J(80 s) by a factor {j_ratio_gain:.2} over the same manoeuvre without fault; \
         because J (4.18) averages from t = 0 and the threshold covers the whole family of fault-free manoeuvres, \
         this 5 % loss of effectiveness is not enough for an alarm within the run (the book reports 2 s on its recorded data).\n"
    ));
    md.push('\n');
    md.push_str(&out.markdown);
    out.markdown = md;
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
        "threshold": {
            "j_th": j_th,
            "factor": THRESHOLD_FACTOR,
            "max_j_calibration": j_max_cal,
            "max_j_calibration_raw_input": j_max_cal_raw,
            "j_th_raw_input": j_th_raw,
            "warmup_s": WARMUP,
            "calibration_runs": n_cal,
            "calibration_duration_s": dur_free,
        },
        "false_alarms": {
            "runs": n_eval,
            "duration_s": dur_free,
            "count": false_alarms,
            "count_raw_input": false_alarms_raw,
            "count_above_factor_1": over_factor_1,
            "max_j_over_threshold": worst_ratio,
        },
        "faults": {
            "t_f": FAULT_TIME,
            "stuck": fault_json.get("stuck"),
            "gain95": fault_json.get("gain95"),
            "book_delay_s": { "stuck": BOOK_DELAYS[0].1, "gain95": BOOK_DELAYS[1].1 },
            "fault_free_max_j_over_threshold": free_ratio,
            "gain95_j_end_over_fault_free": j_ratio_gain,
        },
    });
    Ok(out)
}

fn figures(
    out: &mut ChapterOutput,
    model: &DetectorModel,
    d: &DetectorDesign,
    records: &[(&str, RunRecord, Option<f64>, bool)],
    j_th: f64,
) -> Result<(), AppError> {
    for (name, rec, t_det, _) in records {
        let title = match *name {
            "stuck" => "Case 1: stuck steering actuator from 58.3 s",
            _ => "Case 2: actuator delivers 95 % of the commanded angle from 58.3 s",
        };
        let mut jp = Panel::new("t [s]", "J(t) [(rad/s)²]")
            .series(Series::trace("J(t) (4.18)", &rec.t, &rec.j))
            .hline(j_th, "threshold J_th")
            .vline(FAULT_TIME, "fault onset");
        if let Some(t) = t_det {
            jp = jp.vline(*t, format!("alarm {t:.2} s"));
        }
        let fig = Figure::new(title)
            .panel(
                Panel::new("t [s]", "Rₑ [rad/s]")
                    .series(Series::trace("residual Rₑ = r − r̂", &rec.t, &rec.residual))
                    .vline(FAULT_TIME, "fault onset"),
            )
            .panel(jp)
            .panel(
                Panel::new("t [s]", "δ [rad]")
                    .series(Series::trace("commanded δ_d", &rec.t, &rec.delta_d))
                    .series(Series::dashed(
                        "actual δ",
                        rec.t.iter().copied().zip(rec.delta.iter().copied()),
                    ))
                    .vline(FAULT_TIME, "fault onset"),
            );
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
