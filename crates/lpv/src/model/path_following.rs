//! The chapter-6 design model: the path-following error model (6.9)–(6.10)
//! at one speed with the norm-bounded stiffness uncertainty (6.13)
//! (`docs/theory/ch6.md`).
//!
//! States `x = [e, e_ψ, β, r]` (lateral and heading error, sideslip, yaw
//! rate), input the front steering angle `δ_f`:
//!
//! ```text
//!   A = [0 vx vx 0;  0 0 0 1;  0 0 a₁₁ a₁₂;  0 0 a₂₁ a₂₂],   B = [0; 0; b₁; b₂],
//! ```
//!
//! with the bicycle block `a₁₁ = −(C_f + C_r)/(m vx)`,
//! `a₁₂ = (C_r l_r − C_f l_f)/(m vx²) − 1`, `a₂₁ = (C_r l_r − C_f l_f)/I_z`,
//! `a₂₂ = −(C_f l_f² + C_r l_r²)/(I_z vx)`, `b₁ = C_f/(m vx)`,
//! `b₂ = C_f l_f/I_z`.  Only the `β`, `r` rows depend on the stiffnesses,
//! affinely: at `C = C₀(1 + λu)`, `A = A₀ + λ H E₁`, `B = B₀ + λ H E₂` with
//! `H = [0; I₂]` and `E₁`, `E₂` the `β`, `r` rows of the model at
//! `C₀(1 + u)` minus those at `C₀`.  The uncertain plant is assembled by
//! [`PathFollowingParams::design_plant`] (defined next to its type,
//! `synthesis::delayed_feedback::UncertainPlant`).

use faer::Mat;

use super::BicycleParams;

/// A vehicle's bicycle constants and its relative stiffness uncertainty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathFollowingParams {
    /// `m, I_z, l_f, l_r` and the nominal axle stiffnesses `C_f0, C_r0`.
    pub bicycle: BicycleParams,
    /// Relative stiffness uncertainty `u = C̃/C₀`.
    pub uncertainty: f64,
}

/// The factorisation `(A₀, B₀, H, E₁, E₂)` of the model at one speed.
#[derive(Clone, Debug, PartialEq)]
pub struct PathFollowingFactors {
    /// Nominal `A₀` (4×4).
    pub a0: Mat<f64>,
    /// Nominal `B₀` (4×1).
    pub b0: Mat<f64>,
    /// `H = [0; I₂]` (4×2).
    pub h: Mat<f64>,
    /// `E₁` (2×4).
    pub e1: Mat<f64>,
    /// `E₂` (2×1).
    pub e2: Mat<f64>,
}

impl PathFollowingParams {
    /// `(A, B)` at the speed `vx` with the stiffnesses `scale · C₀`.
    pub fn matrices(&self, vx: f64, scale: f64) -> (Mat<f64>, Mat<f64>) {
        let p = &self.bicycle;
        let (m, iz, lf, lr) = (p.m, p.iz, p.lf, p.lr);
        let (cf, cr) = (p.cf * scale, p.cr * scale);
        let a = [
            [0.0, vx, vx, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [
                0.0,
                0.0,
                -(cf + cr) / (m * vx),
                (cr * lr - cf * lf) / (m * vx * vx) - 1.0,
            ],
            [
                0.0,
                0.0,
                (cr * lr - cf * lf) / iz,
                -(cf * lf * lf + cr * lr * lr) / (iz * vx),
            ],
        ];
        let b = [0.0, 0.0, cf / (m * vx), cf * lf / iz];
        (
            Mat::from_fn(4, 4, |i, j| a[i][j]),
            Mat::from_fn(4, 1, |i, _| b[i]),
        )
    }

    /// The factorisation at the speed `vx` (module documentation).
    pub fn factors(&self, vx: f64) -> PathFollowingFactors {
        let (a0, b0) = self.matrices(vx, 1.0);
        let (ap, bp) = self.matrices(vx, 1.0 + self.uncertainty);
        PathFollowingFactors {
            h: Mat::from_fn(4, 2, |i, j| if i == j + 2 { 1.0 } else { 0.0 }),
            e1: Mat::from_fn(2, 4, |i, j| ap[(i + 2, j)] - a0[(i + 2, j)]),
            e2: Mat::from_fn(2, 1, |i, _| bp[(i + 2, 0)] - b0[(i + 2, 0)]),
            a0,
            b0,
        }
    }
}
