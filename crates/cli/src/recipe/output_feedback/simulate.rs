//! `lpvev simulate SCENARIO --design design.json -o RUN/` with an
//! `output_feedback` design (Theorems 5.1/5.2): the chapter-5 online
//! controller (`lpvev_apps::ch5::sim::YawController`, built on
//! `lpvev_rt::output_feedback::DynamicOutputFeedback` with exact ZOH at
//! 1 ms and `lpvev_rt::weights::InverseSpeedWeights` over the design's
//! range) in closed loop with the simulator: it tracks the yaw-rate
//! reference (5.43) `r_r = vx δ_d / (L (1 + k_us vx²))` from the gyro and
//! the driver's road-wheel command, and realises its yaw moment `ΔM₁` as
//! opposite front in-wheel motor forces `±ΔM₁/(2 l_s)` added to the
//! driver's.  The same scenario runs uncontrolled for comparison (the
//! book's case: `[[faults]] kind = "failure"`, the steering motor failed).
//!
//! `RUN/trace.csv` holds the simulator's columns, then `r_ref_radps,
//! yaw_err_radps, dm1_cmd_nm, fxfl_cmd_n, fxfr_cmd_n`; figure `traces`.
//!
//! # metrics.json keys (output feedback, besides the common ones)
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `yaw_error_rms_radps` | RMS of `r − r_r` with the controller | rad/s |
//! | `uncontrolled_yaw_error_rms_radps` | the same without it | rad/s |
//! | `max_abs_dm1_nm` | largest \|ΔM₁\| commanded | N·m |

use faer::Mat;
use lpvev_apps::ch5::model::yaw_rate_reference;
use lpvev_apps::ch5::sim::YawController;
use lpvev_apps::metrics::rms;
use lpvev_apps::plot::{Figure, Panel, Series};
use lpvev_lpv::synthesis::output_feedback::DynamicController;
use lpvev_lpv::SchedulingMap;
use lpvev_vehicle::log::Trace;
use serde_json::{json, Map, Value};

use crate::error::CliError;
use crate::matrix::Rows;
use crate::recipe::closed_loop::col;
use crate::recipe::design_file::DetailedDesign;
use crate::spec::scenario::Scenario;

fn mat(m: &Rows, field: &str, rows: usize, cols: usize) -> Result<Mat<f64>, CliError> {
    crate::matrix::dynamic_rows(m, field, rows, cols).map_err(CliError::Usage)
}

fn list(ms: &[Rows], field: &str, rows: usize, cols: usize) -> Result<Vec<Mat<f64>>, CliError> {
    if ms.len() != 2 {
        return Err(CliError::Usage(format!(
            "field `{field}`: expected 2 vertex matrices"
        )));
    }
    ms.iter()
        .enumerate()
        .map(|(j, m)| mat(m, &format!("{field}[{j}]"), rows, cols))
        .collect()
}

/// The controller (5.25) of an `output_feedback` design file
/// (`ak`, `bk`, `ck`, `dk`; order 2, single input and output).
pub fn controller_of(d: &DetailedDesign) -> Result<DynamicController, CliError> {
    let x: &super::Data = crate::recipe::detailed::own(d, "output_feedback")?;
    if x.ak.len() != 2 {
        return Err(CliError::Usage(
            "field `ak`: expected 2 × 2 matrices".into(),
        ));
    }
    let ak =
        x.ak.iter()
            .enumerate()
            .map(|(i, row)| list(row, &format!("ak[{i}]"), 2, 2))
            .collect::<Result<Vec<_>, _>>()?;
    Ok(DynamicController {
        ak,
        bk: list(&x.bk, "bk", 2, 1)?,
        ck: list(&x.ck, "ck", 1, 2)?,
        dk: mat(&x.dk, "dk", 1, 1)?,
        map: SchedulingMap::InverseSpeed {
            v_min: d.scheduling.v_min_mps,
            v_max: d.scheduling.v_max_mps,
        },
    })
}

/// One run: metrics, the controlled trace and the figure.
pub struct FeedbackRun {
    /// `metrics.json`.
    pub metrics: Map<String, Value>,
    /// The controlled trace.
    pub trace: Trace,
    /// The figure.
    pub figure: Figure,
}

/// `r − r_r` along a trace.
fn yaw_error(s: &Scenario, trace: &Trace) -> Result<Vec<f64>, CliError> {
    let vx = col(trace, "vx_mps")?;
    let delta = col(trace, "delta_cmd_rad")?;
    let r = col(trace, "r_radps")?;
    Ok(vx
        .iter()
        .zip(&delta)
        .zip(&r)
        .map(|((&v, &dl), &r)| r - yaw_rate_reference(&s.params, v, dl))
        .collect())
}

/// Runs the scenario with the controller of `d` and without it.
pub fn run_case(s: &Scenario, d: &DetailedDesign) -> Result<FeedbackRun, CliError> {
    let k = controller_of(d)?;
    let block = YawController::in_range(
        &k,
        &s.params,
        d.scheduling.v_min_mps,
        d.scheduling.v_max_mps,
    )
    .map_err(|e| CliError::Runtime(e.to_string()))?;
    let sim_err = |e: lpvev_vehicle::VehicleError| CliError::Simulation(e.to_string());
    let mut sim = crate::recipe::closed_loop::simulation(s)?.with_controller(Box::new(block));
    let summary = sim.run().map_err(sim_err)?;
    let trace = sim.trace().clone();
    let mut base = crate::recipe::closed_loop::simulation(s)?;
    base.run().map_err(sim_err)?;
    let bt = base.trace().clone();
    let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let r = col(&trace, "r_radps")?;
    let err = yaw_error(s, &trace)?;
    let err_base = yaw_error(s, &bt)?;
    let dm1 = col(&trace, "dm1_cmd_nm")?;
    let mut m = crate::recipe::closed_loop::vehicle_metrics(&summary, &trace)?;
    m.insert("yaw_error_rms_radps".into(), json!(rms(&err)));
    m.insert(
        "uncontrolled_yaw_error_rms_radps".into(),
        json!(rms(&err_base)),
    );
    m.insert("max_abs_dm1_nm".into(), json!(max_abs(&dm1)));
    let t = col(&trace, "t_s")?;
    let tb = col(&bt, "t_s")?;
    let deg = |v: &[f64]| v.iter().map(|x| x.to_degrees()).collect::<Vec<_>>();
    let r_ref = col(&trace, "r_ref_radps")?;
    let figure = Figure::new("Dynamic output feedback (Thms 5.1/5.2) — closed-loop simulation")
        .panel(
            Panel::new("t [s]", "r [deg/s]")
                .title("yaw rate: reference (5.43), controlled, uncontrolled")
                .series(Series::trace("r_r (reference)", &t, &deg(&r_ref)))
                .series(Series::trace("r (controlled)", &t, &deg(&r)))
                .series(Series::dashed(
                    "r (uncontrolled)",
                    tb.iter().copied().zip(deg(&col(&bt, "r_radps")?)),
                )),
        )
        .panel(
            Panel::new("t [s]", "ΔM₁ [N·m]")
                .title("yaw moment command")
                .series(Series::trace("ΔM₁", &t, &dm1)),
        )
        .panel(
            Panel::new("t [s]", "vx [m/s]")
                .title("speed (scheduling parameter)")
                .series(Series::trace("vx", &t, &col(&trace, "vx_mps")?)),
        );
    Ok(FeedbackRun {
        metrics: m,
        trace,
        figure,
    })
}
