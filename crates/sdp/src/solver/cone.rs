//! The two cones of a block-diagonal SDP — dense PSD blocks and diagonal
//! (nonnegative orthant) blocks — behind one type, with the Nesterov–Todd
//! scaling the path-following method needs.
//!
//! For a PSD block with primal slack `S ≻ 0` and dual `Y ≻ 0` the NT scaling
//! point `W` satisfies `W Y W = S`.  It is computed through Cholesky factors
//! `S = L₁L₁ᵀ`, `Y = L₂L₂ᵀ` and the SVD `L₂ᵀL₁ = U Λ Vᵀ` (Todd, Toh & Tütüncü
//! 1998): with `R = L₁ V Λ^{-1/2}` one has `W = R Rᵀ`, `R⁻¹ = Λ^{-1/2} Uᵀ L₂ᵀ`
//! and the scaled point `R⁻¹ S R⁻ᵀ = Rᵀ Y R = Λ` is diagonal.
//! For a diagonal block everything is elementwise: `w = √(s/y)`, `λ = √(sy)`.

use super::dense;
use crate::problem::SparseSym;
use faer::Mat;

/// The value of one block of a block-diagonal symmetric matrix.
#[derive(Clone, Debug)]
pub enum BlockMat {
    Psd(Mat<f64>),
    Diag(Vec<f64>),
}

impl BlockMat {
    pub fn zeros_like(&self) -> BlockMat {
        match self {
            BlockMat::Psd(m) => BlockMat::Psd(Mat::zeros(m.nrows(), m.ncols())),
            BlockMat::Diag(d) => BlockMat::Diag(vec![0.0; d.len()]),
        }
    }

    pub fn identity_psd(n: usize) -> BlockMat {
        BlockMat::Psd(Mat::identity(n, n))
    }

    pub fn identity_diag(n: usize) -> BlockMat {
        BlockMat::Diag(vec![1.0; n])
    }

    /// `self += alpha · F` for a sparse symmetric `F`.
    pub fn add_sparse(&mut self, alpha: f64, f: &SparseSym) {
        match self {
            BlockMat::Psd(m) => {
                for &(i, j, v) in &f.entries {
                    m[(i, j)] += alpha * v;
                    if i != j {
                        m[(j, i)] += alpha * v;
                    }
                }
            }
            BlockMat::Diag(d) => {
                for &(i, _, v) in &f.entries {
                    d[i] += alpha * v;
                }
            }
        }
    }

    /// ⟨F, self⟩ for a sparse symmetric `F`.
    #[inline]
    pub fn inner_sparse(&self, f: &SparseSym) -> f64 {
        match self {
            BlockMat::Psd(m) => f.inner_with(|i, j| m[(i, j)]),
            BlockMat::Diag(d) => f.entries.iter().map(|&(i, _, v)| v * d[i]).sum(),
        }
    }

    /// `self ← a·self + b·other`.
    pub fn axpby(&mut self, a: f64, b: f64, other: &BlockMat) {
        match (self, other) {
            (BlockMat::Psd(x), BlockMat::Psd(y)) => {
                for j in 0..x.ncols() {
                    for i in 0..x.nrows() {
                        x[(i, j)] = a * x[(i, j)] + b * y[(i, j)];
                    }
                }
            }
            (BlockMat::Diag(x), BlockMat::Diag(y)) => {
                for (xi, yi) in x.iter_mut().zip(y) {
                    *xi = a * *xi + b * yi;
                }
            }
            _ => unreachable!("block kinds always match"),
        }
    }

    /// `self ← a·self`.
    pub fn scale(&mut self, a: f64) {
        match self {
            BlockMat::Psd(x) => {
                for j in 0..x.ncols() {
                    x.col_as_slice_mut(j).iter_mut().for_each(|v| *v *= a);
                }
            }
            BlockMat::Diag(x) => x.iter_mut().for_each(|v| *v *= a),
        }
    }

    pub fn inner(&self, other: &BlockMat) -> f64 {
        match (self, other) {
            (BlockMat::Psd(x), BlockMat::Psd(y)) => dense::inner(x.as_ref(), y.as_ref()),
            (BlockMat::Diag(x), BlockMat::Diag(y)) => x.iter().zip(y).map(|(a, b)| a * b).sum(),
            _ => unreachable!("block kinds always match"),
        }
    }

    pub fn norm_sq(&self) -> f64 {
        self.inner(self)
    }

