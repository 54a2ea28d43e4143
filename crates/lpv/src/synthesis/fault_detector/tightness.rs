//! The true worst cases of a detector design and how tight its bounds are
//! (docs/theory/ch4.md#tightness).
//!
//! On a dense grid of frozen points `(v̂x, N₁, m₁)` (speeds equally spaced
//! over the range, `N₁` and `m₁` equally spaced in `[−1, 1]`, corners
//! included) the residual system's two channels are evaluated exactly per
//! system: the band peak of `G_d` (`δ_d → Rₑ`) by Bruinsma–Steinbuch on
//! `[0, ϖ]`, the band minimum of `|G_f|` (fault → `Rₑ`, one input and one
//! output) by a uniform frequency grid refined by golden-section search.
//! At the worst frozen system each is re-solved by the exact analysis LMI
//! of that one LTI system (the generalised KYP lemma, H∞ resp. H− form,
//! lossless), on the time-scaled system of docs/theory/ch4.md#time-scaling
//! (the gains are invariant) with its state balanced by a diagonal
//! similarity, and the two algorithms must agree to
//! [`AGREEMENT`] or the computation is an error.
//!
//! Three bounds are compared with these truths: the fixed `γ` of the
//! design, the least `γ` its LMI family certifies for the designed gains
//! ([`super::least_gamma`]), and the certified H− index `β*`.  For `β*`
//! the record's `ratio` is `true minimum / β*` (≥ 1 when sound), the
//! reciprocal of the `γ` convention, so that in both cases a ratio near 1
//! means a tight bound.

use faer::Mat;
use lpvev_lmi::Settings;

use super::model::FrozenPoint;
use super::verify::{linspace, residual_channels};
use super::{least_gamma, DetectorDesign, DetectorSettings, BISECTION_STEPS};
use crate::analysis::finite_frequency::{finite_frequency_gain, finite_frequency_index, Band};
use crate::analysis::Tightness;
use crate::error::LpvError;
use crate::lti::StateSpace;
use crate::synthesis::output_feedback::tightness::balance;

/// Default grid of [`true_extremes`]: speeds × values of each of `N₁`,
/// `m₁` (41 × 5 × 5 = 1025 frozen systems).
pub const TRUE_PEAK_GRID: (usize, usize) = (41, 5);

/// Frequencies of the uniform grid of [`band_minimum`] before refinement.
pub const MINIMUM_GRID: usize = 201;

/// Relative agreement required between a sweep's extreme and the exact
/// analysis LMI at its frozen system.
pub const AGREEMENT: f64 = 1e-4;

/// The extreme of one channel over a sweep and where it is attained.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extreme {
    /// The band peak of `|G_d|` (largest over the grid) or the band
    /// minimum of `|G_f|` (smallest over the grid).
    pub value: f64,
    /// The frozen point attaining it.
    pub point: FrozenPoint,
}

/// Both channels' extremes over one grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extremes {
    /// Largest band peak of `|G_d|`.
    pub disturbance_peak: Extreme,
    /// Smallest band minimum of `|G_f|`.
    pub fault_minimum: Extreme,
    /// Speeds, values of `N₁` (and of `m₁`) of the grid.
    pub grid: (usize, usize),
    /// Frozen systems swept.
    pub count: usize,
}

/// The design's three bounds against the true worst cases.
#[derive(Clone, Debug, PartialEq)]
pub struct DetectorTightness {
    /// The design's fixed `γ` against the true band peak of `|G_d|`.
    pub fixed_gamma: Tightness,
    /// The least `γ` of Theorem 4.6 for the designed gains against the
    /// same peak.
    pub least_gamma: Tightness,
    /// `β*` against the true band minimum of `|G_f|`; `ratio` = true
    /// minimum / `β*`.
    pub beta: Tightness,
    /// The sweep's extremes and where they are attained.
    pub extremes: Extremes,
}

