//! Certified finite-frequency bounds of a given LTI system: the smallest
//! `γ` (H∞ on the band), the largest `β` (H− index), and the same bounds
//! from the Finsler form with a chosen slack structure.

use faer::Mat;
use lpvev_lmi::{Certificate, Expr, Problem, Settings};

use super::*;
use crate::error::LpvError;
use crate::lti::StateSpace;

/// A certified finite-frequency bound of an LTI system.
#[derive(Clone, Debug)]
pub struct FiniteFrequencyBound {
    /// `γ*` (H∞) or `β*` (H−; 0 when no positive index can be certified).
    pub value: f64,
    /// The band it holds on.
    pub band: Band,
    /// `Re P` at the optimum.
    pub p: Mat<f64>,
    /// `Re Q` at the optimum.
    pub q: Mat<f64>,
    /// The LMI certificate at the returned point.
    pub certificate: Certificate,
}

const RECIPE_GAIN: &str = "finite-frequency H∞ bound (generalised KYP lemma)";
const RECIPE_INDEX: &str = "finite-frequency H− index (generalised KYP lemma)";
const RECIPE_FINSLER: &str = "finite-frequency bound (Finsler form of the generalised KYP lemma)";

fn check_system(sys: &StateSpace, recipe: &'static str) -> Result<(), LpvError> {
    if sys.time_domain() != crate::lti::TimeDomain::Continuous {
        return Err(LpvError::Unsupported {
            what: recipe,
            reason: "needs a continuous-time system",
        });
    }
    Ok(())
}

fn solve_bound(
    sys: &StateSpace,
    band: &Band,
    perf: Performance,
    hermitian: bool,
    settings: &Settings,
    recipe: &'static str,
) -> Result<FiniteFrequencyBound, LpvError> {
    band.validate()?;
    check_system(sys, recipe)?;
    let wrap = |e| LpvError::from_lmi(recipe, e);
    let mut lmi = Problem::new();
    let mult = declare_multipliers(&mut lmi, "", sys.nstates(), band, hermitian).map_err(wrap)?;
    let level = lmi.scalar(match perf {
        Performance::Hinf => "γ²",
        Performance::Hminus => "β²",
    });
    let theta = performance_theta(sys.c(), sys.d(), perf, &level);
    let f = gkyp_lmi(sys.a(), sys.b(), &mult, &theta);
    lmi.negative_definite("generalised KYP", &f).map_err(wrap)?;
    optimise_level(lmi, &mult, &level, perf, band, settings, recipe)
}

/// Optimises the squared level (`γ²` down, `β²` up) of a bound LMI already
/// added to `lmi` and returns the bound with its multipliers and certificate.
fn optimise_level(
    mut lmi: Problem,
    mult: &GkypMultipliers,
    level: &Expr,
    perf: Performance,
    band: &Band,
    settings: &Settings,
    recipe: &'static str,
) -> Result<FiniteFrequencyBound, LpvError> {
    let wrap = |e| LpvError::from_lmi(recipe, e);
    match perf {
        Performance::Hinf => lmi.minimise(level),
        // The LMI implies the frequency-domain inequality, so β² stays below
        // the band minimum of σ_min² (and tends to 0⁻ for wide G).
        Performance::Hminus => lmi.maximise(level),
    }
    .map_err(wrap)?;
    let sol = lmi.solve(settings).map_err(wrap)?;
    let v = sol.scalar(level).map_err(wrap)?;
    Ok(FiniteFrequencyBound {
        value: v.max(0.0).sqrt(),
        band: *band,
        p: sol.value(&mult.p).map_err(wrap)?,
        q: sol.value(&mult.q).map_err(wrap)?,
        certificate: sol.certificate().clone(),
    })
}

/// `γ* = min γ` such that `σ̄(G(jω)) < γ` on `band` by the GKYP lemma
/// (Hermitian multipliers for the middle band).  Exact (lossless) for LTI
/// systems without poles on the band of the imaginary axis.
pub fn finite_frequency_gain(
    sys: &StateSpace,
    band: &Band,
    settings: &Settings,
) -> Result<FiniteFrequencyBound, LpvError> {
    solve_bound(sys, band, Performance::Hinf, true, settings, RECIPE_GAIN)
}