    /// Adds `alpha` to every diagonal entry.
    pub fn add_identity(&mut self, alpha: f64) {
        match self {
            BlockMat::Psd(m) => {
                for i in 0..m.nrows() {
                    m[(i, i)] += alpha;
                }
            }
            BlockMat::Diag(d) => d.iter_mut().for_each(|v| *v += alpha),
        }
    }
}

/// Nesterov–Todd scaling of one block at the current `(S, Y)`.
pub enum Scaling {
    Psd {
        /// `R` with `W = R Rᵀ`.
        r: Mat<f64>,
        /// `R⁻¹`.
        rinv: Mat<f64>,
        /// `W = R Rᵀ`.
        w: Mat<f64>,
        /// `G = W⁻¹ = R⁻ᵀ R⁻¹`, the operator of the Schur complement.
        g: Mat<f64>,
        /// Scaled point `Λ` (diagonal).
        lambda: Vec<f64>,
    },
    Diag {
        /// `w = √(s/y)`.
        w: Vec<f64>,
        lambda: Vec<f64>,
    },
}

impl Scaling {
    /// Computes the NT scaling at `(S, Y)`; `None` if either is not
    /// numerically positive definite.
    pub fn new(s: &BlockMat, y: &BlockMat) -> Option<Scaling> {
        match (s, y) {
            (BlockMat::Psd(s), BlockMat::Psd(y)) => {
                let l1 = dense::cholesky(s.as_ref())?;
                let l2 = dense::cholesky(y.as_ref())?;
                let t = dense::mul(l2.transpose(), l1.as_ref());
                let svd = t.svd().ok()?;
                let n = s.nrows();
                let lambda: Vec<f64> = (0..n).map(|i| svd.S()[i]).collect();
                if !lambda.iter().all(|&l| l.is_finite() && l > 0.0) {
                    return None;
                }
                let isq: Vec<f64> = lambda.iter().map(|l| 1.0 / l.sqrt()).collect();
                // R = L₁ V Λ^{-1/2}
                let mut v = svd.V().to_owned();
                for j in 0..n {
                    for i in 0..n {
                        v[(i, j)] *= isq[j];
                    }
                }
                let r = dense::mul(l1.as_ref(), v.as_ref());
                // R⁻¹ = Λ^{-1/2} Uᵀ L₂ᵀ
                let mut ut = svd.U().transpose().to_owned();
                for j in 0..n {
                    for i in 0..n {
                        ut[(i, j)] *= isq[i];
                    }
                }
                let rinv = dense::mul(ut.as_ref(), l2.transpose());
                let mut g = dense::mul(rinv.transpose(), rinv.as_ref());
                dense::symmetrise(&mut g);
                let mut w = dense::mul(r.as_ref(), r.transpose());
                dense::symmetrise(&mut w);
                Some(Scaling::Psd {
                    r,
                    rinv,
                    w,
                    g,
                    lambda,
                })
            }
            (BlockMat::Diag(s), BlockMat::Diag(y)) => {
                if !s.iter().chain(y.iter()).all(|&v| v.is_finite() && v > 0.0) {
                    return None;
                }
                let w = s.iter().zip(y).map(|(a, b)| (a / b).sqrt()).collect();
                let lambda = s.iter().zip(y).map(|(a, b)| (a * b).sqrt()).collect();
                Some(Scaling::Diag { w, lambda })
            }
            _ => unreachable!("block kinds always match"),
        }
    }

    pub fn lambda(&self) -> &[f64] {
        match self {
            Scaling::Psd { lambda, .. } | Scaling::Diag { lambda, .. } => lambda,
        }
    }

    /// `H⁻¹(X) = W⁻¹ X W⁻¹`.
    pub fn apply_inv(&self, x: &BlockMat) -> BlockMat {
        match (self, x) {
            (Scaling::Psd { g, .. }, BlockMat::Psd(x)) => {
                let gx = dense::mul(g.as_ref(), x.as_ref());
                let mut out = dense::mul(gx.as_ref(), g.as_ref());
                dense::symmetrise(&mut out);
                BlockMat::Psd(out)
            }
            (Scaling::Diag { w, .. }, BlockMat::Diag(x)) => {
                BlockMat::Diag(x.iter().zip(w).map(|(a, w)| a / (w * w)).collect())
            }
            _ => unreachable!("block kinds always match"),
        }
    }

    /// `H(X) = W X W`.
    pub fn apply(&self, x: &BlockMat) -> BlockMat {
        match (self, x) {
            (Scaling::Psd { w, .. }, BlockMat::Psd(x)) => {
                let wx = dense::mul(w.as_ref(), x.as_ref());
                let mut out = dense::mul(wx.as_ref(), w.as_ref());
                dense::symmetrise(&mut out);
                BlockMat::Psd(out)
            }
            (Scaling::Diag { w, .. }, BlockMat::Diag(x)) => {
                BlockMat::Diag(x.iter().zip(w).map(|(a, w)| a * w * w).collect())
            }
            _ => unreachable!("block kinds always match"),
        }
    }

