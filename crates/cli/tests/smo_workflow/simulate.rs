//! The sliding-mode observer through design, simulate, replay, campaign
//! and report, judged against the library's design and the trace; a state
//! feedback on its estimate.

use super::*;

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
    assert_eq!(d["switching"], "dead_zone");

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
    smo_metrics_are_those_of_the_trace(&run);
    let rp = smo_replay_of_the_simulated_log(&dir, &design, &run);
    smo_campaign_case_is_the_simulate_run(&dir, &design, &run);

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

/// The simulate run's metrics are those recomputed from its trace.csv;
/// the switching is active part of the time, outside the dead zone only.
fn smo_metrics_are_those_of_the_trace(run: &Path) {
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
}

/// Replay of the simulated log estimates the true sideslip; its metrics
/// are those of its replay.csv (returns the replay folder).
fn smo_replay_of_the_simulated_log(dir: &Path, design: &Path, run: &Path) -> std::path::PathBuf {
    let tr = csv(&run.join("trace.csv"));
    let beta = column(&tr, "beta_rad");
    // replay of the simulated log (10 ms rows, one exact step per row; the
    // step-for-step comparison is in
    // `both_switching_forms_replay_as_the_offline_observer`).
    let rp = dir.join("replay");
    ok(&replay(
        &run.join("trace.csv"),
        design,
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
    rp
}

/// The campaign case with the scenario's own μ, mass and seed is the
/// simulate run, metric for metric; the others differ.
fn smo_campaign_case_is_the_simulate_run(dir: &Path, design: &Path, run: &Path) {
    let m = json(&run.join("metrics.json"));
    // campaign: the case with the scenario's own μ, mass and seed is the
    // simulate run above, metric for metric; the others differ.
    let camp = dir.join("campaign");
    ok(&lpvev(&[
        "campaign",
        &example("campaign_ch2.toml"),
        "--design",
        &s(design),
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
