//! Linear-quadratic regulator (python-control / MATLAB `lqr`).

use faer::linalg::solvers::Solve;
use faer::Mat;

use super::error::LtiError;
use super::riccati::care;

/// The LQR gain: `u = −K x` minimises `∫ xᵀQx + uᵀRu dt` for
/// `ẋ = Ax + Bu`; `K = R⁻¹ Bᵀ X` with `X` the stabilising solution of the
/// CARE ([`care`]).  Returns `(K, X)`.
pub fn lqr(
    a: &Mat<f64>,
    b: &Mat<f64>,
    q: &Mat<f64>,
    r: &Mat<f64>,
) -> Result<(Mat<f64>, Mat<f64>), LtiError> {
    let x = care(a, b, q, r)?;
    let chol = r
        .llt(faer::Side::Lower)
        .map_err(|_| LtiError::RiccatiNoStabilizingSolution {
            reason: "R is not positive definite",
        })?;
    let k = chol.solve(b.transpose() * &x);
    Ok((k, x))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn double_integrator_gain_is_one_and_root_three() {
        // ẍ = u, Q = I, R = 1: K = [1, √3] (hand-solved CARE).
        let a = Mat::from_fn(2, 2, |i, j| if (i, j) == (0, 1) { 1.0 } else { 0.0 });
        let b = Mat::from_fn(2, 1, |i, _| if i == 1 { 1.0 } else { 0.0 });
        let (k, _) = lqr(&a, &b, &Mat::identity(2, 2), &Mat::identity(1, 1)).unwrap();
        assert!((k[(0, 0)] - 1.0).abs() < 1e-12 && (k[(0, 1)] - 3f64.sqrt()).abs() < 1e-12);
    }
}
