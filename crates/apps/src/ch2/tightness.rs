//! How tight the two certificates are (docs/theory/ch2.md#tightness): each
//! observer's `γ*` against the true worst case of its frozen error
//! systems (`SlidingModeDesign::tightness`: exact H∞ norms on
//! [`TRUE_PEAK_SPEEDS`] speeds × every `k` corner, the bounded-real LMI
//! at the worst), a second algorithm on part of that grid (`σ̄` on a
//! logarithmic frequency grid, which must agree with it), and the checks
//! that can fail: Observer 1 within [`OBSERVER1_FACTOR`] of its true peak;
//! Observer 2's `γ*` the LMI's floor over a channel that vanishes with
//! exact weights.

use lpvev_lmi::Settings;
use lpvev_lpv::analysis::Tightness;
use lpvev_lpv::synthesis::sliding_mode_observer::{SlidingModeDesign, TRUE_PEAK_SPEEDS};

use crate::{AppError, ChapterOutput};

/// The largest `γ* / true peak` Observer 1 may have: a bound an order of
/// magnitude above what the design does fails (docs/theory/ch2.md#tightness).
pub(super) const OBSERVER1_FACTOR: f64 = 10.0;
/// Relative agreement of the `σ̄` sweep with the true peak (the frequency
/// grid's resolution).
const SWEEP_AGREEMENT: f64 = 1e-3;
/// Every `SWEEP_STRIDE`-th speed of the true-peak grid is swept in `σ̄`.
const SWEEP_STRIDE: usize = 5;
/// Frequencies of the `σ̄` sweep besides `ω = 0`.
const FREQUENCIES: usize = 701;

/// The tightness of both observers.
pub(super) fn tightness(
    designs: &[SlidingModeDesign; 2],
    settings: &Settings,
) -> Result<[Tightness; 2], AppError> {
    let of = |d: &SlidingModeDesign, what: &str| {
        d.tightness(TRUE_PEAK_SPEEDS, settings)
            .map_err(AppError::design(format!("true peak of {what}")))
    };
    Ok([
        of(&designs[0], "Observer 1")?,
        of(&designs[1], "Observer 2")?,
    ])
}

/// The `σ̄` sweep of one observer.
#[derive(Clone, Copy, Debug)]
pub(super) struct Sweep {
    /// The largest `σ̄` found.
    pub peak: f64,
    /// The frozen error systems swept.
    pub count: usize,
    /// Whether the weight-error column of every swept system is exactly 0.
    pub empty: bool,
}

/// The `σ̄` sweeps of both observers ([`sigma_sweep`]).
pub(super) fn sweeps(designs: &[SlidingModeDesign; 2]) -> Result<[Sweep; 2], AppError> {
    Ok([sigma_sweep(&designs[0])?, sigma_sweep(&designs[1])?])
}

/// The largest `σ̄` of the frozen error systems on every
/// [`SWEEP_STRIDE`]-th speed of the true-peak grid × the `k` corners, at
/// `0` and [`FREQUENCIES`] frequencies log-spaced over `[10⁻³, 10⁴]` rad/s.
fn sigma_sweep(d: &SlidingModeDesign) -> Result<Sweep, AppError> {
    let err = |e: lpvev_lpv::LpvError| AppError::Other(format!("σ̄ sweep: {e}"));
    let map = d.problem.sys.map();
    let (lo, hi) = map
        .speed_range()
        .ok_or_else(|| AppError::Other("σ̄ sweep: not a speed map".into()))?;
    let mut freqs = vec![0.0];
    let nf = FREQUENCIES - 1;
    freqs.extend((0..=nf).map(|k| 10f64.powf(-3.0 + 7.0 * k as f64 / nf as f64)));
    let nu = d.problem.sys.vertices()[0].b.ncols();
    let (mut peak, mut count, mut empty) = (0.0f64, 0, true);
    for s in (0..TRUE_PEAK_SPEEDS).step_by(SWEEP_STRIDE) {
        let vx = lo + (hi - lo) * s as f64 / (TRUE_PEAK_SPEEDS - 1) as f64;
        let alpha = map.weights(&[vx]).map_err(err)?;
        for k in d.weight_error_corners() {
            let g = d.frozen_error_system(&alpha, &k).map_err(err)?;
            let b = g.b();
            empty &= (0..b.nrows()).all(|i| (0..nu).all(|j| b[(i, j)] == 0.0));
            let sig = g
                .sigma_sweep(&freqs)
                .map_err(|e| AppError::Other(format!("σ̄ sweep: {e}")))?;
            peak = sig.into_iter().fold(peak, f64::max);
            count += 1;
        }
    }
    Ok(Sweep { peak, count, empty })
}

