//! Affine matrix expressions in the decision variables.
//!
//! An [`Expr`] of shape `r × c` is the affine map
//!
//! ```text
//!     X(x) = C + Σₖ xₖ Mₖ,      C, Mₖ ∈ ℝ^{r×c},
//! ```
//!
//! where `x ∈ ℝᵐ` stacks every scalar decision variable of one
//! [`crate::Problem`], `C` is dense and each `Mₖ` is sparse (only the `xₖ`
//! that actually occur are stored).  Every operation of this module maps
//! affine expressions to affine expressions exactly:
//!
//! | operation | constant | coefficients |
//! |---|---|---|
//! | `A · X · B` (constants `A`, `B`) | `A C B` | `A Mₖ B` |
//! | `Xᵀ` | `Cᵀ` | `Mₖᵀ` |
//! | `X + Y`, `X − Y`, `α X` | termwise | termwise |
//! | `He(X) = X + Xᵀ` | `C + Cᵀ` | `Mₖ + Mₖᵀ` |
//! | `s · M` (`s` a 1 × 1 expression, `M` constant) | `c M` | `mₖ M` |
//! | `A ⊗ X`, `X ⊗ B` | `A ⊗ C`, `C ⊗ B` | `A ⊗ Mₖ`, `Mₖ ⊗ B` |
//!
//! A product of two expressions is accepted only when one factor is
//! constant (the result would not be affine otherwise).  Following MATLAB, a
//! 1 × 1 factor times a matrix is a scalar multiple.
//!
//! Shape errors do not panic: the result of a failing operation is a
//! *poisoned* expression that carries the [`LmiError`] (naming the operation
//! and both shapes) to the constraint or objective that uses it.

use crate::error::LmiError;
use crate::sparse::{sparse_of_dense, Pattern, Sparse};
use faer::{Mat, MatRef};

/// An affine matrix expression `C + Σₖ xₖ Mₖ` (see the module documentation),
/// or the error that arose while building it.
#[derive(Clone, Debug)]
pub struct Expr {
    pub(crate) inner: Result<Affine, LmiError>,
}

/// The valid form of an [`Expr`].
#[derive(Clone, Debug)]
pub(crate) struct Affine {
    /// Identifier of the problem whose variables occur (`None` for constants).
    pub owner: Option<u64>,
    pub constant: Mat<f64>,
    /// `(k, Mₖ)` sorted by `k`, every `Mₖ` nonzero and of the shape of `constant`.
    pub terms: Vec<(usize, Sparse)>,
}

fn joint_owner(a: Option<u64>, b: Option<u64>, op: &str) -> Result<Option<u64>, LmiError> {
    match (a, b) {
        (Some(p), Some(q)) if p != q => Err(LmiError::ForeignVariables { op: op.to_string() }),
        (Some(p), _) | (_, Some(p)) => Ok(Some(p)),
        (None, None) => Ok(None),
    }
}

impl Affine {
    pub fn shape(&self) -> (usize, usize) {
        (self.constant.nrows(), self.constant.ncols())
    }

    pub fn constant_only(constant: Mat<f64>) -> Affine {
        Affine {
            owner: None,
            constant,
            terms: Vec::new(),
        }
    }

    fn map_terms(&self, constant: Mat<f64>, f: impl Fn(&Sparse) -> Sparse) -> Affine {
        let terms = self
            .terms
            .iter()
            .map(|(k, m)| (*k, f(m)))
            .filter(|(_, m)| !m.is_empty())
            .collect();
        Affine {
            owner: self.owner,
            constant,
            terms,
        }
    }

