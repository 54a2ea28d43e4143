//! Chapter 3 end to end (quick mode): identification, Corollary 3.1 over
//! the bands, independent frequency sweeps and the estimation runs.  The
//! comparative claims are re-asserted from the summary numbers, and the
//! reported gains are checked independently: the frozen error systems are
//! rebuilt here from the summary's model and gains, and their band peaks
//! (Bruinsma–Steinbuch on the band) compared with γ* and, for the tight
//! synthesis, with the stated factor of docs/theory/ch3.md#tight-checks.

use faer::Mat;
use lpvev_apps::{ch3, RunOptions};
use lpvev_lpv::StateSpace;
use serde_json::Value;
use std::f64::consts::PI;

fn num(v: &Value, path: &[&str]) -> f64 {
    let mut x = v;
    for p in path {
        x = &x[*p];
    }
    x.as_f64()
        .unwrap_or_else(|| panic!("summary key {path:?} is not a number: {x}"))
}

#[test]
fn chapter_3_runs_and_its_claims_hold() {
    let out = ch3::run(&RunOptions { quick: true }).expect("chapter 3 run");
    for c in &out.checks {
        eprintln!(
            "{} {}: {}",
            if c.passed { "pass" } else { "FAIL" },
            c.name,
            c.detail
        );
    }
    for c in &out.claims {
        eprintln!(
            "{} {}: {}",
            lpvev_apps::claim_verdict(c.reproduced),
            c.id,
            c.numbers
        );
    }
    // Every check holds, and every claim but the validation fit of the
    // book's model on the roll/pitch plant (docs/theory/ch3.md#results).
    for c in &out.checks {
        assert!(c.passed, "{}: {}", c.name, c.detail);
    }
    let s = &out.summary;
    for c in &out.claims {
        if c.id.starts_with("ch3.observer_beats_open_loop_") {
            continue;
        }
        assert!(
            c.reproduced || c.id == "ch3.validation_fit",
            "{}: {}",
            c.id,
            c.numbers
        );
    }
    identification_against_the_reference(s);
    let gamma = table_3_2_is_ordered(s);
    let peak = rebuilt_band_peak(s, &s["design"]["gains"]);
    assert!(peak <= gamma, "rebuilt band peak {peak} > γ* {gamma}");
    // The reported true peak is the rebuilt one (the grids share the
    // corner vx = 10, N = −1 where it lies) and the ratio is γ* over it.
    let t = &s["design"]["tightness"];
    let true_peak = num(t, &["true_peak"]);
    assert!(peak <= true_peak * (1.0 + 1e-9) && peak >= true_peak * (1.0 - 1e-3));
    let ratio = num(s, &["design", "gamma_over_true_peak"]);
    assert!((ratio - gamma / true_peak).abs() < 1e-9 * ratio);
    // The tight synthesis: certified above its rebuilt peak, within twice it.
    let tight = num(s, &["tight", "gamma"]);
    let tight_peak = rebuilt_band_peak(s, &s["tight"]["gains"]);
    assert!(tight_peak <= tight * (1.0 + 1e-6), "{tight_peak} > {tight}");
    assert!(tight / tight_peak <= 2.0, "{tight} / {tight_peak}");
    assert!(tight < gamma);

    // Estimation: the claim that the observer beats the open-loop model is
    // decided by the numbers it reports, on the same log.
    for test in ["random_steer", "slalom"] {
        for (suffix, obs, open) in [
            ("", "observer", "open_loop"),
            (
                "_wheel_speed_vx",
                "observer_wheel_speeds",
                "open_loop_wheel_speeds",
            ),
        ] {
            let e = num(s, &["estimation", test, obs, "rms_rad"]);
            let e0 = num(s, &["estimation", test, open, "rms_rad"]);
            let id = format!("ch3.observer_beats_open_loop_{test}{suffix}");
            let c = out.claims.iter().find(|c| c.id == id).expect(&id);
            assert_eq!(c.reproduced, e < e0, "{id}: {e} vs {e0}");
        }
    }
    assert!(out.files.iter().any(|f| f.name == "fig_poles.png"));
    assert!(out.markdown.contains("Table 3.2"));
}

fn identification_against_the_reference(s: &Value) {
    // The reference: twice the slope of the simulator's lateral tyre force
    // at zero slip and static load (central difference, load-sensitive K_y)
    // and the preset's I_z, recomputed here.
    let p = lpvev_vehicle::params::presets::egv_ch2_rp();
    let h = 1e-6;
    let slope = |t: &lpvev_vehicle::tyre::TyreParams, fz: f64| {
        (t.fy_pure(h, fz, t.mu_ref) - t.fy_pure(-h, fz, t.mu_ref)) / h
    };
    let truth = [
        ("cf", slope(&p.tyre_front, p.fz_static_front())),
        ("cr", slope(&p.tyre_rear, p.fz_static_rear())),
        ("iz", p.iz),
    ];
    for (k, want) in truth {
        let reference = num(s, &["truth", k]);
        assert!((reference / want - 1.0).abs() < 1e-6, "{k}");
        let got = num(s, &["identification", k]);
        let err = num(s, &["identification", &format!("{k}_error_pct")]);
        assert!((err - 100.0 * (got / reference - 1.0)).abs() < 1e-9, "{k}");
        // The finding: the book's model (3.2) underestimates every
        // parameter on the measured log, less so on noise-free measurements.
        let clean = num(
            s,
            &["identification", "noise_free", &format!("{k}_error_pct")],
        );
        assert!(
            err < 0.0 && clean < 0.0 && clean > err,
            "{k}: {err} {clean}"
        );
    }
    // The optimiser's job: the optimum is no worse than the reference values.
    assert!(num(s, &["identification", "cost"]) <= num(s, &["identification", "cost_at_truth"]));
    // The planar plant is identified alongside, against its own reference.
    let q = lpvev_vehicle::params::presets::egv_ch2();
    assert!(
        (num(s, &["planar", "truth", "cf"]) / slope(&q.tyre_front, q.fz_static_front()) - 1.0)
            .abs()
            < 1e-6
    );
    // Second log: the identified model predicts the yaw rate.
    assert!(num(s, &["validation", "fit_r"]) > 0.8);
}

