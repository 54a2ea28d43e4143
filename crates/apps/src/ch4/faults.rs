//! The fault scenarios: the two faults of §4.4 from `t_f` on the book-like
//! validation run (and the same run without fault), and the campaign of
//! the same faults on other varied manoeuvres (random steering phase at
//! `t_f`), whose detection rates decide the detection claims
//! (docs/theory/ch4.md#campaign).

use lpvev_lpv::synthesis::fault_detector::DetectorDesign;
use serde_json::json;

use super::scenario::{faults, simulate, RunRecord, RunSpec};
use super::thresholds::{par_map, Calibration};
use super::variants::{alarm as variant_alarm, BEYOND, CHOSEN, N_VARIANTS, SINGLE, VARIANT_KEYS};
use super::{validation_spec, FAULT_TIME, GAIN_CRITERION, STUCK_CRITERION};
use crate::error::AppError;
use crate::output::ChapterOutput;

/// Seed of the first campaign manoeuvre (never used while choosing a setting).
const CAMPAIGN_SEED: u64 = 8000;
/// Share of the campaign's manoeuvres that must be detected within the
/// criterion for a detection claim (docs/theory/ch4.md#campaign).
pub(super) const DETECTION_RATE: f64 = 0.9;
/// Smallest campaign and fault-free set a detection claim is decided on.
pub(super) const MIN_CAMPAIGN: usize = 16;
/// Smallest number of fault-free runs the false alarms are counted on.
pub(super) const MIN_FREE: usize = 100;

/// One validation run with a fault.
pub(super) struct FaultRun {
    /// Fault name (`stuck`, `gain95`).
    pub(super) name: &'static str,
    /// The traces.
    pub(super) rec: RunRecord,
    /// First alarm of each variant after `t_f`.
    pub(super) times: [Option<f64>; N_VARIANTS],
    /// Each variant alarmed before `t_f`.
    pub(super) early: [bool; N_VARIANTS],
}

/// Delays of one variant over the campaign of one fault: `−∞` an alarm
/// before the onset, `+∞` not detected by the end of the run.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Delays(pub(super) Vec<f64>);

/// Campaign statistics of one variant and fault.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct CampaignStats {
    /// Manoeuvres.
    pub(super) runs: usize,
    /// Detected within the criterion (no alarm before the onset).
    pub(super) within: usize,
    /// Alarmed before the onset.
    pub(super) early: usize,
    /// Not detected by the end of the run.
    pub(super) missed: usize,
    /// Median delay over all manoeuvres (`+∞` if at least half missed) `[s]`.
    pub(super) median: f64,
    /// Largest delay over all manoeuvres (`+∞` if one is missed) `[s]`.
    pub(super) worst: f64,
}

impl Delays {
    /// The statistics with the acceptance delay `criterion` `[s]`.
    pub(super) fn stats(&self, criterion: f64) -> CampaignStats {
        let mut s = self.0.clone();
        s.sort_by(f64::total_cmp);
        let n = s.len();
        let median = match n {
            0 => f64::NAN,
            _ if n % 2 == 1 => s[n / 2],
            _ => 0.5 * (s[n / 2 - 1] + s[n / 2]),
        };
        CampaignStats {
            runs: n,
            within: s.iter().filter(|x| **x >= 0.0 && **x <= criterion).count(),
            early: s.iter().filter(|x| **x == f64::NEG_INFINITY).count(),
            missed: s.iter().filter(|x| **x == f64::INFINITY).count(),
            median,
            worst: s.last().copied().unwrap_or(f64::NAN),
        }
    }

    /// The sorted delays, null for a missed or early one, to the ms.
    fn json(&self) -> serde_json::Value {
        let mut s = self.0.clone();
        s.sort_by(f64::total_cmp);
        s.iter().map(|x| finite_ms(*x)).collect()
    }
}

impl CampaignStats {
    /// Share of the manoeuvres detected within the criterion.
    pub(super) fn rate(&self) -> f64 {
        self.within as f64 / self.runs.max(1) as f64
    }
}

fn finite_ms(x: f64) -> serde_json::Value {
    if x.is_finite() {
        json!((x * 1000.0).round() / 1000.0)
    } else {
        serde_json::Value::Null
    }
}

