//! How tight the chapter's certificates are (docs/theory/ch6.md#tightness):
//! every certified `γ` against the true worst case of the frozen loops it
//! covers, and the checks that can fail.
//!
//! * Controller 1 and Thm 6.1-J: `γ_cert` of the analysis LMI (at 40 ms and
//!   at the strict 42.5 ms) against the constant-delay H∞ norm over a grid
//!   of `λ ∈ [−1, 1]` and of delays `τ ∈ [0, bound]`
//!   ([`delayed_tightness`]: exact in the frequency domain, cross-checked
//!   at `τ = 0` by the exact delay-free norm and the bounded-real LMI).
//! * Cor. 6.1 (`γ₁,min`) and Controller 2 (prescribed `γ₁`): delay-free,
//!   against the frozen `λ` grid.  Controller 2's `γ₁` is fixed, not
//!   minimised, so [`delay_free_analysis`] (Cor. 6.1 with its gain fixed)
//!   gives the least `γ₁` the gain earns, and its tightness is reported too.

use lpvev_lpv::analysis::Tightness;
use lpvev_lpv::synthesis::delayed_feedback::{
    delay_free_analysis, delayed_tightness, DelayOptions, DelaySweep, DelayedDesign, UncertainPlant,
};
use lpvev_lpv::synthesis::Design;
use serde_json::{json, Value};

use super::design::Designs;
use crate::error::AppError;
use crate::output::ChapterOutput;

/// Largest `γ / true peak` accepted for a `γ` minimised for the fixed
/// gain (the analysis LMIs; docs/theory/ch6.md#tightness).
pub const ANALYSIS_FACTOR: f64 = 1.5;

/// The tightness of every certified bound of the chapter.
pub struct Tightnesses {
    /// Controller 1: `γ_cert` at 40 ms.
    pub c1: Tightness,
    /// Controller 1: `γ_cert` at 42.5 ms.
    pub c1_strict: Tightness,
    /// Thm 6.1-J: `γ_cert` at 40 ms.
    pub c1_jensen: Tightness,
    /// Thm 6.1-J: `γ_cert` at 42.5 ms.
    pub c1_jensen_strict: Tightness,
    /// Cor. 6.1, `γ₁,min` (delay-free).
    pub c2_min: Tightness,
    /// Controller 2, the prescribed `γ₁` (delay-free).
    pub c2: Tightness,
    /// Controller 2, the least `γ₁` of Cor. 6.1 with its gain fixed.
    pub c2_least: Tightness,
}

/// The LMI settings the designs were solved with.
fn settings() -> lpvev_lmi::Settings {
    DelayOptions::default().design.settings
}

fn delayed(
    plant: &UncertainPlant,
    d: &DelayedDesign,
    at: usize,
    what: &str,
) -> Result<Tightness, AppError> {
    let a = d
        .delay
        .analyses
        .get(at)
        .ok_or_else(|| AppError::Other(format!("{what}: no analysis LMI at bound {at}")))?;
    delayed_tightness(
        a.gamma,
        plant,
        d.gain(),
        a.tau_max,
        &DelaySweep::default(),
        &settings(),
    )
    .map_err(AppError::design(format!(
        "chapter 6, true worst case of {what}"
    )))
}

fn delay_free(
    plant: &UncertainPlant,
    d: &Design,
    gamma: f64,
    what: &str,
) -> Result<Tightness, AppError> {
    delayed_tightness(
        gamma,
        plant,
        &d.gains[0],
        0.0,
        &DelaySweep::default(),
        &settings(),
    )
    .map_err(AppError::design(format!(
        "chapter 6, true worst case of {what}"
    )))
}

/// Sweeps every design of `d` (module docs).
pub fn tightness(d: &Designs) -> Result<Tightnesses, AppError> {
    let p = &d.plant;
    let least = delay_free_analysis(p, &d.c2.gains[0], &settings()).map_err(AppError::design(
        "chapter 6, Controller 2: Cor. 6.1 with the gain fixed",
    ))?;
    Ok(Tightnesses {
        c1: delayed(p, &d.c1, 0, "Controller 1")?,
        c1_strict: delayed(p, &d.c1, 1, "Controller 1 (42.5 ms)")?,
        c1_jensen: delayed(p, &d.c1_jensen, 0, "Thm 6.1-J")?,
        c1_jensen_strict: delayed(p, &d.c1_jensen, 1, "Thm 6.1-J (42.5 ms)")?,
        c2_min: delay_free(p, &d.c2_min, d.c2_min.gamma, "Cor. 6.1 min γ₁")?,
        c2: delay_free(p, &d.c2, d.c2.gamma, "Controller 2")?,
        c2_least: delay_free(p, &d.c2, least, "Controller 2 (least γ₁)")?,
    })
}

