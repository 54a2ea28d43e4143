//! The continuous algebraic Riccati equation
//! `AᵀX + XA − X B R⁻¹ Bᵀ X + Q = 0`.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use super::error::LtiError;
use super::state_space::check_finite;
use crate::linalg::schur_complex;

/// Relative residual above which a computed solution is rejected.
const RESIDUAL_TOL: f64 = 1e-8;

/// The stabilising solution `X = Xᵀ` of `AᵀX + XA − X B R⁻¹ Bᵀ X + Q = 0`
/// (the LQR Riccati equation, MATLAB/python-control `care(A, B, Q, R)`),
/// i.e. the one making `A − B R⁻¹ Bᵀ X` Hurwitz.
///
/// Method: the Schur vector method of **A. J. Laub, "A Schur method for
/// solving algebraic Riccati equations", IEEE Trans. Automat. Control 24
/// (1979) 913–921**, here with a complex Schur form.  The Hamiltonian
///
/// ```text
///   Z = ⎡  A   −B R⁻¹ Bᵀ ⎤
///       ⎣ −Q      −Aᵀ    ⎦
/// ```
///
/// is reduced to `Z = U T U*` with its n stable eigenvalues ordered first
/// ([`crate::linalg::ComplexSchur::reorder`]); the leading n columns
/// `[U₁₁; U₂₁]` span the stable invariant subspace and `X = U₂₁ U₁₁⁻¹`.
/// O(n³).  `Q` and `R` must be symmetric, `R` positive definite.
///
/// Errors: [`LtiError::RiccatiNoStabilizingSolution`] if `Z` has
/// eigenvalues on the imaginary axis (not exactly n stable ones), `U₁₁` is
/// singular, or the result fails the residual or closed-loop stability
/// check (e.g. `(A, B)` not stabilisable).
pub fn care(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>) -> Result<Mat<f64>, LtiError> {
    let (n, m) = (a.nrows(), b.ncols());
    let shape = |field: &'static str, mat: &Mat<f64>, rows: usize, cols: usize| {
        if mat.nrows() == rows && mat.ncols() == cols {
            Ok(())
        } else {
            Err(LtiError::Shape {
                field,
                rows: mat.nrows(),
                cols: mat.ncols(),
                expected: format!("{rows}×{cols}"),
            })
        }
    };
    shape("A", a, n, n)?;
    shape("B", b, n, m)?;
    shape("Q", q, n, n)?;
    shape("R", r, m, m)?;
    for (field, mat) in [("A", a), ("B", b), ("Q", q), ("R", r)] {
        check_finite(field, mat)?;
    }
    let fail = |reason: &'static str| LtiError::RiccatiNoStabilizingSolution { reason };
    let r_chol = r
        .llt(faer::Side::Lower)
        .map_err(|_| fail("R is not positive definite"))?;
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    let g = b * r_chol.solve(b.transpose());
    let mut z = Mat::<f64>::zeros(2 * n, 2 * n);
    z.as_mut().submatrix_mut(0, 0, n, n).copy_from(a);
    z.as_mut().submatrix_mut(0, n, n, n).copy_from(-&g);
    z.as_mut().submatrix_mut(n, 0, n, n).copy_from(-q);
    z.as_mut()
        .submatrix_mut(n, n, n, n)
        .copy_from(-a.transpose());
    let mut schur = schur_complex(&z).ok_or(LtiError::NoConvergence {
        what: "complex Schur decomposition of the Hamiltonian",
    })?;
    if schur.reorder(|l| l.re < 0.0) != n {
        return Err(fail(
            "the Hamiltonian has eigenvalues on the imaginary axis",
        ));
    }
    let u11 = schur.u.as_ref().submatrix(0, 0, n, n).to_owned();
    let u21 = schur.u.as_ref().submatrix(n, 0, n, n).to_owned();
    // X = U₂₁ U₁₁⁻¹  ⇔  U₁₁ᵀ Xᵀ = U₂₁ᵀ (X is Hermitian, real in theory).
    let lu = u11.transpose().to_owned().full_piv_lu();
    let xt = lu.solve(u21.transpose().to_owned());
    let x = Mat::from_fn(n, n, |i, j| 0.5 * (xt[(j, i)].re + xt[(i, j)].re));
    if (0..n).any(|j| (0..n).any(|i| !x[(i, j)].is_finite())) {
        return Err(fail("U₁₁ is singular"));
    }
    let residual = a.transpose() * &x + &x * a - &x * &g * &x + q;
    let scale = 2.0 * a.norm_l2() * x.norm_l2() + x.norm_l2().powi(2) * g.norm_l2() + q.norm_l2();
    if residual.norm_l2() > RESIDUAL_TOL * scale.max(f64::MIN_POSITIVE) {
        return Err(fail("the residual check failed"));
    }
    let closed_loop = a - &g * &x;
    let stable = closed_loop
        .eigenvalues()
        .map_err(|_| LtiError::NoConvergence {
            what: "eigenvalues of A − B R⁻¹ Bᵀ X",
        })?
        .iter()
        .all(|l: &c64| l.re < 0.0);
    if !stable {
        return Err(fail("A − B R⁻¹ Bᵀ X is not Hurwitz"));
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::state_space::mat_from_rows;

    #[test]
    fn scalar_equation() {
        // 2 a x − b² x² / r + q = 0: x = r (a + √(a² + b² q / r)) / b².
        let (a, b, q, r) = (1.5, 2.0, 3.0, 0.5);
        let x = care(
            &mat_from_rows("A", &[[a]]).unwrap(),
            &mat_from_rows("B", &[[b]]).unwrap(),
            &mat_from_rows("Q", &[[q]]).unwrap(),
            &mat_from_rows("R", &[[r]]).unwrap(),
        )
        .unwrap();
        let expected = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
        assert!((x[(0, 0)] - expected).abs() < 1e-13 * expected);
    }

    #[test]
    fn double_integrator_lqr() {
        // A = [[0, 1], [0, 0]], B = [0; 1], Q = I, R = 1:
        // X = [[√3, 1], [1, √3]].
        let x = care(
            &mat_from_rows("A", &[[0.0, 1.0], [0.0, 0.0]]).unwrap(),
            &mat_from_rows("B", &[[0.0], [1.0]]).unwrap(),
            &Mat::identity(2, 2),
            &Mat::identity(1, 1),
        )
        .unwrap();
        let s3 = 3f64.sqrt();
        let expected = mat_from_rows("X", &[[s3, 1.0], [1.0, s3]]).unwrap();
        assert!((&x - &expected).norm_l2() < 1e-12);
    }

    #[test]
    fn unstabilisable_pair_is_reported() {
        // An unstable mode B cannot reach.
        let err = care(
            &mat_from_rows("A", &[[1.0, 0.0], [0.0, -1.0]]).unwrap(),
            &mat_from_rows("B", &[[0.0], [1.0]]).unwrap(),
            &Mat::identity(2, 2),
            &Mat::identity(1, 1),
        )
        .unwrap_err();
        assert!(
            matches!(err, LtiError::RiccatiNoStabilizingSolution { .. }),
            "{err}"
        );
    }

    #[test]
    fn r_must_be_positive_definite() {
        let err = care(
            &Mat::identity(1, 1),
            &Mat::identity(1, 1),
            &Mat::identity(1, 1),
            &mat_from_rows("R", &[[-1.0]]).unwrap(),
        )
        .unwrap_err();
        assert!(matches!(
            err,
            LtiError::RiccatiNoStabilizingSolution {
                reason: "R is not positive definite"
            }
        ));
    }
}
