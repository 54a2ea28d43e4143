//! The linearising change of variables of Theorem 5.2 and its inverse, the
//! controller reconstruction (5.41) (docs/theory/ch5.md#thm-5-2, #reconstruction).
//!
//! Partition (docs/theory/ch5.md#thm-5-2, the only one consistent with the book's formulas):
//! `P = [R N; Nᵀ W]`, `P⁻¹ = [S M; Mᵀ V]`, so `M Nᵀ = I − S R`,
//! `F₁ = [S I; Mᵀ 0]`, `F₂ = [I R; 0 Nᵀ]`, `P F₁ = F₂`.
//!
//! ```text
//!   Âᵢⱼ = R (A₀ᵢ + B D_k C₁) S + N B_kj C₁ S + R B C_kj Mᵀ + N A_kij Mᵀ
//!   B̂ⱼ  = R B D_k + N B_kj,     Ĉⱼ = D_k C₁ S + C_kj Mᵀ,     D̂ = D_k
//! ```
//!
//! Reconstruction with `I − S R = U Σ Vᵀ`, `M = U Σ^½`, `N = V Σ^½`
//! ([`Factorisation::Svd`]) or `M = I`, `N = (I − S R)ᵀ`
//! ([`Factorisation::IdentityM`]); the two differ by a constant change of
//! the controller's state coordinates only.  The book's last term of the
//! `A_kij` formula, `N⁻¹ R B₀ᵢ C_kj`, is `N⁻¹ R B C_kj` (there is no `B₀ᵢ`).

use faer::Mat;

use super::controller::DynamicController;
use super::plant::OutputFeedbackPlant;
use crate::error::LpvError;
use crate::synthesis::{left_divide, right_divide};

const RECIPE: &str = "dynamic output feedback, controller reconstruction (5.41)";

/// The new variables of Theorem 5.2 together with `R`, `S`.
#[derive(Clone, Debug, PartialEq)]
pub struct Hats {
    /// `Âᵢⱼ`, indexed `[i][j]`.
    pub a: Vec<Vec<Mat<f64>>>,
    /// `B̂ⱼ`.
    pub b: Vec<Mat<f64>>,
    /// `Ĉⱼ`.
    pub c: Vec<Mat<f64>>,
    /// `D̂`.
    pub d: Mat<f64>,
    /// `R` (upper-left block of `P`).
    pub r: Mat<f64>,
    /// `S` (upper-left block of `P⁻¹`).
    pub s: Mat<f64>,
}

/// How `M Nᵀ = I − S R` is factorised.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Factorisation {
    /// `I − S R = U Σ Vᵀ`, `M = U Σ^½`, `N = V Σ^½` (the book's choice).
    #[default]
    Svd,
    /// `M = I`, `N = (I − S R)ᵀ`.
    IdentityM,
}

/// The reconstructed controller with the factors and the Lyapunov matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct Reconstruction {
    /// The controller (5.41).
    pub controller: DynamicController,
    /// `M`.
    pub m: Mat<f64>,
    /// `N`.
    pub n: Mat<f64>,
    /// `P = F₂ F₁⁻¹` (docs/theory/ch5.md#reconstruction (4)), symmetrised.
    pub p: Mat<f64>,
    /// 2-norm condition number of `I − S R`.
    pub cond_i_minus_sr: f64,
}

/// The hats of a given controller for given `R`, `S`, `M`, `N` (used by
/// the round-trip tests; `N` must satisfy `M Nᵀ = I − S R`).
pub fn change_of_variables(
    plant: &OutputFeedbackPlant,
    k: &DynamicController,
    r: &Mat<f64>,
    s: &Mat<f64>,
    m: &Mat<f64>,
    n: &Mat<f64>,
) -> Hats {
    let (b, c1) = (plant.b(), plant.c1());
    let mt = m.transpose().to_owned();
    let nv = plant.nvertices();
    let a = (0..nv)
        .map(|i| {
            (0..nv)
                .map(|j| {
                    let a_cl = plant.a0(i) + b * &k.dk * c1;
                    r * &a_cl * s
                        + n * &k.bk[j] * c1 * s
                        + r * b * &k.ck[j] * &mt
                        + n * &k.ak[i][j] * &mt
                })
                .collect()
        })
        .collect();
    Hats {
        a,
        b: (0..nv).map(|j| r * b * &k.dk + n * &k.bk[j]).collect(),
        c: (0..nv).map(|j| &k.dk * c1 * s + &k.ck[j] * &mt).collect(),
        d: k.dk.clone(),
        r: r.clone(),
        s: s.clone(),
    }
}

