//! Block-diagonal linear algebra of the method: the maps `𝒜x = Σ xᵢFᵢ`
//! and `𝒜*Y = (⟨Fᵢ, Y⟩)ᵢ`, norms and inner products over the blocks.

use super::cone::BlockMat;
use crate::problem::{Block, BlockSparse, Problem};
use faer::Mat;

pub(super) fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `Σ xᵢ Fᵢ` per block.
pub(super) fn apply_a(p: &Problem, x: &[f64], template: &[BlockMat]) -> Vec<BlockMat> {
    let mut out: Vec<BlockMat> = template.iter().map(BlockMat::zeros_like).collect();
    for (xi, fi) in x.iter().zip(&p.f) {
        if *xi == 0.0 {
            continue;
        }
        for (b, s) in &fi.parts {
            out[b.to_owned()].add_sparse(*xi, s);
        }
    }
    out
}

/// `(⟨Fᵢ, Y⟩)ᵢ`.
pub(super) fn apply_at(p: &Problem, y: &[BlockMat]) -> Vec<f64> {
    p.f.iter()
        .map(|fi| fi.parts.iter().map(|(b, s)| y[*b].inner_sparse(s)).sum())
        .collect()
}

pub(super) fn norm_blocks(a: &[BlockMat]) -> f64 {
    a.iter().map(BlockMat::norm_sq).sum::<f64>().sqrt()
}

pub(super) fn inner_blocks(a: &[BlockMat], b: &[BlockMat]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x.inner(y)).sum()
}

pub(super) fn dense_blocks(p: &Problem, f: &BlockSparse) -> Vec<BlockMat> {
    let mut out: Vec<BlockMat> = p
        .blocks
        .iter()
        .map(|b| match *b {
            Block::Psd(n) => BlockMat::Psd(Mat::zeros(n, n)),
            Block::Diagonal(n) => BlockMat::Diag(vec![0.0; n]),
        })
        .collect();
    for (b, s) in &f.parts {
        out[*b].add_sparse(1.0, s);
    }
    out
}

pub(super) fn combine(a: &[BlockMat], alpha: f64, b: &[BlockMat]) -> Vec<BlockMat> {
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            let mut z = x.clone();
            z.axpby(1.0, alpha, y);
            z
        })
        .collect()
}

/// `a · b`.
pub(super) fn scaled(b: &BlockMat, a: f64) -> BlockMat {
    let mut c = b.clone();
    c.scale(a);
    c
}
