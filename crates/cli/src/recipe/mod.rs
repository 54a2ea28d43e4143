//! The design recipes: one module per recipe, each implementing
//! [`Recipe`], and the registry [`RECIPES`] the generic commands
//! (`design`, `simulate`, `replay`, `export`, `campaign`) look them up in.
//!
//! A recipe owns its `[recipe]` spec type (read by [`Recipe::read_spec`]
//! and carried by [`RecipeSpec`]), its design, the data its design file
//! carries, its online block and what `simulate`, `replay` and `export`
//! do with it, its campaign metric and its own command-line options
//! ([`Recipe::augment_options`], carried by [`RecipeOptions`]); the
//! generic code holds them through [`erased`] and names no recipe.  The trait's
//! default methods answer "not applicable to this recipe"
//! ([`Recipe::not_applicable`]) in one place.
//!
//! The design file of a recipe has one of two layouts ([`Layout`]): the
//! chapter-1 designs (a bicycle model and gain per vertex,
//! [`crate::recipe::design_file::BicycleDesign`]; shared code in [`bicycle`]) or
//! gains with the recipe's own keys beside the envelope
//! ([`crate::recipe::design_file::DetailedDesign`]).
//!
//! Adding a recipe: its synthesis in `lpvev-lpv`, one module here and
//! one line in [`RECIPES`] (see CONTRIBUTING.md).

pub mod bicycle;
pub mod closed_loop;
pub mod codegen;
pub mod delayed_feedback;
pub mod design_file;
pub mod detailed;
pub mod erased;
pub mod fault_detector;
pub mod finite_frequency_observer;
pub mod finite_table;
pub mod gnss;
pub mod input_constrained;
pub mod kinematic;
pub mod log_replay;
pub mod measurements;
#[cfg(test)]
mod measurements_tests;
pub mod observer;
pub mod output_feedback;
pub mod sample_rate;
pub mod sideslip;
pub mod sliding_mode_observer;
mod spec;
pub mod state_feedback_poly_quadratic;
pub mod state_feedback_quadratic;
#[cfg(test)]
mod tests;

use std::path::Path;

use lpvev_apps::plot::Figure;
use lpvev_lpv::synthesis::DesignOptions;
use lpvev_vehicle::log::Trace;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::error::CliError;
use crate::recipe::codegen::ExportStep;
use crate::recipe::design_file::{AnyDesign, DetailedDesign};
use crate::recipe::log_replay::Replay;
use crate::recipe::sample_rate::{PoleRate, RangeMode};
use crate::recipe::sideslip::LoopObserver;
use crate::spec::columns::Columns;
use crate::spec::scenario::Scenario;
use crate::spec::SpecError;

pub use erased::Settings;
pub use spec::DesignSpec;

/// How a recipe's design file is laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// A bicycle model and a gain per vertex
    /// ([`crate::recipe::design_file::BicycleDesign`]).
    Bicycle,
    /// Gains and the recipe's own keys beside the envelope
    /// ([`crate::recipe::design_file::DetailedDesign`]).
    Detailed,
}

/// `[recipe]` of a design spec: which recipe designs the gains (`kind`,
/// a name in [`RECIPES`]) with its own settings, read by the recipe
/// ([`Recipe::read_spec`]) into its module's `Spec`.
#[derive(Clone)]
pub struct RecipeSpec {
    recipe: &'static dyn Recipe,
    settings: Box<dyn Settings>,
}

impl RecipeSpec {
    /// Reads `[recipe]` (a table with `kind` and the recipe's settings);
    /// the message names the key or the unknown `kind`.
    pub fn from_table(mut table: Value) -> Result<RecipeSpec, String> {
        let kind = match table.as_object_mut().map(|t| t.remove("kind")) {
            None => return Err("expected a table with `kind`".into()),
            Some(None) => return Err("missing field `kind`".into()),
            Some(Some(Value::String(k))) => k,
            Some(Some(other)) => {
                return Err(format!("field `kind` = {other}: expected a recipe name"))
            }
        };
        let Some(recipe) = named(&kind) else {
            return Err(format!(
                "unknown recipe kind `{kind}`, expected one of {}",
                names_where(|_| true)
            ));
        };
        let settings = recipe.read_spec(table)?;
        Ok(RecipeSpec { recipe, settings })
    }

