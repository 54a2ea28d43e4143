//! Elimination of affine equality constraints.
//!
//! The equalities `hₗ(x) = 0` are collected, entry by entry, into one linear
//! system `A x = b` over the decision scalars that occur in them.  Its
//! singular value decomposition `A = U Σ Vᵀ` with numerical rank `r`
//! (σᵢ > τ·σ₁, τ = [`crate::Settings::equality_rank_tolerance`]) gives
//!
//! ```text
//!     x₀ = V_r Σ_r⁻¹ U_rᵀ b        (least-norm solution)
//!     N  = V[:, r..]               (orthonormal basis of ker A)
//! ```
//!
//! and every solution is `x = x₀ + N z`.  If `‖A x₀ − b‖` is not at rounding
//! level the equalities are inconsistent and the problem is rejected.
//! Scalars that occur in no equality keep their own coordinate (`N` is the
//! identity on them), so the sparsity of the LMIs in those scalars survives.
//! The reduced problem in `z` is again in SDPA form.

use crate::error::LmiError;
use crate::problem::{Constraint, Relation};
use faer::Mat;

/// `x = x₀ + N z`.
#[derive(Clone, Debug)]
pub(crate) struct Reduction {
    pub x0: Vec<f64>,
    /// Row `k` of `N` as `(j, N_kj)` nonzeros.
    pub basis: Vec<Vec<(usize, f64)>>,
    /// Dimension of `z`.
    pub num_free: usize,
}

impl Reduction {
    /// `x₀ + N z`.
    pub fn expand(&self, z: &[f64]) -> Vec<f64> {
        self.x0
            .iter()
            .zip(&self.basis)
            .map(|(x0, row)| x0 + row.iter().map(|&(j, n)| n * z[j]).sum::<f64>())
            .collect()
    }
}

/// `(constraint index, (local column, coefficient) list, right-hand side)`.
type EqualityRow = (usize, Vec<(usize, f64)>, f64);

/// Builds the reduction for `num_scalars` decision scalars and the
/// [`Relation::Zero`] constraints among `constraints`.
pub(crate) fn reduce(
    num_scalars: usize,
    constraints: &[Constraint],
    rank_tolerance: f64,
) -> Result<Reduction, LmiError> {
    let equalities: Vec<&Constraint> = constraints
        .iter()
        .filter(|c| c.relation == Relation::Zero)
        .collect();
    let mut local = vec![usize::MAX; num_scalars];
    let mut involved = Vec::new();
    for c in &equalities {
        for (k, _) in &c.expr.terms {
            if local[*k] == usize::MAX {
                local[*k] = involved.len();
                involved.push(*k);
            }
        }
    }
    // One row per entry of every equality: Σₖ Mₖ[i,j] xₖ = −C[i,j].
    let mut rows: Vec<EqualityRow> = Vec::new();
    for (ci, c) in equalities.iter().enumerate() {
        let (r, cols) = c.expr.shape();
        let first = rows.len();
        for i in 0..r {
            for j in 0..cols {
                rows.push((ci, Vec::new(), -c.expr.constant[(i, j)]));
            }
        }
        for (k, m) in &c.expr.terms {
            for &(i, j, v) in &m.entries {
                rows[first + i * cols + j].1.push((local[*k], v));
            }
        }
    }
    let n = involved.len();
    let nrows = rows.len();
    let mut a = Mat::zeros(nrows, n);
    let mut b = vec![0.0; nrows];
    for (r, (_, coeffs, rhs)) in rows.iter().enumerate() {
        for &(j, v) in coeffs {
            a[(r, j)] += v;
        }
        b[r] = *rhs;
    }

    let (x0_local, null) = if n == 0 {
        (Vec::new(), Mat::zeros(0, 0))
    } else {
        least_norm_and_kernel(&a, &b, rank_tolerance)?
    };

    // Consistency: residual of every equality row at x₀.
    let sigma_scale = a.norm_max() * (n.max(1) as f64);
    let x0_norm = x0_local.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let b_norm = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let tol = 1e-9 * (1.0 + b_norm + sigma_scale * x0_norm);
    let mut worst: Option<(usize, f64)> = None;
    for (ci, coeffs, rhs) in &rows {
        let lhs: f64 = coeffs.iter().map(|&(j, v)| v * x0_local[j]).sum();
        let res = (lhs - rhs).abs();
        if res > tol && worst.is_none_or(|(_, w)| res > w) {
            worst = Some((*ci, res));
        }
    }
    if let Some((ci, res)) = worst {
        return Err(LmiError::InconsistentEqualities {
            constraint: equalities[ci].name.clone(),
            residual: res,
        });
    }

    let mut x0 = vec![0.0; num_scalars];
    let mut basis = vec![Vec::new(); num_scalars];
    let mut next = 0;
    for (k, row) in basis.iter_mut().enumerate() {
        if local[k] == usize::MAX {
            row.push((next, 1.0));
            next += 1;
        }
    }
    let kernel_dim = null.ncols();
    for (l, &k) in involved.iter().enumerate() {
        x0[k] = x0_local[l];
        for j in 0..kernel_dim {
            let v = null[(l, j)];
            if v != 0.0 {
                basis[k].push((next + j, v));
            }
        }
    }
    Ok(Reduction {
        x0,
        basis,
        num_free: next + kernel_dim,
    })
}

