//! The chapter-4 design model, (4.1)–(4.14) (docs/theory/ch3.md#lateral-blocks,
//! docs/theory/ch4.md#model … #augmented).
//!
//! * Lateral bicycle model with norm-bounded stiffness uncertainty
//!   `c̄f = cf + Δcf N₁`, `c̄r = cr + Δcr N₁`, `|N₁| ≤ 1`, state
//!   `x = [βs ω]ᵀ`, output `y = C_y x`, `C_y = [0 1]` (yaw rate).
//! * Four-vertex box polytope in `(ρ₁, ρ₂) = (1/vx, 1/vx²)` with the bilinear
//!   weights of (4.6)–(4.7); vertex order 1: `(a, a²)`, 2: `(b, a²)`,
//!   3: `(a, b²)`, 4: `(b, b²)` with `a = 1/v̄`, `b = 1/v̲` (the same
//!   order as `SchedulingMap::Box` and `lpvev_rt::weights::BoxWeights`).
//! * Uncertain measured weights (4.8)–(4.11): `αᵢ = kᵢ α̂ᵢ`,
//!   `|kᵢ − 1| ≤ κ`, read as `A = (1 + κ m₁) Σ α̂ᵢ(Āᵢ + ΔĀᵢ)` with one
//!   common `|m₁| ≤ 1` (assumed, docs/theory/ch4.md#uncertain-weights, C4-21).  The detector knows
//!   only `α̂` (computed from the measured speed `v̂x`).
//! * Augmented residual system (4.15)–(4.17), plant state first:
//!   `ξ = [x; e]`, `e = x − x̂`, `Rₑ = C_r ξ`, `C_r = [0 0 0 1]`.

//!
//! [`DetectorModel::for_vehicle`] builds the model the chapter-4
//! experiment designs with from a vehicle's bicycle constants
//! (`docs/theory/ch4.md`).

use faer::Mat;

use super::BicycleParams;
use crate::error::LpvError;

/// Physical constants and uncertainty bounds of the design model (SI units).
#[derive(Clone, Debug, PartialEq)]
pub struct DetectorModel {
    /// Mass `m` `[kg]`.
    pub m: f64,
    /// CG → front axle `lf` `[m]`.
    pub lf: f64,
    /// CG → rear axle `lr` `[m]`.
    pub lr: f64,
    /// Yaw inertia `Iz` [kg·m²].
    pub iz: f64,
    /// Nominal front axle cornering stiffness `cf` [N/rad].
    pub cf: f64,
    /// Nominal rear axle cornering stiffness `cr` [N/rad].
    pub cr: f64,
    /// Stiffness uncertainty `Δcf` [N/rad] (`c̄f = cf + Δcf N₁`).
    pub dcf: f64,
    /// Stiffness uncertainty `Δcr` [N/rad].
    pub dcr: f64,
    /// Speed range lower bound `v̲` [m/s].
    pub v_min: f64,
    /// Speed range upper bound `v̄` [m/s].
    pub v_max: f64,
    /// Weight-uncertainty bound `κ` (`kᵢ ∈ [1 − κ, 1 + κ]`, book: 0.1).
    pub kappa: f64,
}

/// Vertex data of (4.12): `Āᵢ`, `B̄ᵢ` (nominal stiffness) and the
/// uncertainty factors `E₁,ᵢ` (2×2), `E₂,ᵢ` (2×2, second column 0);
/// `F₁ = I₂`, `F₂ = [1 1]ᵀ` are the same at every vertex.
#[derive(Clone, Debug, PartialEq)]
pub struct DetectorVertex {
    /// `(ρ₁, ρ₂)` of the vertex.
    pub rho: (f64, f64),
    /// `Āᵢ = 𝒜(cf, cr; ρ; 1)`.
    pub a: Mat<f64>,
    /// `B̄ᵢ = 𝔟(cf; ρ₁)`.
    pub b: Mat<f64>,
    /// `E₁,ᵢ = 𝒜(Δcf, Δcr; ρ; 0)`.
    pub e1: Mat<f64>,
    /// `E₂,ᵢ = [𝔟(Δcf; ρ₁) 0]`.
    pub e2: Mat<f64>,
}

