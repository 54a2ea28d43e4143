//! The LMIs of Theorems 4.2, 4.4 and 4.6 in vertex form (docs/theory/ch4.md#d-stability,
//! #thm-4-4, #thm-4-6),
//! built block by block as printed (with the corrections C4-6 … C4-16).
//!
//! Everything here is in the time-scaled units of docs/theory/ch4.md#time-scaling: the caller
//! passes vertex data, disks and band already divided by `s₀`.
//!
//! The GKYP multipliers, the Finsler matrix `𝓕 = Λ + He(X𝔅)` of Theorems
//! 4.3/4.5 and the elimination operator `NB` are the shared builders of
//! [`crate::analysis::finite_frequency`]; this module supplies the
//! chapter-4 slack structure and the vertex products.

use faer::Mat;
use lpvev_lmi::{block, Expr, LmiError, Problem, Star};

use super::model::{c_r, c_y, f1, f2, DetectorVertex};
use crate::analysis::finite_frequency::{
    declare_multipliers, finsler_lmi, norm_bounded, Band, Finsler, NormBoundedTerm, Performance,
};
use crate::synthesis::Relaxation;

/// `NB(Ω; (Ĝ₁, Ĥ₁, ψ₁), …)` of docs/theory/ch3.md#elimination (the shared builder
/// [`norm_bounded`]): the elimination lemma once per term.
fn nb(omega: Expr, terms: &[(Expr, Mat<f64>, Expr)]) -> Result<Expr, LmiError> {
    let terms: Vec<NormBoundedTerm> = terms
        .iter()
        .map(|(g, h, phi)| NormBoundedTerm {
            g: g.clone(),
            h: h.clone(),
            phi: phi.clone(),
        })
        .collect();
    norm_bounded(&omega, &terms)
}

/// Scalars fixed by the designer (docs/theory/ch4.md#book-results).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Fixed {
    /// `ς₁, r₁, ς₂, r₂` (scaled).
    pub disks: [f64; 4],
    /// `λ₁ … λ₆`.
    pub lambdas: [f64; 6],
    /// `ϖ` (scaled).
    pub band: f64,
    /// `κ`.
    pub kappa: f64,
    /// `γ²`.
    pub gamma2: f64,
}

/// The decision variables shared by the three theorems (vertex `i`).
pub(crate) struct Shared {
    pub g2: Vec<Expr>,
    pub l_tilde: Vec<Expr>,
    pub p1: Expr,
    pub p2: Expr,
    pub beta2: Expr,
}

fn zeros(r: usize, c: usize) -> Mat<f64> {
    Mat::zeros(r, c)
}

fn hstack(parts: &[Mat<f64>]) -> Mat<f64> {
    let rows = parts[0].nrows();
    let cols: usize = parts.iter().map(|p| p.ncols()).sum();
    let mut m = Mat::zeros(rows, cols);
    let mut off = 0;
    for p in parts {
        for i in 0..rows {
            for j in 0..p.ncols() {
                m[(i, off + j)] = p[(i, j)];
            }
        }
        off += p.ncols();
    }
    m
}

/// `Φᵢⱼ + Φⱼᵢ ≺ 0`, `i ≤ j` (docs/theory/ch3.md#vertex-rule), for fallible vertex builders.
fn impose(
    lmi: &mut Problem,
    name: &str,
    n: usize,
    phi: impl Fn(usize, usize) -> Result<Expr, LmiError>,
) -> Result<(), LmiError> {
    let mut all = Vec::with_capacity(n);
    for i in 0..n {
        let row = (0..n).map(|j| phi(i, j)).collect::<Result<Vec<_>, _>>()?;
        all.push(row);
    }
    Relaxation::Standard.impose(lmi, name, n, |i, j| all[i][j].clone())
}

/// The variables every vertex LMI uses.
struct Vars {
    p1: Expr,
    p2: Expr,
    g1: Vec<Expr>,
    g2: Vec<Expr>,
    lt: Vec<Expr>,
    psi1: Vec<Expr>,
    psi2: Vec<Expr>,
    psi3: Vec<Expr>,
    beta2: Expr,
}

/// The multipliers `ψ{k},ᵢ`, one per vertex.
fn psi(lmi: &mut Problem, n: usize, k: usize) -> Vec<Expr> {
    (0..n)
        .map(|i| lmi.scalar(&format!("ψ{k},{}", i + 1)))
        .collect()
}

