//! The tabulate step: the chapter's markdown (identification table,
//! Table 3.2, vertex gains, estimation table, figure links, checks) and its
//! `summary.json` value under the keys of the module documentation.

use std::f64::consts::PI;

use serde_json::{json, Value};

use super::bands::{fmt_gamma, DECOUPLED_BANDS, GAMMA_TOLERANCE, PRINTED_BANDS};
use super::{Results, DISK};
use crate::ch3::egv::LAMBDA;

/// The summary key of a band upper bound (`w0_1`, `w1`, `w0_8pi`, …).
fn key(omega: f64) -> String {
    if (omega - 0.8 * PI).abs() < 1e-12 {
        "w0_8pi".into()
    } else if omega == 0.1 {
        "w0_1".into()
    } else {
        format!("w{}", omega)
    }
}

/// The markdown body before the figure links.
pub(super) fn markdown(r: &Results) -> String {
    let mut md = String::new();
    md.push_str("## Chapter 3 — finite-frequency H∞ sideslip observer\n\n");
    md.push_str(&identification_markdown(r));
    md.push_str(&table_3_2_markdown(r));
    md.push_str(&gains_markdown(r));
    md.push_str(&estimation_markdown(r));
    md
}

fn identification_markdown(r: &Results) -> String {
    let mut md = String::new();
    md.push_str("### Identification (book model (3.2), cost (3.3), Nelder–Mead on log θ)\n\n");
    md.push_str(&identification_table(
        &r.fit,
        "egv_ch2_rp, roll/pitch plant: the design model",
    ));
    md.push_str(&identification_table(
        &r.planar,
        "egv_ch2, planar plant: for comparison",
    ));
    let fit = &r.fit;
    let (fit_id, fit_val, fit_val_true_beta) = (fit.fit_id, fit.fit_val, fit.fit_val_true_beta);
    md.push_str(&format!(
        "Reference (\"true\") values: `I_z` of the preset and the axle stiffness `2 K_y(F_z0)`, the slope of the simulator's tyre \
         force at zero slip at the static axle load and reference friction (checked by a finite difference of the force), with the \
         load-sensitive `K_y(F_z)` on the roll/pitch plant — the linearisation the book's model (3.2) stands for. The design model \
         is the book's model (3.2) alone, fitted on the measurements as they come (GPS sideslip at 10 Hz with 50 ms latency, \
         unfiltered gyro). Its error against the reference is structural: the simulator's tyres lag the slip (relaxation length \
         σ_α = 0.3 m, σ/v = 30–75 ms), its aligning moments act on the yaw balance (pneumatic trail a/3 = 23 mm) and the GPS path \
         delays the measured sideslip; on the roll/pitch plant also the roll of the sprung mass, the lateral load transfer through \
         the concave `K_y(F_z)` and the pitch. The noise-free column shows what is left without the sensor noise. The last column \
         is a diagnostic only (not designed on): the same cost with the relaxation, trail, GPS path and a gyro bias put into the \
         model output. Excitation: random steering to 1.5 Hz, 0.02 rad RMS, 4–10 m/s, 300 s (noise-free: 120 s). \
         Roll/pitch plant, fit on the identification log: β {:.3}, ω {:.3}; on the second (validation) log: β {:.3}, ω {:.3}, \
         true β {:.3}; cost (3.3) {:.4} / {:.4} rad·s, at the reference values {:.4} rad·s.\n\n",
        fit_id.0, fit_id.1, fit_val.0, fit_val.1, fit_val_true_beta, fit.id.cost, fit.val_cost, fit.cost_at_truth
    ));
    md
}

/// One identification table: reference, book model with default and with
/// noise-free sensors, the diagnostic with the simulator's internals.
fn identification_table(fit: &super::model_fit::ModelFit, title: &str) -> String {
    let (id, idi, idc) = (&fit.id, &fit.id_internals, &fit.clean);
    let (e, ei, ec) = (fit.errors(id), fit.errors(idi), fit.errors(idc));
    let mut md = format!(
        "**{title}**\n\n| parameter | reference (simulator) | book model (3.2), default sensors | error | same, noise-free sensors | error | diagnostic: with the simulator's internals | error |\n|---|---|---|---|---|---|---|---|\n"
    );
    for (name, truth, v, ve, c, ce, i, ie) in [
        (
            "c_f [N/rad]",
            fit.truth.cf,
            id.cf,
            e.0,
            idc.cf,
            ec.0,
            idi.cf,
            ei.0,
        ),
        (
            "c_r [N/rad]",
            fit.truth.cr,
            id.cr,
            e.1,
            idc.cr,
            ec.1,
            idi.cr,
            ei.1,
        ),
        (
            "I_z [kg·m²]",
            fit.truth.iz,
            id.iz,
            e.2,
            idc.iz,
            ec.2,
            idi.iz,
            ei.2,
        ),
    ] {
        md.push_str(&format!(
            "| {name} | {truth:.1} | {v:.1} | {ve:+.2} % | {c:.1} | {ce:+.2} % | {i:.1} | {ie:+.2} % |\n"
        ));
    }
    md.push('\n');
    md
}

