//! Block-diagonal semidefinite programs in SDPA form.
//!
//! ```text
//!  (P)  minimise    cᵀx
//!       subject to  F(x) = Σᵢ xᵢ Fᵢ − F₀ ⪰ 0
//!  (D)  maximise    tr(F₀ Y)
//!       subject to  tr(Fᵢ Y) = cᵢ,  i = 1..m,   Y ⪰ 0
//! ```
//!
//! Every matrix is block diagonal with the same block structure: dense
//! symmetric PSD blocks and diagonal (linear-programming) blocks.  Data
//! matrices are stored sparse, upper triangle only, block by block, because
//! the Schur complement assembly in the solver is driven by their sparsity.

use crate::error::ProblemError;

/// The kind and order of one diagonal block.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Block {
    /// Dense symmetric `n × n` block constrained positive semidefinite.
    Psd(usize),
    /// Diagonal block of `n` entries, each constrained nonnegative (an LP cone).
    Diagonal(usize),
}

impl Block {
    /// Order of the block (`n`).
    pub fn size(&self) -> usize {
        match *self {
            Block::Psd(n) | Block::Diagonal(n) => n,
        }
    }

    /// Barrier degree of the cone: `n` for both kinds.
    pub fn degree(&self) -> usize {
        self.size()
    }

    /// SDPA's signed block size: positive for PSD, negative for diagonal.
    pub fn sdpa_size(&self) -> i64 {
        match *self {
            Block::Psd(n) => n as i64,
            Block::Diagonal(n) => -(n as i64),
        }
    }
}

/// One sparse symmetric matrix restricted to one block: entries `(row, col, value)`
/// with `row ≤ col`, 0-based, sorted by `(row, col)`, no duplicates, no zeros.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SparseSym {
    /// The upper-triangle entries `(row, col, value)`.
    pub entries: Vec<(usize, usize, f64)>,
}

impl SparseSym {
    /// Number of stored (upper-triangle) entries.
    pub fn nnz(&self) -> usize {
        self.entries.len()
    }

    /// ⟨self, X⟩ = tr(self · X) for a dense symmetric `X` given by `x(i, j)`.
    #[inline]
    pub fn inner_with(&self, x: impl Fn(usize, usize) -> f64) -> f64 {
        let mut acc = 0.0;
        for &(i, j, v) in &self.entries {
            if i == j {
                acc += v * x(i, i);
            } else {
                acc += 2.0 * v * x(i, j);
            }
        }
        acc
    }

    /// Frobenius norm of the full symmetric matrix.
    pub fn frobenius_norm(&self) -> f64 {
        self.entries
            .iter()
            .map(|&(i, j, v)| if i == j { v * v } else { 2.0 * v * v })
            .sum::<f64>()
            .sqrt()
    }

    /// Sorts, merges duplicates by summation and drops exact zeros.
    fn normalise(&mut self) {
        self.entries.sort_by_key(|&(i, j, _)| (i, j));
        let mut out: Vec<(usize, usize, f64)> = Vec::with_capacity(self.entries.len());
        for &(i, j, v) in &self.entries {
            match out.last_mut() {
                Some(last) if last.0 == i && last.1 == j => last.2 += v,
                _ => out.push((i, j, v)),
            }
        }
        out.retain(|e| e.2 != 0.0);
        self.entries = out;
    }
}

/// A block-diagonal symmetric matrix stored as its nonzero blocks.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BlockSparse {
    /// `(block index, block data)`, sorted by block index, each block at most once.
    pub parts: Vec<(usize, SparseSym)>,
}

impl BlockSparse {
    /// Number of stored entries over all blocks.
    pub fn nnz(&self) -> usize {
        self.parts.iter().map(|(_, s)| s.nnz()).sum()
    }

