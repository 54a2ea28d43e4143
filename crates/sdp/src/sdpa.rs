//! SDPA sparse format (`.dat-s`) reader and writer.
//!
//! The format (Fujisawa, Kojima, Nakata & Yamashita, *SDPA User's Manual*;
//! the same files make up SDPLIB) describes the problem of [`crate::problem`]:
//!
//! ```text
//! "comment lines start with a double quote or an asterisk (before the data only)
//! 3            = m, the number of variables (trailing text is ignored)
//! 2            = number of blocks (trailing text is ignored)
//! {2, -3}      block sizes; a negative size is a diagonal (LP) block
//! 1.0 2.0 3.0  the vector c, m numbers
//! 0 1 1 1 -1.5     entries: matrix block row col value, 1-based,
//! 1 2 3 3 2.0      matrix 0 is F₀, matrices 1..=m are F₁..Fₘ
//! ```
//!
//! The header numbers may be spread over lines in any way and separated by
//! whitespace and the characters `{ } ( ) ,`.  After the number of variables,
//! the number of blocks, the last block size and the last entry of `c`, the
//! rest of the line is ignored if it does not start with a number (SDPA's
//! own examples write `3 = mDIM`).  Every entry sits on its own line.
//! Entries may be given in either triangle; repeated entries (including the
//! same entry once in each triangle) are summed, as [`Problem::add_entry`]
//! does.  Entries of diagonal blocks must have `row == col`.
//!
//! The reader never panics: every defect is an [`SdpaError`] naming the line.
//! Sizes are capped ([`MAX_PSD_BLOCK`], [`MAX_DIAGONAL_BLOCK`],
//! [`MAX_DEGREE`]) so that a corrupted header cannot make a solver allocate
//! terabytes; `m` and the number of blocks are bounded by the file itself,
//! because their `c` entries and block sizes must be present.

use std::num::IntErrorKind;
use std::path::Path;

use crate::{Block, Problem};

mod error;

pub use error::{ParseError, SdpaError};

/// Largest order accepted for a dense PSD block (a dense matrix of this
/// order takes 80 GB; the solver needs several).
pub const MAX_PSD_BLOCK: usize = 100_000;
/// Largest order accepted for a diagonal (LP) block.
pub const MAX_DIAGONAL_BLOCK: usize = 100_000_000;
/// Largest total order Σ |block size| accepted.
pub const MAX_DEGREE: usize = 100_000_000;

/// Characters that separate numbers besides whitespace.
const SEPARATORS: &[char] = &['{', '}', '(', ')', ','];
/// Longest token quoted in an error message.
const MAX_QUOTED_CHARS: usize = 40;

