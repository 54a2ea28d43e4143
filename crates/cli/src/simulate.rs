//! `lpvev simulate SCENARIO --design design.json -o RUN/`: the design's
//! online block (from `lpvev-rt`, see [`crate::online`]) in closed loop with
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
//!   measurement, see [`crate::simulate_smo`].
//! * **Fault detector** designs (`fault_detector`, Cor 4.1) run the
//!   chapter-4 detector on the measurements, see [`crate::simulate_detector`].
//! * **Output-feedback** designs (`output_feedback`, Thms 5.1/5.2) run the
//!   chapter-5 yaw-rate controller, see [`crate::simulate_output_feedback`].
//! * **Delayed-feedback** designs (`delayed_feedback`, Thm 6.1) run the
//!   chapter-6 path-following feedback over the scenario's channel, see
//!   [`crate::simulate_delayed`].
//! * **Input-constrained** designs (`input_constrained`, Thm 7.2) run the
//!   chapter-7 controller stack, see [`crate::simulate_constrained`].
//!
//! `RUN/` holds `trace.csv` (the simulator's columns, then the block's:
//! `beta_hat_rad, r_hat_radps, innovation_radps` or `mz_cmd_nm,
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

use lpvev_apps::metrics::rms;
use lpvev_apps::plot::{Figure, Panel, Series};
use lpvev_vehicle::closed_loop::{ControlOutput, Controller, Simulation};
use lpvev_vehicle::log::Trace;
use lpvev_vehicle::sensors::Measurement;
use serde_json::{json, Map, Value};

use crate::design_file::{not_applicable, AnyDesign, BlockKind, DesignFile};
use crate::error::CliError;
use crate::online::{OnlineFeedback, OnlineObserver, SideslipObserver};
use crate::output_dir::Guard;
use crate::replay_detector::DetectorArgs;
use crate::sample_rate::{OutsideRange, RangeMode};
use crate::spec::scenario::{Overrides, Scenario, ScenarioSpec};
use crate::spec::{in_file, read_toml};

/// A sideslip observer as a simulator block: one exact step over each
/// period (the measurements held, as in `replay`) with the measured speed
/// `speed(y)`, the encoder steering angle `δ_sw/i_s` and the gyro yaw
/// rate; `M_z = 0`.
pub(crate) struct ObserverBlock<O: SideslipObserver> {
    pub obs: O,
    pub period: f64,
    pub steering_ratio: f64,
    /// The scheduling speed measurement.
    pub speed: fn(&Measurement) -> f64,
    /// Log a `kappa_1ps` column (observers with switching terms).
    pub log_kappa: bool,
    pub innovation: f64,
    pub kappa: f64,
    pub error: bool,
}

impl<O: SideslipObserver> ObserverBlock<O> {
    /// The block of `obs` stepped every `period` `[s]`.
    pub fn new(obs: O, period: f64, steering_ratio: f64, speed: fn(&Measurement) -> f64) -> Self {
        ObserverBlock {
            obs,
            period,
            steering_ratio,
            speed,
            log_kappa: false,
            innovation: 0.0,
            kappa: 0.0,
            error: false,
        }
    }
}

impl<O: SideslipObserver> Controller for ObserverBlock<O> {
    fn period(&self) -> f64 {
        self.period
    }
    fn update(&mut self, _t: f64, y: &Measurement, _age: f64) -> ControlOutput {
        let delta = y.delta_sw / self.steering_ratio;
        match self
            .obs
            .advance((self.speed)(y), 0.0, delta, y.r, self.period)
        {
            Ok((nu, kappa)) => {
                self.innovation = nu;
                self.kappa = kappa;
                self.error = false;
            }
            Err(_) => self.error = true,
        }
        ControlOutput::default()
    }
    fn log_columns(&self) -> Vec<String> {
        let mut c: Vec<String> = ["beta_hat_rad", "r_hat_radps", "innovation_radps"]
            .map(String::from)
            .to_vec();
        if self.log_kappa {
            c.push("kappa_1ps".into());
        }
        c.push("rt_error".into());
        c
    }
    fn log_values(&self, out: &mut Vec<f64>) {
        let x = self.obs.estimate();
        out.extend_from_slice(&[x[0], x[1], self.innovation]);
        if self.log_kappa {
            out.push(self.kappa);
        }
        out.push(f64::from(u8::from(self.error)));
    }
}

/// The observer of an observer-based feedback and the speed measurement
/// that schedules it.
type LoopObserver = (Box<dyn SideslipObserver>, fn(&Measurement) -> f64);

