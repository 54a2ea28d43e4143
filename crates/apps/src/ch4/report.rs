//! Tabulate: the chapter's CSV files, the markdown report and
//! `summary.json` (keys in the module documentation of [`super`]).

use lpvev_lpv::synthesis::fault_detector::{DetectorModel, Verification};
use serde_json::json;

use super::faults::{criterion, FaultResults, FaultRun, DETECTION_RATE, MIN_CAMPAIGN, MIN_FREE};
use super::thresholds::{Calibration, RunCounts};
use super::variants::{BEYOND, CHOSEN, N_VARIANTS, SINGLE, VARIANTS, VARIANT_KEYS, VARIANT_LABELS};
use super::{
    opt, BOOK_DELAYS, BOOK_TABLE_4_1, EVALUATION, FAULT_TIME, GAIN_CRITERION, STUCK_CRITERION,
};
use crate::error::AppError;
use crate::output::ChapterOutput;

/// The book's β* of Table 4.1, per band.
fn book_betas() -> Vec<f64> {
    BOOK_TABLE_4_1.iter().map(|b| b.1).collect()
}

/// The fault traces and Table 4.1 as CSV.
pub(super) fn files(
    out: &mut ChapterOutput,
    f: &FaultResults,
    betas: &[f64],
) -> Result<(), AppError> {
    for FaultRun { name, rec, .. } in &f.records {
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
                ("signature_band_radps", &rec.signature_band),
                ("j_book_rad2ps2", &rec.j_book),
                ("j_book_raw_input_rad2ps2", &rec.j_book_raw),
                ("j_window_rad2ps2", &rec.j_window),
                ("theta_loss", &rec.theta),
                ("cusum_rad2ps2", &rec.cusum),
            ],
        )?;
    }
    let bands: Vec<f64> = BOOK_TABLE_4_1.iter().map(|b| b.0).collect();
    let book = book_betas();
    out.add_csv(
        "table_4_1.csv",
        &[("band_hz", &bands), ("beta", betas), ("book_beta", &book)],
    )?;
    Ok(())
}

fn delay_cell(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.2}")
    } else if x > 0.0 {
        "missed".into()
    } else {
        "early".into()
    }
}

/// The headline: every variant on the fault campaign and the fault-free runs.
fn campaign_table(c: &Calibration, f: &FaultResults) -> String {
    let RunCounts {
        n_eval, n_holdout, ..
    } = c.counts;
    let n = f.campaign[0][0].0.len();
    let n_free = c.free.len();
    let mut md = format!(
        "### Fault campaign (the headline result)\n\n\
         Both faults of §4.4 from {FAULT_TIME} s on {n} varied manoeuvres (seeds never used while choosing a \
         setting; random steering phase at the onset, half with a slalom), false alarms on {n_free} fault-free runs \
         ({n_eval} evaluation + {n_holdout} hold-out). A detection claim needs ≥ {:.0} % of ≥ {MIN_CAMPAIGN} \
         manoeuvres within the criterion and no false alarm on ≥ {MIN_FREE} runs.{}\n\n\
         | evaluation | 95 % within {GAIN_CRITERION} s | median [s] | worst [s] | stuck within {STUCK_CRITERION} s | median [s] | worst [s] | false alarms |\n\
         |---|---|---|---|---|---|---|---|\n",
        100.0 * DETECTION_RATE,
        if c.counts.quick {
            format!(" **Quick mode: a smaller campaign ({n} manoeuvres) and {n_free} fault-free runs decide the claims here; the full run uses ≥ {MIN_CAMPAIGN} manoeuvres and ≥ {MIN_FREE} runs.**")
        } else {
            String::new()
        }
    );
    let fa = c.false_alarms_all();
    for (i, key) in VARIANT_KEYS.iter().enumerate() {
        let g = f.campaign[1][i].stats(criterion(1));
        let s = f.campaign[0][i].stats(criterion(0));
        md.push_str(&format!(
            "| {} (`{key}`) | {} of {n} ({:.0} %) | {} | {} | {} of {n} ({:.0} %) | {} | {} | {} of {n_free} |\n",
            VARIANT_LABELS[i],
            g.within,
            100.0 * g.rate(),
            delay_cell(g.median),
            delay_cell(g.worst),
            s.within,
            100.0 * s.rate(),
            delay_cell(s.median),
            delay_cell(s.worst),
            fa[i]
        ));
    }
    md.push_str("\nmissed: not detected by 80 s; early: an alarm before the onset.\n\n");
    md
}

