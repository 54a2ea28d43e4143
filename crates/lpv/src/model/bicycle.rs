//! Two-degree-of-freedom bicycle model (1.52)–(1.53), docs/theory/ch1.md#bicycle-model.
//!
//! With `x = [β, r]ᵀ` (sideslip, yaw rate), control `u = M_z` (external yaw
//! moment) and exogenous input `w = δ` (front steering angle), linear tyres
//! `F_yf = C_f α_f`, `F_yr = C_r α_r`:
//!
//! ```text
//!        ⎡ −(C_f + C_r) ρ₁/m        (C_r l_r − C_f l_f) ρ₂/m − 1 ⎤        ⎡  0   ⎤        ⎡ C_f ρ₁/m   ⎤
//!   A =  ⎣ (C_r l_r − C_f l_f)/I_z   −(C_f l_f² + C_r l_r²) ρ₁/I_z ⎦,  B₁ = ⎣ 1/I_z ⎦,  B₂ = ⎣ C_f l_f/I_z ⎦,
//! ```
//!
//! affine in the premises `ρ = (1/vx, 1/vx²)` — so every scheduling map
//! with two premises reproduces it exactly (rectangle, trapezoid, triangle)
//! or within its premise error (two-vertex, Taylor).

use faer::Mat;

use super::measurement::{Measurement, MeasurementSet, OutputMap};
use super::positive;
use crate::error::LpvError;
use crate::polytope::{NormBounded, PolytopicSystem, SchedulingMap, VertexSystem};

/// `(A, B₁, B₂)` of the bicycle model at one operating point.
#[derive(Clone, Debug, PartialEq)]
pub struct BicycleMatrices {
    /// State matrix (states `β`, `r`).
    pub a: Mat<f64>,
    /// Input matrix of the yaw moment `M_z`.
    pub b1: Mat<f64>,
    /// Input matrix of the steering angle `δ`.
    pub b2: Mat<f64>,
}

/// Parameters of the linear bicycle model (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BicycleParams {
    /// Mass `m` (kg).
    pub m: f64,
    /// Yaw inertia `I_z` (kg·m²).
    pub iz: f64,
    /// CG to front axle `l_f` (m).
    pub lf: f64,
    /// CG to rear axle `l_r` (m).
    pub lr: f64,
    /// Front axle cornering stiffness `C_f` (N/rad).
    pub cf: f64,
    /// Rear axle cornering stiffness `C_r` (N/rad).
    pub cr: f64,
}

impl BicycleParams {
    /// The passenger car of chapter 6 (the only fully specified set in the
    /// book): m = 1500 kg, I_z = 2500 kg·m², l_f = 1.3 m, l_r = 1.4 m,
    /// C_f = C_r = 40 000 N/rad.
    pub fn passenger_car() -> Self {
        BicycleParams {
            m: 1500.0,
            iz: 2500.0,
            lf: 1.3,
            lr: 1.4,
            cf: 40_000.0,
            cr: 40_000.0,
        }
    }

    /// The electric ground vehicle of chapters 2–4 with the `[ASSUMPTION]`
    /// values of docs/theory/ch2.md#defaults: m = 880 kg, l_f = 1.082 m, l_r = 0.808 m,
    /// I_z = 1000 kg·m², C_f = 18 400 N/rad, C_r = 28 000 N/rad.
    pub fn egv() -> Self {
        BicycleParams {
            m: 880.0,
            iz: 1000.0,
            lf: 1.082,
            lr: 0.808,
            cf: 18_400.0,
            cr: 28_000.0,
        }
    }

    /// Errors naming the first parameter that is not finite and positive.
    pub fn validate(&self) -> Result<(), LpvError> {
        for (field, v) in [
            ("m", self.m),
            ("iz", self.iz),
            ("lf", self.lf),
            ("lr", self.lr),
            ("cf", self.cf),
            ("cr", self.cr),
        ] {
            positive(field, v)?;
        }
        Ok(())
    }

    /// `(A, B₁, B₂)` at the premises `ρ = (1/vx, 1/vx²)`.
    pub fn matrices(&self, rho: &[f64]) -> Result<BicycleMatrices, LpvError> {
        self.validate()?;
        if rho.len() != 2 {
            return Err(LpvError::Count {
                what: "bicycle premises (1/vx, 1/vx²)",
                got: rho.len(),
                expected: 2,
            });
        }
        let BicycleParams {
            m,
            iz,
            lf,
            lr,
            cf,
            cr,
        } = *self;
        let (r1, r2) = (rho[0], rho[1]);
        let k = cr * lr - cf * lf;
        let a = mat(&[
            &[-(cf + cr) * r1 / m, k * r2 / m - 1.0],
            &[k / iz, -(cf * lf * lf + cr * lr * lr) * r1 / iz],
        ]);
        let b1 = mat(&[&[0.0], &[1.0 / iz]]);
        let b2 = mat(&[&[cf * r1 / m], &[cf * lf / iz]]);
        Ok(BicycleMatrices { a, b1, b2 })
    }

