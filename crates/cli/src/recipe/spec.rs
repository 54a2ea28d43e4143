//! The design spec of `lpvev design SPEC -o design.json`: the sections
//! every recipe shares ([`crate::spec::design`]) and the `[recipe]` table
//! of the selected recipe ([`RecipeSpec`]).

use serde::{Deserialize, Serialize};

use super::RecipeSpec;
use crate::spec::design::{OptionsSpec, SchedulingSpec, UncertaintySpec};
use crate::spec::vehicle::VehicleSpec;
use crate::spec::SpecError;

/// A whole design spec.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// The vehicle whose bicycle model is designed for.
    pub vehicle: VehicleSpec,
    /// The scheduling parameter's range and the polytope around it.
    pub scheduling: SchedulingSpec,
    /// Parameter uncertainty the design is checked against (optional).
    #[serde(default)]
    pub uncertainty: UncertaintySpec,
    /// The design recipe and its own settings.
    pub recipe: RecipeSpec,
    /// Settings shared by the recipes (optional).
    #[serde(default)]
    pub options: OptionsSpec,
}

impl DesignSpec {
    /// Validates every section (errors name the field and value), then
    /// the recipe's checks across sections ([`super::Recipe::validate`]).
    pub fn validate(&self) -> Result<(), SpecError> {
        self.vehicle.resolve()?;
        self.scheduling.resolve()?;
        self.uncertainty.resolve()?;
        self.recipe.validate()?;
        let options = self.options.resolve()?;
        self.recipe.recipe().validate(self, &options)
    }
}
