//! Complex Schur decomposition `A = U T U*` (`U` unitary, `T` upper
//! triangular).
//!
//! faer 0.24 computes Schur forms inside its eigenvalue solver but keeps
//! them crate-private, so this module implements the textbook algorithm
//! (Golub & Van Loan, *Matrix Computations*, 4th ed., Alg. 7.4.2 and §7.5):
//! Householder reduction to upper Hessenberg form, then implicitly shifted
//! single-shift QR iterations in complex arithmetic with Wilkinson shifts,
//! deflation when `|h_{k,k−1}| ≤ ε (|h_{k,k}| + |h_{k−1,k−1}|)`, and an
//! exceptional shift after 10 iterations without deflation.  Cost O(n³)
//! (≈ 25 n³ flops with `U`), backward stable: `‖A − U T U*‖ = O(ε‖A‖)`.
//! Meant for the small dense matrices of this crate (n up to a few hundred).

use faer::{c64, Mat};

/// `A = U T U*` with `U` unitary and `T` upper triangular; the diagonal of
/// `T` holds the eigenvalues of `A`.
#[derive(Clone, Debug)]
pub struct ComplexSchur {
    /// Unitary Schur vectors.
    pub u: Mat<c64>,
    /// Upper triangular Schur form.
    pub t: Mat<c64>,
}

impl ComplexSchur {
    /// Reorders the Schur form so that the eigenvalues for which `select`
    /// holds come first on the diagonal, keeping `A = U T U*`; returns how
    /// many were selected.  The leading columns of `U` then span the
    /// invariant subspace of those eigenvalues.
    ///
    /// Adjacent diagonal entries are swapped by one Givens rotation each
    /// (LAPACK `ztrexc`; Golub & Van Loan §7.6.2), bubbling selected
    /// eigenvalues upwards: at most N² swaps of O(N) each.
    pub fn reorder(&mut self, select: impl Fn(c64) -> bool) -> usize {
        let n = self.t.nrows();
        let selected: Vec<bool> = (0..n).map(|i| select(self.t[(i, i)])).collect();
        let count = selected.iter().filter(|&&s| s).count();
        let mut flags = selected;
        loop {
            let mut swapped = false;
            for k in 0..n.saturating_sub(1) {
                if !flags[k] && flags[k + 1] {
                    self.swap(k);
                    flags.swap(k, k + 1);
                    swapped = true;
                }
            }
            if !swapped {
                return count;
            }
        }
    }

    /// Swaps the diagonal entries `k` and `k + 1` of `T`.
    fn swap(&mut self, k: usize) {
        let n = self.t.nrows();
        let (t11, t22) = (self.t[(k, k)], self.t[(k + 1, k + 1)]);
        let g = Givens::zeroing(self.t[(k, k + 1)], t22 - t11);
        g.rows(&mut self.t, k, k + 2..n);
        g.cols(&mut self.t, k, 0..k);
        g.cols(&mut self.u, k, 0..n);
        self.t[(k, k)] = t22;
        self.t[(k + 1, k + 1)] = t11;
    }
}

/// Iterations allowed per eigenvalue before giving up (LAPACK uses 30).
const ITERATIONS_PER_EIGENVALUE: usize = 30;

/// The complex Schur decomposition of a real square matrix; `None` if the
/// QR iteration does not converge (never observed; exceptional shifts make
/// it extremely unlikely) or `a` has a non-finite entry.
pub fn schur_complex(a: &Mat<f64>) -> Option<ComplexSchur> {
    let n = a.nrows();
    assert_eq!(n, a.ncols(), "schur_complex needs a square matrix");
    if (0..n).any(|j| (0..n).any(|i| !a[(i, j)].is_finite())) {
        return None;
    }
    let mut h = Mat::from_fn(n, n, |i, j| c64::new(a[(i, j)], 0.0));
    let mut u = Mat::from_fn(n, n, |i, j| c64::new(if i == j { 1.0 } else { 0.0 }, 0.0));
    hessenberg(&mut h, &mut u);
    shifted_qr(&mut h, &mut u)?;
    for j in 0..n {
        for i in j + 1..n {
            h[(i, j)] = c64::new(0.0, 0.0);
        }
    }
    Some(ComplexSchur { u, t: h })
}