    /// The recipe this spec selects.
    pub fn recipe(&self) -> &'static dyn Recipe {
        self.recipe
    }

    /// The recipe's name in the design file.
    pub fn name(&self) -> &'static str {
        self.recipe.name()
    }

    /// The settings as the recipe's own `Spec` type `S` (`None`: another
    /// recipe's spec).
    pub fn settings<S: 'static>(&self) -> Option<&S> {
        let typed: &dyn erased::Typed = self.settings.as_ref();
        typed.as_any().downcast_ref::<S>()
    }

    /// Validates the recipe's own numbers (errors name the field).
    pub fn validate(&self) -> Result<(), SpecError> {
        self.settings.validate()
    }

    /// `kind` and the settings, as the spec echoed in a design file.
    fn to_table(&self) -> Result<Map<String, Value>, serde_json::Error> {
        let mut table = Map::new();
        table.insert("kind".into(), Value::String(self.name().into()));
        match self.settings.to_json()? {
            Value::Object(m) => table.extend(m),
            Value::Null => {}
            other => {
                return Err(serde::ser::Error::custom(format!(
                    "the {} settings are not a table: {other}",
                    self.name()
                )))
            }
        }
        Ok(table)
    }
}

impl std::fmt::Debug for RecipeSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RecipeSpec")
            .field("kind", &self.name())
            .field("settings", &self.settings)
            .finish()
    }
}

impl PartialEq for RecipeSpec {
    fn eq(&self, other: &Self) -> bool {
        let (a, b): (&dyn erased::Typed, &dyn erased::Typed) =
            (self.settings.as_ref(), other.settings.as_ref());
        self.name() == other.name() && a.eq_typed(b)
    }
}

impl Serialize for RecipeSpec {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.to_table()
            .map_err(serde::ser::Error::custom)?
            .serialize(s)
    }
}

impl<'de> Deserialize<'de> for RecipeSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<RecipeSpec, D::Error> {
        let table = finite_table::deserialize_at(d, "recipe")?;
        RecipeSpec::from_table(table).map_err(serde::de::Error::custom)
    }
}

/// Every recipe.  The order is that of the messages listing recipes: the
/// chapter-1 layout first.
pub static RECIPES: [&dyn Recipe; 9] = [
    &observer::RECIPE,
    &finite_frequency_observer::RECIPE,
    &state_feedback_quadratic::RECIPE,
    &state_feedback_poly_quadratic::RECIPE,
    &sliding_mode_observer::RECIPE,
    &fault_detector::RECIPE,
    &output_feedback::RECIPE,
    &delayed_feedback::RECIPE,
    &input_constrained::RECIPE,
];

/// The recipe named `name` (the design file's `recipe`), if any.
pub fn named(name: &str) -> Option<&'static dyn Recipe> {
    RECIPES.iter().copied().find(|r| r.name() == name)
}

/// The names of the recipes `keep` selects, as "a, b, c".
pub fn names_where(keep: impl Fn(&dyn Recipe) -> bool) -> String {
    RECIPES
        .iter()
        .filter(|r| keep(**r))
        .map(|r| r.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The options of `simulate` and `replay` that belong to one recipe: each
/// recipe adds its own flags ([`Recipe::augment_options`]) and reads them
/// back ([`Recipe::read_options`]), so the generic commands name none.
#[derive(Clone, Debug, Default)]
pub struct RecipeOptions {
    by_recipe: Vec<(&'static str, Box<dyn erased::Typed>)>,
}

impl RecipeOptions {
    /// The options of type `T` a recipe read (`None`: not on the command
    /// line's recipe set, e.g. a campaign, which uses the defaults).
    pub fn get<T: 'static>(&self) -> Option<&T> {
        self.by_recipe
            .iter()
            .find_map(|(_, o)| o.as_any().downcast_ref::<T>())
    }

    /// Validates every recipe's options.
    pub fn validate(&self) -> Result<(), CliError> {
        RECIPES.iter().try_for_each(|r| r.validate_options(self))
    }
}

impl clap::Args for RecipeOptions {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        RECIPES.iter().fold(cmd, |c, r| r.augment_options(c))
    }

    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        Self::augment_args(cmd)
    }
}

