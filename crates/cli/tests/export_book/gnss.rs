//! The GNSS anchor of a blended observer's export (`[recipe]
//! gnss_crossover`, `gnss_timeout`): the header's `lpvev_gnss_init`,
//! `lpvev_gnss_fuse`, `lpvev_gnss_step`, `lpvev_gnss_sideslip` and the
//! module's `gnss()` reproduce `lpvev_rt::gnss::GnssFusion` built here
//! from the design file's numbers, on a drive with receiver samples, a
//! gap longer than `1/(2ω)`, a silence longer than the timeout and
//! refused samples and steps.

use lpvev_rt::gnss::{GnssFusion, GnssSettings};

use super::lateral_acceleration::two_output_spec;
use super::*;

/// Per row `[β̂ₐ, a_y, r, v_x, h, sample, v_g, age]` (`sample` 1: the
/// receiver's `v_g` measured `age` ago arrives at the row, fused before
/// the row's step).
fn stream() -> Vec<[f64; 8]> {
    let mut t = 0.0f64;
    let mut rows: Vec<[f64; 8]> = (0..3000)
        .map(|k| {
            let h = if k % 7 == 3 { 0.008 } else { 0.01 };
            let vx = 15.0 + 5.0 * (0.3 * t).sin();
            let r = 0.2 * (0.5 * t).sin();
            // An offset of the kinematic rate (0.3 m/s²) for c to take out.
            let ay = vx * r + 0.3 + 0.1 * (3.0 * t).sin();
            let anchor = 0.01 * (0.7 * t).sin();
            // 10 Hz, 250 ms latency (longer than the period: a sample is
            // compared with a history its predecessor corrected); no sample for 1.2 s (fresh, Δ capped
            // at 1/(2ω)) and for 2 s (silent: the observer anchors).
            let quiet = (1500..1620).contains(&k) || (2100..2300).contains(&k);
            let sample = k % 10 == 5 && !quiet;
            let tm = t - 0.25;
            let vg = 0.5 * (0.4 * tm).sin() + 0.1;
            let row = [anchor, ay, r, vx, h, f64::from(u8::from(sample)), vg, 0.25];
            t += h;
            row.map(|x| format!("{x:?}").parse().unwrap())
        })
        .collect();
    // Refused: a sample older than the history, a non-finite one, one not
    // newer than the last fused, a non-finite reading, a step h = 0.
    rows[705][5..8].copy_from_slice(&[1.0, 0.2, 3.0]);
    rows[715][5..8].copy_from_slice(&[1.0, f64::NAN, 0.25]);
    rows[900][5..8].copy_from_slice(&[1.0, 0.2, 0.4]);
    rows[2000][1] = f64::NAN;
    rows[2500][4] = 0.0;
    rows
}

/// Per row `[rc_fuse, rc_step, rc_sideslip, fresh, v_y, c, β̂]` of the
/// runtime fusion (`rc_fuse` 1: no sample; `fresh` 1: the receiver
/// anchors the next step), started from the first row.
fn reference(settings: GnssSettings<f64>, scale: f64, rows: &[[f64; 8]]) -> Vec<Vec<f64>> {
    let mut f = GnssFusion::<f64, 256>::new(settings, rows[0][0], rows[0][3])
        .unwrap()
        .with_scale(scale)
        .unwrap();
    let status = |ok: bool| if ok { 0.0 } else { -1.0 };
    rows.iter()
        .map(|&[anchor, ay, r, vx, h, sample, vg, age]| {
            let rf = if sample == 1.0 {
                status(f.fuse(vg, age).is_ok())
            } else {
                1.0
            };
            let rs = status(f.step(anchor, ay, r, vx, h).is_ok());
            let (rb, beta) = match f.sideslip(vx) {
                Ok(b) => (0.0, b),
                Err(_) => (-1.0, 0.0),
            };
            let fresh = f64::from(u8::from(f.is_fresh()));
            vec![rf, rs, rb, fresh, f.lateral_velocity(), f.offset(), beta]
        })
        .collect()
}

const C_GNSS_DRIVER: &str = r#"
#include <stdio.h>
#include "anchored.h"
static lpvev_gnss_state g;
int main(void) {
    double a, ay, r, vx, h, sample, vg, age;
    int first = 1;
    while (scanf("%lf %lf %lf %lf %lf %lf %lf %lf", &a, &ay, &r, &vx, &h, &sample, &vg, &age) == 8) {
        double beta = 0.0;
        int rf = 1, rs, rb;
        if (first && lpvev_gnss_init(&g, a, vx) != 0) return 3;
        first = 0;
        if (sample == 1.0) rf = lpvev_gnss_fuse(&g, vg, age);
        rs = lpvev_gnss_step(&g, a, ay, r, vx, h);
        rb = lpvev_gnss_sideslip(&g, vx, &beta);
        printf("%d %d %d %d %.17g %.17g %.17g\n", rf, rs, rb, lpvev_gnss_is_fresh(&g), g.vy, g.c,
               rb == 0 ? beta : 0.0);
    }
    return 0;
}
"#;

