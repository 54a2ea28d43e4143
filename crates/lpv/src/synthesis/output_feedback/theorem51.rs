//! **Theorem 5.1** (robust H∞ analysis of the closed loop (5.26)), in the
//! corrected block order of docs/theory/ch5.md#thm-5-1:
//!
//! ```text
//!          ⎡ He(P Āᵢⱼ)   P B̄    C̄ⱼᵀ   ε₁ P H̄   Ēᵢᵀ  ⎤
//!          ⎢    ∗       −γ² I    0      0       0   ⎥
//!   Π̄ᵢⱼ =  ⎢    ∗         ∗     −I      0       0   ⎥ ,   Π̄ᵢᵢ ≺ 0,  Π̄ᵢⱼ + Π̄ⱼᵢ ≺ 0 (i < j),  P ≻ 0.
//!          ⎢    ∗         ∗      ∗    −ε₁ I     0   ⎥
//!          ⎣    ∗         ∗      ∗      ∗     −ε₁ I ⎦
//! ```
//!
//! With `P` and `ε₁` both unknown the block `ε₁ P H̄` is bilinear.  The
//! congruence `T = diag(I, I, I, τ I, τ I)`, `τ = 1/ε₁`, which does not
//! depend on `(i, j)`, gives the equivalent LMI in `(P, τ, γ²)`
//!
//! ```text
//!   Ωᵢⱼ = T Π̄ᵢⱼ T = [He(P Āᵢⱼ), P B̄, C̄ⱼᵀ, P H̄, τ Ēᵢᵀ;  ∗, −γ² I, 0, 0, 0;  …;  ∗, …, −τ I, 0;  ∗, …, −τ I],
//! ```
//!
//! solved by [`analyse`] (minimum `γ` for a fixed controller).
//! [`theorem51_margins`] evaluates `Π̄ᵢⱼ` itself at a given `(P, ε₁, γ)`,
//! e.g. at the `P` rebuilt from a synthesis (T5.6, docs/theory/ch5.md#checks).
//!
//! The book's printed ordering (`−I` in the disturbance slot, `−γ² I` in
//! the output slot) is [`BlockOrder::Book`]: feasible with `(P, ε₁)` iff the
//! corrected one is with `(γ² P, ε₁/γ²)` (T5.10, docs/theory/ch5.md#checks).

use faer::Mat;
use lpvev_lmi::{block, Certificate, Expr, Problem, Settings, Star};

use super::controller::DynamicController;
use super::plant::OutputFeedbackPlant;
use crate::error::LpvError;
use crate::synthesis::Relaxation;

const RECIPE: &str = "robust H∞ analysis of the dynamic output-feedback loop (Thm 5.1)";

/// Which diagonal ordering of Theorem 5.1 to build.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BlockOrder {
    /// `−γ² I` in the disturbance slot, `−I` in the output slot (docs/theory/ch5.md#thm-5-1).
    #[default]
    Corrected,
    /// The book's printed order: `−I` and `−γ² I` swapped.
    Book,
}

/// The closed-loop vertex data `Āᵢⱼ`, `B̄`, `C̄ⱼ`, `H̄`, `Ēᵢ` (5.27).
pub(crate) struct LoopVertices {
    pub a: Vec<Vec<Mat<f64>>>,
    pub b: Mat<f64>,
    pub c: Vec<Mat<f64>>,
    pub h: Mat<f64>,
    pub e: Vec<Mat<f64>>,
}

