//! The Finsler ("dilated") form of the generalised KYP lemma, affine in
//! `(A, B)`, and the operator that removes norm-bounded uncertainty from a
//! Finsler matrix (Lemma 3.1 = Lemma 4.1; `docs/theory/ch3.md`).

use faer::Mat;
use lpvev_lmi::{Entry, Expr, LmiError, Star};

use super::*;

/// The slack blocks and data of the Finsler form (docs/theory/ch3.md#finsler), for the
/// stacked vector `ζ = (ξ̇, ξ, z, w)` of sizes `(n, n, p, m)` and `D = 0`.
/// Absent blocks are zero.  The products with `A` and `B` are formed by
/// the caller because in a synthesis `A` contains the gain (e.g.
/// `X₂₁A = [Q₁Ā − L̂C, D₁Ā; …]` in Theorem 3.2).
#[derive(Clone, Debug)]
pub struct Finsler {
    /// The output matrix `C` (p × n), constant.
    pub c: Mat<f64>,
    /// `X₁₂` (n × p).
    pub x12: Option<Expr>,
    /// `X₂₁` (n × n).
    pub x21: Expr,
    /// `X₂₁A` (n × n).
    pub x21_a: Expr,
    /// `X₂₁B` (n × m).
    pub x21_b: Expr,
    /// `X₂₂` (n × p).
    pub x22: Option<Expr>,
    /// `X₃₂` (p × p).
    pub x32: Option<Expr>,
    /// `X₄₁` (m × n).
    pub x41: Option<Expr>,
    /// `X₄₁A` (m × n); required with `x41`.
    pub x41_a: Option<Expr>,
    /// `X₄₁B` (m × m); required with `x41`.
    pub x41_b: Option<Expr>,
    /// `X₄₂` (m × p).
    pub x42: Option<Expr>,
}

/// `𝓕 = Λ + He(X𝔅)` of docs/theory/ch3.md#finsler (4 × 4 blocks of sizes `n, n, p, m`),
/// to be imposed `≺ 0` (for a real band; a middle band returns the real
/// embedding, which then has the doubled size).  `level` is `γ²`
/// ([`Performance::Hinf`]) or `β²` (`Hminus`), 1 × 1.
///
/// | block | content |
/// |---|---|
/// | (1,1) | `ψ₁₁Q` |
/// | (1,2) | `P + ψ₁₂Q + X₁₂C − X₂₁ᵀ` |
/// | (1,3) | `−X₁₂` |
/// | (1,4) | `−X₄₁ᵀ` |
/// | (2,2) | `ψ₂₂Q + He(X₂₁A) + He(X₂₂C)` |
/// | (2,3) | `−X₂₂ + CᵀX₃₂ᵀ` |
/// | (2,4) | `X₂₁B + AᵀX₄₁ᵀ + CᵀX₄₂ᵀ` |
/// | (3,3) | `π_z I − He(X₃₂)` |
/// | (3,4) | `−X₄₂ᵀ` |
/// | (4,4) | `π_w·level·I + He(X₄₁B)` |
pub fn finsler_lmi(
    mult: &GkypMultipliers,
    f: &Finsler,
    perf: Performance,
    level: &Expr,
) -> Result<Expr, LmiError> {
    let (n, m) = f.x21_b.shape()?;
    let p = f.c.nrows();
    let (pz, pw) = perf.signs();
    let c = &f.c;
    let ct = c.transpose().to_owned();
    let opt = |x: &Option<Expr>, r: usize, k: usize| x.clone().unwrap_or_else(|| Expr::zeros(r, k));
    let x12 = opt(&f.x12, n, p);
    let x22 = opt(&f.x22, n, p);
    let x32 = opt(&f.x32, p, p);
    let x41 = opt(&f.x41, m, n);
    let x41_a = opt(&f.x41_a, m, n);
    let x41_b = opt(&f.x41_b, m, m);
    let x42 = opt(&f.x42, m, p);
    if f.x41.is_some() && (f.x41_a.is_none() || f.x41_b.is_none()) {
        return Err(LmiError::BlockStructure(
            "Finsler form: X₄₁ given without the products X₄₁A and X₄₁B".into(),
        ));
    }
    let (w_re, w_im) = multiplier_w(mult);
    // Upper-left 2n × 2n of Λ comes from W; the slack terms are real.
    let e1 = Mat::from_fn(2 * n, n, |i, j| f64::from(u8::from(i == j)));
    let e2 = Mat::from_fn(2 * n, n, |i, j| f64::from(u8::from(i == j + n)));
    let w11 = w_re.sandwich(&e1.transpose().to_owned(), &e1);
    let w12 = w_re.sandwich(&e1.transpose().to_owned(), &e2);
    let w22 = w_re.sandwich(&e2.transpose().to_owned(), &e2);
    let b11 = w11;
    let b12 = w12 + &x12 * c - f.x21.transpose();
    let b13 = -&x12;
    let b14 = -x41.transpose();
    let b22 = w22 + f.x21_a.he() + (&x22 * c).he();
    let b23 = -&x22 + &ct * x32.transpose();
    let b24 = &f.x21_b + x41_a.transpose() + &ct * x42.transpose();
    let b33 = Expr::from(scaled(pz, &Mat::identity(p, p))) - x32.he();
    let b34 = -x42.transpose();
    let b44 = pw * level.times(&Mat::identity(m, m)) + x41_b.he();
    #[rustfmt::skip]
    let re = block![
        [b11,  b12,  b13,  b14],
        [Star, b22,  b23,  b24],
        [Star, Star, b33,  b34],
        [Star, Star, Star, b44],
    ];
    Ok(match w_im {
        None => re,
        Some(wi) => {
            let pad = Expr::blocks(vec![
                vec![Entry::from(wi), Entry::Zero],
                vec![Entry::Zero, Entry::from(Expr::zeros(p + m, p + m))],
            ]);
            embed(&re, &pad)
        }
    })
}