/// The checks of the tightness (docs/theory/ch2.md#tightness): per
/// observer, the `σ̄` sweep agrees with the true peak; Observer 1 within
/// [`OBSERVER1_FACTOR`]; Observer 2's weight-error channel identically 0,
/// its `γ*²` at the LMI's strict margin and its true peak far below `γ*`.
pub(super) fn check(
    out: &mut ChapterOutput,
    designs: &[SlidingModeDesign; 2],
    t: &[Tightness; 2],
    sweeps: &[Sweep; 2],
    settings: &Settings,
) {
    let empty2 = sweeps[1].empty;
    for (i, name) in ["observer1", "observer2"].iter().enumerate() {
        let Sweep { peak, count, .. } = sweeps[i];
        let truth = t[i].true_peak;
        out.check(
            format!("{name}_sweep_agrees_with_true_peak"),
            peak <= truth * (1.0 + 1e-9) && peak >= truth * (1.0 - SWEEP_AGREEMENT),
            format!(
                "max σ̄ over {} frequencies on {count} frozen error systems: {peak:.6e}; true peak {truth:.6e} \
                 (relative agreement {SWEEP_AGREEMENT:e}; {})",
                FREQUENCIES + 1,
                t[i].how
            ),
        );
    }
    let t1 = &t[0];
    out.check(
        "observer1_gamma_within_factor_of_true_peak",
        t1.within(OBSERVER1_FACTOR, 1e-6),
        format!(
            "γ* = {:.6}, true peak {:.6}: gamma_over_true_peak = {:.3} ≤ {OBSERVER1_FACTOR} (the frozen peak is a lower bound \
             of the time-varying worst case the certificate covers)",
            t1.certified, t1.true_peak, t1.ratio
        ),
    );
    let (d2, t2) = (&designs[1], &t[1]);
    let margin = settings.strict_margin;
    out.check(
        "observer2_gamma_is_the_floor_of_a_vanishing_channel",
        empty2
            && d2.gamma * d2.gamma <= 1.1 * margin
            && t2.true_peak <= 1e-2 * d2.gamma
            && t2.true_peak <= d2.gamma,
        format!(
            "exact weights: the weight-error column of every frozen error system is {}; γ*² = {:.4e} against the LMI's \
             strict margin {margin:e} (the infimum of γ is 0, at L = 0); true peak {:.4e} (the noise channel −L D v), \
             gamma_over_true_peak = {:.1}",
            if empty2 { "exactly 0" } else { "not 0" },
            d2.gamma * d2.gamma,
            t2.true_peak,
            t2.ratio
        ),
    );
}

/// The report's paragraph on the tightness of both certificates.
pub(super) fn markdown(t: &[Tightness; 2]) -> String {
    format!(
        "\n**How tight the certificates are** (docs/theory/ch2.md#tightness). The true worst case is the largest exact H∞ \
         norm of the frozen error systems on {TRUE_PEAK_SPEEDS} speeds × every k corner. Observer 1: γ* = {:.4} against a \
         true peak of {:.4}, `gamma_over_true_peak` = {:.2}; the certificate covers arbitrarily fast α̂(t) and k(t), so the \
         frozen peak is a lower bound of what it bounds and the ratio an upper bound. Observer 2: γ* = {:.3e} is the LMI's \
         floor (γ*² at the strict margin) over a channel that exact weights leave almost empty (only the noise through \
         L ≈ 0): true peak {:.3e}, `gamma_over_true_peak` = {:.0} — the number says that this γ* bounds nothing the \
         observer does.\n",
        t[0].certified, t[0].true_peak, t[0].ratio, t[1].certified, t[1].true_peak, t[1].ratio
    )
}