/// Parses an SDPA sparse-format text into a [`Problem`] (finished, i.e.
/// entries sorted and merged).  See the module documentation for the format.
///
/// Cost: linear in the length of the text plus the sort of the entries.
pub fn read_sdpa(text: &str) -> Result<Problem, SdpaError> {
    let mut header = Header::new(text);

    let m_token = header.next_token("m (the number of variables)")?;
    let m = header.count(m_token, "m (the number of variables)", 0)?;
    header.skip_trailing_text();

    let nb_token = header.next_token("the number of blocks")?;
    let nblocks = header.count(nb_token, "the number of blocks", 1)?;
    header.skip_trailing_text();

    let mut blocks = Vec::new();
    let mut degree: usize = 0;
    for k in 1..=nblocks {
        let token = header.next_token("block size")?;
        let block = header.block_size(token, k)?;
        degree = degree.saturating_add(block.size());
        if degree > MAX_DEGREE {
            return Err(header.error_at(
                token.line,
                ParseError::TooLarge {
                    what: "the total block order".into(),
                    value: degree as u64,
                    limit: MAX_DEGREE,
                },
            ));
        }
        blocks.push(block);
    }
    header.skip_trailing_text();

    let mut c = Vec::new();
    for i in 1..=m {
        let Some(token) = header.try_next_token()? else {
            return Err(SdpaError::Parse {
                line: header.last_line(),
                kind: ParseError::MissingC {
                    expected: m,
                    found: i - 1,
                },
            });
        };
        c.push(
            parse_value(token.text, &format!("c[{i}]")).map_err(|kind| SdpaError::Parse {
                line: token.line,
                kind,
            })?,
        );
    }
    if m > 0 {
        header.skip_trailing_text();
    }
    if let Some(&found) = header.rest_of_line().first() {
        return Err(header.error_at(
            header.line,
            ParseError::TrailingNumber {
                m,
                found: quote(found),
            },
        ));
    }

    let entries_start = header.line;
    let mut problem = Problem::new(blocks, c).map_err(|e| SdpaError::Parse {
        line: entries_start.max(1),
        kind: e.into(),
    })?;
    for (index, line) in text.lines().enumerate().skip(entries_start) {
        let line_no = index + 1;
        read_entry(&mut problem, line).map_err(|kind| SdpaError::Parse {
            line: line_no,
            kind,
        })?;
    }
    let problem = problem.finish();
    check_sums(&problem).map_err(|kind| SdpaError::Parse {
        line: text.lines().count().max(1),
        kind,
    })?;
    Ok(problem)
}

/// Reads and parses an SDPA sparse-format file; see [`read_sdpa`].
pub fn read_sdpa_file(path: &Path) -> Result<Problem, SdpaError> {
    let bytes = std::fs::read(path).map_err(|source| SdpaError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    match std::str::from_utf8(&bytes) {
        Ok(text) => read_sdpa(text),
        Err(e) => {
            let valid = bytes.get(..e.valid_up_to()).unwrap_or_default();
            let line = 1 + valid.iter().filter(|&&b| b == b'\n').count();
            Err(SdpaError::Parse {
                line,
                kind: ParseError::InvalidUtf8,
            })
        }
    }
}

/// Writes `problem` in SDPA sparse format: a comment line, m, the number of
/// blocks, the signed block sizes, c, then the upper-triangle entries of
/// F₀, F₁, …, Fₘ, one per line.  Numbers are written in Rust's shortest
/// round-trip form, so `read_sdpa(&write_sdpa(p)) == p` for a finished `p`.
pub fn write_sdpa(problem: &Problem) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let blocks = problem.blocks();
    // `write!` into a String cannot fail.
    let _ = writeln!(
        out,
        "\"written by lpvev-sdp: m = {}, {} blocks",
        problem.num_vars(),
        blocks.len()
    );
    let _ = writeln!(out, "{}", problem.num_vars());
    let _ = writeln!(out, "{}", blocks.len());
    let sizes: Vec<String> = blocks.iter().map(|b| b.sdpa_size().to_string()).collect();
    let _ = writeln!(out, "{}", sizes.join(" "));
    let c: Vec<String> = problem.c().iter().map(|&v| format_f64(v)).collect();
    let _ = writeln!(out, "{}", c.join(" "));
    let matrices = std::iter::once(problem.f0()).chain(problem.constraints().iter());
    for (matrix, data) in matrices.enumerate() {
        for (block, part) in &data.parts {
            for &(row, col, value) in &part.entries {
                let _ = writeln!(
                    out,
                    "{matrix} {} {} {} {}",
                    block + 1,
                    row + 1,
                    col + 1,
                    format_f64(value)
                );
            }
        }
    }
    out
}

/// Shortest decimal text that parses back to exactly `v`: plain notation
/// for moderate magnitudes, scientific otherwise.
fn format_f64(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-5..1e16).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// One number of the header with the line it sits on (1-based).
#[derive(Clone, Copy)]
struct Token<'a> {
    text: &'a str,
    line: usize,
}