/// Householder reduction `H = Q* A Q` in place, accumulating `U ← U Q`.
fn hessenberg(h: &mut Mat<c64>, u: &mut Mat<c64>) {
    let n = h.nrows();
    for k in 0..n.saturating_sub(2) {
        // Reflector P = I − 2 v v*/(v* v) with P x = α e₁ for x = H[k+1.., k].
        let x: Vec<c64> = (k + 1..n).map(|i| h[(i, k)]).collect();
        let norm_x = x.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        if norm_x == 0.0 {
            continue;
        }
        let phase = if x[0].norm() == 0.0 {
            c64::new(1.0, 0.0)
        } else {
            x[0] / x[0].norm()
        };
        let mut v = x;
        v[0] += phase * norm_x;
        let vv: f64 = v.iter().map(|z| z.norm_sqr()).sum();
        // H ← P H (rows k+1..n), H ← H P (columns k+1..n), U ← U P.
        for j in 0..n {
            let dot: c64 = v
                .iter()
                .enumerate()
                .map(|(r, vr)| vr.conj() * h[(k + 1 + r, j)])
                .sum();
            let f = dot * (2.0 / vv);
            for (r, vr) in v.iter().enumerate() {
                h[(k + 1 + r, j)] -= vr * f;
            }
        }
        for mat in [&mut *h, &mut *u] {
            for i in 0..n {
                let dot: c64 = v
                    .iter()
                    .enumerate()
                    .map(|(r, vr)| mat[(i, k + 1 + r)] * vr)
                    .sum();
                let f = dot * (2.0 / vv);
                for (r, vr) in v.iter().enumerate() {
                    mat[(i, k + 1 + r)] -= f * vr.conj();
                }
            }
        }
        for i in k + 2..n {
            h[(i, k)] = c64::new(0.0, 0.0);
        }
    }
}

/// A complex Givens rotation `G = [[c, s], [−s̄, c]]` with `G [a; b] = [r; 0]`.
#[derive(Clone, Copy)]
struct Givens {
    c: f64,
    s: c64,
}

impl Givens {
    fn zeroing(a: c64, b: c64) -> Givens {
        let (na, nb) = (a.norm(), b.norm());
        if nb == 0.0 {
            return Givens {
                c: 1.0,
                s: c64::new(0.0, 0.0),
            };
        }
        if na == 0.0 {
            return Givens {
                c: 0.0,
                s: c64::new(1.0, 0.0),
            };
        }
        let rho = na.hypot(nb);
        Givens {
            c: na / rho,
            s: (a / na) * b.conj() / rho,
        }
    }

    /// Rows `(k, k+1)` of `m`, columns `cols`: `m ← G m`.
    fn rows(self, m: &mut Mat<c64>, k: usize, cols: std::ops::Range<usize>) {
        for j in cols {
            let (x, y) = (m[(k, j)], m[(k + 1, j)]);
            m[(k, j)] = x * self.c + self.s * y;
            m[(k + 1, j)] = y * self.c - self.s.conj() * x;
        }
    }

    /// Columns `(k, k+1)` of `m`, rows `rows`: `m ← m G*`.
    fn cols(self, m: &mut Mat<c64>, k: usize, rows: std::ops::Range<usize>) {
        for i in rows {
            let (x, y) = (m[(i, k)], m[(i, k + 1)]);
            m[(i, k)] = x * self.c + self.s.conj() * y;
            m[(i, k + 1)] = y * self.c - self.s * x;
        }
    }
}