/// One `rows × cols` full variable `{name},ᵢ` per vertex.
fn full(lmi: &mut Problem, n: usize, name: &str, r: usize, c: usize) -> Vec<Expr> {
    (0..n)
        .map(|i| lmi.full(&format!("{name},{}", i + 1), r, c))
        .collect()
}

/// Adds the variables and the constraints of Theorems 4.2, 4.4 and 4.6
/// (conditions (4.31), (4.41), (4.49), `Φᵢⱼ + Φⱼᵢ ≺ 0` for `i ≤ j`) and
/// `P₁, P₂ ≻ 0`, `Q₁, Q₃ ⪰ 0` (⚠ C4-10); returns the shared variables.
pub(crate) fn build(
    lmi: &mut Problem,
    v: &[DetectorVertex],
    fx: &Fixed,
) -> Result<Shared, LmiError> {
    let n = v.len();
    let p1 = lmi.symmetric("P1", 2);
    let p2 = lmi.symmetric("P2", 2);
    let g1 = full(lmi, n, "G1", 2, 2);
    let g2 = full(lmi, n, "G2", 2, 2);
    let lt = full(lmi, n, "L~", 2, 1);
    let psi1 = psi(lmi, n, 1);
    let psi2 = psi(lmi, n, 2);
    let psi3 = psi(lmi, n, 3);
    let beta2 = lmi.scalar("β²");
    lmi.positive_definite("P1 ≻ 0", &p1)?;
    lmi.positive_definite("P2 ≻ 0", &p2)?;
    let vars = Vars {
        p1,
        p2,
        g1,
        g2,
        lt,
        psi1,
        psi2,
        psi3,
        beta2,
    };
    theorem_42(lmi, v, fx, &vars)?;
    // ---- Theorems 4.4 (H−, fault channel) and 4.6 (H∞, δ_d channel):
    // the Finsler form of the low-band GKYP with the structured slacks
    // X₁₂ = H₁, X₂₁ = S₁, X₂₂ = H₂, X₃₂ = H₃, X₄₁ = S₂, X₄₂ = H₄ (resp. H₅…H₈, S₃, S₄).
    let gamma2 = Expr::scalar(fx.gamma2);
    let channels = [
        ("Thm 4.4 (4.41)", true, vars.beta2.clone()),
        ("Thm 4.6 (4.49)", false, gamma2),
    ];
    for (theorem, sensitive, level) in channels {
        let gains = Gains {
            g2: &vars.g2,
            lt: &vars.lt,
        };
        finite_frequency_channel(lmi, v, fx, gains, &level, theorem, sensitive)?;
    }
    let Vars {
        g2,
        lt,
        p1,
        p2,
        beta2,
        ..
    } = vars;
    Ok(Shared {
        g2,
        l_tilde: lt,
        p1,
        p2,
        beta2,
    })
}

/// Theorem 4.2: two-disk D-stability, `Φ₁,ᵢⱼ` (20 × 20), imposed as
/// (4.31).
fn theorem_42(
    lmi: &mut Problem,
    v: &[DetectorVertex],
    fx: &Fixed,
    vars: &Vars,
) -> Result<(), LmiError> {
    let n = v.len();
    let cy = c_y();
    let k = Mat::<f64>::identity(2, 2) * faer::Scale(fx.kappa);
    let [s1, r1, s2, r2] = fx.disks;
    let (g1, g2, lt) = (&vars.g1, &vars.g2, &vars.lt);
    let (psi1, psi2, psi3) = (&vars.psi1, &vars.psi2, &vars.psi3);
    let rmat = Mat::from_fn(4, 4, |i, j| {
        if i != j {
            0.0
        } else if i < 2 {
            r1
        } else {
            r2
        }
    });
    let pcal = Expr::block_diag(&[&vars.p1, &vars.p2]);
    let rp = &rmat * &pcal;
    let phi1 = |i: usize, j: usize| -> Result<Expr, LmiError> {
        let gcal = Expr::block_diag(&[&g1[i], &g2[i]]);
        let rg = &rmat * &gcal;
        let gj2 = block![[&g1[i]], [&g2[i]]];
        let err = &g2[i] * &v[j].a - &lt[i] * &cy + s2 * &g2[i];
        let plant = &g1[i] * &v[j].a + s1 * &g1[i];
        let phi2bar = Expr::block_diag(&[&plant, &err]);
        let omega = block![[&rp - &rg - rg.transpose(), phi2bar], [Star, -&rp],];
        let pad = |g: Expr| block![[g], [Expr::zeros(4, 2)]];
        let h_f1 = hstack(&[zeros(2, 4), f1(), zeros(2, 2)]);
        let h_a = hstack(&[zeros(2, 4), v[j].a.clone(), zeros(2, 2)]);
        nb(
            omega,
            &[
                (pad(&gj2 * &v[j].e1), h_f1.clone(), psi1[i].clone()),
                (pad(&gj2 * &(&k * &v[j].e1)), h_f1, psi2[i].clone()),
                (pad(&gj2 * &k), h_a, psi3[i].clone()),
            ],
        )
    };
    impose(lmi, "Thm 4.2 (4.31)", n, phi1)
}

