//! `state_feedback_quadratic`: quadratic gain-scheduled yaw-moment state
//! feedback `M_z = K(vx) [β, r]ᵀ` (Thm 1.3), performance `[β, r, ρ_u M_z]`
//! against `w = δ`, on the plant `BicycleParams::state_feedback_polytope`.
//! Its online block is `u = K(η) z` ([`super::bicycle`]).

use lpvev_lpv::analysis::PoleRegion;
use lpvev_lpv::synthesis::{state_feedback_quadratic, DesignOptions};
use serde::{Deserialize, Serialize};

use super::bicycle::{assemble, bicycle_methods, failed, feedback_parts, Context};
use super::design_file::AnyDesign;
use super::{DesignSpec, Recipe};
use crate::error::CliError;
use crate::recipe::wrong_spec;
use crate::recipe::Settings;
use crate::spec::SpecError;

/// Default weight `ρ_u` of `M_z` in the state-feedback performance output.
pub const INPUT_WEIGHT: f64 = 1e-3;

/// `[recipe]` of a `state_feedback_quadratic` spec.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Weight `ρ_u` of `M_z` in the performance output [1/(N·m)], ≥ 0 (0
    /// only with a disk in `options.pole_region`); default 1e-3.
    pub input_weight: Option<f64>,
}

/// Checks `recipe.input_weight` (finite, ≥ 0) of a state-feedback spec;
/// whether 0 is meaningful depends on the pole region
/// ([`validate_zero_weight`]).
pub fn validate_weight(w: Option<f64>) -> Result<(), SpecError> {
    match w {
        Some(w) if !(w.is_finite() && w >= 0.0) => Err(SpecError::field(
            "recipe.input_weight",
            format!("{w}"),
            "must be finite and ≥ 0",
        )),
        _ => Ok(()),
    }
}

/// Whether `region` bounds the modulus of the poles (it is or contains a disk).
fn bounds_modulus(region: &PoleRegion) -> bool {
    match region {
        PoleRegion::Disk { .. } => true,
        PoleRegion::Intersection(parts) => parts.iter().any(bounds_modulus),
        _ => false,
    }
}

/// `recipe.input_weight = 0` leaves `M_z` out of the performance output:
/// without a bounded pole region the `L₂`-gain optimum is approached only
/// by gains that grow without bound (docs/theory/ch1.md#input-weight), so
/// it needs `options.pole_region.disk_radius`.
pub fn validate_zero_weight(w: Option<f64>, options: &DesignOptions) -> Result<(), SpecError> {
    let bounded = options.pole_region.as_ref().is_some_and(bounds_modulus);
    if w == Some(0.0) && !bounded {
        return Err(SpecError::field(
            "recipe.input_weight",
            "0",
            "0 needs a bounded pole region (options.pole_region.disk_radius): without one M_z is not weighed and the optimum needs an unbounded gain; give input_weight > 0 or a disk",
        ));
    }
    Ok(())
}

impl Settings for Spec {
    /// Validates the input weight.
    fn validate(&self) -> Result<(), SpecError> {
        validate_weight(self.input_weight)
    }
}

/// The recipe.
pub struct StateFeedbackQuadratic;

/// The registry's instance.
pub static RECIPE: StateFeedbackQuadratic = StateFeedbackQuadratic;

impl Recipe for StateFeedbackQuadratic {
    fn name(&self) -> &'static str {
        "state_feedback_quadratic"
    }

    fn validate(&self, spec: &DesignSpec, options: &DesignOptions) -> Result<(), SpecError> {
        let w = spec.recipe.settings::<Spec>().and_then(|s| s.input_weight);
        validate_zero_weight(w, options)
    }

    fn design(&self, spec: &DesignSpec) -> Result<AnyDesign, CliError> {
        let Some(s) = spec.recipe.settings::<Spec>() else {
            return Err(wrong_spec(spec, self));
        };
        let ctx = Context::of(spec)?;
        let w = s.input_weight.unwrap_or(INPUT_WEIGHT);
        let plant = feedback_plant(&ctx, s)?;
        let d = state_feedback_quadratic(&plant, &ctx.options).map_err(failed)?;
        let f = assemble(self, spec, &ctx, feedback_parts(plant, d, w))?;
        Ok(AnyDesign::Bicycle(Box::new(f)))
    }

    fn has_frozen_loop(&self) -> bool {
        true
    }

    fn frozen_loop(
        &self,
        any: &AnyDesign,
        design: &std::path::Path,
        vx: f64,
    ) -> Result<super::FrozenLoop, CliError> {
        super::bicycle::frozen::of::<Spec>(self, any, design, vx, |ctx, s| {
            Ok((feedback_plant(ctx, s)?, None))
        })
    }

    bicycle_methods!();
}

/// The polytopic plant of the design (no LMI solved).
fn feedback_plant(ctx: &Context, s: &Spec) -> Result<lpvev_lpv::PolytopicSystem, CliError> {
    let w = s.input_weight.unwrap_or(INPUT_WEIGHT);
    let plant = ctx
        .bicycle
        .state_feedback_polytope(ctx.sched.map.clone(), w)
        .map_err(failed)?;
    Ok(plant)
}
