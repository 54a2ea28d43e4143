//! The plant state vector (docs/theory/simulator.md#state), stored flat for the integrator.
//!
//! | index | state | unit |
//! |---|---|---|
//! | 0, 1, 2 | X, Y, ψ (inertial pose, ψ unwrapped) | m, m, rad |
//! | 3, 4, 5 | v_x, v_y, r (body frame) | m/s, m/s, rad/s |
//! | 6–9 | ω_fl, ω_fr, ω_rl, ω_rr wheel spin | rad/s |
//! | 10–13 | κ'_i transient longitudinal slip | – |
//! | 14–17 | α'_i transient lateral slip (tan-like) | – |
//! | 18, 19 | a_x,f, a_y,f filtered accelerations (load transfer) | m/s² |
//! | 20, 21 | δ, δ̇ front road-wheel angle and rate | rad, rad/s |
//! | 22–25 | T_m,i motor torques (after the lag) | N·m |
//! | 26–29 | T_b,i brake torque magnitudes (after the lag) | N·m |
//! | 30, 31 | φ, φ̇ body roll angle and rate (roll/pitch body only; 0 in the planar body) | rad, rad/s |
//! | 32, 33 | θ, θ̇ body pitch angle and rate (roll/pitch body only) | rad, rad/s |

/// Dimension of the state vector.
pub const NX: usize = 34;

/// The states the planar body uses (all but the body angles, which stay 0).
pub(crate) const NX_PLANAR: usize = 30;

/// Indices into [`VehicleState`].
pub mod idx {
    /// Inertial X `[m]`.
    pub const X: usize = 0;
    /// Inertial Y `[m]`.
    pub const Y: usize = 1;
    /// Yaw angle ψ `[rad]`, unwrapped.
    pub const PSI: usize = 2;
    /// Longitudinal speed v_x [m/s].
    pub const VX: usize = 3;
    /// Lateral speed v_y [m/s].
    pub const VY: usize = 4;
    /// Yaw rate r [rad/s].
    pub const R: usize = 5;
    /// First wheel speed ω_fl [rad/s].
    pub const OMEGA: usize = 6;
    /// First transient longitudinal slip κ'_fl.
    pub const KAPPA: usize = 10;
    /// First transient lateral slip α'_fl.
    pub const ALPHA: usize = 14;
    /// Filtered longitudinal acceleration [m/s²].
    pub const AXF: usize = 18;
    /// Filtered lateral acceleration [m/s²].
    pub const AYF: usize = 19;
    /// Road-wheel angle δ `[rad]`.
    pub const DELTA: usize = 20;
    /// Steer rate δ̇ [rad/s].
    pub const DELTA_DOT: usize = 21;
    /// First motor torque [N·m].
    pub const TM: usize = 22;
    /// First brake torque magnitude [N·m].
    pub const TB: usize = 26;
    /// Body roll angle φ `[rad]`, positive right side down (roll/pitch body).
    pub const PHI: usize = 30;
    /// Body roll rate φ̇ [rad/s].
    pub const PHI_DOT: usize = 31;
    /// Body pitch angle θ `[rad]`, positive nose down (roll/pitch body).
    pub const THETA: usize = 32;
    /// Body pitch rate θ̇ [rad/s].
    pub const THETA_DOT: usize = 33;
}

/// The full plant state; see the module table for the layout.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleState(pub [f64; NX]);

impl VehicleState {
    /// Straight-line motion at `vx` [m/s] with free-rolling wheels (`ω = vx/R_e`).
    pub fn straight(vx: f64, re: f64) -> Self {
        let mut s = [0.0; NX];
        s[idx::VX] = vx;
        for i in 0..4 {
            s[idx::OMEGA + i] = vx / re;
        }
        Self(s)
    }

    /// Inertial X `[m]`.
    pub fn x(&self) -> f64 {
        self.0[idx::X]
    }
    /// Inertial Y `[m]`.
    pub fn y(&self) -> f64 {
        self.0[idx::Y]
    }
    /// Yaw angle ψ `[rad]` (unwrapped).
    pub fn psi(&self) -> f64 {
        self.0[idx::PSI]
    }
    /// Longitudinal speed [m/s].
    pub fn vx(&self) -> f64 {
        self.0[idx::VX]
    }
    /// Lateral speed [m/s].
    pub fn vy(&self) -> f64 {
        self.0[idx::VY]
    }
    /// Yaw rate [rad/s].
    pub fn r(&self) -> f64 {
        self.0[idx::R]
    }
    /// Wheel speed of wheel `i` (0 = fl … 3 = rr) [rad/s].
    pub fn omega(&self, i: usize) -> f64 {
        self.0[idx::OMEGA + i]
    }
    /// Road-wheel angle δ `[rad]`.
    pub fn delta(&self) -> f64 {
        self.0[idx::DELTA]
    }
    /// Steer rate δ̇ [rad/s].
    pub fn delta_dot(&self) -> f64 {
        self.0[idx::DELTA_DOT]
    }
    /// Motor torque of wheel `i` [N·m].
    pub fn tm(&self, i: usize) -> f64 {
        self.0[idx::TM + i]
    }
    /// Body roll angle φ `[rad]` (0 in the planar body).
    pub fn roll(&self) -> f64 {
        self.0[idx::PHI]
    }
    /// Body roll rate φ̇ [rad/s] (0 in the planar body).
    pub fn roll_rate(&self) -> f64 {
        self.0[idx::PHI_DOT]
    }
    /// Body pitch angle θ `[rad]` (0 in the planar body).
    pub fn pitch(&self) -> f64 {
        self.0[idx::THETA]
    }
    /// Speed over ground `√(vx² + vy²)` [m/s].
    pub fn speed(&self) -> f64 {
        self.vx().hypot(self.vy())
    }
    /// Index of the first non-finite entry, if any.
    pub fn first_non_finite(&self) -> Option<usize> {
        self.0.iter().position(|v| !v.is_finite())
    }
}
