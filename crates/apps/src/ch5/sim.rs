//! The closed-loop runs of Section 5.4 on the nonlinear two-track simulator in
//! steering mode D (kingpin) with the steering motor failed: the front-wheel
//! angle is a state driven by the kingpin moment `r_σ (F_xfr − F_xfl)`
//! against the aligning moment and the steering damping; the yaw-moment
//! command `ΔM₁` is realised as equal and opposite front longitudinal forces
//! `F_xfr = −F_xfl = ΔM₁/(2 l_s)` by the front in-wheel motors
//! (`T = F R_e`), while the speed profile is held by the rear motors.

use lpvev_rt::output_feedback::DynamicOutputFeedback;
use lpvev_rt::weights::InverseSpeedWeights;
use lpvev_vehicle::closed_loop::{ControlOutput, Controller, Simulation};
use lpvev_vehicle::manoeuvre::{DriveLayout, Manoeuvre};
use lpvev_vehicle::plant::{ScheduledFault, SteeringFault};
use lpvev_vehicle::sensors::{Measurement, SensorConfig};
use lpvev_vehicle::VehicleParams;

use lpvev_lpv::synthesis::output_feedback::DynamicController;

use super::model::{yaw_rate_reference, VX_MAX, VX_MIN};
use crate::error::AppError;

/// Plant integration step \[s\] (docs/theory/ch5.md#simulation: RK4, 0.5 ms).
pub const PLANT_STEP: f64 = 5e-4;
/// Controller period \[s\] (docs/theory/ch5.md#online: 1 ms, exact ZOH).
pub const CONTROL_PERIOD: f64 = 1e-3;
/// Yaw-rate gyro noise σ \[rad/s\] of the runs \[A\]: the controller's
/// proportional gain is ~2.5·10⁵ N·m/(rad/s), so the simulator's default
/// consumer-grade gyro (σ = 3·10⁻³, bias 2·10⁻³) would put ±750 N·m of
/// noise on `ΔM₁`; a calibrated (bias-free) gyro with σ = 5·10⁻⁴ is assumed.
pub const GYRO_SIGMA: f64 = 5e-4;

/// The online chapter-5 controller: (5.43) reference, scheduled dynamic
/// output feedback (5.42) on `y_c = Ω_z − r_r`, force allocation.
pub struct YawController {
    block: DynamicOutputFeedback<f64, 2, 1, 1, 2>,
    weights: InverseSpeedWeights<f64>,
    params: VehicleParams,
    values: [f64; 5],
    faults: usize,
}

/// The `lpvev-rt` block of a 2-vertex, order-2 SISO controller `k` at
/// [`CONTROL_PERIOD`] (the caller checks the sizes).
pub(crate) fn online_block(
    k: &DynamicController,
) -> Result<DynamicOutputFeedback<f64, 2, 1, 1, 2>, lpvev_rt::RtError> {
    let m2 = |m: &faer::Mat<f64>| [[m[(0, 0)], m[(0, 1)]], [m[(1, 0)], m[(1, 1)]]];
    let ak = [
        [m2(&k.ak[0][0]), m2(&k.ak[0][1])],
        [m2(&k.ak[1][0]), m2(&k.ak[1][1])],
    ];
    let bk = [
        [[k.bk[0][(0, 0)]], [k.bk[0][(1, 0)]]],
        [[k.bk[1][(0, 0)]], [k.bk[1][(1, 0)]]],
    ];
    let ck = [
        [[k.ck[0][(0, 0)], k.ck[0][(0, 1)]]],
        [[k.ck[1][(0, 0)], k.ck[1][(0, 1)]]],
    ];
    DynamicOutputFeedback::new(ak, bk, ck, [[k.dk[(0, 0)]]], CONTROL_PERIOD)
}

impl YawController {
    /// From the design's vertex matrices (scheduled over the book's
    /// `[VX_MIN, VX_MAX]`).
    pub fn new(k: &DynamicController, params: &VehicleParams) -> Result<Self, AppError> {
        Self::in_range(k, params, VX_MIN, VX_MAX)
    }

    /// From the vertex matrices of a design scheduled over `[v_min, v_max]`
    /// (the controller's 2-vertex map in `1/vx`).
    pub fn in_range(
        k: &DynamicController,
        params: &VehicleParams,
        v_min: f64,
        v_max: f64,
    ) -> Result<Self, AppError> {
        let rt = |message: String| AppError::Runtime {
            what: "chapter 5 controller".into(),
            message,
        };
        if k.ak.len() != 2 || k.order() != 2 || k.dk.nrows() != 1 || k.dk.ncols() != 1 {
            return Err(rt(format!(
                "expected a 2-vertex, order-2 SISO controller, got {} vertices, order {}",
                k.ak.len(),
                k.order()
            )));
        }
        let block = online_block(k).map_err(|e| rt(format!("{e}")))?;
        let weights = InverseSpeedWeights::new(v_min, v_max).map_err(|e| rt(format!("{e}")))?;
        Ok(YawController {
            block,
            weights,
            params: params.clone(),
            values: [0.0; 5],
            faults: 0,
        })
    }
}

impl Controller for YawController {
    fn period(&self) -> f64 {
        CONTROL_PERIOD
    }

