//! Poles and stability.

use faer::c64;

use super::error::LtiError;
use super::state_space::{StateSpace, TimeDomain};

impl StateSpace {
    /// The poles of the system: the eigenvalues of `A`, sorted by real part
    /// then imaginary part.
    ///
    /// Computed by faer's Hessenberg–QR eigenvalue solver, O(n³).  Poles of
    /// the transfer matrix that cancel with zeros are still listed (this is
    /// the spectrum of `A`, not of a minimal realisation).
    pub fn poles(&self) -> Result<Vec<c64>, LtiError> {
        let mut poles = if self.nstates() == 0 {
            Vec::new()
        } else {
            self.a()
                .eigenvalues()
                .map_err(|_| LtiError::NoConvergence {
                    what: "eigenvalues of A",
                })?
        };
        poles.sort_by(|x, y| x.re.total_cmp(&y.re).then(x.im.total_cmp(&y.im)));
        Ok(poles)
    }

    /// Whether the system is (internally, asymptotically) stable: every pole
    /// has `Re λ < 0` in continuous time, `|λ| < 1` in discrete time.
    ///
    /// The test is strict and applied to the computed eigenvalues, whose
    /// error is of order ε‖A‖ (more for defective eigenvalues); a pole closer
    /// to the stability boundary than that is decided by rounding.
    pub fn is_stable(&self) -> Result<bool, LtiError> {
        let poles = self.poles()?;
        Ok(match self.time_domain() {
            TimeDomain::Continuous => poles.iter().all(|p| p.re < 0.0),
            TimeDomain::Discrete { .. } => poles.iter().all(|p| p.norm() < 1.0),
        })
    }

    /// The spectral abscissa `max Re λᵢ(A)` (−∞ for a static gain).
    pub fn spectral_abscissa(&self) -> Result<f64, LtiError> {
        Ok(self
            .poles()?
            .iter()
            .map(|p| p.re)
            .fold(f64::NEG_INFINITY, f64::max))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::state_space::ss;

    fn sys(a: &[[f64; 2]; 2]) -> StateSpace {
        ss(a, &[[0.0], [1.0]], &[[1.0, 0.0]], &[[0.0]]).unwrap()
    }

    #[test]
    fn poles_of_a_damped_oscillator() {
        // s² + 2s + 5: poles −1 ± 2j.
        let g = sys(&[[0.0, 1.0], [-5.0, -2.0]]);
        let p = g.poles().unwrap();
        assert!((p[0] - c64::new(-1.0, -2.0)).norm() < 1e-12);
        assert!((p[1] - c64::new(-1.0, 2.0)).norm() < 1e-12);
        assert!(g.is_stable().unwrap());
        assert!((g.spectral_abscissa().unwrap() + 1.0).abs() < 1e-12);
    }

    #[test]
    fn unstable_and_marginal_systems_are_not_stable() {
        assert!(!sys(&[[0.0, 1.0], [2.0, -1.0]]).is_stable().unwrap());
        assert!(!sys(&[[0.0, 1.0], [-4.0, 0.0]]).is_stable().unwrap());
    }
}
