//! `lpvev export --sample-period` of the chapter-1 observer
//! (`crates/cli/SPECS.md`, "ECU sample period"):
//!
//! * the exported C step, compiled with `cc -Wall -Werror
//!   -ffp-contract=off`, runs at 100 Hz (one call per 10 ms) on a recorded
//!   drive (`lpvev simulate` of `examples/scenario_ch2.toml`: random
//!   steering while the speed sweeps 3 → 9 → 4 m/s, noisy sensors,
//!   resampled to 100 Hz) and stays within a derived bound of the
//!   continuous-time observer's estimate on the same log: the observer
//!   `x̂̇ = A(η)x̂ + B(η)u + L(η)(y − Cx̂)` with the held inputs integrated
//!   here by RK4 at 0.1 ms from the design file's vertex matrices, with
//!   the weights of `lpvev_lpv`'s `SchedulingMap` (`InverseSpeedTriangle`);
//!   the bound: with `e = x̂ − x̂_ref`, `e⁺ = M(η)e + d`, `‖M(η)e‖_P ≤ ρ‖e‖_P`
//!   (the certificate's contraction ρ), and the defect
//!   `‖d‖₂ ≤ ε_Φ‖x̂_ref‖ + ε_Γ‖(u, y)‖` (the reported blend errors), so
//!   `‖e‖₂ ≤ √κ(P) max‖d‖/(1 − ρ)`; and the error is below 2 % of the
//!   signal;
//! * the same log through today's explicit-Euler step at h = 10 ms
//!   diverges (the error pole near −900 1/s gives |1 + hλ| ≈ 8);
//! * the Rust module (`observer_discrete()` with the exported constants,
//!   and `observer_at(SAMPLE_PERIOD)` discretising at start-up) gives the
//!   same numbers as the C header, bit for bit;
//! * a period at which the vertex blend is inaccurate (the blend error,
//!   recomputed here with `lpvev_lpv`'s exponential, above
//!   `--max-blend-error`) is refused: exit 2, the reason, a period that
//!   works (checked), nothing written; as is a malformed period;
//! * observers of the yaw rate and the lateral acceleration run the blend
//!   form (`two_outputs.rs`);
//! * the chapter-2 and 4 exports refuse `--sample-period`, chapter 6 above
//!   its verified 2.5 ms, chapters 5 and 7 accept it (exit 2 with the
//!   reason and nothing written, or the step form in `--json`).

// Index loops read like the matrix formulas they implement.
#![allow(clippy::needless_range_loop)]

use std::path::Path;
use std::process::{Command, Stdio};

use serde_json::Value;

#[path = "../common/mod.rs"]
mod common;
use common::{example, find_rt, find_tool, json, lpvev, ok, s, scratch, stderr, stdout};

mod refusals;
mod step;
mod two_outputs;

type M2 = [[f64; 2]; 2];

fn rows(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        })
        .collect()
}

/// The continuous-time observer of a design file.
struct Observer {
    a: Vec<M2>,
    b: Vec<M2>,
    c: [f64; 2],
    l: Vec<[f64; 2]>,
    map: lpvev_lpv::SchedulingMap,
    range: (f64, f64),
}

impl Observer {
    fn of(d: &Value) -> Observer {
        let m2 = |v: &Value| {
            let r = rows(v);
            [[r[0][0], r[0][1]], [r[1][0], r[1][1]]]
        };
        let vs = d["vertices"].as_array().unwrap();
        let c = rows(&vs[0]["c"]);
        let (lo, hi) = (
            d["scheduling"]["v_min_mps"].as_f64().unwrap(),
            d["scheduling"]["v_max_mps"].as_f64().unwrap(),
        );
        let map = match d["scheduling"]["polytope"].as_str().unwrap() {
            "chord" => lpvev_lpv::SchedulingMap::InverseSpeedTriangle {
                v_min: lo,
                v_max: hi,
            },
            "taylor" => lpvev_lpv::SchedulingMap::Taylor {
                v_min: lo,
                v_max: hi,
            },
            p => panic!("polytope {p}"),
        };
        Observer {
            a: vs.iter().map(|v| m2(&v["a"])).collect(),
            b: vs.iter().map(|v| m2(&v["b"])).collect(),
            c: [c[0][0], c[0][1]],
            l: d["gains"]
                .as_array()
                .unwrap()
                .iter()
                .map(|g| {
                    let r = rows(g);
                    [r[0][0], r[1][0]]
                })
                .collect(),
            map,
            range: (lo, hi),
        }
    }

