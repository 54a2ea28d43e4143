//! `state_feedback_poly_quadratic`: poly-quadratic gain-scheduled
//! yaw-moment state feedback (Thm 1.4) for `|v̇x| ≤ scheduling.rate_max`,
//! the plant of [`super::state_feedback_quadratic`] with the parameter
//! rates.  Its online block is `u = K(η) z` ([`super::bicycle`]).

use lpvev_lpv::synthesis::{state_feedback_poly_quadratic, DesignOptions};
use serde::{Deserialize, Serialize};

use super::bicycle::{assemble, bicycle_methods, failed, feedback_parts, Context};
use super::design_file::AnyDesign;
use super::state_feedback_quadratic::{validate_weight, validate_zero_weight, INPUT_WEIGHT};
use super::{DesignSpec, Recipe};
use crate::error::CliError;
use crate::recipe::wrong_spec;
use crate::recipe::Settings;
use crate::spec::SpecError;

/// `[recipe]` of a `state_feedback_poly_quadratic` spec.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Weight `ρ_u` of `M_z` [1/(N·m)], > 0 (Thm 1.4 takes no pole region,
    /// so 0 degenerates); default 1e-3.
    pub input_weight: Option<f64>,
    /// Values of the scalar `τ` tried in turn; default 1e-4 … 10 (one per decade).
    pub taus: Option<Vec<f64>>,
}

impl Settings for Spec {
    /// Validates the input weight and the `τ` values.
    fn validate(&self) -> Result<(), SpecError> {
        validate_weight(self.input_weight)?;
        if let Some(taus) = &self.taus {
            if taus.is_empty() {
                return Err(SpecError::field(
                    "recipe.taus",
                    "[]",
                    "needs at least one value",
                ));
            }
            if let Some(t) = taus.iter().find(|t| !(t.is_finite() && **t > 0.0)) {
                return Err(SpecError::field(
                    "recipe.taus",
                    format!("{t}"),
                    "every τ must be finite and > 0",
                ));
            }
        }
        Ok(())
    }
}

/// The recipe.
pub struct StateFeedbackPolyQuadratic;

/// The registry's instance.
pub static RECIPE: StateFeedbackPolyQuadratic = StateFeedbackPolyQuadratic;

impl Recipe for StateFeedbackPolyQuadratic {
    fn name(&self) -> &'static str {
        "state_feedback_poly_quadratic"
    }

    fn validate(&self, spec: &DesignSpec, options: &DesignOptions) -> Result<(), SpecError> {
        if options.pole_region.is_some() {
            return Err(SpecError::field(
                "options.pole_region",
                "(set)",
                "not supported by state_feedback_poly_quadratic (Thm 1.4); use state_feedback_quadratic",
            ));
        }
        // Thm 1.4 takes no pole region, so ρ_u = 0 always degenerates.
        let w = spec.recipe.settings::<Spec>().and_then(|s| s.input_weight);
        validate_zero_weight(w, options)
    }

    fn design(&self, spec: &DesignSpec) -> Result<AnyDesign, CliError> {
        let Some(s) = spec.recipe.settings::<Spec>() else {
            return Err(wrong_spec(spec, self));
        };
        let mut ctx = Context::of(spec)?;
        let w = s.input_weight.unwrap_or(INPUT_WEIGHT);
        if let Some(t) = &s.taus {
            ctx.options.taus = t.clone();
        }
        let plant = feedback_plant(&ctx, s)?;
        let d = state_feedback_poly_quadratic(&plant, &ctx.options).map_err(failed)?;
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
            if let Some(t) = &s.taus {
                ctx.options.taus = t.clone();
            }
            Ok((feedback_plant(ctx, s)?, None))
        })
    }

    bicycle_methods!();
}

/// The polytopic plant of the design (no LMI solved).
fn feedback_plant(ctx: &Context, s: &Spec) -> Result<lpvev_lpv::PolytopicSystem, CliError> {
    let w = s.input_weight.unwrap_or(INPUT_WEIGHT);
    let rate = ctx.sched.rate_max;
    let plant = ctx
        .bicycle
        .state_feedback_polytope(ctx.sched.map.clone(), w)
        .and_then(|p| p.with_parameter_rates(&[(-rate, rate)]))
        .map_err(failed)?;
    Ok(plant)
}