/// `{certified, true_peak, ratio, how}` of one bound.
pub fn tightness_json(t: &Tightness) -> Value {
    json!({
        "certified": t.certified,
        "true_peak": t.true_peak,
        "ratio": t.ratio,
        "how": t.how,
    })
}

/// The checks that can fail (docs/theory/ch6.md#tightness): each
/// analysis-LMI `γ` sound against its sweep and within
/// [`ANALYSIS_FACTOR`] of it; Controller 2's least `γ₁` no larger than the
/// prescribed one and within the same factor.
pub fn check_tightness(out: &mut ChapterOutput, t: &Tightnesses) {
    for (name, a, b) in [
        ("c1", &t.c1, &t.c1_strict),
        ("c1_jensen", &t.c1_jensen, &t.c1_jensen_strict),
    ] {
        out.check(
            format!("{name}_gamma_cert_tightness"),
            a.within(ANALYSIS_FACTOR, 1e-6) && b.within(ANALYSIS_FACTOR, 1e-6),
            format!(
                "γ_cert = {:.4} (40 ms) and {:.4} (42.5 ms) against the constant-delay frozen peaks {:.4} and {:.4}: \
                 gamma_over_true_peak = {:.4} and {:.4} ≤ {ANALYSIS_FACTOR} ({})",
                a.certified, b.certified, a.true_peak, b.true_peak, a.ratio, b.ratio, a.how
            ),
        );
    }
    out.check(
        "c2_least_gamma1_tightness",
        t.c2_least.certified <= t.c2.certified * (1.0 + 1e-6)
            && t.c2_least.within(ANALYSIS_FACTOR, 1e-6)
            && t.c2_min.within(ANALYSIS_FACTOR, 1e-6),
        format!(
            "Controller 2: prescribed γ₁ = {:.4} (gamma_over_true_peak {:.4}); Cor. 6.1 with its gain fixed certifies \
             γ₁ = {:.4}, true delay-free peak {:.4}: ratio {:.4} ≤ {ANALYSIS_FACTOR}; Cor. 6.1 min γ₁ = {:.4}, peak {:.4}, \
             ratio {:.4} ({})",
            t.c2.certified,
            t.c2.ratio,
            t.c2_least.certified,
            t.c2_least.true_peak,
            t.c2_least.ratio,
            t.c2_min.certified,
            t.c2_min.true_peak,
            t.c2_min.ratio,
            t.c2.how
        ),
    );
}

/// The report's paragraph.
pub fn markdown(t: &Tightnesses, gamma_lmi: f64) -> String {
    format!(
        "## How tight the certificates are\n\n\
         The true worst case is the largest constant-delay H∞ norm over λ ∈ [−1, 1] and τ ∈ [0, bound] \
         (docs/theory/ch6.md#tightness; a constant delay is one admissible τ(t), so each ratio is an upper bound). \
         Controller 1: γ_cert = {:.3} against {:.3} at 40 ms (gamma_over_true_peak {:.3}), {:.3} against {:.3} at \
         42.5 ms ({:.3}); the book LMI's own γ = {:.3} is {:.3}× the true peak but is not a proven bound. \
         Thm 6.1-J: {:.3} against {:.3} ({:.3}) and {:.3} against {:.3} ({:.3}). Cor. 6.1 min γ₁ = {:.3} against the \
         delay-free peak {:.3} ({:.3}). Controller 2: the prescribed γ₁ = {:.3} against {:.3} ({:.3}); Cor. 6.1 with \
         its gain fixed certifies γ₁ = {:.3} ({:.3}).\n\n",
        t.c1.certified,
        t.c1.true_peak,
        t.c1.ratio,
        t.c1_strict.certified,
        t.c1_strict.true_peak,
        t.c1_strict.ratio,
        gamma_lmi,
        gamma_lmi / t.c1.true_peak,
        t.c1_jensen.certified,
        t.c1_jensen.true_peak,
        t.c1_jensen.ratio,
        t.c1_jensen_strict.certified,
        t.c1_jensen_strict.true_peak,
        t.c1_jensen_strict.ratio,
        t.c2_min.certified,
        t.c2_min.true_peak,
        t.c2_min.ratio,
        t.c2.certified,
        t.c2.true_peak,
        t.c2.ratio,
        t.c2_least.certified,
        t.c2_least.ratio,
    )
}