/// A frozen point of the uncertainty set: the detector's speed `v̂x`, the
/// tyre uncertainty `N₁` and the weight uncertainty `m₁` (both in `[−1, 1]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrozenPoint {
    /// Measured speed the weights `α̂` are computed from [m/s].
    pub vx_hat: f64,
    /// Tyre-stiffness uncertainty `N₁`.
    pub n1: f64,
    /// Weight uncertainty `m₁`.
    pub m1: f64,
}

/// `C_y = [0 1]`.
pub fn c_y() -> Mat<f64> {
    Mat::from_fn(1, 2, |_, j| if j == 1 { 1.0 } else { 0.0 })
}

/// `C_r = [0 0 0 1]`.
pub fn c_r() -> Mat<f64> {
    Mat::from_fn(1, 4, |_, j| if j == 3 { 1.0 } else { 0.0 })
}

/// `F₁ = I₂`.
pub fn f1() -> Mat<f64> {
    Mat::identity(2, 2)
}

/// `F₂ = [1 1]ᵀ`.
pub fn f2() -> Mat<f64> {
    Mat::from_fn(2, 1, |_, _| 1.0)
}

/// Relative stiffness uncertainty of the chapter-4 design: `Δc = 0.2 c`.
pub const STIFFNESS_UNCERTAINTY: f64 = 0.2;
/// Speed range of the chapter-4 design `[v̲, v̄]` [m/s].
pub const SPEED_RANGE: (f64, f64) = (1.0, 10.0);
/// Weight-uncertainty bound `κ` of the chapter-4 design (the book's 0.1).
pub const KAPPA: f64 = 0.1;

impl DetectorModel {
    /// The chapter-4 design model of a vehicle: its `m, l_f, l_r, I_z` and
    /// axle stiffnesses `c_f, c_r`, with `Δc =` [`STIFFNESS_UNCERTAINTY`]` · c`,
    /// `vx ∈` [`SPEED_RANGE`] and `κ =` [`KAPPA`].
    pub fn for_vehicle(v: &BicycleParams) -> Self {
        DetectorModel {
            m: v.m,
            lf: v.lf,
            lr: v.lr,
            iz: v.iz,
            cf: v.cf,
            cr: v.cr,
            dcf: STIFFNESS_UNCERTAINTY * v.cf,
            dcr: STIFFNESS_UNCERTAINTY * v.cr,
            v_min: SPEED_RANGE.0,
            v_max: SPEED_RANGE.1,
            kappa: KAPPA,
        }
    }

