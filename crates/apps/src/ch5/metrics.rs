//! The numbers reported per run (tracking error, steering, forces, speed)
//! and the manoeuvre claims against the static-feedback baseline and the
//! acceptance constants.

use lpvev_vehicle::VehicleParams;
use serde_json::{json, Value};

use super::baseline::Sweep;
use super::sim::Run;
use super::{MAX_FINAL_RELATIVE_ERROR, MIN_DELTA_CORRELATION};
use crate::metrics::rms;
use crate::output::ChapterOutput;

/// The numbers reported per run.
#[derive(Clone, Debug)]
pub(super) struct Metrics {
    pub(super) rms_err: f64,
    pub(super) peak_err: f64,
    pub(super) rel_rms_err: f64,
    pub(super) final_rel_err: f64,
    pub(super) rms_delta: f64,
    pub(super) peak_delta: f64,
    pub(super) corr_delta: f64,
    pub(super) peak_force_cmd: f64,
    pub(super) peak_fx_fl: f64,
    pub(super) peak_fx_fr: f64,
    pub(super) force_asymmetry: f64,
    pub(super) moment_error: f64,
    pub(super) peak_r: f64,
    pub(super) peak_r_ref: f64,
    pub(super) final_vx: f64,
}

fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len()) as f64;
    if n < 2.0 {
        return 0.0;
    }
    let ma = a.iter().sum::<f64>() / n;
    let mb = b.iter().sum::<f64>() / n;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    if saa <= 0.0 || sbb <= 0.0 {
        0.0
    } else {
        sab / (saa * sbb).sqrt()
    }
}

impl Metrics {
    pub(super) fn of(r: &Run, p: &VehicleParams) -> Metrics {
        let err: Vec<f64> = r.r.iter().zip(&r.r_ref).map(|(a, b)| a - b).collect();
        let t_end = r.t.last().copied().unwrap_or(0.0);
        let last: Vec<usize> = (0..r.t.len()).filter(|&i| r.t[i] >= t_end - 1.0).collect();
        let mean_abs =
            |v: &[f64]| last.iter().map(|&i| v[i].abs()).sum::<f64>() / last.len().max(1) as f64;
        let ls = 0.5 * p.tf;
        let realised: Vec<f64> = r
            .fx_fr
            .iter()
            .zip(&r.fx_fl)
            .map(|(fr, fl)| (fr - fl) * ls)
            .collect();
        let diff: Vec<f64> = realised
            .iter()
            .zip(&r.dm1_cmd)
            .map(|(a, b)| a - b)
            .collect();
        let sum: Vec<f64> = r
            .fx_fr
            .iter()
            .zip(&r.fx_fl)
            .map(|(fr, fl)| fr + fl)
            .collect();
        let dif: Vec<f64> = r
            .fx_fr
            .iter()
            .zip(&r.fx_fl)
            .map(|(fr, fl)| fr - fl)
            .collect();
        let cmd_rms = rms(&r.dm1_cmd);
        Metrics {
            rms_err: rms(&err),
            peak_err: peak(&err),
            rel_rms_err: rms(&err) / rms(&r.r_ref),
            // Only meaningful while the reference is held (J-turn), not
            // after the lane change has returned it to 0.
            final_rel_err: if mean_abs(&r.r_ref) > 1e-3 {
                mean_abs(&err) / mean_abs(&r.r_ref)
            } else {
                f64::NAN
            },
            rms_delta: rms(&r.delta),
            peak_delta: peak(&r.delta),
            corr_delta: correlation(&r.delta, &r.delta_h),
            peak_force_cmd: peak(&r.dm1_cmd) / (2.0 * ls),
            peak_fx_fl: peak(&r.fx_fl),
            peak_fx_fr: peak(&r.fx_fr),
            // Undefined without a differential force (uncontrolled car).
            force_asymmetry: if peak(&dif) > 1.0 {
                peak(&sum) / peak(&dif)
            } else {
                f64::NAN
            },
            moment_error: if cmd_rms > 0.0 {
                rms(&diff) / cmd_rms
            } else {
                f64::NAN
            },
            peak_r: peak(&r.r),
            peak_r_ref: peak(&r.r_ref),
            final_vx: r.vx.last().copied().unwrap_or(0.0),
        }
    }

    pub(super) fn to_json(&self) -> Value {
        let f = |x: f64| if x.is_finite() { json!(x) } else { Value::Null };
        json!({
            "rms_tracking_error_radps": f(self.rms_err),
            "peak_tracking_error_radps": f(self.peak_err),
            "relative_rms_tracking_error": f(self.rel_rms_err),
            "final_relative_error": f(self.final_rel_err),
            "rms_delta_rad": f(self.rms_delta),
            "peak_delta_rad": f(self.peak_delta),
            "corr_delta_delta_h": f(self.corr_delta),
            "peak_force_cmd_n": f(self.peak_force_cmd),
            "peak_fx_fl_n": f(self.peak_fx_fl),
            "peak_fx_fr_n": f(self.peak_fx_fr),
            "force_asymmetry": f(self.force_asymmetry),
            "moment_realisation_error": f(self.moment_error),
            "peak_r_radps": f(self.peak_r),
            "peak_r_ref_radps": f(self.peak_r_ref),
            "final_vx_mps": f(self.final_vx),
        })
    }
}