    /// `self + alpha · other`.
    pub fn add_scaled(&self, other: &Affine, alpha: f64, op: &str) -> Result<Affine, LmiError> {
        if self.shape() != other.shape() {
            return Err(LmiError::mismatch(op, self.shape(), other.shape()));
        }
        let owner = joint_owner(self.owner, other.owner, op)?;
        let constant = &self.constant + faer::Scale(alpha) * &other.constant;
        let (a, b) = (&self.terms, &other.terms);
        let mut terms = Vec::with_capacity(a.len() + b.len());
        let (mut p, mut q) = (0, 0);
        while p < a.len() || q < b.len() {
            if q >= b.len() || (p < a.len() && a[p].0 < b[q].0) {
                terms.push(a[p].clone());
                p += 1;
            } else if p >= a.len() || b[q].0 < a[p].0 {
                terms.push((b[q].0, b[q].1.scaled(alpha)));
                q += 1;
            } else {
                let m = a[p].1.add_scaled(&b[q].1, alpha);
                if !m.is_empty() {
                    terms.push((a[p].0, m));
                }
                p += 1;
                q += 1;
            }
        }
        terms.retain(|(_, m)| !m.is_empty());
        Ok(Affine {
            owner,
            constant,
            terms,
        })
    }

    pub fn scaled(&self, alpha: f64) -> Affine {
        self.map_terms(faer::Scale(alpha) * &self.constant, |m| m.scaled(alpha))
    }

    pub fn transpose(&self) -> Affine {
        self.map_terms(self.constant.transpose().to_owned(), Sparse::transpose)
    }

    /// `A · self` (matrix product; `A` must have `self.rows` columns).
    fn left_mul_matrix(&self, a: MatRef<'_, f64>) -> Affine {
        let pattern = Pattern::of(a);
        let rows = a.nrows();
        self.map_terms(a * &self.constant, |m| m.left_mul(&pattern, rows))
    }

    /// `self · B` (matrix product; `B` must have `self.cols` rows).
    fn right_mul_matrix(&self, b: MatRef<'_, f64>) -> Affine {
        let pattern = Pattern::of(b);
        let cols = b.ncols();
        self.map_terms(&self.constant * b, |m| m.right_mul(&pattern, cols))
    }

    /// `s · M` for a 1 × 1 `self = s` and constant `M`.
    fn scalar_times_matrix(&self, m: MatRef<'_, f64>) -> Affine {
        let c = self.constant[(0, 0)];
        let pattern = sparse_of_dense(m);
        let constant = Mat::from_fn(m.nrows(), m.ncols(), |i, j| c * m[(i, j)]);
        self.map_terms(constant, |s| pattern.scaled(s.get(0, 0)))
    }

    /// `A · self` with the 1 × 1 rule.
    pub fn left_mul(&self, a: MatRef<'_, f64>, op: &str) -> Result<Affine, LmiError> {
        let (r, _) = self.shape();
        if a.ncols() == r {
            Ok(self.left_mul_matrix(a))
        } else if self.shape() == (1, 1) {
            Ok(self.scalar_times_matrix(a))
        } else if a.nrows() == 1 && a.ncols() == 1 {
            Ok(self.scaled(a[(0, 0)]))
        } else {
            Err(LmiError::mismatch(op, (a.nrows(), a.ncols()), self.shape()))
        }
    }

    /// `self · B` with the 1 × 1 rule.
    pub fn right_mul(&self, b: MatRef<'_, f64>, op: &str) -> Result<Affine, LmiError> {
        let (_, c) = self.shape();
        if b.nrows() == c {
            Ok(self.right_mul_matrix(b))
        } else if self.shape() == (1, 1) {
            Ok(self.scalar_times_matrix(b))
        } else if b.nrows() == 1 && b.ncols() == 1 {
            Ok(self.scaled(b[(0, 0)]))
        } else {
            Err(LmiError::mismatch(op, self.shape(), (b.nrows(), b.ncols())))
        }
    }

    /// `A ⊗ self`.
    fn kron_left(&self, a: MatRef<'_, f64>) -> Affine {
        let (p, q) = self.shape();
        let pa = sparse_of_dense(a);
        let constant = Mat::from_fn(a.nrows() * p, a.ncols() * q, |i, j| {
            a[(i / p, j / q)] * self.constant[(i % p, j % q)]
        });
        self.map_terms(constant, |m| {
            let mut t = Vec::with_capacity(pa.entries.len() * m.entries.len());
            for &(ai, aj, av) in &pa.entries {
                for &(mi, mj, mv) in &m.entries {
                    t.push((ai * p + mi, aj * q + mj, av * mv));
                }
            }
            Sparse::from_triplets(a.nrows() * p, a.ncols() * q, t)
        })
    }

