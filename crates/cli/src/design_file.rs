//! `design.json`: what `lpvev design` writes and `simulate`, `replay`,
//! `export`, `campaign` and `report` read.  Two layouts share the format
//! tag and are told apart by `recipe` ([`AnyDesign::read`]):
//! [`DesignFile`] for the observer and state-feedback recipes (chapter 1
//! and the chapter-3 `finite_frequency_observer`), [`BookDesignFile`] for
//! the recipes of chapters 2, 4–7 ([`BOOK_RECIPES`]).  The keys of a
//! [`DesignFile`]:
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
use crate::spec::design::{DesignSpec, Polytope, Uncertainty};

/// The format tag of this version.
pub const FORMAT: &str = "lpvev-design/1";

/// The online block a design runs as.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BlockKind {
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
    /// sample period of the pole-rate rule ([`crate::sample_rate`]);
    /// absent in files of earlier versions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_rate: Option<crate::sample_rate::PoleRate>,
}

/// The whole design file.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DesignFile {
    /// [`FORMAT`].
    pub format: String,
    /// Software that wrote it.
    pub software: String,
    /// Recipe name of the spec.
    pub recipe: String,
    /// Theorem text.
    pub theorem: String,
    /// Online block kind.
    pub kind: BlockKind,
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

impl DesignFile {
    /// Number of vertices.
    pub fn nv(&self) -> usize {
        self.gains.len()
    }

    /// Parses and checks the text of the design file at `path` (read by
    /// [`AnyDesign::read`]).
    pub fn from_text(path: &Path, text: &str) -> Result<DesignFile, CliError> {
        reject_book_recipe(path, text)?;
        let d: DesignFile = serde_json::from_str(text).map_err(|e| CliError::Parse {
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
            BlockKind::Observer => (NX, NY),
            BlockKind::StateFeedback => (1, NX),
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

/// A fixed-size matrix from rows (shapes checked by [`DesignFile::check`]).
pub fn fixed<const R: usize, const C: usize>(m: &[Vec<f64>]) -> [[f64; C]; R] {
    core::array::from_fn(|i| {
        core::array::from_fn(|j| m.get(i).and_then(|r| r.get(j)).copied().unwrap_or(0.0))
    })
}

/// Recipe names of chapters 2, 4–7: their design file is a
/// [`BookDesignFile`]; `simulate`, `replay` and `export` run the
/// `sliding_mode_observer` and the `fault_detector`, `simulate` and
/// `export` the `output_feedback`, `delayed_feedback` and
/// `input_constrained`; `replay` refuses the controllers by name.
pub const BOOK_RECIPES: [&str; 5] = [
    "sliding_mode_observer",
    "fault_detector",
    "output_feedback",
    "delayed_feedback",
    "input_constrained",
];

/// The certificate of a chapter 2–7 design as written.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BookCertificateJson {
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

/// The scheduling of a chapter 2–7 design.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BookSchedulingJson {
    /// The scheduling map (`lpvev_lpv::SchedulingMap`, as text).
    pub map: String,
    /// Lowest speed [m/s].
    pub v_min_mps: f64,
    /// Highest speed [m/s].
    pub v_max_mps: f64,
}

/// `design.json` of a chapter 2–7 recipe (same `format` tag; told apart by
/// `recipe` ∈ [`BOOK_RECIPES`]).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BookDesignFile {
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
    pub scheduling: BookSchedulingJson,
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
    pub certificate: BookCertificateJson,
    /// The digest sealed by `lpvev design` ([`crate::integrity`]); absent in
    /// a file written by an earlier lpvev.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub integrity: Option<IntegrityJson>,
}

/// `Err` naming the recipe when the design file at `text` is of a chapter
/// 2, 4–7 recipe, which this command does not run.
pub fn reject_book_recipe(path: &Path, text: &str) -> Result<(), CliError> {
    let value: serde_json::Value = match serde_json::from_str(text) {
        Ok(v) => v,
        Err(_) => return Ok(()),
    };
    match value.get("recipe").and_then(|r| r.as_str()) {
        Some(r) if BOOK_RECIPES.contains(&r) => Err(not_applicable(path, r)),
        _ => Ok(()),
    }
}

/// The error of a command that does not run a design of recipe `recipe`.
pub fn not_applicable(path: &Path, recipe: &str) -> CliError {
    let extra = match recipe {
        "fault_detector" => "; a fault_detector design runs with simulate, replay and export",
        "sliding_mode_observer" => {
            "; a sliding_mode_observer design runs with simulate, replay and export"
        }
        "output_feedback" => "; an output_feedback design runs with simulate and export",
        "delayed_feedback" => "; a delayed_feedback design runs with simulate and export",
        "input_constrained" => "; an input_constrained design runs with simulate and export",
        _ => "",
    };
    CliError::Input {
        path: path.to_path_buf(),
        message: format!(
            "this command does not apply to a {recipe} design: it runs the observer and state_feedback designs (recipes observer, finite_frequency_observer, state_feedback_quadratic, state_feedback_poly_quadratic){extra}"
        ),
    }
}

/// A design file of any recipe.
#[derive(Clone, Debug)]
pub enum AnyDesign {
    /// An observer or state-feedback design (chapters 1 and 3).
    Block(Box<DesignFile>),
    /// A chapter 2, 4–7 design.
    Book(Box<BookDesignFile>),
}

impl AnyDesign {
    /// Reads and checks a design file of any recipe.
    pub fn read(path: &Path) -> Result<AnyDesign, CliError> {
        let text = crate::spec::read_text(path)?;
        AnyDesign::from_text(path, &text)
    }

    /// Parses and checks the text of the design file at `path` (any recipe).
    pub fn from_text(path: &Path, text: &str) -> Result<AnyDesign, CliError> {
        let recipe = serde_json::from_str::<serde_json::Value>(text)
            .ok()
            .and_then(|v| v.get("recipe").and_then(|r| r.as_str()).map(String::from));
        match recipe {
            Some(r) if BOOK_RECIPES.contains(&r.as_str()) => {
                let d: BookDesignFile =
                    serde_json::from_str(text).map_err(|e| CliError::Parse {
                        path: path.to_path_buf(),
                        message: format!("not a {r} design file: {e}"),
                    })?;
                if d.format != FORMAT {
                    return Err(CliError::Input {
                        path: path.to_path_buf(),
                        message: format!(
                            "field `format` = \"{}\": expected \"{FORMAT}\"",
                            d.format
                        ),
                    });
                }
                crate::design_check::book(&d).map_err(|message| CliError::Input {
                    path: path.to_path_buf(),
                    message,
                })?;
                Ok(AnyDesign::Book(Box::new(d)))
            }
            _ => DesignFile::from_text(path, text).map(|d| AnyDesign::Block(Box::new(d))),
        }
    }
}
