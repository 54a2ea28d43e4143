//! Gain blending `K(η) = Σⱼ ηⱼ Kⱼ` and the slack-variable gain
//! `L(η) = F(η)⁻¹ L̂(η)` of Remark 2.5 (docs/theory/ch2.md#online, step 2:
//! `F(η) = Σ ηᵢ Fᵢ`, `L̂(η) = Σ ηᵢ L̂ᵢ`, solve `F L = L̂`).
//!
//! Matrices are row-major fixed-size arrays, [`Mat`]`<R, M, C>` = `[[R; C]; M]`.

use crate::error::RtError;
use crate::real::{all_finite, Real};

/// An `M × C` matrix, row-major.
pub type Mat<R, const M: usize, const C: usize> = [[R; C]; M];

/// `Σⱼ ηⱼ Gⱼ` over the `N` vertex matrices.  Cost `N·M·C` multiply-adds.
/// No check: garbage in (non-finite `η`), garbage out; see [`blend_checked`].
#[inline]
pub fn blend<R: Real, const N: usize, const M: usize, const C: usize>(
    gains: &[Mat<R, M, C>; N],
    eta: &[R; N],
) -> Mat<R, M, C> {
    let mut k = [[R::ZERO; C]; M];
    for (g, &e) in gains.iter().zip(eta) {
        for (krow, grow) in k.iter_mut().zip(g) {
            for (kij, &gij) in krow.iter_mut().zip(grow) {
                *kij += e * gij;
            }
        }
    }
    k
}

/// [`blend`] that returns [`RtError::NonFinite`] for a non-finite `η` and
/// [`RtError::Overflow`] when the blended matrix is not finite.
pub fn blend_checked<R: Real, const N: usize, const M: usize, const C: usize>(
    gains: &[Mat<R, M, C>; N],
    eta: &[R; N],
) -> Result<Mat<R, M, C>, RtError> {
    if !all_finite(eta) {
        return Err(RtError::NonFinite);
    }
    let k = blend(gains, eta);
    if k.iter().all(|row| all_finite(row)) {
        Ok(k)
    } else {
        Err(RtError::Overflow)
    }
}

/// `X = F⁻¹ Y` for a square `F` (`N × N`) by Gaussian elimination with
/// partial (row) pivoting, `O(N³ + N²M)`; meant for the small sizes of an
/// observer gain (`N ≤ 4`, the loops have constant bounds and unroll).
/// [`RtError::Singular`] when a pivot satisfies `|u_kk| ≤ N ε max|Fᵢⱼ|`
/// (or `F = 0`), [`RtError::NonFinite`] for a non-finite entry of `F` or
/// `Y`, [`RtError::Overflow`] when `X` is not finite.
pub fn solve<R: Real, const N: usize, const M: usize>(
    f: &Mat<R, N, N>,
    y: &Mat<R, N, M>,
) -> Result<Mat<R, N, M>, RtError> {
    if !(f.iter().all(|r| all_finite(r)) && y.iter().all(|r| all_finite(r))) {
        return Err(RtError::NonFinite);
    }
    let mut a = *f;
    let mut x = *y;
    let mut scale = R::ZERO;
    for row in &a {
        for &v in row {
            if v.abs() > scale {
                scale = v.abs();
            }
        }
    }
    let tol = R::from_f64(N as f64) * R::EPSILON * scale;
    // Entries are finite here, so the comparisons below see no NaN.
    if scale <= R::ZERO {
        return Err(RtError::Singular);
    }
    // The pivots' reciprocals, kept for the back substitution (the same
    // numbers it would recompute: `a[k][k]` does not change after step k).
    let mut invs = [R::ZERO; N];
    for k in 0..N {
        let mut p = k;
        for i in k + 1..N {
            if a[i][k].abs() > a[p][k].abs() {
                p = i;
            }
        }
        if a[p][k].abs() <= tol {
            return Err(RtError::Singular);
        }
        a.swap(k, p);
        x.swap(k, p);
        let inv = R::ONE / a[k][k];
        invs[k] = inv;
        for i in k + 1..N {
            let m = a[i][k] * inv;
            for j in k..N {
                let t = a[k][j];
                a[i][j] -= m * t;
            }
            for j in 0..M {
                let t = x[k][j];
                x[i][j] -= m * t;
            }
        }
    }
    for k in (0..N).rev() {
        let inv = invs[k];
        for j in 0..M {
            let mut s = x[k][j];
            for i in k + 1..N {
                s -= a[k][i] * x[i][j];
            }
            x[k][j] = s * inv;
        }
    }
    if x.iter().all(|r| all_finite(r)) {
        Ok(x)
    } else {
        Err(RtError::Overflow)
    }
}

/// `L(η) = F(η)⁻¹ L̂(η)` with `F(η) = Σ ηᵢ Fᵢ`, `L̂(η) = Σ ηᵢ L̂ᵢ` (`F` is
/// `NX × NX`, `L̂` is `NX × NY`); errors as [`solve`], and
/// [`RtError::NonFinite`] for a non-finite `η`.
pub fn slack_gain<R: Real, const NV: usize, const NX: usize, const NY: usize>(
    f: &[Mat<R, NX, NX>; NV],
    l_hat: &[Mat<R, NX, NY>; NV],
    eta: &[R; NV],
) -> Result<Mat<R, NX, NY>, RtError> {
    if !all_finite(eta) {
        return Err(RtError::NonFinite);
    }
    solve(&blend(f, eta), &blend(l_hat, eta))
}
