//! Writing an output folder all at once: every command that writes a
//! folder (`reproduce`, `simulate`, `replay`, `campaign`) goes through
//! [`write_atomically`], so bad input or a failure leaves no partial folder.

use std::fs;
use std::path::{Path, PathBuf};

use crate::error::CliError;

fn write_error(path: &Path) -> impl FnOnce(std::io::Error) -> CliError + '_ {
    move |source| CliError::Write {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `files` (name, contents) into the folder `out`, replacing any
/// previous folder there.  The files go into a hidden sibling folder first,
/// which is renamed to `out` only when every file has been written, so a
/// failure leaves `out` as it was and no partial folder behind.
pub fn write_atomically<C: AsRef<[u8]>>(out: &Path, files: &[(String, C)]) -> Result<(), CliError> {
    let Some(name) = out.file_name() else {
        return Err(CliError::Write {
            path: out.to_path_buf(),
            source: std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                "--out must name a folder",
            ),
        });
    };
    let name = name.to_string_lossy();
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&parent).map_err(write_error(&parent))?;
    let pid = std::process::id();
    let staging = parent.join(format!(".{name}.partial-{pid}"));
    let previous = parent.join(format!(".{name}.previous-{pid}"));

    let result = (|| {
        if staging.exists() {
            fs::remove_dir_all(&staging).map_err(write_error(&staging))?;
        }
        fs::create_dir(&staging).map_err(write_error(&staging))?;
        for (file, contents) in files {
            let path = staging.join(file);
            if let Some(folder) = path.parent() {
                fs::create_dir_all(folder).map_err(write_error(folder))?;
            }
            fs::write(&path, contents.as_ref()).map_err(write_error(&path))?;
        }
        if out.exists() {
            fs::rename(out, &previous).map_err(write_error(out))?;
        }
        fs::rename(&staging, out).map_err(write_error(out))
    })();

    match result {
        Ok(()) => {
            // The old report is gone from `out` already; failing to delete
            // its hidden copy does not make the new report wrong.
            let _ = fs::remove_dir_all(&previous);
            Ok(())
        }
        Err(e) => {
            let _ = fs::remove_dir_all(&staging);
            if previous.exists() && !out.exists() {
                let _ = fs::rename(&previous, out);
            }
            Err(e)
        }
    }
}

/// Writes one file atomically: into a hidden sibling first, renamed over
/// `out` when complete, so `out` is either the old file or the new one.
pub fn write_file_atomically(out: &Path, contents: &[u8]) -> Result<(), CliError> {
    let Some(name) = out.file_name() else {
        return Err(CliError::Write {
            path: out.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::InvalidInput, "must name a file"),
        });
    };
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&parent).map_err(write_error(&parent))?;
    let staging = parent.join(format!(
        ".{}.partial-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = fs::write(&staging, contents)
        .map_err(write_error(&staging))
        .and_then(|()| fs::rename(&staging, out).map_err(write_error(out)));
    if result.is_err() {
        let _ = fs::remove_file(&staging);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lpvev-report-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn replaces_a_previous_report_and_leaves_nothing_else() {
        let root = scratch("replace");
        let out = root.join("report");
        fs::create_dir_all(&out).expect("create");
        fs::write(out.join("stale.txt"), "old").expect("write");
        let files = vec![("a.md".to_string(), b"hello".to_vec())];
        write_atomically(&out, &files).expect("written");
        assert_eq!(fs::read_to_string(out.join("a.md")).expect("read"), "hello");
        assert!(!out.join("stale.txt").exists());
        let entries: Vec<_> = fs::read_dir(&root).expect("list").collect();
        assert_eq!(entries.len(), 1, "only the report folder remains");
        let _ = fs::remove_dir_all(&root);
    }

    #[test]
    fn a_failed_write_keeps_the_previous_report() {
        let root = scratch("fail");
        let out = root.join("report");
        fs::create_dir_all(&out).expect("create");
        fs::write(out.join("keep.txt"), "old").expect("write");
        // A file name that is an existing folder cannot be written.
        let files = vec![
            ("sub/x.md".to_string(), b"x".to_vec()),
            ("sub".to_string(), b"y".to_vec()),
        ];
        assert!(write_atomically(&out, &files).is_err());
        assert_eq!(
            fs::read_to_string(out.join("keep.txt")).expect("read"),
            "old"
        );
        let entries: Vec<_> = fs::read_dir(&root).expect("list").collect();
        assert_eq!(entries.len(), 1, "no staging folder left");
        let _ = fs::remove_dir_all(&root);
    }
}
