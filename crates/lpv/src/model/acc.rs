//! Adaptive-cruise-control longitudinal model (1.1)–(1.5), docs/theory/ch1.md#acc-model.
//!
//! `M_v V̇x = F_l − F_d`, `τ_a Ḟ_l = −F_l + u`,
//! `F_d = C_a Vx² + C_r M_v g cos φ_s + M_v g sin φ_s`; with `x = [Vx, F_l]ᵀ`
//! and the slope disturbance `w = C_r cos φ_s + sin φ_s`:
//!
//! ```text
//!        ⎡ −C_a Vx/M_v   1/M_v ⎤        ⎡  0    ⎤        ⎡ −g ⎤
//!   A =  ⎣      0        −1/τ_a ⎦,  B =  ⎣ 1/τ_a ⎦,  E =  ⎣  0 ⎦
//! ```
//!
//! (docs/theory/ch1.md#acc-model: `E₁₁ = −g`).  `A` is affine in `Vx`, so the two-vertex box
//! `Vx ∈ [5, 30]` m/s is exact; `V̇x ∈ [−3.5, 2.5]` m/s² (1.5).  The book
//! defines no performance output; the assumption of docs/theory/ch1.md#acc-model is
//! `y = [Vx, ρᵤ u]ᵀ` (speed deviation and weighted force).

use faer::Mat;

use super::bicycle::mat;
use super::positive;
use crate::error::LpvError;
use crate::polytope::{PolytopicSystem, SchedulingMap, VertexSystem};

/// Parameters of the ACC model (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccParams {
    /// Vehicle mass `M_v` (kg).
    pub mass: f64,
    /// Actuator time constant `τ_a` (s).
    pub tau_a: f64,
    /// Aerodynamic coefficient `C_a` (N·s²/m²).
    pub c_a: f64,
    /// Rolling-resistance coefficient `C_r` (–).
    pub c_r: f64,
    /// Gravity `g` (m/s²).
    pub g: f64,
    /// Speed range `[V_min, V_max]` (m/s), (1.5).
    pub speed: (f64, f64),
    /// Acceleration range `[V̇_min, V̇_max]` (m/s²), (1.5).
    pub acceleration: (f64, f64),
    /// Weight `ρᵤ` of the force in the performance output (1/N).
    pub input_weight: f64,
}

impl Default for AccParams {
    /// Assumed (docs/theory/ch1.md#acc-model): M_v = 1500 kg, τ_a = 0.5 s, C_a = 0.4,
    /// C_r = 0.01, g = 9.81; (1.5): Vx ∈ [5, 30], V̇x ∈ [−3.5, 2.5];
    /// ρᵤ = 1e-3 (1 kN of force weighs like 1 m/s).
    fn default() -> Self {
        AccParams {
            mass: 1500.0,
            tau_a: 0.5,
            c_a: 0.4,
            c_r: 0.01,
            g: 9.81,
            speed: (5.0, 30.0),
            acceleration: (-3.5, 2.5),
            input_weight: 1e-3,
        }
    }
}

