//! The residual evaluations reported side by side: which statistic of a
//! [`RunRecord`], its warm-up and threshold factor, and the first alarm of
//! each (the variant `J_T or θ̂` alarms at the first of the two).

use super::scenario::RunRecord;
use super::{BAND_WARMUP, LOSS_THRESHOLD_FACTOR, THRESHOLD_FACTOR, WARMUP};

/// Index of the chosen detector in [`VARIANT_KEYS`]: the band-limited
/// sliding-window `J_T` with its fixed threshold.
pub const CHOSEN: usize = WINDOW;
/// Index of the band-limited `J_T` variant.
pub(super) const WINDOW: usize = 2;
/// Index of the loss statistic `θ̂`.
pub(super) const LOSS: usize = 3;
/// Index of `J_T or θ̂`.
pub(super) const COMBINED: usize = 4;

/// Keys of the detector variants in `summary.json` (`variants.<key>`, `faults.<fault>.<key>`).
pub const VARIANT_KEYS: [&str; 5] = ["book_raw_input", "book", "window", "loss", "window_or_loss"];
pub(super) const VARIANT_LABELS: [&str; 5] = [
    "(4.18) from t = 0, raw δ_d (book-literal)",
    "(4.18) from t = 0, servo-model input",
    "chosen: band-limited J_T, T = 1 s, fixed threshold",
    "variant: loss statistic θ̂ (input-dependent threshold)",
    "variant: J_T or θ̂",
];

/// A single-statistic variant: which trace, its warm-up and threshold factor.
pub(super) struct Variant {
    pub(super) warmup: f64,
    pub(super) factor: f64,
    pick: fn(&RunRecord) -> &[f64],
}

impl Variant {
    pub(super) fn stat<'a>(&self, r: &'a RunRecord) -> &'a [f64] {
        (self.pick)(r)
    }
}

pub(super) const VARIANTS: [Variant; 4] = [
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

pub(super) fn alarm_of(rec: &RunRecord, i: usize, threshold: f64, from: f64) -> Option<f64> {
    let v = &VARIANTS[i];
    rec.first_above(v.stat(rec), threshold, from, v.warmup)
}

/// First alarm at or after `from` of variant `i` with the thresholds of
/// the four single-statistic variants.
pub(super) fn alarm(rec: &RunRecord, i: usize, thresholds: &[f64; 4], from: f64) -> Option<f64> {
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
}
