//! Fuzz tests of every reader, in process: thousands of deterministic
//! mutations of the valid files in `examples/` and of fixtures made here
//! (byte flips, truncation, deleted, duplicated and swapped lines, values
//! replaced by huge, tiny, negative, non-finite, empty, wrong-typed and
//! unit-string tokens, invalid UTF-8), each read by the same function the
//! command uses.  For every case: no panic; an error maps to exit code 2
//! ([`CliError::exit_code`]) and its message names the file, the field and
//! value of a spec error, the line of a parse error and the row and line
//! of a log error; the input file is byte-identical afterwards and nothing
//! else appears in its folder.  The guarantees are listed in
//! `crates/cli/SPECS.md` ("Bad input"); the end-to-end counterpart runs the
//! binary (`crates/cli/tests/fuzz_readers/`).

#[path = "../../tests/fuzz_common/mutate.rs"]
mod mutate;

mod files;
mod fixtures;
mod regressions;
mod specs;

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use mutate::{mutate, CSV_VALUES, JSON_VALUES, KINDS, SDPA_VALUES, TOML_VALUES};

use crate::error::CliError;
use crate::recipe::design_file::{AnyDesign, BicycleDesign, DetailedDesign, OnlineKind};
use crate::recipe::DesignSpec;
use crate::spec::columns::{ColumnMap, Columns};
use crate::spec::scenario::Overrides;
use crate::spec::{in_file, read_toml};

/// A private scratch folder for one test.
pub(super) fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "lpvev-fuzz-{tag}-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// Names and sizes of everything under `dir`.
pub(super) fn listing(dir: &Path) -> Vec<(PathBuf, u64)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            let len = e.metadata().map(|m| m.len()).unwrap_or(0);
            if p.is_dir() {
                stack.push(p.clone());
            }
            out.push((p, len));
        }
    }
    out.sort();
    out
}

/// What a failed case must say beyond the file name (reader-specific).
type Extra = fn(&CliError, &str) -> Result<(), String>;

/// The common checks of a rejected case.
pub(super) fn check_error(e: &CliError, path: &Path) -> Result<(), String> {
    let msg = e.to_string();
    if e.exit_code() != 2 {
        return Err(format!("exit code {} for: {msg}", e.exit_code()));
    }
    if !msg.contains(&path.display().to_string()) {
        return Err(format!("the message does not name the file: {msg}"));
    }
    match e {
        CliError::Spec { source, .. }
            if !msg.contains(&format!("`{}`", source.field)) || !msg.contains(&source.value) =>
        {
            return Err(format!("the message does not name field and value: {msg}"));
        }
        CliError::Parse { .. } if !msg.contains("line") => {
            return Err(format!("a parse error without its line: {msg}"));
        }
        CliError::Read { .. } if path.exists() && !msg.contains("line") => {
            return Err(format!("an existing file rejected without its line: {msg}"));
        }
        _ => {}
    }
    Ok(())
}

/// Runs `cases` mutations of each base file through `read`; returns the
/// number of cases and of rejected cases, and panics listing every case
/// that broke a guarantee (with its seed and mutation kind).
pub(super) fn fuzz<T>(
    tag: &str,
    file_name: &str,
    bases: &[Vec<u8>],
    values: &[&str],
    cases: u64,
    read: impl Fn(&Path) -> Result<T, CliError>,
    extra: Extra,
) -> (usize, usize) {
    fuzz_in(
        &scratch(tag),
        tag,
        file_name,
        bases,
        values,
        cases,
        read,
        extra,
    )
}

/// [`fuzz`] in the folder `dir`, which may hold further files the reader
/// needs; a message naming a file of `dir` (one the mutated file refers
/// to) names the file.
#[allow(clippy::too_many_arguments)]
pub(super) fn fuzz_in<T>(
    dir: &Path,
    tag: &str,
    file_name: &str,
    bases: &[Vec<u8>],
    values: &[&str],
    cases: u64,
    read: impl Fn(&Path) -> Result<T, CliError>,
    extra: Extra,
) -> (usize, usize) {
    let dir = dir.to_path_buf();
    let path = dir.join(file_name);
    let (mut total, mut rejected, mut failures) = (0, 0, Vec::new());
    for (b, base) in bases.iter().enumerate() {
        for case in 0..cases {
            let (kind, bytes) = mutate(base, case, values);
            std::fs::write(&path, &bytes).expect("write the case");
            let before = listing(&dir);
            let outcome = catch_unwind(AssertUnwindSafe(|| read(&path)));
            let what = || {
                format!(
                    "{tag} base {b} seed {case} ({}): {:?}",
                    KINDS[kind],
                    String::from_utf8_lossy(&bytes)
                        .chars()
                        .take(300)
                        .collect::<String>()
                )
            };
            total += 1;
            let verdict = match &outcome {
                Err(_) => Err("panicked".to_string()),
                Ok(Ok(_)) => Ok(()),
                Ok(Err(e)) => {
                    rejected += 1;
                    check_error(e, &path)
                        .or_else(|why| {
                            // A file the mutated one refers to (relative to it).
                            let msg = e.to_string();
                            let other = !msg.contains(&path.display().to_string())
                                && msg.contains(&format!("{}/", dir.display()));
                            if other && e.exit_code() == 2 {
                                Ok(())
                            } else {
                                Err(why)
                            }
                        })
                        .and_then(|()| extra(e, &e.to_string()))
                }
            };
            let after_bytes = std::fs::read(&path).unwrap_or_default();
            let verdict = verdict.and_then(|()| {
                if after_bytes != bytes {
                    Err("the input file changed".into())
                } else if listing(&dir) != before {
                    Err("something was written next to the input".into())
                } else {
                    Ok(())
                }
            });
            if let Err(why) = verdict {
                failures.push((why, what()));
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    // One example per kind of failure (the reason without the file path).
    let mut seen: Vec<(String, usize, String)> = Vec::new();
    for (why, case) in &failures {
        let key: String = why
            .replace(&path.display().to_string(), "FILE")
            .chars()
            .filter(|c| !c.is_ascii_digit())
            .take(70)
            .collect();
        match seen.iter_mut().find(|(k, ..)| *k == key) {
            Some(entry) => entry.1 += 1,
            None => seen.push((key, 1, format!("{case}\n    -> {why}"))),
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {total} cases broke a guarantee, {} kinds:\n{}",
        failures.len(),
        seen.len(),
        seen.iter()
            .map(|(_, n, example)| format!("[{n} cases] {example}"))
            .collect::<Vec<_>>()
            .join("\n")
    );
    (total, rejected)
}

pub(super) fn no_extra(_: &CliError, _: &str) -> Result<(), String> {
    Ok(())
}

/// A log error naming a row must give its line too.
pub(super) fn row_and_line(_: &CliError, msg: &str) -> Result<(), String> {
    if msg.contains("row ") && !msg.contains("line ") {
        return Err(format!("a row without its line: {msg}"));
    }
    Ok(())
}

pub(super) fn examples(names: &[&str]) -> Vec<Vec<u8>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    names
        .iter()
        .map(|n| std::fs::read(dir.join(n)).expect("example file"))
        .collect()
}

/// Asserts that some but not all cases were rejected (the mutations reach
/// past the first checks and the readers accept what stays valid).
pub(super) fn assert_mixed((total, rejected): (usize, usize), tag: &str) {
    eprintln!("{tag}: {rejected} of {total} mutated files rejected");
    assert!(
        rejected > total / 4,
        "{tag}: only {rejected} of {total} rejected"
    );
    assert!(
        rejected < total,
        "{tag}: every one of {total} cases rejected"
    );
}
