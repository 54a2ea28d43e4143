//! Plant inputs per step, held constant over the step.

/// Commands and environment seen by the plant during one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantInput {
    /// Front road-wheel angle command δ_cmd `[rad]` (modes K and A).
    pub delta_cmd: f64,
    /// Steering-actuator torque at the kingpins τ_act [N·m] (mode D).
    pub tau_steer_act: f64,
    /// Motor commands `u_i`; the motor torque command is `k·u_i` [N·m] (positive drives).
    pub t_cmd: [f64; 4],
    /// Brake-torque magnitudes ≥ 0 [N·m].
    pub t_brk_cmd: [f64; 4],
    /// Road friction under each wheel (split-μ allowed).
    pub mu: [f64; 4],
    /// External longitudinal force on the body `[N]`.
    pub f_ext_x: f64,
    /// External lateral force on the body `[N]` (crosswind).
    pub f_ext_y: f64,
    /// External yaw moment [N·m].
    pub m_ext_z: f64,
}

impl PlantInput {
    /// No steering, no torque, uniform road friction `mu`.
    pub fn coast(mu: f64) -> Self {
        Self {
            delta_cmd: 0.0,
            tau_steer_act: 0.0,
            t_cmd: [0.0; 4],
            t_brk_cmd: [0.0; 4],
            mu: [mu; 4],
            f_ext_x: 0.0,
            f_ext_y: 0.0,
            m_ext_z: 0.0,
        }
    }
}
