//! The continuous Lyapunov equation `A X + X Aᵀ + Q = 0`.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use super::error::LtiError;
use super::state_space::check_finite;
use crate::linalg::schur_complex;

/// Largest order accepted by [`lyap_kronecker`]: the dense Kronecker system
/// has n² unknowns, so n = 40 means a 1600 × 1600 LU (≈ 2.7 GFLOP).
pub const LYAP_KRONECKER_MAX_ORDER: usize = 40;

/// Relative residual above which a computed solution is rejected (the
/// operator is then numerically singular).
const RESIDUAL_TOL: f64 = 1e-10;

/// Solves `A X + X Aᵀ + Q = 0` for `X` (n × n), by Bartels–Stewart.
///
/// The solution is unique iff `λᵢ(A) + λⱼ(A) ≠ 0` for all i, j — in
/// particular when `A` is Hurwitz, and then `X = ∫₀^∞ e^{At} Q e^{Aᵀt} dt`,
/// positive semidefinite for `Q ⪰ 0`.
///
/// Method (**R. H. Bartels and G. W. Stewart, "Solution of the matrix
/// equation AX + XB = C", Comm. ACM 15 (1972) 820–826**), in complex
/// arithmetic: with the complex Schur form `A = U T U*`
/// ([`crate::linalg::schur_complex`]) and, `A` being real, `Aᵀ = U T* U*`,
/// the equation becomes `T Y + Y T* + Q̃ = 0` with `Y = U* X U`,
/// `Q̃ = U* Q U`.  Column j of `Y T*` involves only columns k ≥ j of `Y`, so
/// the columns are found from the last one by the triangular solves
///
/// ```text
///   (T + conj(t_jj) I) y_j = −q̃_j − Σ_{k>j} conj(t_jk) y_k ,
/// ```
///
/// and `X = Re(U Y U*)`.  O(n³) time, O(n²) memory.  The result is
/// symmetrised when `Q` is symmetric and accepted only if the relative
/// residual ([`lyap_residual`]) is below 1e-10; otherwise
/// [`LtiError::LyapunovSingular`] is returned.
pub fn lyap(a: &Mat<f64>, q: &Mat<f64>) -> Result<Mat<f64>, LtiError> {
    check_lyap_input(a, q)?;
    let n = a.nrows();
    if n == 0 {
        return Ok(Mat::zeros(0, 0));
    }
    let schur = schur_complex(a).ok_or(LtiError::NoConvergence {
        what: "complex Schur decomposition of A",
    })?;
    let (u, t) = (&schur.u, &schur.t);
    let qc = Mat::from_fn(n, n, |i, j| c64::new(q[(i, j)], 0.0));
    let qt = u.adjoint() * &qc * u;
    let mut y = Mat::<c64>::zeros(n, n);
    let zero = c64::new(0.0, 0.0);
    for j in (0..n).rev() {
        let mut rhs: Vec<c64> = (0..n).map(|i| -qt[(i, j)]).collect();
        for k in j + 1..n {
            let tjk = t[(j, k)].conj();
            if tjk != zero {
                for (i, r) in rhs.iter_mut().enumerate() {
                    *r -= tjk * y[(i, k)];
                }
            }
        }
        let shift = t[(j, j)].conj();
        for i in (0..n).rev() {
            let mut acc = rhs[i];
            for l in i + 1..n {
                acc -= t[(i, l)] * y[(l, j)];
            }
            let pivot = t[(i, i)] + shift;
            if pivot.norm() == 0.0 {
                return Err(LtiError::LyapunovSingular {
                    residual: f64::INFINITY,
                });
            }
            y[(i, j)] = acc / pivot;
        }
    }
    let xc = u * &y * u.adjoint();
    let x = Mat::from_fn(n, n, |i, j| xc[(i, j)].re);
    accept(a, q, x)
}

/// Solves `A X + X Aᵀ + Q = 0` through the Kronecker form — the reference
/// implementation against which [`lyap`] is tested.
///
/// `(I ⊗ A + A ⊗ I) vec X = −vec Q` is solved by LU with partial pivoting:
/// **O(n⁶) time, O(n⁴) memory**, limited to n ≤ [`LYAP_KRONECKER_MAX_ORDER`].
/// Same acceptance test as [`lyap`].
pub fn lyap_kronecker(a: &Mat<f64>, q: &Mat<f64>) -> Result<Mat<f64>, LtiError> {
    check_lyap_input(a, q)?;
    let n = a.nrows();
    if n > LYAP_KRONECKER_MAX_ORDER {
        return Err(LtiError::TooLarge {
            what: "Lyapunov equation",
            n,
            max: LYAP_KRONECKER_MAX_ORDER,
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
    accept(a, q, Mat::from_fn(n, n, |i, j| sol[(i + n * j, 0)]))
}

/// Shapes and finiteness of the Lyapunov data.
fn check_lyap_input(a: &Mat<f64>, q: &Mat<f64>) -> Result<(), LtiError> {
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
    Ok(())
}

/// Symmetrises `x` when `q` is symmetric, then applies the residual test.
fn accept(a: &Mat<f64>, q: &Mat<f64>, mut x: Mat<f64>) -> Result<Mat<f64>, LtiError> {
    let n = a.nrows();
    let symmetric = (0..n).all(|j| (0..j).all(|i| q[(i, j)] == q[(j, i)]));
    if symmetric {
        x = Mat::from_fn(n, n, |i, j| 0.5 * (x[(i, j)] + x[(j, i)]));
    }
    let residual = lyap_residual(a, &x, q);
    if residual.is_nan() || residual > RESIDUAL_TOL {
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
    fn bartels_stewart_matches_the_kronecker_solve() {
        use rand::rngs::StdRng;
        use rand::{Rng, SeedableRng};
        let mut rng = StdRng::seed_from_u64(5);
        let mut compared = 0;
        for n in [1, 2, 3, 4, 7, 10, 15] {
            // A general (not necessarily stable) A, and a non-symmetric Q.
            let a = Mat::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
            let q = Mat::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
            let (Ok(x), Ok(xk)) = (lyap(&a, &q), lyap_kronecker(&a, &q)) else {
                continue;
            };
            assert!((&x - &xk).norm_l2() <= 1e-9 * xk.norm_l2(), "n = {n}");
            assert!(lyap_residual(&a, &x, &q) < 1e-13, "n = {n}");
            compared += 1;
        }
        assert!(compared >= 6);
    }

    #[test]
    fn larger_than_the_kronecker_limit() {
        let n = 60;
        let a = Mat::from_fn(n, n, |i, j| {
            if i == j {
                -2.0
            } else if j == i + 1 {
                1.0
            } else {
                0.05 * ((i * 7 + j * 3) % 5) as f64 - 0.1
            }
        });
        let q = Mat::<f64>::identity(n, n);
        assert!(matches!(
            lyap_kronecker(&a, &q),
            Err(LtiError::TooLarge { .. })
        ));
        let x = lyap(&a, &q).unwrap();
        assert!(lyap_residual(&a, &x, &q) < 1e-13);
    }

    #[test]
    fn shape_errors_name_q() {
        let err = lyap(&Mat::zeros(2, 2), &Mat::zeros(3, 3)).unwrap_err();
        assert!(matches!(err, LtiError::Shape { field: "Q", .. }));
    }
}
