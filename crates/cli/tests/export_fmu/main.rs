//! `lpvev export design.json --fmu OUT.fmu`, judged from outside the code
//! under test:
//!
//! * the archive passes `unzip -t` (when installed) and a reader written
//!   here; `modelDescription.xml` names every variable with its unit and
//!   causality;
//! * a co-simulation master written here in C (`driver.c`, `dlopen` of
//!   `binaries/linux64/ID.so`) steps the observers of chapters 1, 2 and 3
//!   (one output, and with the lateral acceleration; blended with the
//!   kinematics, with and without the roll-gravity correction, with a
//!   GNSS anchor taking a `[gnss]` column) over a
//!   recorded log with irregular intervals and speeds beyond the range,
//!   and every `sideslip_hat`, `yaw_rate_hat` (and a blend's
//!   `sideslip_observer`) equals `lpvev replay`'s `beta_hat_rad`,
//!   `r_hat_radps` (`beta_observer_rad`) of the same rows bit for bit;
//! * the chapter-4 fault detector's `residual`, `J` and `alarm` at the end
//!   of each step equal replay's row of the step's start bit for bit, with
//!   a threshold crossed mid-log and a warm-up;
//! * the controllers' outputs (chapters 1, 5, 6, 7) equal the exported
//!   header's own step functions called by a C program including it;
//! * refusals: an existing file lpvev did not write, a missing C
//!   compiler: exit 2, nothing written.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

#[path = "../common/mod.rs"]
mod common;
use common::{example, find_tool, lpvev, ok, s, scratch, stderr};

mod controllers;
mod detector;
mod observers;
mod refusals;

/// Designs the spec file `spec` into `dir/name.json`; exports `name.h`
/// and `name.fmu`.  The design, header and FMU paths.
fn design_and_export(dir: &Path, spec: &str, name: &str) -> (PathBuf, PathBuf, PathBuf) {
    let design = dir.join(format!("{name}.json"));
    ok(&lpvev(&["design", spec, "-o", &s(&design), "--quiet"]));
    let (h, f) = (
        dir.join(format!("{name}.h")),
        dir.join(format!("{name}.fmu")),
    );
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&h),
        "--fmu",
        &s(&f),
        "--quiet",
    ]));
    (design, h, f)
}

/// The entries of a ZIP archive of stored entries (name, data), read from
/// its local headers (PKWARE APPNOTE 4.3.7).
fn unzip(bytes: &[u8]) -> Vec<(String, Vec<u8>)> {
    let u16_at = |p: usize| u16::from_le_bytes([bytes[p], bytes[p + 1]]) as usize;
    let u32_at = |p: usize| u32::from_le_bytes(bytes[p..p + 4].try_into().unwrap()) as usize;
    let mut out = Vec::new();
    let mut p = 0;
    while bytes[p..].starts_with(b"PK\x03\x04") {
        assert_eq!(u16_at(p + 8), 0, "entry {} is not stored", out.len());
        let (size, usize_) = (u32_at(p + 18), u32_at(p + 22));
        assert_eq!(size, usize_);
        let (n, x) = (u16_at(p + 26), u16_at(p + 28));
        let name = String::from_utf8(bytes[p + 30..p + 30 + n].to_vec()).unwrap();
        let start = p + 30 + n + x;
        out.push((name, bytes[start..start + size].to_vec()));
        p = start + size;
    }
    assert!(bytes[p..].starts_with(b"PK\x01\x02"), "central directory");
    out
}

/// An FMU unpacked into `dir/name/`: the model description text and the
/// shared library's path.  Checks the archive with `unzip -t` when present.
fn unpack(dir: &Path, fmu: &Path, name: &str) -> (String, PathBuf) {
    if let Some(unzip_tool) = find_tool("unzip") {
        let o = Command::new(unzip_tool)
            .arg("-t")
            .arg(fmu)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "unzip -t: {}",
            String::from_utf8_lossy(&o.stdout)
        );
    }
    let entries = unzip(&std::fs::read(fmu).unwrap());
    let names: Vec<&str> = entries.iter().map(|e| e.0.as_str()).collect();
    let root = dir.join(name);
    let mut lib = None;
    for (n, data) in &entries {
        let path = root.join(n);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, data).unwrap();
        if n.starts_with("binaries/linux64/") {
            lib = Some(path);
        }
    }
    for want in [
        "modelDescription.xml",
        "sources/fmu.c",
        "sources/lpvev_design.h",
    ] {
        assert!(names.contains(&want), "{want} missing in {names:?}");
    }
    let xml = String::from_utf8(entries[0].1.clone()).unwrap();
    assert_eq!(entries[0].0, "modelDescription.xml");
    (xml, lib.expect("a linux64 binary"))
}

