//! Errors raised while building or validating a problem.

/// A problem that cannot be handed to the solver.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProblemError {
    #[error("the problem has no blocks")]
    NoBlocks,
    #[error("block {} has size 0", block + 1)]
    EmptyBlock { block: usize },
    #[error("matrix index {matrix} out of range 0..={m}")]
    MatrixIndex { matrix: usize, m: usize },
    #[error("block index {} out of range 1..={blocks}", block + 1)]
    BlockIndex { block: usize, blocks: usize },
    #[error("entry ({}, {}) outside block {} of size {size}", row + 1, col + 1, block + 1)]
    EntryIndex {
        block: usize,
        row: usize,
        col: usize,
        size: usize,
    },
    #[error("off-diagonal entry ({}, {}) in diagonal block {}", row + 1, col + 1, block + 1)]
    OffDiagonal {
        block: usize,
        row: usize,
        col: usize,
    },
    #[error("{what} is not finite: {value}")]
    NonFinite { what: String, value: f64 },
}