/// Splits a line into numbers at whitespace and SDPA's separators.
fn tokens(line: &str) -> impl Iterator<Item = &str> {
    line.split(|ch: char| ch.is_whitespace() || SEPARATORS.contains(&ch))
        .filter(|t| !t.is_empty())
}

fn is_comment(line: &str) -> bool {
    matches!(line.trim_start().chars().next(), Some('"' | '*'))
}

/// Whether a token starts like a number (so it is not trailing text).
fn looks_numeric(token: &str) -> bool {
    matches!(token.chars().next(), Some('0'..='9' | '+' | '-' | '.'))
}

/// The token as quoted in an error message, shortened if very long.
fn quote(token: &str) -> String {
    if token.chars().count() > MAX_QUOTED_CHARS {
        let head: String = token.chars().take(MAX_QUOTED_CHARS).collect();
        format!("{head}…")
    } else {
        token.to_string()
    }
}

/// A cursor over the header numbers, line by line.
struct Header<'a> {
    lines: std::str::Lines<'a>,
    /// Tokens of the current line not yet consumed.
    current: Vec<&'a str>,
    position: usize,
    /// 1-based number of the current line (0 before the first).
    line: usize,
    data_begun: bool,
}

impl<'a> Header<'a> {
    fn new(text: &'a str) -> Self {
        Header {
            lines: text.lines(),
            current: Vec::new(),
            position: 0,
            line: 0,
            data_begun: false,
        }
    }

    fn rest_of_line(&self) -> &[&'a str] {
        self.current.get(self.position..).unwrap_or_default()
    }

    fn last_line(&self) -> usize {
        self.line.max(1)
    }

    fn error_at(&self, line: usize, kind: ParseError) -> SdpaError {
        SdpaError::Parse {
            line: line.max(1),
            kind,
        }
    }

    /// The next header number, or `None` at the end of the text.  Comment
    /// lines are skipped until the first number has been read; a comment
    /// line after that is an error.
    fn try_next_token(&mut self) -> Result<Option<Token<'a>>, SdpaError> {
        loop {
            if let Some(&text) = self.current.get(self.position) {
                self.position += 1;
                self.data_begun = true;
                return Ok(Some(Token {
                    text,
                    line: self.line,
                }));
            }
            let Some(line) = self.lines.next() else {
                return Ok(None);
            };
            self.line += 1;
            self.position = 0;
            self.current.clear();
            if is_comment(line) {
                if self.data_begun {
                    return Err(self.error_at(self.line, ParseError::LateComment));
                }
                continue;
            }
            self.current.extend(tokens(line));
        }
    }

    fn next_token(&mut self, what: &str) -> Result<Token<'a>, SdpaError> {
        match self.try_next_token()? {
            Some(token) => Ok(token),
            None => Err(self.error_at(
                self.line,
                ParseError::EndOfFile {
                    what: what.to_string(),
                },
            )),
        }
    }

    /// Drops the rest of the current line if it does not start with a number.
    fn skip_trailing_text(&mut self) {
        if let Some(first) = self.rest_of_line().first() {
            if !looks_numeric(first) {
                self.position = self.current.len();
            }
        }
    }

    /// A count of at least `low`, as a `usize`.
    fn count(&self, token: Token<'_>, what: &str, low: i64) -> Result<usize, SdpaError> {
        let at = |kind| self.error_at(token.line, kind);
        let value = parse_int(token.text, what).map_err(at)?;
        if value < low {
            return Err(at(ParseError::TooSmall {
                what: what.to_string(),
                value,
                low,
            }));
        }
        usize::try_from(value).map_err(|_| {
            at(ParseError::Overflow {
                what: what.to_string(),
                token: quote(token.text),
            })
        })
    }

    /// The `k`-th (1-based) block size: positive for PSD, negative for diagonal.
    fn block_size(&self, token: Token<'_>, k: usize) -> Result<Block, SdpaError> {
        let at = |kind| self.error_at(token.line, kind);
        let value = parse_int(token.text, "block size").map_err(at)?;
        if value == 0 {
            return Err(at(ParseError::ZeroBlockSize { block: k }));
        }
        let n = value.unsigned_abs();
        let (limit, kind) = if value > 0 {
            (MAX_PSD_BLOCK, "PSD block size")
        } else {
            (MAX_DIAGONAL_BLOCK, "diagonal block size")
        };
        if n > limit as u64 {
            return Err(at(ParseError::TooLarge {
                what: kind.to_string(),
                value: n,
                limit,
            }));
        }
        // n ≤ limit, which fits in usize.
        let n = n as usize;
        Ok(if value > 0 {
            Block::Psd(n)
        } else {
            Block::Diagonal(n)
        })
    }
}

