//! `design.json`: what `lpvev design` writes and `simulate`, `replay`,
//! `export`, `campaign` and `report` read.  One envelope ([`Design`])
//! carries what every recipe has; the recipe's own data ([`Design::data`])
//! is flattened beside it, one of two layouts told apart by `recipe`
//! ([`AnyDesign::read`], the recipe's [`crate::recipe::Layout`]):
//! [`BicycleData`] for the observer and state-feedback recipes of the
//! bicycle model, [`DetailedData`] for the recipes with their own keys.
//!
//! | key | meaning |
//! |---|---|
//! | `format` | `"lpvev-design/2"` ([`FORMAT`]; files of `"lpvev-design/1"` are read through [`v1`]) |
//! | `software` | the lpvev that wrote it |
//! | `recipe` | recipe name of the spec (`observer`, `finite_frequency_observer`, `state_feedback_quadratic`, …) |
//! | `theorem` | the recipe's theorem, as the synthesis module names it |
//! | `spec` | the design spec, echoed |
//! | `scheduling` | `map` (the scheduling map as text), `v_min_mps`, `v_max_mps`; the bicycle layout also `polytope`, `rate_max_mps2` |
//! | `gamma`, `beta` | certified `γ*`; `β*` where the recipe has one (fault detector: the H− index) |
//! | `certificate` | LMI margin, constraints, solver status, the frozen-parameter verification (`grid_points`, `grid_summary`) and, where they apply, its worst numbers, the robustness check, the finite-frequency band and pole disk, and an observer's `sample_rate` (`fastest_pole_1ps`, `at_speed_mps`, `max_sample_period_s`, see `crates/cli/SPECS.md`) |
//! | `integrity` | SHA-256 digest over every other key ([`crate::integrity`], `crates/cli/SPECS.md`, "Design file") |
//! | every other key | the recipe's data: [`BicycleData`] (`kind`, `vehicle`, `states`, `inputs`, `outputs`, `vertices`, `gains`, an observer's optional `kinematic_blend`) or [`DetailedData`] (`gains_meaning`, `gains` and the recipe's keys) |
//!
//! Matrices are arrays of rows.  Every number is written in Rust's
//! shortest round-trip form, so reading the file back gives the same f64.

pub mod v1;

use std::path::Path;
use std::sync::Arc;

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::error::CliError;
use crate::recipe::erased::Typed;
use crate::recipe::{DesignSpec, Recipe};
use crate::spec::design::{Polytope, Uncertainty};

/// The format tag of this version.
pub const FORMAT: &str = "lpvev-design/2";

/// The keys of the envelope; every other key of a design file is the
/// recipe's data.
pub const ENVELOPE_KEYS: [&str; 10] = [
    "format",
    "software",
    "recipe",
    "theorem",
    "spec",
    "scheduling",
    "gamma",
    "beta",
    "certificate",
    "integrity",
];

/// The online block a design runs as.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OnlineKind {
    /// Luenberger observer; `gains` are `Lⱼ`.
    Observer,
    /// Static state feedback `u = K(η) z`; `gains` are `Kⱼ`.
    StateFeedback,
}

/// Bicycle-model parameters (SI).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleJson {
    /// Preset the parameters came from.
    pub preset: String,
    /// Mass `[kg]`.
    pub m: f64,
    /// Yaw inertia [kg·m²].
    pub iz: f64,
    /// CG to front axle `[m]`.
    pub lf: f64,
    /// CG to rear axle `[m]`.
    pub lr: f64,
    /// Front axle cornering stiffness [N/rad].
    pub cf: f64,
    /// Rear axle cornering stiffness [N/rad].
    pub cr: f64,
}

/// The scheduling of a design.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SchedulingJson {
    /// The scheduling map (`lpvev_lpv::SchedulingMap`, as text).
    pub map: String,
    /// Lowest speed [m/s].
    pub v_min_mps: f64,
    /// Highest speed [m/s].
    pub v_max_mps: f64,
    /// The bicycle layout: the polytope the vertex weights come from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polytope: Option<Polytope>,
    /// The bicycle layout: the `|v̇x|` bound [m/s²] (used by Thm 1.4 only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_max_mps2: Option<f64>,
}

