//! The LMIs of Theorem 2.4 at a fixed `λ` (Corollary 2.1's convex
//! problem): the variables, the scalar bounds and the vertex blocks
//! `Ψᵢⱼ` (module doc of [`super`]).

use faer::Mat;
use lpvev_lmi::{Certificate, Entry, Expr, LmiError, Problem};

use super::{SmoOptions, SmoProblem, RECIPE};
use crate::error::LpvError;

/// One LMI solution at a fixed `λ`.
pub(super) struct Solved {
    pub(super) lambda: f64,
    pub(super) gamma: f64,
    pub(super) p: Mat<f64>,
    pub(super) f: Vec<Mat<f64>>,
    pub(super) l_hat: Vec<Mat<f64>>,
    pub(super) psi: [f64; 3],
    pub(super) psi5: Vec<f64>,
    pub(super) lmi: Certificate,
}

/// The decision variables of Theorem 2.4.
struct Vars {
    /// `P ≻ 0` (nx × nx).
    p: Expr,
    /// Slack matrices `Fᵢ`, one per vertex.
    f: Vec<Expr>,
    /// `L̂ᵢ = FᵢLᵢ`, one per vertex.
    lh: Vec<Expr>,
    /// `μ = γ²`, minimised.
    mu: Expr,
    psi1: Option<Expr>,
    psi2: Option<Expr>,
    psi3: Expr,
    psi5: Vec<Expr>,
}

/// Theorem 2.4 at a fixed `λ` (Corollary 2.1's convex problem).
pub(super) fn solve_fixed_lambda(
    problem: &SmoProblem,
    options: &SmoOptions,
    delta3: &[f64],
    zeta: &[f64],
    lambda: f64,
) -> Result<Solved, LpvError> {
    let wrap = |e| LpvError::from_lmi(RECIPE, e);
    let n = problem.sys.nvertices();
    let mut lmi = Problem::new();
    let vars = declare(&mut lmi, problem, options, delta3, zeta).map_err(wrap)?;
    let psi_ij =
        |i: usize, j: usize| psi_block(problem, options, &vars, delta3, zeta, lambda, i, j);
    options
        .relaxation
        .impose(&mut lmi, "Ψ", n, psi_ij)
        .map_err(wrap)?;
    let Vars {
        p,
        f,
        lh,
        mu,
        psi1,
        psi2,
        psi3,
        psi5,
    } = vars;
    lmi.minimise(&mu).map_err(wrap)?;
    let sol = lmi.solve(&options.settings).map_err(wrap)?;
    let val = |e: &Expr| sol.value(e).map_err(wrap);
    let sc = |e: &Expr| sol.scalar(e).map_err(wrap);
    Ok(Solved {
        lambda,
        gamma: sc(&mu)?.max(0.0).sqrt(),
        p: val(&p)?,
        f: f.iter().map(val).collect::<Result<_, _>>()?,
        l_hat: lh.iter().map(val).collect::<Result<_, _>>()?,
        psi: [
            psi1.as_ref().map_or(Ok(0.0), sc)?,
            psi2.as_ref().map_or(Ok(0.0), sc)?,
            sc(&psi3)?,
        ],
        psi5: psi5.iter().map(sc).collect::<Result<_, _>>()?,
        lmi: sol.certificate().clone(),
    })
}

/// Declares the variables and adds `P ≻ 0` and the scalar bounds
/// (`ψ₁ ≥ 1e-9`, `ψ₂ − ψ₁ ≥ 1e-6` or `ψ₂ = ψ₁(1 + 1/ψ₄)`, `ψ₃ ≥ ψ₃,min`,
/// `ψ₅,ᵢ ≥ ψ₅,min`); `ψ₁`, `ψ₂` exist only with some `ζᵢ > 0`, the `ψ₅,ᵢ`
/// only with some `δ₃ᵢ > 0`.
fn declare(
    lmi: &mut Problem,
    problem: &SmoProblem,
    options: &SmoOptions,
    delta3: &[f64],
    zeta: &[f64],
) -> Result<Vars, LmiError> {
    let sys = &problem.sys;
    let n = sys.nvertices();
    let (nx, _, _, ny) = sys.dims();
    let with_zeta = zeta.iter().any(|&z| z > 0.0);
    let with_delta3 = delta3.iter().any(|&d| d > 0.0);
    let p = lmi.symmetric("P", nx);
    let f: Vec<Expr> = (0..n)
        .map(|i| lmi.full(&format!("F{}", i + 1), nx, nx))
        .collect();
    let lh: Vec<Expr> = (0..n)
        .map(|i| lmi.full(&format!("L̂{}", i + 1), nx, ny))
        .collect();
    let mu = lmi.scalar("μ = γ²");
    let psi3 = lmi.scalar("ψ₃");
    let (psi1, psi2) = if with_zeta {
        let psi1 = lmi.scalar("ψ₁");
        let psi2 = match options.psi4 {
            Some(psi4) => psi1.scale(1.0 + 1.0 / psi4),
            None => {
                let psi2 = lmi.scalar("ψ₂");
                lmi.greater_equal("ψ₂ − ψ₁ ≥ 1e-6", &(&psi2 - &psi1), &Expr::scalar(1e-6))?;
                psi2
            }
        };
        lmi.greater_equal("ψ₁ ≥ 1e-9", &psi1, &Expr::scalar(1e-9))?;
        (Some(psi1), Some(psi2))
    } else {
        (None, None)
    };
    let psi5: Vec<Expr> = if with_delta3 {
        (0..n)
            .map(|i| lmi.scalar(&format!("ψ₅,{}", i + 1)))
            .collect()
    } else {
        vec![]
    };
    lmi.positive_definite("P ≻ 0", &p)?;
    lmi.greater_equal("ψ₃ ≥ ψ₃,min", &psi3, &Expr::scalar(options.psi3_min))?;
    for (i, s) in psi5.iter().enumerate() {
        lmi.greater_equal(
            &format!("ψ₅,{} ≥ min", i + 1),
            s,
            &Expr::scalar(options.psi5_min),
        )?;
    }
    Ok(Vars {
        p,
        f,
        lh,
        mu,
        psi1,
        psi2,
        psi3,
        psi5,
    })
}

