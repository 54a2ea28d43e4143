//! The simulator blocks of the chapter-1 designs and the run metrics and
//! figures every recipe shares: a sideslip observer stepped exactly over
//! each plant step ([`ObserverBlock`]), the yaw-moment state feedback,
//! plain or observer-based ([`FeedbackBlock`] via [`run_case`]), and the
//! metric and panel helpers the recipes' `simulate` use (keys in
//! [`crate::simulate`]'s module doc).

use lpvev_apps::metrics::rms;
use lpvev_apps::plot::{Figure, Panel, Series};
use lpvev_vehicle::closed_loop::{ControlOutput, Controller, Simulation};
use lpvev_vehicle::log::Trace;
use lpvev_vehicle::sensors::Measurement;
use serde_json::{json, Map, Value};

use crate::error::CliError;
use crate::recipe::bicycle::online::{OnlineFeedback, OnlineObserver, SideslipObserver};
use crate::recipe::design_file::{BicycleDesign, OnlineKind};
use crate::spec::scenario::Scenario;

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
pub type LoopObserver = (Box<dyn SideslipObserver>, fn(&Measurement) -> f64);

/// Builds the observer of an observer-based feedback (called once the
/// feedback design is known to be a state feedback).
pub type LoopSource<'a> = &'a dyn Fn() -> Result<LoopObserver, CliError>;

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

/// The column `name` of a simulator trace (an error naming it when absent).
pub fn col(trace: &Trace, name: &str) -> Result<Vec<f64>, CliError> {
    trace
        .column(name)
        .ok_or_else(|| CliError::Simulation(format!("trace has no column `{name}`")))
}

/// The largest absolute value of `v` (0 when empty).
pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// Runs one scenario with the design's block (and, for a feedback, the
/// uncontrolled baseline).
/// `observer` (a state-feedback design only) makes the feedback
/// observer-based: `M_z = K(vx) x̂`, `x̂` from the observer it builds
/// (the observer design's recipe chooses the speed measurement that
/// schedules it, [`crate::recipe::Recipe::loop_observer`]).
pub fn run_case(
    s: &Scenario,
    d: &BicycleDesign,
    observer: Option<LoopSource<'_>>,
) -> Result<CaseResult, CliError> {
    if observer.is_some() && d.kind != OnlineKind::StateFeedback {
        return Err(CliError::Usage(
            "--observer needs a state-feedback --design".into(),
        ));
    }
    let sim_err = |e: lpvev_vehicle::VehicleError| CliError::Simulation(e.to_string());
    let block: Box<dyn Controller> = match d.kind {
        OnlineKind::Observer => Box::new(ObserverBlock::new(
            OnlineObserver::new(d)?,
            s.step,
            s.params.steering_ratio,
            |y| y.vx_wheel,
        )),
        OnlineKind::StateFeedback => {
            let p = &s.params;
            let limit = p.motor.t_max * (p.tf + p.tr) / p.re;
            Box::new(FeedbackBlock {
                fb: OnlineFeedback::new(d, limit)?,
                observer: observer.map(|make| make()).transpose()?,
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
        OnlineKind::Observer => observer_metrics(&mut m, &trace)?,
        OnlineKind::StateFeedback => {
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
pub fn figure(d: &BicycleDesign, c: &CaseResult) -> Result<Figure, CliError> {
    let t = col(&c.trace, "t_s")?;
    let deg = |v: Vec<f64>| v.into_iter().map(f64::to_degrees).collect::<Vec<_>>();
    let beta = deg(col(&c.trace, "beta_rad")?);
    let r = deg(col(&c.trace, "r_radps")?);
    let fig = match d.kind {
        OnlineKind::Observer => {
            let [b, y] = observer_panels(&c.trace)?;
            Figure::new(format!("{} — closed-loop simulation", d.theorem))
                .panel(b)
                .panel(y)
        }
        OnlineKind::StateFeedback => {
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
