//! Block matrices written as printed, with `∗` symmetric completion.
//!
//! ```text
//!   ⎡ A   B ⎤          block![[a, b],
//!   ⎣ ∗   C ⎦   ⇝             [Star, c]]
//! ```
//!
//! A [`Star`] at block position `(i, j)` stands for the transpose of the
//! block at the mirrored position `(j, i)`; a [`Zero`] is a zero block.
//! Block row heights and column widths are inferred from the other entries
//! (a `Star` contributes the transposed shape of its mirror), so neither
//! needs a size.  A `Star` mirroring a `Zero` is a zero block.  The assembled expression is exactly symmetric whenever the
//! diagonal blocks are, because every `∗` is the transpose of the same
//! affine data.

use crate::error::LmiError;
use crate::expr::{Affine, Expr};
use crate::sparse::Sparse;
use faer::Mat;

/// The `∗` of a printed symmetric block matrix: the transpose of the mirrored block.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Star;

/// A zero block whose size is inferred from its block row and column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Zero;

/// One entry of a block matrix.
#[derive(Clone, Debug)]
pub enum Entry {
    /// An explicit block.
    Block(Expr),
    /// The transpose of the mirrored block ([`Star`]).
    Star,
    /// A zero block of inferred size ([`Zero`]).
    Zero,
}

impl From<Expr> for Entry {
    fn from(e: Expr) -> Entry {
        Entry::Block(e)
    }
}
impl From<&Expr> for Entry {
    fn from(e: &Expr) -> Entry {
        Entry::Block(e.clone())
    }
}
impl From<&Mat<f64>> for Entry {
    fn from(m: &Mat<f64>) -> Entry {
        Entry::Block(Expr::from(m))
    }
}
impl From<Mat<f64>> for Entry {
    fn from(m: Mat<f64>) -> Entry {
        Entry::Block(Expr::from(m))
    }
}
impl From<f64> for Entry {
    fn from(v: f64) -> Entry {
        Entry::Block(Expr::from(v))
    }
}
impl From<Star> for Entry {
    fn from(_: Star) -> Entry {
        Entry::Star
    }
}
impl From<Zero> for Entry {
    fn from(_: Zero) -> Entry {
        Entry::Zero
    }
}

/// Builds a block matrix expression from rows of entries; `Star` and `Zero`
/// are accepted wherever an expression is.
///
/// ```
/// use lpvev_lmi::{block, Problem, Star, Zero, Expr};
/// let mut p = Problem::new();
/// let x = p.symmetric("X", 2);
/// let y = p.full("Y", 2, 3);
/// let m = block![[&x, &y], [Star, Expr::identity(3)]];
/// assert_eq!(m.shape().unwrap(), (5, 5));
/// let d = block![[&x, Zero], [Zero, -Expr::identity(1)]];
/// assert_eq!(d.shape().unwrap(), (3, 3));
/// ```
#[macro_export]
macro_rules! block {
    ( $( [ $( $e:expr ),* $(,)? ] ),* $(,)? ) => {
        $crate::Expr::blocks(::std::vec![ $( ::std::vec![ $( $crate::Entry::from($e) ),* ] ),* ])
    };
}

fn set_size(
    slot: &mut Option<usize>,
    value: usize,
    what: &str,
    index: usize,
    at: (usize, usize),
) -> Result<(), LmiError> {
    match *slot {
        Some(s) if s != value => Err(LmiError::BlockStructure(format!(
            "block ({}, {}) has {value} {what}s but block {what} {} has {s}",
            at.0 + 1,
            at.1 + 1,
            index + 1
        ))),
        _ => {
            *slot = Some(value);
            Ok(())
        }
    }
}

impl Expr {
    /// The block matrix `[Eᵢⱼ]` (row-major rows of entries); see the module
    /// documentation for `Star` and `Zero`.
    pub fn blocks(rows: Vec<Vec<Entry>>) -> Expr {
        match assemble(&rows) {
            Ok(a) => Expr::ok(a),
            Err(e) => Expr::poisoned(e),
        }
    }

