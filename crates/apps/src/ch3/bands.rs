//! Steps 2 and 3, design: the uncertain model from the identified maxima
//! and Corollary 3.1 for each band, as printed (Theorem 3.2, with the
//! bisected edge of its feasible bands) and with the decoupled multiplier
//! (with the family's entire-range member), plus the bounded-real,
//! block-diagonal bound for reference; the as-printed `[0, 0.8π]` design is
//! the observer used online.  See `docs/theory/ch3.md#entire-limit`.

use std::f64::consts::PI;

use lpvev_lpv::analysis::finite_frequency::Band;
use lpvev_lpv::synthesis::finite_frequency_observer::{
    finite_frequency_observer, FfObserverDesign, FfObserverOptions, FfSynthesis, GkypCoupling,
    UncertainBicycle,
};
use lpvev_vehicle::VehicleParams;

use super::model_fit::ModelFit;
use super::{DISK, KAPPA, V_MAX, V_MIN};
use crate::error::AppError;
use crate::{ChapterOutput, RunOptions};

/// Band upper bounds ϖ [rad/s] of the as-printed designs.
pub(super) const PRINTED_BANDS: [f64; 4] = [0.1, 1.0, 0.8 * PI, 10.0];
/// Band upper bounds ϖ [rad/s] of the decoupled designs (the rows of Table
/// 3.2 and `[0, 100]`, which shows the approach to the entire-range member).
pub(super) const DECOUPLED_BANDS: [f64; 5] = [0.1, 1.0, 0.8 * PI, 10.0, 100.0];
/// Relative width to which the largest feasible as-printed ϖ is bisected.
const OMEGA_MAX_TOLERANCE: f64 = 0.01;
/// Relative tolerance of the ordering checks: the accuracy of γ* from the
/// solver (docs/theory/ch3.md#margin).
pub(super) const GAMMA_TOLERANCE: f64 = 1e-6;

/// The designs over the bands.
pub(super) struct BandDesigns {
    /// The uncertain design model.
    pub model: UncertainBicycle,
    /// γ* as printed per [`PRINTED_BANDS`] (`None`: infeasible).
    pub printed: Vec<Option<f64>>,
    /// The bracket `[feasible, infeasible]` of the largest ϖ at which the
    /// as-printed family is feasible (the as-printed entire row is not
    /// defined, docs/theory/ch3.md#entire-limit); `None` if ϖ = 10 is
    /// already infeasible.
    pub printed_omega_max: Option<(f64, f64)>,
    /// γ* with the decoupled multiplier per [`DECOUPLED_BANDS`].
    pub decoupled: Vec<Option<f64>>,
    /// The as-printed `ϖ = 0.8π` design (the observer used online).
    pub main: FfObserverDesign,
    /// The tight synthesis at `ϖ = 0.8π` from the main design's gains
    /// (docs/theory/ch3.md#tight; not in the book).
    pub tight: FfObserverDesign,
    /// The entire-range member of the decoupled family (its `ϖ → ∞` limit).
    pub entire: FfObserverDesign,
    /// The bounded-real lemma with the block-diagonal Lyapunov matrix and
    /// no Finsler slack (not a member of either family; for reference).
    pub block_diagonal: FfObserverDesign,
    /// One line per infeasible design.
    pub infeasible_notes: Vec<String>,
}

