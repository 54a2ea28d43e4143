//! The runs of a design — `simulate` and `replay` without their output
//! folders — and the two analysis commands, `sdp` and `norm`, as values.

use std::path::Path;

use serde_json::{Map, Value};

use super::{Design, Error, Source};
use crate::error::CliError;
use crate::recipe::sample_rate::RangeMode;
use crate::recipe::{RecipeOptions, ReplayInput};
use crate::spec::columns::ColumnMap;
use crate::spec::scenario::{Overrides, ScenarioSpec};
use crate::spec::{in_file, parse_toml};

/// A run's table and metrics: `trace.csv` or `replay.csv` (its columns,
/// with their units in the names, and rows) and `metrics.json`.
#[derive(Clone, Debug)]
pub struct Table {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows, each `columns.len()` long.
    pub rows: Vec<Vec<f64>>,
    /// The metrics (`metrics.json`).
    pub metrics: Map<String, Value>,
    /// The warnings the command prints to stderr (scheduling range, pole
    /// rate).
    pub warnings: Vec<String>,
}

/// `lpvev simulate SCENARIO --design D`: the design's online block in
/// closed loop with the simulator, the metrics as `metrics.json` has them
/// (`--outside-range include`).
pub fn simulate(scenario: Source<'_>, design: &Design) -> Result<Table, Error> {
    let label = scenario.label();
    let spec: ScenarioSpec = parse_toml(&label, &scenario.text()?)?;
    let s = spec
        .resolve_with(&Overrides::default())
        .map_err(in_file(&label))?;
    let run = crate::simulate::run_design(
        &s,
        design.any(),
        None,
        &RecipeOptions::default(),
        design.origin(),
    )?;
    Ok(Table {
        columns: run.trace.columns,
        rows: run.trace.rows,
        metrics: run.metrics,
        warnings: run.warnings,
    })
}

/// `lpvev replay LOG --design D --map MAP`: the design's online block on
/// a recorded CSV log (`--outside-range include`).
pub fn replay(log: &Path, design: &Design, map: Source<'_>) -> Result<Table, Error> {
    let map_label = map.label();
    let spec: ColumnMap = parse_toml(&map_label, &map.text()?)?;
    let cols = spec.resolve().map_err(in_file(&map_label))?;
    crate::replay::check_map(&map_label, &cols, design.any())?;
    let text = crate::spec::read_text(log)?;
    let input = ReplayInput {
        log,
        text: &text,
        cols: &cols,
        mode: RangeMode::Include,
        design: design.origin(),
    };
    let rp = design
        .any()
        .recipe()
        .replay(&input, design.any(), &RecipeOptions::default())?
        .replay;
    Ok(Table {
        columns: rp.columns,
        rows: rp.rows,
        metrics: rp.metrics,
        warnings: rp.warnings,
    })
}

/// `lpvev sdp FILE --json`: the SDPA file solved by the built-in solver,
/// the same JSON object (`status`, `objective`, `dual_objective`, …, and
/// `x`, the primal solution).
pub fn solve_sdp(path: &Path) -> Result<Value, Error> {
    let problem = crate::sdp::read_problem(path)?;
    let solution =
        crate::backend::Backend::Builtin.solve(&problem, &lpvev_sdp::Settings::default())?;
    let mut report =
        serde_json::to_value(crate::sdp::Report::of(&solution)).map_err(CliError::from)?;
    report["x"] = solution.x.iter().copied().map(finite_or_null).collect();
    Ok(report)
}

/// `lpvev norm --json` of the system `(A, B, C, D)` given as rows:
/// `hinf`, `hinf_frequency`, `h2` (null when unbounded), `stable`,
/// `poles` (`[re, im]` pairs).
pub fn norm(
    a: &[Vec<f64>],
    b: &[Vec<f64>],
    c: &[Vec<f64>],
    d: &[Vec<f64>],
) -> Result<Value, Error> {
    let report = crate::norm::analyse_rows("system", a, b, c, d).map_err(CliError::from)?;
    Ok(serde_json::to_value(report).map_err(CliError::from)?)
}

fn finite_or_null(x: f64) -> Value {
    if x.is_finite() {
        x.into()
    } else {
        Value::Null
    }
}
