//! Identify, design and verify: the chapter-4 design model of the
//! simulator's vehicle, Corollary 4.1 per band (Table 4.1), each design
//! certified by its LMI margins and frozen-point verification and
//! re-checked by a dense frequency sweep of the frozen residual system,
//! and each of its bounds (the fixed `γ`, the least `γ` its LMI family
//! certifies for its gains, `β*`) set against the true worst case of the
//! frozen residual systems (docs/theory/ch4.md#tightness).

use std::time::Instant;

use lpvev_lpv::model::BicycleParams;
use lpvev_lpv::synthesis::fault_detector::tightness::{
    tightness, DetectorTightness, TRUE_PEAK_GRID,
};
use lpvev_lpv::synthesis::fault_detector::{
    fault_detector, verify, DetectorDesign, DetectorModel, DetectorSettings, FrozenPoint,
};
use lpvev_vehicle::presets;
use serde_json::json;

use super::BOOK_TABLE_4_1;
use crate::error::AppError;
use crate::output::ChapterOutput;

/// The design model of the `egv_ch4` simulator vehicle:
/// [`DetectorModel::for_vehicle`] of its `m, l_f, l_r, I_z` and small-slip
/// axle stiffnesses.
pub fn design_model() -> DetectorModel {
    let p = presets::egv_ch4();
    let (cf, cr) = p.derived().axle_cornering_stiffness;
    DetectorModel::for_vehicle(&BicycleParams {
        m: p.m,
        iz: p.iz,
        lf: p.lf,
        lr: p.lr,
        cf,
        cr,
    })
}

/// The book's settings of Corollary 4.1 on the band `[−f, f]`, `f = band_hz`.
pub fn settings(band_hz: f64) -> DetectorSettings {
    DetectorSettings {
        band: 2.0 * std::f64::consts::PI * band_hz,
        ..DetectorSettings::default()
    }
}

/// A band-limited design (Corollary 4.1 with the book's settings).
pub fn design(model: &DetectorModel, band_hz: f64) -> Result<DetectorDesign, AppError> {
    fault_detector(model, &settings(band_hz))
        .map_err(AppError::design(format!("chapter 4, band {band_hz} Hz")))
}

/// Largest `true minimum of |G_f| / β*` the `h_minus_true_minimum` check
/// accepts (docs/theory/ch4.md#tightness).
pub const BETA_FACTOR: f64 = 10.0;
/// Relative agreement of the σ̄ sweep with the true extremes.
const SWEEP_AGREEMENT: f64 = 1e-3;

/// The checks of one band that can fail (docs/theory/ch4.md#tightness): the
/// dense σ̄ sweep agrees with the true extremes (two algorithms); the least
/// `γ` is sound (≥ the true peak) and at most the fixed `γ`; `β*` is sound
/// and within [`BETA_FACTOR`] of the true minimum.
fn check_tightness(
    out: &mut ChapterOutput,
    band_hz: f64,
    t: &DetectorTightness,
    (min_f, max_d): (f64, f64),
    sweep_points: usize,
) {
    let agrees = |sweep: f64, truth: f64, max: bool| {
        let (hi, lo) = if max {
            (truth * (1.0 + 1e-6), truth * (1.0 - SWEEP_AGREEMENT))
        } else {
            (truth * (1.0 + SWEEP_AGREEMENT), truth * (1.0 - 1e-6))
        };
        sweep <= hi && sweep >= lo
    };
    let (fixed, least, beta) = (&t.fixed_gamma, &t.least_gamma, &t.beta);
    out.check(
        format!("h_inf_true_peak_{band_hz}hz"),
        agrees(max_d, fixed.true_peak, true)
            && least.true_peak <= least.certified * (1.0 + 1e-6)
            && least.certified <= fixed.certified * (1.0 + 1e-6),
        format!(
            "max |G_d| over the band ({sweep_points} frequencies; 24 frozen points and the truth's two worst) = {max_d:.6}, true band peak {:.6} \
             (relative agreement {SWEEP_AGREEMENT:e}); least γ of Thm 4.6 for the designed gains {:.4} \
             (gamma_over_true_peak {:.1}) ≤ fixed γ = {} (ratio {:.1}); {}",
            fixed.true_peak, least.certified, least.ratio, fixed.certified, fixed.ratio, least.how
        ),
    );
    out.check(
        format!("h_minus_true_minimum_{band_hz}hz"),
        agrees(min_f, beta.true_peak, false) && beta.ratio >= 1.0 - 1e-6 && beta.ratio <= BETA_FACTOR,
        format!(
            "min |G_f| over the band ({sweep_points} frequencies) = {min_f:.6}, true band minimum {:.6}; \
             true minimum / β* = {:.3} in [1, {BETA_FACTOR}] (β* = {:.4}); {}",
            beta.true_peak, beta.ratio, beta.certified, beta.how
        ),
    );
}

