//! `lpvev design --json` of the finite-frequency observer reports how
//! tight its certificate is (`gamma_over_true_peak`,
//! docs/theory/ch3.md#tightness), and `synthesis = "tight"`
//! (docs/theory/ch3.md#tight) is certified within twice the true peak.
//! The truth: the frozen error systems rebuilt here from the design file's
//! vehicle and gains, swept densely over the band.

use std::path::{Path, PathBuf};
use std::process::Output;

use faer::Mat;
use lpvev_lpv::StateSpace;
use serde_json::Value;

mod common;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lpvev-ff-tight-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

const EXAMPLE: &str = include_str!("../../../examples/ch3_finite_frequency_observer.toml");

/// `lpvev design SPEC -o … --json` on the example with `extra` added to
/// its `[recipe]` table: the exit status, the `--json` line, the file.
fn design(name: &str, extra: &str) -> (Output, Option<Value>, Option<Value>) {
    let spec = scratch(&format!("{name}.toml"));
    let text = EXAMPLE.replace(
        "kind = \"finite_frequency_observer\"\n",
        &format!("kind = \"finite_frequency_observer\"\n{extra}"),
    );
    std::fs::write(&spec, text).unwrap();
    let out = scratch(&format!("{name}.json"));
    let o = common::lpvev_in(
        &repo(),
        &[
            "design",
            spec.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--json",
        ],
    );
    let line = String::from_utf8_lossy(&o.stdout)
        .lines()
        .last()
        .and_then(|l| serde_json::from_str(l).ok());
    let file = std::fs::read_to_string(&out)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    (o, line, file)
}

fn num(v: &Value, path: &[&str]) -> f64 {
    let mut x = v;
    for k in path {
        x = &x[*k];
    }
    x.as_f64()
        .unwrap_or_else(|| panic!("{path:?} is not a number: {x}"))
}

/// The largest σ̄ over 601 frequencies of `[0, 0.8π]` of the frozen error
/// systems `δ → β − β̂` rebuilt from the design file (20 % stiffness
/// deviation as in the example) on 28 speeds × 9 values of `N`.
fn rebuilt_peak(file: &Value) -> f64 {
    let v = &file["vehicle"];
    let (m, iz, lf, lr, cf, cr) = (
        num(v, &["m"]),
        num(v, &["iz"]),
        num(v, &["lf"]),
        num(v, &["lr"]),
        num(v, &["cf"]),
        num(v, &["cr"]),
    );
    let gains: Vec<[f64; 2]> = file["gains"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| [g[0][0].as_f64().unwrap(), g[1][0].as_f64().unwrap()])
        .collect();
    let ab = |vx: f64, cf: f64, cr: f64| {
        let k = lr * cr - lf * cf;
        (
            [
                [-(cf + cr) / (m * vx), k / (m * vx * vx) - 1.0],
                [k / iz, -(lf * lf * cf + lr * lr * cr) / (iz * vx)],
            ],
            [cf / (m * vx), lf * cf / iz],
        )
    };
    let w = 0.8 * std::f64::consts::PI;
    let freqs: Vec<f64> = (0..=600).map(|k| w * k as f64 / 600.0).collect();
    let mut peak: f64 = 0.0;
    for i in 0..28 {
        let vx = 1.0 + 9.0 * i as f64 / 27.0;
        // The triangle weights of docs/theory/ch3.md#polytope.
        let t = (1.0 / vx - 0.1) / 0.9;
        let wt = [(1.0 - t) * (1.0 - t), 2.0 * t * (1.0 - t), t * t];
        let l = [0, 1].map(|r| (0..3).map(|j| wt[j] * gains[j][r]).sum::<f64>());
        for q in 0..9 {
            let n = -1.0 + 0.25 * q as f64;
            let (a0, b0) = ab(vx, cf, cr);
            let (a1, b1) = ab(vx, cf * (1.0 + 0.2 * n), cr * (1.0 + 0.2 * n));
            let a = Mat::from_fn(4, 4, |r, c| match (r < 2, c < 2) {
                (true, true) => a0[r][c] - if c == 1 { l[r] } else { 0.0 },
                (true, false) => a1[r][c - 2] - a0[r][c - 2],
                (false, true) => 0.0,
                (false, false) => a1[r - 2][c - 2],
            });
            let b = Mat::from_fn(4, 1, |r, _| if r < 2 { b1[r] - b0[r] } else { b1[r - 2] });
            let c = Mat::from_fn(1, 4, |_, j| if j == 0 { 1.0 } else { 0.0 });
            let g = StateSpace::new(a, b, c, Mat::zeros(1, 1)).unwrap();
            peak = g
                .sigma_sweep(&freqs)
                .unwrap()
                .into_iter()
                .fold(peak, f64::max);
        }
    }
    peak
}

#[test]
fn design_json_reports_the_tightness_and_the_tight_synthesis_is_within_twice_the_truth() {
    let mut ratios = Vec::new();
    for (name, extra) in [("book", ""), ("tight", "synthesis = \"tight\"\n")] {
        let (o, line, file) = design(name, extra);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let (line, file) = (line.expect("--json line"), file.expect("design file"));
        let gamma = num(&file, &["gamma"]);
        let peak = rebuilt_peak(&file);
        assert!(peak <= gamma * (1.0 + 1e-6), "{name}: {peak} > {gamma}");
        let ratio = num(&line, &["gamma_over_true_peak"]);
        // The reported true peak is at least the rebuilt sweep's and close
        // to it (the sweep is a lower bound of the supremum).
        let true_peak = num(&line, &["tightness", "true_peak"]);
        assert!(true_peak >= peak * (1.0 - 1e-9) && true_peak <= peak * (1.0 + 1e-3));
        assert!((ratio - gamma / true_peak).abs() <= 1e-9 * ratio);
        // The design file keeps its format-2 keys.
        assert!(file["certificate"].get("tightness").is_none());
        ratios.push(gamma / peak);
    }
    // The book's γ* is an order of magnitude above the truth; the tight
    // synthesis within twice it.
    assert!(ratios[0] > 5.0, "{ratios:?}");
    assert!(ratios[1] <= 2.0, "{ratios:?}");
}

#[test]
fn bad_synthesis_is_exit_2_naming_the_field_and_writes_nothing() {
    for (name, extra) in [
        ("unknown", "synthesis = \"fast\"\n"),
        (
            "outputs",
            "synthesis = \"tight\"\nmeasurements = [\"yaw_rate\", \"lateral_acceleration\"]\n",
        ),
    ] {
        let (o, _, file) = design(name, extra);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {err}");
        assert!(err.contains("synthesis"), "{name}: {err}");
        assert!(file.is_none(), "{name}: a file was written");
    }
}
