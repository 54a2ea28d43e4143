//! `lpvev-vehicle`: the nonlinear vehicle simulator that stands in for CarSim
//! and the book's test cars, and the linear design models derived from the
//! same parameters (docs/theory/simulator.md). SI units throughout.
//!
//! | module | what lives there |
//! |---|---|
//! | [`params`], [`presets`] | [`VehicleParams`] with validation; the book vehicles (EGV ch. 2–4, 1500 kg cars ch. 5/6, FWIA EV ch. 7, CommonRoad compat) |
//! | [`tyre`] | Pacejka Magic Formula, combined slip (MF 5.2 weights or friction ellipse), μ scaling, brush aligning moment |
//! | [`fastmath`] | branch-free, vectorisable `atan`/`sin`/`cos` (Cephes, ≤ 2 ulp) for the batched tyre curves |
//! | [`plant`] | two-track body, planar or with a rolling and pitching sprung mass, wheel spin, transient slips, load transfer, motors, brakes, steering modes K/A/D, steering faults |
//! | [`integrator`] | fixed-step RK4 |
//! | [`linear`] | bicycle A(v_x), B; differential-steering (ch. 5) and path-following (ch. 6) models; closed-form steady states |
//! | [`manoeuvre`] | manoeuvres as data, paths, ISO 3888-2 layout and its planned path, pure-pursuit and MacAdam optimal-preview drivers, speed controller |
//! | [`config`] | scenario data as serde types (TOML files) and their `validate()` checks |
//! | [`sensors`], [`network`], [`rng`] | seeded sensors, the delayed/lossy channel, independent random streams |
//! | [`closed_loop`] | [`closed_loop::Simulation`] and the [`closed_loop::Controller`] trait |
//! | [`log`] | CSV traces with documented columns |
//!
//! A closed-loop run of a design is a few lines:
//!
//! ```
//! use lpvev_vehicle::closed_loop::{ControlOutput, Controller, Simulation};
//! use lpvev_vehicle::manoeuvre::Manoeuvre;
//! use lpvev_vehicle::network::ChannelConfig;
//! use lpvev_vehicle::sensors::Measurement;
//! use lpvev_vehicle::presets;
//!
//! /// Yaw damping by differential torque: M_z = −k r, T = M_z R_e/(4 l_s).
//! struct YawDamper;
//! impl Controller for YawDamper {
//!     fn period(&self) -> f64 { 2.5e-3 }
//!     fn update(&mut self, _t: f64, y: &Measurement, _age: f64) -> ControlOutput {
//!         let t = -2000.0 * y.r * 0.30 / (4.0 * 0.8);
//!         ControlOutput { motor: [-t, t, -t, t], ..Default::default() }
//!     }
//! }
//!
//! # fn main() -> Result<(), lpvev_vehicle::VehicleError> {
//! let p = presets::fwia_ch7().with_mass_scaled(1.2);
//! let m = Manoeuvre::step_steer(20.0, 0.03, 0.2, 0.6, 4.0);
//! let mut sim = Simulation::new(p, m, 1e-3)?
//!     .with_sensor_channel(ChannelConfig::default())?
//!     .with_controller(Box::new(YawDamper));
//! let summary = sim.run()?;
//! assert!(summary.max_abs_beta < 0.1);
//! sim.trace().write_csv(std::io::sink())?;
//! # Ok(())
//! # }
//! ```

pub mod closed_loop;
pub mod config;
pub mod error;
pub mod fastmath;
pub mod integrator;
pub mod linear;
pub mod log;
pub mod manoeuvre;
pub mod network;
pub mod params;
pub mod plant;
pub mod rng;
pub mod sensors;
pub mod tyre;

pub use error::VehicleError;
pub use params::{presets, VehicleParams};
pub use plant::{Plant, PlantInput, VehicleState};
