//! Gain-scheduled synthesis recipes, one module per family.
//!
//! | recipe | theorem | module |
//! |---|---|---|
//! | [`state_feedback_quadratic()`] | Thm 1.3 | [`mod@state_feedback_quadratic`] |
//! | [`state_feedback_poly_quadratic()`] | Thm 1.4 | [`mod@state_feedback_poly_quadratic`] |
//! | [`observer()`] | Thm 1.5, Cor 1.1 | [`mod@observer`] |
//! | sliding-mode H∞ observer | Thms 2.1–2.4, Cor 2.1 | [`mod@sliding_mode_observer`] |
//! | finite-frequency H∞ observer | Thm 3.2, Cor 3.1 | [`mod@finite_frequency_observer`] |
//! | H−/H∞ fault detector | Thms 4.2, 4.4, 4.6, Cor 4.1 | [`mod@fault_detector`] |
//! | dynamic output feedback | Thms 5.1, 5.2 | [`mod@output_feedback`] |
//! | delayed state feedback | Thm 6.1, Cor 6.1 | [`mod@delayed_feedback`] |
//! | input-constrained state feedback | Thm 7.2, Lemma 7.3 | [`mod@input_constrained`] |
//!
//! Each returns a [`Design`]: the vertex gains, the scheduling map, `γ*`,
//! and the certificate — the LMI margins recomputed in f64 at the solver's
//! point (from `lpvev-lmi`) and the grid verification of the frozen closed
//! loops.  A design whose certificate fails is an `Err`, never a value.

pub mod delayed_feedback;
pub mod fault_detector;
pub mod finite_frequency_observer;
pub mod input_constrained;
pub mod observer;
pub mod output_feedback;
pub mod relaxation;
pub mod sliding_mode_observer;
pub mod state_feedback_poly_quadratic;
pub mod state_feedback_quadratic;

use std::fmt;

use faer::Mat;
use lpvev_lmi::{Certificate, Settings};

use crate::analysis::{GridReport, PoleRegion, RateVertices};
use crate::error::LpvError;
use crate::polytope::{blend, SchedulingMap};

pub use observer::observer;
pub use relaxation::Relaxation;
pub use state_feedback_poly_quadratic::state_feedback_poly_quadratic;
pub use state_feedback_quadratic::state_feedback_quadratic;

/// Tunables shared by the recipes, with documented defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignOptions {
    /// Double-sum relaxation. Default [`Relaxation::Standard`] (1.37).
    pub relaxation: Relaxation,
    /// Vertices of `Ṗ` for Thm 1.4. Default [`RateVertices::Exact`].
    pub rate_vertices: RateVertices,
    /// Fixed values of the scalar `τ` of Thm 1.4 tried in turn (it
    /// multiplies decision variables, so it cannot be one); the best `γ`
    /// is kept.  Default `10⁻⁴ … 10` (one point per decade).  Remark 1.6
    /// (never worse than Thm 1.3) needs a small enough `τ` in the list.
    pub taus: Vec<f64>,
    /// Grid points per scheduling parameter of the verification. Default 101.
    pub grid_points: usize,
    /// Closed-loop (or error-dynamics) poles required in this LMI region,
    /// imposed with the Lyapunov matrix of the design (Chilali & Gahinet
    /// 1996) and checked on the grid; Thms 1.3 and 1.5 only. Default `None`.
    pub pole_region: Option<PoleRegion>,
    /// LMI layer settings. Default `Settings::default()`.
    pub settings: Settings,
}

impl Default for DesignOptions {
    fn default() -> Self {
        DesignOptions {
            relaxation: Relaxation::Standard,
            rate_vertices: RateVertices::Exact,
            taus: vec![1e-4, 1e-3, 1e-2, 1e-1, 1.0, 10.0],
            grid_points: 101,
            pole_region: None,
            settings: Settings::default(),
        }
    }
}

