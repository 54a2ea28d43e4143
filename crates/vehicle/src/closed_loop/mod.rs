//! Closed-loop simulation: plant, sensors, channel and a designed block,
//! stepped in a fixed order at the plant rate (1 kHz by default).
//!
//! Order within step k (time `t_k = k h`):
//!
//! 1. **driver** — the manoeuvre gives the driver's commands from the true state;
//! 2. **sensors** — every sensor samples the plant at `t_k`;
//! 3. **channel (sensor → controller)** — a packet is sampled if due, and the
//!    newest delivered one is taken (ZOH); without a channel the fresh sample is used;
//! 4. **controller** — if `t_k` is one of its instants, it updates from that
//!    measurement; its output is held in between (ZOH);
//! 5. **channel (controller → actuator)**, optional, same model;
//! 6. **plant** — driver + controller commands, faults applied, one RK4 step;
//! 7. **logger** — one row at the log rate (default 100 Hz), after the step.
//!
//! ```
//! use lpvev_vehicle::closed_loop::Simulation;
//! use lpvev_vehicle::manoeuvre::Manoeuvre;
//! use lpvev_vehicle::presets;
//!
//! # fn main() -> Result<(), lpvev_vehicle::VehicleError> {
//! let p = presets::fwia_ch7();
//! let m = Manoeuvre::step_steer(20.0, 0.02, 0.2, 1.0, 3.0);
//! let mut sim = Simulation::new(p, m, 1e-3)?;
//! let summary = sim.run()?;
//! assert!(summary.max_abs_beta < 0.05);
//! assert_eq!(sim.trace().rows.len(), 300);
//! # Ok(())
//! # }
//! ```

pub mod controller;

pub use controller::{ControlOutput, Controller, Uncontrolled};

use crate::error::VehicleError;
use crate::log::{standard_columns, Trace};
use crate::manoeuvre::path::wrap_angle;
use crate::manoeuvre::{Manoeuvre, ManoeuvreDriver, PathErrors};
use crate::network::{Channel, ChannelConfig};
use crate::plant::{Plant, PlantEvent, PlantInput, ScheduledFault};
use crate::sensors::{Measurement, SensorConfig, SensorSuite};
use crate::VehicleParams;

/// Summary numbers of a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunSummary {
    /// Simulated time `[s]`.
    pub t_end: f64,
    /// Largest |β| `[rad]`.
    pub max_abs_beta: f64,
    /// Largest |a_y| [m/s²].
    pub max_abs_ay: f64,
    /// Largest |e| to the path `[m]` (0 without a path).
    pub max_abs_lateral_error: f64,
    /// Final speed [m/s].
    pub final_vx: f64,
    /// Whether the run stopped early because |β| > 1 rad (spun out).
    pub spun_out: bool,
}

/// A closed-loop simulation; see the module documentation for the step order.
pub struct Simulation {
    plant: Plant,
    driver: ManoeuvreDriver,
    sensors: SensorSuite,
    sensor_channel: Option<Channel<Measurement>>,
    actuator_channel: Option<Channel<ControlOutput>>,
    controller: Option<Box<dyn Controller>>,
    controller_every: usize,
    held: ControlOutput,
    trace: Trace,
    log_every: usize,
    k: usize,
    last_age: f64,
    stop_on_spin: bool,
    last_input: PlantInput,
    last_meas: Measurement,
    last_path: Option<PathErrors>,
}

impl Simulation {
    /// Plant at the manoeuvre's initial state, default (noisy, seeded) sensors,
    /// no channel, no controller, logging at 100 Hz.
    pub fn new(params: VehicleParams, manoeuvre: Manoeuvre, h: f64) -> Result<Self, VehicleError> {
        let driver = ManoeuvreDriver::new(manoeuvre);
        let initial = driver.initial_state(&params);
        let plant = Plant::new(params, h, initial)?;
        let log_every = ((0.01 / h).round() as usize).max(1);
        Ok(Self {
            plant,
            driver,
            sensors: SensorSuite::new(SensorConfig::default()),
            sensor_channel: None,
            actuator_channel: None,
            controller: None,
            controller_every: 1,
            held: ControlOutput::default(),
            trace: Trace::new(standard_columns()),
            log_every,
            k: 0,
            last_age: 0.0,
            stop_on_spin: false,
            last_input: PlantInput::coast(1.0),
            last_meas: Measurement::default(),
            last_path: None,
        })
    }

    /// Sensor settings (seed, noise levels).
    pub fn with_sensors(mut self, cfg: SensorConfig) -> Self {
        self.sensors = SensorSuite::new(cfg);
        self
    }

    /// Puts a networked channel between sensors and controller.
    pub fn with_sensor_channel(mut self, cfg: ChannelConfig) -> Result<Self, VehicleError> {
        self.sensor_channel = Some(Channel::new(cfg)?);
        Ok(self)
    }

