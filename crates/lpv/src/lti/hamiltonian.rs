//! The Hamiltonian matrix of the bounded-real test and its imaginary-axis
//! eigenvalues.
//!
//! For `G(s) = C (sI − A)⁻¹ B + D`, `γ > 0` not a singular value of `D`,
//! `R = γ²I − DᵀD`, and
//!
//! ```text
//!          ⎡ A + B R⁻¹ DᵀC              B R⁻¹ Bᵀ          ⎤
//!   H(γ) = ⎢                                               ⎥
//!          ⎣ −Cᵀ (I + D R⁻¹ Dᵀ) C      −(A + B R⁻¹ DᵀC)ᵀ  ⎦
//! ```
//!
//! the fundamental fact (Boyd, Balakrishnan & Kabamba 1989, Lemma 1;
//! Bruinsma & Steinbuch 1990, eq. (4)) is: if `A` has no eigenvalue at `jω`,
//! then `jω` is an eigenvalue of `H(γ)` **iff** `γ` is a singular value of
//! `G(jω)`.  So the imaginary-axis eigenvalues of `H(γ)` are exactly the
//! frequencies where some singular-value curve crosses the level `γ`.

use faer::linalg::solvers::Solve;
use faer::Mat;

use super::error::LtiError;
use super::state_space::StateSpace;

/// Relative part of the tolerance deciding that an eigenvalue of `H(γ)` is
/// on the imaginary axis: `|Re λ| ≤ IMAG_REL_TOL·|λ| + IMAG_ABS_TOL·‖H‖_F`.
///
/// Why these values.  The QR algorithm does not preserve the Hamiltonian
/// structure, so an eigenvalue `jω` comes out as `δ + jω` with
/// `|δ| ≈ ε‖H‖·κ(λ)` for a simple eigenvalue (κ its condition number) and
/// `|δ| ≈ √(ε‖H‖·|λ|)` for the double eigenvalue met when `γ` touches a peak
/// of σ̄.  `IMAG_ABS_TOL = 1e-10` leaves a margin of ~5·10⁵ on the first;
/// `IMAG_REL_TOL = 1e-7` is ~7× the second (√ε ≈ 1.5·10⁻⁸).
///
/// Erring towards "imaginary" is safe in the algorithms of [`super::hinf`]:
/// a spurious frequency only adds a σ̄ evaluation (Bruinsma–Steinbuch keeps a
/// lower bound that is always an attained value of σ̄) or is rejected by a
/// singular-value check (bisection).  Missing a true crossing would stop the
/// iteration early, hence the generous margins.  A genuine off-axis
/// eigenvalue is mistaken for an imaginary one only if its damping ratio is
/// below ~10⁻⁷, i.e. for a nearly undamped mode.
pub const IMAG_REL_TOL: f64 = 1e-7;

/// Absolute part (relative to ‖H(γ)‖_F) of the imaginary-axis tolerance;
/// see [`IMAG_REL_TOL`].
pub const IMAG_ABS_TOL: f64 = 1e-10;

/// Builds `H(γ)` (2n × 2n).
///
/// Cost O(n²(m + p) + m³).  Errors with [`LtiError::HamiltonianUndefined`]
/// if `γ` is a singular value of `D` to working precision (`R` singular);
/// for γ > σ̄(D), `R` is positive definite and this never happens.
pub fn hamiltonian(sys: &StateSpace, gamma: f64) -> Result<Mat<f64>, LtiError> {
    let (n, m) = (sys.nstates(), sys.ninputs());
    let (a, b, c, d) = (sys.a(), sys.b(), sys.c(), sys.d());
    let mut r = -(d.transpose() * d);
    for i in 0..m {
        r[(i, i)] += gamma * gamma;
    }
    let lu = r.partial_piv_lu();
    let u = lu.U();
    let scale = gamma * gamma + (0..m).map(|i| r[(i, i)].abs()).fold(0.0, f64::max);
    if (0..m).any(|i| u[(i, i)].abs() <= 1e-14 * scale) {
        return Err(LtiError::HamiltonianUndefined { gamma });
    }
    let dt_c = d.transpose() * c;
    let rinv_dt_c = lu.solve(&dt_c);
    let rinv_bt = lu.solve(b.transpose());
    let h11 = a + b * &rinv_dt_c;
    let h12 = b * &rinv_bt;
    let h21 = -(c.transpose() * c + dt_c.transpose() * &rinv_dt_c);
    let mut h = Mat::zeros(2 * n, 2 * n);
    h.as_mut().submatrix_mut(0, 0, n, n).copy_from(&h11);
    h.as_mut().submatrix_mut(0, n, n, n).copy_from(&h12);
    h.as_mut().submatrix_mut(n, 0, n, n).copy_from(&h21);
    h.as_mut()
        .submatrix_mut(n, n, n, n)
        .copy_from(-h11.transpose());
    if (0..2 * n).any(|j| (0..2 * n).any(|i| !h[(i, j)].is_finite())) {
        return Err(LtiError::HamiltonianUndefined { gamma });
    }
    Ok(h)
}

/// The frequencies `ω ≥ 0` such that `jω` is (within the tolerance of
/// [`IMAG_REL_TOL`]) an eigenvalue of `H(γ)`, sorted increasingly, with exact
/// duplicates removed.  O(n³) (one 2n × 2n nonsymmetric eigenvalue problem).
pub fn imaginary_axis_frequencies(sys: &StateSpace, gamma: f64) -> Result<Vec<f64>, LtiError> {
    if sys.nstates() == 0 {
        return Ok(Vec::new());
    }
    let h = hamiltonian(sys, gamma)?;
    let norm_h = h.norm_l2();
    let eigenvalues = h.eigenvalues().map_err(|_| LtiError::NoConvergence {
        what: "eigenvalues of the Hamiltonian H(γ)",
    })?;
    let mut omegas: Vec<f64> = eigenvalues
        .iter()
        .filter(|l| l.re.abs() <= IMAG_REL_TOL * l.norm() + IMAG_ABS_TOL * norm_h)
        .map(|l| l.im.abs())
        .collect();
    omegas.sort_by(f64::total_cmp);
    omegas.dedup();
    Ok(omegas)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::state_space::ss;

    #[test]
    fn crossings_of_a_first_order_lag() {
        // G = 1/(s + 1): |G(jω)| = γ at ω = √(1/γ² − 1).
        let g = ss(&[[-1.0]], &[[1.0]], &[[1.0]], &[[0.0]]).unwrap();
        let w = imaginary_axis_frequencies(&g, 0.5).unwrap();
        assert_eq!(w.len(), 1);
        assert!((w[0] - 3f64.sqrt()).abs() < 1e-12);
        assert!(imaginary_axis_frequencies(&g, 1.5).unwrap().is_empty());
    }

    #[test]
    fn gamma_equal_to_feedthrough_is_rejected() {
        let g = ss(&[[-1.0]], &[[1.0]], &[[1.0]], &[[2.0]]).unwrap();
        assert!(matches!(
            hamiltonian(&g, 2.0),
            Err(LtiError::HamiltonianUndefined { .. })
        ));
    }
}
