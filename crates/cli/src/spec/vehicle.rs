//! `[vehicle]`: one of the simulator's book presets plus overrides of the
//! bicycle-model parameters.  The same resolved parameter set feeds the
//! linear design model (`lpvev_lpv::model::BicycleParams`) and the
//! nonlinear simulator (`lpvev_vehicle::VehicleParams`), so a design and
//! its validation never disagree on a number.
//!
//! ```toml
//! [vehicle]
//! preset = "egv_ch2"      # egv_ch2 | egv_ch4 | car_ch5 | car_ch6 | fwia_ch7 | cr_vehicle2
//! m = "880 kg"            # optional overrides, SI or with a unit
//! cf = "55400 N/rad"
//! ```

use lpvev_lpv::model::BicycleParams;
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
];

/// A vehicle: a preset of the simulator and overrides of its bicycle-model
/// parameters.  An override of `m`, `lf` or `lr` changes the static axle
/// loads; the tyres keep their stiffness per unit load, so `C_f`, `C_r`
/// follow unless `cf`, `cr` are given too.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Preset name: `egv_ch2` (chapters 2–3 electric ground vehicle, 880 kg),
    /// `egv_ch4`, `car_ch5`, `car_ch6` (1500 kg passenger car), `fwia_ch7`
    /// (four-wheel-independent-actuated EV), `cr_vehicle2` (CommonRoad).
    pub preset: String,
    /// Mass `m` [kg].
    pub m: Option<Quantity>,
    /// Yaw inertia `I_z` [kg·m²].
    pub iz: Option<Quantity>,
    /// CG to front axle `l_f` [m].
    pub lf: Option<Quantity>,
    /// CG to rear axle `l_r` [m].
    pub lr: Option<Quantity>,
    /// Front axle cornering stiffness `C_f` [N/rad] (both tyres).
    pub cf: Option<Quantity>,
    /// Rear axle cornering stiffness `C_r` [N/rad] (both tyres).
    pub cr: Option<Quantity>,
}

impl VehicleSpec {
    /// The simulator's parameter set with the overrides applied and validated.
    pub fn resolve(&self) -> Result<VehicleParams, SpecError> {
        let Some((_, make)) = PRESETS.iter().find(|(n, _)| *n == self.preset) else {
            return Err(SpecError::field(
                "vehicle.preset",
                format!("\"{}\"", self.preset),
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
        let mut p = make();
        let get = |q: &Option<Quantity>, name: &str, dim| -> Result<Option<f64>, SpecError> {
            q.as_ref()
                .map(|q| positive(q, &format!("vehicle.{name}"), dim))
                .transpose()
        };
        if let Some(m) = get(&self.m, "m", Dim::Mass)? {
            p.m = m;
        }
        if let Some(iz) = get(&self.iz, "iz", Dim::Inertia)? {
            p.iz = iz;
        }
        if let Some(lf) = get(&self.lf, "lf", Dim::Length)? {
            p.lf = lf;
        }
        if let Some(lr) = get(&self.lr, "lr", Dim::Length)? {
            p.lr = lr;
        }
        let cf = get(&self.cf, "cf", Dim::Stiffness)?;
        let cr = get(&self.cr, "cr", Dim::Stiffness)?;
        if cf.is_some() || cr.is_some() {
            let (cf0, cr0) = (p.cf(), p.cr());
            p = p.with_axle_stiffness(cf.unwrap_or(cf0), cr.unwrap_or(cr0));
        }
        p.validate().map_err(|e| match e {
            lpvev_vehicle::VehicleError::InvalidParameter {
                field,
                value,
                reason,
            } => SpecError::field(&format!("vehicle.{field}"), format!("{value}"), reason),
            other => SpecError::field("vehicle", self.preset.clone(), other.to_string()),
        })?;
        Ok(p)
    }
}

/// The bicycle-model parameters of the design model (`C_f`, `C_r` at the
/// static loads of the simulator's tyres).
pub fn bicycle_of(p: &VehicleParams) -> BicycleParams {
    BicycleParams {
        m: p.m,
        iz: p.iz,
        lf: p.lf,
        lr: p.lr,
        cf: p.cf(),
        cr: p.cr(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_reach_the_design_model() {
        let spec = VehicleSpec {
            preset: "car_ch6".into(),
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
    fn unknown_presets_and_bad_values_are_named() {
        let e = VehicleSpec {
            preset: "tesla".into(),
            ..Default::default()
        }
        .resolve()
        .unwrap_err();
        assert_eq!(e.field, "vehicle.preset");
        assert!(e.reason.contains("egv_ch2"));
        let e = VehicleSpec {
            preset: "egv_ch2".into(),
            iz: Some(Quantity::Si(-3.0)),
            ..Default::default()
        }
        .resolve()
        .unwrap_err();
        assert_eq!(e.field, "vehicle.iz");
    }
}