    /// `self ⊗ B`.
    fn kron_right(&self, b: MatRef<'_, f64>) -> Affine {
        let (p, q) = (b.nrows(), b.ncols());
        let (r, c) = self.shape();
        let pb = sparse_of_dense(b);
        let constant = Mat::from_fn(r * p, c * q, |i, j| {
            self.constant[(i / p, j / q)] * b[(i % p, j % q)]
        });
        self.map_terms(constant, |m| {
            let mut t = Vec::with_capacity(pb.entries.len() * m.entries.len());
            for &(mi, mj, mv) in &m.entries {
                for &(bi, bj, bv) in &pb.entries {
                    t.push((mi * p + bi, mj * q + bj, mv * bv));
                }
            }
            Sparse::from_triplets(r * p, c * q, t)
        })
    }

    /// `X(x)` for the full decision vector `x`.
    pub fn evaluate(&self, x: &[f64]) -> Mat<f64> {
        let mut v = self.constant.clone();
        for (k, m) in &self.terms {
            m.add_to_dense(&mut v, x[*k]);
        }
        v
    }
}

impl Expr {
    pub(crate) fn ok(a: Affine) -> Expr {
        Expr { inner: Ok(a) }
    }

    pub(crate) fn poisoned(e: LmiError) -> Expr {
        Expr { inner: Err(e) }
    }

    pub(crate) fn affine(&self) -> Result<&Affine, LmiError> {
        self.inner.as_ref().map_err(Clone::clone)
    }

    fn unary(&self, f: impl FnOnce(&Affine) -> Result<Affine, LmiError>) -> Expr {
        match &self.inner {
            Ok(a) => Expr { inner: f(a) },
            Err(e) => Expr::poisoned(e.clone()),
        }
    }

    fn binary(
        &self,
        other: &Expr,
        f: impl FnOnce(&Affine, &Affine) -> Result<Affine, LmiError>,
    ) -> Expr {
        match (&self.inner, &other.inner) {
            (Ok(a), Ok(b)) => Expr { inner: f(a, b) },
            (Err(e), _) | (_, Err(e)) => Expr::poisoned(e.clone()),
        }
    }

    /// The constant matrix `M` (checked for finite entries).
    pub fn constant(m: &Mat<f64>) -> Expr {
        Expr::from(m.as_ref())
    }

    /// The `n × n` identity.
    pub fn identity(n: usize) -> Expr {
        Expr::ok(Affine::constant_only(Mat::identity(n, n)))
    }

    /// The `rows × cols` zero matrix.
    pub fn zeros(rows: usize, cols: usize) -> Expr {
        Expr::ok(Affine::constant_only(Mat::zeros(rows, cols)))
    }

    /// The 1 × 1 constant `v`.
    pub fn scalar(v: f64) -> Expr {
        Expr::from(v)
    }

    /// Shape `(rows, cols)`, or the error carried by a poisoned expression.
    pub fn shape(&self) -> Result<(usize, usize), LmiError> {
        self.affine().map(Affine::shape)
    }

    /// The error carried by a poisoned expression.
    pub fn error(&self) -> Option<&LmiError> {
        self.inner.as_ref().err()
    }

    /// True when no decision variable occurs.
    pub fn is_constant(&self) -> bool {
        matches!(&self.inner, Ok(a) if a.terms.is_empty())
    }

    /// Number of nonzero coefficients Σₖ nnz(Mₖ) (a measure of compile cost).
    pub fn nnz(&self) -> usize {
        match &self.inner {
            Ok(a) => a.terms.iter().map(|(_, m)| m.entries.len()).sum(),
            Err(_) => 0,
        }
    }

    /// `Xᵀ`.
    pub fn transpose(&self) -> Expr {
        self.unary(|a| Ok(a.transpose()))
    }