    /// Scaled primal direction `R⁻¹ ΔS R⁻ᵀ`.
    pub fn scale_primal(&self, ds: &BlockMat) -> BlockMat {
        match (self, ds) {
            (Scaling::Psd { rinv, .. }, BlockMat::Psd(x)) => {
                BlockMat::Psd(dense::congruence(rinv.as_ref(), x.as_ref()))
            }
            (Scaling::Diag { w, .. }, BlockMat::Diag(x)) => {
                BlockMat::Diag(x.iter().zip(w).map(|(a, w)| a / w).collect())
            }
            _ => unreachable!("block kinds always match"),
        }
    }

    /// Scaled dual direction `Rᵀ ΔY R`.
    pub fn scale_dual(&self, dy: &BlockMat) -> BlockMat {
        match (self, dy) {
            (Scaling::Psd { r, .. }, BlockMat::Psd(x)) => {
                BlockMat::Psd(dense::congruence_t(r.as_ref(), x.as_ref()))
            }
            (Scaling::Diag { w, .. }, BlockMat::Diag(x)) => {
                BlockMat::Diag(x.iter().zip(w).map(|(a, w)| a * w).collect())
            }
            _ => unreachable!("block kinds always match"),
        }
    }

    /// Solves the linearised complementarity `Λ ∘ U = −D` for `U` and
    /// returns `R U Rᵀ`, the right-hand side `ξ` of `ΔS + W ΔY W = ξ`.
    pub fn complementarity_rhs(&self, d: &BlockMat) -> BlockMat {
        let lambda = self.lambda();
        match (self, d) {
            (Scaling::Psd { r, .. }, BlockMat::Psd(d)) => {
                let n = lambda.len();
                let u = Mat::from_fn(n, n, |i, j| -2.0 * d[(i, j)] / (lambda[i] + lambda[j]));
                BlockMat::Psd(dense::congruence(r.as_ref(), u.as_ref()))
            }
            (Scaling::Diag { w, .. }, BlockMat::Diag(d)) => BlockMat::Diag(
                d.iter()
                    .zip(lambda)
                    .zip(w)
                    .map(|((d, l), w)| -d / l * w)
                    .collect(),
            ),
            _ => unreachable!("block kinds always match"),
        }
    }

    /// Largest `α ≤ ∞` with `Λ + α·D̃ ⪰ 0` for a scaled direction `D̃`.
    pub fn max_step(&self, scaled_dir: &BlockMat) -> Option<f64> {
        let lambda = self.lambda();
        let e = match scaled_dir {
            BlockMat::Psd(d) => {
                let n = lambda.len();
                let isq: Vec<f64> = lambda.iter().map(|l| 1.0 / l.sqrt()).collect();
                let t = Mat::from_fn(n, n, |i, j| 0.5 * (d[(i, j)] + d[(j, i)]) * isq[i] * isq[j]);
                dense::min_eigenvalue(t.as_ref())?
            }
            BlockMat::Diag(d) => d
                .iter()
                .zip(lambda)
                .map(|(d, l)| d / l)
                .fold(f64::INFINITY, f64::min),
        };
        if !e.is_finite() {
            return None;
        }
        Some(if e < 0.0 { -1.0 / e } else { f64::INFINITY })
    }

    /// `Λ ∘ Λ` as a block.
    pub fn lambda_sq(&self) -> BlockMat {
        let l = self.lambda();
        match self {
            Scaling::Psd { .. } => {
                let n = l.len();
                BlockMat::Psd(Mat::from_fn(
                    n,
                    n,
                    |i, j| if i == j { l[i] * l[i] } else { 0.0 },
                ))
            }
            Scaling::Diag { .. } => BlockMat::Diag(l.iter().map(|v| v * v).collect()),
        }
    }
}

/// Jordan product of two blocks of the same kind.
pub fn jordan(a: &BlockMat, b: &BlockMat) -> BlockMat {
    match (a, b) {
        (BlockMat::Psd(a), BlockMat::Psd(b)) => {
            BlockMat::Psd(dense::jordan(a.as_ref(), b.as_ref()))
        }
        (BlockMat::Diag(a), BlockMat::Diag(b)) => {
            BlockMat::Diag(a.iter().zip(b).map(|(x, y)| x * y).collect())
        }
        _ => unreachable!("block kinds always match"),
    }
}
