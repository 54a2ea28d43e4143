//! The simulator block of a bicycle-layout design: the observer, or the
//! yaw-moment state feedback `M_z = K(vx) [β_m, r_m]ᵀ` (observer-based with
//! `--observer`), with the uncontrolled run of a feedback for comparison.

use lpvev_apps::metrics::rms;
use lpvev_apps::plot::{Figure, Panel, Series};
use lpvev_vehicle::closed_loop::{ControlOutput, Controller};
use lpvev_vehicle::log::Trace;
use lpvev_vehicle::sensors::Measurement;
use serde_json::{json, Map, Value};

use super::online::OnlineFeedback;
use crate::error::CliError;
use crate::recipe::closed_loop::{
    base_metrics, col, max_abs, observer_metrics, observer_panels, simulation, speed_panel,
    ObserverBlock, BETA_TRUTH, R_TRUTH,
};
use crate::recipe::design_file::{BicycleDesign, OnlineKind};
use crate::recipe::sideslip::LoopObserver;
use crate::spec::scenario::Scenario;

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
    /// The age of the GNSS sample held at the last update.
    gps_age: Option<f64>,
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
                let sensed = crate::recipe::measurements::Sensed {
                    r: y.r,
                    ay: Some(y.ay),
                    p: Some(y.p),
                    gnss: crate::recipe::closed_loop::gnss_sample(
                        o.uses_gnss(),
                        y,
                        &mut self.gps_age,
                    ),
                };
                if o.advance(speed(y), self.mz, delta, &sensed, self.period)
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
    if observer.is_some() && d.data.kind != OnlineKind::StateFeedback {
        return Err(CliError::Usage(
            "--observer needs a state-feedback --design".into(),
        ));
    }
    let sim_err = |e: lpvev_vehicle::VehicleError| CliError::Simulation(e.to_string());
    let block: Box<dyn Controller> = match d.data.kind {
        OnlineKind::Observer => Box::new(ObserverBlock::new(
            super::blended(d)?,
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
                gps_age: None,
            })
        }
    };
    let mut sim = simulation(s)?.with_controller(block);
    let summary = sim.run().map_err(sim_err)?;
    let trace = sim.trace().clone();
    let beta = col(&trace, "beta_rad")?;
    let mut m = base_metrics(&summary, &trace)?;
    let mut baseline = None;
    match d.data.kind {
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

/// The trace figure of a run.
pub fn figure(d: &BicycleDesign, c: &CaseResult) -> Result<Figure, CliError> {
    let t = col(&c.trace, "t_s")?;
    let deg = |v: Vec<f64>| v.into_iter().map(f64::to_degrees).collect::<Vec<_>>();
    let beta = deg(col(&c.trace, "beta_rad")?);
    let r = deg(col(&c.trace, "r_radps")?);
    let fig = match d.data.kind {
        OnlineKind::Observer => {
            let [b, y] = observer_panels(&c.trace)?;
            Figure::new(format!("{} — closed-loop simulation", d.theorem))
                .comparison(b, BETA_TRUTH, "β̂ − β [deg]")
                .comparison(y, R_TRUTH, "r̂ − r [deg/s]")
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
