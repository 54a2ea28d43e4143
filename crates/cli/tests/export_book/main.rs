//! `lpvev export` of the chapter-6 (`delayed_feedback`) and chapter-7
//! (`input_constrained`) example designs:
//!
//! * the C headers build with `cc -std=c99 -Wall -Werror` and a small C
//!   driver's steps match an independent computation here: for chapter 6
//!   `δ_f = sat(K x)` with the gain read from `design.json` and the
//!   steering limit of the `car_ch6` preset; for chapter 7
//!   `M_z = fade(vx) · sat(Σᵢ ηᵢ Kᵢ ξ)` with the vertex gains and `u_max`
//!   of `design.json`, the weights of `lpvev_lpv`'s
//!   `SchedulingMap::InverseSpeedRectangle` (a second implementation of
//!   the bilinear weights) at the clipped speed, and the yaw reference of
//!   `ch7::model::DesignData`; both also against the `lpvev-rt`
//!   `Feedback` step the simulations run; to 1e-12, on inputs that
//!   include saturated steps and clipped speeds (skipped only without `cc`);
//! * the Rust modules build with `rustc` against `lpvev-rt` (warnings
//!   denied) and a program using them gives the same steps (skipped only
//!   without `rustc` or the `lpvev-rt` library);
//! * chapter 2 (`sliding_mode_observer`, dead zone and boundary layer):
//!   the C step `lpvev_smo_step` and the Rust module's `observer` run
//!   4000 steps of a recorded drive (speed sweeping through and beyond the
//!   range, sinusoidal steering, noisy yaw rate with spikes) and every
//!   `x̂`, `κ`, `e_y` matches the `lpvev-rt` sliding-mode observer built
//!   here by hand from the numbers of `design.json`, with its weights
//!   checked against `lpvev_lpv`'s `SchedulingMap::InverseSpeedRectangle`,
//!   to 1e-12 relative; the run has injecting (`κ > 0`) and quiet
//!   (`κ = 0`) steps (dead zone), residuals on both sides of `ε_y`
//!   (boundary layer), and the C error codes leave `x̂` unchanged as the
//!   runtime does; a corrupted design file is refused naming the field,
//!   and nothing is written;
//! * chapters 1 and 3 with `measurements = ["yaw_rate",
//!   "lateral_acceleration"]`: the C step and the Rust module of two
//!   outputs run a recorded drive with both measurements and match, to
//!   1e-9 relative, the `lpvev-rt` observer built here from `design.json`
//!   on `y − D(η)u` (`lpvev_rt::feedthrough`); `--sample-period` is
//!   refused with the reason;
//! * chapter 2 with both measurements: the C step and the Rust module of
//!   the two-output sliding-mode observer run the recorded drive and match,
//!   to 1e-12 relative, the `lpvev-rt` observer built here from
//!   `design.json` (`step_scheduled_output` on `y − D(η)δ`), status codes
//!   included;
//! * chapter 1 with the kinematic blend and its GNSS anchor: the header's
//!   `lpvev_gnss_*` functions and the module's `gnss()` run a drive with
//!   receiver samples and match the `lpvev-rt` `GnssFusion` built here
//!   from `design.json`, statuses included (the module bit for bit, the
//!   header to 1e-12 relative: the C library's `exp`).

use std::path::Path;
use std::process::{Command, Stdio};

use lpvev_apps::ch7::model::DesignData;
use lpvev_lpv::SchedulingMap;
use lpvev_rt::controller::Feedback;
use lpvev_rt::sliding_mode::{RectangleWeights, SlidingModeData, SlidingModeObserver, Switching};
use lpvev_rt::RtError;
use serde_json::Value;

#[path = "../common/mod.rs"]
mod common;
use common::{example, find_rt, find_tool, lpvev, ok, s, scratch};

mod feedback;
mod gnss;
mod lateral_acceleration;
mod roll_gravity;
mod sliding_mode;
mod sliding_mode_two;

