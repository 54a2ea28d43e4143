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

use faer::Mat;
use lpvev_lmi::Settings;
use serde::{Deserialize, Serialize};

use crate::analysis::l2_gain::l2_gain;
use crate::error::LpvError;
use crate::lti::StateSpace;
use crate::polytope::{PolytopicSystem, VertexSystem};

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

/// Largest relative difference allowed between the sweep's worst H∞ norm
/// and the bounded-real LMI of that system in [`hinf_tightness`].
pub const LMI_AGREEMENT: f64 = 1e-4;

/// One frozen system of a sweep: its parameter values in words (for
/// example `"vx = 12.5 m/s, N = -1"`) and its model.
#[derive(Clone, Debug)]
pub struct Frozen {
    /// The frozen parameter values, as reported in `how`.
    pub label: String,
    /// The frozen continuous-time system whose H∞ norm the certificate bounds.
    pub system: StateSpace,
}

/// `certified` against the largest H∞ norm over `systems` (exact per
/// system: Bruinsma–Steinbuch), cross-checked at the worst system by the
/// bounded-real lemma LMI (lossless for one LTI system) solved without
/// the design's strict margin.  `grid` says what was swept (it opens
/// `how`).
///
/// Errors when the sweep is empty, when a frozen system is unstable (its
/// norm is `+∞`: no finite certificate bounds it) or when the two
/// algorithms disagree by more than [`LMI_AGREEMENT`].  Whether the
/// certificate is sound against the sweep is the caller's check
/// ([`Tightness::within`]).
pub fn hinf_tightness(
    certified: f64,
    grid: &str,
    systems: impl IntoIterator<Item = Frozen>,
    settings: &Settings,
) -> Result<Tightness, LpvError> {
    let failed = |reason: String| LpvError::CertificateFailed {
        recipe: "true worst case of the frozen systems",
        reason,
    };
    let mut worst: Option<(f64, Frozen)> = None;
    let mut count = 0usize;
    for f in systems {
        count += 1;
        let norm = f
            .system
            .hinf_norm()
            .map_err(|e| failed(format!("H∞ norm at {}: {e}", f.label)))?;
        if !norm.is_finite() {
            return Err(failed(format!(
                "the frozen system at {} is not stable",
                f.label
            )));
        }
        if worst.as_ref().is_none_or(|(w, _)| norm > *w) {
            worst = Some((norm, f));
        }
    }
    let (peak, at) = worst.ok_or_else(|| failed(format!("{grid}: no frozen system")))?;
    let lmi = bounded_real(&at.system, settings)
        .map_err(|e| failed(format!("bounded-real LMI at {}: {e}", at.label)))?;
    let agree = if peak > 0.0 {
        (lmi - peak).abs() / peak
    } else {
        (lmi - peak).abs()
    };
    if agree.is_nan() || agree > LMI_AGREEMENT {
        return Err(failed(format!(
            "at {} the sweep's H∞ norm {peak} and the bounded-real LMI {lmi} disagree",
            at.label
        )));
    }
    let how = format!(
        "{grid}: exact H∞ norm (Bruinsma–Steinbuch) of {count} frozen systems; worst at {}: {peak:.6}; \
         the bounded-real LMI of that system gives {lmi:.6} (relative difference {agree:.1e})",
        at.label
    );
    Ok(Tightness::new(certified, peak, how))
}

/// The bounded-real `γ*` of one LTI system (exact: its H∞ norm), without
/// a strict margin that would lift a small `γ`.
fn bounded_real(sys: &StateSpace, settings: &Settings) -> Result<f64, LpvError> {
    let (n, p) = (sys.nstates(), sys.noutputs());
    let vertex = VertexSystem {
        a: sys.a().clone(),
        b: Mat::zeros(n, 0),
        e: sys.b().clone(),
        c: sys.c().clone(),
        d: Mat::zeros(p, 0),
        f: sys.d().clone(),
    };
    let exact = Settings {
        strict_margin: settings.strict_margin.min(1e-10),
        ..settings.clone()
    };
    Ok(l2_gain(&PolytopicSystem::lti(vertex)?, &exact)?.gamma)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::ss;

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

    /// A first-order lag `k/(s + a)` has H∞ norm `k/a` (hand-derived): the
    /// sweep finds the worst of three, the LMI agrees.
    #[test]
    fn sweep_finds_the_hand_derived_worst_case() {
        let lag = |k: f64, a: f64| Frozen {
            label: format!("a = {a}"),
            system: ss(&[[-a]], &[[k]], &[[1.0]], &[[0.0]]).unwrap(),
        };
        let t = hinf_tightness(
            1.0,
            "three lags",
            [lag(1.0, 4.0), lag(2.0, 5.0), lag(1.0, 2.0)],
            &Settings::default(),
        )
        .unwrap();
        assert!((t.true_peak - 0.5).abs() < 1e-6, "{t:?}");
        assert!(
            (t.ratio - 2.0).abs() < 1e-5 && t.how.contains("a = 2"),
            "{t:?}"
        );
        // An unstable frozen system has no finite bound: an error, not a ratio.
        assert!(hinf_tightness(1.0, "unstable", [lag(1.0, -1.0)], &Settings::default()).is_err());
        assert!(hinf_tightness(1.0, "empty", [], &Settings::default()).is_err());
    }
}