    /// `He(X) = X + Xᵀ` (the book's `sym(X)`); `X` must be square.
    pub fn he(&self) -> Expr {
        self.unary(|a| {
            let (r, c) = a.shape();
            if r != c {
                return Err(LmiError::BadShape {
                    op: "He(X) = X + Xᵀ".into(),
                    expected: "square",
                    shape: (r, c),
                });
            }
            a.add_scaled(&a.transpose(), 1.0, "He(X)")
        })
    }

    /// `tr(X)` as a 1 × 1 expression; `X` must be square.
    pub fn trace(&self) -> Expr {
        self.unary(|a| {
            let (r, c) = a.shape();
            if r != c {
                return Err(LmiError::BadShape {
                    op: "trace".into(),
                    expected: "square",
                    shape: (r, c),
                });
            }
            let t: f64 = (0..r).map(|i| a.constant[(i, i)]).sum();
            let terms = a
                .terms
                .iter()
                .map(|(k, m)| (*k, Sparse::from_triplets(1, 1, vec![(0, 0, m.trace())])))
                .filter(|(_, m)| !m.is_empty())
                .collect();
            Ok(Affine {
                owner: a.owner,
                constant: Mat::from_fn(1, 1, |_, _| t),
                terms,
            })
        })
    }

    /// `α X`.
    pub fn scale(&self, alpha: f64) -> Expr {
        self.unary(|a| Ok(a.scaled(alpha)))
    }

    /// `A · X` (or `x · A` when `X` is 1 × 1 and the shapes do not chain).
    pub fn left_mul(&self, a: &Mat<f64>) -> Expr {
        self.unary(|x| x.left_mul(a.as_ref(), "A · X"))
    }

    /// `X · B` (or `x · B` when `X` is 1 × 1 and the shapes do not chain).
    pub fn right_mul(&self, b: &Mat<f64>) -> Expr {
        self.unary(|x| x.right_mul(b.as_ref(), "X · B"))
    }

    /// `A · X · B` for constants `A`, `B`; for a symmetric `X = Σ xᵢⱼ Eᵢⱼ`
    /// each coefficient is `aᵢbⱼᵀ + aⱼbᵢᵀ`, formed from the nonzeros only.
    pub fn sandwich(&self, a: &Mat<f64>, b: &Mat<f64>) -> Expr {
        self.unary(|x| {
            x.left_mul(a.as_ref(), "A · X · B")?
                .right_mul(b.as_ref(), "A · X · B")
        })
    }

    /// `Aᵀ · X · A`, the congruence of `X` by `A`.
    pub fn congruence(&self, a: &Mat<f64>) -> Expr {
        self.sandwich(&a.transpose().to_owned(), a)
    }

    /// `s · M` for a 1 × 1 expression `s` (e.g. `γ·I`).
    pub fn times(&self, m: &Mat<f64>) -> Expr {
        self.unary(|s| {
            if s.shape() != (1, 1) {
                return Err(LmiError::BadShape {
                    op: "s · M".into(),
                    expected: "1×1 (scalar)",
                    shape: s.shape(),
                });
            }
            Ok(s.scalar_times_matrix(m.as_ref()))
        })
    }

    /// Kronecker product `A ⊗ X` with a constant `A`.
    pub fn kron_left(&self, a: &Mat<f64>) -> Expr {
        self.unary(|x| Ok(x.kron_left(a.as_ref())))
    }

    /// Kronecker product `X ⊗ B` with a constant `B`.
    pub fn kron_right(&self, b: &Mat<f64>) -> Expr {
        self.unary(|x| Ok(x.kron_right(b.as_ref())))
    }

    /// `X · Y`, where at least one factor is constant.
    pub fn mul(&self, other: &Expr) -> Expr {
        self.binary(other, |x, y| {
            if y.terms.is_empty() {
                x.right_mul(y.constant.as_ref(), "X · Y")
            } else if x.terms.is_empty() {
                y.left_mul(x.constant.as_ref(), "X · Y")
            } else {
                Err(LmiError::NotAffine {
                    op: "X · Y".into()
                })
            }
        })
    }

    /// `X + Y`.
    pub fn add(&self, other: &Expr) -> Expr {
        self.binary(other, |x, y| x.add_scaled(y, 1.0, "X + Y"))
    }

