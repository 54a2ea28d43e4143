//! The numbers reported per run (tracking error, steering, forces, speed)
//! and the manoeuvre claims against the acceptance constants.

use lpvev_vehicle::VehicleParams;
use serde_json::{json, Value};

use super::sim::Run;
use super::{MAX_FINAL_RELATIVE_ERROR, MIN_DELTA_CORRELATION, MIN_IMPROVEMENT_FACTOR};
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

pub(super) fn manoeuvre_checks(out: &mut ChapterOutput, name: &str, m: &[(&str, Metrics)]) {
    let get = |case: &str| m.iter().find(|(c, _)| *c == case).map(|(_, x)| x.clone());
    let (Some(c), Some(u)) = (get("controlled"), get("uncontrolled")) else {
        out.check(format!("{name}_runs"), false, "missing runs");
        return;
    };
    out.claim(
        format!("{name}_controlled_beats_uncontrolled"),
        format!("{} with the steering motor failed: the controlled car tracks the yaw-rate reference with at least {MIN_IMPROVEMENT_FACTOR}× lower RMS error than the uncontrolled car", manoeuvre_words(name)),
        format!(
            "RMS tracking error {:.4} vs {:.4} deg/s (factor {:.1} ≥ {MIN_IMPROVEMENT_FACTOR})",
            c.rms_err.to_degrees(),
            u.rms_err.to_degrees(),
            u.rms_err / c.rms_err
        ),
        c.rms_err * MIN_IMPROVEMENT_FACTOR <= u.rms_err,
    );
    for (case, x) in m.iter().filter(|(c, _)| c.starts_with("controlled")) {
        out.claim(
            format!("{name}_{case}_delta_follows_driver"),
            format!("{} ({case}): the front-wheel angle follows the driver's δ_h (correlation ≥ {MIN_DELTA_CORRELATION})", manoeuvre_words(name)),
            format!("corr(δ, δ_h) = {:.3}", x.corr_delta),
            x.corr_delta >= MIN_DELTA_CORRELATION,
        );
        out.claim(
            format!("{name}_{case}_tracks_reference"),
            format!("{} ({case}): the relative RMS yaw-rate tracking error is at least {MIN_IMPROVEMENT_FACTOR}× below the uncontrolled car's", manoeuvre_words(name)),
            format!(
                "RMS(Ω_z − r_r)/RMS(r_r) = {:.3} vs uncontrolled {:.3}",
                x.rel_rms_err, u.rel_rms_err
            ),
            x.rel_rms_err * MIN_IMPROVEMENT_FACTOR <= u.rel_rms_err,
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
