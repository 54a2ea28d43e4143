//! Shared helpers of the integration tests.
#![allow(dead_code)]

use faer::Mat;
use rand::{rngs::StdRng, Rng};

pub fn random(rng: &mut StdRng, r: usize, c: usize) -> Mat<f64> {
    Mat::from_fn(r, c, |_, _| rng.gen_range(-1.0..1.0))
}

pub fn mat(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

pub fn max_diff(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    assert_eq!(
        (a.nrows(), a.ncols()),
        (b.nrows(), b.ncols()),
        "shapes differ"
    );
    (a - b).norm_max()
}

/// Dense value of block `block` (order `n`) of `Σᵢ yᵢ Fᵢ − F₀` of an SDPA problem.
pub fn slack_block(p: &lpvev_sdp::Problem, y: &[f64], block: usize, n: usize) -> Mat<f64> {
    let mut s = Mat::zeros(n, n);
    let mut add = |bs: &lpvev_sdp::BlockSparse, w: f64| {
        if let Some(b) = bs.block(block) {
            for &(i, j, v) in &b.entries {
                s[(i, j)] += w * v;
                if i != j {
                    s[(j, i)] += w * v;
                }
            }
        }
    };
    add(p.f0(), -1.0);
    for (i, fi) in p.constraints().iter().enumerate() {
        add(fi, y[i]);
    }
    s
}

/// Spectral abscissa max Re λ(A).
pub fn spectral_abscissa(a: &Mat<f64>) -> f64 {
    a.eigenvalues()
        .expect("eigenvalues converge")
        .iter()
        .map(|z| z.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// γ* of the bounded-real lemma: min γ s.t. P ≻ 0 and
/// [[AᵀP + PA, PB, Cᵀ], [∗, −γI, Dᵀ], [∗, ∗, −γI]] ≺ 0.
pub fn brl_gamma(
    a: &Mat<f64>,
    b: &Mat<f64>,
    c: &Mat<f64>,
    d: &Mat<f64>,
    settings: &lpvev_lmi::Settings,
) -> Result<f64, lpvev_lmi::LmiError> {
    let (lmi, gamma) = brl_problem(a, b, c, d)?;
    lmi.solve(settings)?.scalar(&gamma)
}

/// The LMI problem of [`brl_gamma`] and its variable γ.
pub fn brl_problem(
    a: &Mat<f64>,
    b: &Mat<f64>,
    c: &Mat<f64>,
    d: &Mat<f64>,
) -> Result<(lpvev_lmi::Problem, lpvev_lmi::Expr), lpvev_lmi::LmiError> {
    use lpvev_lmi::{block, Problem, Star};
    let (n, m, p) = (a.nrows(), b.ncols(), c.nrows());
    let mut lmi = Problem::new();
    let pm = lmi.symmetric("P", n);
    let gamma = lmi.scalar("γ");
    let brl = block![
        [(&pm * a).he(), &pm * b, c.transpose().to_owned()],
        [
            Star,
            -gamma.times(&Mat::identity(m, m)),
            d.transpose().to_owned()
        ],
        [Star, Star, -gamma.times(&Mat::identity(p, p))],
    ];
    lmi.negative_definite("bounded real", &brl)?;
    lmi.positive_definite("P ≻ 0", &pm)?;
    lmi.minimise(&gamma)?;
    Ok((lmi, gamma))
}
