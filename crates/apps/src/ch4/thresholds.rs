//! Thresholds (4.19) and false alarms (4.20): each statistic's maximum
//! after its warm-up over fault-free calibration runs sets its threshold
//! (`factor × max`); other fault-free runs (and, in full mode, hold-out
//! runs on seeds never used while choosing the settings) count the false
//! alarms.

use lpvev_lpv::synthesis::fault_detector::DetectorDesign;

use super::scenario::{simulate, RunSpec};
use super::variants::{CHOSEN, COMBINED, LOSS, VARIANTS, WINDOW};
use crate::error::AppError;
use crate::output::ChapterOutput;

/// Numbers of fault-free runs per set.
#[derive(Clone, Copy, Debug)]
pub(super) struct RunCounts {
    /// Calibration runs (thresholds).
    pub(super) n_cal: usize,
    /// Evaluation runs (false alarms).
    pub(super) n_eval: usize,
    /// Campaign runs per fault.
    pub(super) n_campaign: usize,
    /// Hold-out runs (full mode only).
    pub(super) n_holdout: usize,
}

impl RunCounts {
    /// The counts of quick and full mode.
    pub(super) fn new(quick: bool) -> Self {
        let (n_cal, n_eval, n_campaign, n_holdout) = if quick {
            (50, 50, 4, 0)
        } else {
            (50, 50, 16, 50)
        };
        RunCounts {
            n_cal,
            n_eval,
            n_campaign,
            n_holdout,
        }
    }
}

/// The thresholds and the false-alarm counts of the four single-statistic
/// variants (index as [`super::VARIANT_KEYS`]; `false_alarms` also counts
/// `J_T or θ̂`).
#[derive(Clone, Copy, Debug)]
pub(super) struct Calibration {
    /// Run counts.
    pub(super) counts: RunCounts,
    /// Duration of each fault-free run `[s]`.
    pub(super) dur_free: f64,
    /// Largest statistic over the calibration runs after its warm-up.
    pub(super) cal_max: [f64; 4],
    /// `factor × cal_max`.
    pub(super) thresholds: [f64; 4],
    /// Evaluation runs with an alarm.
    pub(super) false_alarms: [usize; 5],
    /// Evaluation runs above the calibration maximum.
    pub(super) above_cal: [usize; 4],
    /// Largest max statistic / threshold over the evaluation runs.
    pub(super) worst: [f64; 4],
    /// Hold-out runs alarmed by `J_T` and by `θ̂`.
    pub(super) holdout_alarms: [usize; 2],
    /// Largest max statistic / threshold over the hold-out runs.
    pub(super) holdout_worst: [f64; 2],
}

/// Runs the calibration, evaluation and hold-out sets with the design `d`.
pub(super) fn calibrate(d: &DetectorDesign, counts: RunCounts) -> Result<Calibration, AppError> {
    let RunCounts {
        n_cal,
        n_eval,
        n_holdout,
        ..
    } = counts;
    let dur_free = 65.0;
    let mut cal_max = [0.0f64; 4];
    for k in 0..n_cal {
        let spec = RunSpec::varied(format!("calibration_{k}"), 1000 + k as u64, dur_free);
        let rec = simulate(d, &spec)?;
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
        let rec = simulate(d, &spec)?;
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
        let rec = simulate(d, &spec)?;
        for (j, i) in [WINDOW, LOSS].into_iter().enumerate() {
            let m = rec.max_after(VARIANTS[i].stat(&rec), VARIANTS[i].warmup);
            holdout_worst[j] = holdout_worst[j].max(m / thresholds[i]);
            holdout_alarms[j] += usize::from(m > thresholds[i]);
        }
    }
    Ok(Calibration {
        counts,
        dur_free,
        cal_max,
        thresholds,
        false_alarms,
        above_cal,
        worst,
        holdout_alarms,
        holdout_worst,
    })
}

/// The false-alarm claims (evaluation and hold-out sets).
pub(super) fn check(out: &mut ChapterOutput, c: &Calibration) {
    let Calibration {
        counts:
            RunCounts {
                n_cal,
                n_eval,
                n_holdout,
                ..
            },
        cal_max,
        false_alarms,
        worst,
        holdout_alarms,
        holdout_worst,
        ..
    } = *c;
    out.claim(
        "no_false_alarms",
        "the chosen detector raises no alarm on at least 50 fault-free evaluation runs, with thresholds from at least 50 other runs",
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
        false_alarms[CHOSEN] == 0 && n_eval >= 50 && n_cal >= 50,
    );

    if n_holdout > 0 {
        out.claim(
            "no_false_alarms_holdout",
            "the chosen detector raises no alarm on the hold-out fault-free runs (seeds never used while choosing its settings)",
            format!(
                "chosen detector J_T: {} of {n_holdout} hold-out fault-free runs (seeds never used while choosing the settings) alarmed, largest max J_T/J_th = {:.3}; variant θ̂: {} alarmed, largest max θ̂/θ_th = {:.3}",
                holdout_alarms[0], holdout_worst[0], holdout_alarms[1], holdout_worst[1]
            ),
            holdout_alarms[0] == 0,
        );
    }
}
