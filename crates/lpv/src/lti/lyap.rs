//! The continuous Lyapunov equation `A X + X Aᵀ + Q = 0`.

use faer::linalg::solvers::Solve;
use faer::Mat;

use super::error::LtiError;
use super::state_space::check_finite;

/// Largest order accepted by [`lyap`]: the dense Kronecker system has n²
/// unknowns, so n = 40 means a 1600 × 1600 LU (≈ 2.7 GFLOP, a fraction of a
/// second); beyond that a Schur-based solver is needed.
pub const LYAP_MAX_ORDER: usize = 40;

/// Solves `A X + X Aᵀ + Q = 0` for `X` (n × n).
///
/// The solution is unique iff `λᵢ(A) + λⱼ(A) ≠ 0` for all i, j — in
/// particular when `A` is Hurwitz, and then `X = ∫₀^∞ e^{At} Q e^{Aᵀt} dt`,
/// positive semidefinite for `Q ⪰ 0`.
///
/// Method: faer 0.24 does not expose a real Schur decomposition publicly, so
/// instead of Bartels–Stewart (O(n³)) the equation is written as the
/// Kronecker system `(I ⊗ A + A ⊗ I) vec X = −vec Q` and solved by LU with
/// partial pivoting: **O(n⁶) time, O(n⁴) memory**, fine for the small
/// design models of this project, limited to n ≤ [`LYAP_MAX_ORDER`].  The
/// result is symmetrised when `Q` is symmetric, and accepted only if the
/// relative residual `‖AX + XAᵀ + Q‖_F / (2‖A‖_F‖X‖_F + ‖Q‖_F)` is below
/// 1e-10; otherwise the operator is (numerically) singular and
/// [`LtiError::LyapunovSingular`] is returned.
pub fn lyap(a: &Mat<f64>, q: &Mat<f64>) -> Result<Mat<f64>, LtiError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(LtiError::Shape {
            field: "A",
            rows: n,
            cols: a.ncols(),
            expected: "square".into(),
        });
    }
    if q.nrows() != n || q.ncols() != n {
        return Err(LtiError::Shape {
            field: "Q",
            rows: q.nrows(),
            cols: q.ncols(),
            expected: format!("{n}×{n} (the order of A)"),
        });
    }
    check_finite("A", a)?;
    check_finite("Q", q)?;
    if n > LYAP_MAX_ORDER {
        return Err(LtiError::TooLarge {
            what: "Lyapunov equation",
            n,
            max: LYAP_MAX_ORDER,
        });
    }
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    // vec is column-major: X[(i, j)] ↦ i + n j.
    //   vec(A X)  = (I ⊗ A) vec X : row (i, j), column (k, j) gets A[i, k]
    //   vec(X Aᵀ) = (A ⊗ I) vec X : row (i, j), column (i, l) gets A[j, l]
    let nn = n * n;
    let mut k = Mat::<f64>::zeros(nn, nn);
    for j in 0..n {
        for i in 0..n {
            let row = i + n * j;
            for l in 0..n {
                k[(row, l + n * j)] += a[(i, l)];
                k[(row, i + n * l)] += a[(j, l)];
            }
        }
    }
    let rhs = Mat::from_fn(nn, 1, |r, _| -q[(r % n, r / n)]);
    let lu = k.partial_piv_lu();
    let sol = lu.solve(&rhs);
    let mut x = Mat::from_fn(n, n, |i, j| sol[(i + n * j, 0)]);
    let symmetric = (0..n).all(|j| (0..j).all(|i| q[(i, j)] == q[(j, i)]));
    if symmetric {
        x = Mat::from_fn(n, n, |i, j| 0.5 * (x[(i, j)] + x[(j, i)]));
    }
    let residual = lyap_residual(a, &x, q);
    if residual.is_nan() || residual > 1e-10 {
        return Err(LtiError::LyapunovSingular { residual });
    }
    Ok(x)
}

/// Relative residual `‖AX + XAᵀ + Q‖_F / (2‖A‖_F‖X‖_F + ‖Q‖_F)` of a
/// candidate solution of the Lyapunov equation (0 when all are zero).
pub fn lyap_residual(a: &Mat<f64>, x: &Mat<f64>, q: &Mat<f64>) -> f64 {
    let r = a * x + x * a.transpose() + q;
    let scale = 2.0 * a.norm_l2() * x.norm_l2() + q.norm_l2();
    if scale == 0.0 {
        0.0
    } else {
        r.norm_l2() / scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::state_space::mat_from_rows;

    #[test]
    fn scalar_equation() {
        // 2 a x + q = 0 with a = −3, q = 2: x = 1/3.
        let x = lyap(
            &mat_from_rows("A", &[[-3.0]]).unwrap(),
            &mat_from_rows("Q", &[[2.0]]).unwrap(),
        )
        .unwrap();
        assert!((x[(0, 0)] - 1.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn hand_solved_two_by_two() {
        // A = [[0, 1], [−2, −3]], Q = diag(0, 1): controllability Gramian of
        // 1/(s² + 3s + 2), X = [[1/12, 0], [0, 1/6]].
        let a = mat_from_rows("A", &[[0.0, 1.0], [-2.0, -3.0]]).unwrap();
        let q = mat_from_rows("Q", &[[0.0, 0.0], [0.0, 1.0]]).unwrap();
        let x = lyap(&a, &q).unwrap();
        let expected = mat_from_rows("X", &[[1.0 / 12.0, 0.0], [0.0, 1.0 / 6.0]]).unwrap();
        assert!((&x - &expected).norm_l2() < 1e-14);
        assert!(lyap_residual(&a, &x, &q) < 1e-15);
    }

    #[test]
    fn singular_operator_is_reported() {
        // λ = ±1: λ₁ + λ₂ = 0.
        let a = mat_from_rows("A", &[[1.0, 0.0], [0.0, -1.0]]).unwrap();
        let q = mat_from_rows("Q", &[[1.0, 1.0], [1.0, 1.0]]).unwrap();
        assert!(matches!(
            lyap(&a, &q),
            Err(LtiError::LyapunovSingular { .. })
        ));
    }

    #[test]
    fn shape_errors_name_q() {
        let err = lyap(&Mat::zeros(2, 2), &Mat::zeros(3, 3)).unwrap_err();
        assert!(matches!(err, LtiError::Shape { field: "Q", .. }));
    }
}
