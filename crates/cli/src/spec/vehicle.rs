//! `[vehicle]`: one of the simulator's book presets plus overrides of the
//! bicycle-model parameters.  The same resolved parameter set feeds the
//! linear design model (`lpvev_lpv::model::BicycleParams`) and the
//! nonlinear simulator (`lpvev_vehicle::VehicleParams`), so a design and
//! its validation never disagree on a number.
//!
//! ```toml
//! [vehicle]
//! preset = "egv_ch2"      # egv_ch2 | egv_ch4 | car_ch5 | car_ch6 | fwia_ch7 | cr_vehicle2
//!                          # | cr_vehicle3 | cr_vehicle3_mb | sedan_c_class | egv_ch2_rp (roll/pitch body)
//! m = "880 kg"            # optional overrides, SI or with a unit
//! cf = "55400 N/rad"
//! ```
//!
//! Without a preset, the six bicycle parameters alone (`m`, `iz`, `lf`,
//! `lr`, `cf`, `cr`, e.g. the `vehicle.toml` of `lpvev identify`) are a
//! design model: [`VehicleSpec::resolve`] accepts them for a design;
//! [`VehicleSpec::resolve_plant`] (the simulator's vehicle) refuses them.

use lpvev_vehicle::{presets, VehicleParams};
use serde::{Deserialize, Serialize};

use super::quantity::{positive, Dim, Quantity};
use super::SpecError;

/// A preset's constructor.
type Preset = fn() -> VehicleParams;

/// The preset names and their constructors.
const PRESETS: &[(&str, Preset)] = &[
    ("egv_ch2", presets::egv_ch2),
    ("egv_ch4", presets::egv_ch4),
    ("car_ch5", presets::car_ch5),
    ("car_ch6", presets::car_ch6),
    ("fwia_ch7", presets::fwia_ch7),
    ("cr_vehicle2", presets::cr_vehicle2),
    ("cr_vehicle3", presets::cr_vehicle3),
    ("cr_vehicle3_mb", presets::cr_vehicle3_mb),
    ("sedan_c_class", presets::sedan_c_class),
    ("egv_ch2_rp", presets::egv_ch2_rp),
];

/// A vehicle: a preset of the simulator with overrides, or a full
/// parameter table.
///
/// * `preset = "…"`: the unit-aware overrides `m`, `iz`, `lf`, `lr`, `cf`,
///   `cr` below, plus any other field of the simulator's `VehicleParams`
///   (SI, its field names and sub-tables: `h_cg = 0.5`,
///   `[vehicle.tyre_front] …`) replacing the preset's value.  An override of
///   `m`, `lf` or `lr` changes the static axle loads; the tyres keep their
///   stiffness per unit load, so `C_f`, `C_r` follow unless `cf`, `cr` are
///   given too.
/// * no `preset`: every field of `VehicleParams` (the simulator's TOML
///   form of a preset); `m`, `iz`, `lf`, `lr` may carry units.
/// * no `preset` and only `m`, `iz`, `lf`, `lr`, `cf`, `cr`: a bicycle
///   table, the design model of the bicycle-layout recipes; the
///   simulator refuses it ([`VehicleSpec::resolve_plant`]).
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
pub struct VehicleSpec {
    /// Preset name: `egv_ch2` (chapters 2–3 electric ground vehicle, 880 kg),
    /// `egv_ch4`, `car_ch5`, `car_ch6` (1500 kg passenger car), `fwia_ch7`
    /// (four-wheel-independent-actuated EV), `cr_vehicle2` (CommonRoad),
    /// and with the roll/pitch body `cr_vehicle3`, `cr_vehicle3_mb`
    /// (CommonRoad VW Vanagon), `sedan_c_class` (C-segment saloon) and
    /// `egv_ch2_rp` (the chapters 2–3 vehicle on the roll/pitch body).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// Mass `m` `[kg]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub m: Option<Quantity>,
    /// Yaw inertia `I_z` [kg·m²].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iz: Option<Quantity>,
    /// CG to front axle `l_f` `[m]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lf: Option<Quantity>,
    /// CG to rear axle `l_r` `[m]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lr: Option<Quantity>,
    /// Front axle cornering stiffness `C_f` [N/rad] (both tyres).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cf: Option<Quantity>,
    /// Rear axle cornering stiffness `C_r` [N/rad] (both tyres).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cr: Option<Quantity>,
    /// Any other field of `VehicleParams` (SI).
    #[serde(flatten)]
    pub fields: toml::Table,
}

