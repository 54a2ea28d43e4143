//! Settings of the modelling layer, with documented defaults.

use crate::error::LmiError;

/// Which SDP solver runs the compiled problem.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backend {
    /// The workspace's own interior-point solver (`lpvev_sdp::solve`).
    #[default]
    Builtin,
    /// Clarabel through `lpvev_sdp::clarabel_backend` (cargo feature `clarabel`).
    Clarabel,
}

impl Backend {
    /// The backend's name on the command line and in reports.
    pub fn name(&self) -> &'static str {
        match self {
            Backend::Builtin => "builtin",
            Backend::Clarabel => "clarabel",
        }
    }
}

/// Tunables of compilation, solution and certification.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Solver to use. Default [`Backend::Builtin`].
    pub backend: Backend,
    /// Settings passed to the SDP solver.  Default: `lpvev_sdp::Settings`
    /// defaults tightened to `tol_feas = 1e-10`, `tol_gap_rel = 1e-9`,
    /// `tol_gap_abs = 1e-10`, so that the solver's residual stays well below
    /// [`Settings::strict_margin`] and the certificate of strict LMIs holds.
    pub solver: lpvev_sdp::Settings,
    /// `ε` of the strict LMIs when an objective is present: `F ≺ 0` is imposed
    /// as `F ⪯ −εI` and `F ≻ 0` as `F ⪰ εI`, an absolute margin in the units
    /// of `F`.  Default 1e-8: small enough not to move optima at the 1e-6
    /// relative level for data of order one, large enough to stay above the
    /// solver's residual (1e-8 relative).  Scale the data (e.g. by a time
    /// scaling) rather than this margin when entries span many decades.
    pub strict_margin: f64,
    /// In feasibility mode (no objective) the margin variable is bounded by
    /// `t ≥ −feasibility_floor`. Default 1.0.
    pub feasibility_floor: f64,
    /// Relative tolerance for non-strict constraints in the certificate:
    /// `F ⪯ 0` holds if `λmax(F) ≤ tol·(1 + ‖F‖max)`; likewise for `⪰`, `≥`
    /// and (with the coefficient scale) `= 0`. Default 1e-7.
    pub certificate_tolerance: f64,
    /// When a strict LMI fails its certificate only because the solver's
    /// residual exceeded the margin, the problem is solved again with the
    /// margin multiplied by 10, at most this many times. Default 2.
    pub margin_retries: usize,
    /// Relative singular-value threshold that decides the rank of the
    /// equality system. Default 1e-10.
    pub equality_rank_tolerance: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            backend: Backend::Builtin,
            solver: lpvev_sdp::Settings {
                tol_feas: 1e-10,
                tol_gap_rel: 1e-9,
                tol_gap_abs: 1e-10,
                ..lpvev_sdp::Settings::default()
            },
            strict_margin: 1e-8,
            margin_retries: 2,
            feasibility_floor: 1.0,
            certificate_tolerance: 1e-7,
            equality_rank_tolerance: 1e-10,
        }
    }
}

impl Settings {
    /// The default settings with another backend.
    pub fn with_backend(backend: Backend) -> Self {
        Settings {
            backend,
            ..Settings::default()
        }
    }

    pub(crate) fn validate(&self) -> Result<(), LmiError> {
        let checks: [(&'static str, f64, bool, &'static str); 4] = [
            (
                "strict_margin",
                self.strict_margin,
                self.strict_margin >= 0.0,
                "must be finite and ≥ 0",
            ),
            (
                "feasibility_floor",
                self.feasibility_floor,
                self.feasibility_floor > 0.0,
                "must be finite and > 0",
            ),
            (
                "certificate_tolerance",
                self.certificate_tolerance,
                self.certificate_tolerance >= 0.0,
                "must be finite and ≥ 0",
            ),
            (
                "equality_rank_tolerance",
                self.equality_rank_tolerance,
                self.equality_rank_tolerance > 0.0 && self.equality_rank_tolerance < 1.0,
                "must lie in (0, 1)",
            ),
        ];
        for (field, value, ok, reason) in checks {
            if !ok || !value.is_finite() {
                return Err(LmiError::InvalidSetting {
                    field,
                    value,
                    reason,
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_as_documented() {
        let s = Settings::default();
        assert_eq!(s.backend, Backend::Builtin);
        assert_eq!(s.strict_margin, 1e-8);
        assert_eq!(s.feasibility_floor, 1.0);
        assert_eq!(s.certificate_tolerance, 1e-7);
        assert_eq!(s.equality_rank_tolerance, 1e-10);
        assert_eq!(s.margin_retries, 2);
        assert_eq!(s.solver.tol_feas, 1e-10);
        assert_eq!(s.solver.tol_gap_rel, 1e-9);
        assert_eq!(
            s.solver.max_iterations,
            lpvev_sdp::Settings::default().max_iterations
        );
        assert!(s.validate().is_ok());
        let bad = Settings {
            strict_margin: f64::NAN,
            ..Settings::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(LmiError::InvalidSetting {
                field: "strict_margin",
                ..
            })
        ));
    }
}
