//! The exported step at 100 Hz follows the continuous observer, for the
//! chapter-1 observer and for a fast chapter-3 disk design (which warns
//! without a period).

use super::*;

#[test]
fn exported_step_at_100_hz_follows_the_continuous_observer() {
    let dir = scratch("period");
    let design = dir.join("design.json");
    ok(&lpvev(&[
        "design",
        &example("ch1_observer.toml"),
        "-o",
        &s(&design),
        "--quiet",
    ]));
    let log = recorded_log(&dir, &design);
    assert!(log.len() > 5000, "{} rows", log.len());
    let (vmin, vmax) = log
        .iter()
        .fold((f64::MAX, 0.0f64), |(a, b), r| (a.min(r[0]), b.max(r[0])));
    assert!(
        vmin < 4.0 && vmax > 8.5,
        "the speed sweeps the range: {vmin}..{vmax}"
    );

    let Some((input, c_out, sig)) = zoh_at_100_hz(&dir, &design, &log, 100) else {
        return;
    };
    let header = dir.join("design.h");
    let module = dir.join("design.rs");
    let Some(cc) = find_tool("cc") else {
        return;
    };
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();

    // Today's Euler step at 10 ms on the same log diverges.
    let euler_h = dir.join("euler.h");
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&euler_h),
        "--quiet",
    ]));
    std::fs::copy(&euler_h, &header).unwrap();
    let e_out = run_exe(&build_c(&cc, &dir, "euler", true), &input);
    let diverged = e_out
        .iter()
        .position(|c| c[0] != 0.0 || norm(&c[1..]) > 1e6 * sig);
    eprintln!("Euler export at h = 10 ms: diverges at row {diverged:?}");
    assert!(diverged.is_some_and(|k| k < 1000), "{diverged:?}");

    // The Rust module: the same numbers as the C header, bit for bit.
    let Some(exe) = rust_driver(&dir, &module, RUST_DRIVER) else {
        return;
    };
    let r_out = run_exe(&exe, &input);
    assert_eq!(r_out.len(), c_out.len());
    for (k, (r, c)) in r_out.iter().zip(&c_out).enumerate() {
        assert_eq!(r[0], 0.0);
        assert_eq!(r[3], 0.0);
        for i in 0..2 {
            assert_eq!(
                r[1 + i].to_bits(),
                c[1 + i].to_bits(),
                "row {k}: Rust {r:?} vs C {c:?}"
            );
            assert_eq!(
                r[4 + i].to_bits(),
                c[1 + i].to_bits(),
                "row {k}: observer_at {r:?} vs C {c:?}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fast_chapter_3_disk_design_runs_at_100_hz_and_warns_without_a_period() {
    // The chapter-3 example with its pole disk moved to centre −20 000,
    // radius 20 000 1/s: error poles near −31 000 1/s, far beyond any
    // explicit-Euler step of an ECU task.
    let dir = scratch("fast");
    let slow = dir.join("ch1.json");
    ok(&lpvev(&[
        "design",
        &example("ch1_observer.toml"),
        "-o",
        &s(&slow),
        "--quiet",
    ]));
    let log = recorded_log(&dir, &slow);
    let spec = std::fs::read_to_string(example("ch3_finite_frequency_observer.toml"))
        .unwrap()
        .replace("disk_center = -500.0", "disk_center = -20000.0")
        .replace("disk_radius = 500.0", "disk_radius = 20000.0");
    std::fs::write(dir.join("fast.toml"), spec).unwrap();
    let design = dir.join("design.json");
    ok(&lpvev(&[
        "design",
        &s(&dir.join("fast.toml")),
        "-o",
        &s(&design),
        "--quiet",
    ]));
    // Without --sample-period: a warning naming the file, and the Euler
    // bound h < −2 Re λ/|λ|², at most the one of the vertex poles computed
    // here (the grid may find a faster frozen pole).
    let header = dir.join("euler.h");
    let o = lpvev(&["export", &s(&design), "--c", &s(&header), "--json"]);
    ok(&o);
    let err = stderr(&o);
    assert!(
        err.contains("warning: ")
            && err.contains(&s(&design))
            && err.contains("diverges at h = 1 ms"),
        "{err}"
    );
    let out: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let h_max = out["step"]["euler_step_max_s"].as_f64().unwrap();
    let obs = Observer::of(&json(&design));
    let mut h_vertex = f64::INFINITY;
    for j in 0..obs.a.len() {
        let f: M2 = core::array::from_fn(|i| {
            core::array::from_fn(|k| obs.a[j][i][k] - obs.l[j][i] * obs.c[k])
        });
        let (tr, det) = (f[0][0] + f[1][1], f[0][0] * f[1][1] - f[0][1] * f[1][0]);
        let disc = tr * tr / 4.0 - det;
        let poles = if disc >= 0.0 {
            vec![(tr / 2.0 - disc.sqrt(), 0.0), (tr / 2.0 + disc.sqrt(), 0.0)]
        } else {
            vec![(tr / 2.0, (-disc).sqrt())]
        };
        for (re, im) in poles {
            h_vertex = h_vertex.min(-2.0 * re / (re * re + im * im));
        }
    }
    assert!(
        h_max <= h_vertex * (1.0 + 1e-9) && h_max > 0.5 * h_vertex,
        "{h_max} vs {h_vertex}"
    );
    assert!(h_max < 1e-4, "{h_max}");
    // At 10 ms: certified, and the C step follows the continuous observer
    // (RK4 at 10 µs, |hλ| ≈ 0.3).
    let _ = zoh_at_100_hz(&dir, &design, &log, 1000);
    let _ = std::fs::remove_dir_all(&dir);
}
