//! Finite-frequency analysis by the generalised KYP lemma (Iwasaki & Hara
//! 2005), the building block of chapters 3 and 4 (spec §0.4, §0.5).
//!
//! For `ξ̇ = Aξ + Bw`, `z = Cξ + Dw`, `G(s) = C(sI − A)⁻¹B + D`, a
//! performance multiplier `Π` and `Θ = [C D; 0 I]ᵀ Π [C D; 0 I]`, the
//! frequency-domain inequality `[G(jω); I]* Π [G(jω); I] ≺ 0` on the band
//! `Ω` holds iff there are Hermitian `P`, `Q ⪰ 0` with
//!
//! ```text
//!   ⎡A B⎤ᵀ               ⎡A B⎤
//!   ⎣I 0⎦ (Φ⊗P + Ψ⊗Q)  ⎣I 0⎦ + Θ ≺ 0,      Φ = [0 1; 1 0],
//! ```
//!
//! | band ([`Band`]) | `Ω` | `Φ⊗P + Ψ⊗Q` |
//! |---|---|---|
//! | `Low { omega }` | `|ω| ≤ ϖ` | `[−Q  P; P  ϖ²Q]` |
//! | `Middle { omega1, omega2 }` | `ϖ₁ ≤ ω ≤ ϖ₂` | `[−Q  P + jϖ_cQ; P − jϖ_cQ  −ϖ₁ϖ₂Q]`, `ϖ_c = (ϖ₁+ϖ₂)/2` |
//! | `High { omega }` | `|ω| ≥ ϖ` | `[Q  P; P  −ϖ²Q]` |
//! | `Entire` | all `ω` | `Q = 0`: the bounded-real (KYP) lemma |
//!
//! `Π = diag(I, −γ²I)` bounds `σ̄(G(jω)) < γ` ([`Performance::Hinf`]);
//! `Π = diag(−I, β²I)` bounds `σ_min(G(jω)) > β` ([`Performance::Hminus`]).
//! Sufficiency (the direction every design uses): multiplying by
//! `[η; w]` with `η = (jωI − A)⁻¹Bw` cancels the `P` terms and leaves
//! `ψ(ω)η*Qη` with `ψ ≥ 0` on the band, so `Q ⪰ 0` is essential (spec C4-10).
//!
//! The middle band is complex Hermitian; it is imposed through the real
//! embedding `X ≺ 0 ⇔ [Re X  −Im X; Im X  Re X] ≺ 0`, with `P`, `Q`
//! Hermitian (`Re` symmetric, `Im` skew) or, optionally, real (a
//! sufficient, never smaller bound).
//!
//! Pieces for synthesis recipes (both chapters):
//!
//! * [`declare_multipliers`] — the variables `P`, `Q` (and `Q ⪰ 0`);
//! * [`gkyp_lmi`] — the matrix above for constant `(A, B)` and a given `Θ`
//!   (an [`Expr`], e.g. from [`performance_theta`]);
//! * [`finsler_lmi`] — the Finsler ("dilated") form of spec §0.5, which is
//!   affine in `(A, B)` and therefore takes the products of the slack
//!   blocks with `A` and `B` as expressions formed by the caller (in a
//!   synthesis these contain the gain variables);
//! * [`norm_bounded`] — the operator `NB(Ω; (Ĝₖ, Ĥₖ, φₖ))` of spec §0.3
//!   (Lemma 3.1 = Lemma 4.1), which removes norm-bounded uncertainty from
//!   a Finsler matrix.
//!
//! Analyses of a given LTI system: [`finite_frequency_gain`] (minimal `γ`),
//! [`finite_frequency_index`] (maximal `β`), and [`finsler_gain`] (the same
//! bounds from the Finsler form with a chosen slack structure, e.g. the
//! chapter-3 structure `X₂₁ = D`, `X₃₂ = H`).  Each returns the certified
//! value with the solver certificate; tests compare them with dense sweeps
//! of the singular values over the band and with the Bruinsma–Steinbuch
//! band peak.

use faer::Mat;
use lpvev_lmi::{block, Certificate, Entry, Expr, LmiError, Problem, Settings, Star, Zero};

use crate::error::LpvError;
use crate::lti::StateSpace;

