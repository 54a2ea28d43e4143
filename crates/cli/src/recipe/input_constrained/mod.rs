//! `input_constrained`: the input-constrained gain-scheduled yaw
//! controller (Thm 7.2) of the Table 7.1 vehicle
//! (`lpvev_apps::ch7::model::DesignData`) on the rectangle polytope of
//! `[scheduling]`'s speed range: `γ₁ = gamma1_factor · γ₁*`.  `design
//! --json` reports `gamma_over_true_peak` of `γ₂` against the 27 corner
//! plants over the premise rectangle (docs/theory/ch7.md#tightness).
//!
//! `simulate` ([`simulate`]) runs the chapter-7 controller stack (yaw
//! moment and torque allocation), `export` ([`export`]) writes the vertex
//! gains and the yaw-moment law; it has no `replay`.

pub mod export;
pub mod simulate;

use std::path::Path;

use lpvev_apps::ch7;
use lpvev_lpv::synthesis::input_constrained::{
    corner_tightness, gamma1_min, input_constrained, Channel, InputConstraint,
};
use serde::{Deserialize, Serialize};

use super::design_file::{rows_of, AnyDesign, DetailedDesign};
use super::detailed::{assemble, bad_spec, detailed_methods, failed, speed_range, step, Certified};
use super::{detailed, field_message, DesignSpec, Exported, Recipe, RecipeOptions, Simulated};
use crate::error::CliError;
use crate::recipe::wrong_spec;
use crate::recipe::Settings;
use crate::spec::scenario::Scenario;
use crate::spec::SpecError;

/// `[recipe]` of an `input_constrained` spec.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Input bound `u_max` (> 0, in the design's input units); default Table 7.1's.
    pub u_max: Option<f64>,
    /// `γ₁` relative to the smallest feasible `γ₁*` (≥ 1); default 1.5.
    pub gamma1_factor: Option<f64>,
}

impl Settings for Spec {
    /// Validates `u_max > 0` and `gamma1_factor ≥ 1`.
    fn validate(&self) -> Result<(), SpecError> {
        let number = |v: Option<f64>, field: &str, ok: fn(f64) -> bool, why: &str| match v {
            Some(x) if !(x.is_finite() && ok(x)) => Err(SpecError::field(
                &format!("recipe.{field}"),
                format!("{x}"),
                why.to_string(),
            )),
            _ => Ok(()),
        };
        number(self.u_max, "u_max", |x| x > 0.0, "must be finite and > 0")?;
        number(
            self.gamma1_factor,
            "gamma1_factor",
            |x| x >= 1.0,
            "must be finite and ≥ 1",
        )
    }
}

/// The recipe's own keys of its design file (beside the envelope and the
/// gains `Kⱼ`).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Data {
    /// The smallest feasible `γ₁*`.
    pub gamma1_star: f64,
    /// The `γ₁` designed for (`gamma1_factor · γ₁*`).
    pub gamma1: f64,
    /// `γ₁ / γ₁*`.
    pub gamma1_factor: f64,
    /// The input bound `u_max` [N·m] (> 0).
    pub u_max: f64,
    /// The certified peak of the yaw moment [N·m] (≤ `u_max`).
    pub input_peak: f64,
}

/// Premise grid points per axis of the tightness sweep of `γ₂`.
const TIGHTNESS_POINTS: usize = 11;

/// The recipe.
pub struct InputConstrained;

/// The registry's instance.
pub static RECIPE: InputConstrained = InputConstrained;

/// Runs Thm 7.2 at `γ₁ = factor · γ₁*`.
fn certified(spec: &DesignSpec, s: &Spec) -> Result<Certified, CliError> {
    let options = spec.options.resolve().map_err(bad_spec)?;
    let (v_min, v_max) = speed_range(spec)?;
    let mut data = ch7::model::DesignData {
        v_range: (v_min, v_max),
        ..ch7::model::DesignData::default()
    };
    if let Some(u) = &s.u_max {
        data.u_max = *u;
    }
    let factor = s.gamma1_factor.unwrap_or(1.5);
    let plant = data.plant();
    let c = InputConstraint {
        u_max: data.u_max,
        zeta: data.zeta,
    };
    let g1 = gamma1_min(&plant, &c, &options).map_err(failed)?;
    let d = input_constrained(&plant, &c, factor * g1, &options).map_err(failed)?;
    // γ₂ against the corner plants over the premise rectangle
    // (docs/theory/ch7.md#tightness).
    let tightness = corner_tightness(
        &plant,
        &d.gains,
        Channel::W,
        d.gamma2,
        TIGHTNESS_POINTS,
        &options.settings,
    )
    .map_err(failed)?;
    let range = d.map.speed_range().unwrap_or((0.0, 0.0));
    Ok(Certified {
        theorem: "Theorem 7.2 (input-constrained gain scheduling)".into(),
        map: format!("{:?}", d.map),
        range,
        gains_meaning: "Kⱼ per vertex ([k_β, k_r])",
        gains: d.gains.iter().map(rows_of).collect(),
        gamma: d.gamma2,
        beta: None,
        details: Box::new(Data {
            gamma1_star: g1,
            gamma1: d.gamma1,
            gamma1_factor: factor,
            u_max: data.u_max,
            input_peak: d.input_peak,
        }),
        sample_rate: None,
        grid_holds: d.grid_d.holds() && d.grid_w.holds(),
        grid_points: d.grid_d.points.len() + d.grid_w.points.len(),
        grid_summary: format!(
            "frozen loops: worst H∞ from d {} (≤ γ₁), from w {} (≤ γ₂); input peak {} ≤ u_max",
            d.grid_d.worst_hinf, d.grid_w.worst_hinf, d.input_peak
        ),
        lmi_margin: d.lmi_margin(),
        lmi: d.lmi,
        tightness: Some(tightness),
    })
}

