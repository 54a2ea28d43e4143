//! The chapter-7 design model: the planar bicycle (7.1)–(7.8) in the
//! premises `ρ = (1/vx, 1/vx²)`, its norm-bounded uncertainty
//! decomposition (7.9)–(7.16), the desired yaw rate (7.64) and the
//! normal-load fractions (7.42)–(7.43).  docs/theory/ch7.md#model, #loads, #scenarios.
//!
//! Deviations from the printed book (docs/theory/ch7.md#corrections): the mass and inertia
//! midpoints of (7.11)–(7.12) are `m₀ = 2m_min m_max/(m_min + m_max)` (the
//! book prints `1/m₀ = …`, dimensionally wrong); the second rows of `Ã`
//! and `B̃₂` use the cross combinations (7.14) requires; the rear rows of
//! (7.42) use `l_f`, and the lateral term carries the `l_s` it lacks.
//!
//! The uncertain polytopic plant of Theorem 7.2 is assembled by
//! [`DesignData::plant`] (defined next to its type,
//! `synthesis::input_constrained::UncertainPlant`); `docs/theory/ch7.md`.

use faer::Mat;

use crate::polytope::SchedulingMap;

/// Gravity \[m/s²\] (the simulator's value).
pub const G: f64 = 9.81;

/// The nominal data of Table 7.1 and the design assumptions A7-01…A7-05.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignData {
    /// CG to front axle \[m\].
    pub lf: f64,
    /// CG to rear axle \[m\].
    pub lr: f64,
    /// Half track \[m\].
    pub ls: f64,
    /// CG height \[m\].
    pub h_cg: f64,
    /// Nominal axle cornering stiffness, front \[N/rad\].
    pub cf0: f64,
    /// Nominal axle cornering stiffness, rear \[N/rad\].
    pub cr0: f64,
    /// Relative stiffness uncertainty `C̃ₖ/Cₖ₀` (A7-02: 0.3).
    pub c_rel: f64,
    /// Mass range \[kg\] (A7-02: 900…1200).
    pub m_range: (f64, f64),
    /// Yaw-inertia range \[kg·m²\] (A7-02: 1200…1600).
    pub iz_range: (f64, f64),
    /// Nominal mass of Table 7.1 \[kg\] (for `k_us`).
    pub m_nom: f64,
    /// Speed range of the polytope \[m/s\] (A7-01: 5…35).
    pub v_range: (f64, f64),
    /// Controlled-output weights `C = diag(c_beta, c_r)` (A7-03: 5, 1).
    pub c_out: (f64, f64),
    /// Yaw-moment bound \[N·m\] (A7-05: 3000).
    pub u_max: f64,
    /// Ellipsoid level (A7-04: 1).
    pub zeta: f64,
}

impl Default for DesignData {
    fn default() -> Self {
        DesignData {
            lf: 1.0,
            lr: 1.0,
            ls: 0.8,
            h_cg: 0.5,
            cf0: 22_000.0,
            cr0: 25_000.0,
            c_rel: 0.3,
            m_range: (900.0, 1200.0),
            iz_range: (1200.0, 1600.0),
            m_nom: 900.0,
            v_range: (5.0, 35.0),
            c_out: (5.0, 1.0),
            u_max: 3000.0,
            zeta: 1.0,
        }
    }
}

/// Midpoint/radius of an inverse range: `(1/x₀, 1/x̃)` with
/// `1/x = 1/x₀ + N/x̃`, `|N| ≤ 1` sweeping `[1/x_max, 1/x_min]` (7.11).
pub fn inverse_midpoint(range: (f64, f64)) -> (f64, f64) {
    let (lo, hi) = range;
    (0.5 * (1.0 / lo + 1.0 / hi), 0.5 * (1.0 / lo - 1.0 / hi))
}

impl DesignData {
    /// Wheelbase `l = l_f + l_r`.
    pub fn l(&self) -> f64 {
        self.lf + self.lr
    }

    /// Stability factor `k_us = m(l_r C_r − l_f C_f)/(l² C_f C_r)` \[s²/m²\] (A7-22).
    pub fn k_us(&self) -> f64 {
        self.m_nom * (self.lr * self.cr0 - self.lf * self.cf0)
            / (self.l() * self.l() * self.cf0 * self.cr0)
    }

