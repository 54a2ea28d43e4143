//! Builds the FMU's shared library from its sources with the system C
//! compiler (`$CC`, else `cc` on `PATH`): `cc -shared -fPIC -O2
//! -ffp-contract=off` (no FMA contraction, so the library computes what
//! `lpvev replay` computes, bit for bit) in a private temporary folder
//! that is removed afterwards, success or not.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::error::CliError;

/// The compile flags of the linux64 binary (also written into
/// `sources/README.txt`).
pub const FLAGS: [&str; 6] = [
    "-std=c99",
    "-shared",
    "-fPIC",
    "-O2",
    "-ffp-contract=off",
    "-o",
];

/// The C compiler: `$CC` if set (a name on `PATH` or a path), else `cc`.
pub fn compiler() -> Result<PathBuf, CliError> {
    let name = std::env::var_os("CC")
        .filter(|c| !c.is_empty())
        .unwrap_or_else(|| "cc".into());
    let given = PathBuf::from(&name);
    let found = if given.components().count() > 1 {
        given.is_file().then_some(given)
    } else {
        std::env::var_os("PATH").and_then(|path| {
            std::env::split_paths(&path)
                .map(|d| d.join(&name))
                .find(|p| p.is_file())
        })
    };
    found.ok_or_else(|| {
        CliError::Usage(format!(
            "export --fmu builds the FMU's binary with a C compiler, and `{}` was not found \
             (install one, e.g. Debian's `gcc`, or set CC); nothing was written",
            name.to_string_lossy()
        ))
    })
}

/// A temporary folder removed when dropped.
struct TempDir(PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn temp_dir() -> Result<TempDir, CliError> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    let base = std::env::temp_dir();
    for _ in 0..100 {
        let n = COUNT.fetch_add(1, Ordering::Relaxed);
        let dir = base.join(format!("lpvev-fmu-{}-{n}", std::process::id()));
        match std::fs::create_dir(&dir) {
            Ok(()) => return Ok(TempDir(dir)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(source) => return Err(CliError::Write { path: dir, source }),
        }
    }
    Err(CliError::Write {
        path: base,
        source: std::io::Error::other("no free temporary folder name"),
    })
}

/// The shared library `identifier.so` of the `sources` (name, text): the
/// C file `main` and the headers it includes.
pub fn shared_library(
    cc: &Path,
    identifier: &str,
    sources: &[(&str, &str)],
    main: &str,
) -> Result<Vec<u8>, CliError> {
    let dir = temp_dir()?;
    for (name, text) in sources {
        let path = dir.0.join(name);
        std::fs::write(&path, text).map_err(|source| CliError::Write { path, source })?;
    }
    let lib = dir.0.join(format!("{identifier}.so"));
    let out = Command::new(cc)
        .args(FLAGS)
        .arg(&lib)
        .arg(main)
        .arg("-lm")
        .current_dir(&dir.0)
        .output()
        .map_err(|e| {
            CliError::Runtime(format!("cannot run the C compiler {}: {e}", cc.display()))
        })?;
    if !out.status.success() {
        return Err(CliError::Runtime(format!(
            "the C compiler {} failed on the FMU's sources: {}",
            cc.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    std::fs::read(&lib).map_err(|source| CliError::Read { path: lib, source })
}