/// Replaces fields of `base` by those of `top` (tables merge key by key,
/// a one-key table — an enum variant — is replaced whole) and reads the
/// result back as `T`; errors are named `{prefix}.…`.
pub fn overlay<T>(prefix: &str, base: &T, top: &toml::Table) -> Result<T, SpecError>
where
    T: Serialize + serde::de::DeserializeOwned + Clone,
{
    if top.is_empty() {
        return Ok(base.clone());
    }
    let text =
        toml::to_string(base).map_err(|e| SpecError::field(prefix, "(table)", e.to_string()))?;
    let mut table: toml::Table =
        toml::from_str(&text).map_err(|e| SpecError::field(prefix, "(table)", e.to_string()))?;
    merge(&mut table, top);
    from_table(prefix, table, top)
}

fn merge(base: &mut toml::Table, top: &toml::Table) {
    for (k, v) in top {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(t))
                if b.len() > 1 || t.keys().all(|k| b.contains_key(k)) =>
            {
                merge(b, t)
            }
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// The dotted path of `key` inside `t`, if present.
fn locate(t: &toml::Table, key: &str) -> Option<String> {
    if t.contains_key(key) {
        return Some(key.to_string());
    }
    t.iter().find_map(|(k, v)| match v {
        toml::Value::Table(sub) => locate(sub, key).map(|p| format!("{k}.{p}")),
        _ => None,
    })
}

/// The dotted path of a string value `v` inside `t`, if present.
fn locate_string(t: &toml::Table, v: &str) -> Option<String> {
    t.iter().find_map(|(k, x)| match x {
        toml::Value::String(s) if s == v => Some(k.clone()),
        toml::Value::Table(sub) => locate_string(sub, v).map(|p| format!("{k}.{p}")),
        _ => None,
    })
}

/// The value at a dotted path of `t`, as written.
fn lookup(t: &toml::Table, path: &str) -> Option<String> {
    let (head, rest) = match path.split_once('.') {
        Some((h, r)) => (h, Some(r)),
        None => (path, None),
    };
    match (t.get(head)?, rest) {
        (toml::Value::Table(sub), Some(r)) => lookup(sub, r),
        (toml::Value::Table(_), None) => Some("(table)".into()),
        (v, None) => Some(v.to_string()),
        _ => None,
    }
}

fn from_table<T: serde::de::DeserializeOwned>(
    prefix: &str,
    table: toml::Table,
    written: &toml::Table,
) -> Result<T, SpecError> {
    toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| {
            let msg = e.message().trim().to_string();
            // Name the offending key when the message quotes one.
            let key = msg
                .split('`')
                .nth(1)
                .and_then(|k| locate(written, k))
                // Or a string value of the wrong type.
                .or_else(|| {
                    msg.split('"')
                        .nth(1)
                        .and_then(|v| locate_string(written, v))
                })
                .map(|p| format!("{prefix}.{p}"))
                .unwrap_or_else(|| prefix.to_string());
            let value = key
                .strip_prefix(&format!("{prefix}."))
                .and_then(|p| lookup(written, p))
                .unwrap_or_else(|| "(table)".to_string());
            SpecError::field(&key, value, msg)
        })
}

/// The `name` of the parameter set of a bicycle table.
pub const BICYCLE_TABLE: &str = "bicycle table (no preset)";

impl VehicleSpec {
    /// Whether this is a bicycle table: no preset, no other field, and
    /// all six bicycle parameters.
    pub fn is_bicycle_table(&self) -> bool {
        self.preset.is_none()
            && self.fields.is_empty()
            && [&self.m, &self.iz, &self.lf, &self.lr, &self.cf, &self.cr]
                .iter()
                .all(|q| q.is_some())
    }

