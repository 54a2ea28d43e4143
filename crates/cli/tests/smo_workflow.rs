//! The chapter-2 sliding-mode observer through the CLI: `design` →
//! `simulate` → `replay` → `report`, checked against independent truths:
//!
//! * the exact step of `replay` rebuilt from `lpvev-lpv` pieces (the
//!   library design re-made here from the same vehicle, its
//!   `SchedulingMap` weights, the constants of (2.16), the Padé `c2d_zoh`
//!   and the offline `n × n` implicit solve), driven by the same log rows,
//!   reproduces the replayed estimate (`lpvev-rt` inside the CLI) step for
//!   step — in both switching forms;
//! * every metric is recomputed from the CSV files with this file's own
//!   sampling and norms;
//! * the error paths exit 2 with the field named and write nothing.

mod common;

use std::path::Path;

use common::{example, json, lpvev, ok, s, scratch, stderr};
use lpvev_apps::ch2::design::{problem, DesignConfig};
use lpvev_lpv::synthesis::sliding_mode_observer::online::Switching;
use lpvev_lpv::synthesis::sliding_mode_observer::{sliding_mode_observer, SlidingModeDesign};
use serde_json::Value;

/// `lpvev replay LOG --design DESIGN --map MAP -o OUT [--quiet]`.
fn replay(log: &Path, design: &Path, map: &Path, out: &Path, quiet: bool) -> std::process::Output {
    let mut args = vec![
        "replay".to_string(),
        s(log),
        "--design".into(),
        s(design),
        "--map".into(),
        s(map),
        "-o".into(),
        s(out),
    ];
    if quiet {
        args.push("--quiet".into());
    }
    lpvev(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

/// The columns of a CSV file by name.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).expect("csv");
    let mut lines = text.lines();
    let head: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(String::from)
        .collect();
    let mut cols = vec![Vec::new(); head.len()];
    for l in lines {
        for (c, v) in cols.iter_mut().zip(l.split(',')) {
            c.push(v.parse::<f64>().expect("number"));
        }
    }
    (head, cols)
}

fn column<'a>(t: &'a (Vec<String>, Vec<Vec<f64>>), name: &str) -> &'a [f64] {
    let k =
        t.0.iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name}"));
    &t.1[k]
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("metric {key}: {v}"))
}

/// `(√Σ e², max |e|)` over the samples at `t₀ + 0.1 k`, `k ≥ 1` (the first
/// sample at or after each instant), written out here.
fn norms_01(t: &[f64], e: &[f64]) -> (f64, f64) {
    let (mut sum, mut max, mut next, mut k) = (0.0, 0.0f64, t[0], 0usize);
    for (ti, ei) in t.iter().zip(e) {
        if *ti >= next - 1e-9 {
            if k > 0 {
                sum += ei * ei;
                max = max.max(ei.abs());
            }
            k += 1;
            next = t[0] + 0.1 * k as f64;
        }
    }
    (sum.sqrt(), max)
}

fn rms(e: &[f64]) -> f64 {
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
}

fn close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol * (1.0 + want.abs()),
        "{what}: {got} vs {want}"
    );
}

/// The design of `examples/ch2_sliding_mode_observer.toml`, made here with
/// the library (the CLI's recipe: the vehicle's design model on
/// `[1, 10]` m/s, `kᵢ ∈ [0.9, 1.1]`).
fn library_design() -> SlidingModeDesign {
    let mut cfg = DesignConfig::for_vehicle(&lpvev_vehicle::presets::egv_ch2());
    cfg.v_range = (1.0, 10.0);
    cfg.k_range = (0.9, 1.1);
    sliding_mode_observer(&problem(&cfg, true).unwrap(), &cfg.options).unwrap()
}