    /// `diag(X₁, …, X_k)`.
    pub fn block_diag(parts: &[&Expr]) -> Expr {
        let k = parts.len();
        let rows = (0..k)
            .map(|i| {
                (0..k)
                    .map(|j| {
                        if i == j {
                            Entry::Block(parts[i].clone())
                        } else {
                            Entry::Zero
                        }
                    })
                    .collect()
            })
            .collect();
        Expr::blocks(rows)
    }

    /// `[X₁ X₂ … X_k]`.
    pub fn hstack(parts: &[&Expr]) -> Expr {
        Expr::blocks(vec![parts
            .iter()
            .map(|e| Entry::Block((*e).clone()))
            .collect()])
    }

    /// `[X₁; X₂; …; X_k]`.
    pub fn vstack(parts: &[&Expr]) -> Expr {
        Expr::blocks(
            parts
                .iter()
                .map(|e| vec![Entry::Block((*e).clone())])
                .collect(),
        )
    }
}

/// The inferred sizes, or an error naming the first that could not be inferred.
fn resolved(sizes: &[Option<usize>], what: &str) -> Result<Vec<usize>, LmiError> {
    sizes
        .iter()
        .enumerate()
        .map(|(i, s)| {
            s.ok_or_else(|| {
                LmiError::BlockStructure(format!(
                    "the {what} {} cannot be inferred (only Zero entries)",
                    i + 1
                ))
            })
        })
        .collect()
}

/// Exclusive prefix sums: the first row (column) of every block.
fn offsets(sizes: &[usize]) -> Vec<usize> {
    sizes
        .iter()
        .scan(0, |s, n| {
            let o = *s;
            *s += n;
            Some(o)
        })
        .collect()
}

/// The affine expression of the block matrix `rows`: checks the grid,
/// resolves the blocks and `∗`s, infers the block sizes, then copies every
/// block (transposed for a `∗`) into one constant and one sparse coefficient
/// per decision scalar.
fn assemble(rows: &[Vec<Entry>]) -> Result<Affine, LmiError> {
    let (nr, nc) = grid_shape(rows)?;
    let affine = resolve_entries(rows, nr, nc)?;
    let (heights, widths, owner) = block_sizes(rows, &affine)?;
    let (constant, terms) = fill(rows, &affine, &heights, &widths);
    Ok(Affine {
        owner,
        constant,
        terms,
    })
}

/// The numbers of block rows and columns; every block row must have the
/// same number of entries, and there must be at least one of each.
fn grid_shape(rows: &[Vec<Entry>]) -> Result<(usize, usize), LmiError> {
    let nr = rows.len();
    if nr == 0 {
        return Err(LmiError::BlockStructure("no block rows".into()));
    }
    let nc = rows[0].len();
    for (i, r) in rows.iter().enumerate() {
        if r.len() != nc {
            return Err(LmiError::BlockStructure(format!(
                "block row {} has {} entries, block row 1 has {nc}",
                i + 1,
                r.len()
            )));
        }
    }
    if nc == 0 {
        return Err(LmiError::BlockStructure("no block columns".into()));
    }
    Ok((nr, nc))
}

/// The affine expression of every explicit block (a poisoned block's error,
/// located), checking that each `∗` mirrors an expression or a zero.
fn resolve_entries(
    rows: &[Vec<Entry>],
    nr: usize,
    nc: usize,
) -> Result<Vec<Vec<Option<&Affine>>>, LmiError> {
    let mut affine: Vec<Vec<Option<&Affine>>> = vec![vec![None; nc]; nr];
    for i in 0..nr {
        for j in 0..nc {
            match &rows[i][j] {
                Entry::Block(e) => {
                    affine[i][j] = Some(e.inner.as_ref().map_err(|err| {
                        err.clone().within(&format!("block ({}, {})", i + 1, j + 1))
                    })?)
                }
                Entry::Star => {
                    if j >= nr || i >= nc || matches!(rows[j][i], Entry::Star) {
                        return Err(LmiError::BlockStructure(format!(
                            "∗ at block ({}, {}) needs an expression or Zero at the mirrored block ({}, {})",
                            i + 1,
                            j + 1,
                            j + 1,
                            i + 1
                        )));
                    }
                }
                Entry::Zero => {}
            }
        }
    }
    Ok(affine)
}