    /// `(A†, Ã, B₂†, B̃₂)` at the premises `(ρ₁, ρ₂)` — (7.16).
    pub fn decomposition(&self, rho1: f64, rho2: f64) -> [Mat<f64>; 4] {
        let (q0, qt) = inverse_midpoint(self.m_range);
        let (j0, jt) = inverse_midpoint(self.iz_range);
        let (cf0, cr0) = (self.cf0, self.cr0);
        let (cft, crt) = (self.c_rel * cf0, self.c_rel * cr0);
        let (lf, lr) = (self.lf, self.lr);
        let (s0, st) = (cf0 + cr0, cft + crt);
        let (d0, dt) = (cr0 * lr - cf0 * lf, crt * lr - cft * lf);
        let (k0, kt) = (cf0 * lf * lf + cr0 * lr * lr, cft * lf * lf + crt * lr * lr);
        let m2 = |a: [f64; 4]| Mat::from_fn(2, 2, |i, j| a[2 * i + j]);
        let a_nom = m2([
            -(s0 * q0 + st * qt) * rho1,
            -1.0 + (d0 * q0 + dt * qt) * rho2,
            d0 * j0 + dt * jt,
            -(k0 * j0 + kt * jt) * rho1,
        ]);
        let a_unc = m2([
            -(s0 * qt + st * q0) * rho1,
            (d0 * qt + dt * q0) * rho2,
            d0 * jt + dt * j0,
            -(k0 * jt + kt * j0) * rho1,
        ]);
        let col = |a: f64, b: f64| Mat::from_fn(2, 1, |i, _| if i == 0 { a } else { b });
        let b2_nom = col((cf0 * q0 + cft * qt) * rho1, (cf0 * j0 + cft * jt) * lf);
        let b2_unc = col((cf0 * qt + cft * q0) * rho1, (cf0 * jt + cft * j0) * lf);
        [a_nom, a_unc, b2_nom, b2_unc]
    }

    /// `(B₁†, B̃₁) = ([0, j₀]ᵀ, [0, j̃]ᵀ)`.
    pub fn b1(&self) -> (Mat<f64>, Mat<f64>) {
        let (j0, jt) = inverse_midpoint(self.iz_range);
        let col = |b: f64| Mat::from_fn(2, 1, |i, _| if i == 0 { 0.0 } else { b });
        (col(j0), col(jt))
    }

    /// The exact bicycle `(A, B₁, B₂)` (7.7) of a vehicle with stiffnesses
    /// `cf`, `cr`, mass `m` and inertia `iz` at speed `vx`.
    pub fn bicycle(
        &self,
        cf: f64,
        cr: f64,
        m: f64,
        iz: f64,
        vx: f64,
    ) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
        let (lf, lr) = (self.lf, self.lr);
        let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) => -(cf + cr) / (m * vx),
            (0, 1) => -1.0 + (cr * lr - cf * lf) / (m * vx * vx),
            (1, 0) => (cr * lr - cf * lf) / iz,
            _ => -(cf * lf * lf + cr * lr * lr) / (iz * vx),
        });
        let b1 = Mat::from_fn(2, 1, |i, _| if i == 0 { 0.0 } else { 1.0 / iz });
        let b2 = Mat::from_fn(
            2,
            1,
            |i, _| if i == 0 { cf / (m * vx) } else { cf * lf / iz },
        );
        (a, b1, b2)
    }

    /// The scheduling map: the rectangle in `(1/vx, 1/vx²)` (A7-06; the
    /// vertex order is `lpvev-lpv`'s, `(a,a²), (b,a²), (a,b²), (b,b²)`).
    pub fn map(&self) -> SchedulingMap {
        SchedulingMap::InverseSpeedRectangle {
            v_min: self.v_range.0,
            v_max: self.v_range.1,
        }
    }

    /// Desired yaw rate (7.64) with the friction limit A7-24:
    /// `r_r = vx δ/(l(1 + k_us vx²))`, `|r_r| ≤ 0.85 μ g/vx`.
    pub fn yaw_reference(&self, vx: f64, delta: f64, mu: Option<f64>) -> f64 {
        let v = vx.max(0.1);
        let r = v * delta / (self.l() * (1.0 + self.k_us() * v * v));
        match mu {
            Some(mu) => {
                let lim = 0.85 * mu * G / v;
                r.clamp(-lim, lim)
            }
            None => r,
        }
    }
}