/// The markdown report: the campaign, Table 4.1 and the evaluations on the
/// validation run, followed by what `out` already holds (the checks).
pub(super) fn markdown(
    out: &mut ChapterOutput,
    table: &[serde_json::Value],
    c: &Calibration,
    f: &FaultResults,
) {
    let book = book_betas();
    let num = |k: usize, key: &str| table[k][key].as_f64().unwrap_or(f64::NAN);
    let fold =
        |f: &dyn Fn(usize) -> f64, init: f64, op: fn(f64, f64) -> f64| (0..3).map(f).fold(init, op);
    let mut md = String::new();
    md.push_str("## Chapter 4 — mixed H−/H∞ steering-actuator fault detector\n\n");
    md.push_str(&campaign_table(c, f));
    md.push_str("### Table 4.1\n\nMaximal β (Corollary 4.1, γ = 100), certified, and the dense frequency sweep of the frozen residual system:\n\n");
    md.push_str("| band [Hz] | [−0.1, 0.1] | [−0.5, 0.5] | [−10, 10] |\n|---|---|---|---|\n");
    let row = |label: &str, f: &dyn Fn(usize) -> String| {
        let label = label.replace('|', "\\|");
        format!("| {label} | {} | {} | {} |\n", f(0), f(1), f(2))
    };
    md.push_str(&row("β* (this vehicle)", &|k| {
        format!("{:.4}", num(k, "beta"))
    }));
    md.push_str(&row("β* (book)", &|k| format!("{:.4}", book[k])));
    md.push_str(&row("min |G_f| on the band (sweep)", &|k| {
        format!("{:.4}", num(k, "sweep_min_fault_gain"))
    }));
    md.push_str(&row("tightness β* / min |G_f|", &|k| {
        format!("{:.3}", num(k, "tightness"))
    }));
    md.push_str(&row("max |G_d| on the band (sweep)", &|k| {
        format!("{:.4}", num(k, "sweep_max_disturbance_gain"))
    }));
    md.push_str(&row("true band peak of |G_d| (frozen grid)", &|k| {
        format!(
            "{:.5}",
            table[k]["gamma_tightness"]["true_peak"]
                .as_f64()
                .unwrap_or(f64::NAN)
        )
    }));
    md.push_str(&row("least γ of Thm 4.6, gains fixed", &|k| {
        format!("{:.2}", num(k, "least_gamma"))
    }));
    md.push_str(&row("γ / true peak: fixed γ = 100; least γ", &|k| {
        format!(
            "{:.0}; {:.0}",
            num(k, "gamma_over_true_peak"),
            num(k, "least_gamma_over_true_peak")
        )
    }));
    md.push_str(&row("true min |G_f| / β*", &|k| {
        format!("{:.2}", num(k, "true_min_over_beta"))
    }));
    md.push_str(&format!(
        "\n**How tight the bounds are** (docs/theory/ch4.md#tightness): on {} frozen residual systems the true band peak of \
         |G_d| is {:.4}–{:.4} over the bands, so the fixed γ = 100 is {:.0}–{:.0} times it and a check \"max |G_d| ≤ γ\" \
         cannot fail; the least γ the same LMI family (4.49) certifies with the designed gains fixed is {:.1}–{:.1}, still \
         {:.0}–{:.0} times the true peak. The true band minimum of |G_f| is {:.2}–{:.2} times β*.\n",
        table[0]["gamma_tightness"]["how"]
            .as_str()
            .and_then(|h| h.split(' ').next())
            .unwrap_or("?"),
        fold(&|k| table[k]["gamma_tightness"]["true_peak"].as_f64().unwrap_or(f64::NAN), f64::INFINITY, f64::min),
        fold(&|k| table[k]["gamma_tightness"]["true_peak"].as_f64().unwrap_or(f64::NAN), 0.0, f64::max),
        fold(&|k| num(k, "gamma_over_true_peak"), f64::INFINITY, f64::min),
        fold(&|k| num(k, "gamma_over_true_peak"), 0.0, f64::max),
        fold(&|k| num(k, "least_gamma"), f64::INFINITY, f64::min),
        fold(&|k| num(k, "least_gamma"), 0.0, f64::max),
        fold(&|k| num(k, "least_gamma_over_true_peak"), f64::INFINITY, f64::min),
        fold(&|k| num(k, "least_gamma_over_true_peak"), 0.0, f64::max),
        fold(&|k| num(k, "true_min_over_beta"), f64::INFINITY, f64::min),
        fold(&|k| num(k, "true_min_over_beta"), 0.0, f64::max),
    ));
    md.push_str(&format!(
        "\nβ* decreases as the band widens, as in Table 4.1. The certified β* is {:.0}–{:.0} % of the swept minimum of |G_f| \
         (a bound for the whole uncertainty set with the book's fixed slack scalars λ, not the frozen minimum). The 0.5 Hz \
         design is used online.\n\n",
        100.0 * (0..3).map(|k| num(k, "tightness")).fold(f64::INFINITY, f64::min),
        100.0 * (0..3).map(|k| num(k, "tightness")).fold(0.0, f64::max),
    ));
    md.push_str(&validation_table(c, f));
    md.push('\n');
    md.push_str(&out.markdown);
    out.markdown = md;
}