/// Designs the example `spec` and exports it; the design file's JSON.
fn design_and_export(dir: &Path, spec: &str, name: &str) -> Value {
    design_and_export_path(dir, &example(spec), name)
}

/// Designs the spec file `spec` and exports it; the design file's JSON.
fn design_and_export_path(dir: &Path, spec: &str, name: &str) -> Value {
    let design = dir.join(format!("{name}.json"));
    ok(&lpvev(&["design", spec, "-o", &s(&design), "--quiet"]));
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&dir.join(format!("{name}.h"))),
        "--rust",
        &s(&dir.join(format!("{name}.rs"))),
        "--quiet",
    ]));
    serde_json::from_str(&std::fs::read_to_string(&design).unwrap()).unwrap()
}

/// Builds `main_c` (which includes the header) and feeds it `input`; the
/// output lines split into numbers.  `None` without a C compiler.
fn run_c(dir: &Path, name: &str, main_c: &str, input: &str) -> Option<Vec<Vec<f64>>> {
    let Some(cc) = find_tool("cc") else {
        eprintln!("no C compiler: skipping the C build");
        return None;
    };
    let driver = dir.join(format!("{name}_main.c"));
    std::fs::write(&driver, main_c).unwrap();
    let exe = dir.join(format!("{name}_c"));
    let o = Command::new(cc)
        .args(["-std=c99", "-Wall", "-Werror", "-ffp-contract=off", "-o"])
        .arg(&exe)
        .arg(&driver)
        .arg("-lm")
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "cc: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    Some(run_exe(&exe, input))
}

fn run_exe(exe: &Path, input: &str) -> Vec<Vec<f64>> {
    let mut child = Command::new(exe)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    // Fed from a thread: a long input would otherwise block against the
    // unread output.
    let mut stdin = child.stdin.take().unwrap();
    let bytes = input.as_bytes().to_vec();
    let feeder = std::thread::spawn(move || {
        use std::io::Write;
        stdin.write_all(&bytes).unwrap();
    });
    let out = child.wait_with_output().unwrap();
    feeder.join().unwrap();
    assert!(out.status.success(), "{} failed", exe.display());
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// Builds the exported module `name.rs` as a library (warnings denied) and
/// a program `main_rs` using it; runs the program on `input`.  `None`
/// without `rustc` or the `lpvev-rt` library.
fn run_rust(dir: &Path, name: &str, main_rs: &str, input: &str) -> Option<Vec<Vec<f64>>> {
    let (Some(rc), Some(rt)) = (find_tool("rustc"), find_rt()) else {
        eprintln!("no rustc or no lpvev-rt library: skipping the Rust build");
        return None;
    };
    let rustc = |args: &[&str]| {
        Command::new(&rc)
            .args(["--edition", "2021"])
            .arg("--extern")
            .arg(format!("lpvev_rt={}", rt.0.display()))
            .arg("-L")
            .arg(format!("dependency={}", rt.1.display()))
            .args(args)
            .output()
            .expect("rustc runs")
    };
    let module = dir.join(format!("{name}.rs"));
    ok(&rustc(&[
        "--crate-type",
        "lib",
        "-D",
        "warnings",
        "--out-dir",
        &s(dir),
        &s(&module),
    ]));
    let main = dir.join(format!("{name}_main.rs"));
    std::fs::write(&main, main_rs).unwrap();
    let exe = dir.join(format!("{name}_rs"));
    ok(&rustc(&["-O", "-o", &s(&exe), &s(&main)]));
    Some(run_exe(&exe, input))
}

fn close(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() <= 1e-12 * want.abs().max(1.0),
        "{what}: export {got:?} vs independent {want:?}"
    );
}

fn rows(v: &[Vec<f64>]) -> String {
    v.iter()
        .map(|r| {
            r.iter()
                .map(|x| format!("{x:?}"))
                .collect::<Vec<_>>()
                .join(" ")
                + "\n"
        })
        .collect()
}
