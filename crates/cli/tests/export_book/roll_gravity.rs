//! The roll-gravity correction of a blended observer's export
//! (`[recipe] roll_crossover`, `roll_gradient`): the header's
//! `lpvev_roll_corrected` / `lpvev_roll_step` and the module's `roll()`
//! reproduce `lpvev_rt::roll_gravity::RollGravity` built here from the
//! design file's numbers, on a stream of readings and roll rates.

use lpvev_rt::roll_gravity::RollGravity;

use super::lateral_acceleration::two_output_spec;
use super::*;

/// Per row `(a_m, p)`: a reading of a sine drive with its roll gravity
/// and a biased roll rate, 1 ms apart, with one non-finite reading.
fn stream() -> Vec<[f64; 2]> {
    let mut rows: Vec<[f64; 2]> = (0..8000)
        .map(|i| {
            let t = 1e-3 * i as f64;
            let ay = 5.0 * (0.9 * t).sin();
            [ay * 1.07, 0.035 * 0.9 * (0.9 * t).cos() + 0.01]
        })
        .collect();
    rows[4000][0] = f64::NAN;
    rows
}

/// Per row `[rc_corrected, a_y, rc_step, φ̂, b̂]` of the runtime filter.
fn reference(w: f64, k: f64, rows: &[[f64; 2]]) -> Vec<Vec<f64>> {
    let mut f = RollGravity::new(w, k, 9.81, 0.0).unwrap();
    rows.iter()
        .map(|&[am, p]| {
            let (rc, ay) = match f.corrected(am) {
                Ok(a) => (0.0, a),
                Err(_) => (-1.0, 0.0),
            };
            let rs = if f.step(am, p, 1e-3).is_ok() {
                0.0
            } else {
                -1.0
            };
            vec![rc, ay, rs, f.roll(), f.bias()]
        })
        .collect()
}

const C_ROLL_DRIVER: &str = r#"
#include <stdio.h>
#include "rolled.h"
int main(void) {
    double roll[2] = {0.0, 0.0}, am, p;
    while (scanf("%lf %lf", &am, &p) == 2) {
        double ay = 0.0;
        int rc = lpvev_roll_corrected(roll, am, &ay);
        int rs = lpvev_roll_step(roll, am, p, 0.001);
        printf("%d %.17g %d %.17g %.17g\n", rc, rc == 0 ? ay : 0.0, rs, roll[0], roll[1]);
    }
    return 0;
}
"#;

const RUST_ROLL_DRIVER: &str = r#"
#![allow(dead_code)]
#[path = "rolled.rs"]
mod design;
use std::io::BufRead;
fn main() {
    let mut f = design::roll().unwrap();
    for line in std::io::stdin().lock().lines() {
        let v: Vec<f64> = line.unwrap().split(' ').map(|x| x.parse().unwrap()).collect();
        let (rc, ay) = match f.corrected(v[0]) { Ok(a) => (0, a), Err(_) => (-1, 0.0) };
        let rs = if f.step(v[0], v[1], 0.001).is_ok() { 0 } else { -1 };
        println!("{rc} {ay:?} {rs} {:?} {:?}", f.roll(), f.bias());
    }
}
"#;

fn agree(got: &[Vec<f64>], want: &[Vec<f64>], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: rows");
    let mut worst: f64 = 0.0;
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert_eq!(
            (g[0], g[2]),
            (w[0], w[2]),
            "{what} row {i}: statuses {g:?} vs {w:?}"
        );
        for k in [1, 3, 4] {
            let e = (g[k] - w[k]).abs() / w[k].abs().max(1e-300);
            // libm's sin/cos/exp in lpvev-rt against the C library's.
            assert!(
                e <= 1e-12 || g[k] == w[k],
                "{what} row {i} column {k}: {g:?} vs {w:?}"
            );
            worst = worst.max(if g[k] == w[k] { 0.0 } else { e });
        }
    }
    eprintln!(
        "{what}: {} rows, largest relative difference {worst:e}",
        got.len()
    );
}

#[test]
fn the_exported_roll_correction_reproduces_the_runtime_filter() {
    let dir = scratch("export_roll");
    let spec = two_output_spec(&dir, "ch1_observer.toml", &[]);
    let text = std::fs::read_to_string(&spec).unwrap().replacen(
        "lateral_acceleration\"]\n",
        "lateral_acceleration\"]\nkinematic_crossover = 2.0\nroll_crossover = 0.5\nroll_gradient = 0.0065\n",
        1,
    );
    std::fs::write(&spec, text).unwrap();
    let d = design_and_export_path(&dir, &spec, "rolled");
    let r = &d["kinematic_blend"]["roll_gravity"];
    let (w, k) = (
        r["crossover_radps"].as_f64().unwrap(),
        r["gradient_rad_per_mps2"].as_f64().unwrap(),
    );
    assert_eq!((w, k), (0.5, 0.0065));
    let header = std::fs::read_to_string(dir.join("rolled.h")).unwrap();
    let (blend, roll, end) = (
        header.find("LPVEV_HAS_BLEND").unwrap(),
        header.find("LPVEV_HAS_ROLL").unwrap(),
        header.rfind("#endif").unwrap(),
    );
    assert!(
        blend < roll && roll < end,
        "the correction after the blend, inside the guard"
    );
    let rows = stream();
    let want = reference(w, k, &rows);
    // The filter moves: its roll reaches the drive's (K a_m ≈ 0.035 rad).
    let peak = want.iter().map(|r| r[3].abs()).fold(0.0, f64::max);
    assert!(peak > 0.02, "{peak}");
    assert_eq!(want[4000][0], -1.0);
    let input = super::rows(&rows.iter().map(|r| r.to_vec()).collect::<Vec<_>>());
    if let Some(c) = run_c(&dir, "rolled", C_ROLL_DRIVER, &input) {
        agree(&c, &want, "C header");
    }
    if let Some(o) = run_rust(&dir, "rolled", RUST_ROLL_DRIVER, &input) {
        agree(&o, &want, "Rust module");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
