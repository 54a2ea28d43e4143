//! How tight the two `γ` of the higher level are
//! (docs/theory/ch7.md#tightness): each against the 27 corner plants over
//! the premise rectangle (the set the certificate covers) and against the
//! exact bilinear plant family on the speed curve (the physical plants, a
//! subset), plus the least `γ₁`, `γ₂` of the LMIs with the gains fixed.

use faer::Mat;
use lpvev_lpv::analysis::{Frozen, Tightness};
use lpvev_lpv::synthesis::input_constrained::{
    corner_tightness, fixed_gain_gammas, normalised_tightness, Channel, InputConstrainedDesign,
    InputConstraint,
};
use lpvev_lpv::synthesis::DesignOptions;
use lpvev_lpv::StateSpace;
use serde_json::{json, Value};

use crate::ch7::exact_plant;
use crate::ch7::model::DesignData;
use crate::{AppError, ChapterOutput};

/// Premise grid points per axis of the corner sweep.
pub(super) const RECTANGLE_POINTS: usize = 11;
/// Speeds of the exact-family sweep.
pub(super) const EXACT_SPEEDS: usize = 31;
/// Largest `γ / true peak` accepted for a least `γ` of the gains fixed.
pub(super) const ANALYSIS_FACTOR: f64 = 2.0;

/// The tightness of `γ₁` and `γ₂`.
pub(super) struct Tightnesses {
    /// `γ₁` (prescribed) against the corner plants.
    pub(super) g1_corners: Tightness,
    /// `γ₁` against the exact plant family.
    pub(super) g1_exact: Tightness,
    /// `γ₂` (minimised) against the corner plants.
    pub(super) g2_corners: Tightness,
    /// `γ₂` against the exact plant family.
    pub(super) g2_exact: Tightness,
    /// The least `γ₁` with the gains fixed, against the corner plants.
    pub(super) g1_least: Tightness,
    /// The least `γ₂` with the gains fixed, against the corner plants.
    pub(super) g2_least: Tightness,
}

/// The frozen loops of the exact plants (speed grid × `N_c, N_m` ∈
/// {−1, −½, 0, ½, 1}) of one channel.
fn exact_loops(
    data: &DesignData,
    d: &InputConstrainedDesign,
    channel: Channel,
) -> Result<Vec<Frozen>, AppError> {
    let c = data.plant().c;
    let (v0, v1) = data.v_range;
    let ns = [-1.0, -0.5, 0.0, 0.5, 1.0];
    let lti = |e: lpvev_lpv::LtiError| AppError::Other(format!("exact plant sweep: {e}"));
    let mut out = Vec::new();
    for k in 0..EXACT_SPEEDS {
        let v = v0 + (v1 - v0) * k as f64 / (EXACT_SPEEDS - 1) as f64;
        let kv = d.gain(&[v]).map_err(AppError::design("chapter 7, K(ρ)"))?;
        for &nc in &ns {
            for &nm in &ns {
                let (a, b1, b2) = exact_plant(data, v, nc, nm);
                let e = match channel {
                    Channel::D => Mat::identity(2, 2),
                    Channel::W => b2,
                };
                let ne = e.ncols();
                let system = StateSpace::new(&a + &b1 * &kv, e, c.clone(), Mat::zeros(2, ne))
                    .map_err(lti)?;
                out.push(Frozen {
                    label: format!("v = {v:.2} m/s, N_c = {nc}, N_m = {nm}"),
                    system,
                });
            }
        }
    }
    Ok(out)
}

