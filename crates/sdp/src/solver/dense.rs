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

/// Blocks from this size on take the bisection of [`min_eigenvalue`];
/// smaller ones every eigenvalue by faer's eigensolver.  Below it the QR
/// stage costs little, and the degenerate small-block problems (SDPLIB
/// hinf) follow a different path of iterates with the bisection's last
/// digits: hinf7 then ends in a numerical error, hinf9 takes 41
/// iterations instead of 29 (measured with every size bisected).
pub const BISECTION_MIN_DIM: usize = 32;

/// Smallest eigenvalue of the symmetric matrix `X` (its lower triangle).
///
/// The Householder tridiagonalisation of faer (the first stage of its
/// symmetric eigensolver, `4n³/3` flops), then bisection on the Sturm
/// sequence of the tridiagonal matrix `T` for its smallest eigenvalue alone
/// (`O(n)` per halving), instead of every eigenvalue by the implicit QR
/// iteration, which was a sixth of the time of a solve with one large block
/// (SDPLIB mcp100); for blocks of at least [`BISECTION_MIN_DIM`] rows.
/// Bisection runs to the value's own precision (the bracket below
/// `2ε|λ|`, at most 200 halvings).  `None` for a non-finite entry.
pub fn min_eigenvalue(x: MatRef<'_, f64>) -> Option<f64> {
    let n = x.nrows();
    if n < BISECTION_MIN_DIM {
        let ev = x.self_adjoint_eigenvalues(Side::Lower).ok()?;
        return ev.first().copied();
    }
    let (d, e) = tridiagonal(x)?;
    Some(smallest_tridiagonal_eigenvalue(&d, &e))
}

/// The diagonal `d` and subdiagonal `e` of the Householder tridiagonal form
/// of the symmetric `X` (lower triangle), `None` for a non-finite entry.
fn tridiagonal(x: MatRef<'_, f64>) -> Option<(Vec<f64>, Vec<f64>)> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd::tridiag;
    let n = x.nrows();
    for j in 0..n {
        for i in j..n {
            if !x[(i, j)].is_finite() {
                return None;
            }
        }
    }
    let mut a = Mat::<f64>::zeros(n, n);
    a.copy_from_triangular_lower(x);
    let bs = faer::linalg::qr::no_pivoting::factor::recommended_block_size::<f64>(n, n);
    let mut h = Mat::<f64>::zeros(bs, n - 1);
    let mut mem = MemBuffer::new(tridiag::tridiag_in_place_scratch::<f64>(
        n,
        Par::Seq,
        Default::default(),
    ));
    tridiag::tridiag_in_place(
        a.as_mut(),
        h.as_mut(),
        Par::Seq,
        MemStack::new(&mut mem),
        Default::default(),
    );
    let d: Vec<f64> = (0..n).map(|i| a[(i, i)]).collect();
    let e: Vec<f64> = (0..n - 1).map(|i| a[(i + 1, i)]).collect();
    (d.iter().chain(&e).all(|v| v.is_finite())).then_some((d, e))
}

/// The number of eigenvalues of the symmetric tridiagonal `(d, e)` below
/// `sigma` (the negative pivots of the `LDLᵀ` of `T − σI`, Sturm).
fn eigenvalues_below(d: &[f64], e: &[f64], sigma: f64, pivmin: f64) -> usize {
    let mut count = 0;
    let mut q = d[0] - sigma;
    for i in 0..d.len() {
        if i > 0 {
            q = d[i] - sigma - e[i - 1] * e[i - 1] / q;
        }
        if q.abs() < pivmin {
            q = -pivmin;
        }
        if q < 0.0 {
            count += 1;
        }
    }
    count
}