/// The validation runs and the campaign.
pub(super) struct FaultResults {
    /// The validation run without fault.
    pub(super) free: RunRecord,
    /// First alarm of each variant on `free`.
    pub(super) free_alarm: Vec<Option<f64>>,
    /// The validation runs with a fault.
    pub(super) records: Vec<FaultRun>,
    /// Per fault (stuck, gain95) and variant: the campaign's delays.
    pub(super) campaign: [Vec<Delays>; 2],
    /// Per campaign manoeuvre of the 95 % fault: RMS of the band-limited
    /// loss signature `s` over the [`GAIN_CRITERION`] seconds after the onset [rad/s].
    pub(super) signature_rms: Vec<f64>,
}

/// The acceptance delay of fault `j` (0 stuck, 1 gain95) `[s]`.
pub(super) fn criterion(j: usize) -> f64 {
    [STUCK_CRITERION, GAIN_CRITERION][j]
}

/// Delay of variant `i` on `rec` with the fault at [`FAULT_TIME`].
fn delay(rec: &RunRecord, i: usize, thresholds: &[f64; SINGLE]) -> f64 {
    if variant_alarm(rec, i, thresholds, 0.0).is_some_and(|t| t < FAULT_TIME) {
        f64::NEG_INFINITY
    } else {
        variant_alarm(rec, i, thresholds, FAULT_TIME).map_or(f64::INFINITY, |t| t - FAULT_TIME)
    }
}

/// Runs the validation runs and `n_campaign` campaign manoeuvres per fault.
pub(super) fn simulate_faults(
    d: &DetectorDesign,
    thresholds: &[f64; SINGLE],
    n_campaign: usize,
) -> Result<FaultResults, AppError> {
    let validation = validation_spec();
    let free = simulate(d, &validation)?;
    let free_alarm = (0..N_VARIANTS)
        .map(|i| variant_alarm(&free, i, thresholds, 0.0))
        .collect();
    let mut records = Vec::new();
    for (name, f) in faults(FAULT_TIME) {
        let spec = RunSpec {
            name: name.into(),
            fault: Some(f),
            ..validation.clone()
        };
        let rec = simulate(d, &spec)?;
        let times = std::array::from_fn(|i| variant_alarm(&rec, i, thresholds, FAULT_TIME));
        let early = std::array::from_fn(|i| {
            variant_alarm(&rec, i, thresholds, 0.0).is_some_and(|t| t < FAULT_TIME)
        });
        records.push(FaultRun {
            name,
            rec,
            times,
            early,
        });
    }
    // Campaign: the same faults on other varied manoeuvres (random phase
    // of the steering at t_f; half of them without a slalom).
    let per_run = par_map(n_campaign, |k| {
        let seed = CAMPAIGN_SEED + k as u64;
        let base = RunSpec::varied(format!("campaign_{seed}"), seed, 80.0);
        let mut out = [[0.0; N_VARIANTS]; 2];
        let mut rms = 0.0;
        for (j, (_, f)) in faults(FAULT_TIME).into_iter().enumerate() {
            let rec = simulate(
                d,
                &RunSpec {
                    fault: Some(f),
                    ..base.clone()
                },
            )?;
            out[j] = std::array::from_fn(|i| delay(&rec, i, thresholds));
            if j == 1 {
                rms = signature_rms(&rec);
            }
        }
        Ok((out, rms))
    })?;
    let signature_rms = per_run.iter().map(|r| r.1).collect();
    let per_run: Vec<_> = per_run.into_iter().map(|r| r.0).collect();
    let campaign = std::array::from_fn(|j| {
        (0..N_VARIANTS)
            .map(|i| Delays(per_run.iter().map(|r| r[j][i]).collect()))
            .collect()
    });
    Ok(FaultResults {
        free,
        free_alarm,
        records,
        campaign,
        signature_rms,
    })
}

/// RMS of the band-limited loss signature over `[t_f, t_f + GAIN_CRITERION)` [rad/s].
fn signature_rms(rec: &RunRecord) -> f64 {
    let (n, sum) = rec
        .t
        .iter()
        .zip(&rec.signature_band)
        .filter(|(t, _)| **t >= FAULT_TIME - 1e-9 && **t < FAULT_TIME + GAIN_CRITERION - 1e-9)
        .fold((0usize, 0.0), |(n, a), (_, s)| (n + 1, a + s * s));
    (sum / n.max(1) as f64).sqrt()
}

