//! The chapter-2 sliding-mode observer export, in each switching form,
//! reproduces the `lpvev-rt` observer built from the design file's
//! numbers; a corrupted design file names the field.

use super::*;

fn number(v: &Value, what: &str) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{what}: {v}"))
}

fn mat<const R: usize, const C: usize>(v: &Value, what: &str) -> [[f64; C]; R] {
    std::array::from_fn(|i| std::array::from_fn(|j| number(&v[i][j], what)))
}

/// The observer of a `sliding_mode_observer` design file, built by hand
/// from its JSON (not through the CLI's reader), with the speed range.
fn smo_from_json(d: &Value, h: f64) -> (SlidingModeData<f64, 2, 1, 1, 4>, f64, f64) {
    let x = &d;
    let eps_y = number(&x["eps_y_radps"], "eps_y_radps");
    let switching = match x["switching"].as_str() {
        Some("dead_zone") => Switching::DeadZone { eps_y },
        Some("boundary_layer") => Switching::BoundaryLayer { eps_y },
        Some("off") => Switching::Off,
        other => panic!("switching {other:?}"),
    };
    let data = SlidingModeData {
        a: std::array::from_fn(|j| mat(&x["vertices"][j]["a"], "a")),
        b1: std::array::from_fn(|j| mat(&x["vertices"][j]["b1"], "b1")),
        f: std::array::from_fn(|j| mat(&x["f"][j], "f")),
        l_hat: std::array::from_fn(|j| mat(&d["gains"][j], "gains")),
        c: mat(&x["c"], "c"),
        p: mat(&x["p"], "p"),
        c1: std::array::from_fn(|j| number(&x["c1"][j], "c1")),
        c2: std::array::from_fn(|j| number(&x["c2"][j], "c2")),
        h,
        switching,
    };
    (
        data,
        number(&d["scheduling"]["v_min_mps"], "v_min"),
        number(&d["scheduling"]["v_max_mps"], "v_max"),
    )
}

/// A deterministic recorded drive `(vx, δ, y, M_z)`: the speed sweeps
/// through and beyond the design range [1, 10] m/s (down to −1 m/s, up to
/// 12 m/s), sinusoidal steering, a yaw rate with pseudo-random noise and
/// spikes, so that the residual is on both sides of `ε_y`, and a known yaw
/// moment that is zero half of the time.
fn smo_recording(n: usize, h: f64) -> Vec<Vec<f64>> {
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut noise = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    (0..n)
        .map(|k| {
            let t = k as f64 * h;
            let vx = 5.5 + 6.5 * (1.6 * t).sin();
            let delta = 0.05 * (2.0 * t).sin();
            let spike = if k % 500 < 5 { 0.05 } else { 0.0 };
            let y = 0.2 * (2.0 * t - 0.3).sin() + 0.01 * noise() + spike;
            let mz = (900.0 * (3.0 * t).sin()).max(0.0);
            vec![vx, delta, y, mz]
        })
        .collect()
}

/// Relative difference (exact match required against a zero).
fn rel(got: f64, want: f64) -> f64 {
    if want == 0.0 {
        if got == 0.0 {
            0.0
        } else {
            f64::INFINITY
        }
    } else {
        (got - want).abs() / want.abs()
    }
}

