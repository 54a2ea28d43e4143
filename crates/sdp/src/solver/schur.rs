//! Assembly of the Schur complement `M_ij = Σ_blocks ⟨F_i, G F_j G⟩`,
//! `G = W⁻¹`, exploiting the sparsity of the data matrices.
//!
//! Per PSD block the constraint matrices are sorted by decreasing number of
//! nonzeros, and row `j` of `M` is computed against the sparser `F_i`
//! (`i` after `j`) by the cheapest of the three formulas of Fujisawa, Kojima
//! & Nakata, "Exploiting sparsity in primal-dual interior-point methods for
//! semidefinite programming", Math. Programming 79 (1997):
//!
//! * **F1** (dense `F_j`): `G F_j G` formed in full with one dense product,
//!   then `⟨F_i, ·⟩` read off the nonzeros of `F_i` — `O(nnz_j·n + n³ + Σnnz_i)`;
//! * **F2**: `F_j G` formed (`O(nnz_j·n)`), then each needed entry of
//!   `G F_j G` as one length-`n` dot product — `O(nnz_j·n + n·Σnnz_i)`;
//! * **F3** (both sparse): each needed entry as a sum over the nonzeros of
//!   `F_j` — `O(nnz_j·Σnnz_i)`.
//!
//! The choice depends only on the sparsity pattern and is made once.
//! Diagonal blocks contribute `Σ_k F_i[k] F_j[k] / w_k²`, summed row by row.

use super::cone::Scaling;
use crate::problem::{Block, Problem, SparseSym};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};

/// How many scalar-loop flops one dense matrix-product flop is worth in the
/// cost model (measured: faer's GEMM kernels against the sparse loops below).
const GEMM_SPEEDUP: f64 = 4.0;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Formula {
    F1,
    F2,
    F3,
}

struct PsdPlan {
    n: usize,
    /// `(constraint index, matrix)` by decreasing nnz.
    cons: Vec<(usize, SparseSym)>,
    formula: Vec<Formula>,
    /// Small blocks use the Gram form `M_ij = ⟨R⁻¹FᵢR⁻ᵀ, R⁻¹FⱼR⁻ᵀ⟩`, which is
    /// positive semidefinite by construction and keeps its accuracy when
    /// `W⁻¹` has a huge spread near the boundary of the cone.
    gram: bool,
}

struct DiagPlan {
    /// For each diagonal entry `k`, the constraints `(i, F_i[k])` touching it.
    rows: Vec<Vec<(usize, f64)>>,
}

enum BlockPlan {
    Psd(PsdPlan),
    Diag(DiagPlan),
}

/// The sparsity-driven plan for assembling the Schur complement.
pub struct SchurPlan {
    m: usize,
    blocks: Vec<BlockPlan>,
}

impl SchurPlan {
    pub fn new(problem: &Problem) -> SchurPlan {
        Self::with_formula(problem, None)
    }

