//! `lpvev simulate SCENARIO --design design.json -o RUN/`: the design's
//! online block (from `lpvev-rt`, see [`crate::recipe::bicycle::online`]) in closed loop with
//! the nonlinear two-track simulator (`lpvev_vehicle::closed_loop`).
//!
//! * **Observer** designs estimate `[β, r]` every plant step from the
//!   measured yaw rate (gyro), the wheel-speed `vx` (scheduling) and the
//!   hand-wheel encoder angle divided by the steering ratio (the known
//!   input `δ`, when the design uses it); `M_z = 0`.  They do not act on
//!   the vehicle.
//! * **State-feedback** designs apply `M_z = K(vx) [β_m, r_m]ᵀ` every plant
//!   step with the measured sideslip `β_m` (GPS/INS, 10 Hz) and yaw rate,
//!   as differential in-wheel motor torques `±M_z R_e/(t_f + t_r)` (left
//!   wheels −, right +), saturated at the motors' torque limit.  The same
//!   scenario is also run uncontrolled for comparison.  With
//!   `--observer design_observer.json` the feedback is observer-based:
//!   `M_z = K(vx) x̂`, `x̂` from that observer fed with the applied `M_z`
//!   (an `observer` / `finite_frequency_observer` design, scheduled by the
//!   wheel-speed `vx`, or a `sliding_mode_observer` design, scheduled by the
//!   chapter-2 uncertain speed, the applied `M_z` entering through `B₂`).
//!
//! * **Sliding-mode observer** designs (`sliding_mode_observer`, Thm 2.1)
//!   run the chapter-2 observer scheduled by the uncertain speed
//!   measurement, see [`crate::recipe::sliding_mode_observer::simulate`].
//! * **Fault detector** designs (`fault_detector`, Cor 4.1) run the
//!   chapter-4 detector on the measurements, see [`crate::recipe::fault_detector::simulate`].
//! * **Output-feedback** designs (`output_feedback`, Thms 5.1/5.2) run the
//!   chapter-5 yaw-rate controller, see [`crate::recipe::output_feedback::simulate`].
//! * **Delayed-feedback** designs (`delayed_feedback`, Thm 6.1) run the
//!   chapter-6 path-following feedback over the scenario's channel, see
//!   [`crate::recipe::delayed_feedback::simulate`].
//! * **Input-constrained** designs (`input_constrained`, Thm 7.2) run the
//!   chapter-7 controller stack, see [`crate::recipe::input_constrained::simulate`].
//!
//! `RUN/` holds `trace.csv` (the simulator's columns, then the block's:
//! `beta_hat_rad, r_hat_radps, innovation_radps` (and
//! `innovation_ay_mps2` for an observer of the lateral acceleration, and
//! `beta_observer_rad` after `r_hat_radps`, the observer's own `β̂`, for a
//! design with a kinematic blend whose `β̂` is `beta_hat_rad`) or `mz_cmd_nm,
//! mz_saturated`, and `rt_error`), `metrics.json`, `design.json`,
//! `scenario.toml`, and the figures `traces.svg`/`.png`.
//!
//! # metrics.json keys
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `t_end_s` | simulated time | s |
//! | `max_abs_beta_rad` | largest \|β\| | rad |
//! | `max_abs_r_radps` | largest \|r\| | rad/s |
//! | `max_abs_ay_mps2` | largest \|a_y\| | m/s² |
//! | `final_vx_mps` | final speed | m/s |
//! | `spun_out` | \|β\| exceeded 1 rad | — |
//! | `rt_errors` | runtime steps rejected (non-finite data; state kept) | — |
//! | `beta_rms_rad` | RMS of β (scale of the errors below) | rad |
//! | `beta_error_rms_rad`, `beta_error_max_rad` | observer: RMS / max of β − β̂ | rad |
//! | `r_error_rms_radps` | observer: RMS of r − r̂ | rad/s |
//! | `beta_observer_error_rms_rad`, `beta_observer_error_max_rad` | blended observer: RMS / max of β − `beta_observer_rad` (the observer without the blend) | rad |
//! | `beta_error_rms_rad` | observer-based feedback: RMS of β − β̂ | rad |
//! | `max_abs_mz_nm`, `saturated_fraction` | feedback: largest \|M_z\|, share of saturated steps | N·m, — |
//! | `uncontrolled_max_abs_beta_rad`, `uncontrolled_max_abs_r_radps` | feedback: the same scenario without the block | rad, rad/s |
//! | `outside_range_rows`, `outside_range_fraction`, `outside_range_time_s`, `outside_range` | steps whose scheduling speed is outside the design range (`--outside-range`, `crates/cli/SPECS.md`) | —, —, s, — |
//! | `fastest_pole_1ps`, `max_sample_period_s`, `largest_interval_s`, `intervals_above_max_sample_period` | observers: the pole-rate rule against the plant step | 1/s, s, s, — |
//!
//! Observers are stepped exactly over each plant step, the measurements
//! held (`crates/cli/SPECS.md`, "Stepping, sample rate and scheduling
//! range"), the same rule as `replay`.

