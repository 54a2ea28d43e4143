//! The H2 norm of a continuous-time system.

use super::error::LtiError;
use super::lyap::lyap;
use super::state_space::StateSpace;

impl StateSpace {
    /// The H2 norm
    ///
    /// ```text
    ///   ‖G‖₂² = (1/2π) ∫ tr(G(jω)* G(jω)) dω = tr(C P Cᵀ),   A P + P Aᵀ + B Bᵀ = 0,
    /// ```
    ///
    /// with `P` the controllability Gramian, obtained from [`lyap`].  It is
    /// `+∞` when the system is unstable or not strictly proper (`D ≠ 0`),
    /// following python-control and MATLAB's `norm(sys, 2)`.
    pub fn h2_norm(&self) -> Result<f64, LtiError> {
        self.require_continuous("h2_norm")?;
        let d = self.d();
        let proper = (0..d.ncols()).all(|j| (0..d.nrows()).all(|i| d[(i, j)] == 0.0));
        if !proper || !self.is_stable()? {
            return Ok(f64::INFINITY);
        }
        if self.nstates() == 0 {
            return Ok(0.0);
        }
        let p = self.controllability_gramian()?;
        let cpc = self.c() * &p * self.c().transpose();
        let trace: f64 = (0..cpc.nrows()).map(|i| cpc[(i, i)]).sum();
        Ok(trace.max(0.0).sqrt())
    }

    /// The controllability Gramian `P`: `A P + P Aᵀ + B Bᵀ = 0`.
    pub fn controllability_gramian(&self) -> Result<faer::Mat<f64>, LtiError> {
        self.require_continuous("controllability_gramian")?;
        lyap(self.a(), &(self.b() * self.b().transpose()))
    }

    /// The observability Gramian `Q`: `Aᵀ Q + Q A + Cᵀ C = 0`.
    pub fn observability_gramian(&self) -> Result<faer::Mat<f64>, LtiError> {
        self.require_continuous("observability_gramian")?;
        lyap(
            &self.a().transpose().to_owned(),
            &(self.c().transpose() * self.c()),
        )
    }
}