fn table_3_2_markdown(r: &Results) -> String {
    let b = &r.bands;
    let (printed, decoupled, entire) = (&b.printed, &b.decoupled, &b.entire);
    let omega_max = b
        .printed_omega_max
        .map_or("below 10".to_string(), |(lo, hi)| {
            format!("between {lo:.2} and {hi:.2}")
        });
    let mut md = String::new();
    md.push_str("### Table 3.2 — γ* against the band\n\n| band [rad/s] | [0, 0.1] | [0, 1] | [0, 0.8π] | [0, 10] | [0, 100] | entire |\n|---|---|---|---|---|---|---|\n");
    md.push_str(&format!(
        "| Theorem 3.2 as printed | {} | {} | {} | {} | infeasible¹ | not defined¹ |\n",
        fmt_gamma(printed[0]),
        fmt_gamma(printed[1]),
        fmt_gamma(printed[2]),
        fmt_gamma(printed[3])
    ));
    md.push_str(&format!(
        "| decoupled multiplier (entire: the family's ϖ → ∞ member) | {} | {} | {} | {} | {} | {:.4} |\n",
        fmt_gamma(decoupled[0]),
        fmt_gamma(decoupled[1]),
        fmt_gamma(decoupled[2]),
        fmt_gamma(decoupled[3]),
        fmt_gamma(decoupled[4]),
        entire.gamma
    ));
    md.push_str(&format!(
        "| bounded-real, block-diagonal (not a member of either family) | — | — | — | — | — | {:.4} |\n",
        b.block_diagonal.gamma
    ));
    md.push_str("| book | 1.6056 | 1.6974 | 1.7261 | 2.1532 | — | 2.9719 |\n\n");
    md.push_str(&format!(
        "Every row of a family is the same LMI (disk and uncertainty included) with only ϖ changed; the decoupled family's \
         entire-range member is its ϖ → ∞ limit (the Finsler-form bounded-real LMI with the slack D = Dᵀ = P tied to Q₁), \
         and its band LMIs carry a strict margin that does not scale with ϖ (docs/theory/ch3.md#entire-limit, #margin). \
         γ* is then non-decreasing with the band and every band is below the entire row (checked, relative tolerance {GAMMA_TOLERANCE:e}). \
         ¹ The as-printed family forces Re λ(Āᵢ − LᵢC) < −ϖ²/2 while the disk keeps Re λ > −(k + r), so it is infeasible for \
         ϖ ≥ √(2(k + r)) = {:.2} rad/s and has no ϖ → ∞ limit; its largest feasible ϖ is {omega_max} rad/s (bisected). \
         The block-diagonal bounded-real bound is below the band rows because its Lyapunov matrix diag(Q₁, Q₂) is excluded by \
         the band families' slack structure; it is listed for reference only. The book's columns are read in the order printed \
         ([0, 0.1], [0, 1], [0, 0.8π], [0, 10], entire).\n\n",
        (2.0 * (DISK + DISK)).sqrt()
    ));
    if !r.bands.infeasible_notes.is_empty() {
        md.push_str(&format!(
            "Infeasible designs: {}.\n\n",
            r.bands.infeasible_notes.join("; ")
        ));
    }
    md
}