    /// As [`SchurPlan::new`], optionally forcing one formula for every block (tests).
    fn with_formula(problem: &Problem, force: Option<Formula>) -> SchurPlan {
        let m = problem.num_vars();
        let mut blocks = Vec::with_capacity(problem.blocks().len());
        for (b, kind) in problem.blocks().iter().enumerate() {
            match *kind {
                Block::Psd(n) => {
                    let mut cons: Vec<(usize, SparseSym)> = (0..m)
                        .filter_map(|i| problem.f(i).block(b).map(|s| (i, s.clone())))
                        .collect();
                    cons.sort_by(|a, b| b.1.nnz().cmp(&a.1.nnz()).then(a.0.cmp(&b.0)));
                    let mut suffix = vec![0usize; cons.len() + 1];
                    for k in (0..cons.len()).rev() {
                        suffix[k] = suffix[k + 1] + cons[k].1.nnz();
                    }
                    let nf = n as f64;
                    let formula: Vec<Formula> = cons
                        .iter()
                        .enumerate()
                        .map(|(k, (_, fj))| {
                            let nnz_j = fj.nnz() as f64;
                            let rest = suffix[k] as f64;
                            let c1 = nnz_j * nf + 2.0 * nf * nf * nf / GEMM_SPEEDUP + rest;
                            let c2 = nnz_j * nf + 2.0 * nf * rest;
                            let c3 = 4.0 * nnz_j * rest;
                            if let Some(f) = force {
                                f
                            } else if c3 <= c1 && c3 <= c2 {
                                Formula::F3
                            } else if c2 <= c1 {
                                Formula::F2
                            } else {
                                Formula::F1
                            }
                        })
                        .collect();
                    // Cost model of both routes, in flops.
                    let formula_cost: f64 = cons
                        .iter()
                        .zip(&formula)
                        .enumerate()
                        .map(|(k, ((_, fj), f))| {
                            let nnz_j = fj.nnz() as f64;
                            let rest = suffix[k] as f64;
                            match f {
                                Formula::F1 => {
                                    nnz_j * nf + 2.0 * nf * nf * nf / GEMM_SPEEDUP + rest
                                }
                                Formula::F2 => nnz_j * nf + 2.0 * nf * rest,
                                Formula::F3 => 4.0 * nnz_j * rest,
                            }
                        })
                        .sum();
                    let kf = cons.len() as f64;
                    let nnz_total = suffix[0] as f64;
                    let gram_cost = 2.0 * nnz_total * nf
                        + (2.0 * kf * nf * nf * nf + kf * kf * nf * nf) / GEMM_SPEEDUP;
                    // The Gram form is preferred for its accuracy when it costs
                    // at most a little more, or little in absolute terms.
                    let gram =
                        force.is_none() && (gram_cost <= 1.5 * formula_cost || gram_cost <= 1e6);
                    blocks.push(BlockPlan::Psd(PsdPlan {
                        n,
                        cons,
                        formula,
                        gram,
                    }));
                }
                Block::Diagonal(n) => {
                    let mut rows = vec![Vec::new(); n];
                    for i in 0..m {
                        if let Some(s) = problem.f(i).block(b) {
                            for &(k, _, v) in &s.entries {
                                rows[k].push((i, v));
                            }
                        }
                    }
                    blocks.push(BlockPlan::Diag(DiagPlan { rows }));
                }
            }
        }
        SchurPlan { m, blocks }
    }

    /// Assembles the full symmetric `M` for the given per-block scalings.
    pub fn assemble(&self, scalings: &[Scaling]) -> Mat<f64> {
        let m = self.m;
        let mut out = Mat::<f64>::zeros(m, m);
        for (plan, scaling) in self.blocks.iter().zip(scalings) {
            match (plan, scaling) {
                (BlockPlan::Psd(p), Scaling::Psd { g, rinv, .. }) => {
                    if p.gram {
                        assemble_psd_gram(p, rinv, &mut out)
                    } else {
                        assemble_psd(p, g, &mut out)
                    }
                }
                (BlockPlan::Diag(p), Scaling::Diag { w, .. }) => {
                    for (k, row) in p.rows.iter().enumerate() {
                        let d = 1.0 / (w[k] * w[k]);
                        for (a, &(i, vi)) in row.iter().enumerate() {
                            for &(j, vj) in &row[..=a] {
                                let (hi, lo) = if i >= j { (i, j) } else { (j, i) };
                                out[(hi, lo)] += d * vi * vj;
                            }
                        }
                    }
                }
                _ => unreachable!("plan and scaling kinds always match"),
            }
        }
        for j in 0..m {
            for i in 0..j {
                out[(i, j)] = out[(j, i)];
            }
        }
        out
    }
}

/// Adds `v` to the lower-triangle slot of the (unordered) pair `(i, j)`.
#[inline]
fn add_lower(out: &mut Mat<f64>, i: usize, j: usize, v: f64) {
    let (hi, lo) = if i >= j { (i, j) } else { (j, i) };
    out[(hi, lo)] += v;
}

