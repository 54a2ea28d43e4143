//! The chapter-5 design model: the differential-steering yaw model
//! (5.13)–(5.14) and its norm-bounded stiffness uncertainty (5.22)
//! (`docs/theory/ch5.md`).
//!
//! States `x = [δ, r]` (front road-wheel angle, yaw rate), input the
//! differential drive torque `ΔM₁`:
//!
//! ```text
//!   A(vx) = [ s_a κ₁ C_f/b,   −s_a κ₁ C_f l_f/(vx b) ;  C_f l_f/I_z,  −(C_f l_f² + C_r l_r²)/(vx I_z) ],
//!   B     = [ κ₂/b ;  1/I_z ],
//!   H = [1 0 0; 0 1 1],   E₁(vx) = [s_a κ₁ φ₁, −s_a κ₁ l_f φ₁/vx;  l_f φ₂, −l_f² φ₂/vx;  0, −l_r² φ₃/vx],
//!   φ₁ = C̃_f/b,  φ₂ = C̃_f/I_z,  φ₃ = C̃_r/I_z,  C̃ = u C₀,
//! ```
//!
//! so that `A(vx)` at the stiffnesses `C₀(1 + λu)` is `A(vx) + H λ E₁(vx)`.
//! Both are affine in `1/vx`: the two-vertex polytope at `vx ∈ {v_max,
//! v_min}` with [`crate::SchedulingMap::InverseSpeed`] is exact.  The
//! polytopic plant is assembled by
//! [`DifferentialSteeringParams::design_plant`] (defined next to its type,
//! `synthesis::output_feedback::OutputFeedbackPlant`).

use faer::Mat;

/// The constants of the differential-steering model (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DifferentialSteeringParams {
    /// Yaw inertia `I_z` [kg·m²].
    pub iz: f64,
    /// CG → front axle `l_f` `[m]`.
    pub lf: f64,
    /// CG → rear axle `l_r` `[m]`.
    pub lr: f64,
    /// Effective steering damping `b` [N·m·s/rad].
    pub b_eff: f64,
    /// Pneumatic-trail arm `κ₁` `[m]`.
    pub kappa1: f64,
    /// Scrub-radius ratio `κ₂ = r_σ/l_s`.
    pub kappa2: f64,
    /// Sign `s_a` of the aligning moment (`−1`: restoring, `+1`: the book's sign).
    pub aligning_sign: f64,
    /// Nominal front axle stiffness `C_f0` [N/rad].
    pub cf: f64,
    /// Nominal rear axle stiffness `C_r0` [N/rad].
    pub cr: f64,
    /// Relative stiffness uncertainty `u = C̃/C₀`.
    pub uncertainty: f64,
}

impl DifferentialSteeringParams {
    /// `(A(vx), B)` of (5.14) at the axle stiffnesses `cf`, `cr`.
    pub fn matrices(&self, vx: f64, cf: f64, cr: f64) -> (Mat<f64>, Mat<f64>) {
        let (sa, k1, b) = (self.aligning_sign, self.kappa1, self.b_eff);
        let a = [
            [sa * k1 * cf / b, -sa * k1 * cf * self.lf / (vx * b)],
            [
                cf * self.lf / self.iz,
                -(cf * self.lf * self.lf + cr * self.lr * self.lr) / (vx * self.iz),
            ],
        ];
        let bm = [self.kappa2 / b, 1.0 / self.iz];
        (
            Mat::from_fn(2, 2, |i, j| a[i][j]),
            Mat::from_fn(2, 1, |i, _| bm[i]),
        )
    }

    /// `E₁(vx)` of (5.22) (3×2).
    pub fn e1(&self, vx: f64) -> Mat<f64> {
        let (cft, crt) = (self.uncertainty * self.cf, self.uncertainty * self.cr);
        let (phi1, phi2, phi3) = (cft / self.b_eff, cft / self.iz, crt / self.iz);
        let (sa, k1, lf, lr) = (self.aligning_sign, self.kappa1, self.lf, self.lr);
        let th = 1.0 / vx;
        Mat::from_fn(3, 2, |r, c| match (r, c) {
            (0, 0) => sa * k1 * phi1,
            (0, 1) => -sa * k1 * lf * phi1 * th,
            (1, 0) => lf * phi2,
            (1, 1) => -lf * lf * phi2 * th,
            (2, 1) => -lr * lr * phi3 * th,
            _ => 0.0,
        })
    }

    /// `H = [1 0 0; 0 1 1]` of (5.22).
    pub fn h() -> Mat<f64> {
        Mat::from_fn(2, 3, |r, c| match (r, c) {
            (0, 0) | (1, 1) | (1, 2) => 1.0,
            _ => 0.0,
        })
    }

    /// The measured and controlled output `y = z = r`: `[0 1]`.
    pub fn c() -> Mat<f64> {
        Mat::from_fn(1, 2, |_, j| if j == 1 { 1.0 } else { 0.0 })
    }
}