use std::path::Path;
use std::process::ExitCode;

use lpvev_apps::plot::Figure;
use lpvev_vehicle::log::Trace;
use serde_json::{json, Map, Value};

use crate::error::CliError;
use crate::output_dir::Guard;
use crate::recipe::closed_loop::observer_metrics;
use crate::recipe::design_file::AnyDesign;
use crate::recipe::sample_rate::{OutsideRange, RangeMode};
use crate::recipe::{names_where, RecipeOptions, Simulated};
use crate::spec::scenario::{Overrides, Scenario, ScenarioSpec};
use crate::spec::{in_file, read_toml};

/// SVG and PNG files of a figure; a figure with an axis whose label
/// states no unit is an error.
pub fn figure_files(stem: &str, fig: &Figure) -> Result<Vec<(String, Vec<u8>)>, CliError> {
    let missing = fig.axes_without_unit();
    if !missing.is_empty() {
        return Err(CliError::Plot(format!(
            "{stem}: axis without a unit: {}",
            missing.join("; ")
        )));
    }
    let plot = |e: lpvev_apps::AppError| CliError::Plot(e.to_string());
    Ok(vec![
        (
            format!("{stem}.svg"),
            fig.to_svg().map_err(plot)?.into_bytes(),
        ),
        (format!("{stem}.png"), fig.to_png().map_err(plot)?),
    ])
}

/// Reads a scenario file and resolves it.
pub fn read_scenario(path: &Path, o: &Overrides) -> Result<(ScenarioSpec, Scenario), CliError> {
    let spec: ScenarioSpec = read_toml(path)?;
    let s = spec.resolve_with(o).map_err(in_file(path))?;
    Ok((spec, s))
}