/// `min_{0 ≤ ω ≤ ϖ} |G(jω)|` of a one-input one-output system: the
/// smallest of [`MINIMUM_GRID`] equally spaced frequencies (band edges
/// included), refined by golden-section search between its neighbours to
/// a relative width of 10⁻¹⁰ of the band.  Returns the value and its
/// frequency.
pub fn band_minimum(g: &StateSpace, band: f64) -> Result<(f64, f64), LpvError> {
    let gain =
        |w: f64| -> Result<f64, LpvError> { Ok(g.sigma(w)?.first().copied().unwrap_or(0.0)) };
    let n = MINIMUM_GRID;
    let step = band / (n - 1) as f64;
    let (mut best, mut at) = (f64::INFINITY, 0usize);
    for k in 0..n {
        let v = gain(step * k as f64)?;
        if v < best {
            (best, at) = (v, k);
        }
    }
    let (mut lo, mut hi) = (
        step * at.saturating_sub(1) as f64,
        (step * (at + 1) as f64).min(band),
    );
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
    let (mut f1, mut f2) = (gain(x1)?, gain(x2)?);
    while hi - lo > 1e-10 * band {
        if f1 <= f2 {
            (hi, x2, f2) = (x2, x1, f1);
            x1 = hi - phi * (hi - lo);
            f1 = gain(x1)?;
        } else {
            (lo, x1, f1) = (x1, x2, f2);
            x2 = lo + phi * (hi - lo);
            f2 = gain(x2)?;
        }
    }
    let mut out = (best, step * at as f64);
    for (v, w) in [(f1, x1), (f2, x2)] {
        if v < out.0 {
            out = (v, w);
        }
    }
    Ok(out)
}

/// The band peak of `|G_d|` and the band minimum of `|G_f|` over
/// `speeds` equally spaced `v̂x` × `levels` equally spaced `N₁` ×
/// `levels` equally spaced `m₁` (at least 2 of each: ends and corners
/// included).
pub fn true_extremes(
    design: &DetectorDesign,
    speeds: usize,
    levels: usize,
) -> Result<Extremes, LpvError> {
    let (ns, nl) = (speeds.max(2), levels.max(2));
    let model = &design.model;
    let start = FrozenPoint {
        vx_hat: model.v_min,
        n1: -1.0,
        m1: -1.0,
    };
    let mut peak = Extreme {
        value: f64::NEG_INFINITY,
        point: start,
    };
    let mut minimum = Extreme {
        value: f64::INFINITY,
        point: start,
    };
    let mut count = 0;
    for vx_hat in linspace(model.v_min, model.v_max, ns) {
        for n1 in linspace(-1.0, 1.0, nl) {
            for m1 in linspace(-1.0, 1.0, nl) {
                let point = FrozenPoint { vx_hat, n1, m1 };
                let (gf, gd) = residual_channels(model, design, &point)?;
                let p = gd.hinf_norm_band(0.0, design.band)?;
                if p > peak.value {
                    peak = Extreme { value: p, point };
                }
                let (m, _) = band_minimum(&gf, design.band)?;
                if m < minimum.value {
                    minimum = Extreme { value: m, point };
                }
                count += 1;
            }
        }
    }
    Ok(Extremes {
        disturbance_peak: peak,
        fault_minimum: minimum,
        grid: (ns, nl),
        count,
    })
}

/// `g` in the time unit `1/s₀` (docs/theory/ch4.md#time-scaling): `A/s₀`, `B/s₀`;
/// its gain at `ω/s₀` equals `g`'s at `ω`.
fn time_scaled(g: &StateSpace, s0: f64) -> Result<StateSpace, LpvError> {
    let a: Mat<f64> = g.a() * faer::Scale(1.0 / s0);
    let b: Mat<f64> = g.b() * faer::Scale(1.0 / s0);
    Ok(StateSpace::new(a, b, g.c().clone(), g.d().clone())?)
}

fn point_text(p: &FrozenPoint) -> String {
    format!(
        "v̂x = {:.3} m/s, N₁ = {:+.2}, m₁ = {:+.2}",
        p.vx_hat, p.n1, p.m1
    )
}