    /// The exact `(A, B₁, B₂)` at the speed `vx` (m/s).
    pub fn matrices_at_speed(&self, vx: f64) -> Result<BicycleMatrices, LpvError> {
        positive("vx", vx)?;
        self.matrices(&[1.0 / vx, 1.0 / (vx * vx)])
    }

    /// The polytope for yaw-moment state feedback: `u = M_z`, `w = δ`,
    /// performance output `y = [β, r, ρᵤ M_z]ᵀ` (`C = [I; 0]`,
    /// `D = [0; 0; ρᵤ]`, `F = 0`).  `map` must have two premises.
    /// `ρᵤ ≥ 0`: with `ρᵤ = 0` the input is not weighed, and the `L₂`-gain
    /// optimum of Thm 1.3 is attained only when a bounded pole region bounds
    /// the gain (docs/theory/ch1.md#input-weight).
    pub fn state_feedback_polytope(
        &self,
        map: SchedulingMap,
        input_weight: f64,
    ) -> Result<PolytopicSystem, LpvError> {
        super::nonnegative("input_weight", input_weight)?;
        self.polytope(map, |a, b1, b2| VertexSystem {
            a,
            b: b1,
            e: b2,
            c: mat(&[&[1.0, 0.0], &[0.0, 1.0], &[0.0, 0.0]]),
            d: mat(&[&[0.0], &[0.0], &[input_weight]]),
            f: Mat::zeros(3, 1),
        })
    }

    /// The polytope for a yaw-rate observer: `u = M_z`, `w = δ` treated as
    /// the disturbance, measurement `y = r` (`C = [0 1]`, `F = 0`).
    pub fn observer_polytope(&self, map: SchedulingMap) -> Result<PolytopicSystem, LpvError> {
        self.polytope(map, |a, b1, b2| VertexSystem {
            a,
            b: b1,
            e: b2,
            c: mat(&[&[0.0, 1.0]]),
            d: Mat::zeros(1, 1),
            f: Mat::zeros(1, 1),
        })
    }

    /// The output map of the measurement set at the premises
    /// `ρ = (1/vx, 1/vx²)`, one row per output in the set's order
    /// (docs/theory/ch1.md#measurements): yaw rate `[0 1]`, lateral
    /// acceleration `[−(C_f + C_r)/m, (C_r l_r − C_f l_f) ρ₁/m]` with
    /// `D_δ = C_f/m`; `D_M = 0` for both.
    pub fn output_map(&self, rho: &[f64], set: &MeasurementSet) -> Result<OutputMap, LpvError> {
        // Validates the parameters and the premise count.
        self.matrices(rho)?;
        let BicycleParams {
            m, lf, lr, cf, cr, ..
        } = *self;
        let p = set.len();
        let mut c = Mat::zeros(p, 2);
        let mut d_delta = Mat::zeros(p, 1);
        for (k, o) in set.outputs().iter().enumerate() {
            match o.quantity {
                Measurement::YawRate => c[(k, 1)] = 1.0,
                Measurement::LateralAcceleration => {
                    c[(k, 0)] = -(cf + cr) / m;
                    c[(k, 1)] = (cr * lr - cf * lf) * rho[0] / m;
                    d_delta[(k, 0)] = cf / m;
                }
            }
        }
        Ok(OutputMap {
            c,
            d_delta,
            d_mz: Mat::zeros(p, 1),
        })
    }

    /// The chapter-1 observer polytope for the measurement set `set`:
    /// `u = M_z`, `w = [δ; v]` (`v` only when some noise weight is
    /// positive), `y = C x + D_δ δ + diag(w) v` (`c = C`, `d = D_M = 0`,
    /// `e = [B₂ 0]`, `f = [D_δ diag(w)]`).  For the yaw rate with weight 0
    /// it is [`Self::observer_polytope`] exactly.
    pub fn observer_polytope_with(
        &self,
        map: SchedulingMap,
        set: &MeasurementSet,
    ) -> Result<PolytopicSystem, LpvError> {
        if map.npremises() != 2 {
            return Err(LpvError::Count {
                what: "premises of the bicycle scheduling map (1/vx, 1/vx²)",
                got: map.npremises(),
                expected: 2,
            });
        }
        let p = set.len();
        let nv = if set.has_noise() { p } else { 0 };
        let noise = set.noise_matrix();
        PolytopicSystem::from_premises(map, |rho| {
            let BicycleMatrices { a, b1, b2 } = self.matrices(rho)?;
            let out = self.output_map(rho, set)?;
            Ok(VertexSystem {
                a,
                b: b1,
                e: Mat::from_fn(2, 1 + nv, |i, j| if j == 0 { b2[(i, 0)] } else { 0.0 }),
                c: out.c,
                d: out.d_mz,
                f: Mat::from_fn(p, 1 + nv, |i, j| {
                    if j == 0 {
                        out.d_delta[(i, 0)]
                    } else {
                        noise[(i, j - 1)]
                    }
                }),
            })
        })
    }