fn gains_markdown(r: &Results) -> String {
    let main = &r.bands.main;
    let (vertex_poles, open_vertex) = (&r.poles.error, &r.poles.open);
    let (sweep_count, sweep_peak) = (r.sweep.count, r.sweep.peak);
    let mut md = String::new();
    md.push_str("### Vertex gains (ϖ = 0.8π, vertex 1 = 10 m/s)\n\n| vertex | L (β row) | L (ω row) | error poles [1/s] | plant poles [1/s] |\n|---|---|---|---|---|\n");
    for l in 0..3 {
        let fmtp = |p: &[(f64, f64)]| {
            p.iter()
                .map(|z| format!("{:.1}{:+.1}j", z.0, z.1))
                .collect::<Vec<_>>()
                .join(", ")
        };
        md.push_str(&format!(
            "| {} | {:.3} | {:.3} | {} | {} |\n",
            l + 1,
            main.gains[l][(0, 0)],
            main.gains[l][(1, 0)],
            fmtp(&vertex_poles[l]),
            fmtp(&open_vertex[l])
        ));
    }
    let (t, tight) = (&r.tightness, &r.bands.tight);
    md.push_str(&format!(
        "\nBook gains: L₁ = [4.76; 202.91], L₂ = [8.34; 356.09], L₃ = [17.10; 383.57] (other vehicle parameters).\n\n\
         **How tight the certificate is** (docs/theory/ch3.md#tightness): the true band peak of the frozen error systems is \
         {:.6} ({}); the σ̄ sweep on {sweep_count} frozen (vx, N) finds {sweep_peak:.6}. γ* = {:.4} is \
         `gamma_over_true_peak` = {:.2} times the true peak: a check \"peak ≤ γ*\" cannot fail.\n\n\
         ### Tight synthesis (not in the book, docs/theory/ch3.md#tight)\n\n\
         From the gains above, analysis (gains fixed; free slack, one multiplier pair per data vertex, N one real scalar) \
         and synthesis (slack fixed; gains free) alternate: certified γ after each analysis {}. \
         Final γ = {:.6} against a true peak of {:.6}: `gamma_over_true_peak` = {:.4}.\n\n\
         | vertex | L (β row) | L (ω row) |\n|---|---|---|\n{}\n### Estimation on the nonlinear simulator\n\n",
        t.main.true_peak,
        t.main.how,
        main.gamma,
        t.main.ratio,
        tight
            .tight_history
            .iter()
            .map(|g| format!("{g:.6}"))
            .collect::<Vec<_>>()
            .join(" → "),
        tight.gamma,
        t.tight.true_peak,
        t.tight.ratio,
        tight
            .gains
            .iter()
            .enumerate()
            .map(|(l, g)| format!("| {} | {:.3} | {:.3} |\n", l + 1, g[(0, 0)], g[(1, 0)]))
            .collect::<String>(),
    ));
    md
}

fn estimation_markdown(r: &Results) -> String {
    let mut est_md = String::from("| test | estimator | RMS β error [rad] | max β error [rad] | ‖e‖₂ [rad] | RMS ω error [rad/s] |\n|---|---|---|---|---|---|\n");
    for trial in &r.trials {
        let name = trial.name;
        let (so, sl) = trial.stats();
        let by_speed = trial.speed_stats();
        let st = trial.tight_stats();
        let (_, slw) = super::trials::stats_of(&trial.run, &trial.open_loop_wheel);
        let mut rows = vec![
            ("observer (Thm 3.2, ϖ = 0.8π), GPS v_x", &so),
            ("nominal model, L = 0, GPS v_x", &sl),
            ("tight observer (docs/theory/ch3.md#tight), GPS v_x", &st),
            ("nominal model, L = 0, wheel-speed v̂_x", &slw),
        ];
        for (speed, st) in &by_speed {
            rows.push((
                if *speed == "wheel_speeds" {
                    "observer, wheel-speed v̂_x"
                } else {
                    "observer, random-factor v̂_x"
                },
                st,
            ));
        }
        for (label, s) in rows {
            est_md.push_str(&format!(
                "| {name} | {label} | {:.5} | {:.5} | {:.4} | {:.5} |\n",
                s["rms_rad"].as_f64().unwrap_or(f64::NAN),
                s["max_rad"].as_f64().unwrap_or(f64::NAN),
                s["norm2_rad"].as_f64().unwrap_or(f64::NAN),
                s["rms_r_radps"].as_f64().unwrap_or(f64::NAN)
            ));
        }
    }
    est_md.push_str(
        "\nRoll/pitch plant (`egv_ch2_rp`), design on the identified book model. The observer is scheduled by the GPS speed \
         (as before), by the wheel-speed `v̂_x` of the book's car (all four wheels, conversion radius 2 % off, rolling radius falling \
         with the load; their slip and the steered front wheels' kinematics add to it, docs/theory/simulator.md#wheel-speed-vx) and by \
         the chapter-2 random factor `v̂_x = v_x(1 + u)`, `u ~ U[−0.05, 0.05]` held 0.1 s. The nominal model run open loop (L = 0) \
         is the baseline without measurement feedback; the book makes no such comparison.\n",
    );
    est_md
}

/// The `identification` value of `summary.json` for one plant.
fn identification_json(fit: &super::model_fit::ModelFit) -> Value {
    let one = |id: &super::identification::Identified| {
        let (cf_e, cr_e, iz_e) = fit.errors(id);
        json!({"cf": id.cf, "cr": id.cr, "iz": id.iz, "cf_error_pct": cf_e, "cr_error_pct": cr_e, "iz_error_pct": iz_e, "cost": id.cost})
    };
    let mut v = one(&fit.id);
    v["noise_free"] = one(&fit.clean);
    v["with_simulator_internals"] = one(&fit.id_internals);
    v["cost_at_truth"] = json!(fit.cost_at_truth);
    v["evaluations"] = json!(fit.id.evaluations);
    v["lambda"] = json!(LAMBDA);
    v["fit_beta"] = json!(fit.fit_id.0);
    v["fit_r"] = json!(fit.fit_id.1);
    v
}