/// What one simulated run of any design produces.
pub struct Run {
    /// The trace of the run with the block's columns.
    pub trace: Trace,
    /// `metrics.json`.
    pub metrics: Map<String, Value>,
    /// Figure stem and figure.
    pub figure: (&'static str, Figure),
    /// Further traces (`tau0.csv`, `baseline.csv`, …).
    pub extra: Vec<(String, Trace)>,
    /// Warnings for stderr: the scheduling range and the pole rate
    /// (metrics including every step; `crates/cli/SPECS.md`).
    pub warnings: Vec<String>,
}

/// Simulates the scenario `s` with a design of any recipe `simulate`
/// runs (`observer`: the `--observer` design of an observer-based
/// feedback; `design`: the design's path, for error messages).
pub fn run_design(
    s: &Scenario,
    any: &AnyDesign,
    observer: Option<&AnyDesign>,
    options: &RecipeOptions,
    design: &Path,
) -> Result<Run, CliError> {
    let recipe = any.recipe();
    if let (Some(_), AnyDesign::Detailed(d)) = (observer, any) {
        return Err(CliError::Usage(format!(
            "--observer needs a state-feedback --design, not a {}",
            d.recipe
        )));
    }
    let Simulated {
        trace,
        mut metrics,
        figure,
        extra,
    } = recipe.simulate(s, any, observer, options, design)?;
    let warnings = limits(s, any, observer, &trace, &mut metrics, RangeMode::Include)?;
    Ok(Run {
        trace,
        metrics,
        figure,
        extra,
        warnings,
    })
}

/// The run options `replay` and `simulate` share.
#[derive(Clone, Debug)]
pub struct RunArgs {
    /// The recipes' own options ([`RecipeOptions`]).
    pub recipe: RecipeOptions,
    /// `--outside-range`.
    pub outside_range: RangeMode,
}

/// Runs the subcommand.
#[allow(clippy::too_many_arguments)] // one per command-line option
pub fn run(
    scenario: &Path,
    design: &Path,
    observer: Option<&Path>,
    out: &Path,
    args: RunArgs,
    json: bool,
    quiet: bool,
    allow_uncertified: bool,
) -> Result<ExitCode, CliError> {
    let RunArgs {
        recipe: options,
        outside_range: mode,
    } = args;
    let inputs: Vec<&Path> = [Some(scenario), Some(design), observer]
        .into_iter()
        .flatten()
        .collect();
    let guard = Guard::new(out, &inputs)?;
    guard.check_folder()?;
    let (_, s) = read_scenario(scenario, &Overrides::default())?;
    let any = AnyDesign::read(design)?;
    let integrity = crate::integrity::verify(design, &any, allow_uncertified)?;
    let obs = observer
        .map(|p| match AnyDesign::read(p)? {
            AnyDesign::Detailed(d) if !any_observes(&d.recipe) => Err(CliError::Usage(format!(
                "--observer {}: a {} design cannot be the observer of an observer-based feedback; \
                 --observer takes an observer design (recipes {})",
                p.display(),
                d.recipe,
                names_where(|r| r.observes())
            ))),
            any => Ok(any),
        })
        .transpose()?;
    let observer_integrity = match (observer, &obs) {
        (Some(p), Some(o)) => Some(crate::integrity::verify(p, o, allow_uncertified)?),
        _ => None,
    };
    let progress = crate::progress::spinner(quiet, "simulating");
    let Run {
        trace,
        mut metrics,
        figure,
        extra,
        mut warnings,
    } = run_design(&s, &any, obs.as_ref(), &options, design)?;
    if mode == RangeMode::Exclude {
        warnings = limits(&s, &any, obs.as_ref(), &trace, &mut metrics, mode)?;
    }
    let design_json = any.to_json_vec()?;
    let mut csv = Vec::new();
    trace
        .write_csv(&mut csv)
        .map_err(|e| CliError::Simulation(e.to_string()))?;
    let mut files: Vec<(String, Vec<u8>)> = vec![
        ("trace.csv".into(), csv),
        (
            "metrics.json".into(),
            serde_json::to_vec_pretty(&Value::Object(metrics.clone()))?,
        ),
        ("design.json".into(), design_json),
        (
            "scenario.toml".into(),
            std::fs::read(scenario).map_err(|source| CliError::Read {
                path: scenario.to_path_buf(),
                source,
            })?,
        ),
        (
            "run.json".into(),
            serde_json::to_vec_pretty(&json!({
                "command": "simulate",
                "scenario": scenario.display().to_string(),
                "design": design.display().to_string(),
                "observer": observer.map(|p| p.display().to_string()),
                "design_integrity": integrity.record(allow_uncertified),
                "observer_integrity": observer_integrity.map(|i| i.record(allow_uncertified)),
                "manoeuvre": s.manoeuvre.name,
                "vehicle": s.params.name,
                "software": format!("lpvev {}", env!("CARGO_PKG_VERSION")),
            }))?,
        ),
    ];
    for (name, t) in &extra {
        let mut csv = Vec::new();
        t.write_csv(&mut csv)
            .map_err(|e| CliError::Simulation(e.to_string()))?;
        files.push((name.clone(), csv));
    }
    files.extend(figure_files(figure.0, &figure.1)?);
    guard.write_folder("simulate", &files)?;
    progress.finish_and_clear();
    if !quiet {
        for w in &warnings {
            eprintln!("{w}");
        }
    }
    print_metrics(&metrics, out, json, quiet);
    Ok(ExitCode::SUCCESS)
}

/// The scheduling range and pole rate of a simulated observer
/// (`crates/cli/SPECS.md`, "Stepping, sample rate and scheduling range"): the steps
/// whose scheduling speed is outside the range are counted (and, with
/// [`RangeMode::Exclude`], left out of `beta_error_rms_rad`,
/// `beta_error_max_rad` and `r_error_rms_radps`); the pole rate of the
/// observer is recorded against the plant step.  Returns the warnings.
fn limits(
    s: &Scenario,
    any: &AnyDesign,
    observer: Option<&AnyDesign>,
    trace: &Trace,
    m: &mut Map<String, Value>,
    mode: RangeMode,
) -> Result<Vec<String>, CliError> {
    let Some(l) = any.recipe().simulation_limits(any, observer) else {
        return Ok(Vec::new());
    };
    let (speed, range, pole, errors) = (l.speed_column, l.range, l.pole_rate, l.errors);
    let t = crate::recipe::closed_loop::col(trace, "t_s")?;
    let outside = OutsideRange::count(
        &t,
        &crate::recipe::closed_loop::col(trace, speed)?,
        range.0,
        range.1,
    );
    m.extend(outside.metrics(mode));
    let mut warnings: Vec<String> = outside
        .warning("simulation steps", mode)
        .into_iter()
        .collect();
    if errors && mode == RangeMode::Exclude {
        let inside = Trace {
            columns: trace.columns.clone(),
            rows: trace
                .rows
                .iter()
                .zip(&outside.mask)
                .filter(|(_, &o)| !o)
                .map(|(r, _)| r.clone())
                .collect(),
        };
        observer_metrics(m, &inside)?;
    }
    if let Some(p) = pole {
        let (pm, w) = crate::recipe::sample_rate::rate_metrics(&p, &[s.step]);
        m.extend(pm);
        warnings.extend(w);
    }
    Ok(warnings)
}

/// Whether the recipe named `name` may be an `--observer`.
fn any_observes(name: &str) -> bool {
    crate::recipe::named(name).is_some_and(|r| r.observes())
}

/// Prints the metrics (one JSON object with `--json`).
pub fn print_metrics(m: &Map<String, Value>, out: &Path, json: bool, quiet: bool) {
    if json {
        let mut o = m.clone();
        o.insert("out".into(), json!(out.display().to_string()));
        println!("{}", Value::Object(o));
    } else if !quiet {
        for (k, v) in m {
            println!("{k:<32} {v}");
        }
        println!("written to {}", out.display());
    }
}
