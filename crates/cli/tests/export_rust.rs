//! The Rust modules written by `lpvev export --rust` for the chapter-4
//! detector and the chapter-5 controller build with `rustc` against the
//! `lpvev-rt` crate (warnings denied), and a program using the chapter-5
//! module reads back the design file's controller matrices and the
//! weights `η₁ = (1/v_min − 1/vx)/(1/v_min − 1/v_max)`, `η₂ = 1 − η₁`
//! of the clipped speed (`SchedulingMap::InverseSpeed`: vertex 1 at
//! `v_max`), computed here by hand.  Skipped (with a message)
//! only when `rustc` or the `lpvev-rt` library is not found.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

mod common;
use common::{example, find_rt, find_tool, lpvev, ok, s};

fn rustc(rustc: &Path, rt: &(PathBuf, PathBuf), args: &[&str]) -> Output {
    Command::new(rustc)
        .args(["--edition", "2021"])
        .arg("--extern")
        .arg(format!("lpvev_rt={}", rt.0.display()))
        .arg("-L")
        .arg(format!("dependency={}", rt.1.display()))
        .args(args)
        .output()
        .expect("rustc runs")
}

fn export(dir: &Path, spec: &str, name: &str) -> (PathBuf, Value) {
    let design = dir.join(format!("{name}.json"));
    ok(&lpvev(&[
        "design",
        &example(spec),
        "-o",
        &s(&design),
        "--quiet",
    ]));
    let module = dir.join(format!("{name}.rs"));
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--rust",
        &s(&module),
        "--quiet",
    ]));
    let v = serde_json::from_str(&std::fs::read_to_string(&design).unwrap()).unwrap();
    (module, v)
}

/// Every number of a JSON value, depth first.
fn flat(v: &Value, out: &mut Vec<f64>) {
    match v {
        Value::Array(a) => a.iter().for_each(|x| flat(x, out)),
        Value::Number(n) => out.push(n.as_f64().unwrap()),
        _ => panic!("not a number: {v}"),
    }
}

#[test]
fn exported_rust_modules_build_and_hold_the_design() {
    let dir = std::env::temp_dir().join(format!("lpvev-export-rust-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (detector, _) = export(&dir, "ch4_fault_detector.toml", "detector");
    let (controller, d5) = export(&dir, "ch5_output_feedback.toml", "controller");
    let (Some(rc), Some(rt)) = (find_tool("rustc"), find_rt()) else {
        eprintln!("no rustc or no lpvev-rt library: skipping the build");
        return;
    };
    for m in [&detector, &controller] {
        let o = rustc(
            &rc,
            &rt,
            &[
                "--crate-type",
                "lib",
                "-D",
                "warnings",
                "--out-dir",
                &s(&dir),
                &s(m),
            ],
        );
        ok(&o);
    }

    // A program printing the chapter-5 module's constants and weights.
    let main = dir.join("main.rs");
    std::fs::write(
        &main,
        "#![allow(dead_code)]\n#[path = \"controller.rs\"]\nmod controller;\n\
         fn main() {\n\
             let mut v: Vec<f64> = Vec::new();\n\
             for x in controller::AK.iter().flatten().flatten().flatten() { v.push(*x); }\n\
             for x in controller::BK.iter().flatten().flatten() { v.push(*x); }\n\
             for x in controller::CK.iter().flatten().flatten() { v.push(*x); }\n\
             for x in controller::DK.iter().flatten() { v.push(*x); }\n\
             for s in [10.0, 20.0, 25.0, 32.5, 40.0, 60.0] { v.extend(controller::eta(s).unwrap()); }\n\
             controller::controller(1e-3).unwrap();\n\
             for x in v { println!(\"{x:?}\"); }\n\
         }\n",
    )
    .unwrap();
    let exe = dir.join("print_controller");
    ok(&rustc(&rc, &rt, &["-O", "-o", &s(&exe), &s(&main)]));
    let o = Command::new(&exe).output().expect("program runs");
    ok(&o);
    let got: Vec<f64> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    let mut want = Vec::new();
    for key in ["ak", "bk", "ck", "dk"] {
        flat(&d5[key], &mut want);
    }
    let (lo, hi) = (
        d5["scheduling"]["v_min_mps"].as_f64().unwrap(),
        d5["scheduling"]["v_max_mps"].as_f64().unwrap(),
    );
    for v in [10.0f64, 20.0, 25.0, 32.5, 40.0, 60.0] {
        let v = v.clamp(lo, hi);
        let eta1 = (1.0 / lo - 1.0 / v) / (1.0 / lo - 1.0 / hi);
        want.extend([eta1, 1.0 - eta1]);
    }
    assert_eq!(got.len(), want.len());
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        assert!(
            (g - w).abs() <= 1e-12 * (1.0 + w.abs()),
            "entry {i}: module {g} vs design file {w}"
        );
    }
}