impl clap::FromArgMatches for RecipeOptions {
    fn from_arg_matches(m: &clap::ArgMatches) -> Result<Self, clap::Error> {
        let mut by_recipe = Vec::new();
        for r in RECIPES.iter() {
            if let Some(o) = r.read_options(m)? {
                by_recipe.push((r.name(), o));
            }
        }
        Ok(RecipeOptions { by_recipe })
    }

    fn update_from_arg_matches(&mut self, m: &clap::ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(m)?;
        Ok(())
    }
}

/// What simulating one scenario with a design produced.
pub struct Simulated {
    /// The trace with the block's columns.
    pub trace: Trace,
    /// `metrics.json`.
    pub metrics: Map<String, Value>,
    /// Figure stem and figure.
    pub figure: (&'static str, Figure),
    /// Further traces (`tau0.csv`, `baseline.csv`, …).
    pub extra: Vec<(String, Trace)>,
}

/// The scheduling of a simulated observer: the trace column of its
/// scheduling speed, its range, its pole rate and whether the trace
/// carries its estimation errors (`crates/cli/SPECS.md`, "Stepping,
/// sample rate and scheduling range").
pub struct SimulationLimits {
    /// Trace column of the scheduling speed.
    pub speed_column: &'static str,
    /// `[v_min, v_max]` [m/s].
    pub range: (f64, f64),
    /// The pole-rate rule, if it applies.
    pub pole_rate: Option<PoleRate>,
    /// Whether the observer errors are in the trace (recomputed without
    /// the rows outside the range with `--outside-range exclude`).
    pub errors: bool,
}

/// The log a `replay` runs on.
pub struct ReplayInput<'a> {
    /// The log's path (for messages).
    pub log: &'a Path,
    /// The log's text.
    pub text: &'a str,
    /// The resolved column map.
    pub cols: &'a Columns,
    /// `--outside-range`.
    pub mode: RangeMode,
    /// The design file's path (for messages).
    pub design: &'a Path,
}

/// What `replay` produced: the replayed rows and the figure.
pub struct Replayed {
    /// Columns, rows, metrics and warnings.
    pub replay: Replay,
    /// Figure stem and figure.
    pub figure: (&'static str, Figure),
}

/// What `export` writes: the C header, the Rust module and the step.
pub struct Exported {
    /// The C99 header.
    pub header: String,
    /// The Rust module.
    pub module: String,
    /// How the step runs at the sample period.
    pub step: ExportStep,
}

/// A design's frozen loop at one speed (`Recipe::frozen_loop`).
#[derive(Clone, Debug)]
pub struct FrozenLoop {
    /// Which loop, in words.
    pub what: String,
    /// The continuous-time system.
    pub system: lpvev_lpv::StateSpace,
    /// State names.
    pub states: Vec<String>,
    /// Input names.
    pub inputs: Vec<String>,
    /// Output names.
    pub outputs: Vec<String>,
    /// The speed [m/s].
    pub vx: f64,
    /// The design's `γ*`, which bounds the system's H∞ norm (its band
    /// peak where `what` names a band).
    pub gamma: f64,
}

/// A design recipe (object safe; one implementation per module).
pub trait Recipe: Sync {
    /// The name of `[recipe] kind` and of the design file's `recipe`.
    fn name(&self) -> &'static str;

    /// The layout of its design file.
    fn layout(&self) -> Layout;

    /// Adds its own options of `simulate` and `replay` to `cmd` (none by
    /// default).
    fn augment_options(&self, cmd: clap::Command) -> clap::Command {
        cmd
    }

    /// Reads its own options back from the command line (`None`: it has
    /// none).
    fn read_options(
        &self,
        _matches: &clap::ArgMatches,
    ) -> Result<Option<Box<dyn erased::Typed>>, clap::Error> {
        Ok(None)
    }

    /// Validates its own options (`--threshold`, …).
    fn validate_options(&self, _options: &RecipeOptions) -> Result<(), CliError> {
        Ok(())
    }

    /// Reads its own keys of a detailed design file (`gains_meaning` and
    /// `gains` aside) into its module's `Data`:
    /// `erased::read_data::<Data>(keys)` (the message names the key).
    fn read_data(&self, _keys: Value) -> Result<Box<dyn erased::Typed>, String> {
        Err(format!(
            "a {} design file has no data of its own beside the envelope",
            self.name()
        ))
    }

    /// Reads its `[recipe]` settings (the table without `kind`):
    /// `erased::read_settings::<Spec>(table)` for the module's `Spec`.
    fn read_spec(&self, table: Value) -> Result<Box<dyn Settings>, String>;