    /// The remainder of the two-vertex polytope (docs/theory/ch1.md#polytope-two-vertex) as a
    /// norm-bounded term: `A(vx) = Σᵢ ηᵢ Aᵢ + E_Δ N₂(t) F_Δ`, `|N₂| ≤ 1`, with
    /// `E_Δ = [d (C_r l_r − C_f l_f)/(2m), 0]ᵀ`, `F_Δ = [0, 1]`,
    /// `d = (1/v_min − 1/v_max)²/4`; `sys` must use
    /// [`SchedulingMap::InverseSpeedTwoVertex`].
    pub fn two_vertex_remainder(&self, sys: &PolytopicSystem) -> Result<NormBounded, LpvError> {
        let SchedulingMap::InverseSpeedTwoVertex { v_min, v_max } = *sys.map() else {
            return Err(LpvError::Unsupported {
                what: "scheduling map",
                reason: "the two-vertex remainder needs SchedulingMap::InverseSpeedTwoVertex",
            });
        };
        self.validate()?;
        let d = 0.25 * (1.0 / v_min - 1.0 / v_max).powi(2);
        let k = self.cr * self.lr - self.cf * self.lf;
        NormBounded::common(
            mat(&[&[0.5 * d * k / self.m], &[0.0]]),
            mat(&[&[0.0, 1.0]]),
            sys,
        )
    }

    fn polytope(
        &self,
        map: SchedulingMap,
        vertex: impl Fn(Mat<f64>, Mat<f64>, Mat<f64>) -> VertexSystem,
    ) -> Result<PolytopicSystem, LpvError> {
        if map.npremises() != 2 {
            return Err(LpvError::Count {
                what: "premises of the bicycle scheduling map (1/vx, 1/vx²)",
                got: map.npremises(),
                expected: 2,
            });
        }
        PolytopicSystem::from_premises(map, |rho| {
            let BicycleMatrices { a, b1, b2 } = self.matrices(rho)?;
            Ok(vertex(a, b1, b2))
        })
    }
}

pub(crate) fn mat(rows: &[&[f64]]) -> Mat<f64> {
    Mat::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn egv_vertices_match_the_spec() {
        // docs/theory/ch2.md#defaults: the book-order vertices at vx = 1 and (ρ₁, ρ₂) = (0.1, 1).
        let p = BicycleParams::egv();
        let BicycleMatrices { a, b1, b2 } = p.matrices(&[1.0, 1.0]).unwrap();
        let close = |x: f64, y: f64| (x - y).abs() < 5e-4 * y.abs().max(1e-3);
        assert!(close(a[(0, 0)], -52.727) && close(a[(0, 1)], 2.0855));
        assert!(close(a[(1, 0)], 2.7152) && close(a[(1, 1)], -39.822));
        assert!(close(b2[(0, 0)], 20.909) && close(b2[(1, 0)], 19.909));
        assert!(close(b1[(1, 0)], 0.001));
        let BicycleMatrices { a, b2, .. } = p.matrices(&[0.1, 1.0]).unwrap();
        assert!(close(a[(0, 0)], -5.2727) && close(a[(1, 1)], -3.9822));
        assert!(close(b2[(0, 0)], 2.0909));
        let a = p.matrices(&[1.0, 0.01]).unwrap().a;
        assert!(close(a[(0, 1)], -0.9691));
    }

    #[test]
    fn equations_of_motion_are_reproduced() {
        // Independent truth: the force balance m vx (β̇ + r) = F_yf + F_yr,
        // I_z ṙ = l_f F_yf − l_r F_yr + M_z with linear tyres.
        let p = BicycleParams::passenger_car();
        let (vx, beta, r, mz, delta) = (17.0, 0.02, -0.1, 300.0, 0.03);
        let af = delta - beta - p.lf * r / vx;
        let ar = -beta + p.lr * r / vx;
        let (fyf, fyr) = (p.cf * af, p.cr * ar);
        let beta_dot = (fyf + fyr) / (p.m * vx) - r;
        let r_dot = (p.lf * fyf - p.lr * fyr + mz) / p.iz;
        let BicycleMatrices { a, b1, b2 } = p.matrices_at_speed(vx).unwrap();
        let x = [beta, r];
        for (i, want) in [beta_dot, r_dot].into_iter().enumerate() {
            let got = a[(i, 0)] * x[0] + a[(i, 1)] * x[1] + b1[(i, 0)] * mz + b2[(i, 0)] * delta;
            assert!((got - want).abs() < 1e-12 * (1.0 + want.abs()));
        }
    }

    #[test]
    fn bad_parameters_are_named() {
        let p = BicycleParams {
            iz: -1.0,
            ..BicycleParams::egv()
        };
        assert!(p
            .matrices(&[0.1, 0.01])
            .unwrap_err()
            .to_string()
            .contains("`iz`"));
        let err = BicycleParams::egv()
            .observer_polytope(SchedulingMap::InverseSpeed {
                v_min: 1.0,
                v_max: 10.0,
            })
            .unwrap_err();
        assert!(matches!(err, LpvError::Count { .. }));
    }
}