/// The `lpvev-rt` observer built from the design file's numbers, run on
/// the recording with step `h` (its weights checked against `lpvev-lpv`'s,
/// both sides of the dead zone visited, its error paths exercised):
/// the recording and the reference `[β̂, r̂, κ, e_y]` per step.
fn smo_runtime_reference(d: &Value, h: f64) -> (Vec<Vec<f64>>, Vec<[f64; 4]>) {
    let (data, lo, hi) = smo_from_json(d, h);
    assert_eq!(data.c, [[0.0, 1.0]], "the measurement is the yaw rate");
    let map = SchedulingMap::InverseSpeedRectangle {
        v_min: lo,
        v_max: hi,
    };
    let weights = RectangleWeights::new(lo, hi).unwrap();
    let mut obs = SlidingModeObserver::new(data, [0.0; 2]).unwrap();
    let b2: [[[f64; 1]; 2]; 4] = std::array::from_fn(|j| mat(&d["vertices"][j]["b2"], "b2"));
    let rec = smo_recording(4000, h);
    let mut want = Vec::new();
    let (mut below, mut above) = (0usize, 0usize);
    for x in &rec {
        let eta = weights.weights(x[0]).unwrap();
        // A second implementation of the rectangle weights (lpvev-lpv).
        let eta2 = map.weights(&[x[0].clamp(lo, hi)]).unwrap();
        for i in 0..4 {
            assert!(
                (eta[i] - eta2[i]).abs() <= 1e-14,
                "vx {}: {eta:?} vs {eta2:?}",
                x[0]
            );
        }
        let s = obs.step(&eta, &[x[1]], &[x[2]]).unwrap();
        obs.add_known_input(&eta, &b2, &[x[3]]).unwrap();
        let st = obs.state();
        want.push([st[0], st[1], s.kappa, s.innovation[0]]);
        assert!(st.iter().all(|v| v.is_finite() && v.abs() < 10.0));
        // With the switching off, the design's ε_y still splits the rows.
        let eps_y = match data.switching {
            Switching::DeadZone { eps_y } | Switching::BoundaryLayer { eps_y } => eps_y,
            Switching::Off => number(&d["eps_y_radps"], "eps_y_radps"),
        };
        if s.innovation[0].abs() > eps_y {
            above += 1;
        } else {
            below += 1;
        }
    }
    assert!(
        above > 0 && below > 0,
        "residual above ε_y {above}, below {below}"
    );
    // The runtime's error paths, which the C driver checks for its own.
    {
        let eta = weights.weights(5.0).unwrap();
        let mut o = obs;
        let keep = *o.state();
        assert_eq!(o.step(&eta, &[0.0], &[f64::NAN]), Err(RtError::NonFinite));
        assert_eq!(o.step(&[0.0; 4], &[0.0], &[0.1]), Err(RtError::Singular));
        assert_eq!(*o.state(), keep);
        // κ overflows (c₂ x̂ᵀx̂); with the switching off there is no κ.
        if data.switching != Switching::Off {
            o.set_state([1e200, 0.0]).unwrap();
            assert_eq!(o.step(&eta, &[0.0], &[1.0]), Err(RtError::Overflow));
            assert_eq!(*o.state(), [1e200, 0.0]);
        }
    }
    (rec, want)
}