/// A frequency band (rad/s) of the generalised KYP lemma.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Band {
    /// `|ω| ≤ omega`.
    Low {
        /// Upper edge ϖ of the band (rad/s, > 0).
        omega: f64,
    },
    /// `omega1 ≤ ω ≤ omega2` (and its mirror image for the real system).
    Middle {
        /// Lower edge ϖ₁ (rad/s, ≥ 0).
        omega1: f64,
        /// Upper edge ϖ₂ (rad/s, > ϖ₁).
        omega2: f64,
    },
    /// `|ω| ≥ omega`.
    High {
        /// Lower edge ϖ of the band (rad/s, > 0).
        omega: f64,
    },
    /// Every frequency (the bounded-real lemma, `Q = 0`).
    Entire,
}

/// The entries of `Ψ = [ψ₁₁ ψ₁₂; ψ̄₁₂ ψ₂₂]` of a band (`ψ₁₂ = re + j·im`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Psi {
    /// `ψ₁₁`.
    pub p11: f64,
    /// `Re ψ₁₂`.
    pub p12_re: f64,
    /// `Im ψ₁₂` (non-zero only for the middle band).
    pub p12_im: f64,
    /// `ψ₂₂`.
    pub p22: f64,
}

impl Band {
    /// Errors unless the band edges are finite, positive and ordered.
    pub fn validate(&self) -> Result<(), LpvError> {
        let bad = |field, value, reason| {
            Err(LpvError::Parameter {
                field,
                value,
                reason,
            })
        };
        match *self {
            Band::Low { omega } | Band::High { omega } => {
                if !(omega.is_finite() && omega > 0.0) {
                    return bad("band omega", omega, "must be finite and > 0");
                }
            }
            Band::Middle { omega1, omega2 } => {
                if !(omega1.is_finite() && omega1 >= 0.0) {
                    return bad("band omega1", omega1, "must be finite and ≥ 0");
                }
                if !(omega2.is_finite() && omega2 > omega1) {
                    return bad("band omega2", omega2, "must be finite and > omega1");
                }
            }
            Band::Entire => {}
        }
        Ok(())
    }

    /// True when `|omega|` lies in the band.
    pub fn contains(&self, omega: f64) -> bool {
        let w = omega.abs();
        match *self {
            Band::Low { omega } => w <= omega,
            Band::Middle { omega1, omega2 } => (omega1..=omega2).contains(&w),
            Band::High { omega } => w >= omega,
            Band::Entire => true,
        }
    }

    /// `Ψ` of the band (spec §0.4 table); `None` for [`Band::Entire`] (`Q = 0`).
    pub fn psi(&self) -> Option<Psi> {
        match *self {
            Band::Low { omega } => Some(Psi {
                p11: -1.0,
                p12_re: 0.0,
                p12_im: 0.0,
                p22: omega * omega,
            }),
            Band::Middle { omega1, omega2 } => Some(Psi {
                p11: -1.0,
                p12_re: 0.0,
                p12_im: 0.5 * (omega1 + omega2),
                p22: -omega1 * omega2,
            }),
            Band::High { omega } => Some(Psi {
                p11: 1.0,
                p12_re: 0.0,
                p12_im: 0.0,
                p22: -omega * omega,
            }),
            Band::Entire => None,
        }
    }

    /// True when `Ψ` is complex (the middle band).
    pub fn is_complex(&self) -> bool {
        self.psi().is_some_and(|p| p.p12_im != 0.0)
    }

    /// `[ω_lo, ω_hi]` of the non-negative part of the band (`ω_hi` may be `+∞`).
    pub fn interval(&self) -> (f64, f64) {
        match *self {
            Band::Low { omega } => (0.0, omega),
            Band::Middle { omega1, omega2 } => (omega1, omega2),
            Band::High { omega } => (omega, f64::INFINITY),
            Band::Entire => (0.0, f64::INFINITY),
        }
    }
}

/// Which frequency-domain bound the multiplier `Π` expresses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Performance {
    /// `σ̄(G(jω)) < γ`: `Π = diag(I, −γ²I)`.
    Hinf,
    /// `σ_min(G(jω)) > β`: `Π = diag(−I, β²I)`.
    Hminus,
}

