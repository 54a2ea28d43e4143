//! Tabulate: the chapter's CSV files, the markdown report and
//! `summary.json` (keys in the module documentation of [`super`]).

use lpvev_lpv::synthesis::fault_detector::{DetectorModel, Verification};
use serde_json::json;

use super::faults::{FaultResults, FaultRun};
use super::thresholds::{Calibration, RunCounts};
use super::variants::{CHOSEN, COMBINED, VARIANTS, VARIANT_KEYS, VARIANT_LABELS};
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
                ("j_book_rad2ps2", &rec.j_book),
                ("j_book_raw_input_rad2ps2", &rec.j_book_raw),
                ("j_window_rad2ps2", &rec.j_window),
                ("theta_loss", &rec.theta),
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

/// The markdown report: Table 4.1, the evaluations side by side and the
/// campaign, followed by what `out` already holds (the checks).
pub(super) fn markdown(
    out: &mut ChapterOutput,
    table: &[serde_json::Value],
    betas: &[f64],
    c: &Calibration,
    f: &FaultResults,
) {
    let Calibration {
        counts:
            RunCounts {
                n_cal,
                n_eval,
                n_campaign,
                n_holdout,
            },
        dur_free,
        thresholds,
        false_alarms,
        holdout_alarms,
        ..
    } = *c;
    let FaultResults {
        records,
        campaign_json,
        ..
    } = f;
    let book = book_betas();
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
            records[k].times[i].map_or("not detected".into(), |t| format!("{:.2}", t - FAULT_TIME))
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
}

/// `summary.json`.
pub(super) fn summary(
    model: &DetectorModel,
    table: Vec<serde_json::Value>,
    v: &Verification,
    c: &Calibration,
    f: &FaultResults,
) -> serde_json::Value {
    let Calibration {
        counts:
            RunCounts {
                n_cal,
                n_eval,
                n_holdout,
                ..
            },
        dur_free,
        cal_max,
        thresholds,
        false_alarms,
        above_cal,
        worst,
        holdout_alarms,
        holdout_worst,
    } = *c;
    let FaultResults {
        free_alarm,
        fault_json,
        campaign_json,
        ..
    } = f;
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
    })
}
