//! The LMIs of Corollary 3.1: the variables, `Θᵢⱼ + Θⱼᵢ ≺ 0` (3.23) for a
//! band or the decoupled family's entire-range member (or the bounded-real,
//! block-diagonal LMI per vertex) and the disk LMIs `Γᵢ ≺ 0` (3.24), in the
//! declaration order the solver sees (module doc of [`super`]).

use faer::Mat;
use lpvev_lmi::{block, Expr, LmiError, Problem, Star};

use super::{FfObserverOptions, GkypCoupling, VertexData};
use crate::analysis::finite_frequency::{
    declare_multipliers, finsler_lmi, norm_bounded, Band, Finsler, GkypMultipliers,
    NormBoundedTerm, Performance,
};

/// The variables the design reads back.
pub(super) struct Vars {
    /// `Q₁ ≻ 0` (2 × 2), the error block of the Lyapunov matrix.
    pub(super) q1: Expr,
    /// `γ²`, minimised.
    pub(super) mu: Expr,
    /// `L̂ᵢ = Q₁Lᵢ` (2 × 1), one per vertex.
    pub(super) lhat: Vec<Expr>,
}

/// The data shared by every vertex LMI.
struct Shared<'a> {
    verts: &'a [VertexData],
    q1: Expr,
    q2: Expr,
    /// `Q = diag(Q₁, Q₂)`.
    q: Expr,
    mu: Expr,
    lhat: Vec<Expr>,
    /// `C = [0 1]` without noise or uncertain outputs: the book's LMIs
    /// exactly, one per vertex where they are single sums.
    book: bool,
    /// `n_v`, the number of noise inputs (0 or `p`).
    nv: usize,
    /// `G = [1 0 0 0]`: `z = β − β̂`.
    g: Mat<f64>,
    /// `F̃₁ = [0 I₂]`.
    f1t: Mat<f64>,
    /// `F̃₂ = [1 1]ᵀ`.
    f2t: Mat<f64>,
}

impl Shared<'_> {
    /// `Q₁Āᵢ − L̂ᵢC` (the book), `Q₁Āⱼ − L̂ᵢCⱼ` with a vertex-dependent `C`
    /// (docs/theory/ch3.md#measurements: the double sum is `Q₁Ā(α) − L̂(α)C(α)`).
    fn q1_err(&self, i: usize, j: usize) -> Expr {
        if self.book {
            &self.q1 * &self.verts[i].a - &self.lhat[i] * &self.verts[i].out.c
        } else {
            &self.q1 * &self.verts[j].a - &self.lhat[i] * &self.verts[j].out.c
        }
    }

    /// `Q₁E₁ᵢ − L̂ᵢE_Cⱼ`: the error row of `QẼ₁` (the book: `Q₁E₁ᵢ`).
    fn q1_e1(&self, i: usize, j: usize) -> Expr {
        let q1e1 = &self.q1 * &self.verts[i].e1;
        if self.book {
            q1e1
        } else {
            q1e1 - &self.lhat[i] * &self.verts[j].out.ec
        }
    }

    /// `Q₁E₂ᵢ − L̂ᵢE_Dⱼ`: the error row of `QẼ₂` (the book: `Q₁E₂ᵢ`).
    fn q1_e2(&self, i: usize, j: usize) -> Expr {
        let q1e2 = &self.q1 * &self.verts[i].e2;
        if self.book {
            q1e2
        } else {
            q1e2 - &self.lhat[i] * &self.verts[j].out.ed
        }
    }

    /// `−L̂ᵢW`, the error row of `QB̃` for the noise (`2 × n_v`).
    fn noise(&self, i: usize) -> Expr {
        -(&self.lhat[i] * &self.verts[i].out.w)
    }

    /// `Ξ₁ᵢⱼ = QÃ`.
    fn xi1(&self, i: usize, j: usize) -> Expr {
        Expr::block_diag(&[&self.q1_err(i, j), &(&self.q2 * &self.verts[i].a)])
    }

    /// `Ξ₂ᵢⱼ = QẼ₁`.
    fn xi2(&self, i: usize, j: usize) -> Expr {
        stack2(&self.q1_e1(i, j), &(&self.q2 * &self.verts[i].e1))
    }

    /// The `(i, j)` pairs of the conditions: `(i, i)` for the book's single
    /// sums, `i ≤ j` (imposed as `Xᵢⱼ + Xⱼᵢ`) otherwise.
    fn pairs(&self) -> Vec<(usize, usize)> {
        let nv = self.verts.len();
        if self.book {
            (0..nv).map(|i| (i, i)).collect()
        } else {
            (0..nv).flat_map(|i| (i..nv).map(move |j| (i, j))).collect()
        }
    }

    /// `X(i, i)` for the book, `X(i, j) + X(j, i)` otherwise.
    fn sym(
        &self,
        i: usize,
        j: usize,
        x: impl Fn(usize, usize) -> Result<Expr, LmiError>,
    ) -> Result<Expr, LmiError> {
        if self.book {
            x(i, i)
        } else {
            Ok(x(i, j)? + x(j, i)?)
        }
    }
}