impl Performance {
    /// `(π_z, π_w)` signs of `Π = diag(π_z I, π_w·level·I)`.
    fn signs(&self) -> (f64, f64) {
        match self {
            Performance::Hinf => (1.0, -1.0),
            Performance::Hminus => (-1.0, 1.0),
        }
    }
}

/// The GKYP multipliers: `P = P_re + j P_im`, `Q = Q_re + j Q_im`
/// (`P_im`, `Q_im` skew; `None` when restricted to real matrices).
#[derive(Clone, Debug)]
pub struct GkypMultipliers {
    /// The band the multipliers belong to.
    pub band: Band,
    /// `Re P` (symmetric, sign-indefinite).
    pub p: Expr,
    /// `Re Q` (the zero matrix for [`Band::Entire`]).
    pub q: Expr,
    /// `Im P` (skew), if Hermitian.
    pub p_im: Option<Expr>,
    /// `Im Q` (skew), if Hermitian.
    pub q_im: Option<Expr>,
}

/// Declares `P` (symmetric) and `Q` of order `n` for `band`, adds `Q ⪰ 0`
/// (its real embedding when Hermitian), and returns them.  `hermitian`
/// adds the skew imaginary parts; it only matters for the middle band.
/// For [`Band::Entire`] `Q` is the zero matrix and no constraint is added.
pub fn declare_multipliers(
    lmi: &mut Problem,
    name: &str,
    n: usize,
    band: &Band,
    hermitian: bool,
) -> Result<GkypMultipliers, LmiError> {
    let p = lmi.symmetric(&format!("P{name}"), n);
    if *band == Band::Entire {
        return Ok(GkypMultipliers {
            band: *band,
            p,
            q: Expr::zeros(n, n),
            p_im: None,
            q_im: None,
        });
    }
    let q = lmi.symmetric(&format!("Q{name}"), n);
    let complex = hermitian && band.is_complex();
    let skew = |lmi: &mut Problem, what: &str| {
        let u = lmi.full_pattern(&format!("{what}{name} (imaginary part)"), n, n, |i, j| {
            i < j
        });
        &u - u.transpose()
    };
    let (p_im, q_im) = if complex {
        (Some(skew(lmi, "P")), Some(skew(lmi, "Q")))
    } else {
        (None, None)
    };
    match &q_im {
        Some(qi) => lmi.positive_semidefinite(
            &format!("Q{name} ⪰ 0 (Hermitian)"),
            &block![[&q, -qi], [Star, &q]],
        )?,
        None => lmi.positive_semidefinite(&format!("Q{name} ⪰ 0"), &q)?,
    }
    Ok(GkypMultipliers {
        band: *band,
        p,
        q,
        p_im,
        q_im,
    })
}

/// The real and imaginary parts of `W = Φ⊗P + Ψ⊗Q` as 2 × 2 block
/// expressions (imaginary part `None` when `W` is real).
fn multiplier_w(m: &GkypMultipliers) -> (Expr, Option<Expr>) {
    let n = m.p.shape().map(|s| s.0).unwrap_or(0);
    let Some(psi) = m.band.psi() else {
        return (block![[Zero, &m.p], [Star, Expr::zeros(n, n)]], None);
    };
    let qr = &m.q;
    let zero = Expr::zeros(n, n);
    let qi = m.q_im.clone().unwrap_or_else(|| zero.clone());
    let pi = m.p_im.clone().unwrap_or_else(|| zero.clone());
    // ψ₁₂Q = (ψr Qr − ψi Qi) + j(ψr Qi + ψi Qr).
    let w12_re = &m.p + psi.p12_re * qr - psi.p12_im * &qi;
    let w11_re = psi.p11 * qr;
    let w22_re = psi.p22 * qr;
    let re = block![[w11_re, w12_re], [Star, w22_re]];
    let complex = psi.p12_im != 0.0 || m.q_im.is_some() || m.p_im.is_some();
    if !complex {
        return (re, None);
    }
    let w12_im = &pi + psi.p12_re * &qi + psi.p12_im * qr;
    // W₂₁ = W₁₂*, so Im W₂₁ = −(Im W₁₂)ᵀ: the imaginary part is skew.
    let im = Expr::blocks(vec![
        vec![Entry::from(psi.p11 * &qi), Entry::from(w12_im.clone())],
        vec![Entry::from(-w12_im.transpose()), Entry::from(psi.p22 * &qi)],
    ]);
    (re, Some(im))
}

