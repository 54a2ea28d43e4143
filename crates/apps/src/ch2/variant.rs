//! The chapter run over its variants (plant × speed source): the observers
//! are designed once per vehicle, the records simulated once per vehicle
//! and replayed with each speed source; the primary variant gives the
//! tables, figures and `summary.json` top level, every other variant a
//! section of the report, its checks and claims under its key
//! (`key.check`, `ch2.key.claim`) and `summary.json` `variants.key`.
//! Every variant's checks count: the chapter passes only if they hold on
//! all of them; a claim is reproduced or not per variant.

use super::observers::{self, Observers};
use super::trials::Records;
use super::{run_designed, Variant};
use crate::{AppError, ChapterOutput};

/// `markdown` without its first heading line, every heading one level deeper.
fn as_section(markdown: &str) -> String {
    markdown
        .lines()
        .skip_while(|l| !l.starts_with("## "))
        .map(|l| {
            if l.starts_with('#') {
                format!("#{l}\n")
            } else {
                format!("{l}\n")
            }
        })
        .collect()
}

/// Runs every variant (the first is the primary) and merges their outputs.
pub(super) fn run_variants(variants: &[Variant]) -> Result<ChapterOutput, AppError> {
    let first = variants
        .first()
        .ok_or_else(|| AppError::Other("no variants".into()))?;
    let mut designed: Option<(String, Observers)> = None;
    let mut records = Records::new();
    let mut main: Option<ChapterOutput> = None;
    let mut sections = String::new();
    let mut summaries = serde_json::Map::new();
    for v in variants {
        let name = v.cfg.vehicle.name.clone();
        if designed.as_ref().map(|d| &d.0) != Some(&name) {
            records.clear();
            designed = Some((name, observers::design_observers(&v.cfg)?));
        }
        let obs = &designed.as_ref().expect("designed above").1;
        let out = run_designed(&v.cfg, obs, &mut records, main.is_none())?;
        match main.as_mut() {
            None => {
                let mut out = out;
                out.markdown = format!(
                    "# Chapter 2 — {}\n\n## Variant: {}\n\n{}",
                    out.title,
                    first.title,
                    as_section(&out.markdown)
                );
                main = Some(out);
            }
            Some(m) => {
                sections.push_str(&format!("\n## Variant: {}\n\n", v.title));
                sections.push_str(&as_section(&out.markdown));
                for c in out.checks {
                    m.check(format!("{}.{}", v.key, c.name), c.passed, c.detail);
                }
                for c in out.claims {
                    let name = c.id.strip_prefix("ch2.").unwrap_or(&c.id);
                    m.claim(
                        format!("{}.{name}", v.key),
                        format!("{} ({})", c.claim, v.title),
                        c.numbers,
                        c.reproduced,
                    );
                }
                summaries.insert(v.key.to_string(), out.summary);
            }
        }
    }
    let mut main = main.ok_or_else(|| AppError::Other("no variants".into()))?;
    main.markdown.push_str(&sections);
    main.summary["variants"] = serde_json::Value::Object(summaries);
    main.summary["primary_variant"] = serde_json::json!(first.title);
    Ok(main)
}
