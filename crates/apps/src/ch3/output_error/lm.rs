//! Levenberg–Marquardt minimisation of `½‖e(φ)‖²` with a central
//! finite-difference Jacobian (docs/theory/ch3.md#output-error), and the
//! small dense solves it and the covariance need.

use faer::linalg::solvers::Solve;
use faer::Mat;

/// Options of [`minimise`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LmOptions {
    /// Largest number of iterations (accepted or rejected steps).
    pub max_iterations: usize,
    /// Finite-difference step in the parameters (absolute).
    pub fd_step: f64,
    /// Stop when the accepted step's largest component is below this.
    pub step_tol: f64,
    /// Stop when an accepted step lowers the cost by less than this (relative).
    pub cost_tol: f64,
}

impl Default for LmOptions {
    fn default() -> Self {
        LmOptions {
            max_iterations: 200,
            fd_step: 1e-5,
            step_tol: 1e-9,
            cost_tol: 1e-13,
        }
    }
}

/// The result of [`minimise`].
#[derive(Clone, Debug, PartialEq)]
pub struct LmResult {
    /// The minimiser.
    pub x: Vec<f64>,
    /// `‖e(x)‖²`.
    pub cost: f64,
    /// Iterations used.
    pub iterations: usize,
    /// Whether a stopping test (not the iteration limit) ended the run.
    pub converged: bool,
}

/// `‖e‖²`.
pub fn sq(e: &[f64]) -> f64 {
    e.iter().map(|v| v * v).sum()
}

/// The central-difference Jacobian of `f` at `x` (`m × n`, column `j` =
/// `∂e/∂x_j`), or `None` when an evaluation fails.
pub fn jacobian(
    f: &impl Fn(&[f64]) -> Option<Vec<f64>>,
    x: &[f64],
    m: usize,
    h: f64,
) -> Option<Mat<f64>> {
    let mut jac = Mat::zeros(m, x.len());
    for j in 0..x.len() {
        let mut xp = x.to_vec();
        let mut xm = x.to_vec();
        xp[j] += h;
        xm[j] -= h;
        let (ep, em) = (f(&xp)?, f(&xm)?);
        if ep.len() != m || em.len() != m {
            return None;
        }
        for i in 0..m {
            jac[(i, j)] = (ep[i] - em[i]) / (2.0 * h);
        }
    }
    Some(jac)
}

/// `JᵀJ` and `Jᵀe`.
pub fn normal(jac: &Mat<f64>, e: &[f64]) -> (Mat<f64>, Vec<f64>) {
    let n = jac.ncols();
    let jtj = jac.transpose() * jac;
    let jte = (0..n)
        .map(|j| (0..jac.nrows()).map(|i| jac[(i, j)] * e[i]).sum())
        .collect();
    (jtj, jte)
}