fn scaled(s: f64, m: &Mat<f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| s * m[(i, j)])
}

/// `[Re X  −Im X; Im X  Re X]`, the real embedding of a Hermitian `X`.
fn embed(re: &Expr, im: &Expr) -> Expr {
    Expr::blocks(vec![
        vec![Entry::from(re), Entry::from(-im)],
        vec![Entry::from(im), Entry::from(re)],
    ])
}

/// `Θ = [C D; 0 I]ᵀ Π [C D; 0 I]` with `Π = diag(π_z I, π_w·level·I)`
/// (`level` = `γ²` for [`Performance::Hinf`], `β²` for `Hminus`; 1 × 1).
pub fn performance_theta(c: &Mat<f64>, d: &Mat<f64>, perf: Performance, level: &Expr) -> Expr {
    let (pz, pw) = perf.signs();
    let m = d.ncols();
    let ctc = c.transpose() * c;
    let ctd = c.transpose() * d;
    let dtd = d.transpose() * d;
    block![
        [Expr::from(scaled(pz, &ctc)), Expr::from(scaled(pz, &ctd))],
        [
            Star,
            Expr::from(scaled(pz, &dtd)) + pw * level.times(&Mat::identity(m, m))
        ],
    ]
}

/// The GKYP matrix `[A B; I 0]ᵀ (Φ⊗P + Ψ⊗Q) [A B; I 0] + Θ` (real
/// embedding for a complex band), to be imposed `≺ 0`; `theta` is
/// `(n+m) × (n+m)`.
pub fn gkyp_lmi(a: &Mat<f64>, b: &Mat<f64>, mult: &GkypMultipliers, theta: &Expr) -> Expr {
    let (n, m) = (a.nrows(), b.ncols());
    let t = Mat::from_fn(2 * n, n + m, |i, j| match (i < n, j < n) {
        (true, true) => a[(i, j)],
        (true, false) => b[(i, j - n)],
        (false, true) => f64::from(u8::from(i - n == j)),
        (false, false) => 0.0,
    });
    let (w_re, w_im) = multiplier_w(mult);
    let re = w_re.congruence(&t) + theta;
    match w_im {
        None => re,
        Some(wi) => embed(&re, &wi.congruence(&t)),
    }
}

/// The slack blocks and data of the Finsler form (spec §0.5), for the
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

/// `𝓕 = Λ + He(X𝔅)` of spec §0.5 (4 × 4 blocks of sizes `n, n, p, m`),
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

/// `NB(Ω; (Ĝ₁, Ĥ₁, φ₁), …)` of spec §0.3: the block matrix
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

/// A certified finite-frequency bound of an LTI system.
#[derive(Clone, Debug)]
pub struct FiniteFrequencyBound {
    /// `γ*` (H∞) or `β*` (H−; 0 when no positive index can be certified).
    pub value: f64,
    /// The band it holds on.
    pub band: Band,
    /// `Re P` at the optimum.
    pub p: Mat<f64>,
    /// `Re Q` at the optimum.
    pub q: Mat<f64>,
    /// The LMI certificate at the returned point.
    pub certificate: Certificate,
}

const RECIPE_GAIN: &str = "finite-frequency H∞ bound (generalised KYP lemma)";
const RECIPE_INDEX: &str = "finite-frequency H− index (generalised KYP lemma)";
const RECIPE_FINSLER: &str = "finite-frequency bound (Finsler form of the generalised KYP lemma)";

fn check_system(sys: &StateSpace, recipe: &'static str) -> Result<(), LpvError> {
    if sys.time_domain() != crate::lti::TimeDomain::Continuous {
        return Err(LpvError::Unsupported {
            what: recipe,
            reason: "needs a continuous-time system",
        });
    }
    Ok(())
}