    /// `x̂̇` at frozen weights and held inputs.
    fn f(&self, eta: &[f64], x: &[f64; 2], u: &[f64; 2], y: f64) -> [f64; 2] {
        let nu = y - (self.c[0] * x[0] + self.c[1] * x[1]);
        let mut out = [0.0; 2];
        for (j, &e) in eta.iter().enumerate() {
            for i in 0..2 {
                out[i] += e
                    * (self.a[j][i][0] * x[0]
                        + self.a[j][i][1] * x[1]
                        + self.b[j][i][0] * u[0]
                        + self.b[j][i][1] * u[1]
                        + self.l[j][i] * nu);
            }
        }
        out
    }

    /// RK4 over `t` in `n` substeps.
    fn rk4(&self, vx: f64, x: [f64; 2], u: &[f64; 2], y: f64, t: f64, n: usize) -> [f64; 2] {
        let eta = self
            .map
            .weights(&[vx.clamp(self.range.0, self.range.1)])
            .unwrap();
        let h = t / n as f64;
        let mut x = x;
        let add = |x: &[f64; 2], k: &[f64; 2], s: f64| [x[0] + s * k[0], x[1] + s * k[1]];
        for _ in 0..n {
            let k1 = self.f(&eta, &x, u, y);
            let k2 = self.f(&eta, &add(&x, &k1, h / 2.0), u, y);
            let k3 = self.f(&eta, &add(&x, &k2, h / 2.0), u, y);
            let k4 = self.f(&eta, &add(&x, &k3, h), u, y);
            for i in 0..2 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        x
    }
}

const DRIVER: &str = r#"
#include <stdio.h>
#include "design.h"
/* stdin: "vx mz delta r" per 10 ms row; stdout: "rc xhat0 xhat1" after the step. */
int main(void) {
    double xhat[LPVEV_NX] = {0.0, 0.0};
    double vx, mz, delta, r, nu[LPVEV_NY], eta[LPVEV_NV];
    while (scanf("%lf %lf %lf %lf", &vx, &mz, &delta, &r) == 4) {
        double u[LPVEV_NU] = {mz, delta}, y[LPVEV_NY] = {r};
        int rc;
        if (lpvev_weights(vx, eta) != 0) return 3;
#ifdef EULER
        rc = lpvev_observer_step(xhat, eta, u, y, 0.01, nu);
#else
        rc = lpvev_observer_step(xhat, eta, u, y, nu);
#endif
        printf("%d %.17g %.17g\n", rc, xhat[0], xhat[1]);
    }
    return 0;
}
"#;

const RUST_DRIVER: &str = r#"
#![allow(dead_code)]
#[path = "design.rs"]
mod design;
use std::io::BufRead;
fn main() {
    let mut a = design::observer_discrete().unwrap();
    let mut b = design::observer_at(design::SAMPLE_PERIOD).unwrap();
    for line in std::io::stdin().lock().lines() {
        let v: Vec<f64> = line.unwrap().split(' ').map(|x| x.parse().unwrap()).collect();
        let eta = design::eta(v[0]).unwrap();
        let ra = if a.step(&eta, &[v[1], v[2]], &[v[3]]).is_ok() { 0 } else { -1 };
        let rb = if b.step(&eta, &[v[1], v[2]], &[v[3]]).is_ok() { 0 } else { -1 };
        let (x, z) = (a.state(), b.state());
        println!("{ra} {:?} {:?} {rb} {:?} {:?}", x[0], x[1], z[0], z[1]);
    }
}
"#;

fn run_exe(exe: &Path, input: &str) -> Vec<Vec<f64>> {
    let mut child = Command::new(exe)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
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
    assert!(out.status.success(), "{} failed", exe.display());
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split(' ').map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// Compiles the exported Rust `module` (in `dir`, `-D warnings`) against
/// the `lpvev-rt` library of this build and `driver` as its main; the
/// executable, or `None` (saying SKIPPED) without `rustc` or the library.
fn rust_driver(dir: &Path, module: &Path, driver: &str) -> Option<std::path::PathBuf> {
    let (Some(rc), Some(rt)) = (find_tool("rustc"), find_rt()) else {
        eprintln!("SKIPPED: no rustc or no lpvev-rt library, the Rust module was not run");
        return None;
    };
    let rustc = |args: &[&str]| {
        let o = Command::new(&rc)
            .args(["--edition", "2021"])
            .arg("--extern")
            .arg(format!("lpvev_rt={}", rt.0.display()))
            .arg("-L")
            .arg(format!("dependency={}", rt.1.display()))
            .args(args)
            .output()
            .expect("rustc runs");
        ok(&o);
    };
    rustc(&[
        "--crate-type",
        "lib",
        "-D",
        "warnings",
        "--out-dir",
        &s(dir),
        &s(module),
    ]);
    std::fs::write(dir.join("main.rs"), driver).unwrap();
    let exe = dir.join("rust_driver");
    rustc(&["-O", "-o", &s(&exe), &s(&dir.join("main.rs"))]);
    Some(exe)
}

fn build_c(cc: &Path, dir: &Path, name: &str, euler: bool) -> std::path::PathBuf {
    let exe = dir.join(name);
    let mut cmd = Command::new(cc);
    cmd.args(["-std=c99", "-Wall", "-Werror", "-ffp-contract=off", "-O2"]);
    if euler {
        cmd.arg("-DEULER");
    }
    let o = cmd
        .arg("-o")
        .arg(&exe)
        .arg(dir.join("driver.c"))
        .arg("-lm")
        .current_dir(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "cc: {}", stderr(&o));
    exe
}

/// The simulated drive resampled at 100 Hz: `(vx, mz, δ, r)` per row.
fn recorded_log(dir: &Path, design: &Path) -> Vec<[f64; 4]> {
    let run = dir.join("run");
    ok(&lpvev(&[
        "simulate",
        &example("scenario_ch2.toml"),
        "--design",
        &s(design),
        "-o",
        &s(&run),
        "--quiet",
    ]));
    let text = std::fs::read_to_string(run.join("trace.csv")).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| {
        head.iter()
            .position(|c| *c == n)
            .unwrap_or_else(|| panic!("no {n}"))
    };
    let (t, vx, dsw, r) = (
        col("t_s"),
        col("vx_wheel_mps"),
        col("delta_sw_meas_rad"),
        col("r_meas_radps"),
    );
    let ratio = lpvev_vehicle::presets::egv_ch2().steering_ratio;
    let mut next = 0.0;
    let mut out = Vec::new();
    for l in lines {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        if v[t] + 1e-9 >= next {
            out.push([v[vx], 0.0, v[dsw] / ratio, v[r]]);
            next += 0.01;
        }
    }
    out
}

/// Exports `design` at 10 ms, runs its C step on `log` and checks it
/// against the continuous-time observer (RK4, `substeps` per row) within
/// the derived bound and 2 % of the signal; the C input, the C output
/// rows and the largest `‖x̂_ref‖`.  `None` without a C compiler.
fn zoh_at_100_hz(
    dir: &Path,
    design: &Path,
    log: &[[f64; 4]],
    substeps: usize,
) -> Option<(String, Vec<Vec<f64>>, f64)> {
    let obs = Observer::of(&json(design));
    // The reference: the continuous-time observer on the held inputs.
    let mut x = [0.0; 2];
    let mut reference = Vec::new();
    for r in log {
        x = obs.rk4(r[0], x, &[r[1], r[2]], r[3], 0.01, substeps);
        reference.push(x);
    }

    // Export at 10 ms, certificate in --json and in the header comment.
    let header = dir.join("design.h");
    let module = dir.join("design.rs");
    let o = lpvev(&[
        "export",
        &s(design),
        "--c",
        &s(&header),
        "--rust",
        &s(&module),
        "--sample-period",
        "10ms",
        "--json",
    ]);
    ok(&o);
    let out: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let step = &out["step"];
    assert_eq!(step["form"], "zoh_per_vertex");
    assert_eq!(step["sample_period_s"].as_f64(), Some(0.01));
    let cert = &step["certificate"];
    let num = |k: &str| cert[k].as_f64().unwrap_or_else(|| panic!("{k}: {cert}"));
    let (rho, eps_phi, eps_gamma) = (
        num("contraction_per_step"),
        num("blend_error"),
        num("input_blend_error"),
    );
    assert!(num("lmi_margin") > 0.0 && rho < 1.0, "{cert}");
    let p = rows(&cert["lyapunov_p"]);
    // λ(P) by hand (2 × 2 symmetric).
    let (m, h, o2) = (
        0.5 * (p[0][0] + p[1][1]),
        0.5 * (p[0][0] - p[1][1]),
        p[0][1],
    );
    let (pmin, pmax) = (m - h.hypot(o2), m + h.hypot(o2));
    assert!(pmin > 0.0, "P ≻ 0: {p:?}");
    let text = std::fs::read_to_string(&header).unwrap();
    assert!(text.contains("LPVEV_SAMPLE_PERIOD = 0.01;"), "{text}");
    assert!(
        text.contains("Certificate: P = ") && text.contains("Accuracy: "),
        "{text}"
    );
    let Some(cc) = find_tool("cc") else {
        eprintln!("SKIPPED: no `cc` on PATH, the exported C step was not run");
        return None;
    };
    std::fs::write(dir.join("driver.c"), DRIVER).unwrap();
    let input: String = log
        .iter()
        .map(|r| format!("{:?} {:?} {:?} {:?}\n", r[0], r[1], r[2], r[3]))
        .collect();
    let c_out = run_exe(&build_c(&cc, dir, "zoh", false), &input);
    assert_eq!(c_out.len(), log.len());

    // The derived bound, and the error relative to the signal.
    let mut dmax: f64 = 0.0;
    let mut emax: f64 = 0.0;
    let mut sig: f64 = 0.0;
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut prev = [0.0; 2];
    for ((c, x), r) in c_out.iter().zip(&reference).zip(log) {
        assert_eq!(c[0], 0.0, "the step succeeded");
        dmax = dmax.max(eps_phi * norm(&prev) + eps_gamma * norm(&[r[1], r[2], r[3]]));
        emax = emax.max(norm(&[c[1] - x[0], c[2] - x[1]]));
        sig = sig.max(norm(x));
        prev = *x;
    }
    // 1.05: the grid of 1001 speeds samples a smooth error; RK4 adds ~1e-12.
    let bound = 1.05 * (pmax / pmin).sqrt() * dmax / (1.0 - rho) + 1e-9;
    eprintln!(
        "{}: ZOH export at 100 Hz vs continuous observer: max error {emax:e}, bound {bound:e}, \
         max |x_ref| {sig:e}, relative {:e}; rho {rho}, eps_phi {eps_phi:e}, eps_gamma {eps_gamma:e}, kappa(P) {}",
        design.display(),
        emax / sig,
        pmax / pmin
    );
    assert!(
        emax <= bound,
        "error {emax:e} above the derived bound {bound:e}"
    );
    assert!(emax <= 0.02 * sig, "error {emax:e} vs signal {sig:e}");
    assert!(sig > 1e-2, "the drive excites the observer: {sig}");
    Some((input, c_out, sig))
}
