//! Small dense kernels on column-major `faer::Mat<f64>` used by the solver.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par, Side};

/// `C = A · B`.
pub fn mul(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut c = Mat::zeros(a.nrows(), b.ncols());
    matmul(c.as_mut(), Accum::Replace, a, b, 1.0, Par::Seq);
    c
}

/// `Aᵀ · X · A` for symmetric `X`, symmetrised to remove rounding asymmetry.
pub fn congruence_t(a: MatRef<'_, f64>, x: MatRef<'_, f64>) -> Mat<f64> {
    let xa = mul(x, a);
    let mut out = mul(a.transpose(), xa.as_ref());
    symmetrise(&mut out);
    out
}

/// `A · X · Aᵀ` for symmetric `X`, symmetrised.
pub fn congruence(a: MatRef<'_, f64>, x: MatRef<'_, f64>) -> Mat<f64> {
    congruence_t(a.transpose(), x)
}

/// Replaces `X` by `(X + Xᵀ)/2`.
pub fn symmetrise(x: &mut Mat<f64>) {
    let n = x.nrows();
    for j in 0..n {
        for i in 0..j {
            let v = 0.5 * (x[(i, j)] + x[(j, i)]);
            x[(i, j)] = v;
            x[(j, i)] = v;
        }
    }
}

/// Lower Cholesky factor `L` with `X = L Lᵀ`, or `None` if `X` is not
/// numerically positive definite.
pub fn cholesky(x: MatRef<'_, f64>) -> Option<Mat<f64>> {
    x.llt(Side::Lower).ok().map(|f| f.L().to_owned())
}

/// Smallest eigenvalue of the symmetric matrix `X`.
pub fn min_eigenvalue(x: MatRef<'_, f64>) -> Option<f64> {
    let ev = x.self_adjoint_eigenvalues(Side::Lower).ok()?;
    ev.first().copied()
}

/// ⟨A, B⟩ = tr(Aᵀ B).
pub fn inner(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> f64 {
    let mut acc = 0.0;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            acc += a[(i, j)] * b[(i, j)];
        }
    }
    acc
}

/// Jordan product `(A B + B A) / 2` of symmetric matrices.
pub fn jordan(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let ab = mul(a, b);
    let n = a.nrows();
    Mat::from_fn(n, n, |i, j| 0.5 * (ab[(i, j)] + ab[(j, i)]))
}
