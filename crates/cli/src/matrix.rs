//! The one reader of matrices in design files: a JSON array of rows, each
//! an array of finite numbers, of a known shape.  A missing, ragged or
//! non-numeric entry is refused with a message naming the field, the row
//! and the value found; nothing is filled in.

use faer::Mat;
use serde_json::Value;

/// The text of a JSON value in a message (long values shortened).
fn shown(v: &Value) -> String {
    let t = v.to_string();
    if t.chars().count() > 40 {
        format!("{}…", t.chars().take(40).collect::<String>())
    } else {
        t
    }
}

/// The entries of `v` as `rows × cols` numbers, row by row.
fn entries(v: &Value, field: &str, rows: usize, cols: usize) -> Result<Vec<f64>, String> {
    let expected = format!("field `{field}`: expected {rows}×{cols} rows of finite numbers");
    let r = v
        .as_array()
        .ok_or_else(|| format!("{expected}, found {}", shown(v)))?;
    if r.len() != rows {
        return Err(format!("{expected}, found {} rows", r.len()));
    }
    let mut out = Vec::with_capacity(rows * cols);
    for (i, row) in r.iter().enumerate() {
        let row = row
            .as_array()
            .ok_or_else(|| format!("{expected}; row {i} is {}", shown(row)))?;
        if row.len() != cols {
            return Err(format!("{expected}; row {i} has {} entries", row.len()));
        }
        for (j, x) in row.iter().enumerate() {
            let x = x
                .as_f64()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("{expected}; row {i}, entry {j} is {}", shown(x)))?;
            out.push(x);
        }
    }
    Ok(out)
}

/// An `R × C` matrix from the JSON rows `v` of the field `field`.
pub fn fixed<const R: usize, const C: usize>(
    v: &Value,
    field: &str,
) -> Result<[[f64; C]; R], String> {
    let e = entries(v, field, R, C)?;
    Ok(core::array::from_fn(|i| {
        core::array::from_fn(|j| e[i * C + j])
    }))
}

/// One `R × C` matrix per vertex from the `N` items of the field `field`
/// (item `j` named `field[j]`).
pub fn per_vertex<const R: usize, const C: usize, const N: usize>(
    items: &[Value],
    field: &str,
) -> Result<[[[f64; C]; R]; N], String> {
    if items.len() != N {
        return Err(format!(
            "field `{field}`: {} entries, expected {N} (one per vertex)",
            items.len()
        ));
    }
    let mut out = [[[0.0; C]; R]; N];
    for (j, v) in items.iter().enumerate() {
        out[j] = fixed(v, &format!("{field}[{j}]"))?;
    }
    Ok(out)
}

/// A `rows × cols` matrix from the JSON rows `v` of the field `field`.
pub fn dynamic(v: &Value, field: &str, rows: usize, cols: usize) -> Result<Mat<f64>, String> {
    let e = entries(v, field, rows, cols)?;
    Ok(Mat::from_fn(rows, cols, |i, j| e[i * cols + j]))
}

/// An `R × C` matrix from rows already read as numbers (the matrices of a
/// [`crate::recipe::design_file::BicycleDesign`], whose shapes its `check`
/// verified when the file was read; a different shape is refused).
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

/// Matrices in rows (a design file's `[[…], …]`).
pub type Rows = Vec<Vec<f64>>;

/// One `R × C` matrix per vertex from the `N` items of the field `field`,
/// rows already read as numbers (item `j` named `field[j]`).
pub fn per_vertex_rows<'a, const R: usize, const C: usize, const N: usize>(
    items: impl IntoIterator<Item = &'a Rows>,
    field: &str,
) -> Result<[[[f64; C]; R]; N], String> {
    let items: Vec<&Rows> = items.into_iter().collect();
    if items.len() != N {
        return Err(format!(
            "field `{field}`: {} entries, expected {N} (one per vertex)",
            items.len()
        ));
    }
    let mut out = [[[0.0; C]; R]; N];
    for (j, m) in items.iter().enumerate() {
        out[j] = from_rows(m, &format!("{field}[{j}]"))?;
    }
    Ok(out)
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
    use serde_json::json;

    #[test]
    fn reads_a_matrix_and_names_the_bad_entry() {
        let m: [[f64; 2]; 2] = fixed(&json!([[1.0, 2.0], [3.0, 4.5]]), "a").unwrap();
        assert_eq!(m, [[1.0, 2.0], [3.0, 4.5]]);
        let e = fixed::<2, 2>(&json!([[1.0, 2.0], [3.0]]), "f[1]").unwrap_err();
        assert!(
            e.contains("field `f[1]`") && e.contains("row 1 has 1 entries"),
            "{e}"
        );
        let e = fixed::<2, 2>(&json!([[1.0, "x"], [3.0, 4.0]]), "g").unwrap_err();
        assert!(e.contains("row 0, entry 1 is \"x\""), "{e}");
        let e = fixed::<2, 2>(&json!([[1.0, 2.0]]), "g").unwrap_err();
        assert!(e.contains("found 1 rows"), "{e}");
        let e = fixed::<1, 1>(&Value::Null, "g").unwrap_err();
        assert!(e.contains("found null"), "{e}");
    }

    #[test]
    fn per_vertex_counts_the_vertices_and_names_the_item() {
        let items = vec![json!([[1.0]]), json!([[2.0]])];
        let m: [[[f64; 1]; 1]; 2] = per_vertex(&items, "gains").unwrap();
        assert_eq!(m, [[[1.0]], [[2.0]]]);
        let e = per_vertex::<1, 1, 4>(&items, "gains").unwrap_err();
        assert!(e.contains("2 entries, expected 4"), "{e}");
        let bad = vec![json!([[1.0]]), json!([[1.0, 2.0]])];
        let e = per_vertex::<1, 1, 2>(&bad, "gains").unwrap_err();
        assert!(e.contains("field `gains[1]`"), "{e}");
    }

    #[test]
    fn dynamic_and_from_rows_refuse_other_shapes() {
        let m = dynamic(&json!([[1.0, 2.0]]), "dk", 1, 2).unwrap();
        assert_eq!((m.nrows(), m.ncols(), m[(0, 1)]), (1, 2, 2.0));
        assert!(dynamic(&json!([[1.0, 2.0]]), "dk", 1, 1).is_err());
        assert!(from_rows::<1, 2>(&[vec![1.0]], "c").is_err());
        assert_eq!(
            from_rows::<1, 2>(&[vec![1.0, 2.0]], "c").unwrap(),
            [[1.0, 2.0]]
        );
    }
}
