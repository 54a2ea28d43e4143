//! Design files of format 1 (`"lpvev-design/1"`, written by lpvev before
//! the one envelope): read by moving their keys to where format 2 keeps
//! them.  The digest of such a file is checked on its own text
//! ([`crate::integrity::check`]) before it is migrated, and a run folder
//! keeps that text ([`super::Design::source`]).
//!
//! | format 1 | format 2 |
//! |---|---|
//! | `details.K` (the detailed layout) | `K` |
//! | `details.sample_rate` | `certificate.sample_rate` |
//! | `scheduling.polytope` (the bicycle layout) | the same, and `scheduling.map`: the map of that polytope and range, as text |
//! | `certificate` without `grid_summary` (the bicycle layout) | `grid_summary` from `grid_points`, `grid_worst_hinf` and `grid_worst_spectral_abscissa` ([`grid_summary`]) |
//! | `certificate.tau = null`, `certificate.robustness = null` | absent |

use serde_json::{Map, Value};

use crate::spec::design::Polytope;

/// The format tag of format 1.
pub const FORMAT: &str = "lpvev-design/1";

/// What the frozen-parameter verification of a bicycle-model design
/// checked, as its certificate's `grid_summary` says it.
pub fn grid_summary(points: usize, worst_hinf: f64, worst_abscissa: f64) -> String {
    format!(
        "{points} frozen loops: worst H∞ {worst_hinf} (≤ γ*), worst spectral abscissa {worst_abscissa} 1/s (< 0)"
    )
}

/// Rewrites the format-1 file `v` as format 2 (the message names the
/// field that stops it).
pub fn migrate(v: &mut Value) -> Result<(), String> {
    let top = v
        .as_object_mut()
        .ok_or("not a design file: expected a JSON object")?;
    top.insert("format".into(), Value::String(super::FORMAT.into()));
    let mut certificate = match top.remove("certificate") {
        Some(Value::Object(c)) => c,
        Some(other) => return Err(format!("field `certificate` = {other}: expected an object")),
        None => return Err("field `certificate`: missing".into()),
    };
    for key in ["tau", "robustness"] {
        if certificate.get(key) == Some(&Value::Null) {
            certificate.remove(key);
        }
    }
    match top.remove("details") {
        Some(Value::Object(details)) => lift_details(top, &mut certificate, details)?,
        Some(other) => return Err(format!("field `details` = {other}: expected an object")),
        None => bicycle(top, &mut certificate)?,
    }
    top.insert("certificate".into(), Value::Object(certificate));
    Ok(())
}

/// The detailed layout: `details.K` → `K`, `details.sample_rate` →
/// `certificate.sample_rate`.
fn lift_details(
    top: &mut Map<String, Value>,
    certificate: &mut Map<String, Value>,
    details: Map<String, Value>,
) -> Result<(), String> {
    for (k, x) in details {
        if k == "sample_rate" {
            certificate.insert(k, x);
        } else if top.contains_key(&k) || super::ENVELOPE_KEYS.contains(&k.as_str()) {
            return Err(format!(
                "field `details.{k}`: the key is also a top-level key; not a design file of format 1"
            ));
        } else {
            top.insert(k, x);
        }
    }
    Ok(())
}

/// The bicycle layout: the map as text and the verification summary.
fn bicycle(
    top: &mut Map<String, Value>,
    certificate: &mut Map<String, Value>,
) -> Result<(), String> {
    let sched = top
        .get_mut("scheduling")
        .and_then(Value::as_object_mut)
        .ok_or("field `scheduling`: expected an object")?;
    let polytope: Polytope =
        serde_json::from_value(sched.get("polytope").cloned().unwrap_or_default())
            .map_err(|e| format!("field `scheduling.polytope`: {e}"))?;
    let speed = |k: &str| {
        sched
            .get(k)
            .and_then(Value::as_f64)
            .ok_or(format!("field `scheduling.{k}`: expected a number"))
    };
    let map = polytope.map(speed("v_min_mps")?, speed("v_max_mps")?);
    sched.insert("map".into(), Value::String(format!("{map:?}")));
    if !certificate.contains_key("grid_summary") {
        let number = |k: &str| certificate.get(k).and_then(Value::as_f64);
        let points = certificate
            .get("grid_points")
            .and_then(Value::as_u64)
            .ok_or("field `certificate.grid_points`: expected a count")?;
        let (Some(hinf), Some(abscissa)) = (
            number("grid_worst_hinf"),
            number("grid_worst_spectral_abscissa"),
        ) else {
            return Err(
                "field `certificate`: expected `grid_worst_hinf` and `grid_worst_spectral_abscissa`"
                    .into(),
            );
        };
        let summary = grid_summary(points as usize, hinf, abscissa);
        certificate.insert("grid_summary".into(), Value::String(summary));
    }
    Ok(())
}
