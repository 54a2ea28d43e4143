//! The chapter 3–7 paths of the `lpvev` binary, judged against truths
//! outside the code under test:
//!
//! * chapter 3 and 5 designs: the frozen closed loops are rebuilt here
//!   from the numbers written in design.json and the vehicle's own
//!   equations, and their band / H∞ norms are recomputed by a dense
//!   frequency sweep (own complex solve) and by `lpvev-lpv`'s
//!   Bruinsma–Steinbuch norm: both must be ≤ the written γ*;
//! * the `[scheduling]` range reaches the chapter 5, 6, 7 designs;
//! * the chapter-4 detector on the simulator: no alarm before a stuck
//!   steering actuator, an alarm soon after; replay of the same trace;
//! * the exported detector header, built by a C compiler, gives the gain
//!   `G₂(η)⁻¹ L̃(η)` computed here from the file's numbers;
//! * error paths: bad field values, missing columns, wrong design kinds.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use faer::Mat;
use lpvev_lpv::StateSpace;
use serde_json::Value;

#[path = "../common/mod.rs"]
mod common;
use common::{example, json, lpvev, ok, s, scratch, stderr};

mod ch3;
mod ch5;
mod detector;
mod ranges;

fn design_text(dir: &Path, name: &str, text: &str) -> (Output, PathBuf) {
    let spec = dir.join(format!("{name}.toml"));
    std::fs::write(&spec, text).unwrap();
    let out = dir.join(format!("{name}.json"));
    let o = lpvev(&["design", &s(&spec), "-o", &s(&out), "--quiet"]);
    (o, out)
}

fn design_example(dir: &Path, name: &str) -> Value {
    let out = dir.join(format!("{name}.json"));
    let o = lpvev(&[
        "design",
        &example(&format!("{name}.toml")),
        "-o",
        &s(&out),
        "--quiet",
    ]);
    ok(&o);
    json(&out)
}

/// `lpvev design <example> -o <file> --json`: the design file and the
/// `--json` line.
fn design_example_json(dir: &Path, name: &str) -> (Value, Value) {
    let out = dir.join(format!("{name}.json"));
    let o = lpvev(&[
        "design",
        &example(&format!("{name}.toml")),
        "-o",
        &s(&out),
        "--json",
    ]);
    ok(&o);
    let line = String::from_utf8_lossy(&o.stdout)
        .lines()
        .last()
        .and_then(|l| serde_json::from_str(l).ok())
        .expect("a --json line");
    (json(&out), line)
}

fn mat(v: &Value) -> Mat<f64> {
    let rows = v.as_array().expect("rows");
    let nc = rows.first().and_then(|r| r.as_array()).map_or(0, Vec::len);
    Mat::from_fn(rows.len(), nc, |i, j| rows[i][j].as_f64().expect("number"))
}

/// `max_ω |C (jωI − A)⁻¹ B|` (SISO) over `omegas`, by complex Gaussian
/// elimination with partial pivoting.
fn sweep_peak(a: &Mat<f64>, b: &Mat<f64>, c: &Mat<f64>, omegas: &[f64]) -> f64 {
    let n = a.nrows();
    let mut peak = 0.0f64;
    for &w in omegas {
        // M = jωI − A, solve M x = b.
        let mut m: Vec<Vec<(f64, f64)>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| (-a[(i, j)], if i == j { w } else { 0.0 }))
                    .collect()
            })
            .collect();
        let mut x: Vec<(f64, f64)> = (0..n).map(|i| (b[(i, 0)], 0.0)).collect();
        for k in 0..n {
            let p = (k..n)
                .max_by(|&i, &j| {
                    let ni = m[i][k].0.hypot(m[i][k].1);
                    let nj = m[j][k].0.hypot(m[j][k].1);
                    ni.total_cmp(&nj)
                })
                .unwrap();
            m.swap(k, p);
            x.swap(k, p);
            let (pr, pi) = m[k][k];
            let d = pr * pr + pi * pi;
            let pivot_row = m[k].clone();
            for i in k + 1..n {
                let (ar, ai) = m[i][k];
                let f = ((ar * pr + ai * pi) / d, (ai * pr - ar * pi) / d);
                for (mij, &(br, bi)) in m[i].iter_mut().zip(&pivot_row).skip(k) {
                    mij.0 -= f.0 * br - f.1 * bi;
                    mij.1 -= f.0 * bi + f.1 * br;
                }
                let (xr, xi) = x[k];
                x[i].0 -= f.0 * xr - f.1 * xi;
                x[i].1 -= f.0 * xi + f.1 * xr;
            }
        }
        for k in (0..n).rev() {
            let (mut sr, mut si) = x[k];
            for j in k + 1..n {
                let (mr, mi) = m[k][j];
                sr -= mr * x[j].0 - mi * x[j].1;
                si -= mr * x[j].1 + mi * x[j].0;
            }
            let (pr, pi) = m[k][k];
            let d = pr * pr + pi * pi;
            x[k] = ((sr * pr + si * pi) / d, (si * pr - sr * pi) / d);
        }
        let (mut yr, mut yi) = (0.0, 0.0);
        for j in 0..n {
            yr += c[(0, j)] * x[j].0;
            yi += c[(0, j)] * x[j].1;
        }
        peak = peak.max(yr.hypot(yi));
    }
    peak
}

fn lin(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect()
}

fn find_cc() -> Option<String> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|p| p.join("cc"))
        .find(|p| p.is_file())
        .map(|p| s(&p))
}
