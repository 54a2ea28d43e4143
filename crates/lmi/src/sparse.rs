//! Sparse coefficient matrices of affine expressions.
//!
//! An affine matrix expression is `C + Σₖ xₖ Mₖ`; each `Mₖ` is stored here in
//! coordinate form.  Decision variables enter the book's LMIs through a few
//! blocks only, so the `Mₖ` are very sparse: for a symmetric variable the
//! basis element `Eᵢⱼ = eᵢeⱼᵀ + eⱼeᵢᵀ` has two entries, and `A Eᵢⱼ B =
//! aᵢbⱼᵀ + aⱼbᵢᵀ` (columns of `A`, rows of `B`) has at most
//! `2·nnz(aᵢ)·nnz(bⱼ)` entries.  Products with constants are therefore done
//! entry by entry against the nonzero pattern of the constant, never by
//! forming dense `Mₖ`.

use faer::{Mat, MatRef};

/// Real `rows × cols` matrix: entries `(row, col, value)` sorted row-major,
/// without duplicates and without exact zeros.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Sparse {
    pub rows: usize,
    pub cols: usize,
    pub entries: Vec<(usize, usize, f64)>,
}

/// Nonzero pattern of a dense constant, by column and by row.
pub(crate) struct Pattern {
    /// `by_col[j]` = `(i, a_ij)` for the nonzeros of column `j`.
    pub by_col: Vec<Vec<(usize, f64)>>,
    /// `by_row[i]` = `(j, a_ij)` for the nonzeros of row `i`.
    pub by_row: Vec<Vec<(usize, f64)>>,
}

impl Pattern {
    pub fn of(a: MatRef<'_, f64>) -> Pattern {
        let mut by_col = vec![Vec::new(); a.ncols()];
        let mut by_row = vec![Vec::new(); a.nrows()];
        for j in 0..a.ncols() {
            for i in 0..a.nrows() {
                let v = a[(i, j)];
                if v != 0.0 {
                    by_col[j].push((i, v));
                    by_row[i].push((j, v));
                }
            }
        }
        Pattern { by_col, by_row }
    }
}

impl Sparse {
    /// Sorts, sums duplicates and drops exact zeros.
    pub fn from_triplets(rows: usize, cols: usize, mut entries: Vec<(usize, usize, f64)>) -> Self {
        entries.sort_unstable_by_key(|e| (e.0, e.1));
        let mut out: Vec<(usize, usize, f64)> = Vec::with_capacity(entries.len());
        for (i, j, v) in entries {
            match out.last_mut() {
                Some(last) if last.0 == i && last.1 == j => last.2 += v,
                _ => out.push((i, j, v)),
            }
        }
        out.retain(|e| e.2 != 0.0);
        Sparse {
            rows,
            cols,
            entries: out,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    pub fn scaled(&self, alpha: f64) -> Sparse {
        if alpha == 0.0 {
            return Sparse::from_triplets(self.rows, self.cols, Vec::new());
        }
        Sparse {
            rows: self.rows,
            cols: self.cols,
            entries: self
                .entries
                .iter()
                .map(|&(i, j, v)| (i, j, alpha * v))
                .collect(),
        }
    }

    pub fn transpose(&self) -> Sparse {
        let t = self.entries.iter().map(|&(i, j, v)| (j, i, v)).collect();
        Sparse::from_triplets(self.cols, self.rows, t)
    }

    /// `self + alpha · other` (same shape), by merging the sorted entry lists.
    pub fn add_scaled(&self, other: &Sparse, alpha: f64) -> Sparse {
        let (a, b) = (&self.entries, &other.entries);
        let mut out = Vec::with_capacity(a.len() + b.len());
        let (mut p, mut q) = (0, 0);
        while p < a.len() || q < b.len() {
            let take_a = q >= b.len() || (p < a.len() && (a[p].0, a[p].1) < (b[q].0, b[q].1));
            let take_b = p >= a.len() || (q < b.len() && (b[q].0, b[q].1) < (a[p].0, a[p].1));
            if take_a {
                out.push(a[p]);
                p += 1;
            } else if take_b {
                out.push((b[q].0, b[q].1, alpha * b[q].2));
                q += 1;
            } else {
                let v = a[p].2 + alpha * b[q].2;
                if v != 0.0 {
                    out.push((a[p].0, a[p].1, v));
                }
                p += 1;
                q += 1;
            }
        }
        Sparse {
            rows: self.rows,
            cols: self.cols,
            entries: out,
        }
    }

    /// `A · self` where `a` is the pattern of a `rows_a × self.rows` constant.
    pub fn left_mul(&self, a: &Pattern, rows_a: usize) -> Sparse {
        let mut t = Vec::new();
        for &(i, j, v) in &self.entries {
            for &(r, aval) in &a.by_col[i] {
                t.push((r, j, aval * v));
            }
        }
        Sparse::from_triplets(rows_a, self.cols, t)
    }

    /// `self · B` where `b` is the pattern of a `self.cols × cols_b` constant.
    pub fn right_mul(&self, b: &Pattern, cols_b: usize) -> Sparse {
        let mut t = Vec::new();
        for &(i, j, v) in &self.entries {
            for &(c, bval) in &b.by_row[j] {
                t.push((i, c, v * bval));
            }
        }
        Sparse::from_triplets(self.rows, cols_b, t)
    }

    /// Entry `(i, j)` (binary search).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        match self.entries.binary_search_by(|e| (e.0, e.1).cmp(&(i, j))) {
            Ok(p) => self.entries[p].2,
            Err(_) => 0.0,
        }
    }