/// Least-norm solution of `A x = b` and an orthonormal basis of `ker A`, by SVD.
fn least_norm_and_kernel(
    a: &Mat<f64>,
    b: &[f64],
    rank_tolerance: f64,
) -> Result<(Vec<f64>, Mat<f64>), LmiError> {
    let (m, n) = (a.nrows(), a.ncols());
    let svd = if m >= n { a.thin_svd() } else { a.svd() }
        .map_err(|e| LmiError::LinearAlgebra(format!("SVD of the equality system: {e:?}")))?;
    let (u, s, v) = (svd.U(), svd.S().column_vector(), svd.V());
    let k = s.nrows();
    let s_max = if k > 0 { s[0] } else { 0.0 };
    let rank = (0..k)
        .filter(|&i| s[i] > rank_tolerance * s_max && s[i] > 0.0)
        .count();
    let mut x = vec![0.0; n];
    for i in 0..rank {
        let coef: f64 = (0..m).map(|r| u[(r, i)] * b[r]).sum::<f64>() / s[i];
        for (j, xj) in x.iter_mut().enumerate() {
            *xj += coef * v[(j, i)];
        }
    }
    let null = Mat::from_fn(n, n - rank, |i, j| v[(i, rank + j)]);
    Ok((x, null))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Problem;

    #[test]
    fn hand_case_plane_in_three_unknowns() {
        // x + y + z = 3 and x − y = 0: solutions (t, t, 3 − 2t); least norm (1, 1, 1).
        let mut p = Problem::new();
        let x = p.scalar("x");
        let y = p.scalar("y");
        let z = p.scalar("z");
        let w = p.scalar("w");
        p.equal("sum", &(&(&x + &y) + &z), &Expr::scalar(3.0))
            .unwrap();
        p.equal("x = y", &x, &y).unwrap();
        let red = reduce(p.num_scalars(), &p.constraints, 1e-10).unwrap();
        // w untouched, one kernel direction for (x, y, z).
        assert_eq!(red.num_free, 2);
        for (k, expect) in [1.0, 1.0, 1.0, 0.0].iter().enumerate() {
            assert!((red.x0[k] - expect).abs() < 1e-12, "x0 = {:?}", red.x0);
        }
        assert_eq!(red.basis[3], vec![(0, 1.0)]);
        // Kernel direction ∝ (1, 1, −2)/√6.
        let d: Vec<f64> = (0..3)
            .map(|k| red.basis[k].iter().map(|e| e.1).sum())
            .collect();
        let norm = d.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() < 1e-12);
        assert!((d[0] - d[1]).abs() < 1e-12 && (d[2] + 2.0 * d[0]).abs() < 1e-12);
        let _ = w;
    }

    #[test]
    fn inconsistent_equalities_are_named() {
        let mut p = Problem::new();
        let x = p.scalar("x");
        p.equal("x = 1", &x, &Expr::scalar(1.0)).unwrap();
        p.equal("x = 2", &x, &Expr::scalar(2.0)).unwrap();
        match reduce(p.num_scalars(), &p.constraints, 1e-10) {
            Err(LmiError::InconsistentEqualities { residual, .. }) => assert!(residual > 0.4),
            other => panic!("expected inconsistency, got {other:?}"),
        }
    }

    use crate::Expr;
}
