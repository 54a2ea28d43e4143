//! Equilibration of a problem before the solve: every `Fᵢ` scaled to unit
//! Frobenius norm, `F₀` and `c` divided by `max(1, ‖·‖)`, with the factors
//! that map the scaled iterate back.

use super::ops::norm;
use crate::problem::{BlockSparse, Problem};

/// The problem after variable and data scaling, with the factors to undo it.
pub(super) struct ScaledProblem<'a> {
    pub(super) original: &'a Problem,
    pub(super) p: Problem,
    /// `x_i = beta · d_i · x̂_i`.
    pub(super) d: Vec<f64>,
    /// `F̂₀ = F₀ / beta`, `S = beta · Ŝ`.
    pub(super) beta: f64,
    /// `ĉ = d ⊙ c / zeta`, `Y = zeta · Ŷ`.
    pub(super) zeta: f64,
}

/// The scaling that equilibrates a problem: `F̂ᵢ = dᵢFᵢ` (unit Frobenius
/// norm), `F̂₀ = F₀/β`, `ĉ = d ⊙ c / ζ`, so that `x = β d ⊙ x̂`, `S = βŜ`,
/// `Y = ζŶ`.
pub(crate) struct Equilibration {
    pub d: Vec<f64>,
    pub beta: f64,
    pub zeta: f64,
}

impl Equilibration {
    pub(crate) fn of(p: &Problem) -> Self {
        let d: Vec<f64> =
            p.f.iter()
                .map(|fi| {
                    let n = fi.frobenius_norm();
                    if n > 0.0 {
                        1.0 / n
                    } else {
                        1.0
                    }
                })
                .collect();
        let beta = p.f0.frobenius_norm().max(1.0);
        let dc: Vec<f64> = p.c.iter().zip(&d).map(|(c, d)| c * d).collect();
        let zeta = norm(&dc).max(1.0);
        Equilibration { d, beta, zeta }
    }
}

impl<'a> ScaledProblem<'a> {
    pub(super) fn new(original: &'a Problem) -> Self {
        let Equilibration { d, beta, zeta } = Equilibration::of(original);
        let mut p = original.clone();
        for (fi, di) in p.f.iter_mut().zip(&d) {
            scale_block_sparse(fi, *di);
        }
        scale_block_sparse(&mut p.f0, 1.0 / beta);
        p.c = p.c.iter().zip(&d).map(|(c, d)| c * d / zeta).collect();
        ScaledProblem {
            original,
            p,
            d,
            beta,
            zeta,
        }
    }
}

pub(super) fn scale_block_sparse(f: &mut BlockSparse, alpha: f64) {
    for (_, s) in &mut f.parts {
        for e in &mut s.entries {
            e.2 *= alpha;
        }
    }
}