/// (5.41): the controller from the hats, with `M`, `N` from `I − S R`.
pub fn reconstruct(
    plant: &OutputFeedbackPlant,
    hats: &Hats,
    factorisation: Factorisation,
) -> Result<Reconstruction, LpvError> {
    let nx = hats.r.nrows();
    let isr = Mat::<f64>::identity(nx, nx) - &hats.s * &hats.r;
    let svd = isr.svd().map_err(|e| LpvError::GainRecovery {
        recipe: RECIPE,
        reason: format!("SVD of I − S R: {e:?}"),
    })?;
    let sv = svd.S().column_vector();
    let (smax, smin) = (sv[0], sv[nx - 1]);
    if smin.is_nan() || smin <= f64::EPSILON * smax * nx as f64 {
        return Err(LpvError::GainRecovery {
            recipe: RECIPE,
            reason: format!("I − S R is singular (σ = {smax:e} … {smin:e})"),
        });
    }
    let cond = smax / smin;
    let (m, n) = match factorisation {
        Factorisation::Svd => {
            let half = Mat::from_fn(nx, nx, |i, j| if i == j { sv[i].sqrt() } else { 0.0 });
            (svd.U() * &half, svd.V() * &half)
        }
        Factorisation::IdentityM => (Mat::identity(nx, nx), isr.transpose().to_owned()),
    };
    let (b, c1) = (plant.b(), plant.c1());
    let (r, s) = (&hats.r, &hats.s);
    let mt = m.transpose().to_owned();
    let dk = hats.d.clone();
    let nv = plant.nvertices();
    let mut ck = Vec::with_capacity(nv);
    let mut bk = Vec::with_capacity(nv);
    for j in 0..nv {
        ck.push(right_divide(RECIPE, &(&hats.c[j] - &dk * c1 * s), &mt)?);
        bk.push(left_divide(RECIPE, &n, &(&hats.b[j] - r * b * &dk))?);
    }
    let mut ak = Vec::with_capacity(nv);
    for i in 0..nv {
        let mut row = Vec::with_capacity(nv);
        for j in 0..nv {
            let a_cl = plant.a0(i) + b * &dk * c1;
            let inner = &hats.a[i][j] - r * &a_cl * s - &n * &bk[j] * c1 * s - r * b * &ck[j] * &mt;
            let x = left_divide(RECIPE, &n, &inner)?;
            row.push(right_divide(RECIPE, &x, &mt)?);
        }
        ak.push(row);
    }
    let p = lyapunov_matrix(r, s, &m, &n)?;
    Ok(Reconstruction {
        controller: DynamicController {
            ak,
            bk,
            ck,
            dk,
            map: plant.map().clone(),
        },
        m,
        n,
        p,
        cond_i_minus_sr: cond,
    })
}

/// `P = F₂ F₁⁻¹` with `F₁ = [S I; Mᵀ 0]`, `F₂ = [I R; 0 Nᵀ]`, symmetrised
/// (its asymmetry is round-off when `M Nᵀ = I − S R`).
pub fn lyapunov_matrix(
    r: &Mat<f64>,
    s: &Mat<f64>,
    m: &Mat<f64>,
    n: &Mat<f64>,
) -> Result<Mat<f64>, LpvError> {
    let nx = r.nrows();
    let f1 = Mat::from_fn(2 * nx, 2 * nx, |i, j| match (i < nx, j < nx) {
        (true, true) => s[(i, j)],
        (true, false) => f64::from(u8::from(i == j - nx)),
        (false, true) => m[(j, i - nx)],
        (false, false) => 0.0,
    });
    let f2 = Mat::from_fn(2 * nx, 2 * nx, |i, j| match (i < nx, j < nx) {
        (true, true) => f64::from(u8::from(i == j)),
        (true, false) => r[(i, j - nx)],
        (false, true) => 0.0,
        (false, false) => n[(j - nx, i - nx)],
    });
    let p = right_divide(RECIPE, &f2, &f1)?;
    Ok(Mat::from_fn(2 * nx, 2 * nx, |i, j| {
        0.5 * (p[(i, j)] + p[(j, i)])
    }))
}