/// Designs the observers of every band on the identified model.
pub(super) fn design_bands(
    p: &VehicleParams,
    fit: &ModelFit,
    opts: &RunOptions,
) -> Result<BandDesigns, AppError> {
    let id = &fit.id;
    // --- Design model and Corollary 3.1 ------------------------------------
    let model = UncertainBicycle::from_max_stiffness(p.m, p.lf, p.lr, id.iz, id.cf, id.cr, KAPPA);
    let grid = if opts.quick { (12, 3) } else { (41, 5) };
    let opt = |band: Band, coupling: GkypCoupling| FfObserverOptions {
        band,
        coupling,
        k: DISK,
        r: DISK,
        grid_speeds: grid.0,
        grid_uncertainty: grid.1,
        ..FfObserverOptions::default()
    };
    let design = |band: Band, coupling: GkypCoupling| {
        finite_frequency_observer(&model, V_MIN, V_MAX, &opt(band, coupling))
    };
    let mut infeasible_notes = Vec::new();
    let mut sweep = |coupling: GkypCoupling, bands: &[f64], what: &str| {
        let mut gammas = Vec::new();
        let mut designs = Vec::new();
        for &w in bands {
            match design(Band::Low { omega: w }, coupling) {
                Ok(d) => {
                    gammas.push(Some(d.gamma));
                    designs.push(Some(d));
                }
                Err(e) if e.is_infeasible() => {
                    infeasible_notes.push(format!("{what}, ϖ = {w}: {e}"));
                    gammas.push(None);
                    designs.push(None);
                }
                Err(e) => return Err(AppError::design(format!("Theorem 3.2 {what}, ϖ = {w}"))(e)),
            }
        }
        Ok((gammas, designs))
    };
    let (printed, mut printed_designs) =
        sweep(GkypCoupling::AsPrinted, &PRINTED_BANDS, "as printed")?;
    let (decoupled, _) = sweep(GkypCoupling::Decoupled, &DECOUPLED_BANDS, "decoupled")?;
    let main = printed_designs
        .swap_remove(2)
        .ok_or_else(|| AppError::Other("the ϖ = 0.8π design is infeasible".into()))?;
    let entire = design(Band::Entire, GkypCoupling::Decoupled)
        .map_err(AppError::design("entire range (decoupled family, ϖ → ∞)"))?;
    let block_diagonal = design(Band::Entire, GkypCoupling::AsPrinted)
        .map_err(AppError::design("bounded-real, block-diagonal"))?;
    let tight = finite_frequency_observer(
        &model,
        V_MIN,
        V_MAX,
        &FfObserverOptions {
            synthesis: FfSynthesis::Tight,
            ..opt(Band::Low { omega: 0.8 * PI }, GkypCoupling::AsPrinted)
        },
    )
    .map_err(AppError::design("tight synthesis, ϖ = 0.8π"))?;
    let printed_omega_max = printed[3].map(|_| {
        // Feasible below, infeasible above √(2(k + r)) (docs/theory/ch3.md#entire-limit).
        let cheap = |w: f64| FfObserverOptions {
            grid_speeds: 2,
            grid_uncertainty: 1,
            ..opt(Band::Low { omega: w }, GkypCoupling::AsPrinted)
        };
        let feasible = |w: f64| finite_frequency_observer(&model, V_MIN, V_MAX, &cheap(w)).is_ok();
        bisect_feasible(PRINTED_BANDS[3], (2.0 * (DISK + DISK)).sqrt(), feasible)
    });
    Ok(BandDesigns {
        model,
        printed,
        printed_omega_max,
        decoupled,
        main,
        tight,
        entire,
        block_diagonal,
        infeasible_notes,
    })
}