/// Writes `F G` (= (G F)ᵀ for symmetric `F`, `G`) into `dst[:, offset..offset + n]`.
fn fill_fg(f: &SparseSym, g: &Mat<f64>, dst: &mut Mat<f64>, offset: usize) {
    let n = g.nrows();
    for s in 0..n {
        let gs = g.col_as_slice(s);
        let col = dst.col_as_slice_mut(offset + s);
        col.iter_mut().for_each(|v| *v = 0.0);
        for &(p, q, v) in &f.entries {
            col[p] += v * gs[q];
            if p != q {
                col[q] += v * gs[p];
            }
        }
    }
}

fn assemble_psd(plan: &PsdPlan, g: &Mat<f64>, out: &mut Mat<f64>) {
    let n = plan.n;
    let mut qt = Mat::<f64>::zeros(n, n);
    let mut gj = Mat::<f64>::zeros(n, n);
    for (k, (j, fj)) in plan.cons.iter().enumerate() {
        match plan.formula[k] {
            Formula::F1 => {
                fill_fg(fj, g, &mut qt, 0);
                matmul(
                    gj.as_mut(),
                    Accum::Replace,
                    g.as_ref(),
                    qt.as_ref(),
                    1.0,
                    Par::Seq,
                );
                for (i, fi) in &plan.cons[k..] {
                    let v = fi.inner_with(|r, s| gj[(r, s)]);
                    add_lower(out, *i, *j, v);
                }
            }
            Formula::F2 => {
                fill_fg(fj, g, &mut qt, 0);
                for (i, fi) in &plan.cons[k..] {
                    let mut acc = 0.0;
                    for &(r, s, v) in &fi.entries {
                        let e = dot(g.col_as_slice(r), qt.col_as_slice(s));
                        acc += if r == s { v * e } else { 2.0 * v * e };
                    }
                    add_lower(out, *i, *j, acc);
                }
            }
            Formula::F3 => {
                for (i, fi) in &plan.cons[k..] {
                    let mut acc = 0.0;
                    for &(r, s, v) in &fi.entries {
                        let mut e = 0.0;
                        for &(p, q, u) in &fj.entries {
                            if p == q {
                                e += u * g[(r, p)] * g[(p, s)];
                            } else {
                                e += u * (g[(r, p)] * g[(q, s)] + g[(r, q)] * g[(p, s)]);
                            }
                        }
                        acc += if r == s { v * e } else { 2.0 * v * e };
                    }
                    add_lower(out, *i, *j, acc);
                }
            }
        }
    }
}

