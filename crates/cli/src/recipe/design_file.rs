//! `design.json`: what `lpvev design` writes and `simulate`, `replay`,
//! `export`, `campaign` and `report` read.  Two layouts share the format
//! tag and are told apart by `recipe` ([`AnyDesign::read`], the recipe's
//! [`crate::recipe::Layout`]): [`BicycleDesign`] for the observer and
//! state-feedback recipes of the bicycle model, [`DetailedDesign`] for the
//! recipes that carry their own data under `details`.  The keys of a
//! [`BicycleDesign`]:
//!
//! | key | meaning |
//! |---|---|
//! | `format` | `"lpvev-design/1"` |
//! | `recipe` | recipe name of the spec (`observer`, `finite_frequency_observer`, `state_feedback_quadratic`, …) |
//! | `theorem` | the recipe's theorem, as the synthesis module names it |
//! | `kind` | `observer` (online block `x̂⁺ = x̂ + h(A x̂ + B u + L(y − C x̂))`) or `state_feedback` (`u = K z`) |
//! | `spec` | the design spec, echoed |
//! | `vehicle` | the bicycle-model parameters used (SI) |
//! | `scheduling` | `polytope`, `v_min_mps`, `v_max_mps`, `rate_max_mps2` |
//! | `states`, `inputs`, `outputs` | signal names with units (`x`, `u`, `y` of the online block) |
//! | `vertices` | per vertex `a`, `b`, `c` (rows) of the online model |
//! | `gains` | per vertex the gain (rows): `Lⱼ` (nx × ny) or `Kⱼ` (nu × nz) |
//! | `gamma` | certified `γ*` |
//! | `certificate` | LMI margin, solver status, grid verification, robustness check; for `finite_frequency_observer` also `band_radps`, `disk`, `worst_disk_excess`; for an observer `sample_rate` (`fastest_pole_1ps`, `at_speed_mps`, `max_sample_period_s`, see `crates/cli/SPECS.md`) |
//! | `integrity` | SHA-256 digest over every other key ([`crate::integrity`], `crates/cli/SPECS.md`, "Design file") |
//!
//! Matrices are arrays of rows.  Every number is written in Rust's
//! shortest round-trip form, so reading the file back gives the same f64.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::CliError;
use crate::recipe::DesignSpec;
use crate::spec::design::{Polytope, Uncertainty};

/// The format tag of this version.
pub const FORMAT: &str = "lpvev-design/1";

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

/// The scheduling map.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SchedulingJson {
    /// The polytope.
    pub polytope: Polytope,
    /// Lowest speed [m/s].
    pub v_min_mps: f64,
    /// Highest speed [m/s].
    pub v_max_mps: f64,
    /// `|v̇x|` bound [m/s²] (used by Thm 1.4 only).
    pub rate_max_mps2: f64,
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

/// The certificate as written.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CertificateJson {
    /// LMI margins and grid verification hold (always true in a written file).
    pub holds: bool,
    /// Tightest strict-LMI margin (> 0).
    pub lmi_margin: f64,
    /// Number of LMI constraints checked.
    pub lmi_constraints: usize,
    /// Solver status.
    pub solver_status: String,
    /// Solver iterations.
    pub solver_iterations: usize,
    /// Frozen loops of the grid verification.
    pub grid_points: usize,
    /// Worst frozen H∞ norm (≤ γ*); for `finite_frequency_observer` the
    /// worst band peak over the frozen `(vx, N)` points.
    pub grid_worst_hinf: f64,
    /// Worst frozen spectral abscissa (< 0).
    pub grid_worst_spectral_abscissa: f64,
    /// `τ` of Thm 1.4 at the optimum.
    pub tau: Option<f64>,
    /// Relaxation used.
    pub relaxation: String,
    /// The `[uncertainty]` check, when requested.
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
    /// sample period of the pole-rate rule ([`crate::recipe::sample_rate`]);
    /// absent in files of earlier versions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_rate: Option<crate::recipe::sample_rate::PoleRate>,
}

/// The whole design file.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BicycleDesign {
    /// [`FORMAT`].
    pub format: String,
    /// Software that wrote it.
    pub software: String,
    /// Recipe name of the spec.
    pub recipe: String,
    /// Theorem text.
    pub theorem: String,
    /// Online block kind.
    pub kind: OnlineKind,
    /// The spec, echoed.
    pub spec: DesignSpec,
    /// Bicycle-model parameters.
    pub vehicle: VehicleJson,
    /// Scheduling.
    pub scheduling: SchedulingJson,
    /// State names.
    pub states: Vec<String>,
    /// Input names.
    pub inputs: Vec<String>,
    /// Output names.
    pub outputs: Vec<String>,
    /// Online model per vertex.
    pub vertices: Vec<VertexJson>,
    /// Gains per vertex.
    pub gains: Vec<Vec<Vec<f64>>>,
    /// `γ*`.
    pub gamma: f64,
    /// The certificate.
    pub certificate: CertificateJson,
    /// The digest sealed by `lpvev design` ([`crate::integrity`]); absent in
    /// a file written by an earlier lpvev.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integrity: Option<IntegrityJson>,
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

/// Shapes the online blocks of this version support.
pub const NX: usize = 2;
/// Inputs of the observer `[M_z, δ]`.
pub const NU: usize = 2;
/// Outputs of the observer `[r]`.
pub const NY: usize = 1;