/// The signature RMS over the [`GAIN_CRITERION`] seconds after the onset
/// below which even a noise-free residual `r = θ s` of the 95 % fault
/// (`θ = 0.05`) cannot lift the CUSUM from 0 to `g_th` in time: the
/// increments are `(θ − θ₁/2) s²` per sample (docs/theory/ch4.md#loss-cusum).
pub(super) fn signature_rms_needed(g_th: f64) -> f64 {
    let theta = 0.05;
    let drift = theta - 0.5 * super::EVALUATION.cusum_theta1;
    let samples = (GAIN_CRITERION / super::DETECTOR_STEP).round();
    if drift <= 0.0 {
        return f64::INFINITY;
    }
    (g_th / (drift * samples)).sqrt()
}

impl FaultResults {
    /// `summary.json` `faults.campaign`: per fault and variant.
    pub(super) fn campaign_json(&self, c: &Calibration) -> serde_json::Value {
        let fa = c.false_alarms_all();
        let per_fault = |j: usize| -> serde_json::Value {
            let m: serde_json::Map<String, serde_json::Value> = VARIANT_KEYS
                .iter()
                .enumerate()
                .map(|(i, key)| {
                    let d = &self.campaign[j][i];
                    let s = d.stats(criterion(j));
                    let v = json!({
                        "runs": s.runs,
                        "delays_s": d.json(),
                        "within_criterion": s.within,
                        "detection_rate": s.rate(),
                        "median_delay_s": finite_ms(s.median),
                        "worst_delay_s": finite_ms(s.worst),
                        "early_alarms": s.early,
                        "missed": s.missed,
                        "false_alarms": fa[i],
                    });
                    ((*key).to_string(), v)
                })
                .collect();
            serde_json::Value::Object(m)
        };
        json!({
            "runs": self.campaign[0][0].0.len(),
            "first_seed": CAMPAIGN_SEED,
            "fault_free_runs": c.free.len(),
            "required_rate": DETECTION_RATE,
            "criteria_s": { "stuck": STUCK_CRITERION, "gain95": GAIN_CRITERION },
            "stuck": per_fault(0),
            "gain95": per_fault(1),
            "gain95_signature_rms_3s_radps": self.signature_rms,
            "gain95_signature_rms_needed_radps":
                signature_rms_needed(c.thresholds[super::variants::CUSUM]),
        })
    }
}

impl FaultResults {
    /// Why the detector beyond the book misses the 95 % fault within the
    /// criterion: the loss signature's RMS after the onset on those
    /// manoeuvres against [`signature_rms_needed`].
    pub(super) fn miss_reason(&self, c: &Calibration) -> String {
        let needed = signature_rms_needed(c.thresholds[super::variants::CUSUM]);
        let late: Vec<f64> = self.campaign[1][BEYOND]
            .0
            .iter()
            .zip(&self.signature_rms)
            .filter(|(d, _)| !(**d >= 0.0 && **d <= GAIN_CRITERION))
            .map(|(_, r)| *r)
            .collect();
        let below = late.iter().filter(|r| **r < needed).count();
        let all_below = self.signature_rms.iter().filter(|r| **r < needed).count();
        format!(
            "the {} manoeuvres not detected within {GAIN_CRITERION} s have a loss-signature RMS over the {GAIN_CRITERION} s after the onset of {} rad/s; {below} of them (and {all_below} of all {}) are below the {:.4} rad/s a noise-free residual needs to lift g from 0 to g_th in {GAIN_CRITERION} s (too little steering after the onset)",
            late.len(),
            fmt_list(&late),
            self.signature_rms.len(),
            needed
        )
    }
}

fn fmt_list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", items.join(", "))
}

fn fmt_delay(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.2} s")
    } else if x > 0.0 {
        "not detected by 80 s".into()
    } else {
        "alarm before the onset".into()
    }
}

/// The numbers of variant `i` on fault `j`: rate, median, worst, false alarms.
pub(super) fn campaign_numbers(f: &FaultResults, c: &Calibration, i: usize, j: usize) -> String {
    let s = f.campaign[j][i].stats(criterion(j));
    let n_free = c.free.len();
    let quick = if c.counts.quick {
        format!(" (quick mode: decided on a smaller campaign and fault-free set than the full run's ≥ {MIN_CAMPAIGN} manoeuvres and ≥ {MIN_FREE} runs)")
    } else {
        String::new()
    };
    format!(
        "{} of {} manoeuvres ({:.0} %) within {} s (required ≥ {:.0} %); median delay {}, worst {}; {} alarms before the onset, {} missed; false alarms {} of {n_free} fault-free runs{quick}",
        s.within,
        s.runs,
        100.0 * s.rate(),
        criterion(j),
        100.0 * DETECTION_RATE,
        fmt_delay(s.median),
        fmt_delay(s.worst),
        s.early,
        s.missed,
        c.false_alarms(i, &c.free),
    )
}