pub(crate) fn loop_vertices(
    plant: &OutputFeedbackPlant,
    k: &DynamicController,
    effort_weight: f64,
) -> LoopVertices {
    let (n, m, nd, _, nz, q) = plant.dims();
    let nk = k.order();
    let nv = plant.nvertices();
    let (b, c1, c2) = (plant.b(), plant.c1(), plant.c2());
    let stack = |a11: &Mat<f64>, a12: &Mat<f64>, a21: &Mat<f64>, a22: &Mat<f64>| {
        let (r1, c1n) = (a11.nrows(), a11.ncols());
        Mat::from_fn(r1 + a21.nrows(), c1n + a12.ncols(), |r, c| {
            match (r < r1, c < c1n) {
                (true, true) => a11[(r, c)],
                (true, false) => a12[(r, c - c1n)],
                (false, true) => a21[(r - r1, c)],
                (false, false) => a22[(r - r1, c - c1n)],
            }
        })
    };
    let a = (0..nv)
        .map(|i| {
            (0..nv)
                .map(|j| {
                    stack(
                        &(plant.a0(i) + b * &k.dk * c1),
                        &(b * &k.ck[j]),
                        &(&k.bk[j] * c1),
                        &k.ak[i][j],
                    )
                })
                .collect()
        })
        .collect();
    let rows = nz + if effort_weight > 0.0 { m } else { 0 };
    let c = (0..nv)
        .map(|j| {
            let ux = faer::Scale(effort_weight) * (&k.dk * c1);
            let uk = faer::Scale(effort_weight) * &k.ck[j];
            Mat::from_fn(rows, n + nk, |r, cc| match (r < nz, cc < n) {
                (true, true) => c2[(r, cc)],
                (true, false) => 0.0,
                (false, true) => ux[(r - nz, cc)],
                (false, false) => uk[(r - nz, cc - n)],
            })
        })
        .collect();
    let bb = Mat::from_fn(
        n + nk,
        nd,
        |r, cc| if r < n { plant.b1()[(r, cc)] } else { 0.0 },
    );
    let h = Mat::from_fn(
        n + nk,
        q,
        |r, cc| if r < n { plant.h()[(r, cc)] } else { 0.0 },
    );
    let e = (0..nv)
        .map(|i| {
            Mat::from_fn(
                q,
                n + nk,
                |r, cc| if cc < n { plant.e1(i)[(r, cc)] } else { 0.0 },
            )
        })
        .collect();
    LoopVertices { a, b: bb, c, h, e }
}

/// `Ωᵢⱼ` with `P`, `τ = 1/ε₁`, `μ = γ²` as expressions (variables or constants).
fn omega(
    v: &LoopVertices,
    i: usize,
    j: usize,
    p: &Expr,
    tau: &Expr,
    mu: &Expr,
    order: BlockOrder,
) -> Expr {
    let nd = v.b.ncols();
    let nz = v.c[j].nrows();
    let q = v.h.ncols();
    let (d_slot, z_slot) = match order {
        BlockOrder::Corrected => (-mu.times(&Mat::identity(nd, nd)), -Expr::identity(nz)),
        BlockOrder::Book => (-Expr::identity(nd), -mu.times(&Mat::identity(nz, nz))),
    };
    let eq = Mat::<f64>::identity(q, q);
    #[rustfmt::skip]
    let m = block![
        [(p * &v.a[i][j]).he(), p * &v.b,        v.c[j].transpose().to_owned(), p * &v.h,           tau.times(&v.e[i].transpose().to_owned())],
        [Star,                  d_slot,          Mat::zeros(nd, nz),            Mat::zeros(nd, q),  Mat::zeros(nd, q)],
        [Star,                  Star,            z_slot,                          Mat::zeros(nz, q),  Mat::zeros(nz, q)],
        [Star,                  Star,            Star,                          -tau.times(&eq),    Mat::zeros(q, q)],
        [Star,                  Star,            Star,                          Star,               -tau.times(&eq)],
    ];
    m
}

/// `λmax` of every LMI of Theorem 5.1 at given `(P, ε₁, γ)`, and `λmin(P)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Theorem51Margins {
    /// `(name, λmax)` for `Π̄ᵢᵢ` and `Π̄ᵢⱼ + Π̄ⱼᵢ` (`i < j`).
    pub lmis: Vec<(String, f64)>,
    /// `λmin(P)`.
    pub p_min_eigenvalue: f64,
}

impl Theorem51Margins {
    /// Largest `λmax` over the LMIs.
    pub fn worst(&self) -> f64 {
        self.lmis
            .iter()
            .map(|l| l.1)
            .fold(f64::NEG_INFINITY, f64::max)
    }
    /// Every `Π̄ ≺ 0` and `P ≻ 0`.
    pub fn holds(&self) -> bool {
        self.worst() < 0.0 && self.p_min_eigenvalue > 0.0
    }
}

fn sym_eigs(m: &Mat<f64>) -> Result<Vec<f64>, LpvError> {
    let n = m.nrows();
    let s = Mat::from_fn(n, n, |i, j| 0.5 * (m[(i, j)] + m[(j, i)]));
    s.self_adjoint_eigenvalues(faer::Side::Lower).map_err(|_| {
        LpvError::Lti(crate::lti::LtiError::NoConvergence {
            what: "symmetric eigenvalues",
        })
    })
}