/// Designs the chapter-2 spec `spec`, exports it and runs the C step and
/// the Rust module on the recording against `lpvev-rt` built from the
/// design file's numbers; returns the recording and the reference
/// `[β̂, r̂, κ, e_y]` per step.
fn smo_export_matches_the_runtime(
    dir: &Path,
    spec: &str,
    name: &str,
) -> (Vec<Vec<f64>>, Vec<[f64; 4]>) {
    let h = 1e-3;
    let d = design_and_export_path(dir, spec, name);
    assert_eq!(d["recipe"], "sliding_mode_observer");
    let (rec, want) = smo_runtime_reference(&d, h);
    let input = rows(&rec);
    let check = |out: Vec<Vec<f64>>, what: &str| {
        assert_eq!(out.len(), want.len(), "{what}");
        let mut worst = 0.0_f64;
        for (k, (line, w)) in out.iter().zip(&want).enumerate() {
            for i in 0..4 {
                let r = rel(line[i], w[i]);
                assert!(
                    r <= 1e-12,
                    "{what} step {k} entry {i}: export {:?} vs lpvev-rt {:?}",
                    line[i],
                    w[i]
                );
                worst = worst.max(r);
            }
        }
        eprintln!(
            "{name} {what}: {} steps, worst relative difference {worst:e}",
            out.len()
        );
    };
    let header = std::fs::read_to_string(dir.join(format!("{name}.h"))).unwrap();
    assert!(
        header.contains(&format!(
            "LPVEV_EPS_Y = {:?};",
            number(&d["eps_y_radps"], "eps_y")
        )),
        "{header}"
    );
    if let Some(out) = run_c(
        dir,
        &format!("{name}_unused"),
        &format!("#include \"{name}.h\"\nint main(void) {{ return 0; }}\n"),
        "",
    ) {
        assert!(out.is_empty());
    }
    let driver = format!(
        "#include <stdio.h>\n#include \"{name}.h\"\n\
         int main(void) {{\n  double x[LPVEV_NX] = {{0.0, 0.0}}, vx, delta, y, mz, eta[LPVEV_NV], ey, kappa, keep[2];\n  \
         const double h = {h:?};\n  const double zero[LPVEV_NV] = {{0.0, 0.0, 0.0, 0.0}};\n  \
         while (scanf(\"%lf %lf %lf %lf\", &vx, &delta, &y, &mz) == 4) {{\n    \
         if (lpvev_weights(vx, eta)) return 3;\n    \
         if (lpvev_smo_step(x, eta, delta, y, h, &ey, &kappa)) return 4;\n    \
         if (lpvev_smo_known_moment(x, eta, mz, h)) return 13;\n    \
         printf(\"%.17g %.17g %.17g %.17g\\n\", x[0], x[1], kappa, ey);\n  }}\n  \
         keep[0] = x[0];\n  keep[1] = x[1];\n  \
         if (lpvev_weights(5.0, eta)) return 5;\n  \
         if (lpvev_smo_step(x, eta, 0.0, NAN, h, &ey, &kappa) != LPVEV_ERR_NONFINITE) return 6;\n  \
         if (lpvev_smo_update(x, NAN, 0.0, 0.1, h, &ey, &kappa) != LPVEV_ERR_NONFINITE) return 7;\n  \
         if (lpvev_smo_step(x, eta, 0.0, 0.1, -h, &ey, &kappa) != LPVEV_ERR_NONFINITE) return 8;\n  \
         if (lpvev_smo_step(x, zero, 0.0, 0.1, h, &ey, &kappa) != LPVEV_ERR_SINGULAR) return 9;\n  \
         if (lpvev_smo_known_moment(x, eta, NAN, h) != LPVEV_ERR_NONFINITE) return 14;\n  \
         if (x[0] != keep[0] || x[1] != keep[1]) return 10;\n  \
         x[0] = 1e200;\n  x[1] = 0.0;\n\
         #ifndef LPVEV_SWITCHING_OFF\n  \
         if (lpvev_smo_step(x, eta, 0.0, 1.0, h, &ey, &kappa) != LPVEV_ERR_OVERFLOW) return 11;\n  \
         if (x[0] != 1e200 || x[1] != 0.0) return 12;\n\
         #endif\n  return 0;\n}}\n"
    );
    if let Some(out) = run_c(dir, name, &driver, &input) {
        check(out, "C");
    }
    let main_rs = format!(
        "#[path = \"{name}.rs\"]\nmod smo;\nuse std::io::BufRead;\n\
         fn main() {{\n    let mut o = smo::observer({h:?}).unwrap();\n\
         for l in std::io::stdin().lock().lines() {{\n        \
         let x: Vec<f64> = l.unwrap().split_whitespace().map(|t| t.parse().unwrap()).collect();\n        \
         let eta = smo::eta(x[0]).unwrap();\n        \
         let s = o.step(&eta, &[x[1]], &[x[2]]).unwrap();\n        \
         o.add_known_input(&eta, &smo::B2, &[x[3]]).unwrap();\n        \
         println!(\"{{:?}} {{:?}} {{:?}} {{:?}}\", o.state()[0], o.state()[1], s.kappa, s.innovation[0]);\n    }}\n    \
         assert!(smo::GAMMA > 0.0 && smo::EPS_Y > 0.0 && smo::P[0][0] > 0.0);\n}}\n"
    );
    if let Some(out) = run_rust(dir, name, &main_rs, &input) {
        check(out, "Rust module");
    }
    (rec, want)
}