/// The detector gains `G₂,ᵢ`, `L̃ᵢ` as the vertex LMIs use them: decision
/// variables in the synthesis, constants in the analysis of [`fixed_gains_hinf`].
#[derive(Clone, Copy)]
struct Gains<'a> {
    g2: &'a [Expr],
    lt: &'a [Expr],
}

/// The analysis of docs/theory/ch4.md#tightness: condition (4.49) of
/// Theorem 4.6 with the designed gains `G₂,ᵢ`, `L̃ᵢ` (scaled units) fixed
/// and the squared level `level` (`γ²`: a decision variable to minimise,
/// or a constant to test), its slacks, multipliers and `ψ`'s free, `λ₄ … λ₆`
/// and the band of `fx`.  `fx.gamma2` is not used.
pub(crate) fn fixed_gains_hinf(
    lmi: &mut Problem,
    v: &[DetectorVertex],
    fx: &Fixed,
    (g2, lt): (&[Mat<f64>], &[Mat<f64>]),
    level: &Expr,
) -> Result<(), LmiError> {
    let g2: Vec<Expr> = g2.iter().map(Expr::from).collect();
    let lt: Vec<Expr> = lt.iter().map(Expr::from).collect();
    let gains = Gains { g2: &g2, lt: &lt };
    finite_frequency_channel(
        lmi,
        v,
        fx,
        gains,
        level,
        "Thm 4.6 (4.49), gains fixed",
        false,
    )
}