/// A certified gain-scheduled design.
#[derive(Clone, Debug)]
pub struct Design {
    /// Which theorem produced it.
    pub recipe: &'static str,
    /// Vertex gains: `Kⱼ` (state feedback, `u = Σ ηⱼ Kⱼ x`) or `Lⱼ`
    /// (observer, `L(θ) = Σ ηⱼ Lⱼ`).
    pub gains: Vec<Mat<f64>>,
    /// The scheduling map the gains are blended with.
    pub map: SchedulingMap,
    /// The certified bound `γ*` (the `L₂` gain from `w` to the performance output).
    pub gamma: f64,
    /// The relaxation used.
    pub relaxation: Relaxation,
    /// `τ` of Thm 1.4 at the optimum.
    pub tau: Option<f64>,
    /// The LMI certificate at the returned point.
    pub lmi: Certificate,
    /// Frozen closed loops on the grid and at the vertices.
    pub grid: GridReport,
}

impl Design {
    /// The blended gain `Σ ηⱼ(θ) Gⱼ`.
    pub fn gain(&self, theta: &[f64]) -> Result<Mat<f64>, LpvError> {
        Ok(blend(&self.gains, &self.map.weights(theta)?))
    }

    /// The tightest strict-LMI margin: `min` over the strict constraints of
    /// `−λmax` (for `≺ 0`) or `λmin` (for `≻ 0`); positive when certified.
    pub fn lmi_margin(&self) -> f64 {
        self.lmi.strict_margin()
    }

    /// Errors unless both halves of the certificate hold.
    pub(crate) fn certified(self) -> Result<Design, LpvError> {
        if !self.lmi.holds() {
            return Err(LpvError::CertificateFailed {
                recipe: self.recipe,
                reason: format!("LMI {:?}", self.lmi.first_failure().map(|e| &e.name)),
            });
        }
        if let Some(why) = self.grid.failure() {
            return Err(LpvError::CertificateFailed {
                recipe: self.recipe,
                reason: why,
            });
        }
        Ok(self)
    }
}

impl fmt::Display for Design {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{}", self.recipe)?;
        writeln!(f, "  γ* = {:.6}", self.gamma)?;
        writeln!(f, "  relaxation: {:?}", self.relaxation)?;
        if let Some(t) = self.tau {
            writeln!(f, "  τ = {t:e}")?;
        }
        if let Some(r) = &self.grid.region {
            writeln!(f, "  pole region: {r:?}")?;
        }
        for (j, g) in self.gains.iter().enumerate() {
            let rows: Vec<String> = (0..g.nrows())
                .map(|r| {
                    let cols: Vec<String> = (0..g.ncols())
                        .map(|c| format!("{:+.5e}", g[(r, c)]))
                        .collect();
                    format!("[{}]", cols.join(", "))
                })
                .collect();
            writeln!(f, "  gain {}: [{}]", j + 1, rows.join(", "))?;
        }
        writeln!(
            f,
            "  LMI certificate: {} constraints, solver {} in {} iterations, tightest strict margin {:.3e}",
            self.lmi.entries.len(),
            self.lmi.status.as_str(),
            self.lmi.info.iterations,
            self.lmi_margin()
        )?;
        write!(
            f,
            "  grid verification: {} frozen loops, worst spectral abscissa {:.4e}, worst H∞ {:.6} (≤ γ*: {})",
            self.grid.points.len(),
            self.grid.worst_abscissa,
            self.grid.worst_hinf,
            self.grid.holds()
        )
    }
}

/// The certificate half every recipe shares: the grid verification of the
/// frozen loops `frozen(η)` against `γ` (and the options' pole region),
/// then the [`Design`], an `Err` unless LMI and grid certificates hold.
#[allow(clippy::too_many_arguments)]
pub(crate) fn certify(
    recipe: &'static str,
    sys: &crate::polytope::PolytopicSystem,
    gains: Vec<Mat<f64>>,
    gamma: f64,
    tau: Option<f64>,
    lmi: Certificate,
    options: &DesignOptions,
    frozen: impl Fn(&[f64], &[Mat<f64>]) -> Result<crate::lti::StateSpace, LpvError>,
) -> Result<Design, LpvError> {
    let grid = crate::analysis::verify_on_grid(
        sys,
        options.grid_points,
        Some(gamma),
        options.pole_region.as_ref(),
        |eta| frozen(eta, &gains),
    )?;
    Design {
        recipe,
        gains,
        map: sys.map().clone(),
        gamma,
        relaxation: options.relaxation,
        tau,
        lmi,
        grid,
    }
    .certified()
}