/// Single-shift implicit QR on the Hessenberg matrix `h` (full Schur form:
/// rotations are applied to all columns right of and rows above the active
/// window), accumulating into `u`.
fn shifted_qr(h: &mut Mat<c64>, u: &mut Mat<c64>) -> Option<()> {
    let n = h.nrows();
    if n < 2 {
        return Some(());
    }
    let eps = f64::EPSILON;
    let mut hi = n - 1;
    let mut since_deflation = 0;
    let mut total = 0;
    while hi > 0 {
        // Find the start `lo` of the unreduced block ending at `hi`.
        let mut lo = hi;
        while lo > 0 {
            let sub = h[(lo, lo - 1)].norm();
            let scale = h[(lo, lo)].norm() + h[(lo - 1, lo - 1)].norm();
            if sub <= eps * scale || sub < f64::MIN_POSITIVE {
                h[(lo, lo - 1)] = c64::new(0.0, 0.0);
                break;
            }
            lo -= 1;
        }
        if lo == hi {
            hi -= 1;
            since_deflation = 0;
            continue;
        }
        total += 1;
        since_deflation += 1;
        if total > ITERATIONS_PER_EIGENVALUE * n {
            return None;
        }
        let shift = if since_deflation % 10 == 0 {
            // Exceptional shift (LAPACK zlahqr): break cycles of the Wilkinson shift.
            h[(hi, hi)] + c64::new(0.75 * h[(hi, hi - 1)].norm(), 0.0)
        } else {
            wilkinson_shift(
                h[(hi - 1, hi - 1)],
                h[(hi - 1, hi)],
                h[(hi, hi - 1)],
                h[(hi, hi)],
            )
        };
        // Implicit QR step on rows/columns lo..=hi: the first rotation is
        // that of the shifted matrix, the others chase the bulge down.
        let mut g = Givens::zeroing(h[(lo, lo)] - shift, h[(lo + 1, lo)]);
        for k in lo..hi {
            if k > lo {
                g = Givens::zeroing(h[(k, k - 1)], h[(k + 1, k - 1)]);
            }
            g.rows(h, k, k.saturating_sub(1).max(lo)..n);
            if k > lo {
                h[(k + 1, k - 1)] = c64::new(0.0, 0.0);
            }
            g.cols(h, k, 0..(k + 3).min(hi + 1));
            g.cols(u, k, 0..n);
        }
    }
    Some(())
}

/// The eigenvalue of `[[a, b], [c, d]]` closer to `d`.
fn wilkinson_shift(a: c64, b: c64, c: c64, d: c64) -> c64 {
    let half_diff = (a - d) * 0.5;
    let disc = (half_diff * half_diff + b * c).sqrt();
    let mean = (a + d) * 0.5;
    let (l1, l2) = (mean + disc, mean - disc);
    if (l1 - d).norm() <= (l2 - d).norm() {
        l1
    } else {
        l2
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    fn check(a: &Mat<f64>) {
        let n = a.nrows();
        let ComplexSchur { u, t } = schur_complex(a).expect("converges");
        let ac = Mat::from_fn(n, n, |i, j| c64::new(a[(i, j)], 0.0));
        let scale = a.norm_l2().max(1.0);
        let recon = &u * &t * u.adjoint();
        assert!(
            (&recon - &ac).norm_l2() <= 1e-13 * scale * (n as f64),
            "A ≠ U T U*"
        );
        let eye = Mat::from_fn(n, n, |i, j| c64::new(if i == j { 1.0 } else { 0.0 }, 0.0));
        assert!((u.adjoint() * &u - &eye).norm_l2() <= 1e-13 * (n as f64));
        for j in 0..n {
            for i in j + 1..n {
                assert_eq!(t[(i, j)], c64::new(0.0, 0.0));
            }
        }
    }

    #[test]
    fn random_matrices() {
        let mut rng = StdRng::seed_from_u64(3);
        for n in [1, 2, 3, 5, 8, 13, 30] {
            for _ in 0..5 {
                check(&Mat::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0)));
            }
        }
    }

    #[test]
    fn reordering_keeps_the_decomposition() {
        let mut rng = StdRng::seed_from_u64(9);
        for n in [2, 5, 12] {
            let a = Mat::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
            let mut schur = schur_complex(&a).unwrap();
            let stable = schur.reorder(|l| l.re < 0.0);
            let ac = Mat::from_fn(n, n, |i, j| c64::new(a[(i, j)], 0.0));
            let recon = &schur.u * &schur.t * schur.u.adjoint();
            assert!((&recon - &ac).norm_l2() <= 1e-13 * n as f64);
            for i in 0..n {
                assert_eq!(schur.t[(i, i)].re < 0.0, i < stable, "n = {n}, i = {i}");
            }
        }
    }

    #[test]
    fn awkward_matrices() {
        // A rotation (complex pair ±i), a Jordan block, a permutation
        // (eigenvalues on the unit circle, a classic QR stall), zero.
        let rot = Mat::from_fn(2, 2, |i, j| [[0.0, -1.0], [1.0, 0.0]][i][j]);
        check(&rot);
        check(&Mat::from_fn(4, 4, |i, j| {
            if j == i + 1 {
                1.0
            } else if i == j {
                -2.0
            } else {
                0.0
            }
        }));
        check(&Mat::from_fn(5, 5, |i, j| {
            if i == (j + 1) % 5 {
                1.0
            } else {
                0.0
            }
        }));
        check(&Mat::zeros(3, 3));
    }
}
