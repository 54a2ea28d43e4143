//! Solver settings with documented defaults.

/// Tunables of the interior-point method.  `Settings::default()` is what
/// every caller in this workspace uses unless it has a reason not to.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Settings {
    /// Iteration limit. Default 100.
    pub max_iterations: usize,
    /// Relative duality gap |cᵀx − tr(F₀Y)| / max(1, |cᵀx|, |tr(F₀Y)|) at
    /// which an optimum is accepted. Default 1e-8.
    pub tol_gap_rel: f64,
    /// Absolute duality gap accepted regardless of the relative one. Default 1e-8.
    pub tol_gap_abs: f64,
    /// Relative primal and dual residual (scaled by 1 + ‖data‖) accepted at
    /// an optimum. Default 1e-8.
    pub tol_feas: f64,
    /// Tolerance of the Farkas certificates of infeasibility. Default 1e-8.
    pub tol_infeas: f64,
    /// Reduced tolerances: when the method stalls or hits the iteration
    /// limit, the best iterate is returned as `Optimal` with
    /// `Info::reduced_accuracy` set if it meets these. Defaults 5e-5
    /// (relative gap), 5e-5 (absolute gap), 1e-4 (feasibility) — the values
    /// Clarabel uses for its `AlmostSolved` status.
    pub reduced_tol_gap_rel: f64,
    /// Reduced absolute duality gap (see `reduced_tol_gap_rel`). Default 5e-5.
    pub reduced_tol_gap_abs: f64,
    /// Reduced relative primal and dual residual (see `reduced_tol_gap_rel`).
    /// Default 1e-4.
    pub reduced_tol_feas: f64,
    /// Fraction of the step to the boundary of the cone taken. Default 0.99.
    pub step_fraction: f64,
    /// Wall-clock limit in seconds; `None` (default) for no limit.
    pub time_limit: Option<f64>,
    /// Print one line per iteration to stderr. Default false.
    pub verbose: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            max_iterations: 100,
            tol_gap_rel: 1e-8,
            tol_gap_abs: 1e-8,
            tol_feas: 1e-8,
            tol_infeas: 1e-8,
            reduced_tol_gap_rel: 5e-5,
            reduced_tol_gap_abs: 5e-5,
            reduced_tol_feas: 1e-4,
            step_fraction: 0.99,
            time_limit: None,
            verbose: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Settings;

    /// The defaults are the values the field documentation states.
    #[test]
    fn defaults_are_as_documented() {
        let s = Settings::default();
        assert_eq!(s.max_iterations, 100);
        assert_eq!(
            (s.tol_gap_rel, s.tol_gap_abs, s.tol_feas),
            (1e-8, 1e-8, 1e-8)
        );
        assert_eq!(s.tol_infeas, 1e-8);
        assert_eq!(
            (
                s.reduced_tol_gap_rel,
                s.reduced_tol_gap_abs,
                s.reduced_tol_feas
            ),
            (5e-5, 5e-5, 1e-4)
        );
        assert_eq!(s.step_fraction, 0.99);
        assert_eq!(s.time_limit, None);
        assert!(!s.verbose);
    }
}