/// The exact analysis LMI at the worst frozen system of one channel
/// (`hinf`: the GKYP H∞ bound of `G_d`, else the GKYP H− index of `G_f`)
/// and its relative difference from the sweep; an error beyond [`AGREEMENT`].
fn cross_check(
    design: &DetectorDesign,
    settings: &DetectorSettings,
    worst: &Extreme,
    hinf: bool,
) -> Result<(f64, f64), LpvError> {
    let (gf, gd) = residual_channels(&design.model, design, &worst.point)?;
    let s0 = settings.time_scale;
    let sys = balance(&time_scaled(if hinf { &gd } else { &gf }, s0)?)?;
    let band = Band::Low {
        omega: design.band / s0,
    };
    // The exact bound: a strict margin far below the level (≥ 10⁻³ here),
    // raised tenfold while the solver's residual exceeds it.
    let mut result = None;
    for margin in [1e-10, 1e-9, 1e-8, 1e-7] {
        let exact = Settings {
            strict_margin: settings.settings.strict_margin.min(margin),
            ..settings.settings.clone()
        };
        let bound = if hinf {
            finite_frequency_gain(&sys, &band, &exact)
        } else {
            finite_frequency_index(&sys, &band, &exact)
        };
        match bound {
            Ok(b) => {
                result = Some(Ok(b.value));
                break;
            }
            Err(e) => result = Some(Err(e)),
        }
    }
    let lmi = result.unwrap_or(Ok(f64::NAN))?;
    let agree = (lmi - worst.value).abs() / worst.value;
    if agree.is_nan() || agree > AGREEMENT {
        return Err(LpvError::CertificateFailed {
            recipe: "true worst case of the frozen residual systems",
            reason: format!(
                "at {} the sweep's {} {} and the exact GKYP {} LMI {lmi} disagree",
                point_text(&worst.point),
                if hinf { "band peak" } else { "band minimum" },
                worst.value,
                if hinf { "H∞" } else { "H−" }
            ),
        });
    }
    Ok((lmi, agree))
}

/// The fixed `γ`, the least `γ` of [`least_gamma`] and `β*` of `design`
/// (made with `settings`) against the true extremes on `speeds × levels ×
/// levels` frozen points, each cross-checked by the exact GKYP LMI at its
/// worst system.  `how` of each record names the grid, the worst point and
/// both algorithms' numbers.
pub fn tightness(
    design: &DetectorDesign,
    settings: &DetectorSettings,
    speeds: usize,
    levels: usize,
) -> Result<DetectorTightness, LpvError> {
    let ex = true_extremes(design, speeds, levels)?;
    let (peak, minimum) = (&ex.disturbance_peak, &ex.fault_minimum);
    let (lmi_d, agree_d) = cross_check(design, settings, peak, true)?;
    let (lmi_f, agree_f) = cross_check(design, settings, minimum, false)?;
    let grid = format!(
        "{} frozen residual systems ({} speeds v̂x × {} values of N₁ × {} of m₁ in [−1, 1], corners included) on |ω| ≤ {:.4} rad/s",
        ex.count, ex.grid.0, ex.grid.1, ex.grid.1, design.band
    );
    let how_d = format!(
        "{grid}: band peak of |G_d| (Bruinsma–Steinbuch on the band) per system; worst at {}: {:.6}; \
         the exact GKYP H∞ LMI of that system gives {lmi_d:.6} (relative difference {agree_d:.1e})",
        point_text(&peak.point),
        peak.value
    );
    let least = least_gamma(design, settings, peak.value)?;
    let fixed_gamma = Tightness::new(design.gamma, peak.value, how_d.clone());
    let least_gamma = Tightness::new(
        least.gamma,
        peak.value,
        format!(
            "least γ of Thm 4.6 (4.49) over the polytope with the designed G₂ᵢ, L̃ᵢ fixed, {} \
             (strict margin {:.0e}, scaled units); {how_d}",
            least.below.map_or("γ² minimised".to_string(), |b| format!(
                "bisected by feasibility ({BISECTION_STEPS} steps: not certified at {b:.4})"
            )),
            least.margin
        ),
    );
    let true_min = minimum.value;
    let beta = Tightness {
        certified: design.beta,
        true_peak: true_min,
        ratio: true_min / design.beta,
        how: format!(
            "H− index: ratio = true minimum / β* (≥ 1 when sound); {grid}: band minimum of |G_f| \
             ({MINIMUM_GRID} frequencies refined by golden section) per system; smallest at {}: {true_min:.6}; \
             the exact GKYP H− LMI of that system gives {lmi_f:.6} (relative difference {agree_f:.1e})",
            point_text(&minimum.point)
        ),
    };
    Ok(DetectorTightness {
        fixed_gamma,
        least_gamma,
        beta,
        extremes: ex,
    })
}