    /// Puts a networked channel between controller and actuators.
    pub fn with_actuator_channel(mut self, cfg: ChannelConfig) -> Result<Self, VehicleError> {
        self.actuator_channel = Some(Channel::new(cfg)?);
        Ok(self)
    }

    /// Adds the designed block; its log columns are appended to the trace.
    pub fn with_controller(mut self, c: Box<dyn Controller>) -> Self {
        let h = self.plant.step_size();
        self.controller_every = ((c.period() / h).round() as usize).max(1);
        let mut cols = standard_columns();
        cols.extend(c.log_columns());
        self.trace = Trace::new(cols);
        self.controller = Some(c);
        self
    }

    /// Schedules steering faults.
    pub fn with_faults(mut self, faults: Vec<ScheduledFault>) -> Self {
        self.plant = self.plant.with_faults(faults);
        self
    }

    /// Log rate `[Hz]`; `None` logs every step.
    pub fn with_log_rate(mut self, hz: Option<f64>) -> Self {
        let h = self.plant.step_size();
        self.log_every = match hz {
            Some(f) if f > 0.0 => ((1.0 / (f * h)).round() as usize).max(1),
            _ => 1,
        };
        self
    }

    /// Stop the run when |β| exceeds 1 rad (`spun_out`, docs/theory/simulator.md#integration).
    pub fn stop_on_spin(mut self, yes: bool) -> Self {
        self.stop_on_spin = yes;
        self
    }

    /// The manoeuvre driver (to tune the preview driver or the speed controller).
    pub fn driver_mut(&mut self) -> &mut ManoeuvreDriver {
        &mut self.driver
    }

    /// The plant.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }
    /// The trace logged so far.
    pub fn trace(&self) -> &Trace {
        &self.trace
    }
    /// The sensor → controller channel, if any.
    pub fn sensor_channel(&self) -> Option<&Channel<Measurement>> {
        self.sensor_channel.as_ref()
    }
    /// The latest measurement.
    pub fn measurement(&self) -> &Measurement {
        &self.last_meas
    }

    /// One plant step in the order of the module documentation.
    pub fn step(&mut self) -> Result<(), VehicleError> {
        let h = self.plant.step_size();
        let t = self.plant.time();
        let p = self.plant.params();
        // 1. driver
        let mut u = self.driver.input(p, t, self.plant.state(), h);
        // 2. sensors
        let path = self.driver.path_errors(self.plant.state());
        let mut meas = self.sensors.sample(&self.plant, path, h);
        meas.driver = crate::sensors::DriverCommand {
            delta_cmd: u.delta_cmd,
            motor: u.t_cmd,
            brake: u.t_brk_cmd,
            force: p.motor.gain * u.t_cmd.iter().sum::<f64>() / p.re,
        };
        self.last_path = path;
        // 3. sensor channel
        let delivered = match self.sensor_channel.as_mut() {
            Some(ch) => {
                ch.offer(t, || meas);
                ch.receive(t).map(|(m, age)| (*m, age))
            }
            None => Some((meas, 0.0)),
        };
        self.last_meas = meas;
        // 4. controller
        if let Some(c) = self.controller.as_mut() {
            if self.k % self.controller_every == 0 {
                if let Some((m, age)) = delivered {
                    self.last_age = age;
                    let out = c.update(t, &m, age);
                    // 5. actuator channel
                    match self.actuator_channel.as_mut() {
                        Some(ch) => {
                            ch.offer(t, || out);
                        }
                        None => self.held = out,
                    }
                }
            }
            if let Some(ch) = self.actuator_channel.as_mut() {
                if let Some((o, _)) = ch.receive(t) {
                    self.held = *o;
                }
            }
        } else if let Some((_, age)) = delivered {
            self.last_age = age;
        }
        // 6. plant
        let c = &self.held;
        if c.replace_steer {
            u.delta_cmd = c.delta;
        } else {
            u.delta_cmd += c.delta;
        }
        for i in 0..4 {
            u.t_cmd[i] += c.motor[i];
            u.t_brk_cmd[i] += c.brake[i].max(0.0);
        }
        u.tau_steer_act += c.tau_steer;
        self.plant.step(&u)?;
        self.last_input = u;
        self.k += 1;
        // 7. logger
        if self.k % self.log_every == 0 {
            self.log_row();
        }
        Ok(())
    }

    /// Runs to the end of the manoeuvre (or a spin-out, if enabled).
    pub fn run(&mut self) -> Result<RunSummary, VehicleError> {
        let h = self.plant.step_size();
        let n = (self.driver.manoeuvre.duration / h).round() as usize;
        let mut s = RunSummary::default();
        for _ in self.k..n {
            self.step()?;
            let o = self.plant.outputs();
            s.max_abs_beta = s.max_abs_beta.max(o.beta.abs());
            s.max_abs_ay = s.max_abs_ay.max(o.ay.abs());
            if let Some(pe) = self.last_path {
                s.max_abs_lateral_error = s.max_abs_lateral_error.max(pe.e.abs());
            }
            if self.stop_on_spin && o.beta.abs() > 1.0 {
                s.spun_out = true;
                break;
            }
        }
        s.t_end = self.plant.time();
        s.final_vx = self.plant.state().vx();
        Ok(s)
    }

