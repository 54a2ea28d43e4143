//! The interface of a designed block (controller, observer, fault detector).

use crate::sensors::Measurement;

/// What a controller adds to the driver's commands; held (ZOH) between its updates.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControlOutput {
    /// Added to the driver's road-wheel command `[rad]` (AFS), or replacing it
    /// when `replace_steer` is set.
    pub delta: f64,
    /// Whether `delta` replaces the driver's steering instead of adding to it.
    pub replace_steer: bool,
    /// Added motor commands `u_i` (the motor applies `k·u_i`).
    pub motor: [f64; 4],
    /// Added brake torques [N·m] (≥ 0).
    pub brake: [f64; 4],
    /// Steering-actuator torque in mode D [N·m].
    pub tau_steer: f64,
}

/// A block stepped by [`super::Simulation`] every `period()` seconds.
///
/// It sees the measurement delivered through the channel (or directly, when
/// there is none) together with the age of that data; an estimator returns a
/// zero [`ControlOutput`] and exposes its estimates through the log columns.
pub trait Controller {
    /// Update period `[s]`; rounded to a whole number of plant steps.
    fn period(&self) -> f64;

    /// One update at time `t` with the measurement `y` whose data are `age` s old.
    fn update(&mut self, t: f64, y: &crate::sensors::Measurement, age: f64) -> ControlOutput;

    /// Names (with units) of the extra log columns, e.g. `beta_hat_rad`.
    fn log_columns(&self) -> Vec<String> {
        Vec::new()
    }

    /// Current values of the extra log columns, in the same order.
    fn log_values(&self, _out: &mut Vec<f64>) {}
}

/// A controller that does nothing (the uncontrolled baseline).
#[derive(Clone, Copy, Debug, Default)]
pub struct Uncontrolled;

impl Controller for Uncontrolled {
    fn period(&self) -> f64 {
        1e-3
    }
    fn update(&mut self, _t: f64, _y: &Measurement, _age: f64) -> ControlOutput {
        ControlOutput::default()
    }
}