/// The exact step of `replay` (`crates/cli/SPECS.md`, "Stepping, sample
/// rate and scheduling range") rebuilt from the library pieces, per row:
/// the library's weights (`SchedulingMap`), `L = F(α̂)⁻¹L̂(α̂)` (faer LU),
/// the zero-order hold of `(A − LC, [B₁ L])` by `lpvev-lpv`'s `c2d_zoh`
/// (Padé exponential, not the runtime's Taylor series), the switching gain
/// of (2.16) from the design's `P`, `B₂ⱼ`, `δ₂`, `ψ`, `ζ`, the
/// `n × n` implicit solve of the offline code and its dead-zone stop.
/// Returns `x̂(t_k)` per row.
fn offline_exact_replay(
    d: &SlidingModeDesign,
    switching: Switching,
    t: &[f64],
    vx: &[f64],
    delta: &[f64],
    r: &[f64],
) -> Vec<[f64; 2]> {
    use faer::linalg::solvers::Solve;
    use faer::Mat;
    let map = d.problem.sys.map();
    let (lo, hi) = map.speed_range().unwrap();
    let verts = d.problem.sys.vertices();
    let c = verts[0].c.clone();
    let w = d.p.partial_piv_lu().solve(c.transpose().to_owned());
    let blend = |ms: &[&Mat<f64>], alpha: &[f64]| -> Mat<f64> {
        let mut out = Mat::<f64>::zeros(ms[0].nrows(), ms[0].ncols());
        for (m, a) in ms.iter().zip(alpha) {
            out += faer::Scale(*a) * *m;
        }
        out
    };
    let mut x = [0.0f64, 0.0];
    let mut out = Vec::with_capacity(t.len());
    for i in 0..t.len() {
        out.push(x);
        if i + 1 == t.len() {
            break;
        }
        let h = t[i + 1] - t[i];
        let alpha = map.weights(&[vx[i].clamp(lo, hi)]).unwrap();
        let a = blend(&verts.iter().map(|v| &v.a).collect::<Vec<_>>(), &alpha);
        let b1 = blend(&verts.iter().map(|v| &v.b).collect::<Vec<_>>(), &alpha);
        let f = blend(&d.f.iter().collect::<Vec<_>>(), &alpha);
        let lh = blend(&d.l_hat.iter().collect::<Vec<_>>(), &alpha);
        let l = f.partial_piv_lu().solve(&lh);
        let m = &a - &l * &c;
        let rows2 = |k: &Mat<f64>| -> Vec<Vec<f64>> {
            (0..k.nrows())
                .map(|p| (0..k.ncols()).map(|q| k[(p, q)]).collect())
                .collect()
        };
        let bl: Vec<Vec<f64>> = (0..2).map(|p| vec![b1[(p, 0)], l[(p, 0)]]).collect();
        let sys = lpvev_lpv::lti::ss(&rows2(&m), &bl, &[[1.0, 0.0]], &[[0.0, 0.0]]).unwrap();
        let z = sys.c2d_zoh(h).unwrap();
        let free = Mat::from_fn(2, 1, |p, _| {
            z.a()[(p, 0)] * x[0]
                + z.a()[(p, 1)] * x[1]
                + z.b()[(p, 0)] * delta[i]
                + z.b()[(p, 1)] * r[i]
        });
        let ey = r[i] - (c[(0, 0)] * x[0] + c[(0, 1)] * x[1]);
        // κ = (c₁(α̂) + c₂(α̂) x̂ᵀx̂)/(2 e_yᵀe_y), c₁ⱼ = δ₂²/ψ₃ ‖P B₂ⱼ‖²,
        // c₂ⱼ = ψ₁(1 + ψ₄) ζⱼ² (2.16).
        let (mut c1, mut c2) = (0.0, 0.0);
        for (j, v) in verts.iter().enumerate() {
            let pb = &d.p * &v.e;
            if d.psi[2] > 0.0 {
                c1 += alpha[j] * d.delta2 * d.delta2 / d.psi[2] * pb.squared_norm_l2();
            }
            c2 += alpha[j] * d.psi[0] * (1.0 + d.psi4) * d.zeta[j] * d.zeta[j];
        }
        let cc = c1 + c2 * (x[0] * x[0] + x[1] * x[1]);
        let n2 = ey * ey;
        let kappa = match switching {
            Switching::DeadZone { eps_y } => {
                if n2.sqrt() > eps_y {
                    cc / (2.0 * n2)
                } else {
                    0.0
                }
            }
            Switching::BoundaryLayer { eps_y } => cc / (2.0 * n2.max(eps_y * eps_y)),
            Switching::Off => 0.0,
        };
        let next = if kappa > 0.0 {
            let hk = h * kappa;
            let ym = Mat::from_fn(1, 1, |_, _| r[i]);
            let lhs = Mat::<f64>::identity(2, 2) + faer::Scale(hk) * (&w * &c);
            let rhs = &free + faer::Scale(hk) * (&w * &ym);
            let implicit = lhs.partial_piv_lu().solve(&rhs);
            match switching {
                Switching::DeadZone { eps_y } => {
                    let e0 = r[i] - (&c * &free)[(0, 0)];
                    let e1 = r[i] - (&c * &implicit)[(0, 0)];
                    if e0 * e0 <= eps_y * eps_y {
                        free
                    } else if e1 * e1 >= eps_y * eps_y {
                        implicit
                    } else {
                        // e0 + θ(e1 − e0) = ±ε_y, the smallest θ ∈ [0, 1].
                        let dd = e1 - e0;
                        let (aa, bb, cc) = (dd * dd, e0 * dd, e0 * e0 - eps_y * eps_y);
                        let disc = (bb * bb - aa * cc).max(0.0);
                        let th = ((-bb - disc.sqrt()) / aa).clamp(0.0, 1.0);
                        &free + faer::Scale(th) * (&implicit - &free)
                    }
                }
                _ => implicit,
            }
        } else {
            free
        };
        x = [next[(0, 0)], next[(1, 0)]];
    }
    out
}