    /// As [`VehicleSpec::resolve`], for the simulator: a bicycle table is
    /// refused (the simulator needs tyres, track, steering and drive).
    pub fn resolve_plant(&self) -> Result<VehicleParams, SpecError> {
        if self.is_bicycle_table() {
            return Err(SpecError::field(
                "vehicle.preset",
                "(missing)",
                "the simulator needs the whole vehicle (tyres, track, steering, drive), not only the bicycle \
                 parameters m, iz, lf, lr, cf, cr: add preset = \"…\" (these values then override it)",
            ));
        }
        self.resolve()
    }

    /// The parameter set of a bicycle table: `m`, `iz`, `lf`, `lr` and the
    /// axle stiffnesses on the carrier `egv_ch2` (its other fields are
    /// never read for a design: [`bicycle_of`] reads only these six).
    fn bicycle_table(&self) -> Result<VehicleParams, SpecError> {
        let get = |q: &Option<Quantity>, name: &str, dim| -> Result<f64, SpecError> {
            let q = q.as_ref().ok_or_else(|| {
                SpecError::field(
                    &format!("vehicle.{name}"),
                    "(missing)",
                    "a bicycle table needs it",
                )
            })?;
            positive(q, &format!("vehicle.{name}"), dim)
        };
        let mut p = presets::egv_ch2();
        p.name = BICYCLE_TABLE.into();
        p.m = get(&self.m, "m", Dim::Mass)?;
        p.iz = get(&self.iz, "iz", Dim::Inertia)?;
        p.lf = get(&self.lf, "lf", Dim::Length)?;
        p.lr = get(&self.lr, "lr", Dim::Length)?;
        let cf = get(&self.cf, "cf", Dim::Stiffness)?;
        let cr = get(&self.cr, "cr", Dim::Stiffness)?;
        validated(p.with_axle_stiffness(cf, cr))
    }

    /// The simulator's parameter set with the overrides applied and
    /// validated (a bicycle table: see [`VehicleSpec::is_bicycle_table`]).
    pub fn resolve(&self) -> Result<VehicleParams, SpecError> {
        if self.is_bicycle_table() {
            return self.bicycle_table();
        }
        let get = |q: &Option<Quantity>, name: &str, dim| -> Result<Option<f64>, SpecError> {
            q.as_ref()
                .map(|q| positive(q, &format!("vehicle.{name}"), dim))
                .transpose()
        };
        let m = get(&self.m, "m", Dim::Mass)?;
        let iz = get(&self.iz, "iz", Dim::Inertia)?;
        let lf = get(&self.lf, "lf", Dim::Length)?;
        let lr = get(&self.lr, "lr", Dim::Length)?;
        let mut p = match &self.preset {
            Some(name) => {
                let Some((_, make)) = PRESETS.iter().find(|(n, _)| n == name) else {
                    return Err(SpecError::field(
                        "vehicle.preset",
                        format!("\"{name}\""),
                        format!(
                            "unknown preset; known: {}",
                            PRESETS
                                .iter()
                                .map(|(n, _)| *n)
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    ));
                };
                overlay("vehicle", &make(), &self.fields)?
            }
            None => {
                if self.fields.is_empty() {
                    let missing: Vec<&str> = [
                        (&self.m, "m"),
                        (&self.iz, "iz"),
                        (&self.lf, "lf"),
                        (&self.lr, "lr"),
                        (&self.cf, "cf"),
                        (&self.cr, "cr"),
                    ]
                    .iter()
                    .filter(|(q, _)| q.is_none())
                    .map(|(_, n)| *n)
                    .collect();
                    return Err(SpecError::field(
                        "vehicle.preset",
                        "(missing)",
                        format!(
                            "give a preset, every field of the parameter set, or the six bicycle parameters \
                             m, iz, lf, lr, cf, cr (missing: {})",
                            missing.join(", ")
                        ),
                    ));
                }
                let mut t = self.fields.clone();
                for (k, v) in [("m", m), ("iz", iz), ("lf", lf), ("lr", lr)] {
                    if let Some(v) = v {
                        t.insert(k.into(), toml::Value::Float(v));
                    }
                }
                from_table("vehicle", t, &self.fields)?
            }
        };
        if let Some(m) = m {
            p.m = m;
        }
        if let Some(iz) = iz {
            p.iz = iz;
        }
        if let Some(lf) = lf {
            p.lf = lf;
        }
        if let Some(lr) = lr {
            p.lr = lr;
        }
        let cf = get(&self.cf, "cf", Dim::Stiffness)?;
        let cr = get(&self.cr, "cr", Dim::Stiffness)?;
        if cf.is_some() || cr.is_some() {
            let (cf0, cr0) = (p.cf(), p.cr());
            p = p.with_axle_stiffness(cf.unwrap_or(cf0), cr.unwrap_or(cr0));
        }
        validated(p)
    }
}

/// `p` after the simulator's `validate()` (errors name `vehicle.<field>`).
fn validated(p: VehicleParams) -> Result<VehicleParams, SpecError> {
    p.validate().map_err(|e| match e {
        lpvev_vehicle::VehicleError::InvalidParameter {
            field,
            value,
            reason,
        } => SpecError::field(&format!("vehicle.{field}"), format!("{value}"), reason),
        other => SpecError::field("vehicle", p.name.clone(), other.to_string()),
    })?;
    Ok(p)
}

/// The bicycle-model parameters of the design model (`C_f`, `C_r` at the
/// static loads of the simulator's tyres).
pub use lpvev_apps::design_model::bicycle as bicycle_of;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_reach_the_design_model() {
        let spec = VehicleSpec {
            preset: Some("car_ch6".into()),
            m: Some(Quantity::Text("1.6 t".into())),
            cf: Some(Quantity::Si(50_000.0)),
            ..Default::default()
        };
        let p = spec.resolve().unwrap();
        let b = bicycle_of(&p);
        assert_eq!(b.m, 1600.0);
        assert!((b.cf - 50_000.0).abs() < 1e-6 * 50_000.0);
        // C_r follows the heavier car at the same stiffness per unit load.
        let base = bicycle_of(&presets::car_ch6());
        assert!((b.cr / base.cr - 1600.0 / 1500.0).abs() < 1e-9);
    }