/// Evaluates `Π̄ᵢⱼ` (in the given order) at `(P, ε₁, γ)` for the closed loop
/// of `controller` with effort weight `w_u` (SI) and returns the margins.
pub fn theorem51_margins(
    plant: &OutputFeedbackPlant,
    controller: &DynamicController,
    effort_weight: f64,
    p: &Mat<f64>,
    epsilon1: f64,
    gamma: f64,
    order: BlockOrder,
) -> Result<Theorem51Margins, LpvError> {
    if !(epsilon1.is_finite() && epsilon1 > 0.0) {
        return Err(LpvError::Parameter {
            field: "epsilon1",
            value: epsilon1,
            reason: "must be finite and > 0",
        });
    }
    let v = loop_vertices(plant, controller, effort_weight);
    let nv = plant.nvertices();
    let (pe, tau, mu) = (
        Expr::from(p),
        Expr::scalar(1.0 / epsilon1),
        Expr::scalar(gamma * gamma),
    );
    let q = v.h.ncols();
    let eval = |i: usize, j: usize| -> Result<Mat<f64>, LpvError> {
        let mut m = omega(&v, i, j, &pe, &tau, &mu, order)
            .evaluate(&[])
            .map_err(|e| LpvError::from_lmi(RECIPE, e))?;
        // Undo the congruence T: scale the last 2q rows and columns by ε₁.
        let dim = m.nrows();
        for r in 0..dim {
            for c in 0..dim {
                let fr = if r >= dim - 2 * q { epsilon1 } else { 1.0 };
                let fc = if c >= dim - 2 * q { epsilon1 } else { 1.0 };
                m[(r, c)] *= fr * fc;
            }
        }
        Ok(m)
    };
    let mut lmis = Vec::new();
    for i in 0..nv {
        let lmax = |m: &Mat<f64>| sym_eigs(m).map(|e| e.last().copied().unwrap_or(f64::NAN));
        lmis.push((format!("Π̄{0}{0}", i + 1), lmax(&eval(i, i)?)?));
        for j in i + 1..nv {
            let s = eval(i, j)? + eval(j, i)?;
            lmis.push((
                format!("Π̄{}{} + Π̄{}{}", i + 1, j + 1, j + 1, i + 1),
                lmax(&s)?,
            ));
        }
    }
    let p_min_eigenvalue = sym_eigs(p)?.first().copied().unwrap_or(f64::NAN);
    Ok(Theorem51Margins {
        lmis,
        p_min_eigenvalue,
    })
}

/// The result of [`analyse`]: the smallest `γ` Theorem 5.1 certifies for a
/// fixed controller, with its `P`, `ε₁` and the LMI certificate.
#[derive(Clone, Debug)]
pub struct Theorem51Analysis {
    /// Certified `γ`.
    pub gamma: f64,
    /// `ε₁ = 1/τ` at the optimum.
    pub epsilon1: f64,
    /// The Lyapunov matrix.
    pub p: Mat<f64>,
    /// The LMI certificate (every constraint re-checked in f64).
    pub certificate: Certificate,
}

/// Minimises `γ²` subject to Theorem 5.1 (congruent form `Ωᵢⱼ`) for the
/// closed loop of `controller`; `Err` if infeasible or the certificate fails.
pub fn analyse(
    plant: &OutputFeedbackPlant,
    controller: &DynamicController,
    effort_weight: f64,
    order: BlockOrder,
    settings: &Settings,
) -> Result<Theorem51Analysis, LpvError> {
    let wrap = |e| LpvError::from_lmi(RECIPE, e);
    let v = loop_vertices(plant, controller, effort_weight);
    let dim = v.a[0][0].nrows();
    let mut lmi = Problem::new();
    let p = lmi.symmetric("P", dim);
    let tau = lmi.scalar("τ = 1/ε₁");
    let mu = lmi.scalar("γ²");
    lmi.positive_definite("P ≻ 0", &p).map_err(wrap)?;
    Relaxation::Standard
        .impose(&mut lmi, "Thm 5.1", plant.nvertices(), |i, j| {
            omega(&v, i, j, &p, &tau, &mu, order)
        })
        .map_err(wrap)?;
    lmi.minimise(&mu).map_err(wrap)?;
    let sol = lmi.solve(settings).map_err(wrap)?;
    let tau_v = sol.scalar(&tau).map_err(wrap)?;
    let mu_v = sol.scalar(&mu).map_err(wrap)?;
    let certificate = sol.certificate().clone();
    if !certificate.holds() {
        return Err(LpvError::CertificateFailed {
            recipe: RECIPE,
            reason: format!("LMI {:?}", certificate.first_failure().map(|e| &e.name)),
        });
    }
    Ok(Theorem51Analysis {
        gamma: mu_v.max(0.0).sqrt(),
        epsilon1: 1.0 / tau_v,
        p: sol.value(&p).map_err(wrap)?,
        certificate,
    })
}
