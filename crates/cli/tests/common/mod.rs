//! Helpers shared by the `lpvev` integration tests: run the binary, read
//! its output, find the example files and make a private scratch folder.
//! Each test file uses only some of them.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

/// Runs the `lpvev` binary built for this test.
pub fn lpvev(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lpvev"))
        .args(args)
        .output()
        .expect("the lpvev binary runs")
}

/// Runs the `lpvev` binary built for this test in the folder `dir`.
pub fn lpvev_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lpvev"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the lpvev binary runs")
}

/// Standard output as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Asserts exit code 0, showing standard error otherwise.
pub fn ok(o: &Output) {
    assert_eq!(o.status.code(), Some(0), "stderr: {}", stderr(o));
}

/// Path of a file in the workspace's `examples/` folder.
pub fn example(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

/// An empty folder for one test, private to this test binary and process.
pub fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "lpvev-{}-{tag}-{}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// A path as a command-line argument.
pub fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// A JSON file, parsed.
pub fn json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).expect("read json")).expect("valid json")
}

/// An executable on `PATH`.
pub fn find_tool(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|p| p.join(name))
        .find(|p| p.is_file())
}

/// The newest `liblpvev_rt-*.rlib` next to this test binary.
pub fn find_rt() -> Option<(PathBuf, PathBuf)> {
    let deps = std::env::current_exe().ok()?.parent()?.to_path_buf();
    let newest = std::fs::read_dir(&deps)
        .ok()?
        .filter_map(Result::ok)
        .filter(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            n.starts_with("liblpvev_rt-") && n.ends_with(".rlib")
        })
        .max_by_key(|e| e.metadata().and_then(|m| m.modified()).ok())?;
    Some((newest.path(), deps))
}

/// Runs a failing command: exit 2, the message pieces on stderr, nothing
/// on stdout, and `out` not created.
pub fn fails_with(args: &[&str], out: &Path, pieces: &[&str]) {
    let o = lpvev(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert!(
        o.stdout.is_empty(),
        "stdout: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    for p in pieces {
        assert!(err.contains(p), "`{p}` not in: {err}");
    }
    assert!(!out.exists(), "{} was created", out.display());
    let parent = out.parent().unwrap();
    let leftovers: Vec<_> = std::fs::read_dir(parent)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("partial"))
        .collect();
    assert!(leftovers.is_empty(), "staging left behind: {leftovers:?}");
}

/// Copies the files of the folder `from` (not its sub-folders) into a new
/// folder `to`.
pub fn copy_folder(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).expect("create the copy");
    for e in std::fs::read_dir(from).expect("read the folder").flatten() {
        if e.path().is_file() {
            std::fs::copy(e.path(), to.join(e.file_name())).expect("copy a file");
        }
    }
}

/// The observer design of `examples/ch1_observer.toml`, written into `dir`.
pub fn observer_design(dir: &Path) -> PathBuf {
    let out = dir.join("design_observer.json");
    ok(&lpvev(&[
        "design",
        &example("ch1_observer.toml"),
        "-o",
        &s(&out),
        "--quiet",
    ]));
    out
}
