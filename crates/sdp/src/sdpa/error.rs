//! The errors of the SDPA reader: which line, and what is wrong on it.

use std::path::PathBuf;

use crate::ProblemError;

/// Why an SDPA file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum SdpaError {
    /// The file could not be opened or read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file that was being read.
        path: PathBuf,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not a valid SDPA file; `line` is 1-based.
    #[error("line {line}: {kind}")]
    Parse {
        /// The 1-based line of the defect.
        line: usize,
        /// What is wrong on that line.
        kind: ParseError,
    },
}

impl SdpaError {
    /// The 1-based line the error refers to, if it refers to one.
    pub fn line(&self) -> Option<usize> {
        match self {
            SdpaError::Io { .. } => None,
            SdpaError::Parse { line, .. } => Some(*line),
        }
    }
}

/// What is wrong on a line of an SDPA file.
///
/// Token texts in the variants are shortened to their first 40 characters.
/// Block, row and column numbers are 1-based, as in the file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParseError {
    /// A token is not a number of the expected kind (integer or real).
    #[error("expected {what}, found '{found}'")]
    Expected {
        /// The quantity that was expected, e.g. "block size".
        what: String,
        /// The (shortened) token found instead.
        found: String,
    },
    /// The text ended before the header was complete.
    #[error("expected {what}, found end of file")]
    EndOfFile {
        /// The header quantity that is missing.
        what: String,
    },
    /// Fewer than `m` entries of the cost vector `c` before the end of file.
    #[error("missing entries of c: expected {expected}, found {found}")]
    MissingC {
        /// `m`, the number of variables declared in the header.
        expected: usize,
        /// The number of entries of `c` present.
        found: usize,
    },
    /// An integer token does not fit in an `i64` (or a count in a `usize`).
    #[error("{what} '{token}' is too large for a 64-bit integer")]
    Overflow {
        /// The quantity the token stands for.
        what: String,
        /// The (shortened) token.
        token: String,
    },
    /// A real token parses to ±∞ or NaN.
    #[error("{what} is not finite: '{token}'")]
    NonFinite {
        /// The quantity the token stands for, e.g. `c[3]`.
        what: String,
        /// The (shortened) token.
        token: String,
    },
    /// An index lies outside its admissible range `low..=high`.
    #[error("{what} {value} out of range {low}..={high}")]
    OutOfRange {
        /// The kind of index (matrix, block, row or column).
        what: String,
        /// The index as written in the file.
        value: i64,
        /// Smallest admissible index (0 for matrices, 1 otherwise).
        low: i64,
        /// Largest admissible index (`m`, the number of blocks or the block order).
        high: i64,
    },
    /// A count is below its minimum (`m ≥ 0`, at least one block).
    #[error("{what} must be at least {low}, found {value}")]
    TooSmall {
        /// The header quantity.
        what: String,
        /// The value written in the file.
        value: i64,
        /// The smallest admissible value.
        low: i64,
    },
    /// A block order or the total order exceeds its cap
    /// ([`super::MAX_PSD_BLOCK`], [`super::MAX_DIAGONAL_BLOCK`], [`super::MAX_DEGREE`]).
    #[error("{what} {value} exceeds the limit {limit}")]
    TooLarge {
        /// The quantity that is too large.
        what: String,
        /// Its value (absolute value for a block size).
        value: u64,
        /// The cap it exceeds.
        limit: usize,
    },
    /// A block size of 0, which is neither PSD nor diagonal.
    #[error("block size 0 (block {block})")]
    ZeroBlockSize {
        /// The 1-based block number.
        block: usize,
    },
    /// An entry with `row != col` in a diagonal (LP) block.
    #[error("off-diagonal entry ({row}, {col}) in diagonal block {block}")]
    OffDiagonal {
        /// The 1-based block number.
        block: usize,
        /// The 1-based row.
        row: usize,
        /// The 1-based column.
        col: usize,
    },
    /// An entry line without exactly five numbers.
    #[error("expected 5 numbers (matrix block row col value), found {found}")]
    FieldCount {
        /// The number of tokens on the line.
        found: usize,
    },
    /// A comment line after the first entry line.
    #[error("comment lines are allowed only before the data begins")]
    LateComment,
    /// More numbers than `m` on the line that ends the cost vector `c`.
    #[error("expected end of line after the {m} entries of c, found '{found}'")]
    TrailingNumber {
        /// The number of variables.
        m: usize,
        /// The (shortened) first surplus token.
        found: String,
    },
    /// Repeated entries of one position summed to ±∞.
    #[error("the sum of repeated entries of F{matrix} block {block} ({row}, {col}) is not finite")]
    NonFiniteSum {
        /// The matrix index: 0 for F₀, `i` for Fᵢ.
        matrix: usize,
        /// The 1-based block number.
        block: usize,
        /// The 1-based row.
        row: usize,
        /// The 1-based column.
        col: usize,
    },
    /// The text is not valid UTF-8.
    #[error("invalid UTF-8")]
    InvalidUtf8,
    /// The header describes a problem [`crate::Problem::new`] or
    /// [`crate::Problem::add_entry`] rejects.
    #[error(transparent)]
    Problem(#[from] ProblemError),
}
