//! What an application run produces: files (CSV traces, SVG/PNG figures),
//! a markdown summary, a `summary.json` value, the checks of the software's
//! own guarantees and the claims of the book with their verdicts.
//!
//! A [`Check`] is a guarantee of the software: a certificate re-verified, a
//! solver optimum against the published one, an independent
//! re-computation, a run that completes.  A failed check means the software
//! is wrong.  A [`Claim`] is a comparative statement of the book (or an
//! acceptance target of the project) tested on the simulator: Observer 1
//! beats Observer 2, a controller tracks better than the uncontrolled car,
//! a fault is detected within a time.  A claim not reproduced is a finding,
//! reported with its numbers.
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

/// One check of a guarantee of the software (a certificate, an
/// independent re-verification, a run that completes), with the numbers
/// that decided it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Check {
    /// Short name (e.g. `observer1_certificate`).
    pub name: String,
    /// Verdict.
    pub passed: bool,
    /// Human-readable evidence (the compared numbers).
    pub detail: String,
}

/// One comparative claim of the book (or acceptance target of the
/// project), with the compared numbers and whether the run reproduced it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Claim {
    /// Identifier, `<experiment>.<name>` (e.g.
    /// `ch2.observer1_beats_observer2_test1_norm2`).
    pub id: String,
    /// The claim in words.
    pub claim: String,
    /// The compared numbers of this run.
    pub numbers: String,
    /// Whether this run reproduced the claim.
    pub reproduced: bool,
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
    /// Checks of the software's guarantees.
    pub checks: Vec<Check>,
    /// Claims of the book, with their verdicts.
    pub claims: Vec<Claim>,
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
            claims: Vec::new(),
            files: Vec::new(),
        }
    }

    /// Whether every check holds (claims not reproduced do not count).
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

    /// Records a claim as `<chapter>.<name>`: the claim in `words`, the
    /// compared `numbers` and whether they reproduce it.
    pub fn claim(
        &mut self,
        name: impl AsRef<str>,
        words: impl Into<String>,
        numbers: impl Into<String>,
        reproduced: bool,
    ) {
        self.claims.push(Claim {
            id: format!("{}.{}", self.chapter, name.as_ref()),
            claim: words.into(),
            numbers: numbers.into(),
            reproduced,
        });
    }

    /// The claims not reproduced by this run.
    pub fn claims_not_reproduced(&self) -> impl Iterator<Item = &Claim> {
        self.claims.iter().filter(|c| !c.reproduced)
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
    /// A figure with an axis whose label states no unit
    /// ([`crate::plot::states_unit`]) is an error.
    pub fn add_figure(&mut self, stem: &str, figure: &Figure) -> Result<(), AppError> {
        let missing = figure.axes_without_unit();
        if !missing.is_empty() {
            return Err(AppError::Plot(format!(
                "{stem}: axis without a unit: {}",
                missing.join("; ")
            )));
        }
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

    /// The markdown table of claims, the claims not reproduced first.
    pub fn claims_markdown(&self) -> String {
        claims_markdown(&self.claims)
    }
}

/// The markdown table of `claims` (claim, verdict, numbers), the claims not
/// reproduced first, each group in its original order.
pub fn claims_markdown(claims: &[Claim]) -> String {
    let mut s = String::from("| claim | id | verdict | numbers |\n|---|---|---|---|\n");
    let cell = |t: &str| t.replace('|', "\\|").replace('\n', " ");
    for c in claims_not_reproduced_first(claims) {
        s.push_str(&format!(
            "| {} | `{}` | {} | {} |\n",
            cell(&c.claim),
            c.id,
            claim_verdict(c.reproduced),
            cell(&c.numbers)
        ));
    }
    s
}

/// `claims` with the ones not reproduced first (a stable partition).
pub fn claims_not_reproduced_first(claims: &[Claim]) -> Vec<&Claim> {
    let mut v: Vec<&Claim> = claims.iter().filter(|c| !c.reproduced).collect();
    v.extend(claims.iter().filter(|c| c.reproduced));
    v
}

/// "reproduced" or "not reproduced".
pub fn claim_verdict(reproduced: bool) -> &'static str {
    if reproduced {
        "reproduced"
    } else {
        "not reproduced"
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

    #[test]
    fn claims_do_not_decide_passed_and_list_not_reproduced_first() {
        let mut out = ChapterOutput::new("chX", "t");
        out.check("certificate", true, "margin 1e-3");
        out.claim("a_beats_b", "A beats B", "1 < 2", true);
        out.claim("c_beats_d", "C beats D | E", "3 > 2", false);
        assert!(out.passed(), "a claim not reproduced is not a failed check");
        assert_eq!(out.claims[1].id, "chX.c_beats_d");
        let ids: Vec<&str> = out.claims_not_reproduced().map(|c| c.id.as_str()).collect();
        assert_eq!(ids, ["chX.c_beats_d"]);
        let md = out.claims_markdown();
        let (c, a) = (
            md.find("chX.c_beats_d").unwrap(),
            md.find("chX.a_beats_b").unwrap(),
        );
        assert!(c < a, "{md}");
        assert!(
            md.contains("| C beats D \\| E | `chX.c_beats_d` | not reproduced | 3 > 2 |"),
            "{md}"
        );
        assert!(md.contains("| reproduced | 1 < 2 |"));
        out.check("run", false, "diverged");
        assert!(!out.passed());
    }
}
