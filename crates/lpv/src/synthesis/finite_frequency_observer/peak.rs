//! The true worst case of a design's frozen error systems and the
//! tightness of its certificate (docs/theory/ch3.md#tightness): the band
//! peak (Bruinsma–Steinbuch on the band, exact per system) on a dense grid
//! of speeds and uncertainty values `N` including the corners `±1`, and the
//! exact analysis LMI (the generalised KYP lemma, lossless for one LTI
//! system) at the worst frozen system as a second algorithm.

use lpvev_lmi::Settings;

use super::FfObserverDesign;
use crate::analysis::finite_frequency::finite_frequency_gain;
use crate::analysis::Tightness;
use crate::error::LpvError;

/// The default grid of [`FfObserverDesign::tightness`]: speeds (equally
/// spaced over the range) × uncertainty values (equally spaced in
/// `[−1, 1]`, both corners included).
pub const TRUE_PEAK_GRID: (usize, usize) = (91, 9);

/// The worst frozen system of a sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorstFrozen {
    /// The largest band peak found.
    pub peak: f64,
    /// Its speed [m/s].
    pub vx: f64,
    /// Its uncertainty value `N`.
    pub n: f64,
    /// The frozen systems swept.
    pub count: usize,
}

impl FfObserverDesign {
    /// The largest band peak of the frozen augmented systems `δ → β − β̂`
    /// on `speeds` equally spaced speeds × `uncertainty` equally spaced
    /// `N ∈ [−1, 1]` (at least 2 of each: the ends and corners included).
    pub fn true_band_peak(
        &self,
        speeds: usize,
        uncertainty: usize,
    ) -> Result<WorstFrozen, LpvError> {
        let (lo, hi) = self.options.band.interval();
        let (ns, nn) = (speeds.max(2), uncertainty.max(2));
        let mut worst = WorstFrozen {
            peak: f64::NEG_INFINITY,
            vx: self.v_min,
            n: -1.0,
            count: 0,
        };
        for s in 0..ns {
            let vx = self.v_min + (self.v_max - self.v_min) * s as f64 / (ns - 1) as f64;
            for t in 0..nn {
                let n = -1.0 + 2.0 * t as f64 / (nn - 1) as f64;
                let peak = self.augmented_system(vx, n)?.hinf_norm_band(lo, hi)?;
                if peak > worst.peak {
                    worst = WorstFrozen {
                        peak,
                        vx,
                        n,
                        count: 0,
                    };
                }
            }
        }
        worst.count = ns * nn;
        Ok(worst)
    }

    /// `γ` against the true worst case ([`Self::true_band_peak`] on
    /// `speeds × uncertainty`); `how` names the grid, the worst frozen
    /// system and the exact GKYP bound there (`finite_frequency_gain`),
    /// which must agree with the sweep's peak to `1e-4` relative (else an
    /// error: the two algorithms disagree).
    pub fn tightness(
        &self,
        speeds: usize,
        uncertainty: usize,
        settings: &Settings,
    ) -> Result<Tightness, LpvError> {
        let worst = self.true_band_peak(speeds, uncertainty)?;
        let sys = self.augmented_system(worst.vx, worst.n)?;
        // The exact bound, without the design's strict margin (which lifts γ²
        // by O(margin) relative to a γ² of order 10⁻²).
        let exact = Settings {
            strict_margin: settings.strict_margin.min(1e-10),
            ..settings.clone()
        };
        let lmi = finite_frequency_gain(&sys, &self.options.band, &exact)?.value;
        let agree = (lmi - worst.peak).abs() / worst.peak;
        if agree.is_nan() || agree > 1e-4 {
            return Err(LpvError::CertificateFailed {
                recipe: "true band peak of the frozen error systems",
                reason: format!(
                    "the sweep's peak {} at vx = {}, N = {} and the exact GKYP bound {lmi} there disagree",
                    worst.peak, worst.vx, worst.n
                ),
            });
        }
        let how = format!(
            "band peak (Bruinsma–Steinbuch on the band) of the frozen error systems on {} speeds × {} values of N in [−1, 1] \
             ({} systems); worst at vx = {:.3} m/s, N = {:+.2}: {:.6}; the exact GKYP analysis LMI of that system gives {:.6} \
             (relative difference {:.1e})",
            speeds.max(2),
            uncertainty.max(2),
            worst.count,
            worst.vx,
            worst.n,
            worst.peak,
            lmi,
            agree
        );
        Ok(Tightness::new(self.gamma, worst.peak, how))
    }
}