/// Adds the options' pole region as `L ⊗ X + He(M ⊗ AXᵢⱼ) ≺ 0`, relaxed
/// like the performance LMIs, with `ax(i, j)` the vertex product.
pub(crate) fn impose_pole_region(
    lmi: &mut lpvev_lmi::Problem,
    options: &DesignOptions,
    n: usize,
    x: &lpvev_lmi::Expr,
    ax: impl Fn(usize, usize) -> lpvev_lmi::Expr,
) -> Result<(), LpvError> {
    let Some(region) = &options.pole_region else {
        return Ok(());
    };
    region.validate()?;
    for (r, leaf) in region.leaves().into_iter().enumerate() {
        let d = |i: usize, j: usize| {
            let mut lmis = leaf.lmis_of_product(x, &ax(i, j));
            lmis.swap_remove(0).1
        };
        options
            .relaxation
            .impose(lmi, &format!("region {}", r + 1), n, d)
            .map_err(|e| LpvError::from_lmi("pole region", e))?;
    }
    Ok(())
}

/// `X = Y M⁻¹` by an LU solve of `Mᵀ Xᵀ = Yᵀ` (gain recovery without an
/// explicit inverse); errors when `M` is numerically singular.
pub(crate) fn right_divide(
    recipe: &'static str,
    y: &Mat<f64>,
    m: &Mat<f64>,
) -> Result<Mat<f64>, LpvError> {
    use faer::linalg::solvers::Solve;
    let lu = m.transpose().to_owned().partial_piv_lu();
    let xt = lu.solve(y.transpose().to_owned());
    finite_or(recipe, xt.transpose().to_owned(), "Y M⁻¹")
}

/// `X = M⁻¹ Y` by an LU solve.
pub(crate) fn left_divide(
    recipe: &'static str,
    m: &Mat<f64>,
    y: &Mat<f64>,
) -> Result<Mat<f64>, LpvError> {
    use faer::linalg::solvers::Solve;
    let x = m.partial_piv_lu().solve(y);
    finite_or(recipe, x, "M⁻¹ Y")
}

fn finite_or(recipe: &'static str, x: Mat<f64>, what: &str) -> Result<Mat<f64>, LpvError> {
    let ok = (0..x.ncols()).all(|j| (0..x.nrows()).all(|i| x[(i, j)].is_finite()));
    if ok {
        Ok(x)
    } else {
        Err(LpvError::GainRecovery {
            recipe,
            reason: format!("{what} is not finite (singular Lyapunov or slack matrix)"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{GridLocation, GridPoint};

    fn design_with(point: GridPoint, bound: f64) -> Design {
        Design {
            recipe: "test",
            gains: vec![Mat::zeros(1, 1)],
            map: SchedulingMap::Single,
            gamma: bound,
            relaxation: Relaxation::Standard,
            tau: None,
            lmi: Certificate {
                status: lpvev_lmi::Status::Optimal,
                objective: Some(bound),
                margin: None,
                entries: vec![],
                info: Default::default(),
            },
            grid: GridReport {
                points: vec![point],
                bound: Some(bound),
                region: None,
                worst_abscissa: -1.0,
                worst_hinf: 0.0,
            },
        }
    }

    #[test]
    fn a_failing_grid_verification_is_an_error() {
        let ok = GridPoint {
            location: GridLocation::Vertex(1),
            spectral_abscissa: -1.0,
            hinf: 0.9,
            poles_in_region: true,
            poles: vec![],
        };
        assert!(design_with(ok.clone(), 1.0).certified().is_ok());
        let above = GridPoint {
            hinf: 1.01,
            ..ok.clone()
        };
        let err = design_with(above, 1.0).certified().unwrap_err();
        assert!(err.to_string().contains("above the certified"), "{err}");
        let unstable = GridPoint {
            spectral_abscissa: 0.1,
            hinf: f64::INFINITY,
            ..ok
        };
        let err = design_with(unstable, 1.0).certified().unwrap_err();
        assert!(err.to_string().contains("unstable"), "{err}");
    }
}
