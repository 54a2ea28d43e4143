//! Identify and design: the design model (the chapter-3 identification on
//! a simulated log, or the simulator's linear-regime values), both
//! observers of Theorem 2.4 / Corollary 2.1 under identical options, and
//! their certificates with how tight they are (docs/theory/ch2.md#tightness).
//! See `docs/theory/ch2.md`.

use lpvev_lpv::analysis::Tightness;
use lpvev_lpv::synthesis::sliding_mode_observer::SlidingModeDesign;

use super::{design, tightness, Ch2Config};
use crate::{AppError, ChapterOutput};

/// The two observers and the model they were designed on.
pub(super) struct Observers {
    /// Whether the design model is the identified one.
    pub identified: bool,
    /// The design settings actually used (the identified model, if any).
    pub design_cfg: design::DesignConfig,
    /// Observer 1 (`kᵢ` range) and Observer 2 (`kᵢ = 1`).
    pub designs: [SlidingModeDesign; 2],
    /// Each observer's `γ*` against the true peak of its frozen error
    /// systems (docs/theory/ch2.md#tightness).
    pub tightness: [Tightness; 2],
    /// The `σ̄` sweeps that check the true peaks.
    pub sweeps: [tightness::Sweep; 2],
}

/// Identifies the design model (if configured) and designs both observers.
pub(super) fn design_observers(cfg: &Ch2Config) -> Result<Observers, AppError> {
    let identification = if cfg.identified_model {
        Some(crate::ch3::egv::identify_egv(&cfg.vehicle)?)
    } else {
        None
    };
    let design_cfg = match &identification {
        Some(id) => design::DesignConfig {
            model: id.model(&cfg.vehicle),
            ..cfg.design.clone()
        },
        None => cfg.design.clone(),
    };
    let (o1, o2) = design::design_both(&design_cfg)?;
    let designs = [o1, o2];
    Ok(Observers {
        identified: identification.is_some(),
        tightness: tightness::tightness(&designs, &design_cfg.options.settings)?,
        sweeps: tightness::sweeps(&designs)?,
        design_cfg,
        designs,
    })
}

impl Observers {
    /// The certificate check of each observer (soundness: LMI margins, the
    /// frozen error systems on the grid × every `k` corner and the true
    /// peak at most `γ*`), then the checks of the tightness that can fail
    /// ([`tightness::check`]).
    pub fn check(&self, out: &mut ChapterOutput) {
        for (i, name) in ["observer1", "observer2"].iter().enumerate() {
            let (d, t) = (&self.designs[i], &self.tightness[i]);
            out.check(
                format!("{name}_certificate"),
                d.lmi_margin() > 0.0
                    && d.lmi.holds()
                    && d.grid.holds()
                    && t.true_peak <= d.gamma * (1.0 + 1e-6),
                format!(
                    "γ* = {:.4e}, λ = {:.3e}, LMI margin {:.2e}, {} frozen error systems over {} k-corners, worst H∞ {:.4e} ≤ γ*; \
                     true peak {:.4e} ≤ γ*, gamma_over_true_peak = {:.3}",
                    d.gamma,
                    d.lambda,
                    d.lmi_margin(),
                    d.grid.points.len(),
                    d.k_corners,
                    d.grid.worst_hinf,
                    t.true_peak,
                    t.ratio
                ),
            );
        }
        tightness::check(
            out,
            &self.designs,
            &self.tightness,
            &self.sweeps,
            &self.design_cfg.options.settings,
        );
    }

    /// The markdown table of both designs.
    pub fn markdown(&self, cfg: &Ch2Config) -> String {
        let designs = &self.designs;
        let mut md = String::new();
        md.push_str(
            "## Designs (Theorem 2.4, Corollary 2.1)\n\n| observer | k range | γ* | λ | ψ₁ | ψ₂ | ψ₃ | LMI margin | frozen systems (k corners) | worst frozen H∞ |\n|---|---|---|---|---|---|---|---|---|---|\n",
        );
        for (name, k, d) in [
            (
                "Observer 1",
                format!("[{}, {}]", cfg.design.k_range.0, cfg.design.k_range.1),
                &designs[0],
            ),
            ("Observer 2", "1".to_string(), &designs[1]),
        ] {
            md.push_str(&format!(
                "| {name} | {k} | {:.4} | {:.3e} | {:.3e} | {:.3e} | {:.3e} | {:.2e} | {} ({}) | {:.4} |\n",
                d.gamma,
                d.lambda,
                d.psi[0],
                d.psi[1],
                d.psi[2],
                d.lmi_margin(),
                d.grid.points.len(),
                d.k_corners,
                d.grid.worst_hinf
            ));
        }
        md.push_str(&tightness::markdown(&self.tightness));
        md.push_str("\nObserver 2 is designed with exact weights; the only channel to the sideslip error is then the noise through `−L D v`, so minimising γ drives its output-injection gain to (numerically) zero — it estimates the sideslip with the model and the switching terms only (docs/theory/ch2.md#practical-settings).\n");
        md
    }
}
