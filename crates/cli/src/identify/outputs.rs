//! The files of `lpvev identify`: `vehicle.toml` (a `[vehicle]` bicycle
//! table in SI, accepted as it is by a design spec) and
//! `identification.json` (estimates, 95 % intervals, the fitted outputs,
//! fit metrics and the validation-log prediction error, the sideslip's
//! when the map names a `[reference] sideslip` column; keys in
//! `crates/cli/SPECS.md`).

use lpvev_apps::ch3::output_error::{Estimate, Identification, Known, Prediction, Settings};
use serde_json::{json, Map, Value};

/// `vehicle.toml`: the six bicycle parameters in SI.
pub fn vehicle_toml(log: &str, id: &Identification) -> String {
    let p = &id.physical;
    let mut s = format!(
        "# Identified by lpvev {} from {log} (model (3.2); 95 % intervals in identification.json).\n\
         # A design spec accepts this table as its [vehicle] without a preset.\n",
        env!("CARGO_PKG_VERSION")
    );
    if p.sigma > 0.0 {
        s.push_str(&format!(
            "# The fit's tyre relaxation length {} m is not part of the design model.\n",
            p.sigma
        ));
    }
    s.push_str(&format!(
        "[vehicle]\nm = {:?}\niz = {:?}\nlf = {:?}\nlr = {:?}\ncf = {:?}\ncr = {:?}\n",
        p.m, p.iz, p.lf, p.lr, p.cf, p.cr
    ));
    s
}

fn estimate(e: &Estimate) -> Value {
    json!({
        "value": e.value,
        "unit": e.unit,
        "std_error": e.std_error,
        "ci95": [e.ci95.0, e.ci95.1],
        "ci95_autocorrelation_robust": [e.ci95_robust.0, e.ci95_robust.1],
    })
}

/// The metrics of a prediction.
pub fn prediction(p: &Prediction, t: &[f64]) -> Value {
    let usable: f64 = p.segments.iter().map(|g| t[g.end - 1] - t[g.start]).sum();
    json!({
        "rows_used": p.t.len(),
        "segments": p.segments.iter().map(|g| json!([t[g.start], t[g.end - 1]])).collect::<Vec<_>>(),
        "usable_time_s": usable,
        "yaw_rate_rms_error_radps": p.r_rms,
        "yaw_rate_fit": p.r_fit,
        "lateral_acceleration_rms_error_mps2": p.ay_rms,
        "lateral_acceleration_fit": p.ay_fit,
        "sideslip_rms_error_rad": p.beta_rms,
        "sideslip_fit": p.beta_fit,
    })
}

/// The inputs and settings echoed in the JSON.
pub struct Echo<'a> {
    /// The identification log.
    pub log: String,
    /// The validation log.
    pub validate: Option<String>,
    /// The known constants.
    pub known: &'a Known,
    /// The settings.
    pub settings: &'a Settings,
    /// Time stamps of the identification log.
    pub t: &'a [f64],
    /// Time stamps of the validation log.
    pub t_val: Option<&'a [f64]>,
    /// The roll of the identification log, when the map has a roll column.
    pub roll: Option<&'a super::read::RollReport>,
}

/// The outputs the fit weighed: the yaw rate, the lateral acceleration
/// and the sideslip when they were fitted.
pub fn fitted_outputs(id: &Identification) -> Vec<&'static str> {
    let mut v = vec!["yaw_rate"];
    if id.noise_std.1.is_some() {
        v.push("lateral_acceleration");
    }
    if id.beta_noise_std.is_some() {
        v.push("sideslip");
    }
    v
}

/// `identification.json`.
pub fn identification_json(e: &Echo, id: &Identification, val: Option<&Prediction>) -> Value {
    let estimates: Map<String, Value> = id
        .estimates
        .iter()
        .map(|x| (x.name.clone(), estimate(x)))
        .collect();
    let s = e.settings;
    let relaxation = match s.relaxation {
        lpvev_apps::ch3::output_error::Relaxation::None => json!("none"),
        lpvev_apps::ch3::output_error::Relaxation::Known(v) => json!(v),
        lpvev_apps::ch3::output_error::Relaxation::Fit => json!("fit"),
    };
    json!({
        "format": "lpvev-identification/1",
        "software": format!("lpvev {}", env!("CARGO_PKG_VERSION")),
        "log": e.log,
        "validation_log": e.validate,
        "model": "single-track model (3.2), exact zero-order-hold discretisation per log interval",
        "fitted_outputs": fitted_outputs(id),
        "known": {"m": e.known.m, "lf": e.known.lf, "lr": e.known.lr, "iz": e.known.iz},
        "settings": {
            "relaxation_length": relaxation,
            "offsets": {
                "yaw_rate": s.offsets.yaw_rate,
                "lateral_acceleration": s.offsets.lateral_acceleration,
                "steering": s.offsets.steering,
            },
            "min_speed_mps": s.v_min,
            "min_segment_s": s.min_segment,
            "sideslip_noise_rad": s.sideslip_noise,
        },
        "vehicle": {
            "m": id.physical.m, "iz": id.physical.iz, "lf": id.physical.lf,
            "lr": id.physical.lr, "cf": id.physical.cf, "cr": id.physical.cr,
        },
        "estimates": estimates,
        "fit": {
            "identification": prediction(&id.prediction, e.t),
            "residual_rows": id.rows,
            "parameters": id.parameters,
            "noise_std_yaw_rate_radps": id.noise_std.0,
            "noise_std_lateral_acceleration_mps2": id.noise_std.1,
            "noise_std_sideslip_rad": id.beta_noise_std,
            "s2": id.s2,
            "residual_autocorrelation_lag1": id.residual_autocorrelation,
            "newey_west_lag": id.nw_lag,
            "lateral_acceleration_kinematic_scale": id.kinematic.map(|k| k.scale),
            "lateral_acceleration_kinematic_offset_mps2": id.kinematic.map(|k| k.offset),
            "roll_source": e.roll.map(|r| r.source),
            "roll_gradient_rad_per_mps2": e.roll.map(|r| r.gradient),
            "roll_rate_offset_radps": e.roll.and_then(|r| r.rate_offset),
            "iterations": id.iterations,
            "start_costs": id.start_costs,
        },
        "validation": match (val, e.t_val) {
            (Some(v), Some(t)) => prediction(v, t),
            _ => Value::Null,
        },
    })
}