/// Asserts the orderings of Table 3.2 and the sweep; returns the γ* of
/// the `[0, 0.8π]` as-printed design.
fn table_3_2_is_ordered(s: &Value) -> f64 {
    // Table 3.2: non-decreasing with the band; decoupled never above as printed.
    let printed: Vec<f64> = ["w0_1", "w1", "w0_8pi", "w10"]
        .iter()
        .map(|k| num(s, &["gamma", "as_printed", k]))
        .collect();
    let decoupled: Vec<f64> = ["w0_1", "w1", "w0_8pi", "w10", "w100"]
        .iter()
        .map(|k| num(s, &["gamma", "decoupled", k]))
        .collect();
    assert!(
        printed.windows(2).all(|w| w[1] >= w[0] * (1.0 - 1e-6)),
        "{printed:?}"
    );
    assert!(
        decoupled.windows(2).all(|w| w[1] >= w[0] * (1.0 - 1e-6)),
        "{decoupled:?}"
    );
    for k in 0..4 {
        assert!(decoupled[k] <= printed[k] * (1.0 + 1e-5));
    }
    // The decoupled family's entire row is its ϖ → ∞ member: at least every
    // band (docs/theory/ch3.md#entire-limit).
    let entire = num(s, &["gamma", "decoupled", "entire"]);
    assert!(
        decoupled.iter().all(|g| *g <= entire * (1.0 + 1e-6)),
        "{decoupled:?} vs {entire}"
    );
    printed[2]
}

/// The largest band peak over `|ω| ≤ 0.8π` of the frozen error systems
/// rebuilt from the summary's model and the vertex gains `gains`, on 12
/// speeds × N ∈ {−1, 0, 1}; every pole must lie in the disk.
fn rebuilt_band_peak(s: &Value, gains: &Value) -> f64 {
    // Independent: rebuild the frozen error systems from the summary.
    let m = &s["model"];
    let (cf, cr, dcf, dcr, iz) = (
        num(m, &["cf"]),
        num(m, &["cr"]),
        num(m, &["dcf"]),
        num(m, &["dcr"]),
        num(m, &["iz"]),
    );
    let (mass, lf, lr) = (880.0, 1.082, 0.808);
    let gains: Vec<[f64; 2]> = gains
        .as_array()
        .expect("gains")
        .iter()
        .map(|g| [g[0].as_f64().unwrap(), g[1].as_f64().unwrap()])
        .collect();
    let ab = |vx: f64, cf: f64, cr: f64| {
        let k = lr * cr - lf * cf;
        (
            [
                [-(cf + cr) / (mass * vx), k / (mass * vx * vx) - 1.0],
                [k / iz, -(lf * lf * cf + lr * lr * cr) / (iz * vx)],
            ],
            [cf / (mass * vx), lf * cf / iz],
        )
    };
    let mut worst: f64 = 0.0;
    for i in 0..12 {
        let vx = 1.0 + 9.0 * i as f64 / 11.0;
        // Triangle weights in s = (1/vx − 1/10)/(1 − 1/10).
        let t = (1.0 / vx - 0.1) / 0.9;
        let w = [(1.0 - t) * (1.0 - t), 2.0 * t * (1.0 - t), t * t];
        let l = [0, 1].map(|r| (0..3).map(|j| w[j] * gains[j][r]).sum::<f64>());
        for n in [-1.0, 0.0, 1.0] {
            let (a0, b0) = ab(vx, cf, cr);
            let (a1, b1) = ab(vx, cf + n * dcf, cr + n * dcr);
            let a = Mat::from_fn(4, 4, |r, c| match (r < 2, c < 2) {
                (true, true) => a0[r][c] - if c == 1 { l[r] } else { 0.0 },
                (true, false) => a1[r][c - 2] - a0[r][c - 2],
                (false, true) => 0.0,
                (false, false) => a1[r - 2][c - 2],
            });
            let b = Mat::from_fn(4, 1, |r, _| if r < 2 { b1[r] - b0[r] } else { b1[r - 2] });
            let c = Mat::from_fn(1, 4, |_, j| if j == 0 { 1.0 } else { 0.0 });
            let g = StateSpace::new(a, b, c, Mat::zeros(1, 1)).unwrap();
            for z in g.poles().unwrap() {
                assert!(
                    (z.re + 500.0).hypot(z.im) < 500.0,
                    "pole {z} outside the disk at vx = {vx}"
                );
            }
            worst = worst.max(g.hinf_norm_band(0.0, 0.8 * PI).unwrap());
        }
    }
    worst
}
