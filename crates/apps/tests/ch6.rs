//! Chapter 6 end to end: every check of the run passes, the comparative
//! claims re-asserted from summary.json, and the reported gains tested on
//! an independent simulation of the linear delayed loop (6.9)/(6.20).

use lpvev_apps::{ch6, RunOptions};
use lpvev_vehicle::linear::path_following;
use lpvev_vehicle::presets;
use serde_json::Value;

fn num(v: &Value, path: &[&str]) -> f64 {
    let mut x = v;
    for p in path {
        x = &x[*p];
    }
    x.as_f64()
        .unwrap_or_else(|| panic!("summary key {path:?} is not a number: {x}"))
}

fn flag(v: &Value, path: &[&str]) -> bool {
    let mut x = v;
    for p in path {
        x = &x[*p];
    }
    x.as_bool()
        .unwrap_or_else(|| panic!("summary key {path:?} is not a bool: {x}"))
}

fn gain(v: &Value, path: &[&str]) -> [f64; 4] {
    let mut x = v;
    for p in path {
        x = &x[*p];
    }
    let a = x.as_array().expect("gain array");
    std::array::from_fn(|i| a[i].as_f64().expect("gain entry"))
}

/// Euler (0.1 ms) of ẋ = A x + B K x(t − τ) at the nominal stiffness from
/// x(0) = [0.5, 0.05, 0, 0]; returns |x| at the end relative to |x(0)|.
fn linear_delayed(k: [f64; 4], tau: f64, t_end: f64) -> f64 {
    let p = presets::car_ch6();
    let m = path_following(&p, 25.0, p.cf(), p.cr());
    let h = 1e-4;
    let d = (tau / h).round() as usize;
    let n = (t_end / h).round() as usize;
    let mut hist = vec![[0.5, 0.05, 0.0, 0.0]];
    for s in 0..n {
        let x = hist[s];
        let xd = if s >= d { hist[s - d] } else { [0.0; 4] };
        let u: f64 = (0..4).map(|j| k[j] * xd[j]).sum();
        let next: [f64; 4] = std::array::from_fn(|i| {
            x[i] + h * ((0..4).map(|j| m.a[i][j] * x[j]).sum::<f64>() + m.b[i][0] * u)
        });
        hist.push(next);
    }
    let norm = |x: &[f64; 4]| x.iter().map(|v| v * v).sum::<f64>().sqrt();
    norm(&hist[n]) / norm(&hist[0])
}

#[test]
fn chapter_6_reproduces_the_comparison() {
    let t0 = std::time::Instant::now();
    let out = ch6::run(&RunOptions { quick: true }).expect("chapter 6 runs");
    println!("{}", out.markdown);
    println!("elapsed {:.1} s", t0.elapsed().as_secs_f64());
    for c in &out.checks {
        println!(
            "{} {}: {}",
            if c.passed { "ok  " } else { "FAIL" },
            c.name,
            c.detail
        );
    }
    assert!(out.passed(), "{}", out.checks_markdown());
    let s = &out.summary;
    // The tracking and clearance verdicts follow from the reported numbers;
    // the other claims hold.
    let e_rms = |road: &str, run: &str| num(s, &["runs", road, run, "e_rms_m"]);
    for c in &out.claims {
        let id = c.id.strip_prefix("ch6.").unwrap();
        let road = &id[..3];
        let want = if id.ends_with("_c1_tau40_tracks_better_than_c2_tau40") {
            e_rms(road, "c1_tau40") < e_rms(road, "c2_tau40")
        } else if id.ends_with("_c1_tau40_tracks_like_c2_tau0") {
            e_rms(road, "c1_tau40") <= 1.1 * e_rms(road, "c2_tau0")
        } else if id.ends_with("_c1_tau40_clears_the_cone") {
            let cl = |run: &str| num(s, &["runs", road, run, "cone_clearance_m"]);
            cl("c1_tau40") >= cl("c2_tau40") && cl("c1_tau40") >= cl("c2_tau0")
        } else {
            true
        };
        assert_eq!(c.reproduced, want, "{}: {}", c.id, c.numbers);
    }
    // Controller 2 at 40 ms oscillates with a residual steering amplitude
    // far above 1°, the stable runs far below it.
    for road in ["slc", "dlc"] {
        let a2 = |run: &str| {
            s["runs"][road][run]["delta_settle_peaks_rad"][1]
                .as_f64()
                .unwrap()
        };
        assert!(a2("c2_tau40") > 5f64.to_radians(), "{road}");
        assert!(a2("c1_tau40") < 0.1f64.to_radians() && a2("c2_tau0") < 0.1f64.to_radians());
    }
    // The γ₁ sweep starts at the chapter's Controller 2.
    let sweep = &s["diagnosis"]["gamma1_sweep"];
    assert_eq!(sweep[0]["gain"], s["design"]["c2"]["gain"]);

    // Comparative claims from the numbers.
    for road in ["slc", "dlc"] {
        assert!(flag(s, &["runs", road, "c1_tau40", "stable"]));
        assert!(flag(s, &["runs", road, "c1_tau40", "in_lane"]));
        assert!(!flag(s, &["runs", road, "c2_tau40", "stable"]));
        assert!(flag(s, &["runs", road, "c2_tau0", "stable"]));
        assert!(
            num(s, &["runs", road, "c1_tau40", "steer_rate_rms_radps"])
                < num(s, &["runs", road, "c2_tau40", "steer_rate_rms_radps"])
        );
        assert!(num(s, &["runs", road, "c1_tau40", "e_peak_m"]) < 1.75);
        let t1 = &s["tolerated_delay_s"][road]["c1"];
        let t2 = &s["tolerated_delay_s"][road]["c2"];
        assert!(t1[0].as_f64().unwrap() > 0.040 && t2[1].as_f64().unwrap() < 0.040);
    }
    // Certified numbers: the rigorous γ below the book LMI's γ; prototype ±15 %.
    let g_lmi = num(s, &["design", "c1", "gamma_lmi"]);
    let g_cert = num(s, &["design", "c1", "gamma_cert"]);
    assert!(
        g_cert <= g_lmi && (g_lmi / 24.3 - 1.0).abs() < 0.15,
        "{g_lmi} {g_cert}"
    );
    assert!(num(s, &["design", "c1", "delay_margin_min_s"]) > 0.0425);

    // Independent: the linear delayed loop with the reported gains.
    let k1 = gain(s, &["design", "c1", "gain"]);
    let k2 = gain(s, &["design", "c2", "gain"]);
    assert!(linear_delayed(k1, 0.040, 30.0) < 0.05);
    assert!(linear_delayed(k2, 0.040, 10.0) > 1.0);
    assert!(linear_delayed(k2, 0.0, 10.0) < 0.05);

    // Files: CSV with documented headers, figures.
    let csv = out
        .files
        .iter()
        .find(|f| f.name == "slc_c1_tau40.csv")
        .expect("trace CSV");
    assert!(String::from_utf8_lossy(&csv.bytes).starts_with("t_s,e_m,psi_rad"));
    assert!(out.files.iter().any(|f| f.name == "dlc_trajectory.png"));
}