/// One vertex of the online model.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct VertexJson {
    /// `Aⱼ` (nx × nx).
    pub a: Vec<Vec<f64>>,
    /// `Bⱼ` (nx × nu).
    pub b: Vec<Vec<f64>>,
    /// `Cⱼ` (ny × nx).
    pub c: Vec<Vec<f64>>,
    /// `Dⱼ` (ny × nu): the known-input feedthrough of the outputs (the
    /// steering angle in the lateral acceleration), subtracted from the
    /// measurement online; absent: zero.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d: Option<Vec<Vec<f64>>>,
}

/// The robustness check of `[uncertainty]`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RobustnessJson {
    /// The deviations checked.
    pub uncertainty: Uncertainty,
    /// Frozen systems evaluated (corners × grid speeds).
    pub points: usize,
    /// Largest spectral abscissa [1/s] (< 0: all stable).
    pub worst_spectral_abscissa: f64,
    /// Largest H∞ norm from `δ` to the performance output.
    pub worst_hinf: f64,
    /// Whether every frozen system is stable.
    pub holds: bool,
}

/// The certificate as written: what every recipe has, then the numbers
/// that apply to some (absent where they do not).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CertificateJson {
    /// LMI margins and the frozen-parameter verification hold (always true
    /// in a written file).
    pub holds: bool,
    /// Tightest strict-LMI margin (> 0).
    pub lmi_margin: f64,
    /// Number of LMI constraints checked.
    pub lmi_constraints: usize,
    /// Solver status.
    pub solver_status: String,
    /// Solver iterations (the bicycle layout).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver_iterations: Option<usize>,
    /// Frozen-parameter systems of the grid verification.
    pub grid_points: usize,
    /// What the grid verification checked, with its worst numbers.
    pub grid_summary: String,
    /// Worst frozen H∞ norm (≤ γ*); for `finite_frequency_observer` the
    /// worst band peak over the frozen `(vx, N)` points (the bicycle
    /// layout).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grid_worst_hinf: Option<f64>,
    /// Worst frozen spectral abscissa (< 0; the bicycle layout).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grid_worst_spectral_abscissa: Option<f64>,
    /// `τ` of Thm 1.4 at the optimum.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tau: Option<f64>,
    /// Relaxation used (the bicycle layout).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relaxation: Option<String>,
    /// The `[uncertainty]` check, when requested.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robustness: Option<RobustnessJson>,
    /// `finite_frequency_observer`: the band `[0, ω̄]`'s `ω̄` [rad/s]
    /// (absent: every frequency).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band_radps: Option<f64>,
    /// `finite_frequency_observer`: the pole disk `[centre, radius]` [1/s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disk: Option<[f64; 2]>,
    /// `finite_frequency_observer`: largest `|λ − centre| − radius` over
    /// the frozen augmented poles (< 0: all in the disk).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub worst_disk_excess: Option<f64>,
    /// Observer designs: the fastest frozen observer pole and the largest
    /// sample period of the pole-rate rule ([`crate::recipe::sample_rate`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_rate: Option<crate::recipe::sample_rate::PoleRate>,
    /// `finite_frequency_observer`: `γ*` against the true worst case of
    /// the frozen error systems (`ratio` is `gamma_over_true_peak`,
    /// docs/theory/ch3.md#tightness), for the output of `lpvev design
    /// --json`; not part of the file (format 2 unchanged), `None` when read.
    #[serde(skip)]
    pub tightness: Option<lpvev_lpv::analysis::Tightness>,
}

/// The `integrity` record of a design file: a SHA-256 digest over the
/// canonical form of every other key (`crates/cli/SPECS.md`, "Design
/// file"; computed and checked by [`crate::integrity`]).
#[derive(Clone, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct IntegrityJson {
    /// `"sha-256"` ([`crate::integrity::ALGORITHM`]).
    pub algorithm: String,
    /// What the digest covers ([`crate::integrity::COVERS`]).
    pub covers: String,
    /// The digest, 64 lowercase hexadecimal digits.
    pub digest: String,
}