/// Sweeps both channels (module docs).
pub(super) fn tightness(
    data: &DesignData,
    d: &InputConstrainedDesign,
) -> Result<Tightnesses, AppError> {
    let plant = data.plant();
    let settings = DesignOptions::default().settings;
    let c = InputConstraint {
        u_max: data.u_max,
        zeta: data.zeta,
    };
    let least = fixed_gain_gammas(&plant, &c, &d.gains, &settings)
        .map_err(AppError::design("chapter 7, Thm 7.2 with the gains fixed"))?;
    let corners = |ch: Channel, g: f64| {
        corner_tightness(&plant, &d.gains, ch, g, RECTANGLE_POINTS, &settings)
            .map_err(AppError::design("chapter 7, corner-plant sweep"))
    };
    let exact = |ch: Channel, g: f64| -> Result<Tightness, AppError> {
        let grid = format!(
            "exact bilinear plants: {EXACT_SPEEDS} speeds of [{}, {}] m/s × N_c, N_m ∈ {{−1, −½, 0, ½, 1}}",
            data.v_range.0, data.v_range.1
        );
        normalised_tightness(g, &grid, exact_loops(data, d, ch)?, &settings)
            .map_err(AppError::design("chapter 7, exact-plant sweep"))
    };
    let g1_corners = corners(Channel::D, d.gamma1)?;
    let g2_corners = corners(Channel::W, d.gamma2)?;
    let rescale = |t: &Tightness, g: f64| Tightness::new(g, t.true_peak, t.how.clone());
    Ok(Tightnesses {
        g1_least: rescale(&g1_corners, least.gamma1),
        g2_least: rescale(&g2_corners, least.gamma2),
        g1_exact: exact(Channel::D, d.gamma1)?,
        g2_exact: exact(Channel::W, d.gamma2)?,
        g1_corners,
        g2_corners,
    })
}

/// `{certified, true_peak, ratio, how}`.
pub(super) fn tightness_json(t: &Tightness) -> Value {
    json!({ "certified": t.certified, "true_peak": t.true_peak, "ratio": t.ratio, "how": t.how })
}

/// The checks that can fail: both `γ` sound against the corner sweep,
/// which must find at least the exact family's peak (a subset of the
/// covered set: two sweeps of one set); the least `γ` of the gains fixed
/// no larger than the design's and within [`ANALYSIS_FACTOR`] of the peak.
pub(super) fn check(out: &mut ChapterOutput, t: &Tightnesses) {
    for (name, c, e, l) in [
        ("gamma1", &t.g1_corners, &t.g1_exact, &t.g1_least),
        ("gamma2", &t.g2_corners, &t.g2_exact, &t.g2_least),
    ] {
        out.check(
            format!("design_{name}_tightness"),
            c.within(f64::INFINITY, 1e-6)
                && c.true_peak >= e.true_peak * (1.0 - 1e-9)
                && l.certified <= c.certified * (1.0 + 1e-6)
                && l.within(ANALYSIS_FACTOR, 1e-6),
            format!(
                "certified {:.4}: gamma_over_true_peak {:.4} against the corner plants (peak {:.4}), {:.4} against the \
                 exact plants (peak {:.4}); with the gains fixed the LMIs certify {:.4}, ratio {:.4} ≤ {ANALYSIS_FACTOR} ({})",
                c.certified, c.ratio, c.true_peak, e.ratio, e.true_peak, l.certified, l.ratio, c.how
            ),
        );
    }
}

/// The report's paragraph.
pub(super) fn markdown(t: &Tightnesses) -> String {
    format!(
        "**How tight the certificates are** (docs/theory/ch7.md#tightness): γ₁ = {:.4} (prescribed) is {:.3}× the worst \
         ‖T_dz‖∞ = {:.4} of the 27 corner plants over the premise rectangle (the set the certificate covers) and {:.3}× \
         the exact plants' {:.4}; γ₂ = {:.4} (minimised) is {:.3}× the corner plants' ‖T_wz‖∞ = {:.4} and {:.3}× the \
         exact plants' {:.4}. With the gains fixed the same LMIs certify γ₁ = {:.4} ({:.3}× the corner peak) and \
         γ₂ = {:.4} ({:.3}×).\n\n",
        t.g1_corners.certified,
        t.g1_corners.ratio,
        t.g1_corners.true_peak,
        t.g1_exact.ratio,
        t.g1_exact.true_peak,
        t.g2_corners.certified,
        t.g2_corners.ratio,
        t.g2_corners.true_peak,
        t.g2_exact.ratio,
        t.g2_exact.true_peak,
        t.g1_least.certified,
        t.g1_least.ratio,
        t.g2_least.certified,
        t.g2_least.ratio,
    )
}
