//! Finite-frequency analysis by the generalised KYP lemma (Iwasaki & Hara
//! 2005), the building block of chapters 3 and 4 (docs/theory/ch3.md#gkyp, #finsler).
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
//! `ψ(ω)η*Qη` with `ψ ≥ 0` on the band, so `Q ⪰ 0` is essential (docs/theory/ch4.md#c4-10).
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
//! * [`finsler_lmi`] — the Finsler ("dilated") form of docs/theory/ch3.md#finsler, which is
//!   affine in `(A, B)` and therefore takes the products of the slack
//!   blocks with `A` and `B` as expressions formed by the caller (in a
//!   synthesis these contain the gain variables);
//! * [`norm_bounded`] — the operator `NB(Ω; (Ĝₖ, Ĥₖ, φₖ))` of docs/theory/ch3.md#elimination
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
use lpvev_lmi::{block, Entry, Expr, LmiError, Problem, Star, Zero};

use crate::error::LpvError;

mod bounds;
mod finsler;

pub use bounds::{
    finite_frequency_gain, finite_frequency_gain_real, finite_frequency_index, finsler_gain,
    FiniteFrequencyBound, SlackStructure,
};
pub use finsler::{finsler_lmi, norm_bounded, Finsler, NormBoundedTerm};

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

    /// `Ψ` of the band (docs/theory/ch3.md#gkyp table); `None` for [`Band::Entire`] (`Q = 0`).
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

#[cfg(test)]
mod tests;