/// Gram form: `M_ij += ⟨F̃ᵢ, F̃ⱼ⟩` with `F̃ᵢ = R⁻¹ Fᵢ R⁻ᵀ`.  The `F̃ᵢ` of a
/// batch are formed with one product `[R⁻¹F₁; R⁻¹F₂; …] · R⁻ᵀ`; with that
/// stacked result `T`, column `j` of every `F̃ᵢ` is the `i`-th length-`n`
/// piece of `T[:, j]`, so the Gram matrix is `Σⱼ Xⱼᵀ Xⱼ`, `Xⱼ = T[:, j]`
/// viewed as `n × k`.
fn assemble_psd_gram(plan: &PsdPlan, rinv: &Mat<f64>, out: &mut Mat<f64>) {
    let n = plan.n;
    let k = plan.cons.len();
    let mut stacked = Mat::<f64>::zeros(n * k, n);
    for (c, (_, fi)) in plan.cons.iter().enumerate() {
        // Rows c·n.. of `stacked` = R⁻¹ Fᵢ: column q = Σ_p R⁻¹[:, p] Fᵢ[p, q].
        for &(p, q, v) in &fi.entries {
            for r in 0..n {
                stacked[(c * n + r, q)] += v * rinv[(r, p)];
                if p != q {
                    stacked[(c * n + r, p)] += v * rinv[(r, q)];
                }
            }
        }
    }
    let mut tilde = Mat::<f64>::zeros(n * k, n);
    matmul(
        tilde.as_mut(),
        Accum::Replace,
        stacked.as_ref(),
        rinv.transpose(),
        1.0,
        Par::Seq,
    );
    let mut gram = Mat::<f64>::zeros(k, k);
    for j in 0..n {
        let x = faer::MatRef::from_column_major_slice(tilde.col_as_slice(j), n, k);
        matmul(gram.as_mut(), Accum::Add, x.transpose(), x, 1.0, Par::Seq);
    }
    for (a, (i, _)) in plan.cons.iter().enumerate() {
        for (b, (j, _)) in plan.cons[..=a].iter().enumerate() {
            add_lower(out, *i, *j, gram[(a, b)]);
        }
    }
}

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut s0 = 0.0;
    let mut s1 = 0.0;
    let mut s2 = 0.0;
    let mut s3 = 0.0;
    let chunks = a.len() / 4;
    for c in 0..chunks {
        let k = 4 * c;
        s0 += a[k] * b[k];
        s1 += a[k + 1] * b[k + 1];
        s2 += a[k + 2] * b[k + 2];
        s3 += a[k + 3] * b[k + 3];
    }
    for k in 4 * chunks..a.len() {
        s0 += a[k] * b[k];
    }
    (s0 + s1) + (s2 + s3)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::cone::{BlockMat, Scaling};

    /// All three formulas agree with the dense definition ⟨F_i, G F_j G⟩.
    #[test]
    fn formulas_match_dense_definition() {
        let n = 5;
        let blocks = vec![Block::Psd(n), Block::Diagonal(3)];
        let m = 4;
        let mut p = Problem::new(blocks, vec![1.0; m]).unwrap();
        // F1: dense, F2/F3: sparse patterns.
        for r in 0..n {
            for c in r..n {
                p.add_entry(1, 0, r, c, 1.0 + (r * 7 + c * 3) as f64 * 0.1)
                    .unwrap();
            }
        }
        p.add_entry(2, 0, 0, 3, 2.0).unwrap();
        p.add_entry(2, 0, 1, 1, -1.0).unwrap();
        p.add_entry(3, 0, 4, 4, 0.5).unwrap();
        p.add_entry(4, 0, 2, 3, 1.5).unwrap();
        p.add_entry(4, 0, 0, 0, 1.0).unwrap();
        p.add_entry(1, 1, 0, 0, 1.0).unwrap();
        p.add_entry(3, 1, 0, 0, 2.0).unwrap();
        p.add_entry(3, 1, 2, 2, -1.0).unwrap();
        let p = p.finish();
        // Some SPD S and Y.
        let s = Mat::from_fn(n, n, |i, j| if i == j { 3.0 + i as f64 } else { 0.3 });
        let y = Mat::from_fn(n, n, |i, j| {
            if i == j {
                2.0
            } else {
                0.1 * (i + j) as f64 / 5.0
            }
        });
        let sc = vec![
            Scaling::new(&BlockMat::Psd(s), &BlockMat::Psd(y)).unwrap(),
            Scaling::new(
                &BlockMat::Diag(vec![1.0, 2.0, 3.0]),
                &BlockMat::Diag(vec![0.5, 1.0, 4.0]),
            )
            .unwrap(),
        ];
        for force in [
            None,
            Some(Formula::F1),
            Some(Formula::F2),
            Some(Formula::F3),
        ] {
            let plan = SchurPlan::with_formula(&p, force);
            let mat = plan.assemble(&sc);
            for i in 0..m {
                for j in 0..m {
                    let mut want = 0.0;
                    for (b, scb) in sc.iter().enumerate() {
                        let (Some(fi), Some(fj)) = (p.f(i).block(b), p.f(j).block(b)) else {
                            continue;
                        };
                        let mut bj = match scb {
                            Scaling::Psd { .. } => BlockMat::Psd(Mat::zeros(n, n)),
                            Scaling::Diag { .. } => BlockMat::Diag(vec![0.0; 3]),
                        };
                        bj.add_sparse(1.0, fj);
                        want += scb.apply_inv(&bj).inner_sparse(fi);
                    }
                    assert!(
                        (mat[(i, j)] - want).abs() < 1e-10 * (1.0 + want.abs()),
                        "M[{i},{j}] with {force:?}"
                    );
                }
            }
        }
    }
}
