//! Errors raised while building or validating a problem.

/// A problem that cannot be handed to the solver.
///
/// Indices in the variants are 0-based; the messages print them 1-based.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProblemError {
    /// The block structure is empty.
    #[error("the problem has no blocks")]
    NoBlocks,
    /// A block of order 0.
    #[error("block {} has size 0", block + 1)]
    EmptyBlock {
        /// The 0-based block index.
        block: usize,
    },
    /// A matrix index above `m` (index 0 is F₀, `i` is Fᵢ).
    #[error("matrix index {matrix} out of range 0..={m}")]
    MatrixIndex {
        /// The requested matrix index.
        matrix: usize,
        /// The number of variables, the largest valid index.
        m: usize,
    },
    /// A block index at or beyond the number of blocks.
    #[error("block index {} out of range 1..={blocks}", block + 1)]
    BlockIndex {
        /// The requested 0-based block index.
        block: usize,
        /// The number of blocks.
        blocks: usize,
    },
    /// An entry whose row or column is not below the block order.
    #[error("entry ({}, {}) outside block {} of size {size}", row + 1, col + 1, block + 1)]
    EntryIndex {
        /// The 0-based block index.
        block: usize,
        /// The 0-based row.
        row: usize,
        /// The 0-based column.
        col: usize,
        /// The order of the block.
        size: usize,
    },
    /// An entry with `row != col` in a diagonal (LP) block.
    #[error("off-diagonal entry ({}, {}) in diagonal block {}", row + 1, col + 1, block + 1)]
    OffDiagonal {
        /// The 0-based block index.
        block: usize,
        /// The 0-based row.
        row: usize,
        /// The 0-based column.
        col: usize,
    },
    /// A cost coefficient or matrix entry that is ±∞ or NaN.
    #[error("{what} is not finite: {value}")]
    NonFinite {
        /// Which number, e.g. `c[2]` or an entry position.
        what: String,
        /// The offending value.
        value: f64,
    },
}
