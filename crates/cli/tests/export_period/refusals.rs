//! `export --sample-period` refuses a period whose blend is inaccurate
//! and a malformed period; the chapter 2 and 4–7 exports apply or refuse
//! the sample period.

use super::*;

/// `max over the grid of ‖Σ ηⱼ e^{(Aⱼ − LⱼC)T} − e^{(A(η) − L(η)C)T}‖₂`,
/// with the exponentials of `lpvev_lpv` (not the runtime's ZOH).
fn blend_error(obs: &Observer, t: f64) -> f64 {
    let expm = |m: &M2| {
        let e = lpvev_lpv::lti::expm(&faer::Mat::from_fn(2, 2, |i, k| m[i][k] * t));
        [[e[(0, 0)], e[(0, 1)]], [e[(1, 0)], e[(1, 1)]]]
    };
    let f = |j: usize| -> M2 {
        core::array::from_fn(|i| core::array::from_fn(|k| obs.a[j][i][k] - obs.l[j][i] * obs.c[k]))
    };
    let phi: Vec<M2> = (0..obs.a.len()).map(|j| expm(&f(j))).collect();
    let (lo, hi) = obs.range;
    (0..=400)
        .map(|k| {
            let v = lo + (hi - lo) * k as f64 / 400.0;
            let eta = obs.map.weights(&[v]).unwrap();
            let mut fb = [[0.0; 2]; 2];
            let mut pb = [[0.0; 2]; 2];
            for (j, &e) in eta.iter().enumerate() {
                for i in 0..2 {
                    for c in 0..2 {
                        fb[i][c] += e * f(j)[i][c];
                        pb[i][c] += e * phi[j][i][c];
                    }
                }
            }
            let ex = expm(&fb);
            let d: M2 = core::array::from_fn(|i| core::array::from_fn(|c| pb[i][c] - ex[i][c]));
            // ‖D‖₂ = √λmax(DᵀD), 2 × 2 by hand.
            let g = [
                [
                    d[0][0] * d[0][0] + d[1][0] * d[1][0],
                    d[0][0] * d[0][1] + d[1][0] * d[1][1],
                ],
                [
                    d[0][0] * d[0][1] + d[1][0] * d[1][1],
                    d[0][1] * d[0][1] + d[1][1] * d[1][1],
                ],
            ];
            let m = 0.5 * (g[0][0] + g[1][1]);
            (m + (0.5 * (g[0][0] - g[1][1])).hypot(g[0][1])).sqrt()
        })
        .fold(0.0, f64::max)
}

