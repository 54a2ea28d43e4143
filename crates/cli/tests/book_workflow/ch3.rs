//! Chapter 3: the finite-frequency observer meets its band bound on a
//! dense sweep of the rebuilt frozen error systems, and runs in simulate,
//! report, replay and export like chapter 1's.

use super::*;

/// The lateral bicycle model of chapter 3 at `vx` with stiffnesses `cf, cr`.
fn bicycle(v: &Value, cf: f64, cr: f64, vx: f64) -> (Mat<f64>, Mat<f64>) {
    let g = |k: &str| v["vehicle"][k].as_f64().unwrap();
    let (m, iz, lf, lr) = (g("m"), g("iz"), g("lf"), g("lr"));
    let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
        (0, 0) => -(cf + cr) / (m * vx),
        (0, 1) => (lr * cr - lf * cf) / (m * vx * vx) - 1.0,
        (1, 0) => (lr * cr - lf * cf) / iz,
        _ => -(lf * lf * cf + lr * lr * cr) / (iz * vx),
    });
    let b = Mat::from_fn(
        2,
        1,
        |i, _| {
            if i == 0 {
                cf / (m * vx)
            } else {
                lf * cf / iz
            }
        },
    );
    (a, b)
}

/// Chord weights `((1−s)², 2s(1−s), s²)`, `s = (1/vx − 1/v̄)/(1/v̲ − 1/v̄)`.
fn chord(vx: f64, lo: f64, hi: f64) -> [f64; 3] {
    let s = (1.0 / vx - 1.0 / hi) / (1.0 / lo - 1.0 / hi);
    [(1.0 - s) * (1.0 - s), 2.0 * s * (1.0 - s), s * s]
}