/// A design file: the envelope every recipe shares and the recipe's data
/// `D`, flattened beside it.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
pub struct Design<D> {
    /// [`FORMAT`].
    pub format: String,
    /// Software that wrote it.
    pub software: String,
    /// Recipe name of the spec.
    pub recipe: String,
    /// Theorem text.
    pub theorem: String,
    /// The spec, echoed.
    pub spec: DesignSpec,
    /// Scheduling map and range.
    pub scheduling: SchedulingJson,
    /// Certified `γ*`.
    pub gamma: f64,
    /// Certified `β*` (fault detector: the H− index), if the recipe has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta: Option<f64>,
    /// The certificate.
    pub certificate: CertificateJson,
    /// The recipe's data.
    #[serde(flatten)]
    pub data: D,
    /// The digest sealed by `lpvev design` ([`crate::integrity`]); absent in
    /// a file written by an earlier lpvev.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integrity: Option<IntegrityJson>,
    /// The text the design was read from (`None`: designed in this run);
    /// what a run folder keeps as `design.json`, so that its digest is the
    /// digest of the file used.
    #[serde(skip)]
    pub source: Option<Arc<str>>,
}

/// The data of a design of the bicycle model (observer or state
/// feedback).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BicycleData {
    /// Online block kind.
    pub kind: OnlineKind,
    /// Bicycle-model parameters.
    pub vehicle: VehicleJson,
    /// State names.
    pub states: Vec<String>,
    /// Input names.
    pub inputs: Vec<String>,
    /// Output names.
    pub outputs: Vec<String>,
    /// Online model per vertex.
    pub vertices: Vec<VertexJson>,
    /// Gains per vertex (rows): `Lⱼ` (nx × ny) or `Kⱼ` (nu × nz).
    pub gains: Vec<Vec<Vec<f64>>>,
    /// An observer's kinematic blend with the lateral acceleration
    /// ([`crate::recipe::kinematic`]); absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinematic_blend: Option<crate::recipe::kinematic::BlendJson>,
}

/// The data of a design with its recipe's own keys: what its gains are,
/// the gains, and the recipe's own data `T` (its module's `Data`, held
/// as [`RecipeData`] once read).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
pub struct DetailedData<T = RecipeData> {
    /// What `gains` holds (e.g. "L̂ⱼ per vertex").
    pub gains_meaning: String,
    /// Gains per vertex (rows).
    pub gains: Vec<Vec<Vec<f64>>>,
    /// The recipe's own keys.
    #[serde(flatten)]
    pub own: T,
}

/// A recipe's own data, of its module's `Data` type (read by
/// [`crate::recipe::Recipe::read_data`]; the recipe gets it back with
/// [`RecipeData::get`]).
#[derive(Clone, Debug)]
pub struct RecipeData(pub Box<dyn Typed>);

impl PartialEq for RecipeData {
    fn eq(&self, other: &Self) -> bool {
        self.0.eq_typed(other.0.as_ref())
    }
}

impl RecipeData {
    /// The data as the recipe's type `T` (`None`: another recipe's data).
    pub fn get<T: 'static>(&self) -> Option<&T> {
        self.0.as_any().downcast_ref::<T>()
    }
}

impl Serialize for RecipeData {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.0.to_json().map_err(serde::ser::Error::custom)? {
            Value::Object(keys) => keys.serialize(s),
            other => Err(serde::ser::Error::custom(format!(
                "a recipe's data must be a table of keys, not {other}"
            ))),
        }
    }
}

/// A design of the bicycle model.
pub type BicycleDesign = Design<BicycleData>;

/// A design with its recipe's own keys.
pub type DetailedDesign = Design<DetailedData>;

/// A design file of any recipe.
#[derive(Clone, Debug, PartialEq)]
pub enum AnyDesign {
    /// An observer or state-feedback design of the bicycle model.
    Bicycle(Box<BicycleDesign>),
    /// A design with its recipe's own keys.
    Detailed(Box<DetailedDesign>),
}