    #[test]
    fn a_bicycle_table_is_the_design_model_and_is_refused_by_the_simulator() {
        let text = "m = \"1.2 t\"\niz = 1500.0\nlf = 1.1\nlr = \"140 cm\"\ncf = 60000.0\ncr = \"1000 N/deg\"\n";
        let spec: VehicleSpec = toml::from_str(text).unwrap();
        assert!(spec.is_bicycle_table());
        let b = bicycle_of(&spec.resolve().unwrap());
        // The table as written, converted by hand.
        let want = [
            1200.0,
            1500.0,
            1.1,
            1.4,
            60_000.0,
            1000.0 * 180.0 / std::f64::consts::PI,
        ];
        let got = [b.m, b.iz, b.lf, b.lr, b.cf, b.cr];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() <= 1e-12 * w, "{g} vs {w}");
        }
        let e = spec.resolve_plant().unwrap_err();
        assert_eq!(e.field, "vehicle.preset");
        assert!(e.reason.contains("simulator"), "{e}");
        // Five of six: the missing one is named.
        let spec: VehicleSpec =
            toml::from_str("m = 1.0\niz = 1.0\nlf = 1.0\nlr = 1.0\ncf = 1.0\n").unwrap();
        let e = spec.resolve().unwrap_err();
        assert!(e.reason.contains("missing: cr"), "{e}");
        let spec: VehicleSpec =
            toml::from_str("m = 1.0\niz = -1.0\nlf = 1.0\nlr = 1.0\ncf = 1.0\ncr = 1.0\n").unwrap();
        assert_eq!(spec.resolve().unwrap_err().field, "vehicle.iz");
    }

    #[test]
    fn unknown_presets_and_bad_values_are_named() {
        let e = VehicleSpec {
            preset: Some("tesla".into()),
            ..Default::default()
        }
        .resolve()
        .unwrap_err();
        assert_eq!(e.field, "vehicle.preset");
        assert!(e.reason.contains("egv_ch2"));
        let e = VehicleSpec {
            preset: Some("egv_ch2".into()),
            iz: Some(Quantity::Si(-3.0)),
            ..Default::default()
        }
        .resolve()
        .unwrap_err();
        assert_eq!(e.field, "vehicle.iz");
    }
}
