//! `lpvev-vehicle`: the nonlinear vehicle simulator that stands in for CarSim
//! and the book's test cars, and the linear design models derived from the
//! same parameters (spec `vehicle-simulator.md`).

pub mod error;
pub mod params;
pub mod tyre;

pub use error::VehicleError;
pub use params::{presets, VehicleParams};
pub mod integrator;
pub mod plant;

pub use plant::{Plant, PlantInput, VehicleState};
pub mod closed_loop;
pub mod linear;
pub mod log;
pub mod manoeuvre;
pub mod network;
pub mod rng;
pub mod sensors;
