//! Atomic replacement of an output, undone on failure, panic and signal:
//! a hidden staging sibling swapped in by `rename`, the previous output
//! moved aside for the instant of the swap (rules in the parent module).

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::{read_manifest, refused, write_error};
use crate::error::CliError;

/// One replacement under way: `staging` is renamed over `out`; `previous`
/// holds the old `out` for the instant of the swap.
#[derive(Clone, Debug)]
struct Pending {
    out: PathBuf,
    staging: PathBuf,
    previous: PathBuf,
}

/// Replacements under way, for the signal handler.  The swap itself runs
/// with this lock held, so the handler sees either the state before it or
/// the state after it.
static PENDING: Mutex<Vec<Pending>> = Mutex::new(Vec::new());

fn pending() -> std::sync::MutexGuard<'static, Vec<Pending>> {
    PENDING.lock().unwrap_or_else(|e| e.into_inner())
}

const PARTIAL: &str = "lpvev-partial";
const PREVIOUS: &str = "lpvev-previous";

fn sibling(out: &Path, tag: &str, pid: u32) -> Result<PathBuf, CliError> {
    let Some(name) = out.file_name() else {
        return Err(refused(out, "it does not name a file or folder"));
    };
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok(parent.join(format!(".{}.{tag}-{pid}", name.to_string_lossy())))
}

fn remove_any(p: &Path) {
    match fs::symlink_metadata(p) {
        Ok(m) if m.is_dir() => {
            let _ = fs::remove_dir_all(p);
        }
        Ok(_) => {
            let _ = fs::remove_file(p);
        }
        Err(_) => {}
    }
}

/// Undoes `p`: removes the staging copy; puts the previous output back if
/// the swap had moved it aside, or drops it if the swap completed.
fn undo(p: &Pending) {
    remove_any(&p.staging);
    if fs::symlink_metadata(&p.previous).is_ok() {
        if fs::symlink_metadata(&p.out).is_err() {
            let _ = fs::rename(&p.previous, &p.out);
        } else {
            remove_any(&p.previous);
        }
    }
}

/// A staging path registered for cleanup; [`Staging::commit`] swaps it
/// in, dropping it without a commit (an error or a panic) undoes it.
pub(super) struct Staging {
    p: Pending,
    done: bool,
}

impl Staging {
    pub(super) fn new(out: &Path) -> Result<Self, CliError> {
        let pid = std::process::id();
        let p = Pending {
            out: out.to_path_buf(),
            staging: sibling(out, PARTIAL, pid)?,
            previous: sibling(out, PREVIOUS, pid)?,
        };
        if let Some(parent) = p.staging.parent() {
            fs::create_dir_all(parent).map_err(write_error(parent))?;
        }
        // Ours from an earlier, failed attempt of this same process.
        remove_any(&p.staging);
        pending().push(p.clone());
        Ok(Staging { p, done: false })
    }

    #[cfg(test)]
    pub(super) fn path(&self) -> &Path {
        &self.p.staging
    }

    /// Runs `f` on the staging path with the lock held: the signal handler
    /// (which undoes and exits with the lock held) never races a write, so
    /// no write can recreate a staging path it removed.
    pub(super) fn locked<T>(&self, f: impl FnOnce(&Path) -> T) -> T {
        let _list = pending();
        f(&self.p.staging)
    }

    pub(super) fn commit(mut self) -> Result<(), CliError> {
        let p = self.p.clone();
        let result = {
            let mut list = pending();
            let r = (|| {
                if fs::symlink_metadata(&p.out).is_ok() {
                    fs::rename(&p.out, &p.previous).map_err(write_error(&p.out))?;
                }
                fs::rename(&p.staging, &p.out).map_err(write_error(&p.out))
            })();
            if r.is_ok() {
                remove_any(&p.previous);
            } else {
                undo(&p);
            }
            list.retain(|q| q.staging != p.staging);
            r
        };
        self.done = true;
        result
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.done {
            let mut list = pending();
            undo(&self.p);
            list.retain(|q| q.staging != self.p.staging);
        }
    }
}

/// Installs the SIGINT/SIGTERM/SIGHUP handler that undoes every
/// replacement under way and exits with status 130.  Without a write under
/// way there is nothing to undo: the previous output was never touched.
pub fn install_signal_cleanup() {
    // A second installation (tests) fails harmlessly.
    let _ = ctrlc::set_handler(|| {
        let list = pending();
        for p in list.iter() {
            undo(p);
        }
        eprintln!("interrupted: nothing was written; the previous output is unchanged");
        std::process::exit(130);
    });
}

fn process_alive(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    let proc = Path::new("/proc");
    if !proc.is_dir() {
        // Without /proc we cannot tell: leave the sibling alone.
        return true;
    }
    proc.join(pid.to_string()).exists()
}

/// Removes (or, for a moved-aside previous output whose `out` is missing,
/// restores) the hidden siblings of `out` that a killed lpvev process left:
/// named `.NAME.lpvev-partial-PID` / `.NAME.lpvev-previous-PID`, `PID` not
/// running, and — for a folder — holding lpvev's manifest.
pub(super) fn tidy_stale_siblings(out: &Path) {
    let (Some(name), Some(parent)) = (out.file_name(), out.parent()) else {
        return;
    };
    let parent = if parent.as_os_str().is_empty() {
        Path::new(".")
    } else {
        parent
    };
    let name = name.to_string_lossy();
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        for tag in [PARTIAL, PREVIOUS] {
            let prefix = format!(".{name}.{tag}-");
            let Some(pid) = file
                .strip_prefix(&prefix)
                .and_then(|s| s.parse::<u32>().ok())
            else {
                continue;
            };
            if process_alive(pid) {
                continue;
            }
            let path = entry.path();
            let ours = match fs::symlink_metadata(&path) {
                Ok(m) if m.is_dir() => read_manifest(&path).is_some(),
                Ok(m) => m.is_file(),
                Err(_) => false,
            };
            if !ours {
                continue;
            }
            if tag == PREVIOUS && fs::symlink_metadata(out).is_err() {
                let _ = fs::rename(&path, out);
            } else {
                remove_any(&path);
            }
        }
    }
}
