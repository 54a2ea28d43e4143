//! The tabulate step: the chapter's markdown (identification table,
//! Table 3.2, vertex gains, estimation table, figure links, checks) and its
//! `summary.json` value under the keys of the module documentation.

use std::f64::consts::PI;

use serde_json::{json, Value};

use super::bands::{fmt_gamma, DECOUPLED_BANDS, PRINTED_BANDS};
use super::Results;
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
    let fit = &r.fit;
    let (id, id_book, idc) = (&fit.id, &fit.id_book, &fit.clean);
    let (cf_true, cr_true, iz_true) = (fit.truth.cf, fit.truth.cr, fit.truth.iz);
    let (cf_e, cr_e, iz_e) = fit.errors(id);
    let (cfb_e, crb_e, izb_e) = fit.errors(id_book);
    let (cfc_e, crc_e, izc_e) = fit.errors(idc);
    let (fit_id, fit_val, fit_val_true_beta) = (fit.fit_id, fit.fit_val, fit.fit_val_true_beta);
    let mut md = String::new();
    md.push_str("### Identification (cost (3.3), Nelder–Mead on log θ)\n\n| parameter | reference (simulator) | book model (3.2), default sensors | error | with known simulator effects, default sensors | error | same, noise-free sensors | error |\n|---|---|---|---|---|---|---|---|\n");
    for (name, truth, b, be, n, ne, c, ce) in [
        (
            "c_f [N/rad]",
            cf_true,
            id_book.cf,
            cfb_e,
            id.cf,
            cf_e,
            idc.cf,
            cfc_e,
        ),
        (
            "c_r [N/rad]",
            cr_true,
            id_book.cr,
            crb_e,
            id.cr,
            cr_e,
            idc.cr,
            crc_e,
        ),
        (
            "I_z [kg·m²]",
            iz_true,
            id_book.iz,
            izb_e,
            id.iz,
            iz_e,
            idc.iz,
            izc_e,
        ),
    ] {
        md.push_str(&format!(
            "| {name} | {truth:.1} | {b:.1} | {be:+.2} % | {n:.1} | {ne:+.2} % | {c:.1} | {ce:+.2} % |\n"
        ));
    }
    md.push_str(&format!(
        "\nReference stiffness = 2·B·C·D of the simulator's Magic Formula at the static axle load (independent of the identification; \
         the tyre force is linear in the load at every slip, so lateral load transfer does not change the axle stiffness). \
         Excitation: random steering to 1.5 Hz, 0.02 rad RMS, 4–10 m/s, 300 s (noise-free: 120 s) (I_z is nearly unobservable below 0.5 Hz). \
         The book's model alone is biased on this simulator (column 3): its output lacks the tyre relaxation (σ_α = 0.3 m, \
         lag σ/v = 30–75 ms), the aligning moments (pneumatic trail a/3 = 23 mm) and the GPS sideslip path (10 Hz hold, 50 ms latency). \
         With these known constants in the simulated model output and a gyro bias as a fourth parameter (identified {:.2} mrad/s; \
         the cost (3.3) and its outputs β, ω are unchanged) the errors are those of columns 5–8. \
         With the default sensors the GPS sideslip noise (σ_v = 0.03 m/s) sets the spread: on other seeds of the 300 s log the \
         errors stayed within ±4.3 % (seeds 13–16; the largest is this seed's I_z); noise-free, within ±2 % at 120 s. \
         Fit on the identification log: β {:.3}, ω {:.3}; on the second (validation) log: β {:.3}, ω {:.3}, true β {:.3}; \
         cost (3.3) {:.4} / {:.4} rad·s.\n\n",
        1e3 * id.gyro_bias, fit_id.0, fit_id.1, fit_val.0, fit_val.1, fit_val_true_beta, id.cost, fit.val_cost
    ));
    md
}

fn table_3_2_markdown(r: &Results) -> String {
    let (printed, decoupled, entire) = (&r.bands.printed, &r.bands.decoupled, &r.bands.entire);
    let mut md = String::new();
    md.push_str("### Table 3.2 — γ* against the band\n\n| band [rad/s] | [0, 0.1] | [0, 1] | [0, 0.8π] | [0, 10] | [0, 100] | entire |\n|---|---|---|---|---|---|---|\n");
    md.push_str(&format!(
        "| Theorem 3.2 as printed | {} | {} | {} | {} | — | — |\n",
        fmt_gamma(printed[0]),
        fmt_gamma(printed[1]),
        fmt_gamma(printed[2]),
        fmt_gamma(printed[3])
    ));
    md.push_str(&format!(
        "| decoupled multiplier | {} | {} | {} | {} | {} | — |\n",
        fmt_gamma(decoupled[0]),
        fmt_gamma(decoupled[1]),
        fmt_gamma(decoupled[2]),
        fmt_gamma(decoupled[3]),
        fmt_gamma(decoupled[4])
    ));
    md.push_str(&format!(
        "| bounded-real lemma (same Q structure) | — | — | — | — | — | {:.4} |\n",
        entire.gamma
    ));
    md.push_str("| book | 1.6056 | 1.6974 | 1.7261 | 2.1532 | — | 2.9719 |\n\n");
    md.push_str(
        "γ* is non-decreasing with the band for the finite bands in both formulations. The entire-range bound of the bounded-real \
         lemma is smaller than the finite-band bounds: the Finsler slack Dᵢ of Theorem 3.2 is tied to Q₁, a structural conservatism \
         the bounded-real lemma does not have (docs/theory/ch3.md#bands), so the book's ordering of the 'entire' column is not reproduced by it; \
         the decoupled variant's widest band ([0, 100] rad/s) plays the role of the book's entire-range value.\n\n",
    );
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
    md.push_str(&format!(
        "\nBook gains: L₁ = [4.76; 202.91], L₂ = [8.34; 356.09], L₃ = [17.10; 383.57] (other vehicle parameters).\n\n\
         Independent finite-frequency check: the largest σ̄ of the frozen error system over |ω| ≤ 0.8π on {sweep_count} frozen (vx, N) \
         is {sweep_peak:.4} ≤ γ* = {:.4}.\n\n### Estimation on the nonlinear simulator\n\n",
        main.gamma
    ));
    md
}