/// The state feedback as a simulator block.
struct FeedbackBlock {
    fb: OnlineFeedback,
    /// Observer-based feedback: `z = x̂` of this observer (stepped with the
    /// speed measurement it is scheduled by) instead of `[β_m, r_m]`.
    observer: Option<LoopObserver>,
    steering_ratio: f64,
    period: f64,
    /// Wheel torque per N·m of yaw moment, divided by the motor gain.
    command_per_nm: f64,
    mz: f64,
    saturated: bool,
    error: bool,
}

impl Controller for FeedbackBlock {
    fn period(&self) -> f64 {
        self.period
    }
    fn update(&mut self, _t: f64, y: &Measurement, _age: f64) -> ControlOutput {
        let z = match self.observer.as_mut() {
            Some((o, speed)) => {
                // The estimate after the step with the yaw moment being applied.
                let delta = y.delta_sw / self.steering_ratio;
                if o.advance(speed(y), self.mz, delta, y.r, self.period)
                    .is_err()
                {
                    self.error = true;
                }
                o.estimate()
            }
            None => [y.beta_gps, y.r],
        };
        match self.fb.step(y.vx_wheel, z) {
            Ok((mz, sat)) => {
                self.mz = mz;
                self.saturated = sat;
                self.error = false;
            }
            Err(_) => {
                // Fallback of a rejected step: no yaw moment.
                self.mz = 0.0;
                self.error = true;
            }
        }
        let u = self.mz * self.command_per_nm;
        ControlOutput {
            motor: [-u, u, -u, u],
            ..Default::default()
        }
    }
    fn log_columns(&self) -> Vec<String> {
        let mut c: Vec<String> = ["mz_cmd_nm", "mz_saturated", "rt_error"]
            .map(String::from)
            .to_vec();
        if self.observer.is_some() {
            c.extend(["beta_hat_rad".into(), "r_hat_radps".into()]);
        }
        c
    }
    fn log_values(&self, out: &mut Vec<f64>) {
        let x = self.observer.as_ref().map(|(o, _)| o.estimate());
        out.extend_from_slice(&[
            self.mz,
            f64::from(u8::from(self.saturated)),
            f64::from(u8::from(self.error)),
        ]);
        if let Some(x) = x {
            out.extend_from_slice(&x);
        }
    }
}

/// One simulated case: its metrics and, on request, its trace.
pub struct CaseResult {
    /// `metrics.json` (keys in the module doc).
    pub metrics: Map<String, Value>,
    /// The trace with the block's columns.
    pub trace: Trace,
    /// The uncontrolled run (state feedback only).
    pub baseline: Option<Trace>,
}

/// The scenario's simulation, without a block.
pub(crate) fn simulation(s: &Scenario) -> Result<Simulation, CliError> {
    let sim_err = |e: lpvev_vehicle::VehicleError| CliError::Simulation(e.to_string());
    let mut sim = Simulation::new(s.params.clone(), s.manoeuvre.clone(), s.step)
        .map_err(sim_err)?
        .with_sensors(s.sensors.clone())
        .with_faults(s.faults.clone())
        .stop_on_spin(true);
    if let Some(c) = &s.channel {
        sim = sim.with_sensor_channel(c.clone()).map_err(sim_err)?;
    }
    if let Some(d) = &s.driver {
        sim.driver_mut().preview = d.clone();
    }
    Ok(sim)
}

