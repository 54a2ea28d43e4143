//! The residual evaluations reported side by side: which statistic of a
//! [`RunRecord`], its warm-up and threshold factor, and the first alarm of
//! each; a combined variant `a or b` alarms at the first of its two.

use super::scenario::RunRecord;
use super::{BAND_WARMUP, CUSUM_THRESHOLD_FACTOR, LOSS_THRESHOLD_FACTOR, THRESHOLD_FACTOR, WARMUP};

/// Index of the chosen detector in [`VARIANT_KEYS`]: the band-limited
/// sliding-window `J_T` with its fixed threshold.
pub const CHOSEN: usize = WINDOW;
/// Index of the band-limited `J_T` variant.
pub(super) const WINDOW: usize = 2;
/// Index of the loss statistic `θ̂`.
pub(super) const LOSS: usize = 3;
/// Index of the loss CUSUM `g`.
pub(super) const CUSUM: usize = 4;
/// Number of single-statistic variants (the first entries of [`VARIANT_KEYS`]).
pub(super) const SINGLE: usize = 5;
/// Index of `J_T or g`, the detector beyond the book (docs/theory/ch4.md#loss-cusum).
pub const BEYOND: usize = 6;
/// Number of variants.
pub(super) const N_VARIANTS: usize = 7;

/// The single-statistic variants each combined variant ors, by index:
/// `J_T or θ̂`, `J_T or g`.
const COMBINED: [(usize, usize); N_VARIANTS - SINGLE] = [(WINDOW, LOSS), (WINDOW, CUSUM)];

/// Keys of the detector variants in `summary.json` (`variants.<key>`, `faults.<fault>.<key>`).
pub const VARIANT_KEYS: [&str; N_VARIANTS] = [
    "book_raw_input",
    "book",
    "window",
    "loss",
    "loss_cusum",
    "window_or_loss",
    "window_or_cusum",
];
pub(super) const VARIANT_LABELS: [&str; N_VARIANTS] = [
    "(4.18) from t = 0, raw δ_d (book-literal)",
    "(4.18) from t = 0, servo-model input",
    "chosen: band-limited J_T, T = 1 s, fixed threshold",
    "variant: loss statistic θ̂ (input-dependent threshold)",
    "variant: loss CUSUM g",
    "variant: J_T or θ̂",
    "beyond the book: J_T or loss CUSUM g",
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

pub(super) const VARIANTS: [Variant; SINGLE] = [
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
    Variant {
        warmup: BAND_WARMUP,
        factor: CUSUM_THRESHOLD_FACTOR,
        pick: |r| &r.cusum,
    },
];

/// The two single-statistic variants a combined variant `i ≥ SINGLE` ors.
pub(super) fn parts(i: usize) -> (usize, usize) {
    COMBINED[i - SINGLE]
}

pub(super) fn alarm_of(rec: &RunRecord, i: usize, threshold: f64, from: f64) -> Option<f64> {
    let v = &VARIANTS[i];
    rec.first_above(v.stat(rec), threshold, from, v.warmup)
}

/// First alarm at or after `from` of variant `i` with the thresholds of
/// the single-statistic variants.
pub(super) fn alarm(
    rec: &RunRecord,
    i: usize,
    thresholds: &[f64; SINGLE],
    from: f64,
) -> Option<f64> {
    if i >= SINGLE {
        let (p, q) = parts(i);
        let a = alarm_of(rec, p, thresholds[p], from);
        let b = alarm_of(rec, q, thresholds[q], from);
        match (a, b) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    } else {
        alarm_of(rec, i, thresholds[i], from)
    }
}