    pub fn max_abs(&self) -> f64 {
        self.entries.iter().fold(0.0, |m, e| m.max(e.2.abs()))
    }

    pub fn trace(&self) -> f64 {
        self.entries
            .iter()
            .filter(|e| e.0 == e.1)
            .map(|e| e.2)
            .sum()
    }

    /// `dst += alpha · self`.
    pub fn add_to_dense(&self, dst: &mut Mat<f64>, alpha: f64) {
        for &(i, j, v) in &self.entries {
            dst[(i, j)] += alpha * v;
        }
    }
}

/// Sparse pattern of a dense matrix (exact zeros dropped).
pub(crate) fn sparse_of_dense(a: MatRef<'_, f64>) -> Sparse {
    let mut t = Vec::new();
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            let v = a[(i, j)];
            if v != 0.0 {
                t.push((i, j, v));
            }
        }
    }
    Sparse {
        rows: a.nrows(),
        cols: a.ncols(),
        entries: t,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dense(s: &Sparse) -> Mat<f64> {
        let mut m = Mat::zeros(s.rows, s.cols);
        s.add_to_dense(&mut m, 1.0);
        m
    }

    #[test]
    fn products_match_dense_products() {
        let a = Mat::from_fn(3, 2, |i, j| {
            if (i + j) % 2 == 0 {
                (i + 2 * j) as f64 - 1.5
            } else {
                0.0
            }
        });
        let b = Mat::from_fn(4, 5, |i, j| ((i * 5 + j) % 3) as f64 - 1.0);
        let m = Sparse::from_triplets(
            2,
            4,
            vec![(0, 1, 2.0), (1, 3, -1.0), (0, 1, 0.5), (1, 0, 3.0)],
        );
        let am = m.left_mul(&Pattern::of(a.as_ref()), 3);
        let mb = m.right_mul(&Pattern::of(b.as_ref()), 5);
        let md = dense(&m);
        let diff_a = &dense(&am) - &a * &md;
        let diff_b = &dense(&mb) - &md * &b;
        assert!(diff_a.norm_max() < 1e-15);
        assert!(diff_b.norm_max() < 1e-15);
        assert_eq!(m.get(0, 1), 2.5);
        assert_eq!(m.transpose().get(1, 0), 2.5);
    }

    #[test]
    fn merge_sums_and_cancels() {
        let a = Sparse::from_triplets(2, 2, vec![(0, 0, 1.0), (1, 1, 2.0)]);
        let b = Sparse::from_triplets(2, 2, vec![(0, 0, 1.0), (0, 1, 4.0)]);
        let c = a.add_scaled(&b, -1.0);
        assert_eq!(c.entries, vec![(0, 1, -4.0), (1, 1, 2.0)]);
    }
}
