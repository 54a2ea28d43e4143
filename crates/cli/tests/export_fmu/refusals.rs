//! What `export --fmu` refuses: exit 2 with the reason and the file
//! named, and nothing written (no FMU, no `--c` header, no stray file).

use super::*;

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn an_existing_file_lpvev_did_not_write_is_kept_and_a_missing_compiler_writes_nothing() {
    if cc().is_none() {
        return;
    }
    let dir = scratch("refuse");
    let design = dir.join("d.json");
    ok(&lpvev(&[
        "design",
        &example("ch6_delayed_feedback.toml"),
        "-o",
        &s(&design),
        "--quiet",
    ]));
    let fmu = dir.join("block.fmu");

    // A user's file of that name (even a ZIP archive) is not replaced.
    let foreign = b"PK\x03\x04 someone else's archive".to_vec();
    std::fs::write(&fmu, &foreign).unwrap();
    let o = lpvev(&["export", &s(&design), "--fmu", &s(&fmu)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("block.fmu"), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("not an FMU written by lpvev"),
        "{}",
        stderr(&o)
    );
    assert_eq!(std::fs::read(&fmu).unwrap(), foreign);
    std::fs::remove_file(&fmu).unwrap();

    // No C compiler: exit 2, neither the FMU nor the header written.
    let before = files(&dir);
    let o = Command::new(env!("CARGO_BIN_EXE_lpvev"))
        .args(["export", &s(&design), "--fmu", &s(&fmu), "--c"])
        .arg(dir.join("d.h"))
        .env("CC", "no-such-compiler-lpvev")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("no-such-compiler-lpvev"),
        "{}",
        stderr(&o)
    );
    assert_eq!(files(&dir), before);

    // An FMU lpvev wrote is replaced; the same design gives the same bytes.
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--fmu",
        &s(&fmu),
        "--quiet",
    ]));
    let first = std::fs::read(&fmu).unwrap();
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--fmu",
        &s(&fmu),
        "--quiet",
    ]));
    assert_eq!(std::fs::read(&fmu).unwrap(), first);
    assert_eq!(files(&dir), ["block.fmu", "d.json"]);
    let _ = std::fs::remove_dir_all(&dir);
}