/// Solves `a x = b` (partial-pivoting LU); `None` if the result is not finite.
pub fn solve(a: &Mat<f64>, b: &[f64]) -> Option<Vec<f64>> {
    let rhs = Mat::from_fn(b.len(), 1, |i, _| b[i]);
    let x = a.partial_piv_lu().solve(&rhs);
    let x: Vec<f64> = (0..b.len()).map(|i| x[(i, 0)]).collect();
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// The inverse of a symmetric positive definite matrix via its
/// eigen-decomposition; `None` when it is singular to working precision
/// (smallest/largest eigenvalue below `1e-14`).
pub fn spd_inverse(a: &Mat<f64>) -> Option<Mat<f64>> {
    let n = a.nrows();
    // Scale to unit diagonal first (the parameters have different units).
    let d: Vec<f64> = (0..n).map(|i| a[(i, i)].max(0.0).sqrt()).collect();
    if d.iter().any(|&v| !(v.is_finite() && v > 0.0)) {
        return None;
    }
    let s = Mat::from_fn(n, n, |i, j| a[(i, j)] / (d[i] * d[j]));
    let eig = s.self_adjoint_eigen(faer::Side::Lower).ok()?;
    let vals: Vec<f64> = (0..n).map(|i| eig.S()[i]).collect();
    let max = vals.iter().cloned().fold(0.0, f64::max);
    if vals.iter().any(|&l| l.is_nan() || l <= 1e-14 * max) {
        return None;
    }
    let u = eig.U();
    Some(Mat::from_fn(n, n, |i, j| {
        (0..n).map(|k| u[(i, k)] * u[(j, k)] / vals[k]).sum::<f64>() / (d[i] * d[j])
    }))
}

/// Minimises `‖f(x)‖²` from `x0` by Levenberg–Marquardt with Marquardt's
/// scaling (`(JᵀJ + μ diag JᵀJ) Δ = −Jᵀe`; `μ` divided by 3 after an
/// accepted step, multiplied by 4 after a rejected one).  `None` when `f`
/// fails at `x0`.
pub fn minimise(
    f: impl Fn(&[f64]) -> Option<Vec<f64>>,
    x0: &[f64],
    o: &LmOptions,
) -> Option<LmResult> {
    let mut x = x0.to_vec();
    let mut e = f(&x)?;
    let mut cost = sq(&e);
    let mut mu = 1e-3;
    let n = x.len();
    let mut fresh = true;
    let (mut jtj, mut jte) = (Mat::zeros(n, n), vec![0.0; n]);
    for it in 0..o.max_iterations {
        if fresh {
            let Some(jac) = jacobian(&f, &x, e.len(), o.fd_step) else {
                return Some(LmResult {
                    x,
                    cost,
                    iterations: it,
                    converged: false,
                });
            };
            (jtj, jte) = normal(&jac, &e);
        }
        let mut a = jtj.clone();
        for i in 0..n {
            a[(i, i)] += mu * jtj[(i, i)].max(1e-12);
        }
        let neg: Vec<f64> = jte.iter().map(|v| -v).collect();
        let step = solve(&a, &neg);
        let trial = step.as_ref().and_then(|s| {
            let xt: Vec<f64> = x.iter().zip(s).map(|(a, b)| a + b).collect();
            let et = f(&xt)?;
            let ct = sq(&et);
            ct.is_finite().then_some((xt, et, ct))
        });
        match trial {
            Some((xt, et, ct)) if ct < cost => {
                let small_step = step
                    .as_ref()
                    .is_some_and(|s| s.iter().all(|v| v.abs() < o.step_tol));
                let small_gain = cost - ct < o.cost_tol * cost;
                x = xt;
                e = et;
                cost = ct;
                mu = (mu / 3.0).max(1e-12);
                fresh = true;
                if small_step || small_gain {
                    return Some(LmResult {
                        x,
                        cost,
                        iterations: it + 1,
                        converged: true,
                    });
                }
            }
            _ => {
                mu *= 4.0;
                fresh = false;
                if mu > 1e12 {
                    // No descent at any damping: a (numerical) stationary point.
                    return Some(LmResult {
                        x,
                        cost,
                        iterations: it + 1,
                        converged: true,
                    });
                }
            }
        }
    }
    Some(LmResult {
        x,
        cost,
        iterations: o.max_iterations,
        converged: false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rosenbrock_residuals_reach_the_known_minimum() {
        // e = (10 (x₂ − x₁²), 1 − x₁): minimum 0 at (1, 1).
        let f = |x: &[f64]| Some(vec![10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0]]);
        let r = minimise(f, &[-1.2, 1.0], &LmOptions::default()).unwrap();
        assert!(r.converged && r.cost < 1e-16, "{r:?}");
        assert!((r.x[0] - 1.0).abs() < 1e-7 && (r.x[1] - 1.0).abs() < 1e-7);
    }

    #[test]
    fn the_inverse_of_a_spd_matrix_times_itself_is_the_identity() {
        let a = Mat::from_fn(3, 3, |i, j| {
            [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 1e6]][i][j]
        });
        let inv = spd_inverse(&a).unwrap();
        let p = &a * &inv;
        for i in 0..3 {
            for j in 0..3 {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((p[(i, j)] - want).abs() < 1e-10);
            }
        }
        let singular = Mat::from_fn(2, 2, |_, _| 1.0);
        assert!(spd_inverse(&singular).is_none());
    }
}