fn stack2(top: &Expr, bottom: &Expr) -> Expr {
    Expr::vstack(&[top, bottom])
}

/// Declares the variables and adds every LMI of Corollary 3.1 (not the
/// objective).
pub(super) fn build(
    verts: &[VertexData],
    options: &FfObserverOptions,
) -> Result<(Problem, Vars), LmiError> {
    let nv = verts.len();
    let mut lmi = Problem::new();
    let q1 = lmi.symmetric("Q1", 2);
    let q2 = lmi.symmetric("Q2", 2);
    lmi.positive_definite("Q1 ≻ 0", &q1)?;
    lmi.positive_definite("Q2 ≻ 0", &q2)?;
    let q = Expr::block_diag(&[&q1, &q2]);
    let mu = lmi.scalar("γ²");
    let ny = verts[0].out.c.nrows();
    let lhat: Vec<Expr> = (0..nv)
        .map(|i| lmi.full(&format!("L̂{}", i + 1), 2, ny))
        .collect();
    let phi3: Vec<Expr> = (0..nv)
        .map(|i| lmi.scalar(&format!("φ3,{}", i + 1)))
        .collect();
    let sh = Shared {
        verts,
        q1,
        q2,
        q,
        mu,
        lhat,
        book: verts.iter().all(|v| v.out.is_book_output()),
        nv: verts[0].out.w.ncols(),
        g: Mat::from_fn(1, 4, |_, j| if j == 0 { 1.0 } else { 0.0 }),
        f1t: Mat::from_fn(2, 4, |i, j| if j == i + 2 { 1.0 } else { 0.0 }),
        f2t: Mat::from_fn(2, 1, |_, _| 1.0),
    };
    match (options.band, options.coupling) {
        (Band::Entire, GkypCoupling::AsPrinted) => entire_range_block_diagonal(&mut lmi, &sh)?,
        (Band::Entire, GkypCoupling::Decoupled) => band_lmis(&mut lmi, &sh, BandForm::Limit)?,
        (band, coupling) => band_lmis(&mut lmi, &sh, BandForm::Band(band, coupling))?,
    }
    disk(&mut lmi, &sh, &phi3, options.k, options.r)?;
    let Shared { q1, mu, lhat, .. } = sh;
    Ok((lmi, Vars { q1, mu, lhat }))
}