/// Thresholds, false alarms and the validation run's delays per variant.
fn validation_table(c: &Calibration, f: &FaultResults) -> String {
    let n_cal = c.counts.n_cal;
    let n_free = c.free.len();
    let fa = c.false_alarms_all();
    let mut md = format!(
        "### Evaluations and the validation run\n\n\
         Thresholds (4.19) = factor × max over {n_cal} fault-free calibration runs of {} s; false alarms (4.20) on \
         {n_free} other fault-free runs; the validation run (book-like: random steering, then left/right steering from \
         40 s; faults from {FAULT_TIME} s) — one manoeuvre, favourable compared with the campaign:\n\n\
         | evaluation | threshold | factor | false alarms | stuck delay [s] | 95 % delay [s] |\n|---|---|---|---|---|---|\n",
        c.dur_free
    );
    for (i, key) in VARIANT_KEYS.iter().enumerate() {
        let (th, fac) = if i >= SINGLE {
            ("its parts' rows".to_string(), "–".to_string())
        } else {
            (
                format!("{:.3e}", c.thresholds[i]),
                format!("{}", VARIANTS[i].factor),
            )
        };
        let dl = |k: usize| {
            f.records[k].times[i]
                .map_or("not detected".into(), |t| format!("{:.2}", t - FAULT_TIME))
        };
        md.push_str(&format!(
            "| {} (`{key}`) | {th} | {fac} | {} of {n_free} | {} | {} |\n",
            VARIANT_LABELS[i],
            fa[i],
            dl(0),
            dl(1)
        ));
    }
    md.push_str(
        "\nBook: stuck detected immediately, 95 % fault 2 s after the onset (one manoeuvre).\n",
    );
    md
}

/// `summary.json` `variants`.
fn variants_json(c: &Calibration) -> serde_json::Value {
    let (eval, hold) = c.sets();
    let m: serde_json::Map<String, serde_json::Value> = VARIANT_KEYS
        .iter()
        .enumerate()
        .map(|(i, key)| {
            let mut v = json!({
                "false_alarms": c.false_alarms(i, &c.free),
                "false_alarms_evaluation": c.false_alarms(i, eval),
                "false_alarms_holdout": c.false_alarms(i, hold),
            });
            if i < SINGLE {
                let o = v.as_object_mut().expect("object");
                o.insert("threshold".into(), json!(c.thresholds[i]));
                o.insert("factor".into(), json!(VARIANTS[i].factor));
                o.insert("max_calibration".into(), json!(c.cal_max[i]));
                o.insert("warmup_s".into(), json!(VARIANTS[i].warmup));
                o.insert(
                    "free_runs_above_calibration_max".into(),
                    json!(c.above_cal(i, &c.free)),
                );
                o.insert("max_free_over_threshold".into(), json!(c.worst(i, &c.free)));
            }
            ((*key).to_string(), v)
        })
        .collect();
    serde_json::Value::Object(m)
}

/// `summary.json`.
pub(super) fn summary(
    model: &DetectorModel,
    table: Vec<serde_json::Value>,
    v: &Verification,
    c: &Calibration,
    f: &FaultResults,
) -> serde_json::Value {
    let RunCounts {
        n_cal,
        n_eval,
        n_holdout,
        ..
    } = c.counts;
    let fault_json = |k: usize| -> serde_json::Value {
        let r = &f.records[k];
        let m: serde_json::Map<String, serde_json::Value> = (0..N_VARIANTS)
            .map(|i| {
                let t = r.times[i];
                (
                    VARIANT_KEYS[i].to_string(),
                    json!({
                        "detection_time_s": opt(t),
                        "delay_s": opt(t.map(|t| t - FAULT_TIME)),
                        "alarm_before_fault": r.early[i],
                    }),
                )
            })
            .collect();
        serde_json::Value::Object(m)
    };
    json!({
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
            "cusum_theta1": EVALUATION.cusum_theta1,
        },
        "calibration": { "runs": n_cal, "duration_s": c.dur_free },
        "false_alarm_runs": { "runs": n_eval, "duration_s": c.dur_free },
        "holdout": { "runs": n_holdout },
        "chosen_detector": VARIANT_KEYS[CHOSEN],
        "beyond_detector": VARIANT_KEYS[BEYOND],
        "variants": variants_json(c),
        "faults": {
            "t_f": FAULT_TIME,
            "stuck": fault_json(0),
            "gain95": fault_json(1),
            "book_delay_s": { "stuck": BOOK_DELAYS[0].1, "gain95": BOOK_DELAYS[1].1 },
            "criteria_s": { "stuck": STUCK_CRITERION, "gain95": GAIN_CRITERION },
            "validation_fault_free_alarm": opt(f.free_alarm[CHOSEN]),
            "campaign": f.campaign_json(c),
        },
    })
}