fn solve_bound(
    sys: &StateSpace,
    band: &Band,
    perf: Performance,
    hermitian: bool,
    settings: &Settings,
    recipe: &'static str,
) -> Result<FiniteFrequencyBound, LpvError> {
    band.validate()?;
    check_system(sys, recipe)?;
    let wrap = |e| LpvError::from_lmi(recipe, e);
    let mut lmi = Problem::new();
    let mult = declare_multipliers(&mut lmi, "", sys.nstates(), band, hermitian).map_err(wrap)?;
    let level = lmi.scalar(match perf {
        Performance::Hinf => "γ²",
        Performance::Hminus => "β²",
    });
    let theta = performance_theta(sys.c(), sys.d(), perf, &level);
    let f = gkyp_lmi(sys.a(), sys.b(), &mult, &theta);
    lmi.negative_definite("generalised KYP", &f).map_err(wrap)?;
    optimise_level(lmi, &mult, &level, perf, band, settings, recipe)
}

/// Optimises the squared level (`γ²` down, `β²` up) of a bound LMI already
/// added to `lmi` and returns the bound with its multipliers and certificate.
fn optimise_level(
    mut lmi: Problem,
    mult: &GkypMultipliers,
    level: &Expr,
    perf: Performance,
    band: &Band,
    settings: &Settings,
    recipe: &'static str,
) -> Result<FiniteFrequencyBound, LpvError> {
    let wrap = |e| LpvError::from_lmi(recipe, e);
    match perf {
        Performance::Hinf => lmi.minimise(level),
        // The LMI implies the frequency-domain inequality, so β² stays below
        // the band minimum of σ_min² (and tends to 0⁻ for wide G).
        Performance::Hminus => lmi.maximise(level),
    }
    .map_err(wrap)?;
    let sol = lmi.solve(settings).map_err(wrap)?;
    let v = sol.scalar(level).map_err(wrap)?;
    Ok(FiniteFrequencyBound {
        value: v.max(0.0).sqrt(),
        band: *band,
        p: sol.value(&mult.p).map_err(wrap)?,
        q: sol.value(&mult.q).map_err(wrap)?,
        certificate: sol.certificate().clone(),
    })
}

/// `γ* = min γ` such that `σ̄(G(jω)) < γ` on `band` by the GKYP lemma
/// (Hermitian multipliers for the middle band).  Exact (lossless) for LTI
/// systems without poles on the band of the imaginary axis.
pub fn finite_frequency_gain(
    sys: &StateSpace,
    band: &Band,
    settings: &Settings,
) -> Result<FiniteFrequencyBound, LpvError> {
    solve_bound(sys, band, Performance::Hinf, true, settings, RECIPE_GAIN)
}

/// [`finite_frequency_gain`] with real `P`, `Q` (sufficient; for the
/// middle band possibly larger than the Hermitian bound).
pub fn finite_frequency_gain_real(
    sys: &StateSpace,
    band: &Band,
    settings: &Settings,
) -> Result<FiniteFrequencyBound, LpvError> {
    solve_bound(sys, band, Performance::Hinf, false, settings, RECIPE_GAIN)
}

/// `β* = max β` such that `σ_min(G(jω)) > β` on `band` (the H− index;
/// meaningful for square or tall `G`, 0 when no positive index is certified).
pub fn finite_frequency_index(
    sys: &StateSpace,
    band: &Band,
    settings: &Settings,
) -> Result<FiniteFrequencyBound, LpvError> {
    solve_bound(sys, band, Performance::Hminus, true, settings, RECIPE_INDEX)
}

/// Which slack blocks of the Finsler form are free in [`finsler_gain`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SlackStructure {
    /// All of `X₁₂, X₂₁, X₂₂, X₃₂, X₄₁, X₄₂` free (the chapter-4 structure).
    Full,
    /// Only `X₂₁ = D` and `X₃₂ = H` (the chapter-3 structure, Lemma 3.2).
    Observer,
}

