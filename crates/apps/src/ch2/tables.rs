//! Tabulate: the markdown tables of the chapter (Tables 2.1 and 2.2, every
//! seed, the design model) and the claims comparing Observer 1 with
//! Observer 2 on the primary seed and on every seed.

use serde_json::Value;

use super::scenario::Test;
use super::trials::TestTrials;
use super::{Ch2Config, BOOK_TABLES};
use crate::metrics::improvement_percent;
use crate::ChapterOutput;
use lpvev_lpv::model::BicycleParams;

/// Table 2.1 or 2.2 of the primary seed with its claims (Observer 1 lower
/// on both norms, both yaw-rate estimates tracking the measurement).
pub(super) fn test_table(out: &mut ChapterOutput, cfg: &Ch2Config, trial: &TestTrials) -> String {
    let test = trial.test;
    let mut md = String::new();
    let (num, book) = match test {
        Test::One => ("2.1", BOOK_TABLES[0]),
        Test::Two => ("2.2", BOOK_TABLES[1]),
    };
    let n = &trial.primary.norms;
    md.push_str(&format!(
        "\n## Table {num} — sideslip estimation error e_β in {} (seed {})\n\n| Method | 2 norm of e_β | ∞ norm of e_β |\n|---|---|---|\n| Observer 2 | {:.4} | {:.4} |\n| Observer 1 | {:.4} | {:.4} |\n| Relative improvement (%) | {:.2} | {:.2} |\n\nBook (measured data, not reproducible): Observer 2 {:.4} / {:.4}, Observer 1 {:.4} / {:.4}.  Against the simulator's true sideslip: Observer 2 {:.4} / {:.4}, Observer 1 {:.4} / {:.4}.\n",
        test.key(),
        cfg.seeds[0],
        n[1].norm2,
        n[1].norm_inf,
        n[0].norm2,
        n[0].norm_inf,
        improvement_percent(n[1].norm2, n[0].norm2),
        improvement_percent(n[1].norm_inf, n[0].norm_inf),
        book.1 .0,
        book.1 .1,
        book.2 .0,
        book.2 .1,
        n[1].norm2_true,
        n[1].norm_inf_true,
        n[0].norm2_true,
        n[0].norm_inf_true,
    ));
    for (metric, a, b) in [
        ("norm2", n[0].norm2, n[1].norm2),
        ("norm_inf", n[0].norm_inf, n[1].norm_inf),
    ] {
        out.claim(
            format!("observer1_beats_observer2_{}_{metric}", test.key()),
            format!(
                "Table {num}: Observer 1 (uncertain scheduling) has a smaller {} of e_β than Observer 2 in {} (seed {})",
                if metric == "norm2" { "2-norm" } else { "∞-norm" },
                test.key(),
                cfg.seeds[0]
            ),
            format!("Observer 1 {a:.4} vs Observer 2 {b:.4}"),
            a < b,
        );
        md.push_str(&format!(
            "- Observer 1 {} Observer 2 on the {} of e_β in {} ({a:.4} vs {b:.4}).\n",
            if a < b { "beats" } else { "does NOT beat" },
            if metric == "norm2" {
                "2-norm"
            } else {
                "∞-norm"
            },
            test.key()
        ));
    }
    for (k, name) in [(0, "observer1"), (1, "observer2")] {
        let ratio = n[k].yaw_rms / n[k].yaw_meas_rms;
        out.claim(
            format!("yaw_rate_tracks_measurement_{}_{name}", test.key()),
            format!(
                "{}'s yaw-rate estimate tracks the measured yaw rate in {}: RMS error below 5 % of the RMS yaw rate",
                if k == 0 { "Observer 1" } else { "Observer 2" },
                test.key()
            ),
            format!(
                "RMS(r_meas − r̂) = {:.4} rad/s = {:.2} % of RMS(r_meas)",
                n[k].yaw_rms,
                100.0 * ratio
            ),
            ratio < 0.05,
        );
    }
    md.push_str(&format!(
        "- Both yaw-rate estimates track the measurement: RMS error {:.4} / {:.4} rad/s against an RMS yaw rate of {:.3} rad/s.\n",
        n[0].yaw_rms, n[1].yaw_rms, n[0].yaw_meas_rms
    ));
    md
}

