//! Steps 2 and 3, design: the uncertain model from the identified maxima
//! and Corollary 3.1 for each band, as printed (Theorem 3.2), with the
//! decoupled multiplier, and over the entire range (bounded-real lemma);
//! the as-printed `[0, 0.8π]` design is the observer used online.  See
//! `docs/theory/ch3.md`.

use std::f64::consts::PI;

use lpvev_lpv::analysis::finite_frequency::Band;
use lpvev_lpv::synthesis::finite_frequency_observer::{
    finite_frequency_observer, FfObserverDesign, FfObserverOptions, GkypCoupling, UncertainBicycle,
};
use lpvev_vehicle::VehicleParams;

use super::model_fit::ModelFit;
use super::{DISK, KAPPA, V_MAX, V_MIN};
use crate::error::AppError;
use crate::{ChapterOutput, RunOptions};

/// Band upper bounds ϖ [rad/s] of the as-printed designs.
pub(super) const PRINTED_BANDS: [f64; 4] = [0.1, 1.0, 0.8 * PI, 10.0];
/// Band upper bounds ϖ [rad/s] of the decoupled designs.
pub(super) const DECOUPLED_BANDS: [f64; 5] = [0.1, 1.0, 0.8 * PI, 10.0, 100.0];

/// The designs over the bands.
pub(super) struct BandDesigns {
    /// The uncertain design model.
    pub model: UncertainBicycle,
    /// γ* as printed per [`PRINTED_BANDS`] (`None`: infeasible).
    pub printed: Vec<Option<f64>>,
    /// γ* with the decoupled multiplier per [`DECOUPLED_BANDS`].
    pub decoupled: Vec<Option<f64>>,
    /// The as-printed `ϖ = 0.8π` design (the observer used online).
    pub main: FfObserverDesign,
    /// The entire-range design (bounded-real lemma).
    pub entire: FfObserverDesign,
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
    let mut printed: Vec<Option<f64>> = Vec::new();
    let mut main: Option<FfObserverDesign> = None;
    let mut infeasible_notes = Vec::new();
    for &w in &PRINTED_BANDS {
        match design(Band::Low { omega: w }, GkypCoupling::AsPrinted) {
            Ok(d) => {
                printed.push(Some(d.gamma));
                if (w - 0.8 * PI).abs() < 1e-12 {
                    main = Some(d);
                }
            }
            Err(e) if e.is_infeasible() => {
                infeasible_notes.push(format!("as printed, ϖ = {w}: {e}"));
                printed.push(None);
            }
            Err(e) => return Err(AppError::design(format!("Theorem 3.2, ϖ = {w}"))(e)),
        }
    }
    let main = main.ok_or_else(|| AppError::Other("the ϖ = 0.8π design is infeasible".into()))?;
    let mut decoupled: Vec<Option<f64>> = Vec::new();
    for &w in &DECOUPLED_BANDS {
        match design(Band::Low { omega: w }, GkypCoupling::Decoupled) {
            Ok(d) => decoupled.push(Some(d.gamma)),
            Err(e) if e.is_infeasible() => {
                infeasible_notes.push(format!("decoupled, ϖ = {w}: {e}"));
                decoupled.push(None);
            }
            Err(e) => {
                return Err(AppError::design(format!("Theorem 3.2 decoupled, ϖ = {w}"))(
                    e,
                ))
            }
        }
    }
    let entire = design(Band::Entire, GkypCoupling::AsPrinted)
        .map_err(AppError::design("entire range (bounded-real lemma)"))?;
    Ok(BandDesigns {
        model,
        printed,
        decoupled,
        main,
        entire,
        infeasible_notes,
    })
}

/// `γ*` with four decimals, or "infeasible".
pub(super) fn fmt_gamma(g: Option<f64>) -> String {
    g.map_or("infeasible".into(), |g| format!("{g:.4}"))
}

impl BandDesigns {
    /// The design claims, γ* non-decreasing with the band (as printed and
    /// decoupled), and checks: the decoupled LMI never above the as-printed
    /// one, the certificates of the main and the entire-range designs.
    pub fn check(&self, out: &mut ChapterOutput) {
        let (printed, decoupled, main, entire) =
            (&self.printed, &self.decoupled, &self.main, &self.entire);
        let monotone = |v: &[Option<f64>]| {
            let f: Vec<f64> = v.iter().flatten().copied().collect();
            f.len() == v.len() && f.windows(2).all(|w| w[1] >= w[0] * (1.0 - 1e-6))
        };
        // ϖ = 10 as printed may be infeasible (docs/theory/ch3.md#bands: the decay −ϖ²/2 is forced);
        // monotonicity is then checked over the feasible prefix.
        let printed_feasible: Vec<Option<f64>> = printed
            .iter()
            .take_while(|g| g.is_some())
            .copied()
            .collect();
        out.claim(
            "gamma_non_decreasing_with_band_as_printed",
            "Table 3.2: the optimal γ* of the finite-frequency observer does not decrease as the band ϖ widens (LMI as printed, at least three feasible bands)",
            format!(
                "ϖ = 0.1, 1, 0.8π, 10: {}",
                printed
                    .iter()
                    .map(|g| fmt_gamma(*g))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            printed_feasible.len() >= 3 && monotone(&printed_feasible),
        );
        out.claim(
            "gamma_non_decreasing_with_band_decoupled",
            "Table 3.2: the optimal γ* does not decrease as the band ϖ widens (decoupled LMI)",
            format!(
                "ϖ = 0.1, 1, 0.8π, 10, 100: {}",
                decoupled
                    .iter()
                    .map(|g| fmt_gamma(*g))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            monotone(decoupled),
        );
        out.check(
            "decoupled_never_above_as_printed",
            printed.iter().zip(decoupled).all(|(p, d)| match (p, d) {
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
                "frozen H∞ peak {:.4} ≤ γ* {:.4}",
                entire.worst_band_gain(),
                entire.gamma
            ),
        );
    }
}