/// The frozen loop of a design at `vx` (docs/theory/ch7.md#tightness):
/// the closed loop `w → z` (the channel `γ₂ = γ*` bounds) of a corner
/// plant of the Table 7.1 model rebuilt from the spec the file echoes,
/// with the file's gains, at the premises of the speed itself,
/// `(ρ₁, ρ₂) = (1/vx, 1/vx²)` (a point of the premise rectangle the sweep
/// covers), and at the worst at this speed of the 27 uncertainty corners.
fn frozen_loop(d: &DetailedDesign, design: &Path, vx: f64) -> Result<super::FrozenLoop, CliError> {
    use super::bicycle::frozen::{in_range, matrices, names};
    use lpvev_lpv::synthesis::input_constrained::{frozen_closed_loop, uncertainty_corners};
    let input = |message: String| CliError::Input {
        path: design.to_path_buf(),
        message,
    };
    let (v_min, v_max) = (d.scheduling.v_min_mps, d.scheduling.v_max_mps);
    in_range((v_min, v_max), design, vx)?;
    let Some(s) = d.spec.recipe.settings::<Spec>() else {
        return Err(wrong_spec(&d.spec, &RECIPE));
    };
    let mut data = ch7::model::DesignData {
        v_range: (v_min, v_max),
        ..ch7::model::DesignData::default()
    };
    if let Some(u) = &s.u_max {
        data.u_max = *u;
    }
    let plant = data.plant();
    let gains = matrices(&d.data.gains, design)?;
    let eta = plant.map.weights(&[vx]).map_err(|e| input(e.to_string()))?;
    let (n, system) = crate::recipe::detailed::worst_of(uncertainty_corners(), |&n| {
        let sys = plant
            .corner(n, Channel::W)
            .and_then(|p| frozen_closed_loop(&p, &gains, &eta))
            .map_err(|e| input(e.to_string()))?;
        Ok::<_, CliError>((sys.hinf_norm().map_err(|e| input(e.to_string()))?, sys))
    })?
    .ok_or_else(|| input("no uncertainty corner".into()))?;
    let nx = system.a().nrows();
    Ok(super::FrozenLoop {
        what: format!(
            "closed loop (A + B K, B_w, C + D K, D_w) of the corner plant N = ({}, {}, {}), the worst at this speed \
             of the 27 uncertainty corners, with K = Σ ηⱼ Kⱼ at the premises (ρ₁, ρ₂) = (1/vx, 1/vx²) of the speed \
             (a point of the premise rectangle the design covers): the channel w → z whose H∞ norm γ* = γ₂ bounds",
            n[0], n[1], n[2]
        ),
        states: if nx == 2 {
            vec!["beta".into(), "r".into()]
        } else {
            names("x", nx)
        },
        inputs: names("w", system.b().ncols()),
        outputs: names("z", system.c().nrows()),
        system,
        vx,
        gamma: d.gamma,
    })
}

impl Recipe for InputConstrained {
    fn fmu_block(
        &self,
        any: &AnyDesign,
        design: &Path,
    ) -> Result<crate::fmu::block::Block, CliError> {
        Ok(crate::fmu::block::input_constrained(detailed(
            self, any, design,
        )?))
    }

    fn name(&self) -> &'static str {
        "input_constrained"
    }

    detailed_methods!();

    fn runs_with(&self) -> &'static str {
        "; an input_constrained design runs with simulate and export"
    }

    fn design(&self, spec: &DesignSpec) -> Result<AnyDesign, CliError> {
        let Some(s) = spec.recipe.settings::<Spec>() else {
            return Err(wrong_spec(spec, self));
        };
        let f = assemble(self, spec, certified(spec, s)?)?;
        Ok(AnyDesign::Detailed(Box::new(f)))
    }

    fn check_data(&self, d: &DetailedDesign) -> Result<(), String> {
        simulate::gains_of(d).map_err(field_message)?;
        simulate::own(d).map(|_| ()).map_err(field_message)
    }

    fn simulate(
        &self,
        s: &Scenario,
        any: &AnyDesign,
        _observer: Option<&AnyDesign>,
        _options: &RecipeOptions,
        design: &Path,
    ) -> Result<Simulated, CliError> {
        let c = simulate::run_case(s, detailed(self, any, design)?)?;
        Ok(Simulated {
            trace: c.trace,
            metrics: c.metrics,
            figure: ("traces", c.figure),
            extra: c.extra,
        })
    }

    fn export(
        &self,
        any: &AnyDesign,
        design: &Path,
        period: Option<f64>,
        _max_blend_error: f64,
    ) -> Result<Exported, CliError> {
        let d = detailed(self, any, design)?;
        let step = step(
            "static",
            period,
            "static yaw-moment law: nothing integrates, it runs at any sample period".into(),
        );
        Ok(Exported {
            header: export::c_header(d)?,
            module: export::rust_module(d)?,
            step,
        })
    }

    fn campaign_metric(&self, _any: &AnyDesign) -> &'static str {
        // The RMS yaw-rate tracking error of the chapter-7 run.
        "rms_yaw_error_radps"
    }
}