impl BicycleDesign {
    /// Number of vertices.
    pub fn nv(&self) -> usize {
        self.gains.len()
    }

    /// Parses and checks the text of the design file at `path` (read by
    /// [`AnyDesign::read`]).
    pub fn from_text(path: &Path, text: &str) -> Result<BicycleDesign, CliError> {
        let d: BicycleDesign = serde_json::from_str(text).map_err(|e| CliError::Parse {
            path: path.to_path_buf(),
            message: format!("not a design file: {e}"),
        })?;
        d.check().map_err(|message| CliError::Input {
            path: path.to_path_buf(),
            message,
        })?;
        Ok(d)
    }

    /// Consistency of the format, shapes and numbers.
    pub fn check(&self) -> Result<(), String> {
        if self.format != FORMAT {
            return Err(format!(
                "field `format` = \"{}\": expected \"{FORMAT}\"",
                self.format
            ));
        }
        let nv = self.nv();
        if !(2..=4).contains(&nv) || self.vertices.len() != nv {
            return Err(format!(
                "field `gains`: {nv} vertex gains and {} vertices; expected 2–4 of each, equal",
                self.vertices.len()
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
        let expected_nv = s.polytope.map(s.v_min_mps, s.v_max_mps).nvertices();
        if nv != expected_nv {
            return Err(format!(
                "field `gains`: {nv} vertices but the {:?} polytope has {expected_nv}",
                s.polytope
            ));
        }
        let (gr, gc) = match self.kind {
            OnlineKind::Observer => (NX, NY),
            OnlineKind::StateFeedback => (1, NX),
        };
        for (j, v) in self.vertices.iter().enumerate() {
            shape(&format!("vertices[{j}].a"), &v.a, NX, NX)?;
            shape(&format!("vertices[{j}].b"), &v.b, NX, NU)?;
            shape(&format!("vertices[{j}].c"), &v.c, NY, NX)?;
            shape(&format!("gains[{j}]"), &self.gains[j], gr, gc)?;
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

/// The certificate of a detailed design as written.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DetailedCertificateJson {
    /// LMI margins and the frozen-parameter verification hold (always true
    /// in a written file).
    pub holds: bool,
    /// Tightest strict-LMI margin (> 0).
    pub lmi_margin: f64,
    /// Number of LMI constraints checked.
    pub lmi_constraints: usize,
    /// Solver status.
    pub solver_status: String,
    /// Frozen-parameter systems of the grid verification.
    pub grid_points: usize,
    /// What the grid verification checked, with its worst numbers.
    pub grid_summary: String,
}

/// The scheduling of a detailed design.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DetailedSchedulingJson {
    /// The scheduling map (`lpvev_lpv::SchedulingMap`, as text).
    pub map: String,
    /// Lowest speed [m/s].
    pub v_min_mps: f64,
    /// Highest speed [m/s].
    pub v_max_mps: f64,
}

/// `design.json` of a recipe with the [`crate::recipe::Layout::Detailed`]
/// layout (same `format` tag; told apart by `recipe`).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DetailedDesign {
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
    pub scheduling: DetailedSchedulingJson,
    /// What `gains` holds (e.g. "L̂ⱼ per vertex").
    pub gains_meaning: String,
    /// Gains per vertex (rows).
    pub gains: Vec<Vec<Vec<f64>>>,
    /// Certified `γ*`.
    pub gamma: f64,
    /// Certified `β*` (fault detector: the H− index), if the recipe has one.
    pub beta: Option<f64>,
    /// Further numbers of the recipe under stable keys.
    pub details: serde_json::Value,
    /// The certificate.
    pub certificate: DetailedCertificateJson,
    /// The digest sealed by `lpvev design` ([`crate::integrity`]); absent in
    /// a file written by an earlier lpvev.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integrity: Option<IntegrityJson>,
}

/// A design file of any recipe.
#[derive(Clone, Debug)]
pub enum AnyDesign {
    /// An observer or state-feedback design of the bicycle model.
    Bicycle(Box<BicycleDesign>),
    /// A design with its recipe's data under `details`.
    Detailed(Box<DetailedDesign>),
}

impl AnyDesign {
    /// The file as written into a run folder (pretty JSON).
    pub fn to_json_vec(&self) -> Result<Vec<u8>, serde_json::Error> {
        match self {
            AnyDesign::Bicycle(d) => serde_json::to_vec_pretty(d),
            AnyDesign::Detailed(d) => serde_json::to_vec_pretty(d),
        }
    }
}

impl DetailedDesign {
    /// Parses the text of the detailed design file at `path` of the
    /// recipe `recipe` and checks its format tag (the recipe data are
    /// checked by the recipe, [`crate::recipe::Recipe::check_data`]).
    pub fn from_text(path: &Path, text: &str, recipe: &str) -> Result<DetailedDesign, CliError> {
        let d: DetailedDesign = serde_json::from_str(text).map_err(|e| CliError::Parse {
            path: path.to_path_buf(),
            message: format!("not a {recipe} design file: {e}"),
        })?;
        if d.format != FORMAT {
            return Err(CliError::Input {
                path: path.to_path_buf(),
                message: format!("field `format` = \"{}\": expected \"{FORMAT}\"", d.format),
            });
        }
        Ok(d)
    }
}
