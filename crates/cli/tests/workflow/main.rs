//! The design → simulate → report → replay → export → campaign workflow of
//! the `lpvev` binary with the files of `examples/`, judged against truths
//! outside the code under test: the simulator's true sideslip, closed-form
//! 2×2 stability tests of the vertex matrices, a C compiler's build of the
//! exported header, and the full campaign against the union of its shards.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

#[path = "../common/mod.rs"]
mod common;
use common::{example, fails_with, json, lpvev, observer_design, ok, s, scratch, stderr};

mod campaign;
mod errors;
mod feedback;
mod observer;

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` missing in {v}"))
}

/// A 2×2 real matrix is Hurwitz iff its trace < 0 and determinant > 0.
fn hurwitz(m: [[f64; 2]; 2]) -> bool {
    m[0][0] + m[1][1] < 0.0 && m[0][0] * m[1][1] - m[0][1] * m[1][0] > 0.0
}

fn mat(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .expect("rows")
        .iter()
        .map(|r| {
            r.as_array()
                .expect("row")
                .iter()
                .map(|x| x.as_f64().expect("number"))
                .collect()
        })
        .collect()
}

/// Rows of a CSV as numbers (header dropped).
fn table(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|x| x.parse::<f64>().expect("number"))
                .collect()
        })
        .collect();
    (header, rows)
}

fn column(h: &[String], name: &str) -> usize {
    h.iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

fn find_cc() -> Option<String> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|p| p.join("cc"))
        .find(|p| p.is_file())
        .map(|p| s(&p))
}

/// `ω = 0` and 1400 frequencies log-spaced over `[10⁻³, 10⁴]` rad/s.
fn log_freqs() -> Vec<f64> {
    let mut f = vec![0.0];
    f.extend((0..1400).map(|k| 10f64.powf(-3.0 + 7.0 * k as f64 / 1399.0)));
    f
}

/// The chord-polytope (triangle) weights at `vx`
/// (docs/theory/ch1.md#polytope-triangle): `((1−s)², 2s(1−s), s²)`,
/// `s = (1/vx − 1/v_max)/(1/v_min − 1/v_max)`.
fn chord_weights(vx: f64, v_min: f64, v_max: f64) -> [f64; 3] {
    let s = (1.0 / vx - 1.0 / v_max) / (1.0 / v_min - 1.0 / v_max);
    [(1.0 - s) * (1.0 - s), 2.0 * s * (1.0 - s), s * s]
}

/// `max σ̄` over `freqs` of `z = C_z x`, `ẋ = M x + e w` (2 states, one
/// input): `x = (jωI − M)⁻¹ e` by the 2 × 2 inverse.
fn sigma_peak(m: [[f64; 2]; 2], e: [f64; 2], cz: &[[f64; 2]], freqs: &[f64]) -> f64 {
    let mut peak: f64 = 0.0;
    for &w in freqs {
        let (p, q) = (-m[0][0], -m[1][1]);
        let det = (p * q - w * w - m[0][1] * m[1][0], w * (p + q));
        // Numerators of x₀ = ((jω − m₁₁) e₀ + m₀₁ e₁)/det, x₁ = (m₁₀ e₀ + (jω − m₀₀) e₁)/det.
        let x0 = (q * e[0] + m[0][1] * e[1], w * e[0]);
        let x1 = (m[1][0] * e[0] + p * e[1], w * e[1]);
        let d2 = det.0 * det.0 + det.1 * det.1;
        let s2: f64 = cz
            .iter()
            .map(|c| {
                let z = (c[0] * x0.0 + c[1] * x1.0, c[0] * x0.1 + c[1] * x1.1);
                (z.0 * z.0 + z.1 * z.1) / d2
            })
            .sum();
        peak = peak.max(s2.sqrt());
    }
    peak
}

/// `lpvev design <example> -o <out> --json`: the printed object and the
/// design file.
/// The `design --json` line's `tightness.true_peak` against the test's own
/// sweep `peak` (a lower bound, to its grid's resolution 1e-3), `γ*` above
/// it, and `gamma_over_true_peak` = `γ*` / that sweep to 1e-3.
fn agrees_with_sweep(line: &Value, gamma: f64, peak: f64) {
    let true_peak = num(&line["tightness"], "true_peak");
    assert!(peak <= gamma * (1.0 + 1e-6), "{peak} > γ* {gamma}");
    assert!(
        peak <= true_peak * (1.0 + 1e-9) && peak >= true_peak * (1.0 - 1e-3),
        "sweep {peak} vs reported true peak {true_peak}"
    );
    let ratio = num(line, "gamma_over_true_peak");
    assert!(
        (ratio - gamma / peak).abs() <= 1e-3 * ratio,
        "{ratio} vs {}",
        gamma / peak
    );
}

fn design_with_json(example_name: &str, out: &Path) -> (Value, Value) {
    let o = lpvev(&["design", &example(example_name), "-o", &s(out), "--json"]);
    ok(&o);
    let line: Value = serde_json::from_slice(&o.stdout).expect("one JSON object on stdout");
    (line, json(out))
}
