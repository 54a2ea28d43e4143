//! `replay` and `simulate` step the observer exactly over each row
//! interval (`crates/cli/SPECS.md`, "Stepping, sample rate and scheduling
//! range"), judged against truths outside the code under test: an RK4
//! integration of the design file's continuous-time observer with a tiny
//! step, a bound on the hold error derived from the signals' slopes, the
//! eigenvalues of the written vertex matrices by the quadratic formula,
//! and the test's own count of the rows outside the scheduling range.

use std::path::{Path, PathBuf};

use serde_json::Value;

mod common;
use common::{example, json, lpvev, ok, s, scratch, stderr, stdout};

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` missing in {v}"))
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

/// A CSV written by lpvev: header and rows.
fn table(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let h = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (h, rows)
}

fn column(h: &[String], name: &str) -> usize {
    h.iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

const MAP: &str = "[time]\ncolumn = \"t\"\n[yaw_rate]\ncolumn = \"r\"\n[speed]\ncolumn = \"v\"\n\
                   [steering]\ncolumn = \"d\"\n[reference]\nsideslip = { column = \"b\" }\n";

/// The continuous-time observer of a chord-polytope design file:
/// `ẋ̂ = M(vx) x̂ + B_δ(vx) δ + L(vx) y` with `M = A − L C`, the blends with
/// the chord weights `((1−s)², 2s(1−s), s²)`, `s = (1/vx − 1/v_max)/(1/v_min − 1/v_max)`
/// (vertex 0 at v_max), written out here from the chapter-3 formulas.
struct Model {
    a: Vec<Vec<Vec<f64>>>,
    b: Vec<Vec<Vec<f64>>>,
    c: Vec<Vec<Vec<f64>>>,
    l: Vec<Vec<Vec<f64>>>,
    v_min: f64,
    v_max: f64,
}

impl Model {
    fn of(d: &Value) -> Model {
        assert_eq!(d["scheduling"]["polytope"], "chord");
        let v = d["vertices"].as_array().unwrap();
        Model {
            a: v.iter().map(|x| mat(&x["a"])).collect(),
            b: v.iter().map(|x| mat(&x["b"])).collect(),
            c: v.iter().map(|x| mat(&x["c"])).collect(),
            l: d["gains"].as_array().unwrap().iter().map(mat).collect(),
            v_min: num(&d["scheduling"], "v_min_mps"),
            v_max: num(&d["scheduling"], "v_max_mps"),
        }
    }

    fn eta(&self, vx: f64) -> [f64; 3] {
        let v = vx.clamp(self.v_min, self.v_max);
        let (a, b) = (1.0 / self.v_max, 1.0 / self.v_min);
        let s = ((1.0 / v - a) / (b - a)).clamp(0.0, 1.0);
        [(1.0 - s) * (1.0 - s), 2.0 * s * (1.0 - s), s * s]
    }

    /// `(M, B, L)` at `vx`: 2×2, 2×2 (columns M_z, δ), 2.
    fn frozen(&self, vx: f64) -> ([[f64; 2]; 2], [[f64; 2]; 2], [f64; 2]) {
        let e = self.eta(vx);
        let bl = |m: &Vec<Vec<Vec<f64>>>, i: usize, j: usize| -> f64 {
            (0..3).map(|k| e[k] * m[k][i][j]).sum()
        };
        let l = [bl(&self.l, 0, 0), bl(&self.l, 1, 0)];
        let c = [bl(&self.c, 0, 0), bl(&self.c, 0, 1)];
        let m = [
            [
                bl(&self.a, 0, 0) - l[0] * c[0],
                bl(&self.a, 0, 1) - l[0] * c[1],
            ],
            [
                bl(&self.a, 1, 0) - l[1] * c[0],
                bl(&self.a, 1, 1) - l[1] * c[1],
            ],
        ];
        let b = [
            [bl(&self.b, 0, 0), bl(&self.b, 0, 1)],
            [bl(&self.b, 1, 0), bl(&self.b, 1, 1)],
        ];
        (m, b, l)
    }
}

/// Largest eigenvalue modulus of a 2×2 matrix by the quadratic formula.
fn pole_modulus(m: &[[f64; 2]; 2]) -> f64 {
    let (tr, det) = (m[0][0] + m[1][1], m[0][0] * m[1][1] - m[0][1] * m[1][0]);
    let disc = tr * tr / 4.0 - det;
    if disc < 0.0 {
        det.sqrt()
    } else {
        (tr / 2.0 - disc.sqrt())
            .abs()
            .max((tr / 2.0 + disc.sqrt()).abs())
    }
}

/// `ż = M z + g` by classical RK4, `n` steps over `h`.
fn rk4(m: &[[f64; 2]; 2], g: [f64; 2], z: [f64; 2], h: f64, n: usize) -> [f64; 2] {
    let f = |z: [f64; 2]| {
        [
            m[0][0] * z[0] + m[0][1] * z[1] + g[0],
            m[1][0] * z[0] + m[1][1] * z[1] + g[1],
        ]
    };
    let dt = h / n as f64;
    let mut z = z;
    for _ in 0..n {
        let k1 = f(z);
        let k2 = f([z[0] + 0.5 * dt * k1[0], z[1] + 0.5 * dt * k1[1]]);
        let k3 = f([z[0] + 0.5 * dt * k2[0], z[1] + 0.5 * dt * k2[1]]);
        let k4 = f([z[0] + dt * k3[0], z[1] + dt * k3[1]]);
        for i in 0..2 {
            z[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    z
}

fn design(dir: &Path, name: &str, spec: &str) -> (PathBuf, String) {
    std::fs::write(dir.join(format!("{name}.toml")), spec).unwrap();
    let out = dir.join(format!("{name}.json"));
    let o = lpvev(&[
        "design",
        &s(&dir.join(format!("{name}.toml"))),
        "-o",
        &s(&out),
    ]);
    ok(&o);
    (out, stdout(&o))
}

fn replay(dir: &Path, log: &str, design: &Path, out: &str, extra: &[&str]) -> std::process::Output {
    std::fs::write(dir.join("map.toml"), MAP).unwrap();
    std::fs::write(dir.join(format!("{out}.csv")), log).unwrap();
    let mut args = vec![
        "replay".to_string(),
        s(&dir.join(format!("{out}.csv"))),
        "--design".into(),
        s(design),
        "--map".into(),
        s(&dir.join("map.toml")),
        "-o".into(),
        s(&dir.join(out)),
    ];
    args.extend(extra.iter().map(|x| x.to_string()));
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    lpvev(&refs)
}

/// Piecewise-constant rows every `dt` s: `(t, r, v, d, b)` with a speed
/// sweep inside `[lo, hi]` and steps in δ and r.
fn steps_log(rows: usize, dt: f64, lo: f64, hi: f64) -> (String, Vec<[f64; 4]>) {
    let mut text = String::from("t,r,v,d,b\n");
    let mut out = Vec::new();
    for k in 0..rows {
        let t = k as f64 * dt;
        let v = lo + (hi - lo) * (0.5 + 0.45 * (0.37 * k as f64).sin());
        let d = 0.03 * ((k / 7) as f64 * 1.3).sin();
        let r = 0.2 * ((k / 5) as f64 * 0.9).cos();
        text.push_str(&format!("{t},{r},{v},{d},0\n"));
        out.push([t, r, v, d]);
    }
    (text, out)
}

#[test]
fn a_fast_chapter_3_design_replays_a_10_ms_log_exactly_and_warns_about_the_pole_rate() {
    let dir = scratch("fast");
    let spec = std::fs::read_to_string(example("ch3_finite_frequency_observer.toml"))
        .unwrap()
        .replace("disk_center = -500.0", "disk_center = -40000.0")
        .replace("disk_radius = 500.0", "disk_radius = 40000.0");
    let (path, printed) = design(&dir, "fast", &spec);
    let d = json(&path);
    let model = Model::of(&d);
    // The written pole rate against a dense sweep of the written matrices
    // (the quadratic formula here, 2001 speeds, the vertex speeds included).
    let sr = &d["certificate"]["sample_rate"];
    let fastest = num(sr, "fastest_pole_1ps");
    let sweep = (0..=2000)
        .map(|k| model.v_min + (model.v_max - model.v_min) * k as f64 / 2000.0)
        .map(|v| pole_modulus(&model.frozen(v).0))
        .fold(0.0, f64::max);
    assert!(
        (fastest - sweep).abs() <= 1e-3 * sweep && fastest <= sweep * (1.0 + 1e-12),
        "written |λ|max {fastest} vs sweep {sweep}"
    );
    assert!(
        fastest > 3e4,
        "the fast disk gives poles near −37 000 1/s: {fastest}"
    );
    assert!((num(sr, "max_sample_period_s") * fastest - 1.0).abs() < 1e-12);
    assert!(
        printed.contains("fastest frozen observer pole") && printed.contains("1/|λ|"),
        "{printed}"
    );

    // A 10 ms log (|λ| h ≈ 380; explicit Euler at 1 ms has |1 + hλ| ≈ 37): no failure, and every row equals RK4 of the
    // continuous-time observer with the row's inputs held (|λ| dt ≤ 1/100).
    let rows = 60;
    let (log, data) = steps_log(rows, 0.01, model.v_min, model.v_max);
    let o = replay(&dir, &log, &path, "run10", &[]);
    ok(&o);
    let err = stderr(&o);
    assert_eq!(err.matches("too fast for this rate").count(), 1, "{err}");
    let m = json(&dir.join("run10/metrics.json"));
    assert_eq!(
        num(&m, "intervals_above_max_sample_period") as usize,
        rows - 1
    );
    assert!((num(&m, "fastest_pole_1ps") - fastest).abs() <= 1e-12 * fastest);
    assert!((num(&m, "largest_interval_s") - 0.01).abs() < 1e-12);
    let (h, got) = table(&dir.join("run10/replay.csv"));
    let (kb, kr) = (column(&h, "beta_hat_rad"), column(&h, "r_hat_radps"));
    let mut x = [0.0, 0.0];
    let mut worst = 0.0f64;
    for (k, row) in data.iter().enumerate() {
        assert!(got[k][kb].is_finite() && got[k][kr].is_finite());
        worst = worst
            .max((got[k][kb] - x[0]).abs() / (1.0 + x[0].abs()))
            .max((got[k][kr] - x[1]).abs() / (1.0 + x[1].abs()));
        if k + 1 < rows {
            let (mm, b, l) = model.frozen(row[2]);
            let g = [
                b[0][1] * row[3] + l[0] * row[1],
                b[1][1] * row[3] + l[1] * row[1],
            ];
            let n = (0.01 * fastest * 100.0) as usize;
            x = rk4(&mm, g, x, 0.01, n);
        }
    }
    eprintln!("fast design, 10 ms log: replay vs RK4 worst relative difference {worst:e}");
    assert!(worst <= 1e-9, "replay vs RK4: {worst:e}");
    // Bounded: the held-input steady state of every row is within the
    // range of |M⁻¹ g| over the rows (the fast mode settles in each row).
    let bound = data
        .iter()
        .map(|row| {
            let (mm, b, l) = model.frozen(row[2]);
            let g = [
                b[0][1] * row[3] + l[0] * row[1],
                b[1][1] * row[3] + l[1] * row[1],
            ];
            let det = mm[0][0] * mm[1][1] - mm[0][1] * mm[1][0];
            let xs = [
                (mm[1][1] * g[0] - mm[0][1] * g[1]) / det,
                (-mm[1][0] * g[0] + mm[0][0] * g[1]) / det,
            ];
            xs[0].abs().max(xs[1].abs())
        })
        .fold(0.0, f64::max);
    for r in &got {
        assert!(r[kb].abs() <= 2.0 * bound && r[kr].abs() <= 2.0 * bound);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_same_signal_logged_at_1_ms_and_10_ms_agrees_within_the_hold_bound() {
    // At a constant speed the observer is LTI: x̂̇ = M x̂ + B_δ δ + L r.
    // Each log holds δ, r over its interval h, so (exact ZOH at the samples)
    // x̂_h(t) − x̂(t) = ∫ e^{M(t−s)} (B_δ (δ_h − δ) + L (r_h − r)) ds and
    // ‖x̂_h − x̂‖∞ ≤ h (max|δ̇| ∫‖e^{Ms}B_δ‖∞ ds + max|ṙ| ∫‖e^{Ms}L‖∞ ds);
    // the two logs differ by at most the sum of both bounds.
    let dir = scratch("rates");
    let (path, _) = design(
        &dir,
        "ch1",
        &std::fs::read_to_string(example("ch1_observer.toml")).unwrap(),
    );
    let model = Model::of(&json(&path));
    let v = 8.0;
    let (wd, ad, wr, ar) = (
        2.0 * std::f64::consts::PI * 0.7,
        0.02,
        2.0 * std::f64::consts::PI * 0.5,
        0.1,
    );
    let signal = |h: f64, n: usize| {
        let mut text = String::from("t,r,v,d,b\n");
        for k in 0..n {
            let t = k as f64 * h;
            text.push_str(&format!(
                "{t},{},{v},{},0\n",
                ar * (wr * t + 0.3).sin(),
                ad * (wd * t).sin()
            ));
        }
        text
    };
    ok(&replay(
        &dir,
        &signal(1e-3, 3001),
        &path,
        "r1",
        &["--quiet"],
    ));
    ok(&replay(
        &dir,
        &signal(1e-2, 301),
        &path,
        "r10",
        &["--quiet"],
    ));
    let (h1, a) = table(&dir.join("r1/replay.csv"));
    let (h10, b) = table(&dir.join("r10/replay.csv"));
    let (mm, bm, l) = model.frozen(v);
    // ∫₀^T ‖e^{Ms} z₀‖∞ ds by RK4 (trapezoid of the samples), T = 3 s.
    let integral = |z0: [f64; 2]| {
        let (dt, mut z, mut acc) = (1e-5, z0, 0.0);
        let norm = |z: [f64; 2]| z[0].abs().max(z[1].abs());
        for _ in 0..300_000 {
            let next = rk4(&mm, [0.0, 0.0], z, dt, 1);
            acc += 0.5 * dt * (norm(z) + norm(next));
            z = next;
        }
        acc
    };
    let g_d = integral([bm[0][1], bm[1][1]]);
    let g_r = integral(l);
    let bound = (1e-3 + 1e-2) * (ad * wd * g_d + ar * wr * g_r);
    let mut worst = 0.0f64;
    let mut scale = 0.0f64;
    for (k, row) in b.iter().enumerate() {
        let fine = &a[10 * k];
        assert!((fine[0] - row[0]).abs() < 1e-12, "same time stamps");
        for name in ["beta_hat_rad", "r_hat_radps"] {
            let (i, j) = (column(&h1, name), column(&h10, name));
            worst = worst.max((fine[i] - row[j]).abs());
            scale = scale.max(row[j].abs());
        }
    }
    eprintln!("1 ms vs 10 ms: worst difference {worst:e}, derived bound {bound:e}, signal scale {scale:e}");
    assert!(worst <= bound, "{worst:e} > bound {bound:e}");
    assert!(
        worst > 0.0 && bound < scale,
        "the bound says something: {bound:e} vs {scale:e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn rows_outside_the_scheduling_range_are_counted_and_excluded_on_request() {
    let dir = scratch("range");
    let (path, _) = design(
        &dir,
        "ch1",
        &std::fs::read_to_string(example("ch1_observer.toml")).unwrap(),
    );
    let d = json(&path);
    let (lo, hi) = (
        num(&d["scheduling"], "v_min_mps"),
        num(&d["scheduling"], "v_max_mps"),
    );
    let n = 400;
    let mut text = String::from("t,r,v,d,b\n");
    let mut t = 0.0;
    for k in 0..n {
        let v = match k {
            50..=79 => 0.0,
            100..=109 => -2.0,
            200..=239 => hi + 5.0,
            _ => 0.5 * (lo + hi),
        };
        // Irregular intervals: the time outside is the test's own sum.
        let dt = if k % 3 == 0 { 0.004 } else { 0.011 };
        text.push_str(&format!(
            "{t},{},{v},{},{}\n",
            0.1 * (0.05 * k as f64).sin(),
            0.02 * (0.03 * k as f64).cos(),
            0.01 * (0.04 * k as f64).sin()
        ));
        t += dt;
    }
    // The test's count from the CSV it wrote.
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let outside: Vec<bool> = rows.iter().map(|r| !(r[2] >= lo && r[2] <= hi)).collect();
    let count = outside.iter().filter(|&&o| o).count();
    let time: f64 = (0..n - 1)
        .filter(|&k| outside[k])
        .map(|k| rows[k + 1][0] - rows[k][0])
        .sum();
    assert_eq!(count, 80);
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    for mode in ["include", "exclude"] {
        let out = format!("run_{mode}");
        let o = replay(&dir, &text, &path, &out, &["--outside-range", mode]);
        ok(&o);
        let err = stderr(&o);
        assert_eq!(
            err.matches("outside the design's scheduling range").count(),
            1,
            "one warning: {err}"
        );
        let m = json(&dir.join(&out).join("metrics.json"));
        assert_eq!(num(&m, "outside_range_rows") as usize, count);
        assert!((num(&m, "outside_range_fraction") - count as f64 / n as f64).abs() < 1e-15);
        assert!(
            (num(&m, "outside_range_time_s") - time).abs() < 1e-12,
            "{m}"
        );
        assert_eq!(m["outside_range"], mode);
        // The metrics recomputed from replay.csv over the rows they cover.
        let (h, got) = table(&dir.join(&out).join("replay.csv"));
        let keep = |k: usize| mode == "include" || !outside[k];
        let pick = |name: &str| -> Vec<f64> {
            let c = column(&h, name);
            (0..n).filter(|&k| keep(k)).map(|k| got[k][c]).collect()
        };
        for (key, col) in [
            ("innovation_rms_radps", "innovation_radps"),
            ("beta_error_rms_rad", "beta_error_rad"),
        ] {
            let want = rms(&pick(col));
            assert!(
                (num(&m, key) - want).abs() <= 1e-12 * want.max(1e-300),
                "{mode} {key}: {} vs {want}",
                num(&m, key)
            );
        }
        // The book norm: the 0.1-s instants from t₀ (k ≥ 1), skipped rows left out.
        let cb = column(&h, "beta_error_rad");
        let mut next = got[0][0];
        let mut samples = Vec::new();
        for (k, r) in got.iter().enumerate() {
            if r[0] + 1e-9 >= next {
                samples.push(k);
                next += 0.1;
            }
        }
        let n2: f64 = samples[1..]
            .iter()
            .filter(|&&k| keep(k))
            .map(|&k| got[k][cb] * got[k][cb])
            .sum::<f64>()
            .sqrt();
        assert!(
            (num(&m, "beta_error_norm2_rad") - n2).abs() <= 1e-12 * n2,
            "{mode}"
        );
    }
    // exclude changes what the include run reports (the rows differ).
    let inc = json(&dir.join("run_include/metrics.json"));
    let exc = json(&dir.join("run_exclude/metrics.json"));
    assert_ne!(
        num(&inc, "innovation_rms_radps"),
        num(&exc, "innovation_rms_radps")
    );
    // A bad mode is a usage error (exit 2) and writes nothing.
    let o = replay(&dir, &text, &path, "bad", &["--outside-range", "sometimes"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!dir.join("bad").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn simulate_counts_the_steps_outside_the_range_like_replay() {
    let dir = scratch("sim-range");
    let (path, _) = design(
        &dir,
        "ch1",
        &std::fs::read_to_string(example("ch1_observer.toml")).unwrap(),
    );
    let d = json(&path);
    let (lo, hi) = (
        num(&d["scheduling"], "v_min_mps"),
        num(&d["scheduling"], "v_max_mps"),
    );
    // The sine manoeuvre at 36 km/h, the speed ramped to 25 m/s (> v_max).
    let scenario = std::fs::read_to_string(example("scenario_sine.toml")).unwrap()
        + "\n[speed_profile]\nkind = \"ramp\"\nto = \"25 m/s\"\nstart = \"1 s\"\nduration = \"3 s\"\n";
    std::fs::write(dir.join("scenario.toml"), scenario).unwrap();
    for mode in ["include", "exclude"] {
        let out = dir.join(format!("sim_{mode}"));
        let o = lpvev(&[
            "simulate",
            &s(&dir.join("scenario.toml")),
            "--design",
            &s(&path),
            "--outside-range",
            mode,
            "-o",
            &s(&out),
        ]);
        ok(&o);
        assert_eq!(
            stderr(&o)
                .matches("outside the design's scheduling range")
                .count(),
            1,
            "{}",
            stderr(&o)
        );
        let m = json(&out.join("metrics.json"));
        let (h, rows) = table(&out.join("trace.csv"));
        let (kt, kv) = (column(&h, "t_s"), column(&h, "vx_wheel_mps"));
        let outside: Vec<bool> = rows.iter().map(|r| !(r[kv] >= lo && r[kv] <= hi)).collect();
        let count = outside.iter().filter(|&&o| o).count();
        assert!(count > 0 && count < rows.len());
        let time: f64 = (0..rows.len() - 1)
            .filter(|&k| outside[k])
            .map(|k| rows[k + 1][kt] - rows[k][kt])
            .sum();
        assert_eq!(num(&m, "outside_range_rows") as usize, count);
        assert!((num(&m, "outside_range_time_s") - time).abs() < 1e-9);
        let (kb, kh) = (column(&h, "beta_rad"), column(&h, "beta_hat_rad"));
        let e: Vec<f64> = (0..rows.len())
            .filter(|&k| mode == "include" || !outside[k])
            .map(|k| rows[k][kb] - rows[k][kh])
            .collect();
        let want = (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
        assert!(
            (num(&m, "beta_error_rms_rad") - want).abs() <= 1e-12 * want,
            "{mode}: {} vs {want}",
            num(&m, "beta_error_rms_rad")
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