/// One `ScalarVariable` of a model description.
#[derive(Debug)]
struct Var {
    name: String,
    vr: u32,
    causality: String,
    ty: String,
    unit: Option<String>,
}

fn attr(text: &str, key: &str) -> Option<String> {
    let start = text.find(&format!(" {key}=\""))? + key.len() + 3;
    let len = text[start..].find('"')?;
    Some(text[start..start + len].to_string())
}

/// The variables of a model description, in order.
fn variables(xml: &str) -> Vec<Var> {
    xml.split("<ScalarVariable")
        .skip(1)
        .map(|chunk| {
            let chunk = &chunk[..chunk.find("</ScalarVariable>").unwrap()];
            let ty_start = chunk.find(">\n").unwrap() + 2;
            let inner = chunk[ty_start..].trim_start();
            Var {
                name: attr(chunk, "name").unwrap(),
                vr: attr(chunk, "valueReference").unwrap().parse().unwrap(),
                causality: attr(chunk, "causality").unwrap(),
                ty: inner[1..inner.find([' ', '/']).unwrap()].to_string(),
                unit: attr(inner, "unit"),
            }
        })
        .collect()
}

/// The variable `name`, checked to have `causality` and `unit`.
fn var<'a>(vars: &'a [Var], name: &str, causality: &str, unit: Option<&str>) -> &'a Var {
    let v = vars
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name} in {vars:?}"));
    assert_eq!(v.causality, causality, "{name}");
    assert_eq!(v.unit.as_deref(), unit, "{name}");
    v
}

/// The C compiler, or `None` (the test is skipped: export --fmu needs it).
fn cc() -> Option<PathBuf> {
    let cc = find_tool("cc");
    if cc.is_none() {
        eprintln!("no C compiler: skipping the FMU tests");
    }
    cc
}

/// Builds the test master `driver.c` into `dir`.
fn driver(dir: &Path) -> PathBuf {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/export_fmu/driver.c");
    let exe = dir.join("driver");
    let o = Command::new(cc().unwrap())
        .args(["-std=c99", "-Wall", "-Werror", "-O2", "-o"])
        .arg(&exe)
        .arg(src)
        .arg("-ldl")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "cc driver.c: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    exe
}

/// The model description's `guid`.
fn guid(xml: &str) -> String {
    attr(xml, "guid").expect("guid")
}

fn vrs(list: &[&Var]) -> String {
    list.iter()
        .map(|v| v.vr.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

/// Runs the master on `rows` (`t, h, inputs…`): per row the Real outputs
/// then the Boolean outputs (as 0/1) read before the step.
fn run_fmu(
    dir: &Path,
    lib: &Path,
    xml: &str,
    inputs: &[&Var],
    reals: &[&Var],
    bools: &[&Var],
    rows: &[Vec<f64>],
) -> Vec<Vec<f64>> {
    run_fmu_with(dir, lib, xml, (inputs, reals, bools), &[], rows)
}

/// [`run_fmu`] with parameters set in initialisation mode.
fn run_fmu_with(
    dir: &Path,
    lib: &Path,
    xml: &str,
    (inputs, reals, bools): (&[&Var], &[&Var], &[&Var]),
    params: &[(&Var, f64)],
    rows: &[Vec<f64>],
) -> Vec<Vec<f64>> {
    let exe = driver(dir);
    let text: String = rows
        .iter()
        .map(|r| {
            r.iter()
                .map(|x| format!("{x:?}"))
                .collect::<Vec<_>>()
                .join(" ")
                + "\n"
        })
        .collect();
    run_exe(
        Command::new(exe)
            .arg(lib)
            .arg(guid(xml))
            .arg(vrs(inputs))
            .arg(vrs(reals))
            .arg(vrs(bools))
            .arg(
                params
                    .iter()
                    .map(|(v, x)| format!("{}={x:?}", v.vr))
                    .collect::<Vec<_>>()
                    .join(" "),
            ),
        &text,
    )
}

/// Runs `cmd` with `input` on stdin; its output lines as numbers.
fn run_exe(cmd: &mut Command, input: &str) -> Vec<Vec<f64>> {
    let mut child = cmd
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let bytes = input.as_bytes().to_vec();
    let feeder = std::thread::spawn(move || {
        use std::io::Write;
        stdin.write_all(&bytes).unwrap();
    });
    let out = child.wait_with_output().unwrap();
    feeder.join().unwrap();
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| {
            l.split_whitespace()
                .map(|x| x.parse().unwrap_or_else(|_| panic!("line {l:?}")))
                .collect()
        })
        .collect()
}
