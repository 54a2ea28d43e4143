//! The chapter-2 sliding-mode observer through the CLI: `design` →
//! `simulate` → `replay` → `report`, checked against independent truths:
//!
//! * the exact step of `replay` rebuilt from `lpvev-lpv` pieces (the
//!   library design re-made here from the same vehicle, its
//!   `SchedulingMap` weights, the constants of (2.16), the Padé `c2d_zoh`
//!   and the offline `n × n` implicit solve), driven by the same log rows,
//!   reproduces the replayed estimate (`lpvev-rt` inside the CLI) step for
//!   step — in both switching forms;
//! * every metric is recomputed from the CSV files with this file's own
//!   sampling and norms;
//! * the error paths exit 2 with the field named and write nothing.

#[path = "../common/mod.rs"]
mod common;

use std::path::Path;

use common::{example, json, lpvev, ok, s, scratch, stderr};
use lpvev_apps::ch2::design::{problem, DesignConfig};
use lpvev_lpv::synthesis::sliding_mode_observer::online::Switching;
use lpvev_lpv::synthesis::sliding_mode_observer::{sliding_mode_observer, SlidingModeDesign};
use serde_json::Value;

mod errors;
mod exact_replay;
mod simulate;
mod tightness;

/// `lpvev replay LOG --design DESIGN --map MAP -o OUT [--quiet]`.
fn replay(log: &Path, design: &Path, map: &Path, out: &Path, quiet: bool) -> std::process::Output {
    let mut args = vec![
        "replay".to_string(),
        s(log),
        "--design".into(),
        s(design),
        "--map".into(),
        s(map),
        "-o".into(),
        s(out),
    ];
    if quiet {
        args.push("--quiet".into());
    }
    lpvev(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

/// The columns of a CSV file by name.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).expect("csv");
    let mut lines = text.lines();
    let head: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(String::from)
        .collect();
    let mut cols = vec![Vec::new(); head.len()];
    for l in lines {
        for (c, v) in cols.iter_mut().zip(l.split(',')) {
            c.push(v.parse::<f64>().expect("number"));
        }
    }
    (head, cols)
}

fn column<'a>(t: &'a (Vec<String>, Vec<Vec<f64>>), name: &str) -> &'a [f64] {
    let k =
        t.0.iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name}"));
    &t.1[k]
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("metric {key}: {v}"))
}

/// `(√Σ e², max |e|)` over the samples at `t₀ + 0.1 k`, `k ≥ 1` (the first
/// sample at or after each instant), written out here.
fn norms_01(t: &[f64], e: &[f64]) -> (f64, f64) {
    let (mut sum, mut max, mut next, mut k) = (0.0, 0.0f64, t[0], 0usize);
    for (ti, ei) in t.iter().zip(e) {
        if *ti >= next - 1e-9 {
            if k > 0 {
                sum += ei * ei;
                max = max.max(ei.abs());
            }
            k += 1;
            next = t[0] + 0.1 * k as f64;
        }
    }
    (sum.sqrt(), max)
}

fn rms(e: &[f64]) -> f64 {
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
}

fn close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol * (1.0 + want.abs()),
        "{what}: {got} vs {want}"
    );
}

/// The design of `examples/ch2_sliding_mode_observer.toml`, made here with
/// the library (the CLI's recipe: the vehicle's design model on
/// `[1, 10]` m/s, `kᵢ ∈ [0.9, 1.1]`).
fn library_design() -> SlidingModeDesign {
    let mut cfg = DesignConfig::for_vehicle(&lpvev_vehicle::presets::egv_ch2());
    cfg.v_range = (1.0, 10.0);
    cfg.k_range = (0.9, 1.1);
    sliding_mode_observer(&problem(&cfg, true).unwrap(), &cfg.options).unwrap()
}

/// The column map of the synthetic logs (`t, v, r, d` in SI units).
const MAP: &str = "[time]\ncolumn = \"t\"\nunit = \"s\"\n[yaw_rate]\ncolumn = \"r\"\nunit = \"rad/s\"\n\
                   [speed]\ncolumn = \"v\"\nunit = \"m/s\"\n[steering]\ncolumn = \"d\"\nunit = \"rad\"\n";

/// A synthetic log with rows every `dt` s: speed through and beyond the
/// design range, steering sine, a yaw rate with a deterministic wobble and
/// pseudo-random gyro-like noise of amplitude `noise` (so that `y` changes
/// every row).  Returns the CSV text and the columns.
#[allow(clippy::type_complexity)]
fn synthetic_log(dt: f64, n: usize, noise: f64) -> (String, [Vec<f64>; 4]) {
    let mut text = String::from("t,v,r,d\n");
    let mut c: [Vec<f64>; 4] = Default::default();
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    for k in 0..n {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        let u = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        let tk = dt * k as f64;
        let vk = 6.0 + 5.5 * (0.05 * tk).sin();
        let dk = 0.05 * (0.7 * tk).sin();
        let rk = 0.3 * (0.7 * tk - 0.4).sin() + 0.02 * (13.0 * tk).sin() + noise * u;
        text.push_str(&format!("{tk},{vk},{rk},{dk}\n"));
        for (col, x) in c.iter_mut().zip([tk, vk, rk, dk]) {
            col.push(x);
        }
    }
    (text, c)
}