const RUST_GNSS_DRIVER: &str = r#"
#![allow(dead_code)]
#[path = "anchored.rs"]
mod design;
use std::io::BufRead;
fn main() {
    let mut f = None;
    for line in std::io::stdin().lock().lines() {
        let v: Vec<f64> = line.unwrap().split(' ').map(|x| x.parse().unwrap()).collect();
        let f = f.get_or_insert_with(|| design::gnss(v[0], v[3]).unwrap());
        let rf = if v[5] == 1.0 { if f.fuse(v[6], v[7]).is_ok() { 0 } else { -1 } } else { 1 };
        let rs = if f.step(v[0], v[1], v[2], v[3], v[4]).is_ok() { 0 } else { -1 };
        let (rb, beta) = match f.sideslip(v[3]) { Ok(b) => (0, b), Err(_) => (-1, 0.0) };
        let fresh = u8::from(f.is_fresh());
        println!("{rf} {rs} {rb} {fresh} {:?} {:?} {beta:?}", f.lateral_velocity(), f.offset());
    }
}
"#;

/// The statuses equal and the values within 1e-12 relative (`exact`:
/// equal); returns the largest relative difference.
fn agree(got: &[Vec<f64>], want: &[Vec<f64>], what: &str, exact: bool) -> f64 {
    assert_eq!(got.len(), want.len(), "{what}: rows");
    let mut worst: f64 = 0.0;
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert_eq!(g[..4], w[..4], "{what} row {i}: statuses {g:?} vs {w:?}");
        for k in 4..7 {
            let e = if g[k] == w[k] {
                0.0
            } else {
                (g[k] - w[k]).abs() / w[k].abs().max(1e-300)
            };
            // The C library's exp (silent steps) against lpvev-rt's.
            assert!(
                if exact { e == 0.0 } else { e <= 1e-12 },
                "{what} row {i} column {k}: {g:?} vs {w:?}"
            );
            worst = worst.max(e);
        }
    }
    eprintln!(
        "{what}: {} rows, largest relative difference {worst:e}",
        got.len()
    );
    worst
}

#[test]
fn the_exported_gnss_fusion_reproduces_the_runtime_fusion() {
    let dir = scratch("export_gnss");
    let spec = two_output_spec(&dir, "ch1_observer.toml", &[]);
    let text = std::fs::read_to_string(&spec).unwrap().replacen(
        "lateral_acceleration\"]\n",
        "lateral_acceleration\"]\nkinematic_crossover = 2.0\nkinematic_scale = 1.07\n\
         gnss_crossover = 0.5\ngnss_timeout = 1.5\n",
        1,
    );
    std::fs::write(&spec, text).unwrap();
    let d = design_and_export_path(&dir, &spec, "anchored");
    let b = &d["kinematic_blend"];
    let num = |v: &Value| v.as_f64().unwrap();
    let settings = GnssSettings {
        omega: num(&b["gnss"]["crossover_radps"]),
        crossover: num(&b["crossover_radps"]),
        v_min: num(&b["v_min_mps"]),
        timeout: num(&b["gnss"]["timeout_s"]),
    };
    let scale = num(&b["accelerometer_scale"]);
    assert_eq!(
        (settings.omega, settings.crossover, settings.timeout, scale),
        (0.5, 2.0, 1.5, 1.07)
    );
    let header = std::fs::read_to_string(dir.join("anchored.h")).unwrap();
    let (blend, gnss, end) = (
        header.find("LPVEV_HAS_BLEND").unwrap(),
        header.find("LPVEV_HAS_GNSS").unwrap(),
        header.rfind("#endif").unwrap(),
    );
    assert!(
        blend < gnss && gnss < end,
        "the fusion after the blend, inside the guard"
    );
    let rows = stream();
    let want = reference(settings, scale, &rows);
    // The run fuses, refuses, estimates an offset and goes silent.
    for (i, rf) in [(705, -1.0), (715, -1.0), (900, -1.0), (905, 0.0)] {
        assert_eq!(want[i][0], rf, "row {i}");
    }
    assert_eq!((want[2000][1], want[2500][1]), (-1.0, -1.0));
    let fused = want.iter().filter(|w| w[0] == 0.0).count();
    assert!(fused > 200, "{fused} samples fused");
    let c = want[2099][5];
    assert!(c.abs() > 0.05, "offset {c}");
    let silent = want.iter().filter(|w| w[3] == 0.0).count();
    assert!(
        want[2250][3] == 0.0 && want[2400][3] == 1.0,
        "silent in the long gap, fresh again after it"
    );
    assert_eq!(want[1610][3], 1.0, "fresh through the short gap");
    eprintln!("{fused} samples fused, {silent} silent rows, offset {c:.4} m/s² at row 2099");
    let input = super::rows(&rows.iter().map(|r| r.to_vec()).collect::<Vec<_>>());
    if let Some(c) = run_c(&dir, "anchored", C_GNSS_DRIVER, &input) {
        agree(&c, &want, "C header", false);
    }
    if let Some(o) = run_rust(&dir, "anchored", RUST_GNSS_DRIVER, &input) {
        agree(&o, &want, "Rust module", true);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