    /// Writes `<dir>/<name>.csv` (the trace), `<dir>/<name>_events.csv` and the
    /// JSON sidecar `<dir>/<name>.json` (preset, derived quantities, seeds,
    /// channel settings, software version). A non-finite value in the trace
    /// fails before anything is written.
    pub fn write_outputs(&self, dir: &std::path::Path, name: &str) -> Result<(), VehicleError> {
        let mut csv = Vec::new();
        self.trace.write_csv(&mut csv)?;
        let mut events = Vec::new();
        crate::log::write_events_csv(&self.events(), &mut events)?;
        let p = self.plant.params();
        let channel = self.sensor_channel.as_ref().map(|c| {
            let c = c.config();
            serde_json::json!({
                "period_s": c.period,
                "delay": format!("{:?}", c.delay),
                "dropout": format!("{:?}", c.dropout),
                "seed": c.seed,
            })
        });
        let meta = serde_json::json!({
            "software": format!("lpvev-vehicle {}", env!("CARGO_PKG_VERSION")),
            "manoeuvre": self.driver.manoeuvre.name,
            "step_s": self.plant.step_size(),
            "preset": p,
            "derived": p.derived(),
            "sensor_seed": self.sensors.config().seed,
            "sensor_channel": channel,
            "columns": self.trace.columns,
        });
        let json = serde_json::to_vec_pretty(&meta).map_err(|e| VehicleError::Io(e.to_string()))?;
        std::fs::create_dir_all(dir)?;
        std::fs::write(dir.join(format!("{name}.csv")), csv)?;
        std::fs::write(dir.join(format!("{name}_events.csv")), events)?;
        std::fs::write(dir.join(format!("{name}.json")), json)?;
        Ok(())
    }

    /// Events of the run as `(t_s, event, detail)` rows for `events.csv`.
    pub fn events(&self) -> Vec<(f64, String, String)> {
        self.plant
            .events()
            .iter()
            .map(|e| match e {
                PlantEvent::Fault { t, fault } => (*t, "steer_fault".into(), format!("{fault:?}")),
                PlantEvent::WheelLift { t, wheel } => {
                    (*t, "wheel_lift".into(), format!("wheel {wheel}"))
                }
                PlantEvent::Stopped { t } => (*t, "stopped".into(), String::new()),
            })
            .collect()
    }

    fn log_row(&mut self) {
        let pl = &self.plant;
        let p = pl.params();
        let s = pl.state();
        let o = pl.outputs();
        let u = &self.last_input;
        let m = &self.last_meas;
        let mut row = Vec::with_capacity(self.trace.columns.len());
        row.extend_from_slice(&[
            pl.time(),
            s.x(),
            s.y(),
            wrap_angle(s.psi()),
            s.vx(),
            s.vy(),
            s.r(),
            o.beta,
            o.ax,
            o.ay,
            o.ax.hypot(o.ay) / crate::params::G,
            p.steering_ratio * u.delta_cmd,
            u.delta_cmd,
            s.delta(),
            s.delta_dot(),
            u.mu[0],
        ]);
        for i in 0..4 {
            let w = &o.wheels[i];
            row.extend_from_slice(&[
                s.omega(i),
                w.kappa,
                w.alpha,
                s.0[crate::plant::idx::KAPPA + i],
                s.0[crate::plant::idx::ALPHA + i],
                w.vcx,
                w.vcy,
                w.fx,
                w.fy,
                w.fz,
                w.mal,
                p.motor.gain * u.t_cmd[i],
                s.tm(i),
                w.tb,
            ]);
        }
        let pe = self.last_path.unwrap_or_default();
        let (age, dropped, delay) = match &self.sensor_channel {
            Some(ch) => {
                let (d, lost) = ch.last_packet();
                (self.last_age, if lost { 1.0 } else { 0.0 }, d)
            }
            None => (0.0, 0.0, 0.0),
        };
        row.extend_from_slice(&[
            o.tau_kingpin,
            o.tau_align,
            pe.s,
            pe.e,
            pe.e_psi,
            pe.kappa,
            m.r,
            m.ax,
            m.ay,
            m.vx_wheel,
            m.vx_factor,
            m.v_gps.0,
            m.v_gps.1,
            m.beta_gps,
            m.delta_sw,
            age,
            dropped,
            delay,
            o.mz_long,
            s.roll(),
            s.roll_rate(),
            s.pitch(),
            m.p,
        ]);
        if let Some(c) = &self.controller {
            c.log_values(&mut row);
        }
        row.resize(self.trace.columns.len(), 0.0);
        self.trace.rows.push(row);
    }
}