/// The table of every seed and test, from the summary's `seeds`.
pub(super) fn seeds_markdown(seeds_json: &[Value]) -> String {
    let mut md = String::new();
    md.push_str("\n## All sensor seeds\n\nThe seed sets the gyro and INS noise and the speed factor; steering and speed are the same.  `t∞`, `v∞`: time and true speed of the sample that sets Observer 1's ∞-norm.\n\n| seed | test | ‖e_β‖₂ Obs. 2 | ‖e_β‖₂ Obs. 1 | impr. (%) | ‖e_β‖∞ Obs. 2 | ‖e_β‖∞ Obs. 1 | impr. (%) | t∞ [s] | v∞ [m/s] | ‖β − β̂‖∞ Obs. 2 | ‖β − β̂‖∞ Obs. 1 | RMS(β − β̂), t ≥ 20 s, Obs. 2 [mrad] | same, Obs. 1 [mrad] |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for s in seeds_json {
        for test in [Test::One, Test::Two] {
            let t = &s[test.key()];
            let g = |o: &str, k: &str| t[o][k].as_f64().unwrap_or(f64::NAN);
            md.push_str(&format!(
                "| {} | {} | {:.4} | {:.4} | {:.2} | {:.4} | {:.4} | {:.2} | {:.1} | {:.2} | {:.4} | {:.4} | {:.2} | {:.2} |\n",
                s["seed"],
                test.key(),
                g("observer2", "norm2"),
                g("observer1", "norm2"),
                t["improvement_percent"]["norm2"].as_f64().unwrap_or(f64::NAN),
                g("observer2", "norm_inf"),
                g("observer1", "norm_inf"),
                t["improvement_percent"]["norm_inf"].as_f64().unwrap_or(f64::NAN),
                g("observer1", "norm_inf_t"),
                g("observer1", "norm_inf_vx"),
                g("observer2", "norm_inf_true"),
                g("observer1", "norm_inf_true"),
                1e3 * g("observer2", "rms_true_settled"),
                1e3 * g("observer1", "rms_true_settled"),
            ));
        }
    }
    md
}

/// The every-seed claims and the lines on wins, losses, the settled error
/// and the noise floor of the reference.
pub(super) fn seed_comparison(
    out: &mut ChapterOutput,
    cfg: &Ch2Config,
    trials: &[TestTrials],
) -> String {
    let mut md = String::new();
    let nseeds = cfg.seeds.len();
    for trial in trials {
        let (test, wins) = (trial.test, trial.wins);
        for (m, metric) in [(0, "norm2"), (1, "norm_inf")] {
            out.claim(
                format!(
                    "observer1_beats_observer2_{}_{metric}_every_seed",
                    test.key()
                ),
                format!(
                    "Observer 1 has a smaller {} of e_β than Observer 2 in {} on every sensor seed",
                    if metric == "norm2" {
                        "2-norm"
                    } else {
                        "∞-norm"
                    },
                    test.key()
                ),
                format!("Observer 1 lower on {} of {nseeds} seeds", wins[m]),
                wins[m] == nseeds,
            );
        }
        md.push_str(&format!(
            "- {}: Observer 1 has the lower ‖e_β‖₂ on {} of {nseeds} seeds, the lower ‖e_β‖∞ (against the INS reference) on {} and the lower ∞-norm against the true sideslip on {}.\n",
            test.key(),
            wins[0],
            wins[1],
            wins[2]
        ));
    }
    let losses: Vec<&String> = trials.iter().flat_map(|t| &t.losses).collect();
    if losses.is_empty() {
        md.push_str("- Observer 1 has the lower ∞-norm on every seed, against the INS reference and the true sideslip.\n");
    } else {
        md.push_str("- Where Observer 1 does not have the lower ∞-norm:\n");
        for l in &losses {
            md.push_str(&format!("  - {l}.\n"));
        }
    }
    let settled = |ti: usize, k: usize| trials[ti].primary.norms[k].rms_true_settled;
    let (s1, s2) = (settled(0, 0), settled(0, 1));
    let (t1, t2) = (settled(1, 0), settled(1, 1));
    let lower = |a: f64, b: f64| if a < b { "Observer 1" } else { "Observer 2" };
    md.push_str(&format!(
        "- After the start (t ≥ 20 s), against the true sideslip, first seed: RMS error Observer 1 {:.2} / Observer 2 {:.2} mrad in test 1 ({} lower), {:.2} / {:.2} mrad in test 2 ({} lower). Observer 2 (L ≈ 0) runs the design model open loop and carries its error in full; Observer 1's output injection corrects part of it and carries the gyro noise into β̂ (docs/theory/ch2.md#results).\n",
        1e3 * s1, 1e3 * s2, lower(s1, s2), 1e3 * t1, 1e3 * t2, lower(t1, t2)
    ));
    md.push_str(&format!(
        "- Noise floor of the reference: ‖β_INS − β‖₂ over the same samples is {:.4} (test 1) and {:.4} (test 2) rad on the first seed — an observer with no error at all would score this.\n",
        trials[0].ref_noise, trials[1].ref_noise
    ));
    md
}