/// "Bounded-real, block-diagonal": the bounded-real LMI with the Lyapunov
/// matrix `Q = diag(Q₁, Q₂)` and no Finsler slack, the uncertainty removed
/// by `NB`, one per vertex (the book's output) or `Xᵢⱼ + Xⱼᵢ`, `i ≤ j` (a
/// vertex-dependent output map).  Not a member of either band family
/// (docs/theory/ch3.md#entire-limit).
fn entire_range_block_diagonal(lmi: &mut Problem, sh: &Shared<'_>) -> Result<(), LmiError> {
    let nv = sh.verts.len();
    let (verts, q2, mu, g) = (sh.verts, &sh.q2, &sh.mu, &sh.g);
    let (f1t, f2t) = (&sh.f1t, &sh.f2t);
    let nn = sh.nv;
    let phi1: Vec<Expr> = (0..nv)
        .map(|i| lmi.scalar(&format!("φ1,{}", i + 1)))
        .collect();
    let phi2: Vec<Expr> = (0..nv)
        .map(|i| lmi.scalar(&format!("φ2,{}", i + 1)))
        .collect();
    let block_ij = |i: usize, j: usize| -> Result<Expr, LmiError> {
        let qb_delta = stack2(&Expr::zeros(2, 1), &(q2 * &verts[i].b));
        let qb = if nn == 0 {
            qb_delta
        } else {
            Expr::hstack(&[&qb_delta, &stack2(&sh.noise(i), &Expr::zeros(2, nn))])
        };
        let qe2 = stack2(&sh.q1_e2(i, j), &(q2 * &verts[i].e2));
        #[rustfmt::skip]
        let base = block![
            [sh.xi1(i, j).he(), qb,                                  g.transpose().to_owned()],
            [Star,              -mu.times(&Mat::identity(1 + nn, 1 + nn)), Mat::zeros(1 + nn, 1)],
            [Star,              Star,                                -Expr::identity(1)],
        ];
        let h1 = Mat::from_fn(2, 6 + nn, |a, b| if b < 4 { f1t[(a, b)] } else { 0.0 });
        let h2 = Mat::from_fn(2, 6 + nn, |a, b| if b == 4 { f2t[(a, 0)] } else { 0.0 });
        let pad = |e: Expr| Expr::vstack(&[&e, &Expr::zeros(2 + nn, 2)]);
        norm_bounded(
            &base,
            &[
                NormBoundedTerm {
                    g: pad(sh.xi2(i, j)),
                    h: h1,
                    phi: phi1[i].clone(),
                },
                NormBoundedTerm {
                    g: pad(qe2),
                    h: h2,
                    phi: phi2[i].clone(),
                },
            ],
        )
    };
    for (i, j) in sh.pairs() {
        let nb = sh.sym(i, j, block_ij)?;
        let name = if sh.book {
            format!("bounded real, block-diagonal, vertex {}", i + 1)
        } else {
            format!(
                "bounded real, block-diagonal, vertices {}, {}",
                i + 1,
                j + 1
            )
        };
        lmi.negative_definite(&name, &nb)?;
    }
    Ok(())
}

/// The per-vertex slack variables of the Finsler form for a band.
struct BandSlacks {
    d1: Vec<Expr>,
    d2: Vec<Expr>,
    h: Vec<Expr>,
    phi1: Vec<Expr>,
    phi2: Vec<Expr>,
}

/// Which member of a band family [`band_lmis`] builds.
#[derive(Clone, Copy)]
enum BandForm {
    /// The band `[0, ϖ]` (or `|ω| ≥ ϖ`) with the given multiplier.
    Band(Band, GkypCoupling),
    /// The `ϖ → ∞` limit of the decoupled family (docs/theory/ch3.md#entire-limit):
    /// `P = Dᵢᵀ` for every vertex, so `Dᵢ = D = [Q₁ Q₁; Q₁ D₂]` with `D₂`
    /// symmetric, and the normalised multiplier `Q̃ ⪰ 0` in blocks (1,1)
    /// (`−Q̃`) and (2,2) (`+Q̃`).
    Limit,
}