/// One norm-bounded term `He(Ĝ M Ĥ)`, `‖M‖ ≤ 1`, of [`norm_bounded`]:
/// `Ĝ` (N × q, may contain variables), `Ĥ` (p × N, constant) and the
/// scalar multiplier `φ > 0` (1 × 1 variable; its positivity follows from
/// the `−φI` diagonal blocks of the result).
#[derive(Clone, Debug)]
pub struct NormBoundedTerm {
    /// `Ĝ` (N × q).
    pub g: Expr,
    /// `Ĥ` (p × N), constant.
    pub h: Mat<f64>,
    /// `φ` (1 × 1).
    pub phi: Expr,
}

/// `NB(Ω; (Ĝ₁, Ĥ₁, φ₁), …)` of docs/theory/ch3.md#elimination: the block matrix
///
/// ```text
///   ⎡ Ω   Ĝ₁    φ₁Ĥ₁ᵀ   …  ⎤
///   ⎢ ∗  −φ₁I    0      …  ⎥
///   ⎢ ∗   ∗    −φ₁I     …  ⎥
///   ⎣ ⋮                  ⋱ ⎦
/// ```
///
/// whose negativity implies `Ω + Σₖ He(Ĝₖ Mₖ Ĥₖ) ≺ 0` for all `‖Mₖ‖ ≤ 1`
/// (Lemma 3.1 = Lemma 4.1, applied once per term; exact for one term).
pub fn norm_bounded(omega: &Expr, terms: &[NormBoundedTerm]) -> Result<Expr, LmiError> {
    let k = terms.len();
    let size = 1 + 2 * k;
    let mut rows: Vec<Vec<Entry>> = (0..size)
        .map(|_| (0..size).map(|_| Entry::Zero).collect())
        .collect();
    rows[0][0] = Entry::from(omega);
    for (t, term) in terms.iter().enumerate() {
        let (gi, hi) = (1 + 2 * t, 2 + 2 * t);
        let q = term.g.shape()?.1;
        let p = term.h.nrows();
        rows[0][gi] = Entry::from(&term.g);
        rows[0][hi] = Entry::from(term.phi.times(&term.h.transpose().to_owned()));
        rows[gi][0] = Entry::Star;
        rows[hi][0] = Entry::Star;
        rows[gi][gi] = Entry::from(-term.phi.times(&Mat::identity(q, q)));
        rows[hi][hi] = Entry::from(-term.phi.times(&Mat::identity(p, p)));
    }
    let e = Expr::blocks(rows);
    e.shape()?;
    Ok(e)
}
