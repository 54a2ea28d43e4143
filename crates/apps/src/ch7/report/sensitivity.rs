//! The sensitivity amplitudes: S1 at 30° and S2 at 60° hand-wheel angle,
//! controlled with lpvev's stack against uncontrolled (the controlled slips
//! stay in the stable region).

use lpvev_vehicle::manoeuvre::Manoeuvre;
use serde_json::json;

use super::runs::Closed;
use crate::ch7::scenarios::{self, Metrics};
use crate::{AppError, ChapterOutput};

/// Runs both amplitudes, records the claim; the `summary.json` entry.
pub(super) fn sensitivity(
    out: &mut ChapterOutput,
    c: Closed<'_>,
) -> Result<serde_json::Value, AppError> {
    let Closed {
        data,
        p_veh,
        gains,
        lower,
    } = c;
    // ---- sensitivity amplitudes of docs/theory/ch7.md#scenarios -------
    let mut sens = serde_json::Map::new();
    let mut sens_ok = true;
    let mut sens_text = Vec::new();
    for (key, m) in [
        ("s1_30deg", Manoeuvre::ch7_s1(p_veh, 30f64.to_radians())),
        ("s2_60deg", Manoeuvre::ch7_s2(p_veh, 60f64.to_radians())),
    ] {
        let (tc, spin_c) = scenarios::simulate(data, p_veh, &m, Some(gains), lower)?;
        let (tu, spin_u) = scenarios::simulate(data, p_veh, &m, None, lower)?;
        let (_, mc) = scenarios::metrics(data, p_veh, &tc, m.mu, spin_c, None)?;
        let (_, mu_) = scenarios::metrics(data, p_veh, &tu, m.mu, spin_u, None)?;
        sens_ok &= mc.max_slip_circle <= 1.0
            && mu_.max_slip_circle > 1.0
            && mc.spin_time_s.is_none()
            && mc.max_abs_beta_rad < 0.15
            && mc.rms_yaw_error_radps < mu_.rms_yaw_error_radps;
        sens_text.push(format!(
            "{key}: max λ {:.3} vs {:.2} uncontrolled, RMS(r − r_r) {:.4} vs {:.4} rad/s, max |β| {:.3} vs {:.3} rad",
            mc.max_slip_circle,
            mu_.max_slip_circle,
            mc.rms_yaw_error_radps,
            mu_.rms_yaw_error_radps,
            mc.max_abs_beta_rad,
            mu_.max_abs_beta_rad
        ));
        let pick = |x: &Metrics| {
            json!({
                "max_slip_circle": x.max_slip_circle,
                "rms_yaw_error_radps": x.rms_yaw_error_radps,
                "max_abs_beta_rad": x.max_abs_beta_rad,
                "spin_time_s": x.spin_time_s,
            })
        };
        sens.insert(
            key.into(),
            json!({ "controlled": pick(&mc), "uncontrolled": pick(&mu_) }),
        );
    }
    out.claim(
        "sensitivity_amplitudes_in_stable_region_lpvev_stack",
        "over the steering amplitudes of the sensitivity sweep the controlled car with lpvev's stack (bounded allocation, Φ = 250 N; not the book's controller) keeps every wheel in the stable slip region without spin, with lower yaw-rate error than the uncontrolled car, which leaves the region",
        format!(
            "controlled: λ ≤ 1 on every wheel, no spin, max |β| < 0.15 rad (T7-14), yaw-rate RMS below the uncontrolled car's; uncontrolled λ > 1 — {}",
            sens_text.join("; ")
        ),
        sens_ok,
    );
    Ok(serde_json::Value::Object(sens))
}