/// Bisects (geometrically) the edge between `lo` (feasible) and `hi`
/// (infeasible) to [`OMEGA_MAX_TOLERANCE`]; returns the final bracket.
fn bisect_feasible(mut lo: f64, mut hi: f64, feasible: impl Fn(f64) -> bool) -> (f64, f64) {
    while hi / lo > 1.0 + OMEGA_MAX_TOLERANCE {
        let mid = (lo * hi).sqrt();
        if feasible(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo, hi)
}

/// `γ*` with four decimals, or "infeasible".
pub(super) fn fmt_gamma(g: Option<f64>) -> String {
    g.map_or("infeasible".into(), |g| format!("{g:.4}"))
}

impl BandDesigns {
    /// γ* of the decoupled rows followed by its entire-range member.
    pub fn decoupled_with_entire(&self) -> Vec<Option<f64>> {
        let mut v = self.decoupled.clone();
        v.push(Some(self.entire.gamma));
        v
    }

    /// The design checks (properties of the software's LMI families,
    /// docs/theory/ch3.md#entire-limit): γ* non-decreasing with the band as
    /// printed and decoupled (the decoupled rows followed by the family's
    /// entire-range member), every band below the entire row, the
    /// decoupled LMI never above the as-printed one, the as-printed family
    /// infeasible above √(2(k + r)), and the certificates of the main and
    /// the entire-range designs (tolerance [`GAMMA_TOLERANCE`]); and the
    /// book's claim that the finite bands give a smaller γ* than the entire
    /// range.
    pub fn check(&self, out: &mut ChapterOutput) {
        let (printed, main, entire) = (&self.printed, &self.main, &self.entire);
        let decoupled = self.decoupled_with_entire();
        let tol = GAMMA_TOLERANCE;
        let monotone = |v: &[Option<f64>]| {
            let f: Vec<f64> = v.iter().flatten().copied().collect();
            f.len() == v.len() && f.windows(2).all(|w| w[1] >= w[0] * (1.0 - tol))
        };
        let list = |v: &[Option<f64>]| {
            v.iter()
                .map(|g| fmt_gamma(*g))
                .collect::<Vec<_>>()
                .join(", ")
        };
        // The as-printed family may become infeasible at ϖ = 10 (the decay ϖ²/2 is forced);
        // monotonicity is then checked over the feasible prefix.
        let printed_feasible: Vec<Option<f64>> = printed
            .iter()
            .take_while(|g| g.is_some())
            .copied()
            .collect();
        out.check(
            "gamma_non_decreasing_with_band_as_printed",
            printed_feasible.len() >= 3 && monotone(&printed_feasible),
            format!(
                "ϖ = 0.1, 1, 0.8π, 10: {}; entire: not defined (largest feasible ϖ {}); relative tolerance {tol:e}",
                list(printed),
                self.printed_omega_max
                    .map_or("< 10".into(), |(lo, hi)| format!("in [{lo:.2}, {hi:.2}]")),
            ),
        );
        out.check(
            "gamma_non_decreasing_with_band_decoupled",
            monotone(&decoupled),
            format!(
                "ϖ = 0.1, 1, 0.8π, 10, 100, entire: {}; relative tolerance {tol:e}",
                list(&decoupled)
            ),
        );
        out.check(
            "gamma_band_not_above_entire_decoupled",
            self.decoupled
                .iter()
                .all(|g| g.is_some_and(|g| g <= entire.gamma * (1.0 + tol))),
            format!(
                "every decoupled band γ* ≤ the family's entire-range γ* {:.6} (relative tolerance {tol:e})",
                entire.gamma
            ),
        );
        let bound = (2.0 * (DISK + DISK)).sqrt();
        out.check(
            "as_printed_infeasible_above_decay_bound",
            self.printed_omega_max.is_none_or(|(lo, hi)| lo < bound && hi <= bound),
            format!(
                "the as-printed family needs Re λ(Āᵢ − LᵢC) < −ϖ²/2 inside the disk, so ϖ < √(2(k + r)) = {bound:.2} rad/s; \
                 bisected edge {}",
                self.printed_omega_max
                    .map_or("below ϖ = 10".into(), |(lo, hi)| format!("[{lo:.2}, {hi:.2}] rad/s")),
            ),
        );
        let rows = &self.decoupled[..PRINTED_BANDS.len()];
        out.claim(
            "finite_band_gamma_below_entire",
            "Table 3.2: the finite-frequency design gets a smaller minimal γ* than the entire-range (traditional H∞) design",
            format!(
                "decoupled family ϖ = 0.1, 1, 0.8π, 10: {} against its entire row {:.4}; book 1.6056, 1.6974, 1.7261, 2.1532 against 2.9719; \
                 as printed the entire row is not defined",
                list(rows),
                entire.gamma
            ),
            rows.iter().all(|g| g.is_some_and(|g| g < entire.gamma * (1.0 - tol))),
        );
        out.check(
            "decoupled_never_above_as_printed",
            printed
                .iter()
                .zip(&self.decoupled)
                .all(|(p, d)| match (p, d) {
                    (Some(p), Some(d)) => *d <= p * (1.0 + 1e-5),
                    (None, _) => true,
                    (Some(_), None) => false,
                }),
            "the as-printed coupling is the special case Q_f = Q of the decoupled LMI".to_string(),
        );
        out.check(
            "certificate_main_design",
            main.certificate.holds() && main.worst_band_gain() <= main.gamma && main.worst_disk_excess() < 0.0,
            format!(
                "LMI certificate holds; frozen band peak {:.4} ≤ γ* {:.4} on {} points; disk excess {:.3e}",
                main.worst_band_gain(),
                main.gamma,
                main.frozen.len(),
                main.worst_disk_excess()
            ),
        );
        out.check(
            "certificate_entire_range",
            entire.certificate.holds() && entire.worst_band_gain() <= entire.gamma,
            format!(
                "decoupled family, ϖ → ∞: frozen H∞ peak {:.4} ≤ γ* {:.4}",
                entire.worst_band_gain(),
                entire.gamma
            ),
        );
    }
}