    /// Frobenius norm of the whole block-diagonal matrix.
    pub fn frobenius_norm(&self) -> f64 {
        self.parts
            .iter()
            .map(|(_, s)| s.frobenius_norm().powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// The part in block `b`, or `None` when the matrix is zero there.
    pub fn block(&self, b: usize) -> Option<&SparseSym> {
        self.parts
            .binary_search_by_key(&b, |(k, _)| *k)
            .ok()
            .map(|p| &self.parts[p].1)
    }

    fn push(&mut self, block: usize, row: usize, col: usize, value: f64) {
        let (r, c) = if row <= col { (row, col) } else { (col, row) };
        match self.parts.iter_mut().find(|(k, _)| *k == block) {
            Some((_, s)) => s.entries.push((r, c, value)),
            None => self.parts.push((
                block,
                SparseSym {
                    entries: vec![(r, c, value)],
                },
            )),
        }
    }

    fn normalise(&mut self) {
        self.parts.sort_by_key(|(k, _)| *k);
        for (_, s) in &mut self.parts {
            s.normalise();
        }
        self.parts.retain(|(_, s)| s.nnz() > 0);
    }
}

/// A semidefinite program in SDPA form (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    pub(crate) blocks: Vec<Block>,
    pub(crate) c: Vec<f64>,
    pub(crate) f0: BlockSparse,
    pub(crate) f: Vec<BlockSparse>,
}

impl Problem {
    /// An empty problem with `c.len()` variables and the given block structure;
    /// fill it with [`Problem::add_entry`] and finish with [`Problem::finish`].
    pub fn new(blocks: Vec<Block>, c: Vec<f64>) -> Result<Self, ProblemError> {
        if blocks.is_empty() {
            return Err(ProblemError::NoBlocks);
        }
        for (k, b) in blocks.iter().enumerate() {
            if b.size() == 0 {
                return Err(ProblemError::EmptyBlock { block: k });
            }
        }
        for (i, v) in c.iter().enumerate() {
            if !v.is_finite() {
                return Err(ProblemError::NonFinite {
                    what: format!("c[{}]", i + 1),
                    value: *v,
                });
            }
        }
        let m = c.len();
        Ok(Problem {
            blocks,
            c,
            f0: BlockSparse::default(),
            f: vec![BlockSparse::default(); m],
        })
    }

    /// Adds `value` at `(row, col)` and `(col, row)` of matrix `matrix`
    /// (0 is F₀, `1..=m` are F₁..Fₘ) in block `block`; all indices 0-based.
    /// Repeated entries are summed.
    pub fn add_entry(
        &mut self,
        matrix: usize,
        block: usize,
        row: usize,
        col: usize,
        value: f64,
    ) -> Result<(), ProblemError> {
        let m = self.c.len();
        if matrix > m {
            return Err(ProblemError::MatrixIndex { matrix, m });
        }
        let Some(kind) = self.blocks.get(block).copied() else {
            return Err(ProblemError::BlockIndex {
                block,
                blocks: self.blocks.len(),
            });
        };
        let n = kind.size();
        if row >= n || col >= n {
            return Err(ProblemError::EntryIndex {
                block,
                row,
                col,
                size: n,
            });
        }
        if matches!(kind, Block::Diagonal(_)) && row != col {
            return Err(ProblemError::OffDiagonal { block, row, col });
        }
        if !value.is_finite() {
            return Err(ProblemError::NonFinite {
                what: format!("F{matrix} block {} ({}, {})", block + 1, row + 1, col + 1),
                value,
            });
        }
        let target = if matrix == 0 {
            &mut self.f0
        } else {
            &mut self.f[matrix - 1]
        };
        target.push(block, row, col, value);
        Ok(())
    }

    /// Sorts and merges the entries; call once after the last [`Problem::add_entry`].
    pub fn finish(mut self) -> Self {
        self.f0.normalise();
        for fi in &mut self.f {
            fi.normalise();
        }
        self
    }

    /// Number of scalar variables `m`.
    pub fn num_vars(&self) -> usize {
        self.c.len()
    }

    /// The block structure of the matrices.
    pub fn blocks(&self) -> &[Block] {
        &self.blocks
    }

    /// The cost vector `c` of the objective `cᵀx`, one entry per variable.
    pub fn c(&self) -> &[f64] {
        &self.c
    }

    /// F₀ (the constant term; SDPA's matrix 0).
    pub fn f0(&self) -> &BlockSparse {
        &self.f0
    }

    /// Fᵢ for `i` in `0..m` (SDPA's matrix `i + 1`).
    pub fn f(&self, i: usize) -> &BlockSparse {
        &self.f[i]
    }

    /// All Fᵢ, `i = 1..m`, in order.
    pub fn constraints(&self) -> &[BlockSparse] {
        &self.f
    }

    /// Total barrier degree ν = Σ block sizes.
    pub fn degree(&self) -> usize {
        self.blocks.iter().map(Block::degree).sum()
    }
}