    /// `X − Y`.
    pub fn sub(&self, other: &Expr) -> Expr {
        self.binary(other, |x, y| x.add_scaled(y, -1.0, "X − Y"))
    }

    /// `X(x)` at the decision vector `x` of the owning problem
    /// (`x.len()` = [`crate::Problem::num_scalars`]).
    pub fn evaluate(&self, x: &[f64]) -> Result<Mat<f64>, LmiError> {
        let a = self.affine()?;
        if let Some((k, _)) = a.terms.last() {
            if *k >= x.len() {
                return Err(LmiError::mismatch(
                    "evaluate: decision vector",
                    (k + 1, 1),
                    (x.len(), 1),
                ));
            }
        }
        Ok(a.evaluate(x))
    }
}

impl From<MatRef<'_, f64>> for Expr {
    fn from(m: MatRef<'_, f64>) -> Expr {
        for j in 0..m.ncols() {
            for i in 0..m.nrows() {
                if !m[(i, j)].is_finite() {
                    return Expr::poisoned(LmiError::NonFinite {
                        what: "constant matrix".into(),
                        row: i,
                        col: j,
                        value: m[(i, j)],
                    });
                }
            }
        }
        Expr::ok(Affine::constant_only(m.to_owned()))
    }
}

impl From<&Mat<f64>> for Expr {
    fn from(m: &Mat<f64>) -> Expr {
        Expr::from(m.as_ref())
    }
}

impl From<Mat<f64>> for Expr {
    fn from(m: Mat<f64>) -> Expr {
        Expr::from(m.as_ref())
    }
}

impl From<&Expr> for Expr {
    fn from(e: &Expr) -> Expr {
        e.clone()
    }
}

impl From<f64> for Expr {
    fn from(v: f64) -> Expr {
        Expr::from(Mat::from_fn(1, 1, |_, _| v).as_ref())
    }
}

/// `He(X) = X + Xᵀ`.
pub fn he(x: &Expr) -> Expr {
    x.he()
}

macro_rules! expr_binop {
    ($tr:ident, $method:ident, $call:ident) => {
        impl std::ops::$tr<&Expr> for &Expr {
            type Output = Expr;
            fn $method(self, rhs: &Expr) -> Expr {
                Expr::$call(self, rhs)
            }
        }
        impl std::ops::$tr<Expr> for &Expr {
            type Output = Expr;
            fn $method(self, rhs: Expr) -> Expr {
                Expr::$call(self, &rhs)
            }
        }
        impl std::ops::$tr<&Expr> for Expr {
            type Output = Expr;
            fn $method(self, rhs: &Expr) -> Expr {
                Expr::$call(&self, rhs)
            }
        }
        impl std::ops::$tr<Expr> for Expr {
            type Output = Expr;
            fn $method(self, rhs: Expr) -> Expr {
                Expr::$call(&self, &rhs)
            }
        }
    };
}

expr_binop!(Add, add, add);
expr_binop!(Sub, sub, sub);
expr_binop!(Mul, mul, mul);

impl std::ops::Neg for &Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        self.scale(-1.0)
    }
}

impl std::ops::Neg for Expr {
    type Output = Expr;
    fn neg(self) -> Expr {
        self.scale(-1.0)
    }
}

macro_rules! scalar_ops {
    ($lhs:ty) => {
        impl std::ops::Mul<$lhs> for f64 {
            type Output = Expr;
            fn mul(self, rhs: $lhs) -> Expr {
                rhs.scale(self)
            }
        }
        impl std::ops::Mul<f64> for $lhs {
            type Output = Expr;
            fn mul(self, rhs: f64) -> Expr {
                self.scale(rhs)
            }
        }
        impl std::ops::Mul<&Mat<f64>> for $lhs {
            type Output = Expr;
            fn mul(self, rhs: &Mat<f64>) -> Expr {
                self.right_mul(rhs)
            }
        }
        impl std::ops::Mul<$lhs> for &Mat<f64> {
            type Output = Expr;
            fn mul(self, rhs: $lhs) -> Expr {
                rhs.left_mul(self)
            }
        }
    };
}

scalar_ops!(&Expr);
scalar_ops!(Expr);
