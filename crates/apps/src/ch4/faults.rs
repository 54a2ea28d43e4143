//! The fault scenarios: the two faults of §4.4 from `t_f` on the book-like
//! validation run (and the same run without fault), and a campaign of the
//! same faults on other varied runs (random steering phase at `t_f`); the
//! detection claims of the chosen detector.

use lpvev_lpv::synthesis::fault_detector::DetectorDesign;
use serde_json::json;

use super::scenario::{faults, simulate, RunRecord, RunSpec};
use super::variants::{alarm as variant_alarm, CHOSEN, COMBINED, LOSS, VARIANT_KEYS, WINDOW};
use super::{opt, validation_spec, BAND_WARMUP, FAULT_TIME, GAIN_CRITERION, STUCK_CRITERION};
use crate::error::AppError;
use crate::output::ChapterOutput;

/// One validation run with a fault.
pub(super) struct FaultRun {
    /// Fault name (`stuck`, `gain95`).
    pub(super) name: &'static str,
    /// The traces.
    pub(super) rec: RunRecord,
    /// First alarm of each variant after `t_f`.
    pub(super) times: [Option<f64>; 5],
    /// The chosen detector alarmed before `t_f`.
    pub(super) early: bool,
}

/// The validation runs and the campaign.
pub(super) struct FaultResults {
    /// The validation run without fault.
    pub(super) free: RunRecord,
    /// First alarm of each variant on `free`.
    pub(super) free_alarm: Vec<Option<f64>>,
    /// Per fault and variant: detection time, delay, early alarm.
    pub(super) fault_json: serde_json::Map<String, serde_json::Value>,
    /// The validation runs with a fault.
    pub(super) records: Vec<FaultRun>,
    /// Delays of the chosen detector per fault over the campaign (−∞: early, +∞: missed).
    pub(super) campaign: Vec<(&'static str, Vec<f64>)>,
    /// Campaign statistics (`summary.json` `faults.campaign`).
    pub(super) campaign_json: serde_json::Value,
}

/// Runs the validation runs and `n_campaign` campaign runs per fault.
pub(super) fn simulate_faults(
    d: &DetectorDesign,
    thresholds: &[f64; 4],
    n_campaign: usize,
) -> Result<FaultResults, AppError> {
    let alarm = |rec: &RunRecord, i: usize, from: f64| variant_alarm(rec, i, thresholds, from);
    let validation = validation_spec();
    let free = simulate(d, &validation)?;
    let free_alarm: Vec<Option<f64>> = (0..5).map(|i| alarm(&free, i, 0.0)).collect();
    let mut fault_json = serde_json::Map::new();
    let mut records = Vec::new();
    for (name, f) in faults(FAULT_TIME) {
        let spec = RunSpec {
            name: name.into(),
            fault: Some(f),
            ..validation.clone()
        };
        let rec = simulate(d, &spec)?;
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
        records.push(FaultRun {
            name,
            rec,
            times,
            early,
        });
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
                d,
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

    Ok(FaultResults {
        free,
        free_alarm,
        fault_json,
        records,
        campaign,
        campaign_json,
    })
}

/// The detection claims of the chosen detector.
pub(super) fn check(
    out: &mut ChapterOutput,
    f: &FaultResults,
    thresholds: &[f64; 4],
    n_campaign: usize,
) {
    let FaultResults {
        free,
        free_alarm,
        records,
        campaign,
        campaign_json,
        ..
    } = f;
    let delay_of = |k: usize| records[k].times[CHOSEN].map(|t| t - FAULT_TIME);
    let (stuck_delay, gain_delay) = (delay_of(0), delay_of(1));
    out.claim(
        "stuck_detected_immediately",
        format!("the stuck actuator is detected immediately (within {STUCK_CRITERION} s of the onset, no alarm before it)"),
        format!(
            "chosen detector: alarm {} after the onset at {FAULT_TIME} s (criterion ≤ {STUCK_CRITERION} s; book: immediate); campaign: {} of {} runs within {STUCK_CRITERION} s",
            stuck_delay.map_or("never".into(), |x| format!("{x:.2} s")),
            campaign_json["stuck"]["within_criterion"],
            n_campaign
        ),
        !records[0].early && stuck_delay.is_some_and(|x| x <= STUCK_CRITERION),
    );
    out.claim(
        "gain95_detected",
        format!("the 95 % loss of effectiveness is detected within {GAIN_CRITERION} s of the onset (book: 2 s), no alarm before it"),
        format!(
            "chosen detector: alarm {} after the onset (criterion ≤ {GAIN_CRITERION} s; book: 2 s); campaign: {} of {} runs within {GAIN_CRITERION} s",
            gain_delay.map_or("never".into(), |x| format!("{x:.2} s")),
            campaign_json["gain95"]["within_criterion"],
            n_campaign
        ),
        !records[1].early && gain_delay.is_some_and(|x| x <= GAIN_CRITERION),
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
    out.claim(
        "campaign_no_alarm_before_onset",
        "on the fault campaign's other runs the chosen detector never alarms before the fault's onset",
        format!(
            "chosen detector on {n_campaign} other runs × 2 faults: {early} alarms before the onset; reported: {missed} faults not detected by 80 s; delays [s] stuck {}, 95 % {} (variant J_T or θ̂: 95 % {})",
            campaign_json["stuck"]["delays_s"],
            campaign_json["gain95"]["delays_s"],
            campaign_json["window_or_loss"]["gain95"]["delays_s"]
        ),
        early == 0,
    );
    out.claim(
        "validation_fault_free_no_alarm",
        "the validation manoeuvre without fault raises no alarm",
        format!(
            "same manoeuvre without fault: max J_T/J_th = {:.3}, max θ̂/θ_th = {:.3}",
            free.max_after(&free.j_window, BAND_WARMUP) / thresholds[WINDOW],
            free.max_after(&free.theta, BAND_WARMUP) / thresholds[LOSS]
        ),
        free_alarm[CHOSEN].is_none(),
    );
}