fn parse_int(token: &str, what: &str) -> Result<i64, ParseError> {
    token.parse::<i64>().map_err(|e| match e.kind() {
        IntErrorKind::PosOverflow | IntErrorKind::NegOverflow => ParseError::Overflow {
            what: what.to_string(),
            token: quote(token),
        },
        _ => ParseError::Expected {
            what: what.to_string(),
            found: quote(token),
        },
    })
}

fn parse_value(token: &str, what: &str) -> Result<f64, ParseError> {
    match token.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(ParseError::NonFinite {
            what: what.to_string(),
            token: quote(token),
        }),
        Err(_) => Err(ParseError::Expected {
            what: what.to_string(),
            found: quote(token),
        }),
    }
}

/// A 1-based index in `1..=high` (or `0..=high` for matrices), 0-based.
fn parse_index(token: &str, what: &str, low: i64, high: usize) -> Result<usize, ParseError> {
    let value = parse_int(token, what)?;
    let high = i64::try_from(high).unwrap_or(i64::MAX);
    if value < low || value > high {
        return Err(ParseError::OutOfRange {
            what: what.to_string(),
            value,
            low,
            high,
        });
    }
    // low ≥ 0 and value ≤ high, so this is a valid usize.
    Ok((value - low) as usize)
}

/// Parses one entry line `matrix block row col value` into `problem`.
fn read_entry(problem: &mut Problem, line: &str) -> Result<(), ParseError> {
    if is_comment(line) {
        return Err(ParseError::LateComment);
    }
    let fields: Vec<&str> = tokens(line).take(6).collect();
    if fields.is_empty() {
        return Ok(());
    }
    let &[matrix, block, row, col, value] = fields.as_slice() else {
        return Err(ParseError::FieldCount {
            found: tokens(line).count(),
        });
    };
    let matrix = parse_index(matrix, "matrix index", 0, problem.num_vars())?;
    let block = parse_index(block, "block index", 1, problem.blocks().len())?;
    let kind = problem.blocks()[block];
    let n = kind.size();
    let row = parse_index(row, &format!("row index in block {}", block + 1), 1, n)?;
    let col = parse_index(col, &format!("column index in block {}", block + 1), 1, n)?;
    if matches!(kind, Block::Diagonal(_)) && row != col {
        return Err(ParseError::OffDiagonal {
            block: block + 1,
            row: row + 1,
            col: col + 1,
        });
    }
    let value = parse_value(
        value,
        &format!(
            "value of F{matrix} block {} ({}, {})",
            block + 1,
            row + 1,
            col + 1
        ),
    )?;
    problem.add_entry(matrix, block, row, col, value)?;
    Ok(())
}

/// Rejects entries whose repeated values summed to ±∞.
fn check_sums(problem: &Problem) -> Result<(), ParseError> {
    let matrices = std::iter::once(problem.f0()).chain(problem.constraints().iter());
    for (matrix, data) in matrices.enumerate() {
        for (block, part) in &data.parts {
            if let Some(&(row, col, _)) = part.entries.iter().find(|e| !e.2.is_finite()) {
                return Err(ParseError::NonFiniteSum {
                    matrix,
                    block: block + 1,
                    row: row + 1,
                    col: col + 1,
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