    /// Errors naming the field unless every constant is finite and
    /// positive (`Δc`, `κ` may be 0), `v̲ < v̄` and `κ < 1`.
    pub fn validate(&self) -> Result<(), LpvError> {
        let positive = [
            ("m", self.m),
            ("lf", self.lf),
            ("lr", self.lr),
            ("iz", self.iz),
            ("cf", self.cf),
            ("cr", self.cr),
            ("v_min", self.v_min),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(LpvError::Parameter {
                    field,
                    value,
                    reason: "must be finite and > 0",
                });
            }
        }
        for (field, value) in [("dcf", self.dcf), ("dcr", self.dcr)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(LpvError::Parameter {
                    field,
                    value,
                    reason: "must be finite and ≥ 0",
                });
            }
        }
        if !(self.v_max.is_finite() && self.v_max > self.v_min) {
            return Err(LpvError::Parameter {
                field: "v_max",
                value: self.v_max,
                reason: "must be finite and > v_min",
            });
        }
        if !(self.kappa.is_finite() && (0.0..1.0).contains(&self.kappa)) {
            return Err(LpvError::Parameter {
                field: "kappa",
                value: self.kappa,
                reason: "must lie in [0, 1)",
            });
        }
        Ok(())
    }

    /// `𝒜(c₁, c₂; ρ₁, ρ₂; μ)` of docs/theory/ch3.md#lateral-blocks.
    pub fn a_block(&self, c1: f64, c2: f64, rho1: f64, rho2: f64, mu: f64) -> Mat<f64> {
        let (m, lf, lr, iz) = (self.m, self.lf, self.lr, self.iz);
        let mut a = Mat::zeros(2, 2);
        a[(0, 0)] = -(c1 + c2) * rho1 / m;
        a[(0, 1)] = (lr * c2 - lf * c1) * rho2 / m - mu;
        a[(1, 0)] = (lr * c2 - lf * c1) / iz;
        a[(1, 1)] = -(lf * lf * c1 + lr * lr * c2) * rho1 / iz;
        a
    }

    /// `𝔟(c₁; ρ₁)` of docs/theory/ch3.md#lateral-blocks.
    pub fn b_block(&self, c1: f64, rho1: f64) -> Mat<f64> {
        let mut b = Mat::zeros(2, 1);
        b[(0, 0)] = c1 * rho1 / self.m;
        b[(1, 0)] = self.lf * c1 / self.iz;
        b
    }

    /// The physical model `A(vx)`, `B(vx)` of (4.3) at tyre uncertainty `n1`.
    pub fn plant(&self, vx: f64, n1: f64) -> (Mat<f64>, Mat<f64>) {
        let (cf, cr) = (self.cf + self.dcf * n1, self.cr + self.dcr * n1);
        (
            self.a_block(cf, cr, 1.0 / vx, 1.0 / (vx * vx), 1.0),
            self.b_block(cf, 1.0 / vx),
        )
    }

    /// `(a, b) = (1/v̄, 1/v̲)`.
    pub fn rho_range(&self) -> (f64, f64) {
        (1.0 / self.v_max, 1.0 / self.v_min)
    }

    /// The four vertices `(ρ₁, ρ₂)` in the order of the module doc.
    pub fn vertex_rhos(&self) -> [(f64, f64); 4] {
        let (a, b) = self.rho_range();
        [(a, a * a), (b, a * a), (a, b * b), (b, b * b)]
    }

    /// Vertex data (4.12).
    pub fn vertices(&self) -> Vec<DetectorVertex> {
        self.vertex_rhos()
            .iter()
            .map(|&(r1, r2)| {
                let mut e2 = Mat::zeros(2, 2);
                let b = self.b_block(self.dcf, r1);
                e2[(0, 0)] = b[(0, 0)];
                e2[(1, 0)] = b[(1, 0)];
                DetectorVertex {
                    rho: (r1, r2),
                    a: self.a_block(self.cf, self.cr, r1, r2, 1.0),
                    b: self.b_block(self.cf, r1),
                    e1: self.a_block(self.dcf, self.dcr, r1, r2, 0.0),
                    e2,
                }
            })
            .collect()
    }

    /// The bilinear weights (4.7) of the clamped speed `vx` (signed form of
    /// docs/theory/ch4.md#polytope): `αᵢ ≥ 0`, `Σ αᵢ = 1`, and `Σ αᵢ (ρ₁⁽ⁱ⁾, ρ₂⁽ⁱ⁾) = (1/vx,
    /// 1/vx²)`.
    pub fn weights(&self, vx: f64) -> Result<[f64; 4], LpvError> {
        if !vx.is_finite() {
            return Err(LpvError::Parameter {
                field: "vx",
                value: vx,
                reason: "must be finite",
            });
        }
        let v = vx.clamp(self.v_min, self.v_max);
        let (a, b) = self.rho_range();
        let (r1, r2) = (1.0 / v, 1.0 / (v * v));
        let d = (b - a) * (b * b - a * a);
        Ok([
            ((b - r1) * (b * b - r2) / d).max(0.0),
            ((r1 - a) * (b * b - r2) / d).max(0.0),
            ((b - r1) * (r2 - a * a) / d).max(0.0),
            ((r1 - a) * (r2 - a * a) / d).max(0.0),
        ])
    }

    /// `Ā(α̂) + N₁ E₁(α̂)` and `B̄(α̂) + N₁ E₂(α̂) F₂` scaled by `(1 + κ m₁)`:
    /// the plant matrices of the model set (4.13)–(4.14) at a frozen point.
    pub fn uncertain_plant(&self, p: &FrozenPoint) -> Result<(Mat<f64>, Mat<f64>), LpvError> {
        let alpha = self.weights(p.vx_hat)?;
        let s = 1.0 + self.kappa * p.m1;
        let mut a = Mat::zeros(2, 2);
        let mut b = Mat::zeros(2, 1);
        for (v, &al) in self.vertices().iter().zip(&alpha) {
            a += faer::Scale(al * s) * (&v.a + faer::Scale(p.n1) * &v.e1);
            b += faer::Scale(al * s) * (&v.b + faer::Scale(p.n1) * (&v.e2 * f2()));
        }
        Ok((a, b))
    }

    /// The detector's nominal scheduled matrices `Ā(α̂)`, `B̄(α̂)`.
    pub fn nominal(&self, vx_hat: f64) -> Result<(Mat<f64>, Mat<f64>), LpvError> {
        self.uncertain_plant(&FrozenPoint {
            vx_hat,
            n1: 0.0,
            m1: 0.0,
        })
    }
}