/// Dense sweep (`points` frequencies on `[0, ϖ]`) of `|G_f|` and `|G_d|`
/// at frozen points spread over speed and uncertainty and at `extra`:
/// `(min |G_f|, max |G_d|)`.
pub fn dense_sweep(
    model: &DetectorModel,
    d: &DetectorDesign,
    points: usize,
    extra: &[FrozenPoint],
) -> Result<(f64, f64), AppError> {
    let err = || AppError::design("chapter 4 dense sweep");
    let mut lo = f64::INFINITY;
    let mut hi = 0.0f64;
    let corners = [
        (-1.0, -1.0),
        (-1.0, 1.0),
        (1.0, -1.0),
        (1.0, 1.0),
        (0.0, 0.0),
        (0.5, -0.3),
    ];
    let mut frozen = Vec::new();
    for (k, &(n1, m1)) in corners.iter().enumerate() {
        for vx_hat in [1.0, 1.7 + 0.3 * k as f64, 4.5, 10.0] {
            frozen.push(FrozenPoint { vx_hat, n1, m1 });
        }
    }
    frozen.extend_from_slice(extra);
    for p in frozen {
        let (gf, gd) = verify::residual_channels(model, d, &p).map_err(err())?;
        let (f_lo, _) = verify::band_extremes(&gf, d.band, points).map_err(err())?;
        let (_, d_hi) = verify::band_extremes(&gd, d.band, points).map_err(err())?;
        lo = lo.min(f_lo);
        hi = hi.max(d_hi);
    }
    Ok((lo, hi))
}

/// The designs of Table 4.1 (one per band of [`BOOK_TABLE_4_1`], in that
/// order) and their table rows; records the certificate, sweep and trend
/// checks in `out`.
pub(super) fn table_4_1(
    out: &mut ChapterOutput,
    model: &DetectorModel,
    quick: bool,
) -> Result<(Vec<serde_json::Value>, Vec<DetectorDesign>), AppError> {
    let sweep_points = if quick { 4001 } else { 20_001 };
    let (speeds, levels) = TRUE_PEAK_GRID;
    let mut table = Vec::new();
    let mut designs = Vec::new();
    for &(band_hz, book) in &BOOK_TABLE_4_1 {
        let t0 = Instant::now();
        let d = design(model, band_hz)?;
        let secs = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        let t = tightness(&d, &settings(band_hz), speeds, levels).map_err(AppError::design(
            format!("chapter 4, true worst case of the {band_hz} Hz design"),
        ))?;
        let tightness_s = t1.elapsed().as_secs_f64();
        // The sweep's own points and the two worst frozen points of the truth.
        let worst = [
            t.extremes.disturbance_peak.point,
            t.extremes.fault_minimum.point,
        ];
        let (min_f, max_d) = dense_sweep(model, &d, sweep_points, &worst)?;
        out.check(
            format!("certificate_{band_hz}hz"),
            d.lmi_margin() > 0.0 && d.lmi.holds(),
            format!(
                "LMI margin {:.3e}; {} frozen points verified",
                d.lmi_margin(),
                d.verification.points.len()
            ),
        );
        check_tightness(out, band_hz, &t, (min_f, max_d), sweep_points);
        table.push(json!({
            "band_hz": band_hz,
            "beta": d.beta,
            "book_beta": book,
            "sweep_min_fault_gain": min_f,
            "sweep_max_disturbance_gain": max_d,
            "tightness": d.beta / min_f,
            "gamma": d.gamma,
            "gamma_over_true_peak": t.fixed_gamma.ratio,
            "gamma_tightness": tightness_json(&t.fixed_gamma),
            "least_gamma": t.least_gamma.certified,
            "least_gamma_over_true_peak": t.least_gamma.ratio,
            "least_gamma_tightness": tightness_json(&t.least_gamma),
            "true_min_over_beta": t.beta.ratio,
            "beta_tightness": tightness_json(&t.beta),
            "lmi_margin": d.lmi_margin(),
            "design_s": secs,
            "tightness_s": tightness_s,
        }));
        designs.push(d);
    }
    let betas: Vec<f64> = designs.iter().map(|d| d.beta).collect();
    out.claim(
        "beta_decreases_with_band",
        "Table 4.1: the fault sensitivity β* of the optimal detector decreases as the band widens (0.1 → 0.5 → 10 Hz)",
        format!(
            "β*(0.1 Hz) = {:.4}, β*(0.5 Hz) = {:.4}, β*(10 Hz) = {:.4}",
            betas[0], betas[1], betas[2]
        ),
        betas[0] >= betas[1] * (1.0 - 1e-4) && betas[1] > betas[2],
    );
    Ok((table, designs))
}

/// A [`lpvev_lpv::analysis::Tightness`] as JSON.
fn tightness_json(t: &lpvev_lpv::analysis::Tightness) -> serde_json::Value {
    serde_json::to_value(t).unwrap_or(serde_json::Value::Null)
}