    fn update(&mut self, _t: f64, y: &Measurement, _age: f64) -> ControlOutput {
        let p = &self.params;
        let vx = y.vx_wheel;
        let r_ref = yaw_rate_reference(p, vx, y.driver.delta_cmd);
        let err = y.r - r_ref;
        let dm1 = match self
            .weights
            .weights(vx)
            .and_then(|eta| self.block.step(&eta, &[err]))
        {
            Ok(u) => u[0],
            Err(_) => {
                // Non-finite data: no yaw moment this period, state kept.
                self.faults += 1;
                0.0
            }
        };
        let (out, fx) = allocate(p, dm1);
        self.values = [r_ref, err, dm1, -fx, fx];
        out
    }

    fn log_columns(&self) -> Vec<String> {
        log_columns()
    }

    fn log_values(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(&self.values);
    }
}

/// The front motor torques realising `dm1` as equal and opposite front
/// forces `F_xfr = −F_xfl = ΔM₁/(2 l_s)` (docs/theory/ch5.md#simulation),
/// and `F_xfr`.
pub(super) fn allocate(p: &VehicleParams, dm1: f64) -> (ControlOutput, f64) {
    let half_track = 0.5 * p.tf;
    let fx = dm1 / (2.0 * half_track);
    let torque = fx * p.re / p.motor.gain;
    let out = ControlOutput {
        motor: [-torque, torque, 0.0, 0.0],
        ..Default::default()
    };
    (out, fx)
}

/// The log columns of every chapter-5 yaw controller (the values of
/// [`YawController`]'s `log_values`, in order).
pub(super) fn log_columns() -> Vec<String> {
    [
        "r_ref_radps",
        "yaw_err_radps",
        "dm1_cmd_nm",
        "fxfl_cmd_n",
        "fxfr_cmd_n",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// One manoeuvre's traces (100 Hz log).
#[derive(Clone, Debug, Default)]
pub struct Run {
    /// Time \[s\].
    pub t: Vec<f64>,
    /// Longitudinal speed \[m/s\].
    pub vx: Vec<f64>,
    /// Driver's front-wheel-equivalent command δ_h \[rad\].
    pub delta_h: Vec<f64>,
    /// Reference (5.43) computed from the true speed \[rad/s\].
    pub r_ref: Vec<f64>,
    /// Yaw rate \[rad/s\].
    pub r: Vec<f64>,
    /// Front-wheel angle δ \[rad\].
    pub delta: Vec<f64>,
    /// Front-left tyre longitudinal force \[N\].
    pub fx_fl: Vec<f64>,
    /// Front-right tyre longitudinal force \[N\].
    pub fx_fr: Vec<f64>,
    /// Commanded yaw moment ΔM₁ \[N·m\] (0 without controller).
    pub dm1_cmd: Vec<f64>,
    /// Global position X \[m\].
    pub x: Vec<f64>,
    /// Global position Y \[m\].
    pub y: Vec<f64>,
}

/// The manoeuvre with its name used in file names and keys.
pub fn manoeuvres() -> Vec<(&'static str, Manoeuvre)> {
    vec![
        ("j_turn", Manoeuvre::ch5_j_turn(1.0)),
        ("double_lane_change", Manoeuvre::ch5_double_lane_change(1.0)),
    ]
}

/// Runs `m` on `params` (steering motor failed from t = 0) with the
/// controller if given.
pub fn simulate(
    params: &VehicleParams,
    m: &Manoeuvre,
    controller: Option<&DynamicController>,
    what: &str,
) -> Result<Run, AppError> {
    let boxed: Option<Box<dyn Controller>> = match controller {
        Some(k) => Some(Box::new(YawController::new(k, params)?)),
        None => None,
    };
    simulate_with(params, m, boxed, what)
}

/// Runs `m` on `params` (steering motor failed from t = 0) with any yaw
/// controller logging the columns of [`YawController`] (`dm1_cmd_nm`
/// among them), or none.
pub fn simulate_with(
    params: &VehicleParams,
    m: &Manoeuvre,
    controller: Option<Box<dyn Controller>>,
    what: &str,
) -> Result<Run, AppError> {
    let controlled = controller.is_some();
    let sensors = SensorConfig {
        gyro: lpvev_vehicle::sensors::GyroConfig {
            sigma: GYRO_SIGMA,
            bias0: 0.0,
            bias_walk: 0.0,
            lowpass_hz: None,
        },
        ..SensorConfig::default()
    };
    let mut sim = Simulation::new(params.clone(), m.clone(), PLANT_STEP)
        .map_err(AppError::simulation(what))?
        .with_sensors(sensors)
        .with_faults(vec![ScheduledFault {
            at: 0.0,
            fault: SteeringFault::CompleteFailure,
        }]);
    sim.driver_mut().speed.layout = DriveLayout::Rear;
    if let Some(k) = controller {
        sim = sim.with_controller(k);
    }
    sim.run().map_err(AppError::simulation(what))?;
    let tr = sim.trace();
    let col = |name: &str| {
        tr.column(name)
            .ok_or_else(|| AppError::Other(format!("{what}: trace has no column `{name}`")))
    };
    let vx = col("vx_mps")?;
    let delta_h = col("delta_cmd_rad")?;
    let r_ref = vx
        .iter()
        .zip(&delta_h)
        .map(|(&v, &d)| yaw_rate_reference(params, v, d))
        .collect();
    let dm1_cmd = if controlled {
        col("dm1_cmd_nm")?
    } else {
        vec![0.0; vx.len()]
    };
    Ok(Run {
        t: col("t_s")?,
        vx,
        delta_h,
        r_ref,
        r: col("r_radps")?,
        delta: col("delta_rad")?,
        fx_fl: col("fx_fl_n")?,
        fx_fr: col("fx_fr_n")?,
        dm1_cmd,
        x: col("x_m")?,
        y: col("y_m")?,
    })
}
