//! What the recipes' `simulate` share: the scenario's simulation, a
//! sideslip observer as a simulator block stepped exactly over each plant
//! step ([`ObserverBlock`]), the one trace-column reader ([`col`]), and the
//! run metrics and panels (keys in [`crate::simulate`]'s module doc).

use lpvev_apps::metrics::rms;
use lpvev_apps::plot::{Panel, Series};
use lpvev_vehicle::closed_loop::{ControlOutput, Controller, Simulation};
use lpvev_vehicle::log::Trace;
use lpvev_vehicle::sensors::Measurement;
use serde_json::{json, Map, Value};

use crate::error::CliError;
use crate::recipe::gnss::GnssSample;
use crate::recipe::measurements::{Sensed, MAX_OUTPUTS};
use crate::recipe::sideslip::SideslipObserver;
use crate::spec::scenario::Scenario;

/// A sideslip observer as a simulator block: one exact step over each
/// period (the measurements held, as in `replay`) with the measured speed
/// `speed(y)`, the encoder steering angle `δ_sw/i_s`, the gyro yaw
/// rate and, where the design measures it, the accelerometer's lateral
/// acceleration; `M_z = 0`.  A blended observer
/// ([`crate::recipe::kinematic`]) also logs its inner observer's
/// `beta_observer_rad`.
pub(crate) struct ObserverBlock<O: SideslipObserver> {
    pub obs: O,
    pub period: f64,
    pub steering_ratio: f64,
    /// The scheduling speed measurement.
    pub speed: fn(&Measurement) -> f64,
    /// Log a `kappa_1ps` column (observers with switching terms).
    pub log_kappa: bool,
    pub innovation: [f64; MAX_OUTPUTS],
    pub kappa: f64,
    pub error: bool,
    /// The age of the GNSS sample held at the last update.
    pub gps_age: Option<f64>,
}

/// The GNSS receiver's sample of `y` when a new one has arrived since the
/// update at which the held sample's age was `last` (the age falls; the
/// first finite age is a new sample), for an observer that takes it
/// (`uses`); `last` becomes the age of `y`.
pub(crate) fn gnss_sample(
    uses: bool,
    y: &Measurement,
    last: &mut Option<f64>,
) -> Option<GnssSample> {
    let new = y.gps_age.is_finite() && last.is_none_or(|a| !a.is_finite() || y.gps_age < a);
    *last = Some(y.gps_age);
    (uses && new).then_some(GnssSample {
        lateral_velocity: y.v_gps.1,
        age: y.gps_age,
    })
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
            innovation: [0.0; MAX_OUTPUTS],
            kappa: 0.0,
            error: false,
            gps_age: None,
        }
    }
}

impl<O: SideslipObserver> Controller for ObserverBlock<O> {
    fn period(&self) -> f64 {
        self.period
    }
    fn update(&mut self, _t: f64, y: &Measurement, _age: f64) -> ControlOutput {
        let delta = y.delta_sw / self.steering_ratio;
        let sensed = Sensed {
            r: y.r,
            ay: Some(y.ay),
            p: Some(y.p),
            gnss: gnss_sample(self.obs.uses_gnss(), y, &mut self.gps_age),
        };
        match self
            .obs
            .advance((self.speed)(y), 0.0, delta, &sensed, self.period)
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
        let mut c: Vec<String> = ["beta_hat_rad", "r_hat_radps"].map(String::from).to_vec();
        if self.obs.anchor().is_some() {
            c.push("beta_observer_rad".into());
        }
        c.extend(innovation_columns(self.obs.outputs()));
        if self.log_kappa {
            c.push("kappa_1ps".into());
        }
        c.push("rt_error".into());
        c
    }
    fn log_values(&self, out: &mut Vec<f64>) {
        let x = self.obs.estimate();
        out.extend_from_slice(&[x[0], x[1]]);
        out.extend(self.obs.anchor());
        out.extend_from_slice(&self.innovation[..self.obs.outputs().len()]);
        if self.log_kappa {
            out.push(self.kappa);
        }
        out.push(f64::from(u8::from(self.error)));
    }
}

/// The innovation columns of an observer's outputs, in their order:
/// `innovation_radps` (yaw rate), `innovation_ay_mps2` (lateral
/// acceleration).
pub(crate) fn innovation_columns(outputs: &[lpvev_lpv::model::Measurement]) -> Vec<String> {
    outputs
        .iter()
        .map(|m| match m {
            lpvev_lpv::model::Measurement::YawRate => "innovation_radps".to_string(),
            lpvev_lpv::model::Measurement::LateralAcceleration => "innovation_ay_mps2".to_string(),
        })
        .collect()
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
    if let Some(bo) = trace.column("beta_observer_rad") {
        // A blended observer: the error of its inner observer alone.
        let eo: Vec<f64> = beta.iter().zip(&bo).map(|(a, b)| a - b).collect();
        m.insert("beta_observer_error_rms_rad".into(), json!(rms(&eo)));
        m.insert("beta_observer_error_max_rad".into(), json!(max_abs(&eo)));
    }
    Ok(())
}

/// The legend entry of the simulator's sideslip, the truth of the
/// observer panels' error panels.
pub(crate) const BETA_TRUTH: &str = "β (simulator)";
/// The legend entry of the simulator's yaw rate.
pub(crate) const R_TRUTH: &str = "r (simulator)";

/// The sideslip and yaw-rate panels of an observer run (true and estimated).
pub(crate) fn observer_panels(trace: &Trace) -> Result<[Panel; 2], CliError> {
    let t = col(trace, "t_s")?;
    let deg = |v: Vec<f64>| v.into_iter().map(f64::to_degrees).collect::<Vec<_>>();
    let mut beta = Panel::new("t [s]", "β [deg]")
        .title("sideslip: true and estimated")
        .series(Series::trace(BETA_TRUTH, &t, &deg(col(trace, "beta_rad")?)));
    let estimate = |label: &str, name: &str| -> Result<Series, CliError> {
        Ok(Series::dashed(
            label,
            t.iter().copied().zip(deg(col(trace, name)?)),
        ))
    };
    beta = match trace.column("beta_observer_rad") {
        None => beta.series(estimate("β̂ (observer)", "beta_hat_rad")?),
        Some(_) => beta
            .series(estimate("β̂ (kinematic blend)", "beta_hat_rad")?)
            .series(estimate("β̂ (observer alone)", "beta_observer_rad")?),
    };
    Ok([
        beta,
        Panel::new("t [s]", "r [deg/s]")
            .title("yaw rate")
            .series(Series::trace(R_TRUTH, &t, &deg(col(trace, "r_radps")?)))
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