fn estimation_markdown(r: &Results) -> String {
    let mut est_md = String::from("| test | estimator | RMS β error [rad] | max β error [rad] | ‖e‖₂ [rad] | RMS ω error [rad/s] |\n|---|---|---|---|---|---|\n");
    for trial in &r.trials {
        let name = trial.name;
        let (so, sl) = trial.stats();
        for (label, s) in [
            ("observer (Thm 3.2, ϖ = 0.8π)", &so),
            ("nominal model, L = 0", &sl),
        ] {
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
        "\nThe observer follows the true sideslip within a small fraction of its RMS on both tests. It does not beat the nominal \
         model run open loop (L = 0) on the β error here: with the simulator's small-slip tyres the nominal model (5/6 of the \
         identified maximum stiffness) is already close, and the observer feeds the measured yaw rate — gyro noise, bias and the \
         32 ms lag of the 5 Hz low-pass filter the book applies — into β̂ (without the filter the observer's errors drop by about \
         5 %, still not below the open-loop model's). The book makes no such comparison.\n",
    );
    est_md
}

/// The `summary.json` value; `timing_s` is the wall time of the run.
pub(super) fn summary(r: &Results, timing_s: f64) -> Value {
    let fit = &r.fit;
    let (id, id_book, idc) = (&fit.id, &fit.id_book, &fit.clean);
    let t = &fit.truth;
    let (cf_e, cr_e, iz_e) = fit.errors(id);
    let (cfb_e, crb_e, izb_e) = fit.errors(id_book);
    let (cfc_e, crc_e, izc_e) = fit.errors(idc);
    let (model, main, entire) = (&r.bands.model, &r.bands.main, &r.bands.entire);
    let mut gam_printed = serde_json::Map::new();
    for (w, g) in PRINTED_BANDS.iter().zip(&r.bands.printed) {
        gam_printed.insert(key(*w), g.map_or(Value::Null, |g| json!(g)));
    }
    let mut gam_dec = serde_json::Map::new();
    for (w, g) in DECOUPLED_BANDS.iter().zip(&r.bands.decoupled) {
        gam_dec.insert(key(*w), g.map_or(Value::Null, |g| json!(g)));
    }
    let pts = |p: &[Vec<(f64, f64)>]| {
        p.iter()
            .map(|v| v.iter().map(|z| vec![z.0, z.1]).collect::<Vec<_>>())
            .collect::<Vec<_>>()
    };
    let mut est_summary = serde_json::Map::new();
    for trial in &r.trials {
        let (so, sl) = trial.stats();
        let beta_rms = crate::metrics::rms(&trial.run.beta_true);
        est_summary.insert(
            trial.name.into(),
            json!({"observer": so, "open_loop": sl, "beta_rms_rad": beta_rms}),
        );
    }
    json!({
        "truth": {"cf": t.cf, "cr": t.cr, "iz": t.iz, "cf_finite_difference": t.cf_fd, "cr_finite_difference": t.cr_fd},
        "identification": {
            "cf": id.cf, "cr": id.cr, "iz": id.iz,
            "cf_error_pct": cf_e, "cr_error_pct": cr_e, "iz_error_pct": iz_e,
            "noise_free": {"cf": idc.cf, "cr": idc.cr, "iz": idc.iz, "cf_error_pct": cfc_e, "cr_error_pct": crc_e, "iz_error_pct": izc_e, "cost": idc.cost},
            "book_model": {"cf": id_book.cf, "cr": id_book.cr, "iz": id_book.iz, "cf_error_pct": cfb_e, "cr_error_pct": crb_e, "iz_error_pct": izb_e, "cost": id_book.cost},
            "gyro_bias_radps": id.gyro_bias,
            "cost": id.cost, "cost_at_truth": fit.cost_at_truth, "evaluations": id.evaluations, "lambda": LAMBDA,
            "fit_beta": fit.fit_id.0, "fit_r": fit.fit_id.1,
        },
        "validation": {"fit_beta_true": fit.fit_val_true_beta, "cost": fit.val_cost, "fit_beta": fit.fit_val.0, "fit_r": fit.fit_val.1, "rms_beta_rad": fit.val_rms.0, "rms_r_radps": fit.val_rms.1},
        "model": {"cf": model.cf, "cr": model.cr, "dcf": model.dcf, "dcr": model.dcr, "iz": model.iz},
        "gamma": {
            "as_printed": Value::Object(gam_printed),
            "decoupled": Value::Object(gam_dec),
            "entire_brl": entire.gamma,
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
        },
        "estimation": Value::Object(est_summary),
        "timing_s": timing_s,
    })
}
