//! The true worst case of a design's frozen error systems and the
//! tightness of its `γ*` (docs/theory/ch2.md#tightness): the exact H∞ norm
//! (Bruinsma–Steinbuch) of the frozen error system of the certificate
//! (module doc of [`super`], "Certificate") on a dense grid of speeds
//! equally spaced over the design range × every weight-error corner `k`
//! of the verification, cross-checked at the worst one by the bounded-real
//! LMI ([`crate::analysis::hinf_tightness`]).

use lpvev_lmi::Settings;

use super::certify::k_corners;
use super::SlidingModeDesign;
use crate::analysis::{hinf_tightness, Frozen, Tightness};
use crate::error::LpvError;
use crate::lti::StateSpace;

/// The default number of speeds of [`SlidingModeDesign::tightness`].
pub const TRUE_PEAK_SPEEDS: usize = 201;

impl SlidingModeDesign {
    /// The weight-error corners of the verification: every
    /// `k ∈ {k̲ᵢ, k̄ᵢ}ᴺ` and `k = 1` (only `k = 1` with exact weights).
    pub fn weight_error_corners(&self) -> Vec<Vec<f64>> {
        k_corners(&self.problem)
    }

    /// `γ*` against the largest H∞ norm of the frozen error systems on
    /// `speeds` speeds (at least 2, the ends included) × every `k` corner.
    ///
    /// The outputs of the swept systems are scaled by `s = 1 /` the
    /// verification grid's worst H∞ norm (a common output scaling
    /// multiplies every norm by `s`, so the worst system and the ratio do
    /// not change): with exact weights the channel to `z` nearly vanishes
    /// (norms of order 10⁻⁷), and unscaled the bounded-real LMI's margin
    /// would dominate its value (docs/theory/ch2.md#tightness).  The
    /// record holds the unscaled numbers.
    pub fn tightness(&self, speeds: usize, settings: &Settings) -> Result<Tightness, LpvError> {
        let map = self.problem.sys.map();
        let (v_min, v_max) = map.speed_range().ok_or(LpvError::Unsupported {
            what: "true worst case of a sliding-mode observer",
            reason: "the scheduling map is not a speed map",
        })?;
        let corners = k_corners(&self.problem);
        let ns = speeds.max(2);
        let worst = self.grid.worst_hinf;
        let scale = if worst > 0.0 && worst.is_finite() {
            1.0 / worst
        } else {
            1.0
        };
        let mut systems = Vec::with_capacity(ns * corners.len());
        for s in 0..ns {
            let vx = v_min + (v_max - v_min) * s as f64 / (ns - 1) as f64;
            let alpha = map.weights(&[vx])?;
            for k in &corners {
                let g = self.frozen_error_system(&alpha, k)?;
                let scaled =
                    StateSpace::new(g.a().clone(), g.b().clone(), g.c() * scale, g.d() * scale)?;
                systems.push(Frozen {
                    label: format!("vx = {vx:.3} m/s, k = {k:?}"),
                    system: scaled,
                });
            }
        }
        let grid = format!(
            "{ns} speeds equally spaced over [{v_min}, {v_max}] m/s × {} weight-error corners k",
            corners.len()
        );
        let t = hinf_tightness(self.gamma * scale, &grid, systems, settings)?;
        let peak = t.true_peak / scale;
        Ok(Tightness::new(
            self.gamma,
            peak,
            format!(
                "{}; every output scaled by {scale:.4e} (the inverse of the verification grid's worst H∞), \
                 so the numbers above are scaled: unscaled true peak {peak:.6e}",
                t.how
            ),
        ))
    }
}
