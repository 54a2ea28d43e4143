//! `lpvev simulate SCENARIO --design design.json -o RUN/ [--threshold J_TH]
//! [--warmup T]` with a `fault_detector` design: the chapter-4 detector
//! ([`crate::recipe::fault_detector::online`], the `lpvev-rt` blocks) runs at
//! [`DETECTOR_STEP`] (rounded to a multiple of the plant step) on the
//! simulator's measurements — gyro yaw rate, wheel-speed `vx`, and the
//! driver's road-wheel command through the nominal actuator model — while
//! the scenario's `[[faults]]` act on the steering actuator.  The detector
//! does not act on the vehicle.
//!
//! `RUN/trace.csv` holds the simulator's columns, then `delta_model_rad,
//! r_hat_radps, residual_radps, j_rad2ps2, alarm, rt_error`; the figure is
//! `detector.svg`/`.png` (`J(t)` with the threshold, the fault onset and
//! the alarm time).
//!
//! # metrics.json keys (fault detector, besides the common ones)
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `threshold` | `J_th` (`null`: none, never alarms) | (rad/s)² |
//! | `warmup_s` | warm-up | s |
//! | `fault_time_s` | earliest fault onset of the scenario (`null`: none) | s |
//! | `max_j_before_fault` | largest `J` after the warm-up and before the fault (whole run without a fault) | (rad/s)² |
//! | `max_j` | largest `J` after the warm-up | (rad/s)² |
//! | `first_alarm_s` | first alarm (`null`: none) | s |
//! | `false_alarm` | an alarm before the fault onset (any alarm without a fault) | — |
//! | `detection_delay_s` | first alarm at or after the onset minus the onset (`null`: not detected) | s |

use lpvev_vehicle::closed_loop::{ControlOutput, Controller};
use lpvev_vehicle::log::Trace;
use lpvev_vehicle::sensors::Measurement;
use serde_json::{json, Map};

use crate::error::CliError;
use crate::recipe::closed_loop::col;
use crate::recipe::design_file::DetailedDesign;
use crate::recipe::fault_detector::online::{actuator_of, DetectorSample, OnlineDetector};
use crate::recipe::fault_detector::replay::DetectorArgs;
use crate::spec::scenario::Scenario;

/// Detector sample period `[s]` (chapter 4: 100 Hz).
pub const DETECTOR_STEP: f64 = 0.01;

struct DetectorBlock {
    det: OnlineDetector,
    period: f64,
    last: DetectorSample,
    error: bool,
}

impl Controller for DetectorBlock {
    fn period(&self) -> f64 {
        self.period
    }
    fn update(&mut self, _t: f64, y: &Measurement, _age: f64) -> ControlOutput {
        match self
            .det
            .step(y.driver.delta_cmd, y.r, y.vx_wheel, self.period)
        {
            Ok(s) => {
                self.last = s;
                self.error = false;
            }
            Err(_) => self.error = true,
        }
        ControlOutput::default()
    }
    fn log_columns(&self) -> Vec<String> {
        [
            "delta_model_rad",
            "r_hat_radps",
            "residual_radps",
            "j_rad2ps2",
            "alarm",
            "rt_error",
        ]
        .map(String::from)
        .to_vec()
    }
    fn log_values(&self, out: &mut Vec<f64>) {
        let s = &self.last;
        out.extend_from_slice(&[
            s.delta,
            s.r_hat,
            s.residual,
            s.j,
            f64::from(u8::from(s.alarm)),
            f64::from(u8::from(self.error)),
        ]);
    }
}

/// One simulated run with the detector: metrics, trace and the figure rows
/// (layout of [`crate::recipe::fault_detector::replay::COLUMNS`]).
pub struct DetectorRun {
    /// `metrics.json`.
    pub metrics: Map<String, serde_json::Value>,
    /// The trace with the detector's columns.
    pub trace: Trace,
    /// Rows for [`crate::recipe::fault_detector::replay::figure`].
    pub rows: Vec<Vec<f64>>,
}

/// Runs the scenario with the detector of `d`.
pub fn run_case(
    s: &Scenario,
    d: &DetailedDesign,
    args: DetectorArgs,
) -> Result<DetectorRun, CliError> {
    args.validate()?;
    let sim_err = |e: lpvev_vehicle::VehicleError| CliError::Simulation(e.to_string());
    let period = (DETECTOR_STEP / s.step).round().max(1.0) * s.step;
    let warmup = (args.warmup / period).round() as u64;
    let det = OnlineDetector::new(
        d,
        args.threshold.unwrap_or(f64::INFINITY),
        warmup,
        actuator_of(d)?,
    )?;
    let block = DetectorBlock {
        det,
        period,
        last: DetectorSample {
            residual: 0.0,
            j: 0.0,
            alarm: false,
            r_hat: 0.0,
            delta: 0.0,
        },
        error: false,
    };
    let mut sim = crate::recipe::closed_loop::simulation(s)?.with_controller(Box::new(block));
    let summary = sim.run().map_err(sim_err)?;
    let trace = sim.trace().clone();
    let t = col(&trace, "t_s")?;
    let j = col(&trace, "j_rad2ps2")?;
    let alarm = col(&trace, "alarm")?;
    let fault = s.faults.iter().map(|f| f.at).reduce(f64::min);
    let t0 = t.first().copied().unwrap_or(0.0) + args.warmup;
    let before = |ti: f64| fault.is_none_or(|tf| ti < tf);
    let max_j_before = t
        .iter()
        .zip(&j)
        .filter(|(ti, _)| **ti >= t0 && before(**ti))
        .fold(0.0f64, |m, (_, x)| m.max(*x));
    let max_j = t
        .iter()
        .zip(&j)
        .filter(|(ti, _)| **ti >= t0)
        .fold(0.0f64, |m, (_, x)| m.max(*x));
    let alarm_times: Vec<f64> = t
        .iter()
        .zip(&alarm)
        .filter(|(_, a)| **a != 0.0)
        .map(|(ti, _)| *ti)
        .collect();
    let first_alarm = alarm_times.first().copied();
    let false_alarm = alarm_times.iter().any(|&ta| before(ta));
    let delay = fault.and_then(|tf| alarm_times.iter().find(|&&ta| ta >= tf).map(|ta| ta - tf));
    let mut m = crate::recipe::closed_loop::vehicle_metrics(&summary, &trace)?;
    m.insert(
        "rt_errors".into(),
        json!(crate::recipe::closed_loop::rt_error_count(&trace)?),
    );
    m.insert("threshold".into(), json!(args.threshold));
    m.insert("warmup_s".into(), json!(args.warmup));
    m.insert("fault_time_s".into(), json!(fault));
    m.insert("max_j_before_fault".into(), json!(max_j_before));
    m.insert("max_j".into(), json!(max_j));
    m.insert("first_alarm_s".into(), json!(first_alarm));
    m.insert("false_alarm".into(), json!(false_alarm));
    m.insert("detection_delay_s".into(), json!(delay));
    let names = [
        "t_s",
        "vx_wheel_mps",
        "delta_cmd_rad",
        "delta_model_rad",
        "r_meas_radps",
        "r_hat_radps",
        "residual_radps",
        "j_rad2ps2",
        "alarm",
    ];
    let cols = names
        .iter()
        .map(|n| col(&trace, n))
        .collect::<Result<Vec<_>, _>>()?;
    let rows = (0..t.len())
        .map(|i| cols.iter().map(|c| c[i]).collect())
        .collect();
    Ok(DetectorRun {
        metrics: m,
        trace,
        rows,
    })
}
