//! The Cholesky factorisation of the Schur complement with equilibration,
//! regularisation fallback and refined solves.

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

/// Diagonal shift added to the equilibrated Schur complement (unit diagonal).
pub(super) const STATIC_REGULARISATION: f64 = 1e-12;

/// Cholesky factorisation of the Schur complement, equilibrated by its
/// diagonal (`M̃ = D M D`, `D = diag(M)^{-1/2}`), with a diagonal
/// regularisation fallback; solves are refined against the unregularised `M`.
pub(super) struct SchurSolver {
    pub(super) m: Mat<f64>,
    pub(super) d: Vec<f64>,
    pub(super) llt: faer::linalg::solvers::Llt<f64>,
    pub(super) regularised: bool,
}

impl SchurSolver {
    pub(super) fn new(m: Mat<f64>) -> Option<Self> {
        let n = m.nrows();
        let d: Vec<f64> = (0..n)
            .map(|i| {
                let v = m[(i, i)];
                if v > 0.0 && v.is_finite() {
                    1.0 / v.sqrt()
                } else {
                    1.0
                }
            })
            .collect();
        let scaled = Mat::from_fn(n, n, |i, j| d[i] * m[(i, j)] * d[j]);
        // A small static regularisation of the equilibrated matrix bounds its
        // condition number near the optimum, where M becomes singular on
        // degenerate problems; refinement against the true M removes its effect
        // on well-determined directions.  Grown tenfold while Cholesky fails.
        let mut delta = STATIC_REGULARISATION;
        for attempt in 0..10 {
            let mut r = scaled.clone();
            for i in 0..n {
                r[(i, i)] += delta;
            }
            if let Ok(llt) = r.llt(Side::Lower) {
                return Some(SchurSolver {
                    m,
                    d,
                    llt,
                    regularised: attempt > 0,
                });
            }
            delta *= 10.0;
        }
        None
    }

    pub(super) fn solve_scaled(&self, b: &Mat<f64>) -> Mat<f64> {
        let n = b.nrows();
        let mut x = Mat::from_fn(n, 1, |i, _| self.d[i] * b[(i, 0)]);
        self.llt.solve_in_place(x.as_mut());
        for i in 0..n {
            x[(i, 0)] *= self.d[i];
        }
        x
    }

    pub(super) fn solve(&self, rhs: &[f64]) -> Option<Vec<f64>> {
        let n = rhs.len();
        let b = Mat::from_fn(n, 1, |i, _| rhs[i]);
        let mut x = self.solve_scaled(&b);
        let refinements = if self.regularised { 6 } else { 3 };
        for _ in 0..refinements {
            let r = &b - &self.m * &x;
            x += self.solve_scaled(&r);
        }
        let out: Vec<f64> = (0..n).map(|i| x[(i, 0)]).collect();
        out.iter().all(|v| v.is_finite()).then_some(out)
    }
}
