//! Frequency response `G(jω) = C (jωI − A)⁻¹ B + D` and its singular values.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use super::error::LtiError;
use super::state_space::StateSpace;

impl StateSpace {
    /// The transfer matrix at a complex point, `G(s) = C (sI − A)⁻¹ B + D`.
    ///
    /// `(sI − A) X = B` is solved by LU with partial pivoting (never an
    /// explicit inverse), O(n³ + n²m + pnm).  Errors with
    /// [`LtiError::SingularResolvent`] if a pivot vanishes, i.e. `s` is an
    /// eigenvalue of `A` to working precision.
    pub fn evalfr(&self, s: c64) -> Result<Mat<c64>, LtiError> {
        let (n, m, p) = (self.nstates(), self.ninputs(), self.noutputs());
        let d = self.d();
        let mut g = Mat::from_fn(p, m, |i, j| c64::new(d[(i, j)], 0.0));
        if n == 0 {
            return Ok(g);
        }
        let a = self.a();
        let resolvent = Mat::from_fn(n, n, |i, j| {
            let diag = if i == j { s } else { c64::new(0.0, 0.0) };
            diag - c64::new(a[(i, j)], 0.0)
        });
        let lu = resolvent.partial_piv_lu();
        let singular = || LtiError::SingularResolvent { omega: s.im };
        let u = lu.U();
        if (0..n).any(|i| u[(i, i)].norm() == 0.0) {
            return Err(singular());
        }
        let b = self.b();
        let x = lu.solve(Mat::from_fn(n, m, |i, j| c64::new(b[(i, j)], 0.0)));
        let c = self.c();
        let c = Mat::from_fn(p, n, |i, j| c64::new(c[(i, j)], 0.0));
        g += &c * &x;
        let finite =
            (0..m).all(|j| (0..p).all(|i| g[(i, j)].re.is_finite() && g[(i, j)].im.is_finite()));
        if !finite {
            return Err(singular());
        }
        Ok(g)
    }

    /// The frequency response `G(jω)` of a continuous-time system.
    ///
    /// `omega` is in rad/s, finite and ≥ 0, or `+∞` (then `G(j∞) = D`).
    pub fn freqresp(&self, omega: f64) -> Result<Mat<c64>, LtiError> {
        self.require_continuous("freqresp")?;
        check_frequency("omega", omega)?;
        if omega == f64::INFINITY {
            let d = self.d();
            return Ok(Mat::from_fn(d.nrows(), d.ncols(), |i, j| {
                c64::new(d[(i, j)], 0.0)
            }));
        }
        self.evalfr(c64::new(0.0, omega))
    }

    /// All singular values of `G(jω)`, in decreasing order (`min(p, m)` of them).
    pub fn sigma(&self, omega: f64) -> Result<Vec<f64>, LtiError> {
        let g = self.freqresp(omega)?;
        singular_values_desc(&g)
    }

    /// The largest singular value `σ̄(G(jω))`, the gain of the worst input
    /// direction at frequency `omega` (0 for a system without inputs or outputs).
    pub fn sigma_max(&self, omega: f64) -> Result<f64, LtiError> {
        Ok(self.sigma(omega)?.first().copied().unwrap_or(0.0))
    }

    /// `σ̄(G(jωₖ))` for every frequency of `grid`.
    pub fn sigma_sweep(&self, grid: &[f64]) -> Result<Vec<f64>, LtiError> {
        grid.iter().map(|&w| self.sigma_max(w)).collect()
    }
}

/// Singular values of a complex matrix in decreasing order.
pub(crate) fn singular_values_desc(g: &Mat<c64>) -> Result<Vec<f64>, LtiError> {
    if g.nrows() == 0 || g.ncols() == 0 {
        return Ok(Vec::new());
    }
    let mut s = g.singular_values().map_err(|_| LtiError::NoConvergence {
        what: "singular values of G(jω)",
    })?;
    s.sort_by(|x, y| y.total_cmp(x));
    Ok(s)
}

/// Errors unless `value` is a frequency: ≥ 0 and not NaN (`+∞` is allowed).
pub(crate) fn check_frequency(field: &'static str, value: f64) -> Result<(), LtiError> {
    if value >= 0.0 {
        Ok(())
    } else {
        Err(LtiError::Frequency { field, value })
    }
}

/// `n` points logarithmically spaced from `10^start_exp` to `10^stop_exp`
/// inclusive (MATLAB's and NumPy's `logspace`).
pub fn logspace(start_exp: f64, stop_exp: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![10f64.powf(stop_exp)],
        _ => (0..n)
            .map(|k| {
                let t = k as f64 / (n - 1) as f64;
                10f64.powf(start_exp + t * (stop_exp - start_exp))
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::state_space::ss;

    #[test]
    fn first_order_lag_response() {
        // G(s) = 2 / (s + 3): G(jω) = 2 (3 − jω) / (9 + ω²).
        let g = ss(&[[-3.0]], &[[2.0]], &[[1.0]], &[[0.0]]).unwrap();
        let w = 4.0;
        let h = g.freqresp(w).unwrap();
        let expected = c64::new(6.0 / 25.0, -8.0 / 25.0);
        assert!((h[(0, 0)] - expected).norm() < 1e-15);
        assert!((g.sigma_max(w).unwrap() - 0.4).abs() < 1e-15);
        assert_eq!(g.sigma_max(f64::INFINITY).unwrap(), 0.0);
        assert!(matches!(g.freqresp(-1.0), Err(LtiError::Frequency { .. })));
    }

    #[test]
    fn pole_on_the_axis_is_reported() {
        // 1/s at ω = 0.
        let g = ss(&[[0.0]], &[[1.0]], &[[1.0]], &[[0.0]]).unwrap();
        assert!(matches!(
            g.freqresp(0.0),
            Err(LtiError::SingularResolvent { .. })
        ));
    }

    #[test]
    fn logspace_end_points() {
        let w = logspace(-2.0, 3.0, 6);
        assert_eq!(w.len(), 6);
        assert!((w[0] - 1e-2).abs() < 1e-16 && (w[5] - 1e3).abs() < 1e-10);
        assert!((w[2] - 1.0).abs() < 1e-14);
    }
}