/// Whether variant `i` meets the detection claim on fault `j`.
pub(super) fn meets(f: &FaultResults, c: &Calibration, i: usize, j: usize) -> bool {
    let s = f.campaign[j][i].stats(criterion(j));
    (c.counts.quick || (s.runs >= MIN_CAMPAIGN && c.free.len() >= MIN_FREE))
        && s.early == 0
        && s.rate() >= DETECTION_RATE
        && c.false_alarms(i, &c.free) == 0
}

/// The detection claims: the chosen detector and the detector beyond
/// the book on the campaign; the validation manoeuvre without fault.
pub(super) fn check(out: &mut ChapterOutput, f: &FaultResults, c: &Calibration) {
    let val = |k: usize, i: usize| {
        f.records[k].times[i].map_or("never".into(), |t| format!("{:.2} s", t - FAULT_TIME))
    };
    out.claim(
        "stuck_detected_immediately",
        format!("the stuck actuator is detected immediately: within {STUCK_CRITERION} s of the onset on at least {:.0} % of a campaign of at least {MIN_CAMPAIGN} manoeuvres, no alarm before the onset and none on at least {MIN_FREE} fault-free runs", 100.0 * DETECTION_RATE),
        format!(
            "chosen detector J_T: {}; validation run: {} (book: immediate)",
            campaign_numbers(f, c, CHOSEN, 0),
            val(0, CHOSEN)
        ),
        meets(f, c, CHOSEN, 0),
    );
    out.claim(
        "gain95_detected",
        format!("the 95 % loss of effectiveness is detected within {GAIN_CRITERION} s of the onset (book: 2 s) on at least {:.0} % of a campaign of at least {MIN_CAMPAIGN} manoeuvres, no alarm before the onset and none on at least {MIN_FREE} fault-free runs", 100.0 * DETECTION_RATE),
        format!(
            "chosen detector J_T: {}; validation run: {} (book: 2 s)",
            campaign_numbers(f, c, CHOSEN, 1),
            val(1, CHOSEN)
        ),
        meets(f, c, CHOSEN, 1),
    );
    out.claim(
        "beyond_book_gain95_detected",
        format!("beyond the book: the detector J_T or loss CUSUM detects the 95 % loss within {GAIN_CRITERION} s on at least {:.0} % of a campaign of at least {MIN_CAMPAIGN} manoeuvres, no alarm before the onset and none on at least {MIN_FREE} fault-free runs", 100.0 * DETECTION_RATE),
        format!(
            "J_T or g — 95 %: {}; {}; stuck: {}; validation run: 95 % {}, stuck {}",
            campaign_numbers(f, c, BEYOND, 1),
            f.miss_reason(c),
            campaign_numbers(f, c, BEYOND, 0),
            val(1, BEYOND),
            val(0, BEYOND)
        ),
        meets(f, c, BEYOND, 1),
    );
    let early: usize = (0..2).map(|j| f.campaign[j][CHOSEN].stats(1.0).early).sum();
    out.claim(
        "campaign_no_alarm_before_onset",
        "on the fault campaign's manoeuvres the chosen detector never alarms before the fault's onset",
        format!(
            "chosen detector on {} manoeuvres × 2 faults: {early} alarms before the onset",
            f.campaign[0][CHOSEN].0.len()
        ),
        early == 0,
    );
    out.claim(
        "validation_fault_free_no_alarm",
        "the validation manoeuvre without fault raises no alarm",
        format!(
            "same manoeuvre without fault: max J_T/J_th = {:.3}, max g/g_th = {:.3}",
            f.free.max_after(&f.free.j_window, super::BAND_WARMUP) / c.thresholds[CHOSEN],
            f.free.max_after(&f.free.cusum, super::BAND_WARMUP)
                / c.thresholds[super::variants::CUSUM]
        ),
        f.free_alarm[CHOSEN].is_none() && f.free_alarm[BEYOND].is_none(),
    );
}