/// Theorem 4.4 (`sensitive`: the H− index of the fault channel, (4.41),
/// `level = β²`) or Theorem 4.6 (the H∞ bound of the `δ_d` channel,
/// (4.49), `level = γ²`): the low-band GKYP multipliers, the structured
/// slacks, and the vertex LMIs.
fn finite_frequency_channel(
    lmi: &mut Problem,
    v: &[DetectorVertex],
    fx: &Fixed,
    gains: Gains<'_>,
    level: &Expr,
    theorem: &str,
    sensitive: bool,
) -> Result<(), LmiError> {
    let n = v.len();
    let cy = c_y();
    let cr = c_r();
    let hs = Mat::from_fn(1, 2, |_, _| 1.0);
    let k = Mat::<f64>::identity(2, 2) * faer::Scale(fx.kappa);
    let lam = fx.lambdas;
    let (g2, lt) = (gains.g2, gains.lt);
    let band = Band::Low { omega: fx.band };
    let tag = if sensitive {
        ["1", "S1", "S2", "H1..4"]
    } else {
        ["3", "S3", "S4", "H5..8"]
    };
    let mult = declare_multipliers(lmi, tag[0], 4, &band, false)?;
    let sa = full(lmi, n, &format!("{}1", tag[1]), 2, 2);
    let sb = full(lmi, n, &format!("{}2", tag[1]), 2, 2);
    let sc = full(lmi, n, &format!("{}1", tag[2]), 1, 2);
    let ha = full(lmi, n, &format!("{} a", tag[3]), 4, 1);
    let hb = full(lmi, n, &format!("{} b", tag[3]), 4, 1);
    let hc = full(lmi, n, &format!("{} c", tag[3]), 1, 1);
    let hd = full(lmi, n, &format!("{} d", tag[3]), 1, 1);
    let base = if sensitive { 4 } else { 10 };
    let psis: Vec<Vec<Expr>> = (0..6).map(|t| psi(lmi, n, base + t)).collect();
    let (la, lb, lc) = if sensitive {
        (lam[0], lam[1], lam[2])
    } else {
        (lam[3], lam[4], lam[5])
    };
    let perf = if sensitive {
        Performance::Hminus
    } else {
        Performance::Hinf
    };
    let phi = |i: usize, j: usize| -> Result<Expr, LmiError> {
        let (a, b) = (&v[j].a, &v[j].b);
        let s1m = block![[&sa[i], la * &g2[i]], [&sb[i], lb * &g2[i]]];
        let s2m = block![[&sc[i], lc * (&hs * &g2[i])]];
        // S𝐀ⱼ with 𝐀 = diag(Ā, Ā − L C_y) and G₂L = L̃ (Theorem 4.4's structure).
        let err = &g2[i] * a - &lt[i] * &cy;
        let frak1 = block![[&sa[i] * a, la * &err], [&sb[i] * a, lb * &err]];
        let frak2 = block![[&sc[i] * a, lc * (&hs * &err)]];
        let u = block![[&sa[i] + la * &g2[i]], [&sb[i] + lb * &g2[i]]];
        let w = &sc[i] + lc * (&hs * &g2[i]);
        // X₂₁𝓑 and X₄₁𝓑: 𝓑 = J₂B̄ (fault) or [B̄; 0] (δ_d).
        let (x21b, x41b) = if sensitive {
            (&u * b, &w * b)
        } else {
            (block![[&sa[i] * b], [&sb[i] * b]], &sc[i] * b)
        };
        let omega = finsler_lmi(
            &mult,
            &Finsler {
                c: cr.clone(),
                x12: Some(ha[i].clone()),
                x21: s1m,
                x21_a: frak1,
                x21_b: x21b,
                x22: Some(hb[i].clone()),
                x32: Some(hc[i].clone()),
                x41: Some(s2m),
                x41_a: Some(frak2),
                x41_b: Some(x41b),
                x42: Some(hd[i].clone()),
            },
            perf,
            level,
        )?;
        let ucal = block![[Expr::zeros(4, 2)], [&u], [Expr::zeros(1, 2)], [&w]];
        let h_f1 = hstack(&[zeros(2, 4), f1(), zeros(2, 2), zeros(2, 1), zeros(2, 1)]);
        let h_a = hstack(&[
            zeros(2, 4),
            a.clone(),
            zeros(2, 2),
            zeros(2, 1),
            zeros(2, 1),
        ]);
        let h_f2 = hstack(&[zeros(2, 4), zeros(2, 4), zeros(2, 1), f2()]);
        let h_b = hstack(&[zeros(2, 4), zeros(2, 4), zeros(2, 1), b.clone()]);
        nb(
            omega,
            &[
                (&ucal * &v[j].e1, h_f1.clone(), psis[0][i].clone()),
                (&ucal * &(&k * &v[j].e1), h_f1, psis[1][i].clone()),
                (&ucal * &k, h_a, psis[2][i].clone()),
                (&ucal * &v[j].e2, h_f2.clone(), psis[3][i].clone()),
                (&ucal * &(&k * &v[j].e2), h_f2, psis[4][i].clone()),
                (&ucal * &k, h_b, psis[5][i].clone()),
            ],
        )
    };
    impose(lmi, theorem, n, phi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nb_is_the_schur_form_of_the_lemma() {
        // Ω + ψ⁻¹ĜĜᵀ + ψĤᵀĤ ≺ 0  ⇔  NB ≺ 0 (congruence + Schur): for a
        // constant case, compare the signs of both at several ψ.
        let omega = Mat::from_fn(2, 2, |i, j| if i == j { -3.0 } else { 0.5 });
        let g = Mat::from_fn(2, 1, |i, _| [1.0, 0.4][i]);
        let h = Mat::from_fn(1, 2, |_, j| [0.3, 1.2][j]);
        for psi in [0.2, 0.7, 1.5, 4.0] {
            let m = nb(
                Expr::from(&omega),
                &[(Expr::from(&g), h.clone(), Expr::scalar(psi))],
            )
            .unwrap()
            .evaluate(&[])
            .unwrap();
            assert_eq!((m.nrows(), m.ncols()), (4, 4));
            let lam_nb = m.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
            let red = &omega
                + faer::Scale(1.0 / psi) * (&g * g.transpose())
                + faer::Scale(psi) * (h.transpose() * &h);
            let lam_red = red.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
            let nb_neg = lam_nb.iter().all(|&l| l < 0.0);
            let red_neg = lam_red.iter().all(|&l| l < 0.0);
            assert_eq!(nb_neg, red_neg, "ψ = {psi}");
        }
    }
}