#[test]
fn export_refuses_a_period_whose_blend_is_inaccurate() {
    // A chapter-1 observer on the two-vertex Taylor polytope over 3–200
    // km/h: its vertex exponentials blend poorly at 10 ms.
    let dir = scratch("inaccurate");
    let spec = std::fs::read_to_string(example("ch1_observer.toml"))
        .unwrap()
        .replace("polytope = \"chord\"", "polytope = \"taylor\" #")
        .replace("v_min = \"10 km/h\"", "v_min = \"3 km/h\"")
        .replace("v_max = \"60 km/h\"", "v_max = \"200 km/h\"");
    assert!(spec.contains("\"taylor\""));
    std::fs::write(dir.join("spec.toml"), spec).unwrap();
    let design = dir.join("design.json");
    ok(&lpvev(&[
        "design",
        &s(&dir.join("spec.toml")),
        "-o",
        &s(&design),
        "--quiet",
    ]));
    let obs = Observer::of(&json(&design));
    let header = dir.join("design.h");
    let module = dir.join("design.rs");
    let o = lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&header),
        "--rust",
        &s(&module),
        "--sample-period",
        "10ms",
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&s(&design))
            && err.contains("cannot run at --sample-period 10 ms")
            && err.contains("--max-blend-error 0.1"),
        "{err}"
    );
    assert!(!header.exists() && !module.exists());
    // Justified: the blend error at 10 ms, computed here, exceeds 0.1.
    let e10 = blend_error(&obs, 0.01);
    assert!(e10 > 0.1, "{e10}");
    // The period it proposes works, and its blend error is within 0.1.
    let k = err
        .find("the accuracy hold at --sample-period ")
        .expect("a proposed period")
        + "the accuracy hold at --sample-period ".len();
    let ms: f64 = err[k..].split(' ').next().unwrap().parse().unwrap();
    assert!(ms < 10.0);
    assert!(blend_error(&obs, ms * 1e-3) <= 0.1 * 1.01);
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&header),
        "--sample-period",
        &format!("{ms} ms"),
        "--quiet",
    ]));
    assert!(header.exists());
    // A looser tolerance accepts 10 ms.
    std::fs::remove_file(&header).unwrap();
    ok(&lpvev(&[
        "export",
        &s(&design),
        "--c",
        &s(&header),
        "--sample-period",
        "10ms",
        "--max-blend-error",
        "0.5",
        "--quiet",
    ]));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn export_refuses_a_malformed_period() {
    let dir = scratch("refuse");
    let design = dir.join("design.json");
    ok(&lpvev(&[
        "design",
        &example("ch1_observer.toml"),
        "-o",
        &s(&design),
        "--quiet",
    ]));
    let header = dir.join("design.h");
    for bad in ["10 Hz", "0", "-5ms", "soon", "inf"] {
        let arg = format!("--sample-period={bad}");
        let o = lpvev(&["export", &s(&design), "--c", &s(&header), &arg]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
        assert!(stderr(&o).contains("--sample-period"), "{}", stderr(&o));
        assert!(!header.exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn chapter_2_and_4_to_7_exports_apply_or_refuse_the_sample_period() {
    // crates/cli/SPECS.md, "ECU sample period", "Other designs".
    let dir = scratch("book");
    let design = |spec: &str| {
        let p = dir.join(format!("{spec}.json"));
        ok(&lpvev(&[
            "design",
            &example(&format!("{spec}.toml")),
            "-o",
            &s(&p),
            "--quiet",
        ]));
        p
    };
    let header = dir.join("out.h");
    let export = |d: &Path, period: &str| {
        lpvev(&[
            "export",
            &s(d),
            "--c",
            &s(&header),
            &format!("--sample-period={period}"),
            "--json",
        ])
    };
    let refused = |d: &Path, period: &str, why: &[&str]| {
        let o = export(d, period);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains(&s(d)) && err.contains("nothing written"),
            "{err}"
        );
        for w in why {
            assert!(err.contains(w), "{w}: {err}");
        }
        assert!(!header.exists(), "{}", header.display());
    };
    let accepted = |d: &Path, period: &str, form: &str| {
        let o = export(d, period);
        ok(&o);
        let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
        assert_eq!(v["step"]["form"], form, "{v}");
        assert!(header.exists());
        std::fs::remove_file(&header).unwrap();
    };
    let smo = design("ch2_sliding_mode_observer");
    refused(
        &smo,
        "10ms",
        &[
            "sliding_mode_observer",
            "lpvev_smo_step",
            "linearly implicit",
        ],
    );
    let detector = design("ch4_fault_detector");
    refused(
        &detector,
        "10ms",
        &[
            "fault_detector",
            "no state step",
            "lpvev_rt::output_feedback::zoh",
        ],
    );
    let delayed = design("ch6_delayed_feedback");
    refused(
        &delayed,
        "2.6ms",
        &["delayed_feedback", "2.5 ms", "tau_max"],
    );
    accepted(&delayed, "2.5ms", "static");
    accepted(&design("ch5_output_feedback"), "10ms", "zoh_frozen");
    accepted(&design("ch7_input_constrained"), "10ms", "static");
    let _ = std::fs::remove_dir_all(&dir);
}