#[test]
fn chapter_3_observer_meets_its_band_bound_on_a_dense_sweep() {
    let dir = scratch("ch3");
    let v = design_example(&dir, "ch3_finite_frequency_observer");
    assert_eq!(v["recipe"], "finite_frequency_observer");
    assert_eq!(v["kind"], "observer");
    let gamma = v["gamma"].as_f64().unwrap();
    let omega_bar = v["certificate"]["band_radps"].as_f64().unwrap();
    assert!((omega_bar - 0.8 * std::f64::consts::PI).abs() < 1e-12);
    let (lo, hi) = (
        v["scheduling"]["v_min_mps"].as_f64().unwrap(),
        v["scheduling"]["v_max_mps"].as_f64().unwrap(),
    );
    let cf = v["vehicle"]["cf"].as_f64().unwrap();
    let cr = v["vehicle"]["cr"].as_f64().unwrap();
    let verts: Vec<(Mat<f64>, Mat<f64>)> = v["vertices"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| (mat(&x["a"]), mat(&x["b"])))
        .collect();
    let gains: Vec<Mat<f64>> = v["gains"].as_array().unwrap().iter().map(mat).collect();
    assert_eq!((verts.len(), gains.len()), (3, 3));
    let omegas = lin(0.0, omega_bar, 300);
    let (mut peak, mut norm_peak) = (0.0f64, 0.0f64);
    for vx in lin(lo, hi, 13) {
        let w = chord(vx, lo, hi);
        let blend = |f: &dyn Fn(usize) -> Mat<f64>| {
            let mut m = f(0) * faer::Scale(w[0]);
            for (j, wj) in w.iter().enumerate().skip(1) {
                m += f(j) * faer::Scale(*wj);
            }
            m
        };
        let abar = blend(&|j| verts[j].0.clone());
        let bbar = Mat::from_fn(2, 1, |i, _| blend(&|j| verts[j].1.clone())[(i, 1)]);
        let l = blend(&|j| gains[j].clone());
        // The written vertices blend to the bicycle model at this speed.
        let (an, bn) = bicycle(&v, cf, cr, vx);
        for i in 0..2 {
            assert!((bbar[(i, 0)] - bn[(i, 0)]).abs() <= 1e-9 * bn[(i, 0)].abs().max(1.0));
            for j in 0..2 {
                assert!(
                    (abar[(i, j)] - an[(i, j)]).abs() <= 1e-9 * an[(i, j)].abs().max(1.0),
                    "vx {vx}: A[{i}][{j}] {} vs {}",
                    abar[(i, j)],
                    an[(i, j)]
                );
            }
        }
        for n in [-1.0, 0.0, 1.0] {
            let (a, b) = bicycle(&v, cf * (1.0 + 0.2 * n), cr * (1.0 + 0.2 * n), vx);
            // ξ = [e; x]: ė = (Ā − L C) e + (A − Ā) x + (B − B̄) δ, ẋ = A x + B δ.
            let aa = Mat::from_fn(4, 4, |i, j| match (i < 2, j < 2) {
                (true, true) => abar[(i, j)] - if j == 1 { l[(i, 0)] } else { 0.0 },
                (true, false) => a[(i, j - 2)] - abar[(i, j - 2)],
                (false, true) => 0.0,
                (false, false) => a[(i - 2, j - 2)],
            });
            let bb = Mat::from_fn(4, 1, |i, _| {
                if i < 2 {
                    b[(i, 0)] - bbar[(i, 0)]
                } else {
                    b[(i - 2, 0)]
                }
            });
            let cc = Mat::from_fn(1, 4, |_, j| if j == 0 { 1.0 } else { 0.0 });
            peak = peak.max(sweep_peak(&aa, &bb, &cc, &omegas));
            let sys = StateSpace::new(aa, bb, cc, Mat::zeros(1, 1)).unwrap();
            // Poles in the disk of the spec (centre −500, radius 500).
            for p in sys.poles().unwrap() {
                assert!(
                    (p.re + 500.0).hypot(p.im) < 500.0,
                    "vx {vx} N {n}: pole {p:?}"
                );
            }
            norm_peak = norm_peak.max(sys.hinf_norm_band(0.0, omega_bar).unwrap());
        }
    }
    assert!(peak <= gamma * (1.0 + 1e-6), "sweep {peak} vs γ* {gamma}");
    assert!(
        norm_peak <= gamma * (1.0 + 1e-6),
        "band norm {norm_peak} vs γ* {gamma}"
    );
    assert!(
        peak <= norm_peak * (1.0 + 1e-6),
        "sweep {peak} > band norm {norm_peak}"
    );
    let written = v["certificate"]["grid_worst_hinf"].as_f64().unwrap();
    assert!(
        peak > 0.5 * written && peak < 2.0 * written,
        "{peak} vs the certificate's {written}"
    );

    ch3_observer_runs_like_chapter_1s(&dir);
}

/// Chapter 3: the observer design runs in simulate, report, replay and
/// export like chapter 1's.
fn ch3_observer_runs_like_chapter_1s(dir: &Path) {
    // The observer design runs in simulate, replay and export like chapter 1's.
    let design = dir.join("ch3_finite_frequency_observer.json");
    let run = dir.join("sim");
    ok(&lpvev(&[
        "simulate",
        &example("scenario_sine.toml"),
        "--design",
        &s(&design),
        "-o",
        &s(&run),
        "--quiet",
    ]));
    let m = json(&run.join("metrics.json"));
    let (eb, br) = (
        m["beta_error_rms_rad"].as_f64().unwrap(),
        m["beta_rms_rad"].as_f64().unwrap(),
    );
    assert!(eb < 0.5 * br, "β error RMS {eb} vs β RMS {br}");
    ok(&lpvev(&["report", &s(&run), "--quiet"]));
    let html = std::fs::read_to_string(run.join("report.html")).unwrap();
    assert!(html.contains("band peak") && html.contains("Pole disk"));
    ok(&lpvev(&[
        "replay",
        &s(&run.join("trace.csv")),
        "--design",
        &s(&design),
        "--map",
        &example("replay_columns.toml"),
        "-o",
        &s(&dir.join("replay")),
        "--quiet",
    ]));
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&dir.join("ch3.h")),
        "--quiet",
    ]));
    let h = std::fs::read_to_string(dir.join("ch3.h")).unwrap();
    assert!(h.contains("lpvev_observer_step") && h.contains("LPVEV_L["));
}