/// The bound of [`finite_frequency_gain`] / [`finite_frequency_index`]
/// from the Finsler form [`finsler_lmi`] with the given slack structure
/// (real bands; needs `D = 0`).  With [`SlackStructure::Full`] it equals
/// the GKYP bound (Finsler's lemma is exact); a restricted structure gives
/// a sufficient bound, never smaller for H∞ (never larger for H−).
pub fn finsler_gain(
    sys: &StateSpace,
    band: &Band,
    perf: Performance,
    structure: SlackStructure,
    settings: &Settings,
) -> Result<FiniteFrequencyBound, LpvError> {
    band.validate()?;
    check_system(sys, RECIPE_FINSLER)?;
    if band.is_complex() {
        return Err(LpvError::Unsupported {
            what: RECIPE_FINSLER,
            reason: "the Finsler analysis is for the low and high bands and the entire range",
        });
    }
    if sys.d().norm_max() != 0.0 {
        return Err(LpvError::Unsupported {
            what: RECIPE_FINSLER,
            reason: "the Finsler form of spec §0.5 assumes D = 0",
        });
    }
    let (n, m, p) = (sys.nstates(), sys.ninputs(), sys.noutputs());
    let (a, b) = (sys.a(), sys.b());
    let wrap = |e| LpvError::from_lmi(RECIPE_FINSLER, e);
    let mut lmi = Problem::new();
    let mult = declare_multipliers(&mut lmi, "", n, band, false).map_err(wrap)?;
    let level = lmi.scalar("level");
    let x21 = lmi.full("X21", n, n);
    let x32 = lmi.full("X32", p, p);
    let full = structure == SlackStructure::Full;
    let mut free = |name: &str, r: usize, c: usize| full.then(|| lmi.full(name, r, c));
    let x12 = free("X12", n, p);
    let x22 = free("X22", n, p);
    let x41 = free("X41", m, n);
    let x42 = free("X42", m, p);
    let f = Finsler {
        c: sys.c().clone(),
        x12,
        x21_a: &x21 * a,
        x21_b: &x21 * b,
        x21,
        x22,
        x32: Some(x32),
        x41_a: x41.as_ref().map(|x| x * a),
        x41_b: x41.as_ref().map(|x| x * b),
        x41,
        x42,
    };
    let fm = finsler_lmi(&mult, &f, perf, &level).map_err(wrap)?;
    lmi.negative_definite("Finsler GKYP", &fm).map_err(wrap)?;
    optimise_level(lmi, &mult, &level, perf, band, settings, RECIPE_FINSLER)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::ss;

    #[test]
    fn first_order_lag_on_a_low_band_is_its_value_at_the_edge() {
        // |1/(jω + 1)| is decreasing: the peak over |ω| ≤ 1 is at ω = 0, 1.
        // For 1/(s² + 0.2s + 1) the resonance lies above ϖ = 0.5.
        let g = ss(&[[-1.0]], &[[1.0]], &[[1.0]], &[[0.0]]).unwrap();
        let r = finite_frequency_gain(&g, &Band::Low { omega: 1.0 }, &Settings::default()).unwrap();
        assert!((r.value - 1.0).abs() < 1e-5, "{}", r.value);
        let g2 = ss(
            &[[0.0, 1.0], [-1.0, -0.2]],
            &[[0.0], [1.0]],
            &[[1.0, 0.0]],
            &[[0.0]],
        )
        .unwrap();
        let w: f64 = 0.5;
        let exact = 1.0 / ((1.0 - w * w).powi(2) + (0.2 * w).powi(2)).sqrt();
        let r = finite_frequency_gain(&g2, &Band::Low { omega: w }, &Settings::default()).unwrap();
        assert!(
            (r.value - exact).abs() < 1e-5 * exact,
            "{} vs {exact}",
            r.value
        );
        // Entire range: the resonance peak 1/(2ζ√(1−ζ²)), ζ = 0.1.
        let r = finite_frequency_gain(&g2, &Band::Entire, &Settings::default()).unwrap();
        let peak = 1.0 / (0.2 * (1.0f64 - 0.01).sqrt());
        assert!(
            (r.value - peak).abs() < 1e-5 * peak,
            "{} vs {peak}",
            r.value
        );
    }

    #[test]
    fn bands_validate_and_contain() {
        assert!(Band::Low { omega: -1.0 }.validate().is_err());
        assert!(Band::Middle {
            omega1: 2.0,
            omega2: 1.0
        }
        .validate()
        .is_err());
        assert!(Band::High { omega: f64::NAN }.validate().is_err());
        assert!(Band::Middle {
            omega1: 1.0,
            omega2: 2.0
        }
        .contains(-1.5));
        assert!(!Band::Low { omega: 1.0 }.contains(1.1));
        assert!(Band::High { omega: 1.0 }.contains(7.0));
        assert!(Band::Middle {
            omega1: 1.0,
            omega2: 2.0
        }
        .is_complex());
        assert!(!Band::Low { omega: 1.0 }.is_complex());
    }
}