impl AccParams {
    /// Errors naming the first parameter out of range.
    pub fn validate(&self) -> Result<(), LpvError> {
        for (field, v) in [
            ("mass", self.mass),
            ("tau_a", self.tau_a),
            ("c_a", self.c_a),
            ("g", self.g),
            ("input_weight", self.input_weight),
        ] {
            positive(field, v)?;
        }
        if !(self.c_r.is_finite() && self.c_r >= 0.0) {
            return Err(LpvError::Parameter {
                field: "c_r",
                value: self.c_r,
                reason: "must be finite and ≥ 0",
            });
        }
        positive("speed.0", self.speed.0)?;
        if !(self.speed.1.is_finite() && self.speed.1 > self.speed.0) {
            return Err(LpvError::Parameter {
                field: "speed.1",
                value: self.speed.1,
                reason: "must be finite and > speed.0",
            });
        }
        let (lo, hi) = self.acceleration;
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(LpvError::Parameter {
                field: "acceleration",
                value: if lo.is_finite() { hi } else { lo },
                reason: "needs finite lower ≤ upper",
            });
        }
        Ok(())
    }

    /// The vertex system at the speed `vx`.
    pub fn vertex_at_speed(&self, vx: f64) -> Result<VertexSystem, LpvError> {
        self.validate()?;
        positive("vx", vx)?;
        Ok(VertexSystem {
            a: mat(&[
                &[-self.c_a * vx / self.mass, 1.0 / self.mass],
                &[0.0, -1.0 / self.tau_a],
            ]),
            b: mat(&[&[0.0], &[1.0 / self.tau_a]]),
            e: mat(&[&[-self.g], &[0.0]]),
            c: mat(&[&[1.0, 0.0], &[0.0, 0.0]]),
            d: mat(&[&[0.0], &[self.input_weight]]),
            f: Mat::zeros(2, 1),
        })
    }

    /// The exact two-vertex polytope on `Vx ∈ speed` with the weight-rate
    /// bounds of `V̇x ∈ acceleration`.
    pub fn polytope(&self) -> Result<PolytopicSystem, LpvError> {
        self.validate()?;
        let map = SchedulingMap::Box {
            lower: vec![self.speed.0],
            upper: vec![self.speed.1],
        };
        PolytopicSystem::from_premises(map, |rho| self.vertex_at_speed(rho[0]))?
            .with_parameter_rates(&[self.acceleration])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertices_and_rates_match_the_spec() {
        // docs/theory/ch1.md#acc-model: A₁ = [[−0.001333, 6.667e-4], [0, −2]], A₂ = [[−0.008, …]];
        // docs/theory/ch1.md#acc-model: φ₁ = (−0.10, 0.14), φ₂ = (−0.14, 0.10).
        let sys = AccParams::default().polytope().unwrap();
        let v = sys.vertices();
        assert!((v[0].a[(0, 0)] + 0.4 * 5.0 / 1500.0).abs() < 1e-15);
        assert!((v[0].a[(0, 0)] + 0.001333).abs() < 1e-6);
        assert!((v[1].a[(0, 0)] + 0.008).abs() < 1e-12);
        assert!((v[0].a[(0, 1)] - 6.667e-4).abs() < 1e-7);
        assert_eq!(v[0].a[(1, 1)], -2.0);
        assert_eq!(v[0].b[(1, 0)], 2.0);
        assert_eq!(v[0].e[(0, 0)], -9.81);
        let r = sys.weight_rates().unwrap();
        assert!((r[0].0 + 0.10).abs() < 1e-15 && (r[0].1 - 0.14).abs() < 1e-15);
        assert!((r[1].0 + 0.14).abs() < 1e-15 && (r[1].1 - 0.10).abs() < 1e-15);
    }

    #[test]
    fn force_balance_is_reproduced() {
        // Linear part of M_v V̇x = F_l − C_a Vx·Vx − M_v g w.
        let p = AccParams::default();
        let (vx, fl, u, w) = (12.0, 800.0, 1000.0, 0.02);
        let v = p.vertex_at_speed(vx).unwrap();
        let vdot = (fl - p.c_a * vx * vx - p.mass * p.g * w) / p.mass;
        let got = v.a[(0, 0)] * vx + v.a[(0, 1)] * fl + v.e[(0, 0)] * w;
        assert!((got - vdot).abs() < 1e-12);
        let fdot = (-fl + u) / p.tau_a;
        assert!((v.a[(1, 1)] * fl + v.b[(1, 0)] * u - fdot).abs() < 1e-12);
    }

    #[test]
    fn bad_ranges_are_named() {
        let p = AccParams {
            speed: (30.0, 5.0),
            ..AccParams::default()
        };
        assert!(p.polytope().unwrap_err().to_string().contains("speed.1"));
    }
}