impl AnyDesign {
    /// The file as written into a run folder: the text it was read from,
    /// or the design as pretty JSON.
    pub fn to_json_vec(&self) -> Result<Vec<u8>, serde_json::Error> {
        let source = match self {
            AnyDesign::Bicycle(d) => &d.source,
            AnyDesign::Detailed(d) => &d.source,
        };
        match source {
            Some(text) => Ok(text.as_bytes().to_vec()),
            None => self.to_value().and_then(|v| serde_json::to_vec_pretty(&v)),
        }
    }

    /// The design as written by this version.
    pub fn to_value(&self) -> Result<Value, serde_json::Error> {
        match self {
            AnyDesign::Bicycle(d) => serde_json::to_value(d),
            AnyDesign::Detailed(d) => serde_json::to_value(d),
        }
    }

    /// Parses and checks the JSON `value` of the design file at `path`
    /// (format 2, or format 1 migrated by [`v1::migrate`]) as a design of
    /// `recipe` (`None`: a name not in the registry, read as the bicycle
    /// layout); `text` is kept as the design's source.
    pub fn from_value(
        path: &Path,
        mut value: Value,
        recipe: Option<&'static dyn Recipe>,
        text: &str,
    ) -> Result<AnyDesign, CliError> {
        let input = |message: String| CliError::Input {
            path: path.to_path_buf(),
            message,
        };
        let migrated = match value.get("format").and_then(Value::as_str) {
            Some(FORMAT) => false,
            Some(v1::FORMAT) => {
                v1::migrate(&mut value).map_err(input)?;
                true
            }
            Some(other) => {
                return Err(input(format!(
                    "field `format` = \"{other}\": expected \"{FORMAT}\" (or \"{}\")",
                    v1::FORMAT
                )))
            }
            None => return Err(input("field `format`: missing; not a design file".into())),
        };
        let source = Some(Arc::<str>::from(text));
        let not_a = |e: serde_json::Error| CliError::Parse {
            path: path.to_path_buf(),
            message: format!("not a design file: {e}"),
        };
        // A file of this format is read from its text, so that an error
        // names the line; a migrated one from its value.
        fn typed<T: serde::de::DeserializeOwned>(
            text: &str,
            value: Value,
            migrated: bool,
        ) -> Result<T, serde_json::Error> {
            if migrated {
                serde_json::from_value(value)
            } else {
                serde_json::from_str(text)
            }
        }
        let layout = recipe.map_or(crate::recipe::Layout::Bicycle, |r| r.layout());
        Ok(match (layout, recipe) {
            (crate::recipe::Layout::Bicycle, _) | (_, None) => {
                let mut d: BicycleDesign = typed(text, value, migrated).map_err(not_a)?;
                d.check().map_err(input)?;
                d.source = source;
                AnyDesign::Bicycle(Box::new(d))
            }
            (crate::recipe::Layout::Detailed, Some(r)) => {
                let raw: Design<DetailedData<Map<String, Value>>> =
                    typed(text, value, migrated).map_err(not_a)?;
                raw.check_envelope().map_err(input)?;
                let d = raw.try_map_data(|data| {
                    let own = r.read_data(Value::Object(data.own))?;
                    Ok(DetailedData {
                        gains_meaning: data.gains_meaning,
                        gains: data.gains,
                        own: RecipeData(own),
                    })
                });
                let mut d = d.map_err(input)?;
                d.source = source;
                AnyDesign::Detailed(Box::new(d))
            }
        })
    }
}

/// Shapes the online blocks of this version support.
pub const NX: usize = 2;
/// Inputs of the observer `[M_z, δ]`.
pub const NU: usize = 2;

impl<D> Design<D> {
    /// The same envelope with the data `f` makes of this design's data.
    pub fn try_map_data<E, T>(self, f: impl FnOnce(D) -> Result<T, E>) -> Result<Design<T>, E> {
        Ok(Design {
            format: self.format,
            software: self.software,
            recipe: self.recipe,
            theorem: self.theorem,
            spec: self.spec,
            scheduling: self.scheduling,
            gamma: self.gamma,
            beta: self.beta,
            certificate: self.certificate,
            data: f(self.data)?,
            integrity: self.integrity,
            source: self.source,
        })
    }