/// Heights of the block rows, widths of the block columns (each fixed by
/// some block of the row or column, consistently), and the problem the
/// blocks' variables belong to.
#[allow(clippy::type_complexity)]
fn block_sizes(
    rows: &[Vec<Entry>],
    affine: &[Vec<Option<&Affine>>],
) -> Result<(Vec<usize>, Vec<usize>, Option<u64>), LmiError> {
    let (nr, nc) = (affine.len(), affine[0].len());
    let mut heights = vec![None; nr];
    let mut widths = vec![None; nc];
    let mut owner = None;
    for i in 0..nr {
        for j in 0..nc {
            let shape = match (&rows[i][j], affine[i][j]) {
                (Entry::Block(_), Some(a)) => {
                    if let Some(o) = a.owner {
                        if owner.is_some_and(|p| p != o) {
                            return Err(LmiError::ForeignVariables {
                                op: format!("block ({}, {})", i + 1, j + 1),
                            });
                        }
                        owner = Some(o);
                    }
                    a.shape()
                }
                (Entry::Star, _) => match affine[j][i] {
                    Some(a) => (a.shape().1, a.shape().0),
                    None => continue,
                },
                _ => continue,
            };
            set_size(&mut heights[i], shape.0, "row", i, (i, j))?;
            set_size(&mut widths[j], shape.1, "column", j, (i, j))?;
        }
    }
    let heights = resolved(&heights, "height of block row")?;
    let widths = resolved(&widths, "width of block column")?;
    Ok((heights, widths, owner))
}

/// The constant and the coefficient matrices `(k, Mₖ)` (sorted by `k`, empty
/// ones dropped) of the assembled matrix.
fn fill(
    rows: &[Vec<Entry>],
    affine: &[Vec<Option<&Affine>>],
    heights: &[usize],
    widths: &[usize],
) -> (Mat<f64>, Vec<(usize, Sparse)>) {
    let (nr, nc) = (heights.len(), widths.len());
    let row_off = offsets(heights);
    let col_off = offsets(widths);
    let total_r: usize = heights.iter().sum();
    let total_c: usize = widths.iter().sum();
    let mut constant = Mat::zeros(total_r, total_c);
    let mut triplets: Vec<(usize, usize, usize, f64)> = Vec::new();
    for i in 0..nr {
        for j in 0..nc {
            let (r0, c0) = (row_off[i], col_off[j]);
            match &rows[i][j] {
                Entry::Block(_) => {
                    let Some(a) = affine[i][j] else { continue };
                    for q in 0..a.constant.ncols() {
                        for p in 0..a.constant.nrows() {
                            constant[(r0 + p, c0 + q)] = a.constant[(p, q)];
                        }
                    }
                    for (k, m) in &a.terms {
                        triplets.extend(m.entries.iter().map(|&(p, q, v)| (*k, r0 + p, c0 + q, v)));
                    }
                }
                Entry::Star => {
                    let Some(a) = affine[j][i] else { continue };
                    for q in 0..a.constant.nrows() {
                        for p in 0..a.constant.ncols() {
                            constant[(r0 + p, c0 + q)] = a.constant[(q, p)];
                        }
                    }
                    for (k, m) in &a.terms {
                        triplets.extend(m.entries.iter().map(|&(q, p, v)| (*k, r0 + p, c0 + q, v)));
                    }
                }
                Entry::Zero => {}
            }
        }
    }
    triplets.sort_unstable_by_key(|t| t.0);
    let mut terms = Vec::new();
    let mut start = 0;
    while start < triplets.len() {
        let k = triplets[start].0;
        let mut end = start;
        while end < triplets.len() && triplets[end].0 == k {
            end += 1;
        }
        let m = Sparse::from_triplets(
            total_r,
            total_c,
            triplets[start..end]
                .iter()
                .map(|t| (t.1, t.2, t.3))
                .collect(),
        );
        if !m.is_empty() {
            terms.push((k, m));
        }
        start = end;
    }
    (constant, terms)
}
