//! How tight a certificate is: the certified bound against the true worst
//! case of the systems it covers (docs/theory/ch3.md#tightness).
//!
//! A certificate `γ` bounds a gain over a set of frozen systems (a
//! scheduling range, an uncertainty set, a band).  Its *true peak* is the
//! largest gain actually attained on that set, found independently of the
//! certificate (a dense sweep of exact per-system norms, cross-checked by
//! the exact analysis LMI of the worst frozen system where one exists).
//! `ratio = certified / true_peak ≥ 1` up to the sweep's resolution; a
//! ratio near 1 means the certificate says what the design does, a large
//! one that a check "gain below γ" cannot fail.

use serde::{Deserialize, Serialize};

/// A certified bound next to the true worst case it bounds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tightness {
    /// The certified bound (`γ*` of the LMI).
    pub certified: f64,
    /// The true worst case over the covered set (a dense sweep).
    pub true_peak: f64,
    /// `certified / true_peak` (`+∞` when the true peak is 0).
    pub ratio: f64,
    /// How the true peak was found: the grid, the per-system algorithm and
    /// the cross-check, with their numbers.
    pub how: String,
}

impl Tightness {
    /// The tightness of `certified` against `true_peak`, found as `how`
    /// says; `ratio = certified / true_peak`.
    pub fn new(certified: f64, true_peak: f64, how: impl Into<String>) -> Tightness {
        let ratio = if true_peak > 0.0 {
            certified / true_peak
        } else {
            f64::INFINITY
        };
        Tightness {
            certified,
            true_peak,
            ratio,
            how: how.into(),
        }
    }

    /// Whether the certificate is sound against the sweep (`true_peak ≤
    /// certified` to the relative tolerance `rel_tol`) and at most `factor`
    /// above it.
    pub fn within(&self, factor: f64, rel_tol: f64) -> bool {
        self.true_peak <= self.certified * (1.0 + rel_tol) && self.ratio <= factor
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ratio_and_bounds() {
        let t = Tightness::new(0.3, 0.2, "hand");
        assert!((t.ratio - 1.5).abs() < 1e-15);
        assert!(t.within(2.0, 0.0) && !t.within(1.4, 0.0));
        // A "certificate" below the true peak is not within any factor.
        assert!(!Tightness::new(0.1, 0.2, "hand").within(10.0, 1e-6));
        assert_eq!(Tightness::new(1.0, 0.0, "hand").ratio, f64::INFINITY);
        let json = serde_json::to_string(&t).unwrap();
        let back: Tightness = serde_json::from_str(&json).unwrap();
        assert_eq!(back, t);
    }
}