    /// The format tag and the speed range.
    pub fn check_envelope(&self) -> Result<(), String> {
        if self.format != FORMAT {
            return Err(format!(
                "field `format` = \"{}\": expected \"{FORMAT}\"",
                self.format
            ));
        }
        let s = &self.scheduling;
        if !(s.v_min_mps.is_finite()
            && s.v_min_mps > 0.0
            && s.v_max_mps.is_finite()
            && s.v_max_mps > s.v_min_mps)
        {
            return Err(format!(
                "field `scheduling`: v_min_mps = {}, v_max_mps = {}: need 0 < v_min < v_max",
                s.v_min_mps, s.v_max_mps
            ));
        }
        if !(self.gamma.is_finite() && self.gamma >= 0.0) {
            return Err(format!(
                "field `gamma` = {}: must be finite and >= 0",
                self.gamma
            ));
        }
        Ok(())
    }
}

impl BicycleDesign {
    /// Number of vertices.
    pub fn nv(&self) -> usize {
        self.data.gains.len()
    }

    /// The polytope of the vertex weights (checked present on reading).
    pub fn polytope(&self) -> Polytope {
        self.scheduling.polytope.unwrap_or(Polytope::Chord)
    }

    /// Consistency of the format, shapes and numbers.
    pub fn check(&self) -> Result<(), String> {
        self.check_envelope()?;
        let nv = self.nv();
        let d = &self.data;
        if !(2..=4).contains(&nv) || d.vertices.len() != nv {
            return Err(format!(
                "field `gains`: {nv} vertex gains and {} vertices; expected 2–4 of each, equal",
                d.vertices.len()
            ));
        }
        let s = &self.scheduling;
        let (Some(polytope), Some(rate)) = (s.polytope, s.rate_max_mps2) else {
            return Err(
                "field `scheduling`: a bicycle-model design needs `polytope` and `rate_max_mps2`"
                    .into(),
            );
        };
        if !(rate.is_finite() && rate >= 0.0) {
            return Err(format!(
                "field `scheduling.rate_max_mps2` = {rate}: must be finite and >= 0"
            ));
        }
        let expected_nv = polytope.map(s.v_min_mps, s.v_max_mps).nvertices();
        if nv != expected_nv {
            return Err(format!(
                "field `gains`: {nv} vertices but the {polytope:?} polytope has {expected_nv}"
            ));
        }
        let ny = match d.kind {
            OnlineKind::Observer => {
                let outputs = crate::recipe::measurements::of_outputs(&d.outputs)?;
                if let Some(b) = &d.kinematic_blend {
                    b.check(&outputs)?;
                }
                outputs.len()
            }
            OnlineKind::StateFeedback if d.kinematic_blend.is_some() => {
                return Err(
                    "field `kinematic_blend`: a state-feedback design has no observer to blend"
                        .into(),
                )
            }
            OnlineKind::StateFeedback => 1,
        };
        let (gr, gc) = match d.kind {
            OnlineKind::Observer => (NX, ny),
            OnlineKind::StateFeedback => (1, NX),
        };
        for (j, v) in d.vertices.iter().enumerate() {
            shape(&format!("vertices[{j}].a"), &v.a, NX, NX)?;
            shape(&format!("vertices[{j}].b"), &v.b, NX, NU)?;
            shape(&format!("vertices[{j}].c"), &v.c, ny, NX)?;
            if let Some(dm) = &v.d {
                shape(&format!("vertices[{j}].d"), dm, ny, NU)?;
            }
            shape(&format!("gains[{j}]"), &d.gains[j], gr, gc)?;
        }
        Ok(())
    }
}

fn shape(field: &str, m: &[Vec<f64>], rows: usize, cols: usize) -> Result<(), String> {
    if m.len() != rows || m.iter().any(|r| r.len() != cols) {
        return Err(format!(
            "field `{field}`: expected {rows}×{cols} rows of numbers"
        ));
    }
    if let Some(x) = m.iter().flatten().find(|x| !x.is_finite()) {
        return Err(format!("field `{field}`: non-finite entry {x}"));
    }
    Ok(())
}

/// Rows of a faer matrix.
pub fn rows_of(m: &faer::Mat<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}