#[test]
fn chapter_2_dead_zone_export_reproduces_the_runtime_observer() {
    let dir = scratch("ch2dz");
    let (rec, want) =
        smo_export_matches_the_runtime(&dir, &example("ch2_sliding_mode_observer.toml"), "ch2dz");
    let injecting = want.iter().filter(|w| w[2] > 0.0).count();
    let quiet = want.iter().filter(|w| w[2] == 0.0).count();
    // Injecting steps without a known moment (which moves r̂ after the
    // step) that end on the dead-zone boundary |y − r̂⁺| = ε_y (the stop of
    // the injection, C = [0 1]).
    let eps_y = 0.01;
    let stops = rec
        .iter()
        .zip(&want)
        .filter(|(x, w)| {
            x[3] == 0.0 && w[2] > 0.0 && ((x[2] - w[1]).abs() - eps_y).abs() <= 1e-9 * eps_y
        })
        .count();
    eprintln!("dead zone: {injecting} injecting steps ({stops} stopped on the boundary), {quiet} quiet steps");
    assert!(injecting > 0, "the switching terms never acted");
    assert!(quiet > 0, "the dead zone was never entered");
    assert!(
        stops > 0,
        "the injection never stopped on the dead-zone boundary"
    );
}

#[test]
fn chapter_2_boundary_layer_export_reproduces_the_runtime_observer() {
    let dir = scratch("ch2bl");
    let spec = std::fs::read_to_string(example("ch2_sliding_mode_observer.toml")).unwrap();
    assert!(
        spec.trim_end().ends_with("k_max = 1.1"),
        "[recipe] is the last table"
    );
    let path = dir.join("ch2bl.toml");
    std::fs::write(
        &path,
        format!("{spec}switching = \"boundary_layer\"\neps_y = \"0.02 rad/s\"\n"),
    )
    .unwrap();
    let (_, want) = smo_export_matches_the_runtime(&dir, &s(&path), "ch2bl");
    let header = std::fs::read_to_string(dir.join("ch2bl.h")).unwrap();
    assert!(
        header.contains("LPVEV_SWITCHING_BOUNDARY_LAYER"),
        "{header}"
    );
    assert!(header.contains("LPVEV_EPS_Y = 0.02;"), "{header}");
    // The boundary layer injects at every step (c₁ > 0).
    assert!(want.iter().all(|w| w[2] > 0.0));
}

#[test]
fn chapter_2_export_with_the_switching_off_reproduces_the_runtime_observer() {
    let dir = scratch("ch2off");
    let spec = std::fs::read_to_string(example("ch2_sliding_mode_observer.toml")).unwrap();
    let path = dir.join("ch2off.toml");
    std::fs::write(&path, format!("{spec}switching = \"off\"\n")).unwrap();
    let (_, want) = smo_export_matches_the_runtime(&dir, &s(&path), "ch2off");
    let header = std::fs::read_to_string(dir.join("ch2off.h")).unwrap();
    assert!(header.contains("LPVEV_SWITCHING_OFF"), "{header}");
    // With the switching off the injection never acts.
    assert!(want.iter().all(|w| w[2] == 0.0));
}

#[test]
fn export_of_a_corrupted_sliding_mode_observer_design_names_the_field() {
    let dir = scratch("ch2bad");
    let design = dir.join("ch2.json");
    ok(&lpvev(&[
        "design",
        &example("ch2_sliding_mode_observer.toml"),
        "-o",
        &s(&design),
        "--quiet",
    ]));
    let good: Value = serde_json::from_str(&std::fs::read_to_string(&design).unwrap()).unwrap();
    let cases: [(&str, Value, &str); 3] = [
        ("c1", serde_json::json!([1.0, 2.0, -3.0, 4.0]), "`c1"),
        ("p", serde_json::json!([[1.0, 2.0], [2.0, 1.0]]), "`p"),
        ("switching", serde_json::json!("sometimes"), "`switching"),
    ];
    for (key, value, field) in cases {
        let mut bad = good.clone();
        bad[key] = value;
        let path = dir.join(format!("bad_{key}.json"));
        std::fs::write(&path, serde_json::to_string(&bad).unwrap()).unwrap();
        let (header, module) = (dir.join(format!("{key}.h")), dir.join(format!("{key}.rs")));
        let o = lpvev(&[
            "export",
            &s(&path),
            "--c",
            &s(&header),
            "--rust",
            &s(&module),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{key}: {err}");
        assert!(err.contains(field), "{key}: {err}");
        assert!(
            !header.exists() && !module.exists(),
            "{key}: a file was written"
        );
    }
    // The uncorrupted file exports.
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&dir.join("good.h")),
        "--quiet",
    ]));
    assert!(dir.join("good.h").exists());
}
