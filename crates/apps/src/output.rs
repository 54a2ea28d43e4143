//! What an application run produces: files (CSV traces, SVG/PNG figures),
//! a markdown summary, a `summary.json` value and the list of acceptance
//! checks with their verdicts.
//!
//! Nothing is written to disk here: the caller (the CLI's `reproduce`)
//! writes the files into a temporary folder and renames it at the end, so
//! a failed run leaves nothing partial behind.

use serde_json::Value;

use crate::error::AppError;
use crate::plot::Figure;

/// One file of a result folder.
#[derive(Clone, Debug, PartialEq)]
pub struct Artifact {
    /// File name relative to the chapter's folder (e.g. `test1.csv`).
    pub name: String,
    /// Contents.
    pub bytes: Vec<u8>,
}

/// One acceptance check of a chapter (a claim of the book, or a
/// certificate), with the numbers that decided it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Check {
    /// Short name (e.g. `observer1_beats_observer2_test1`).
    pub name: String,
    /// Verdict.
    pub passed: bool,
    /// Human-readable evidence (the compared numbers).
    pub detail: String,
}

/// The result of one chapter's run.
#[derive(Clone, Debug)]
pub struct ChapterOutput {
    /// `ch2` … `ch7`.
    pub chapter: String,
    /// One-line title.
    pub title: String,
    /// Markdown body (tables in the book's layout, figure links).
    pub markdown: String,
    /// Every reported number, under the keys documented in the README.
    pub summary: Value,
    /// Acceptance checks.
    pub checks: Vec<Check>,
    /// Files (CSV, SVG, PNG).
    pub files: Vec<Artifact>,
}

impl ChapterOutput {
    /// Empty output.
    pub fn new(chapter: impl Into<String>, title: impl Into<String>) -> Self {
        ChapterOutput {
            chapter: chapter.into(),
            title: title.into(),
            markdown: String::new(),
            summary: Value::Object(Default::default()),
            checks: Vec::new(),
            files: Vec::new(),
        }
    }

    /// Whether every check passed.
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.passed)
    }

    /// Records a check.
    pub fn check(&mut self, name: impl Into<String>, passed: bool, detail: impl Into<String>) {
        self.checks.push(Check {
            name: name.into(),
            passed,
            detail: detail.into(),
        });
    }

    /// Adds a text file.
    pub fn add_text(&mut self, name: impl Into<String>, text: impl Into<String>) {
        self.files.push(Artifact {
            name: name.into(),
            bytes: text.into().into_bytes(),
        });
    }

    /// Adds a CSV table from named columns of equal length.
    pub fn add_csv(
        &mut self,
        name: impl Into<String>,
        columns: &[(&str, &[f64])],
    ) -> Result<(), AppError> {
        let name = name.into();
        let text = csv_table(columns).map_err(|e| AppError::Other(format!("{name}: {e}")))?;
        self.add_text(name, text);
        Ok(())
    }

    /// Adds `STEM.svg` and `STEM.png` and a markdown image link to the SVG.
    pub fn add_figure(&mut self, stem: &str, figure: &Figure) -> Result<(), AppError> {
        self.files.push(Artifact {
            name: format!("{stem}.svg"),
            bytes: figure.to_svg()?.into_bytes(),
        });
        self.files.push(Artifact {
            name: format!("{stem}.png"),
            bytes: figure.to_png()?,
        });
        self.markdown.push_str(&format!(
            "\n![{}]({}/{stem}.svg)\n",
            figure.title, self.chapter
        ));
        Ok(())
    }

    /// The markdown list of checks with verdicts.
    pub fn checks_markdown(&self) -> String {
        let mut s = String::from("| check | verdict | evidence |\n|---|---|---|\n");
        for c in &self.checks {
            s.push_str(&format!(
                "| {} | {} | {} |\n",
                c.name,
                if c.passed { "pass" } else { "FAIL" },
                c.detail.replace('|', "\\|")
            ));
        }
        s
    }
}

/// A CSV document (header line, then one row per sample; numbers in
/// shortest round-trip form) from named columns of equal length.
pub fn csv_table(columns: &[(&str, &[f64])]) -> Result<String, String> {
    let n = columns.first().map_or(0, |c| c.1.len());
    if let Some((name, c)) = columns.iter().find(|c| c.1.len() != n) {
        return Err(format!(
            "column `{name}` has {} rows, the first column {n}",
            c.len()
        ));
    }
    let mut s = String::new();
    s.push_str(&columns.iter().map(|c| c.0).collect::<Vec<_>>().join(","));
    s.push('\n');
    for i in 0..n {
        for (k, c) in columns.iter().enumerate() {
            if k > 0 {
                s.push(',');
            }
            s.push_str(&format!("{}", c.1[i]));
        }
        s.push('\n');
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_rejects_ragged_columns() {
        let a = [1.0, 2.0];
        let b = [1.0];
        assert!(csv_table(&[("a", &a), ("b", &b)])
            .unwrap_err()
            .contains("`b`"));
        assert_eq!(
            csv_table(&[("a", &a), ("a2", &a)]).unwrap(),
            "a,a2\n1,1\n2,2\n"
        );
    }

    #[test]
    fn passed_needs_every_check() {
        let mut out = ChapterOutput::new("chX", "t");
        assert!(out.passed());
        out.check("one", true, "");
        out.check("two", false, "1 > 2");
        assert!(!out.passed());
        assert!(out.checks_markdown().contains("FAIL"));
    }
}