    /// The end of the "not applicable" message naming the commands that
    /// run this recipe's designs (empty for the chapter-1 layout).
    fn runs_with(&self) -> &'static str {
        ""
    }

    /// Checks across the spec's sections (after each section validated):
    /// by default the `[uncertainty]` robustness check is refused.
    fn validate(&self, spec: &DesignSpec, _options: &DesignOptions) -> Result<(), SpecError> {
        if spec.uncertainty.resolve()?.is_some() {
            return Err(SpecError::field(
                "uncertainty",
                "(set)",
                format!(
                    "the robustness check of [uncertainty] runs for the chapter-1 recipes only, not {}",
                    self.name()
                ),
            ));
        }
        Ok(())
    }

    /// Runs the recipe on a validated spec: the design file, certified.
    fn design(&self, spec: &DesignSpec) -> Result<AnyDesign, CliError>;

    /// Checks the recipe data of a detailed design file (the readers of
    /// its online block and export, run once when the file is read); the
    /// message names the field.
    fn check_data(&self, _d: &DetailedDesign) -> Result<(), String> {
        Ok(())
    }

    /// Simulates the scenario `s` with the design `any` (`observer`: the
    /// `--observer` design of an observer-based feedback).
    fn simulate(
        &self,
        _s: &Scenario,
        _any: &AnyDesign,
        _observer: Option<&AnyDesign>,
        _options: &RecipeOptions,
        design: &Path,
    ) -> Result<Simulated, CliError> {
        Err(self.not_applicable(design))
    }

    /// The scheduling of a simulated observer (`None`: no observer runs).
    fn simulation_limits(
        &self,
        _any: &AnyDesign,
        _observer: Option<&AnyDesign>,
    ) -> Option<SimulationLimits> {
        None
    }

    /// Whether a design of this recipe may be the `--observer` of an
    /// observer-based feedback.
    fn observes(&self) -> bool {
        false
    }

    /// The observer of an observer-based feedback built from this
    /// recipe's design, with the speed measurement that schedules it.
    fn loop_observer(&self, _any: &AnyDesign, design: &Path) -> Result<LoopObserver, CliError> {
        Err(self.not_applicable(design))
    }

    /// Whether `replay` needs the log's steering column (`spec`: the
    /// design file's `spec.recipe`).
    fn replay_needs_steering(&self, _spec: &RecipeSpec) -> bool {
        false
    }

    /// Replays a log with the design.
    fn replay(
        &self,
        input: &ReplayInput,
        _any: &AnyDesign,
        _options: &RecipeOptions,
    ) -> Result<Replayed, CliError> {
        Err(self.not_applicable(input.design))
    }

    /// The exported C header and Rust module (`period`: `--sample-period`).
    fn export(
        &self,
        _any: &AnyDesign,
        design: &Path,
        _period: Option<f64>,
        _max_blend_error: f64,
    ) -> Result<Exported, CliError> {
        Err(self.not_applicable(design))
    }

    /// The FMU of this recipe's design (`lpvev export --fmu`,
    /// [`crate::fmu::block`]); the chapter-1/3 layout's designs are
    /// handled there by their online kind.
    fn fmu_block(
        &self,
        _any: &AnyDesign,
        design: &Path,
    ) -> Result<crate::fmu::block::Block, CliError> {
        Err(crate::fmu::block::unsupported(design, self.name()))
    }

    /// The frozen loop whose H∞ norm `γ*` bounds, at the speed `vx`
    /// (`lpvev_cli::api::Design::frozen_loop`, Python's `to_control`).
    fn frozen_loop(
        &self,
        _any: &AnyDesign,
        design: &Path,
        _vx: f64,
    ) -> Result<FrozenLoop, CliError> {
        Err(CliError::Input {
            path: design.to_path_buf(),
            message: format!(
                "a `{}` design has no frozen loop yet (recipes with one: {})",
                self.name(),
                names_where(|r| r.has_frozen_loop())
            ),
        })
    }

    /// Whether [`Recipe::frozen_loop`] gives this recipe's loop.
    fn has_frozen_loop(&self) -> bool {
        false
    }

    /// The campaign's summary metric when the spec names none.
    fn campaign_metric(&self, any: &AnyDesign) -> &'static str;