/// A band: the GKYP multipliers, the slacks, and `Θᵢⱼ + Θⱼᵢ ≺ 0` (3.23)
/// for `i ≤ j`; the decoupled family is imposed after the congruence
/// `diag(ϖI₄, I)` that makes its margin independent of `ϖ`
/// (docs/theory/ch3.md#margin), and [`BandForm::Limit`] is its entire-range
/// member.
fn band_lmis(lmi: &mut Problem, sh: &Shared<'_>, form: BandForm) -> Result<(), LmiError> {
    let nv = sh.verts.len();
    // The slack blocks: free per vertex for a band; for the limit
    // D₁ᵢ = Q₁ and one symmetric D₂ (D = Dᵀ = P).
    let (d1, d2): (Vec<Expr>, Vec<Expr>) = match form {
        BandForm::Band(..) => (
            (0..nv)
                .map(|i| lmi.full(&format!("D1,{}", i + 1), 2, 2))
                .collect(),
            (0..nv)
                .map(|i| lmi.full(&format!("D2,{}", i + 1), 2, 2))
                .collect(),
        ),
        BandForm::Limit => {
            let d2 = lmi.symmetric("D2", 2);
            (vec![sh.q1.clone(); nv], vec![d2; nv])
        }
    };
    let (mult, scale) = match form {
        BandForm::Band(band, GkypCoupling::AsPrinted) => (
            GkypMultipliers {
                band,
                p: lmi.symmetric("P", 4),
                q: sh.q.clone(),
                p_im: None,
                q_im: None,
            },
            1.0,
        ),
        BandForm::Band(band, GkypCoupling::Decoupled) => (
            declare_multipliers(lmi, "f", 4, &band, false)?,
            match band {
                Band::Low { omega } | Band::High { omega } => omega,
                _ => 1.0,
            },
        ),
        BandForm::Limit => {
            let qt = lmi.symmetric("Q̃f", 4);
            lmi.positive_semidefinite("Q̃f ⪰ 0", &qt)?;
            (
                GkypMultipliers {
                    band: Band::Low { omega: 1.0 },
                    p: block![[&d1[0], &d1[0]], [Star, &d2[0]]],
                    q: qt,
                    p_im: None,
                    q_im: None,
                },
                1.0,
            )
        }
    };
    let h: Vec<Expr> = (0..nv)
        .map(|i| lmi.scalar(&format!("H{}", i + 1)))
        .collect();
    let phi1: Vec<Expr> = (0..nv)
        .map(|i| lmi.scalar(&format!("φ1,{}", i + 1)))
        .collect();
    let phi2: Vec<Expr> = (0..nv)
        .map(|i| lmi.scalar(&format!("φ2,{}", i + 1)))
        .collect();
    let slacks = BandSlacks {
        d1,
        d2,
        h,
        phi1,
        phi2,
    };
    let what = match form {
        BandForm::Limit => " (entire range, ϖ → ∞)",
        BandForm::Band(..) => "",
    };
    for i in 0..nv {
        for j in i..nv {
            let s = theta(sh, &mult, &slacks, i, j)? + theta(sh, &mult, &slacks, j, i)?;
            let s = if scale == 1.0 {
                s
            } else {
                let n = s.shape()?.0;
                let t = Mat::from_fn(n, n, |a, b| match (a == b, a < 4) {
                    (true, true) => scale,
                    (true, false) => 1.0,
                    _ => 0.0,
                });
                s.congruence(&t)
            };
            lmi.negative_definite(
                &format!("Θ{}{} + Θ{}{} (3.23){what}", i + 1, j + 1, j + 1, i + 1),
                &s,
            )?;
        }
    }
    Ok(())
}