/// The smallest eigenvalue of the symmetric tridiagonal matrix with
/// diagonal `d` and subdiagonal `e`, by bisection inside its Gershgorin
/// interval.
fn smallest_tridiagonal_eigenvalue(d: &[f64], e: &[f64]) -> f64 {
    let n = d.len();
    let off = |i: usize| {
        (if i > 0 { e[i - 1].abs() } else { 0.0 }) + (if i + 1 < n { e[i].abs() } else { 0.0 })
    };
    let mut lo = (0..n).map(|i| d[i] - off(i)).fold(f64::INFINITY, f64::min);
    // λmin ≤ every diagonal entry (a Rayleigh quotient).
    let mut hi = d.iter().copied().fold(f64::INFINITY, f64::min);
    let norm = (0..n).map(|i| d[i].abs() + off(i)).fold(0.0, f64::max);
    if norm == 0.0 {
        return 0.0;
    }
    let pivmin = f64::MIN_POSITIVE.max(f64::EPSILON * f64::EPSILON * norm);
    // To the value's own precision (a step length needs λmin relative to
    // itself when it is small against ‖T‖), at most 200 halvings.
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi || hi - lo <= 2.0 * f64::EPSILON * lo.abs().max(hi.abs()) {
            break;
        }
        if eigenvalues_below(d, e, mid, pivmin) >= 1 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic stream in [−1, 1) (SplitMix64).
    fn stream(seed: u64) -> impl FnMut() -> f64 {
        let mut z = seed;
        move || {
            z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut x = z;
            x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            x ^= x >> 31;
            (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    fn full_min(x: &Mat<f64>) -> f64 {
        x.as_ref().self_adjoint_eigenvalues(Side::Lower).unwrap()[0]
    }

    #[test]
    fn smallest_eigenvalue_matches_the_full_eigensolver() {
        // Second algorithm: faer's symmetric eigensolver (implicit QR),
        // on random, rank-deficient, clustered and scaled matrices.
        let mut r = stream(7);
        for n in [1usize, 2, 3, 4, 5, 8, 13, 30, 61, 100] {
            for kind in 0..5 {
                let g = Mat::from_fn(n, n, |_, _| r());
                let mut x = match kind {
                    0 => Mat::from_fn(n, n, |i, j| g[(i, j)] + g[(j, i)]),
                    // G Gᵀ of rank ⌈n/2⌉: λmin = 0.
                    1 => {
                        let k = n.div_ceil(2);
                        let h = Mat::from_fn(n, k, |i, j| g[(i, j)]);
                        mul(h.as_ref(), h.as_ref().transpose())
                    }
                    // Clustered: I + 1e-9 (G + Gᵀ).
                    2 => Mat::from_fn(n, n, |i, j| {
                        f64::from(u8::from(i == j)) + 1e-9 * (g[(i, j)] + g[(j, i)])
                    }),
                    // Badly scaled: D (G + Gᵀ) D with D spanning 1e-4 … 1e4.
                    3 => {
                        let s = |i: usize| 10f64.powf(-4.0 + 8.0 * i as f64 / n.max(2) as f64);
                        Mat::from_fn(n, n, |i, j| s(i) * (g[(i, j)] + g[(j, i)]) * s(j))
                    }
                    // Diagonal.
                    _ => Mat::from_fn(n, n, |i, j| if i == j { g[(i, i)] } else { 0.0 }),
                };
                symmetrise(&mut x);
                let norm = (0..n)
                    .map(|i| (0..n).map(|j| x[(i, j)].abs()).sum::<f64>())
                    .fold(0.0, f64::max);
                let (d, e) = if n > 1 {
                    tridiagonal(x.as_ref()).unwrap()
                } else {
                    (vec![x[(0, 0)]], vec![])
                };
                let bisected = smallest_tridiagonal_eigenvalue(&d, &e);
                let (got, want) = (min_eigenvalue(x.as_ref()).unwrap(), full_min(&x));
                assert!(
                    (bisected - want).abs() <= 1e-13 * norm.max(1e-300) + 1e-300,
                    "n {n} kind {kind}: bisection {bisected:e} vs {want:e}"
                );
                assert!(
                    (got - want).abs() <= 1e-13 * norm.max(1e-300) + 1e-300,
                    "n {n} kind {kind}: {got:e} vs {want:e} (‖X‖₁ {norm:e})"
                );
            }
        }
        assert_eq!(min_eigenvalue(Mat::<f64>::zeros(5, 5).as_ref()), Some(0.0));
        let mut bad = Mat::<f64>::identity(4, 4);
        bad[(2, 1)] = f64::NAN;
        assert_eq!(min_eigenvalue(bad.as_ref()), None);
    }
}