    /// How campaign messages name the kind of design.
    fn campaign_kind(&self, _any: &AnyDesign) -> String {
        self.name().to_string()
    }

    /// The error of a command that does not run this recipe's designs.
    fn not_applicable(&self, design: &Path) -> CliError {
        CliError::Input {
            path: design.to_path_buf(),
            message: format!(
                "this command does not apply to a {} design: it runs the observer and state_feedback designs (recipes {}){}",
                self.name(),
                names_where(|r| r.layout() == Layout::Bicycle),
                self.runs_with()
            ),
        }
    }
}

/// The design file's recipe: by its `recipe` name, the chapter-1 layout's
/// shared behaviour when the name is not one of that layout's (the
/// chapter-1 recipes dispatch on the online block kind).
pub fn of(any: &AnyDesign) -> &'static dyn Recipe {
    match any {
        AnyDesign::Bicycle(d) => named(&d.recipe)
            .filter(|r| r.layout() == Layout::Bicycle)
            .unwrap_or(&observer::RECIPE),
        AnyDesign::Detailed(d) => named(&d.recipe).unwrap_or(&fault_detector::RECIPE),
    }
}

/// The error of a recipe handed another recipe's spec: a registry fault,
/// never a user's (the registry picks the recipe by the spec's `kind`).
pub fn wrong_spec(spec: &DesignSpec, recipe: &dyn Recipe) -> CliError {
    CliError::DesignFailed(format!(
        "{}: not a {} spec",
        spec.recipe.name(),
        recipe.name()
    ))
}

/// The detailed design of `any` (an error naming the file otherwise).
pub fn detailed<'a>(
    recipe: &dyn Recipe,
    any: &'a AnyDesign,
    design: &Path,
) -> Result<&'a DetailedDesign, CliError> {
    match any {
        AnyDesign::Detailed(d) => Ok(d),
        AnyDesign::Bicycle(_) => Err(recipe.not_applicable(design)),
    }
}

/// The error of the data readers as a message naming the field.
pub fn field_message(e: CliError) -> String {
    match e {
        CliError::Usage(m) | CliError::Runtime(m) => m,
        other => other.to_string(),
    }
}

/// Runs the recipe of a bicycle-layout spec (its design file).
#[cfg(test)]
pub fn bicycle_design(spec: &DesignSpec) -> Result<design_file::BicycleDesign, CliError> {
    match spec.recipe.recipe().design(spec)? {
        design_file::AnyDesign::Bicycle(f) => Ok(*f),
        design_file::AnyDesign::Detailed(f) => Err(CliError::DesignFailed(format!(
            "{}: a detailed design file",
            f.recipe
        ))),
    }
}

/// Runs the recipe of a detailed-layout spec (its design file).
#[cfg(test)]
pub fn detailed_design(spec: &DesignSpec) -> Result<design_file::DetailedDesign, CliError> {
    match spec.recipe.recipe().design(spec)? {
        design_file::AnyDesign::Detailed(f) => Ok(*f),
        design_file::AnyDesign::Bicycle(f) => Err(CliError::DesignFailed(format!(
            "{}: a bicycle design file",
            f.recipe
        ))),
    }
}

impl AnyDesign {
    /// Reads and checks a design file of any recipe.
    pub fn read(path: &Path) -> Result<AnyDesign, CliError> {
        let text = crate::spec::read_text(path)?;
        AnyDesign::from_text(path, &text)
    }

    /// Parses and checks the text of the design file at `path` (any
    /// recipe, either format): the layout is chosen by its `recipe`.
    pub fn from_text(path: &Path, text: &str) -> Result<AnyDesign, CliError> {
        let value: Value = serde_json::from_str(text).map_err(|e| CliError::Parse {
            path: path.to_path_buf(),
            message: format!("not a design file: {e}"),
        })?;
        let recipe = value.get("recipe").and_then(|r| r.as_str()).and_then(named);
        let any = AnyDesign::from_value(path, value, recipe, text)?;
        if let (Some(r), AnyDesign::Detailed(d)) = (recipe, &any) {
            r.check_data(d).map_err(|message| CliError::Input {
                path: path.to_path_buf(),
                message,
            })?;
        }
        Ok(any)
    }

    /// The recipe of the design.
    pub fn recipe(&self) -> &'static dyn Recipe {
        of(self)
    }
}