/// The manoeuvre `name` in words, for the claims.
fn manoeuvre_words(name: &str) -> &str {
    match name {
        "j_turn" => "J-turn",
        "double_lane_change" => "double lane change",
        other => other,
    }
}

/// The three cases of one controller at `λ = −1, 0, 1`.
fn at_lambdas<'a>(m: &'a [(&str, Metrics)], prefix: &str) -> Option<[&'a Metrics; 3]> {
    let get = |case: String| m.iter().find(|(c, _)| *c == case).map(|(_, x)| x);
    Some([
        get(format!("{prefix}_lambda_m1"))?,
        get(prefix.to_string())?,
        get(format!("{prefix}_lambda_p1"))?,
    ])
}

pub(super) fn manoeuvre_checks(out: &mut ChapterOutput, name: &str, m: &[(&str, Metrics)]) {
    let (Some(c), Some(s), Some(u)) = (
        at_lambdas(m, "controlled"),
        at_lambdas(m, "static_best"),
        m.iter().find(|(c, _)| *c == "uncontrolled").map(|(_, x)| x),
    ) else {
        out.check(format!("{name}_runs"), false, "missing runs");
        return;
    };
    let deg = |x: [&Metrics; 3]| {
        x.map(|m| format!("{:.3}", m.rms_err.to_degrees()))
            .join(", ")
    };
    out.claim(
        format!("{name}_beats_best_static_feedback"),
        format!(
            "{} with the steering motor failed: the robust gain-scheduled H∞ controller tracks the yaw-rate reference with a lower RMS error than the best static yaw-rate feedback ΔM₁ = k(Ω_z − r_r) on the same actuator (k tuned by a sweep for the least worst-case error), at every λ ∈ {{−1, 0, 1}}",
            manoeuvre_words(name)
        ),
        format!(
            "RMS(Ω_z − r_r) at λ = −1, 0, 1: H∞ {} deg/s vs static {} deg/s (uncontrolled {:.3} deg/s)",
            deg(c),
            deg(s),
            u.rms_err.to_degrees()
        ),
        c.iter().zip(&s).all(|(c, s)| c.rms_err < s.rms_err),
    );
    for (case, x) in m.iter().filter(|(c, _)| c.starts_with("controlled")) {
        out.claim(
            format!("{name}_{case}_delta_follows_driver"),
            format!("{} ({case}): the front-wheel angle follows the driver's δ_h (correlation ≥ {MIN_DELTA_CORRELATION})", manoeuvre_words(name)),
            format!("corr(δ, δ_h) = {:.3}", x.corr_delta),
            x.corr_delta >= MIN_DELTA_CORRELATION,
        );
        if name == "j_turn" {
            out.claim(
                format!("{name}_{case}_steady_state_error"),
                format!("{} ({case}): the steady-state yaw-rate error over the last second is below {MAX_FINAL_RELATIVE_ERROR} of the reference", manoeuvre_words(name)),
                format!(
                    "mean |Ω_z − r_r|/|r_r| over the last 1 s = {:.3} < {MAX_FINAL_RELATIVE_ERROR}",
                    x.final_rel_err
                ),
                x.final_rel_err < MAX_FINAL_RELATIVE_ERROR,
            );
        }
    }
}

/// `summary.json` entry of a gain sweep: `[k, rms(λ = −1), rms(0), rms(1)]`
/// rows (null for a failed run) and the best gain.
pub(super) fn sweep_json(s: &Sweep) -> Value {
    let f = |x: f64| if x.is_finite() { json!(x) } else { Value::Null };
    json!({
        "points": s.points.iter().map(|p| json!([p.k, f(p.rms[0]), f(p.rms[1]), f(p.rms[2])])).collect::<Vec<_>>(),
        "best_k": s.best_point().k,
        "best_worst_rms_radps": s.best_point().worst(),
    })
}

/// The markdown table of the static-feedback sweeps.
pub(super) fn sweep_markdown(sweeps: &[(&str, Sweep)]) -> String {
    let mut md = String::from(
        "\nStatic yaw-rate feedback ΔM₁ = k(Ω_z − r_r) on the same actuator (docs/theory/ch5.md#baseline): \
         worst RMS(Ω_z − r_r) over λ ∈ {−1, 0, 1} per gain [deg/s] (— : a run diverged).\n\n| k [N·m/(rad/s)] |",
    );
    for (name, _) in sweeps {
        md.push_str(&format!(" {} |", manoeuvre_words(name)));
    }
    md.push_str("\n|---|");
    md.push_str(&"---|".repeat(sweeps.len()));
    md.push('\n');
    let n = sweeps.first().map_or(0, |(_, s)| s.points.len());
    for i in 0..n {
        md.push_str(&format!("| {:.3e} |", sweeps[0].1.points[i].k));
        for (_, s) in sweeps {
            let w = s.points[i].worst();
            let mark = if i == s.best { " (best)" } else { "" };
            if w.is_finite() {
                md.push_str(&format!(" {:.3}{mark} |", w.to_degrees()));
            } else {
                md.push_str(" — |");
            }
        }
        md.push('\n');
    }
    md
}