/// [`finite_frequency_gain`] with real `P`, `Q` (sufficient; for the
/// middle band possibly larger than the Hermitian bound).
pub fn finite_frequency_gain_real(
    sys: &StateSpace,
    band: &Band,
    settings: &Settings,
) -> Result<FiniteFrequencyBound, LpvError> {
    solve_bound(sys, band, Performance::Hinf, false, settings, RECIPE_GAIN)
}

/// `β* = max β` such that `σ_min(G(jω)) > β` on `band` (the H− index;
/// meaningful for square or tall `G`, 0 when no positive index is certified).
pub fn finite_frequency_index(
    sys: &StateSpace,
    band: &Band,
    settings: &Settings,
) -> Result<FiniteFrequencyBound, LpvError> {
    solve_bound(sys, band, Performance::Hminus, true, settings, RECIPE_INDEX)
}

/// Which slack blocks of the Finsler form are free in [`finsler_gain`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SlackStructure {
    /// All of `X₁₂, X₂₁, X₂₂, X₃₂, X₄₁, X₄₂` free (the chapter-4 structure).
    Full,
    /// Only `X₂₁ = D` and `X₃₂ = H` (the chapter-3 structure, Lemma 3.2).
    Observer,
}

/// The bound of [`finite_frequency_gain`] / [`finite_frequency_index`]
/// from the Finsler form [`finsler_lmi`] with the given slack structure
/// (real bands; needs `D = 0`).  With [`SlackStructure::Full`] it equals
/// the GKYP bound (Finsler's lemma is exact); a restricted structure gives
/// a sufficient bound, never smaller for H∞ (never larger for H−).
pub fn finsler_gain(
    sys: &StateSpace,
    band: &Band,
    perf: Performance,
    structure: SlackStructure,
    settings: &Settings,
) -> Result<FiniteFrequencyBound, LpvError> {
    band.validate()?;
    check_system(sys, RECIPE_FINSLER)?;
    if band.is_complex() {
        return Err(LpvError::Unsupported {
            what: RECIPE_FINSLER,
            reason: "the Finsler analysis is for the low and high bands and the entire range",
        });
    }
    if sys.d().norm_max() != 0.0 {
        return Err(LpvError::Unsupported {
            what: RECIPE_FINSLER,
            reason: "the Finsler form of docs/theory/ch3.md#finsler assumes D = 0",
        });
    }
    let (n, m, p) = (sys.nstates(), sys.ninputs(), sys.noutputs());
    let (a, b) = (sys.a(), sys.b());
    let wrap = |e| LpvError::from_lmi(RECIPE_FINSLER, e);
    let mut lmi = Problem::new();
    let mult = declare_multipliers(&mut lmi, "", n, band, false).map_err(wrap)?;
    let level = lmi.scalar("level");
    let x21 = lmi.full("X21", n, n);
    let x32 = lmi.full("X32", p, p);
    let full = structure == SlackStructure::Full;
    let mut free = |name: &str, r: usize, c: usize| full.then(|| lmi.full(name, r, c));
    let x12 = free("X12", n, p);
    let x22 = free("X22", n, p);
    let x41 = free("X41", m, n);
    let x42 = free("X42", m, p);
    let f = Finsler {
        c: sys.c().clone(),
        x12,
        x21_a: &x21 * a,
        x21_b: &x21 * b,
        x21,
        x22,
        x32: Some(x32),
        x41_a: x41.as_ref().map(|x| x * a),
        x41_b: x41.as_ref().map(|x| x * b),
        x41,
        x42,
    };
    let fm = finsler_lmi(&mult, &f, perf, &level).map_err(wrap)?;
    lmi.negative_definite("Finsler GKYP", &fm).map_err(wrap)?;
    optimise_level(lmi, &mult, &level, perf, band, settings, RECIPE_FINSLER)
}
