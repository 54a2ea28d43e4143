//! The one reader of matrices in design files: rows already read as
//! numbers (a design file's `[[…], …]`, [`Rows`]) of a known shape.  A
//! missing, ragged or non-finite entry is refused with a message naming
//! the field and the shape found; nothing is filled in.

use faer::Mat;

/// An `R × C` matrix from rows already read as numbers (a different
/// shape or a non-finite entry is refused).
pub fn from_rows<const R: usize, const C: usize>(
    m: &[Vec<f64>],
    field: &str,
) -> Result<[[f64; C]; R], String> {
    if m.len() != R || m.iter().any(|r| r.len() != C) {
        return Err(format!(
            "field `{field}`: expected {R}×{C} rows of numbers, found {} rows",
            m.len()
        ));
    }
    if let Some(x) = m.iter().flatten().find(|x| !x.is_finite()) {
        return Err(format!(
            "field `{field}`: expected {R}×{C} rows of finite numbers, found {x}"
        ));
    }
    Ok(core::array::from_fn(|i| core::array::from_fn(|j| m[i][j])))
}

/// A `rows × cols` matrix from rows already read as numbers.
pub fn dynamic_rows(m: &Rows, field: &str, rows: usize, cols: usize) -> Result<Mat<f64>, String> {
    if m.len() != rows || m.iter().any(|r| r.len() != cols) {
        return Err(format!(
            "field `{field}`: expected {rows}×{cols} rows of numbers, found {} rows",
            m.len()
        ));
    }
    if let Some(x) = m.iter().flatten().find(|x| !x.is_finite()) {
        return Err(format!(
            "field `{field}`: expected {rows}×{cols} rows of finite numbers, found {x}"
        ));
    }
    Ok(Mat::from_fn(rows, cols, |i, j| m[i][j]))
}

/// The `N` items of the field `field`, each read by `read` under the name
/// `field[j]`.
fn each_vertex<T, const R: usize, const C: usize, const N: usize>(
    items: &[T],
    field: &str,
    read: impl Fn(&T, &str) -> Result<[[f64; C]; R], String>,
) -> Result<[[[f64; C]; R]; N], String> {
    if items.len() != N {
        return Err(format!(
            "field `{field}`: {} entries, expected {N} (one per vertex)",
            items.len()
        ));
    }
    let mut out = [[[0.0; C]; R]; N];
    for (j, v) in items.iter().enumerate() {
        out[j] = read(v, &format!("{field}[{j}]"))?;
    }
    Ok(out)
}

/// Matrices in rows (a design file's `[[…], …]`).
pub type Rows = Vec<Vec<f64>>;

/// One `R × C` matrix per vertex from the `N` items of the field `field`,
/// rows already read as numbers (item `j` named `field[j]`).
pub fn per_vertex_rows<'a, const R: usize, const C: usize, const N: usize>(
    items: impl IntoIterator<Item = &'a Rows>,
    field: &str,
) -> Result<[[[f64; C]; R]; N], String> {
    let items: Vec<&Rows> = items.into_iter().collect();
    each_vertex(&items, field, |m, name| from_rows(m, name))
}

/// `N` numbers, one per vertex, each finite and `≥ 0` (constants of a
/// vertex).
pub fn per_vertex_constants<const N: usize>(
    items: &[f64],
    field: &str,
) -> Result<[f64; N], String> {
    let bad = || format!("field `{field}`: expected {N} finite numbers ≥ 0 (one per vertex)");
    if items.len() != N || items.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
        return Err(bad());
    }
    Ok(core::array::from_fn(|j| items[j]))
}

/// [`from_rows`] of a matrix of a checked [`crate::recipe::design_file::BicycleDesign`].
///
/// # Panics
/// When the shape differs, which `BicycleDesign::check` (run on every
/// read) has refused before.
pub fn checked<const R: usize, const C: usize>(m: &[Vec<f64>]) -> [[f64; C]; R] {
    match from_rows(m, "design matrix") {
        Ok(x) => x,
        Err(e) => panic!("{e} (the design file's shapes are checked on reading)"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_matrix_and_names_the_bad_shape_or_entry() {
        let m: [[f64; 2]; 2] = from_rows(&[vec![1.0, 2.0], vec![3.0, 4.5]], "a").unwrap();
        assert_eq!(m, [[1.0, 2.0], [3.0, 4.5]]);
        let e = from_rows::<2, 2>(&[vec![1.0, 2.0], vec![3.0]], "f[1]").unwrap_err();
        assert!(e.contains("field `f[1]`") && e.contains("2×2"), "{e}");
        let e = from_rows::<2, 2>(&[vec![1.0, 2.0]], "g").unwrap_err();
        assert!(e.contains("found 1 rows"), "{e}");
        let e = from_rows::<1, 2>(&[vec![1.0, f64::NAN]], "g").unwrap_err();
        assert!(e.contains("finite") && e.contains("NaN"), "{e}");
    }

    #[test]
    fn per_vertex_counts_the_vertices_and_names_the_item() {
        let items: Vec<Rows> = vec![vec![vec![1.0]], vec![vec![2.0]]];
        let m: [[[f64; 1]; 1]; 2] = per_vertex_rows(&items, "gains").unwrap();
        assert_eq!(m, [[[1.0]], [[2.0]]]);
        let e = per_vertex_rows::<1, 1, 4>(&items, "gains").unwrap_err();
        assert!(e.contains("2 entries, expected 4"), "{e}");
        let bad: Vec<Rows> = vec![vec![vec![1.0]], vec![vec![1.0, 2.0]]];
        let e = per_vertex_rows::<1, 1, 2>(&bad, "gains").unwrap_err();
        assert!(e.contains("field `gains[1]`"), "{e}");
        let c = per_vertex_constants::<2>(&[0.5, 1.0], "c1").unwrap();
        assert_eq!(c, [0.5, 1.0]);
        assert!(per_vertex_constants::<2>(&[0.5, -1.0], "c1").is_err());
        assert!(per_vertex_constants::<2>(&[0.5], "c1").is_err());
    }

    #[test]
    fn dynamic_rows_refuses_other_shapes() {
        let m = dynamic_rows(&vec![vec![1.0, 2.0]], "dk", 1, 2).unwrap();
        assert_eq!((m.nrows(), m.ncols(), m[(0, 1)]), (1, 2, 2.0));
        assert!(dynamic_rows(&vec![vec![1.0, 2.0]], "dk", 1, 1).is_err());
        assert!(dynamic_rows(&vec![vec![1.0, f64::INFINITY]], "dk", 1, 2).is_err());
    }
}