fn col(trace: &Trace, name: &str) -> Result<Vec<f64>, CliError> {
    trace
        .column(name)
        .ok_or_else(|| CliError::Simulation(format!("trace has no column `{name}`")))
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// Runs one scenario with the design's block (and, for a feedback, the
/// uncontrolled baseline).
/// `observer` (a state-feedback design only) makes the feedback
/// observer-based: `M_z = K(vx) x̂`, `x̂` from an observer design (stepped
/// with the wheel-speed `vx`) or a `sliding_mode_observer` design (stepped
/// with the chapter-2 uncertain speed `v̂x`, as in `simulate` of that
/// design; `M_z` is its unknown input).
pub fn run_case(
    s: &Scenario,
    d: &DesignFile,
    observer: Option<&AnyDesign>,
) -> Result<CaseResult, CliError> {
    if observer.is_some() && d.kind != BlockKind::StateFeedback {
        return Err(CliError::Usage(
            "--observer needs a state-feedback --design".into(),
        ));
    }
    let sim_err = |e: lpvev_vehicle::VehicleError| CliError::Simulation(e.to_string());
    let block: Box<dyn Controller> = match d.kind {
        BlockKind::Observer => Box::new(ObserverBlock::new(
            OnlineObserver::new(d)?,
            s.step,
            s.params.steering_ratio,
            |y| y.vx_wheel,
        )),
        BlockKind::StateFeedback => {
            let p = &s.params;
            let limit = p.motor.t_max * (p.tf + p.tr) / p.re;
            Box::new(FeedbackBlock {
                fb: OnlineFeedback::new(d, limit)?,
                observer: match observer {
                    None => None,
                    Some(AnyDesign::Block(o)) => Some((
                        Box::new(OnlineObserver::new(o)?) as Box<dyn SideslipObserver>,
                        |y: &Measurement| y.vx_wheel,
                    )),
                    Some(AnyDesign::Book(o)) => Some((
                        Box::new(crate::online_smo::OnlineSmo::new(o)?)
                            as Box<dyn SideslipObserver>,
                        |y: &Measurement| y.vx_factor,
                    )),
                },
                steering_ratio: p.steering_ratio,
                period: s.step,
                command_per_nm: p.re / ((p.tf + p.tr) * p.motor.gain),
                mz: 0.0,
                saturated: false,
                error: false,
            })
        }
    };
    let mut sim = simulation(s)?.with_controller(block);
    let summary = sim.run().map_err(sim_err)?;
    let trace = sim.trace().clone();
    let beta = col(&trace, "beta_rad")?;
    let mut m = base_metrics(&summary, &trace)?;
    let mut baseline = None;
    match d.kind {
        BlockKind::Observer => observer_metrics(&mut m, &trace)?,
        BlockKind::StateFeedback => {
            let mz = col(&trace, "mz_cmd_nm")?;
            let sat = col(&trace, "mz_saturated")?;
            m.insert("max_abs_mz_nm".into(), json!(max_abs(&mz)));
            let frac = sat.iter().filter(|&&x| x != 0.0).count() as f64 / sat.len().max(1) as f64;
            m.insert("saturated_fraction".into(), json!(frac));
            if let Some(bh) = trace.column("beta_hat_rad") {
                let eb: Vec<f64> = beta.iter().zip(&bh).map(|(a, b)| a - b).collect();
                m.insert("beta_error_rms_rad".into(), json!(rms(&eb)));
            }
            let mut base = simulation(s)?;
            base.run().map_err(sim_err)?;
            let bt = base.trace().clone();
            m.insert(
                "uncontrolled_max_abs_beta_rad".into(),
                json!(max_abs(&col(&bt, "beta_rad")?)),
            );
            m.insert(
                "uncontrolled_max_abs_r_radps".into(),
                json!(max_abs(&col(&bt, "r_radps")?)),
            );
            baseline = Some(bt);
        }
    }
    Ok(CaseResult {
        metrics: m,
        trace,
        baseline,
    })
}

/// The vehicle's metrics every run has: `t_end_s`, `max_abs_beta_rad`,
/// `max_abs_r_radps`, `max_abs_ay_mps2`, `final_vx_mps`, `spun_out`.
pub(crate) fn vehicle_metrics(
    summary: &lpvev_vehicle::closed_loop::RunSummary,
    trace: &Trace,
) -> Result<Map<String, Value>, CliError> {
    let mut m = Map::new();
    m.insert("t_end_s".into(), json!(summary.t_end));
    m.insert(
        "max_abs_beta_rad".into(),
        json!(max_abs(&col(trace, "beta_rad")?)),
    );
    m.insert(
        "max_abs_r_radps".into(),
        json!(max_abs(&col(trace, "r_radps")?)),
    );
    m.insert("max_abs_ay_mps2".into(), json!(summary.max_abs_ay));
    m.insert("final_vx_mps".into(), json!(summary.final_vx));
    m.insert("spun_out".into(), json!(summary.spun_out));
    Ok(m)
}

/// Steps of the block rejected by the runtime (non-zero `rt_error` rows).
pub(crate) fn rt_error_count(trace: &Trace) -> Result<usize, CliError> {
    Ok(col(trace, "rt_error")?
        .iter()
        .filter(|&&e| e != 0.0)
        .count())
}

/// The metrics of the module doc's first rows: [`vehicle_metrics`],
/// `beta_rms_rad` and `rt_errors`.
pub(crate) fn base_metrics(
    summary: &lpvev_vehicle::closed_loop::RunSummary,
    trace: &Trace,
) -> Result<Map<String, Value>, CliError> {
    let mut m = vehicle_metrics(summary, trace)?;
    m.insert("beta_rms_rad".into(), json!(rms(&col(trace, "beta_rad")?)));
    m.insert("rt_errors".into(), json!(rt_error_count(trace)?));
    Ok(m)
}

/// The estimation errors of an observer run against the simulator's truth.
pub(crate) fn observer_metrics(m: &mut Map<String, Value>, trace: &Trace) -> Result<(), CliError> {
    let beta = col(trace, "beta_rad")?;
    let r = col(trace, "r_radps")?;
    let bh = col(trace, "beta_hat_rad")?;
    let rh = col(trace, "r_hat_radps")?;
    let eb: Vec<f64> = beta.iter().zip(&bh).map(|(a, b)| a - b).collect();
    let er: Vec<f64> = r.iter().zip(&rh).map(|(a, b)| a - b).collect();
    m.insert("beta_error_rms_rad".into(), json!(rms(&eb)));
    m.insert("beta_error_max_rad".into(), json!(max_abs(&eb)));
    m.insert("r_error_rms_radps".into(), json!(rms(&er)));
    Ok(())
}

/// The sideslip and yaw-rate panels of an observer run (true and estimated).
pub(crate) fn observer_panels(trace: &Trace) -> Result<[Panel; 2], CliError> {
    let t = col(trace, "t_s")?;
    let deg = |v: Vec<f64>| v.into_iter().map(f64::to_degrees).collect::<Vec<_>>();
    Ok([
        Panel::new("t [s]", "β [deg]")
            .title("sideslip: true and estimated")
            .series(Series::trace(
                "β (simulator)",
                &t,
                &deg(col(trace, "beta_rad")?),
            ))
            .series(Series::dashed(
                "β̂ (observer)",
                t.iter().copied().zip(deg(col(trace, "beta_hat_rad")?)),
            )),
        Panel::new("t [s]", "r [deg/s]")
            .title("yaw rate")
            .series(Series::trace(
                "r (simulator)",
                &t,
                &deg(col(trace, "r_radps")?),
            ))
            .series(Series::dashed(
                "r̂ (observer)",
                t.iter().copied().zip(deg(col(trace, "r_hat_radps")?)),
            )),
    ])
}

/// The scheduling-speed panel.
pub(crate) fn speed_panel(trace: &Trace) -> Result<Panel, CliError> {
    let t = col(trace, "t_s")?;
    Ok(Panel::new("t [s]", "vx [m/s]")
        .title("speed (scheduling parameter)")
        .series(Series::trace("vx", &t, &col(trace, "vx_mps")?)))
}

/// The trace figure of a run.
pub fn figure(d: &DesignFile, c: &CaseResult) -> Result<Figure, CliError> {
    let t = col(&c.trace, "t_s")?;
    let deg = |v: Vec<f64>| v.into_iter().map(f64::to_degrees).collect::<Vec<_>>();
    let beta = deg(col(&c.trace, "beta_rad")?);
    let r = deg(col(&c.trace, "r_radps")?);
    let fig = match d.kind {
        BlockKind::Observer => {
            let [b, y] = observer_panels(&c.trace)?;
            Figure::new(format!("{} — closed-loop simulation", d.theorem))
                .panel(b)
                .panel(y)
        }
        BlockKind::StateFeedback => {
            let base = c
                .baseline
                .as_ref()
                .ok_or_else(|| CliError::Simulation("no uncontrolled run".into()))?;
            let tb = col(base, "t_s")?;
            Figure::new(format!("{} — closed-loop simulation", d.theorem))
                .panel(
                    Panel::new("t [s]", "β [deg]")
                        .title("sideslip")
                        .series(Series::trace("controlled", &t, &beta))
                        .series(Series::dashed(
                            "uncontrolled",
                            tb.iter().copied().zip(deg(col(base, "beta_rad")?)),
                        )),
                )
                .panel(
                    Panel::new("t [s]", "r [deg/s]")
                        .title("yaw rate")
                        .series(Series::trace("controlled", &t, &r))
                        .series(Series::dashed(
                            "uncontrolled",
                            tb.iter().copied().zip(deg(col(base, "r_radps")?)),
                        )),
                )
                .panel(
                    Panel::new("t [s]", "M_z [N·m]")
                        .title("yaw moment command")
                        .series(Series::trace("M_z", &t, &col(&c.trace, "mz_cmd_nm")?)),
                )
        }
    };
    Ok(fig.panel(speed_panel(&c.trace)?))
}

/// SVG and PNG files of a figure.
pub fn figure_files(stem: &str, fig: &Figure) -> Result<Vec<(String, Vec<u8>)>, CliError> {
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
    detector: DetectorArgs,
    design: &Path,
) -> Result<Run, CliError> {
    if let (Some(_), AnyDesign::Book(d)) = (observer, any) {
        return Err(CliError::Usage(format!(
            "--observer needs a state-feedback --design, not a {}",
            d.recipe
        )));
    }
    let mut extra: Vec<(String, Trace)> = Vec::new();
    let (trace, mut metrics, figure) = match any {
        AnyDesign::Block(d) => {
            let c = run_case(s, d, observer)?;
            let fig = figure(d, &c)?;
            (c.trace, c.metrics, ("traces", fig))
        }
        AnyDesign::Book(d) if d.recipe == "fault_detector" => {
            let c = crate::simulate_detector::run_case(s, d, detector)?;
            let fig = crate::replay_detector::figure(
                &d.theorem,
                &c.rows,
                detector.threshold,
                crate::replay_detector::first_alarm(&c.metrics),
                c.metrics.get("fault_time_s").and_then(Value::as_f64),
            );
            (c.trace, c.metrics, ("detector", fig))
        }
        AnyDesign::Book(d) if d.recipe == "sliding_mode_observer" => {
            let c = crate::simulate_smo::run_case(s, d)?;
            (c.trace, c.metrics, ("traces", c.figure))
        }
        AnyDesign::Book(d) if d.recipe == "output_feedback" => {
            let c = crate::simulate_output_feedback::run_case(s, d)?;
            (c.trace, c.metrics, ("traces", c.figure))
        }
        AnyDesign::Book(d) if d.recipe == "delayed_feedback" => {
            let c = crate::simulate_delayed::run_case(s, d)?;
            extra = c.extra;
            (c.trace, c.metrics, ("traces", c.figure))
        }
        AnyDesign::Book(d) if d.recipe == "input_constrained" => {
            let c = crate::simulate_constrained::run_case(s, d)?;
            extra = c.extra;
            (c.trace, c.metrics, ("traces", c.figure))
        }
        AnyDesign::Book(d) => return Err(not_applicable(design, &d.recipe)),
    };
    let warnings = limits(s, any, observer, &trace, &mut metrics, RangeMode::Include)?;
    Ok(Run {
        trace,
        metrics,
        figure,
        extra,
        warnings,
    })
}

/// Runs the subcommand.
#[allow(clippy::too_many_arguments)] // one per command-line option
pub fn run(
    scenario: &Path,
    design: &Path,
    observer: Option<&Path>,
    out: &Path,
    args: crate::replay::RunArgs,
    json: bool,
    quiet: bool,
    allow_uncertified: bool,
) -> Result<ExitCode, CliError> {
    let crate::replay::RunArgs {
        detector,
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
            AnyDesign::Book(d) if d.recipe != "sliding_mode_observer" => {
                Err(CliError::Usage(format!(
                "--observer {}: a {} design cannot be the observer of an observer-based feedback; \
                 --observer takes an observer design (recipes observer, finite_frequency_observer, \
                 sliding_mode_observer)",
                p.display(),
                d.recipe
            )))
            }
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
    } = run_design(&s, &any, obs.as_ref(), detector, design)?;
    if mode == RangeMode::Exclude {
        warnings = limits(&s, &any, obs.as_ref(), &trace, &mut metrics, mode)?;
    }
    let design_json = match &any {
        AnyDesign::Block(d) => serde_json::to_vec_pretty(d)?,
        AnyDesign::Book(d) => serde_json::to_vec_pretty(d)?,
    };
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
    // (scheduling speed column, range, pole rate, observer errors in the trace)
    let (speed, range, pole, errors) = match (any, observer) {
        (AnyDesign::Block(d), None) => (
            "vx_wheel_mps",
            (d.scheduling.v_min_mps, d.scheduling.v_max_mps),
            crate::sample_rate::of_block(d),
            d.kind == BlockKind::Observer,
        ),
        (AnyDesign::Block(d), Some(AnyDesign::Block(o))) => (
            "vx_wheel_mps",
            (
                d.scheduling.v_min_mps.max(o.scheduling.v_min_mps),
                d.scheduling.v_max_mps.min(o.scheduling.v_max_mps),
            ),
            crate::sample_rate::of_block(o),
            false,
        ),
        (AnyDesign::Book(d), _) if d.recipe == "sliding_mode_observer" => (
            "vx_factor_mps",
            (d.scheduling.v_min_mps, d.scheduling.v_max_mps),
            crate::sample_rate::of_smo(d),
            true,
        ),
        _ => return Ok(Vec::new()),
    };
    let t = col(trace, "t_s")?;
    let outside = OutsideRange::count(&t, &col(trace, speed)?, range.0, range.1);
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
        let (pm, w) = crate::sample_rate::rate_metrics(&p, &[s.step]);
        m.extend(pm);
        warnings.extend(w);
    }
    Ok(warnings)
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