/// A [`lpvev_lpv::analysis::Tightness`] as JSON.
fn tightness_json(t: &lpvev_lpv::analysis::Tightness) -> Value {
    serde_json::to_value(t).unwrap_or(Value::Null)
}

/// The `summary.json` value; `timing_s` is the wall time of the run.
pub(super) fn summary(r: &Results, timing_s: f64) -> Value {
    let fit = &r.fit;
    let t = &fit.truth;
    let (model, main, entire) = (&r.bands.model, &r.bands.main, &r.bands.entire);
    let mut gam_printed = serde_json::Map::new();
    for (w, g) in PRINTED_BANDS.iter().zip(&r.bands.printed) {
        gam_printed.insert(key(*w), g.map_or(Value::Null, |g| json!(g)));
    }
    let mut gam_dec = serde_json::Map::new();
    for (w, g) in DECOUPLED_BANDS.iter().zip(&r.bands.decoupled) {
        gam_dec.insert(key(*w), g.map_or(Value::Null, |g| json!(g)));
    }
    gam_dec.insert("entire".into(), json!(entire.gamma));
    let pts = |p: &[Vec<(f64, f64)>]| {
        p.iter()
            .map(|v| v.iter().map(|z| vec![z.0, z.1]).collect::<Vec<_>>())
            .collect::<Vec<_>>()
    };
    let mut est_summary = serde_json::Map::new();
    for trial in &r.trials {
        let (so, sl) = trial.stats();
        let beta_rms = crate::metrics::rms(&trial.run.beta_true);
        let (_, slw) = super::trials::stats_of(&trial.run, &trial.open_loop_wheel);
        let mut v = json!({"observer": so, "open_loop": sl, "observer_tight": trial.tight_stats(), "open_loop_wheel_speeds": slw, "beta_rms_rad": beta_rms});
        for (speed, st) in trial.speed_stats() {
            v[format!("observer_{speed}")] = st;
        }
        est_summary.insert(trial.name.into(), v);
    }
    json!({
        "truth": {"cf": t.cf, "cr": t.cr, "iz": t.iz, "cf_finite_difference": t.cf_fd, "cr_finite_difference": t.cr_fd},
        "identification": identification_json(fit),
        "planar": {
            "truth": {"cf": r.planar.truth.cf, "cr": r.planar.truth.cr, "iz": r.planar.truth.iz},
            "identification": identification_json(&r.planar),
        },
        "validation": {"fit_beta_true": fit.fit_val_true_beta, "cost": fit.val_cost, "fit_beta": fit.fit_val.0, "fit_r": fit.fit_val.1, "rms_beta_rad": fit.val_rms.0, "rms_r_radps": fit.val_rms.1},
        "model": {"cf": model.cf, "cr": model.cr, "dcf": model.dcf, "dcr": model.dcr, "iz": model.iz},
        "gamma": {
            "as_printed": Value::Object(gam_printed),
            "decoupled": Value::Object(gam_dec),
            "entire_brl": r.bands.block_diagonal.gamma,
            "as_printed_omega_max": r.bands.printed_omega_max.map(|(lo, hi)| json!({"feasible": lo, "infeasible": hi})),
            "book": {"w0_1": 1.6056, "w1": 1.6974, "w0_8pi": 1.7261, "w10": 2.1532, "entire": 2.9719},
        },
        "design": {
            "gains": main.gains.iter().map(|g| vec![g[(0, 0)], g[(1, 0)]]).collect::<Vec<_>>(),
            "vertex_poles": pts(&r.poles.error),
            "open_loop_vertex_poles": pts(&r.poles.open),
            "lmi_margin": main.certificate.strict_margin(),
            "sweep_peak": r.sweep.peak,
            "sweep_points": r.sweep.count,
            "sweep_frequencies": r.sweep.freqs.len(),
            "worst_disk_excess": main.worst_disk_excess(),
            "tightness": tightness_json(&r.tightness.main),
            "gamma_over_true_peak": r.tightness.main.ratio,
        },
        "tight": {
            "gamma": r.bands.tight.gamma,
            "gains": r.bands.tight.gains.iter().map(|g| vec![g[(0, 0)], g[(1, 0)]]).collect::<Vec<_>>(),
            "history": r.bands.tight.tight_history,
            "lmi_margin": r.bands.tight.certificate.strict_margin(),
            "tightness": tightness_json(&r.tightness.tight),
            "gamma_over_true_peak": r.tightness.tight.ratio,
        },
        "estimation": Value::Object(est_summary),
        "timing_s": timing_s,
    })
}
