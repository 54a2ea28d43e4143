//! Reading the columns of a recorded CSV log: a header row of names, then
//! rows of comma-separated numbers (`.` decimal point; surrounding spaces
//! and a UTF-8 BOM are ignored; blank lines are skipped; fields may be
//! double-quoted).  Only the requested columns are parsed, and every error
//! names the line (1 = the header), the column and the value.

/// What went wrong in a log, with its line number.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LogError {
    /// No header row.
    #[error("the log is empty (no header row)")]
    Empty,
    /// A requested column is missing from the header.
    #[error("column `{name}` ({role}) is not in the header; columns are: {available}")]
    MissingColumn {
        /// The column name.
        name: String,
        /// What the column map uses it for.
        role: String,
        /// The header's names.
        available: String,
    },
    /// A row has fewer fields than the column needs.
    #[error("row {row} (line {line}): has {got} fields, column `{name}` is field {need}")]
    ShortRow {
        /// Data row number (from 1).
        row: usize,
        /// Line number in the file.
        line: usize,
        /// Fields on the row.
        got: usize,
        /// Field number needed (from 1).
        need: usize,
        /// Column name.
        name: String,
    },
    /// A value is not a finite number.
    #[error("row {row} (line {line}), column `{name}`: `{value}` is not a finite number")]
    NotNumeric {
        /// Data row number (from 1).
        row: usize,
        /// Line number.
        line: usize,
        /// Column name.
        name: String,
        /// The text found.
        value: String,
    },
    /// Time does not increase.
    #[error("row {row} (line {line}): time {t} s is not after the previous row's {prev} s (rows must be in increasing time order)")]
    OutOfOrder {
        /// Data row number (from 1).
        row: usize,
        /// Line number.
        line: usize,
        /// This row's time `[s]`.
        t: f64,
        /// The previous row's time `[s]`.
        prev: f64,
    },
    /// Fewer than two data rows.
    #[error("the log has {0} data rows; at least 2 are needed")]
    TooShort(usize),
}

fn split(line: &str) -> Vec<&str> {
    line.split(',')
        .map(|f| {
            let f = f.trim();
            f.strip_prefix('"')
                .and_then(|g| g.strip_suffix('"'))
                .unwrap_or(f)
                .trim()
        })
        .collect()
}

/// The requested columns of a log (`(name, role)` pairs), as numbers
/// multiplied by the factors; `values[k][row]`.
pub fn read_columns(text: &str, wanted: &[(&str, &str, f64)]) -> Result<Vec<Vec<f64>>, LogError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or(LogError::Empty)?;
    let names = split(header);
    let idx = wanted
        .iter()
        .map(|(name, role, _)| {
            names
                .iter()
                .position(|n| n == name)
                .ok_or_else(|| LogError::MissingColumn {
                    name: name.to_string(),
                    role: role.to_string(),
                    available: names.join(", "),
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut out = vec![Vec::new(); wanted.len()];
    for (row, (i, line)) in lines.enumerate() {
        let (row, line_no) = (row + 1, i + 1);
        let fields = split(line);
        for (k, (&j, (name, _, factor))) in idx.iter().zip(wanted).enumerate() {
            let Some(text) = fields.get(j) else {
                return Err(LogError::ShortRow {
                    row,
                    line: line_no,
                    got: fields.len(),
                    need: j + 1,
                    name: name.to_string(),
                });
            };
            let v: f64 = text
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| LogError::NotNumeric {
                    row,
                    line: line_no,
                    name: name.to_string(),
                    value: text.chars().take(40).collect(),
                })?;
            let v = v * factor;
            if !v.is_finite() {
                return Err(LogError::NotNumeric {
                    row,
                    line: line_no,
                    name: name.to_string(),
                    value: text.chars().take(40).collect(),
                });
            }
            out[k].push(v);
        }
    }
    Ok(out)
}

/// Errors unless `t` is strictly increasing (rows numbered from 1; the
/// header is line 1, so data row `k` is line `k + 1` when no line is blank).
pub fn check_time(t: &[f64], lines: impl Fn(usize) -> usize) -> Result<(), LogError> {
    if t.len() < 2 {
        return Err(LogError::TooShort(t.len()));
    }
    for k in 1..t.len() {
        if t[k] <= t[k - 1] {
            return Err(LogError::OutOfOrder {
                row: k + 1,
                line: lines(k + 1),
                t: t[k],
                prev: t[k - 1],
            });
        }
    }
    Ok(())
}

/// Line number of data row `row` (from 1) in `text`, skipping blank lines.
pub fn line_of_row(text: &str, row: usize) -> usize {
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .nth(row)
        .map_or(row + 1, |(i, _)| i + 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn columns_units_and_errors() {
        let log = "\u{feff}t_s, r_degps ,\"vx\"\n0,1,10\n\n0.01,2,10.5\n";
        let v = read_columns(log, &[("t_s", "time", 1.0), ("r_degps", "yaw rate", 2.0)]).unwrap();
        assert_eq!(v, vec![vec![0.0, 0.01], vec![2.0, 4.0]]);
        let e = read_columns(log, &[("nope", "speed", 1.0)])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`nope`") && e.contains("speed") && e.contains("r_degps"),
            "{e}"
        );
        let e = read_columns("t,x\n0,1\n1,abc\n", &[("x", "x", 1.0)]).unwrap_err();
        assert_eq!(
            e,
            LogError::NotNumeric {
                row: 2,
                line: 3,
                name: "x".into(),
                value: "abc".into()
            }
        );
        assert!(read_columns("t,x\n0,NaN\n", &[("x", "x", 1.0)]).is_err());
        let e = check_time(&[0.0, 0.1, 0.1], |r| r + 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("row 3") && e.contains("increasing"), "{e}");
    }

    proptest! {
        #[test]
        fn arbitrary_text_never_panics(text in "\\PC{0,300}") {
            let _ = read_columns(&text, &[("t", "time", 1.0), ("x", "x", 1.0)]);
        }

        #[test]
        fn arbitrary_csv_like_text_never_panics(rows in proptest::collection::vec("[0-9a-z.,eE+\\- \"]{0,30}", 0..20)) {
            let text = format!("t,x\n{}", rows.join("\n"));
            if let Ok(v) = read_columns(&text, &[("t", "time", 1.0), ("x", "x", 1e300)]) {
                prop_assert!(v.iter().flatten().all(|x| x.is_finite()));
                let _ = check_time(&v[0], |r| line_of_row(&text, r));
            }
        }
    }
}