/// `Ψᵢⱼ` of (2.21) at `λ`: the 7 × 7 block matrix, with block 5 dropped
/// when every `ζᵢ = 0` and blocks 6–7 when every `δ₃ⱼ = 0`.
#[allow(clippy::too_many_arguments)]
fn psi_block(
    problem: &SmoProblem,
    options: &SmoOptions,
    vars: &Vars,
    delta3: &[f64],
    zeta: &[f64],
    lambda: f64,
    i: usize,
    j: usize,
) -> Expr {
    let sys = &problem.sys;
    let v = sys.vertices();
    let (nx, nu, _, _) = sys.dims();
    let nv = v[0].f.ncols();
    let nnu = nu + nv;
    let nz = problem.g.nrows();
    let with_zeta = zeta.iter().any(|&z| z > 0.0);
    let with_delta3 = delta3.iter().any(|&d| d > 0.0);
    // `Cⱼ`: the blocks carry `L̂ᵢ Cⱼ` like `Fᵢ Aⱼ`, so the double sum is
    // `F(α̂)A(α̂) − L̂(α̂)C(α̂)` (docs/theory/ch2.md#measurements); for a constant
    // `C` every `Cⱼ` is the same matrix.
    let (c, d) = (&v[j].c, &v[0].f);
    let (p, f, lh, mu) = (&vars.p, &vars.f, &vars.lh, &vars.mu);
    let (psi1, psi2, psi3, psi5) = (&vars.psi1, &vars.psi2, &vars.psi3, &vars.psi5);
    let eye = |k: usize| Mat::<f64>::identity(k, k);
    let gt = problem.g.transpose().to_owned();
    let ct = c.transpose().to_owned();
    let aj = &v[j].a;
    let mut l2 = (&f[i] * aj - &lh[i] * c).he() + psi3.times(&eye(nx));
    if let Some(psi2) = &psi2 {
        l2 = l2 + psi2.times(&eye(nx)).scale(zeta[i] * zeta[i]);
    }
    if options.decay_rate > 0.0 {
        l2 = l2 + p.scale(2.0 * options.decay_rate);
    }
    let l3 = p - &f[i]
        + (&aj.transpose().to_owned() * &f[i].transpose() - &ct * &lh[i].transpose()).scale(lambda);
    let lhd = &lh[i] * d;
    let b13 = Expr::hstack(&[&Expr::zeros(nx, nu), &(-&lhd)]);
    let b23 = Expr::hstack(&[&Expr::zeros(nx, nu), &lhd.scale(-lambda)]);
    let blk = |e: Expr| Entry::Block(e);
    let z = || Entry::Zero;
    let s = || Entry::Star;
    let (b16, b26, b37, m6) = if with_delta3 {
        let b1t = Mat::from_fn(
            nnu,
            nx,
            |r, col| if r < nu { v[j].b[(col, r)] } else { 0.0 },
        );
        (
            blk(f[i].scale(delta3[j])),
            blk(f[i].scale(lambda * delta3[j])),
            blk(psi5[i].times(&b1t)),
            blk(-psi5[i].times(&eye(nx))),
        )
    } else {
        (z(), z(), z(), z())
    };
    let m5 = match &psi1 {
        Some(psi1) => blk(-psi1.times(&eye(nx))),
        None => z(),
    };
    let rows: Vec<Vec<Entry>> = vec![
        vec![
            blk(l2),
            blk(l3),
            blk(b13),
            blk(Expr::from(&gt)),
            blk(p.clone()),
            b16,
            z(),
        ],
        vec![
            s(),
            blk(-(&f[i] + f[i].transpose()).scale(lambda)),
            blk(b23),
            z(),
            z(),
            b26,
            z(),
        ],
        vec![s(), s(), blk(-mu.times(&eye(nnu))), z(), z(), z(), b37],
        vec![s(), s(), s(), blk(-Expr::identity(nz)), z(), z(), z()],
        vec![s(), s(), s(), s(), m5, z(), z()],
        vec![s(), s(), s(), s(), s(), m6.clone(), z()],
        vec![s(), s(), s(), s(), s(), s(), m6],
    ];
    let keep: Vec<usize> = (0..7)
        .filter(|&k| (k != 4 || with_zeta) && (k < 5 || with_delta3))
        .collect();
    let rows = keep
        .iter()
        .map(|&r| keep.iter().map(|&col| rows[r][col].clone()).collect())
        .collect();
    Expr::blocks(rows)
}