#[test]
fn design_simulate_replay_report_of_the_sliding_mode_observer() {
    let dir = scratch("smo");
    let design = dir.join("design.json");
    ok(&lpvev(&[
        "design",
        &example("ch2_sliding_mode_observer.toml"),
        "-o",
        &s(&design),
        "--quiet",
    ]));
    let d = json(&design);
    // The written gains are the library's design (same recipe, made twice).
    let lib = library_design();
    for (j, l) in lib.l_hat.iter().enumerate() {
        for i in 0..2 {
            close(d["gains"][j][i][0].as_f64().unwrap(), l[(i, 0)], 1e-9, "L̂ⱼ");
        }
    }
    assert_eq!(d["details"]["switching"], "dead_zone");

    // simulate: metrics recomputed from trace.csv.
    let run = dir.join("run");
    ok(&lpvev(&[
        "simulate",
        &example("scenario_ch2.toml"),
        "--design",
        &s(&design),
        "-o",
        &s(&run),
        "--quiet",
    ]));
    let m = json(&run.join("metrics.json"));
    let tr = csv(&run.join("trace.csv"));
    let t = column(&tr, "t_s");
    let beta = column(&tr, "beta_rad");
    let bh = column(&tr, "beta_hat_rad");
    let eb: Vec<f64> = beta.iter().zip(bh).map(|(a, b)| a - b).collect();
    close(
        num(&m, "beta_error_rms_rad"),
        rms(&eb),
        1e-12,
        "β error RMS",
    );
    let eg: Vec<f64> = column(&tr, "beta_meas_rad")
        .iter()
        .zip(bh)
        .map(|(a, b)| a - b)
        .collect();
    let (n2, ninf) = norms_01(t, &eg);
    close(num(&m, "beta_error_norm2_rad"), n2, 1e-12, "‖e_β‖₂ (GPS)");
    close(
        num(&m, "beta_error_norm_inf_rad"),
        ninf,
        1e-12,
        "‖e_β‖∞ (GPS)",
    );
    let (n2, ninf) = norms_01(t, &eb);
    close(
        num(&m, "beta_error_norm2_true_rad"),
        n2,
        1e-12,
        "‖e_β‖₂ (true)",
    );
    close(
        num(&m, "beta_error_norm_inf_true_rad"),
        ninf,
        1e-12,
        "‖e_β‖∞ (true)",
    );
    let ey: Vec<f64> = column(&tr, "r_meas_radps")
        .iter()
        .zip(column(&tr, "r_hat_radps"))
        .map(|(a, b)| a - b)
        .collect();
    close(
        num(&m, "yaw_error_rms_radps"),
        rms(&ey),
        1e-12,
        "yaw error RMS",
    );
    let kappa = column(&tr, "kappa_1ps");
    let active = kappa.iter().filter(|&&k| k > 0.0).count();
    close(
        num(&m, "switching_active_fraction"),
        active as f64 / kappa.len() as f64,
        1e-12,
        "switching share",
    );
    // Both sides of the dead zone occur, and κ > 0 only outside it (the
    // logged innovation is that of the logged step).
    assert!(
        active > 0 && active < kappa.len(),
        "{active} of {}",
        kappa.len()
    );
    let nu = column(&tr, "innovation_radps");
    for (k, n) in kappa.iter().zip(nu) {
        assert_eq!(*k > 0.0, n.abs() > 0.01, "κ {k} at innovation {n}");
    }
    assert_eq!(num(&m, "rt_errors"), 0.0);
    // It estimates: the error is a fraction of the sideslip itself (a
    // zero estimate has error RMS = β RMS), and r̂ follows the gyro.
    assert!(
        num(&m, "beta_error_rms_rad") < 0.25 * num(&m, "beta_rms_rad"),
        "{m}"
    );
    assert!(rms(&ey) < 0.05 * rms(column(&tr, "r_meas_radps")), "{m}");

    // replay of the simulated log (10 ms rows, one exact step per row; the
    // step-for-step comparison is in
    // `both_switching_forms_replay_as_the_offline_observer`).
    let rp = dir.join("replay");
    ok(&replay(
        &run.join("trace.csv"),
        &design,
        Path::new(&example("replay_columns_ch2.toml")),
        &rp,
        true,
    ));
    let r = csv(&rp.join("replay.csv"));
    let bx = column(&r, "beta_hat_rad");
    let eb_replay: Vec<f64> = beta.iter().zip(bx).map(|(a, b)| a - b).collect();
    assert!(
        rms(&eb_replay) < 0.25 * rms(beta),
        "replayed β̂ error {} vs β RMS {}",
        rms(&eb_replay),
        rms(beta)
    );
    let rm = json(&rp.join("metrics.json"));
    let eref: Vec<f64> = column(&r, "beta_ref_rad")
        .iter()
        .zip(bx)
        .map(|(a, b)| a - b)
        .collect();
    let (n2, ninf) = norms_01(column(&r, "t_s"), &eref);
    // The map's reference is the GPS sideslip.
    assert_eq!(column(&r, "beta_ref_rad"), column(&tr, "beta_meas_rad"));
    close(num(&rm, "beta_error_norm2_rad"), n2, 1e-12, "replay ‖e_β‖₂");
    close(
        num(&rm, "beta_error_norm_inf_rad"),
        ninf,
        1e-12,
        "replay ‖e_β‖∞",
    );
    let kr = column(&r, "kappa_1ps");
    assert!(kr.iter().any(|&k| k > 0.0) && kr.contains(&0.0));

    // campaign: the case with the scenario's own μ, mass and seed is the
    // simulate run above, metric for metric; the others differ.
    let camp = dir.join("campaign");
    ok(&lpvev(&[
        "campaign",
        &example("campaign_ch2.toml"),
        "--design",
        &s(&design),
        "-o",
        &s(&camp),
        "--quiet",
    ]));
    let lines: Vec<Value> = std::fs::read_to_string(camp.join("results.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 12);
    let own = lines
        .iter()
        .find(|l| l["mu"] == 1.0 && l["mass_scale"] == 1.0 && l["seed"] == 1)
        .expect("the scenario's own case");
    assert_eq!(own["metrics"], m, "campaign case vs simulate");
    for l in &lines {
        assert!(l.get("error").is_none(), "{l}");
        if l["case"] != own["case"] {
            assert_ne!(l["metrics"], m, "case {}", l["case"]);
        }
    }
    let sum = json(&camp.join("summary.json"));
    let worst = lines
        .iter()
        .map(|l| num(&l["metrics"], "beta_error_norm2_true_rad"))
        .fold(0.0f64, f64::max);
    assert_eq!(num(&sum, "max"), worst);

    // report of both folders.
    for folder in [&run, &rp] {
        ok(&lpvev(&["report", &s(folder), "--quiet"]));
        let html = std::fs::read_to_string(folder.join("report.html")).expect("report");
        assert!(
            html.contains("Theorem 2.1") && html.contains("<svg"),
            "report of {folder:?}"
        );
    }
}

#[test]
fn a_state_feedback_runs_on_the_sliding_mode_estimate() {
    // M_z = sat(K(vx) x̂) with x̂ from the chapter-2 observer: the logged
    // command is recomputed from the logged estimate with the written
    // gains and lpvev-lpv's weights of the design's map (the chord
    // polytope), and the loop keeps the yaw rate below the uncontrolled
    // car's.
    let dir = scratch("smo-fb");
    let (fb, smo) = (dir.join("feedback.json"), dir.join("smo.json"));
    for (spec, out) in [
        ("ch1_state_feedback.toml", &fb),
        ("ch2_sliding_mode_observer.toml", &smo),
    ] {
        ok(&lpvev(&[
            "design",
            &example(spec),
            "-o",
            &s(out),
            "--quiet",
        ]));
    }
    let run = dir.join("run");
    ok(&lpvev(&[
        "simulate",
        &example("scenario_ch2.toml"),
        "--design",
        &s(&fb),
        "--observer",
        &s(&smo),
        "-o",
        &s(&run),
        "--quiet",
    ]));
    let m = json(&run.join("metrics.json"));
    let tr = csv(&run.join("trace.csv"));
    assert_eq!(num(&m, "rt_errors"), 0.0);
    assert!(
        num(&m, "beta_error_rms_rad") < 0.5 * num(&m, "beta_rms_rad"),
        "{m}"
    );
    assert!(
        num(&m, "max_abs_r_radps") < num(&m, "uncontrolled_max_abs_r_radps"),
        "{m}"
    );
    let d = json(&fb);
    assert_eq!(d["scheduling"]["polytope"], "chord");
    let (lo, hi) = (
        num(&d["scheduling"], "v_min_mps"),
        num(&d["scheduling"], "v_max_mps"),
    );
    let map = lpvev_lpv::SchedulingMap::InverseSpeedTriangle {
        v_min: lo,
        v_max: hi,
    };
    let gains = d["gains"].as_array().unwrap();
    let p = lpvev_vehicle::presets::egv_ch2();
    let limit = p.motor.t_max * (p.tf + p.tr) / p.re;
    let (vx, bh, rh, mz) = (
        column(&tr, "vx_wheel_mps"),
        column(&tr, "beta_hat_rad"),
        column(&tr, "r_hat_radps"),
        column(&tr, "mz_cmd_nm"),
    );
    let mut worst = 0.0f64;
    for k in 0..vx.len() {
        let eta = map.weights(&[vx[k].clamp(lo, hi)]).unwrap();
        let u: f64 = eta
            .iter()
            .zip(gains)
            .map(|(e, g)| {
                e * (g[0][0].as_f64().unwrap() * bh[k] + g[0][1].as_f64().unwrap() * rh[k])
            })
            .sum();
        worst = worst.max((u.clamp(-limit, limit) - mz[k]).abs());
    }
    assert!(worst < 1e-9 * limit, "M_z vs sat(K(vx) x̂): {worst:e} N·m");
}

/// The column map of the synthetic logs (`t, v, r, d` in SI units).
const MAP: &str = "[time]\ncolumn = \"t\"\nunit = \"s\"\n[yaw_rate]\ncolumn = \"r\"\nunit = \"rad/s\"\n\
                   [speed]\ncolumn = \"v\"\nunit = \"m/s\"\n[steering]\ncolumn = \"d\"\nunit = \"rad\"\n";

/// A synthetic log with rows every `dt` s: speed through and beyond the
/// design range, steering sine, a yaw rate with a deterministic wobble and
/// pseudo-random gyro-like noise of amplitude `noise` (so that `y` changes
/// every row).  Returns the CSV text and the columns.
#[allow(clippy::type_complexity)]
fn synthetic_log(dt: f64, n: usize, noise: f64) -> (String, [Vec<f64>; 4]) {
    let mut text = String::from("t,v,r,d\n");
    let mut c: [Vec<f64>; 4] = Default::default();
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    for k in 0..n {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        let u = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
        let tk = dt * k as f64;
        let vk = 6.0 + 5.5 * (0.05 * tk).sin();
        let dk = 0.05 * (0.7 * tk).sin();
        let rk = 0.3 * (0.7 * tk - 0.4).sin() + 0.02 * (13.0 * tk).sin() + noise * u;
        text.push_str(&format!("{tk},{vk},{rk},{dk}\n"));
        for (col, x) in c.iter_mut().zip([tk, vk, rk, dk]) {
            col.push(x);
        }
    }
    (text, c)
}

#[test]
fn both_switching_forms_replay_as_the_offline_observer() {
    let dir = scratch("smo-forms");
    std::fs::write(dir.join("map.toml"), MAP).unwrap();
    let lib = library_design();
    // Dead zone: 1 ms rows with noise, so `y` changes at every step.  (With
    // inputs held over several steps the estimate stops *on* the boundary
    // ‖e_y‖ = ε_y and the next step's dead-zone test is a tie that rounding
    // decides: two correct implementations then differ by O(h ė_y).)
    // Boundary layer: 20 ms rows, inputs held over 20 steps.
    let eps_bl = 0.5f64.to_radians();
    for (form, extra, dt, rows, noise, switching, tol) in [
        (
            "dead_zone",
            "",
            1e-3,
            20_000,
            0.03,
            Switching::DeadZone { eps_y: 0.01 },
            1e-9,
        ),
        (
            "boundary_layer",
            "switching = \"boundary_layer\"\neps_y = \"0.5 deg/s\"",
            0.02,
            1500,
            0.0,
            Switching::BoundaryLayer { eps_y: eps_bl },
            // The offline n × n implicit solve rounds like ε·hκ (module
            // doc of lpvev_rt::sliding_mode).
            1e-8,
        ),
    ] {
        let spec = std::fs::read_to_string(example("ch2_sliding_mode_observer.toml"))
            .unwrap()
            .replace("k_max = 1.1", &format!("k_max = 1.1\n{extra}"));
        std::fs::write(dir.join("spec.toml"), spec).unwrap();
        let design = dir.join(format!("{form}.json"));
        ok(&lpvev(&[
            "design",
            &s(&dir.join("spec.toml")),
            "-o",
            &s(&design),
            "--quiet",
        ]));
        let d = json(&design);
        assert_eq!(d["details"]["switching"], form);
        if form == "boundary_layer" {
            close(num(&d["details"], "eps_y_radps"), eps_bl, 1e-15, "ε_y");
        }
        let (text, [t, v, r, dl]) = synthetic_log(dt, rows, noise);
        std::fs::write(dir.join("log.csv"), text).unwrap();
        let rp = dir.join(format!("replay_{form}"));
        ok(&replay(
            &dir.join("log.csv"),
            &design,
            &dir.join("map.toml"),
            &rp,
            true,
        ));
        let got = csv(&rp.join("replay.csv"));
        let want = offline_exact_replay(&lib, switching, &t, &v, &dl, &r);
        let (bx, rx) = (column(&got, "beta_hat_rad"), column(&got, "r_hat_radps"));
        let mut worst = 0.0f64;
        for (k, w) in want.iter().enumerate() {
            worst = worst.max((bx[k] - w[0]).abs()).max((rx[k] - w[1]).abs());
        }
        eprintln!("{form}: replay vs the exact step rebuilt offline: {worst:e}");
        assert!(
            worst < tol,
            "{form}: replay vs the exact step rebuilt offline: {worst:e}"
        );
        let kappa = &column(&got, "kappa_1ps")[..rows - 1];
        if form == "dead_zone" {
            // Both sides of the dead zone occur.
            assert!(kappa.iter().any(|&k| k > 0.0) && kappa.contains(&0.0));
        } else {
            // In the boundary layer κ never switches off.
            assert!(kappa.iter().all(|&k| k > 0.0));
        }
    }
}

#[test]
fn bad_sliding_mode_inputs_exit_2_naming_the_field_and_write_nothing() {
    let dir = scratch("smo-bad");
    // Recipe options.
    for (extra, field) in [
        ("eps_y = \"-1 rad/s\"", "recipe.eps_y"),
        ("eps_y = \"1 m/s\"", "recipe.eps_y"),
        ("switching = \"sometimes\"", "sometimes"),
    ] {
        let spec = std::fs::read_to_string(example("ch2_sliding_mode_observer.toml"))
            .unwrap()
            .replace("k_max = 1.1", &format!("k_max = 1.1\n{extra}"));
        let path = dir.join("spec.toml");
        std::fs::write(&path, spec).unwrap();
        let out = dir.join("never.json");
        let o = lpvev(&["design", &s(&path), "-o", &s(&out), "--quiet"]);
        assert_eq!(o.status.code(), Some(2), "{extra}: {}", stderr(&o));
        assert!(stderr(&o).contains(field), "{extra}: {}", stderr(&o));
        assert!(!out.exists());
    }
    // A corrupted design file in simulate and replay.
    let design = dir.join("design.json");
    ok(&lpvev(&[
        "design",
        &example("ch2_sliding_mode_observer.toml"),
        "-o",
        &s(&design),
        "--quiet",
    ]));
    let mut d = json(&design);
    d["details"]["c2"][1] = serde_json::json!(-1.0);
    let bad = dir.join("bad.json");
    std::fs::write(&bad, serde_json::to_string(&d).unwrap()).unwrap();
    let run = dir.join("run");
    let o = lpvev(&[
        "simulate",
        &example("scenario_ch2.toml"),
        "--design",
        &s(&bad),
        "-o",
        &s(&run),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("details.c2"), "{}", stderr(&o));
    assert!(!run.exists());
    // A column map without the steering angle the observer needs, and a
    // non-numeric row (named by its line): exit 2, no run folder.
    let rp = dir.join("replay");
    for (log, map, expected) in [
        (
            "t,v,r\n0,5,0\n0.01,5,0\n",
            &MAP[..MAP.find("[steering]").unwrap()],
            "[steering]",
        ),
        ("t,v,r,d\n0,5,0,0\n0.01,5,x,0\n0.02,5,0,0\n", MAP, "line 3"),
    ] {
        std::fs::write(dir.join("log.csv"), log).unwrap();
        std::fs::write(dir.join("map.toml"), map).unwrap();
        let o = replay(
            &dir.join("log.csv"),
            &design,
            &dir.join("map.toml"),
            &rp,
            false,
        );
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{}", stderr(&o));
        assert!(!rp.exists());
    }
}