/// `Θᵢⱼ` of (3.23).
fn theta(
    sh: &Shared<'_>,
    mult: &GkypMultipliers,
    sl: &BandSlacks,
    i: usize,
    j: usize,
) -> Result<Expr, LmiError> {
    let (verts, q1) = (sh.verts, &sh.q1);
    let (d1, d2) = (&sl.d1, &sl.d2);
    let (f1t, f2t) = (&sh.f1t, &sh.f2t);
    let di = block![[q1, &d1[i]], [q1, &d2[i]]];
    let err = sh.q1_err(i, j);
    // 𝔇ᵢⱼ = [Q₁Āᵢ − L̂ᵢC, D₁ᵢĀⱼ; Q₁Āᵢ − L̂ᵢC, D₂ᵢĀⱼ].
    let dij = block![[&err, &d1[i] * &verts[j].a], [&err, &d2[i] * &verts[j].a]];
    let psi3_delta = stack2(&(&d1[i] * &verts[j].b), &(&d2[i] * &verts[j].b));
    let nn = sh.nv;
    // The noise columns: D_i B̃ with the error row −L W and a zero x row.
    let psi3 = if nn == 0 {
        psi3_delta
    } else {
        Expr::hstack(&[&psi3_delta, &stack2(&sh.noise(i), &sh.noise(i))])
    };
    let q1e1 = sh.q1_e1(i, j);
    let q1e2 = sh.q1_e2(i, j);
    let psi4 = stack2(
        &(&q1e1 + &d1[i] * &verts[j].e1),
        &(&q1e1 + &d2[i] * &verts[j].e1),
    );
    let psi5 = stack2(
        &(&q1e2 + &d1[i] * &verts[j].e2),
        &(&q1e2 + &d2[i] * &verts[j].e2),
    );
    let f = Finsler {
        c: sh.g.clone(),
        x12: None,
        x21: di,
        x21_a: dij,
        x21_b: psi3,
        x22: None,
        x32: Some(sl.h[i].clone()),
        x41: None,
        x41_a: None,
        x41_b: None,
        x42: None,
    };
    let base = finsler_lmi(mult, &f, Performance::Hinf, &sh.mu)?;
    // ζ = (ξ̇, ξ, z, w): sizes 4, 4, 1, 1 + n_v (w = [δ; v]).
    let pad_g = |e: Expr| Expr::vstack(&[&Expr::zeros(4, 2), &e, &Expr::zeros(2 + nn, 2)]);
    let h1 = Mat::from_fn(2, 10 + nn, |a, b| {
        if (4..8).contains(&b) {
            f1t[(a, b - 4)]
        } else {
            0.0
        }
    });
    let h2 = Mat::from_fn(2, 10 + nn, |a, b| if b == 9 { f2t[(a, 0)] } else { 0.0 });
    norm_bounded(
        &base,
        &[
            NormBoundedTerm {
                g: pad_g(psi4),
                h: h1,
                phi: sl.phi1[i].clone(),
            },
            NormBoundedTerm {
                g: pad_g(psi5),
                h: h2,
                phi: sl.phi2[i].clone(),
            },
        ],
    )
}

/// `Γᵢ ≺ 0` of (3.24): the augmented poles in the disk `𝒟(−k, r)`.
fn disk(lmi: &mut Problem, sh: &Shared<'_>, phi3: &[Expr], k: f64, r: f64) -> Result<(), LmiError> {
    let q = &sh.q;
    let f1t = &sh.f1t;
    let gamma_ij = |i: usize, j: usize| {
        let base = block![[-r * q, sh.xi1(i, j) + k * q], [Star, -r * q]];
        let gg = Expr::vstack(&[&sh.xi2(i, j), &Expr::zeros(4, 2)]);
        let hh = Mat::from_fn(2, 8, |a, b| if b >= 4 { f1t[(a, b - 4)] } else { 0.0 });
        norm_bounded(
            &base,
            &[NormBoundedTerm {
                g: gg,
                h: hh,
                phi: phi3[i].clone(),
            }],
        )
    };
    for (i, j) in sh.pairs() {
        let gamma = sh.sym(i, j, gamma_ij)?;
        let name = if sh.book {
            format!("Γ{} (3.24)", i + 1)
        } else {
            format!("Γ{}{} + Γ{}{} (3.24)", i + 1, j + 1, j + 1, i + 1)
        };
        lmi.negative_definite(&name, &gamma)?;
    }
    Ok(())
}