/// The design model against the simulator's linear regime.
pub(super) fn design_model_markdown(m: &Value, identified: bool, vehicle: &str) -> String {
    let g = |w: &str, k: &str| m[w][k].as_f64().unwrap_or(f64::NAN);
    let mut s = format!(
        "\n## Design model\n\nBoth observers are designed on {}; the simulator's linearised values (twice the small-slip slope of its tyre at the static axle load, `I_z` of the preset) are the reference.\n\n| parameter | design model | simulator ({vehicle}, linearised) | error (%) |\n|---|---|---|---|\n",
        if identified {
            "the values the chapter-3 identification with the book's model (3.2) and cost (3.3) finds on a simulated log, as the book designs on its identified model"
        } else {
            "the simulator's linearised values"
        }
    );
    for (k, label) in [
        ("m", "m [kg]"),
        ("iz", "I_z [kg·m²]"),
        ("lf", "l_f [m]"),
        ("lr", "l_r [m]"),
        ("cf", "C_f [N/rad]"),
        ("cr", "C_r [N/rad]"),
        ("a21", "A₂₁ = (l_r C_r − l_f C_f)/I_z [s⁻²]"),
    ] {
        let err = m["error_pct"][k]
            .as_f64()
            .map_or("—".to_string(), |e| format!("{e:+.2}"));
        s.push_str(&format!(
            "| {label} | {:.4} | {:.4} | {err} |\n",
            g("design", k),
            g("simulator", k)
        ));
    }
    s
}

/// With an identified design model: Assumption A1 at the vertices of the
/// design (`(A(v), [0 1])` observable, `A₂₁ ≠ 0`; `A(v)` Hurwitz at both
/// speed bounds: `1 + K v² > 0` with the stability factor `K`).
pub(super) fn check_design_model(out: &mut ChapterOutput, m: &BicycleParams) {
    let l = m.lf + m.lr;
    let a21 = (m.lr * m.cr - m.lf * m.cf) / m.iz;
    let k = m.m * (m.lr * m.cr - m.lf * m.cf) / (l * l * m.cf * m.cr);
    let v_max: f64 = 10.0;
    let margin = 1.0 + k * v_max * v_max;
    out.check(
        "design_model_satisfies_a1",
        a21 != 0.0 && a21.is_finite() && margin > 0.0,
        format!(
            "identified A₂₁ = {a21:.2} s⁻² ({}), stability factor {k:.3e} s²/m², 1 + K v² = {margin:.3} at {v_max} m/s",
            if a21 > 0.0 { "understeer" } else { "oversteer" }
        ),
    );
}