/// The frozen augmented residual system (4.17): `A_aug`, `B_d` (from `δ_d`),
/// `B_f` (from `δ_f`), given the plant matrices `(Ap, Bp)`, the detector's
/// `(Ā, B̄)` and its gain `L` (2×1).
pub fn augmented(
    ap: &Mat<f64>,
    bp: &Mat<f64>,
    an: &Mat<f64>,
    bn: &Mat<f64>,
    l: &Mat<f64>,
) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let ae = an - l * c_y();
    let mut a = Mat::zeros(4, 4);
    let mut bd = Mat::zeros(4, 1);
    let mut bf = Mat::zeros(4, 1);
    for i in 0..2 {
        for j in 0..2 {
            a[(i, j)] = ap[(i, j)];
            a[(i + 2, j)] = ap[(i, j)] - an[(i, j)];
            a[(i + 2, j + 2)] = ae[(i, j)];
        }
        bd[(i, 0)] = bp[(i, 0)];
        bd[(i + 2, 0)] = bp[(i, 0)] - bn[(i, 0)];
        bf[(i, 0)] = bp[(i, 0)];
        bf[(i + 2, 0)] = bp[(i, 0)];
    }
    (a, bd, bf)
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn model() -> DetectorModel {
        DetectorModel {
            m: 880.0,
            lf: 1.082,
            lr: 0.808,
            iz: 1000.0,
            cf: 55_000.0,
            cr: 80_000.0,
            dcf: 11_000.0,
            dcr: 16_000.0,
            v_min: 1.0,
            v_max: 10.0,
            kappa: 0.1,
        }
    }

    fn max_abs(m: &Mat<f64>) -> f64 {
        (0..m.nrows())
            .flat_map(|i| (0..m.ncols()).map(move |j| (i, j)))
            .map(|(i, j)| m[(i, j)].abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn building_blocks_split_the_uncertainty() {
        let md = model();
        for &(n, r1, r2) in &[(0.3, 0.5, 0.2), (-0.9, 0.13, 0.9), (1.0, 1.0, 1.0)] {
            let (cf, cr) = (md.cf + md.dcf * n, md.cr + md.dcr * n);
            let lhs = md.a_block(cf, cr, r1, r2, 1.0);
            let rhs = md.a_block(md.cf, md.cr, r1, r2, 1.0)
                + faer::Scale(n) * md.a_block(md.dcf, md.dcr, r1, r2, 0.0);
            assert!(max_abs(&(&lhs - &rhs)) < 1e-9);
            let lb = md.b_block(cf, r1);
            let rb = md.b_block(md.cf, r1) + faer::Scale(n) * md.b_block(md.dcf, r1);
            assert!(max_abs(&(&lb - &rb)) < 1e-12);
        }
        // (3.2) written out by hand at vx = 4 m/s.
        let (a, b) = md.plant(4.0, 0.0);
        let (m, lf, lr, iz, cf, cr) = (880.0, 1.082, 0.808, 1000.0, 55e3, 80e3);
        let v = 4.0;
        assert!((a[(0, 0)] + (cf + cr) / (m * v)).abs() < 1e-12);
        assert!((a[(0, 1)] - ((lr * cr - lf * cf) / (m * v * v) - 1.0)).abs() < 1e-12);
        assert!((a[(1, 0)] - (lr * cr - lf * cf) / iz).abs() < 1e-12);
        assert!((a[(1, 1)] + (lf * lf * cf + lr * lr * cr) / (iz * v)).abs() < 1e-9);
        assert!(
            (b[(0, 0)] - cf / (m * v)).abs() < 1e-12 && (b[(1, 0)] - lf * cf / iz).abs() < 1e-12
        );
    }

    #[test]
    fn four_vertex_weights_reproduce_the_model() {
        let md = model();
        let verts = md.vertices();
        for k in 0..1000 {
            let vx = 1.0 + 9.0 * ((k as f64 * 0.618_033_988_75) % 1.0);
            let al = md.weights(vx).unwrap();
            assert!(al.iter().all(|&x| x >= 0.0));
            assert!((al.iter().sum::<f64>() - 1.0).abs() < 1e-12);
            let mut a = Mat::<f64>::zeros(2, 2);
            let mut b = Mat::<f64>::zeros(2, 1);
            for (v, &w) in verts.iter().zip(&al) {
                a += faer::Scale(w) * &v.a;
                b += faer::Scale(w) * &v.b;
            }
            let (ap, bp) = md.plant(vx, 0.0);
            assert!(
                max_abs(&(&a - &ap)) < 1e-12 * (1.0 + max_abs(&ap)) * 10.0,
                "vx {vx}"
            );
            assert!(max_abs(&(&b - &bp)) < 1e-10);
        }
        assert_eq!(md.weights(10.0).unwrap(), [1.0, 0.0, 0.0, 0.0]);
        assert_eq!(md.weights(1.0).unwrap(), [0.0, 0.0, 0.0, 1.0]);
        assert_eq!(md.weights(0.2).unwrap(), md.weights(1.0).unwrap());
        assert!(md.weights(f64::NAN).is_err());
    }

    #[test]
    fn augmented_system_is_block_lower_triangular() {
        let md = model();
        let (ap, bp) = md
            .uncertain_plant(&FrozenPoint {
                vx_hat: 3.0,
                n1: 0.5,
                m1: -0.7,
            })
            .unwrap();
        let (an, bn) = md.nominal(3.0).unwrap();
        let l = Mat::from_fn(2, 1, |i, _| [3.0, 40.0][i]);
        let (a, bd, bf) = augmented(&ap, &bp, &an, &bn, &l);
        for i in 0..2 {
            for j in 2..4 {
                assert_eq!(a[(i, j)], 0.0);
            }
        }
        // Without uncertainty δ_d does not reach the error states.
        let (a0, bd0, _) = augmented(&an, &bn, &an, &bn, &l);
        assert_eq!(bd0[(2, 0)], 0.0);
        assert_eq!(bd0[(3, 0)], 0.0);
        assert_eq!(a0[(2, 0)], 0.0);
        assert!(bd[(3, 0)] != 0.0 && bf[(3, 0)] == bf[(1, 0)]);
    }

    #[test]
    fn invalid_constants_are_named() {
        let mut md = model();
        md.v_max = 0.5;
        assert!(md.validate().unwrap_err().to_string().contains("v_max"));
        let mut md = model();
        md.iz = f64::NAN;
        assert!(md.validate().unwrap_err().to_string().contains("iz"));
    }
}
