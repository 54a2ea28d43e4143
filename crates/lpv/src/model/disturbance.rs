//! The unknown inputs of the chapter-1 observer plant
//! (docs/theory/ch1.md#disturbance-model): the steering-angle error and,
//! optionally, lateral-force errors at the front and rear axles.
//!
//! A lateral-force error `ΔF` at the front (rear) axle, the model error of
//! a linear tyre on a foreign car, enters the bicycle model as
//!
//! ```text
//!   β̇ += ΔF/(m vx),   ṙ += l_f ΔF/I_z  (rear: −l_r ΔF/I_z),   a_y += ΔF/m,
//! ```
//!
//! so its columns are affine in `ρ₁ = 1/vx`, exact at the vertices like `A`
//! and `B₂`.  With `w = [δ/s_δ; ΔF_f/s_F; ΔF_r/s_F; v]` scaled by the
//! [`DisturbanceModel`] the observer plant has
//! `e = [s_δ B₂, s_F b_f, s_F b_r, 0]`, `f = [s_δ D_δ, s_F/m, s_F/m, diag(w)]`
//! (the force rows of `f` only for the lateral-acceleration outputs).

use faer::Mat;

use super::bicycle::{BicycleMatrices, BicycleParams};
use super::measurement::{Measurement, MeasurementSet};
use crate::error::LpvError;
use crate::polytope::{PolytopicSystem, SchedulingMap, VertexSystem};

/// Scales of the unknown inputs of the chapter-1 observer plant.  The
/// default (`steering = 1`, `axle_force = 0`) is the plant of
/// `BicycleParams::observer_polytope_with` exactly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisturbanceModel {
    /// `s_δ` `[rad]`: the steering-angle error per unit disturbance (the
    /// book's `w = δ` is 1).  Default 1.
    pub steering: f64,
    /// `s_F` `[N]`: the front and the rear axle lateral-force error per unit
    /// disturbance; 0 leaves the two columns out.  Default 0.
    pub axle_force: f64,
}

impl Default for DisturbanceModel {
    fn default() -> Self {
        DisturbanceModel {
            steering: 1.0,
            axle_force: 0.0,
        }
    }
}

impl DisturbanceModel {
    /// Errors unless both scales are finite and `≥ 0`, and one is positive.
    pub fn validate(&self) -> Result<(), LpvError> {
        for (field, value) in [("steering", self.steering), ("axle_force", self.axle_force)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(LpvError::Parameter {
                    field,
                    value,
                    reason: "must be finite and ≥ 0",
                });
            }
        }
        if self.steering == 0.0 && self.axle_force == 0.0 {
            return Err(LpvError::Parameter {
                field: "axle_force",
                value: 0.0,
                reason: "the steering and axle-force scales cannot both be 0",
            });
        }
        Ok(())
    }

    /// Number of disturbance columns before the noise (1 or 3).
    pub fn columns(&self) -> usize {
        if self.axle_force > 0.0 {
            3
        } else {
            1
        }
    }
}

impl BicycleParams {
    /// [`BicycleParams::observer_polytope_with`] with the unknown inputs of
    /// `dist` (docs/theory/ch1.md#disturbance-model): `u = M_z`,
    /// `w = [δ/s_δ; (ΔF_f/s_F; ΔF_r/s_F); v]`.  For the default
    /// [`DisturbanceModel`] it is `observer_polytope_with` exactly.
    pub fn observer_polytope_disturbed(
        &self,
        map: SchedulingMap,
        set: &MeasurementSet,
        dist: &DisturbanceModel,
    ) -> Result<PolytopicSystem, LpvError> {
        dist.validate()?;
        if map.npremises() != 2 {
            return Err(LpvError::Count {
                what: "premises of the bicycle scheduling map (1/vx, 1/vx²)",
                got: map.npremises(),
                expected: 2,
            });
        }
        let p = set.len();
        let nd = dist.columns();
        let nv = if set.has_noise() { p } else { 0 };
        let noise = set.noise_matrix();
        let (s_d, s_f) = (dist.steering, dist.axle_force);
        PolytopicSystem::from_premises(map, |rho| {
            let BicycleMatrices { a, b1, b2 } = self.matrices(rho)?;
            let out = self.output_map(rho, set)?;
            // Columns of the front and rear force errors per newton.
            let bf = [rho[0] / self.m, self.lf / self.iz];
            let br = [rho[0] / self.m, -self.lr / self.iz];
            let ay = |i: usize| set.outputs()[i].quantity == Measurement::LateralAcceleration;
            let e = Mat::from_fn(2, nd + nv, |i, j| match j {
                0 => s_d * b2[(i, 0)],
                1 if nd == 3 => s_f * bf[i],
                2 if nd == 3 => s_f * br[i],
                _ => 0.0,
            });
            let f = Mat::from_fn(p, nd + nv, |i, j| match j {
                0 => s_d * out.d_delta[(i, 0)],
                1 | 2 if j < nd => {
                    if ay(i) {
                        s_f / self.m
                    } else {
                        0.0
                    }
                }
                _ => noise[(i, j - nd)],
            });
            Ok(VertexSystem {
                a,
                b: b1,
                e,
                c: out.c,
                d: out.d_mz,
                f,
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::MeasuredOutput;

    fn both(w_r: f64, w_a: f64) -> MeasurementSet {
        MeasurementSet::new(vec![
            MeasuredOutput {
                quantity: Measurement::YawRate,
                noise_weight: w_r,
            },
            MeasuredOutput {
                quantity: Measurement::LateralAcceleration,
                noise_weight: w_a,
            },
        ])
        .unwrap()
    }

    #[test]
    fn the_default_is_the_plant_of_observer_polytope_with() {
        let p = BicycleParams::passenger_car();
        let map = SchedulingMap::chord_polytope(5.0, 35.0).unwrap();
        for set in [
            both(0.0, 0.0),
            both(1e-3, 0.1),
            MeasurementSet::yaw_rate(0.0).unwrap(),
        ] {
            let a = p.observer_polytope_with(map.clone(), &set).unwrap();
            let b = p
                .observer_polytope_disturbed(map.clone(), &set, &DisturbanceModel::default())
                .unwrap();
            assert_eq!(a.vertices(), b.vertices());
        }
    }

    #[test]
    fn force_columns_follow_the_force_balance() {
        // Independent truth: m vx (β̇ + r) = F_f + F_r, I_z ṙ = l_f F_f − l_r F_r,
        // a_y = (F_f + F_r)/m, with a force error ΔF added at one axle; and
        // a front-force error ΔF is the steering error ΔF/C_f.
        let p = BicycleParams::passenger_car();
        let map = SchedulingMap::chord_polytope(5.0, 35.0).unwrap();
        let dist = DisturbanceModel {
            steering: 0.01,
            axle_force: 500.0,
        };
        let sys = p
            .observer_polytope_disturbed(map.clone(), &both(1e-3, 0.1), &dist)
            .unwrap();
        for (rho, v) in map.vertex_premises().iter().zip(sys.vertices()) {
            let vx = 1.0 / rho[0];
            let df = 500.0;
            let want_f = [df / (p.m * vx), p.lf * df / p.iz];
            let want_r = [df / (p.m * vx), -p.lr * df / p.iz];
            let b2 = p.matrices(rho).unwrap().b2;
            for i in 0..2 {
                assert!((v.e[(i, 1)] - want_f[i]).abs() <= 1e-12 * want_f[i].abs());
                assert!((v.e[(i, 2)] - want_r[i]).abs() <= 1e-12 * want_r[i].abs());
                assert!((v.e[(i, 0)] - 0.01 * b2[(i, 0)]).abs() <= 1e-15);
                let as_steering = v.e[(i, 1)] / df * p.cf;
                assert!((as_steering - b2[(i, 0)]).abs() <= 1e-12 * b2[(i, 0)].abs());
            }
            // Yaw rate: no force feedthrough; a_y: ΔF/m; noise after.
            assert_eq!((v.f[(0, 1)], v.f[(0, 2)]), (0.0, 0.0));
            assert!(
                (v.f[(1, 1)] - df / p.m).abs() <= 1e-12 && (v.f[(1, 2)] - df / p.m).abs() <= 1e-12
            );
            assert!((v.f[(1, 0)] - 0.01 * p.cf / p.m).abs() <= 1e-12);
            assert_eq!((v.f[(0, 3)], v.f[(1, 4)], v.f[(0, 4)]), (1e-3, 0.1, 0.0));
            assert_eq!(v.e.ncols(), 5);
        }
    }

    #[test]
    fn bad_scales_are_named() {
        let p = BicycleParams::passenger_car();
        let map = SchedulingMap::chord_polytope(5.0, 35.0).unwrap();
        for (d, field) in [
            (
                DisturbanceModel {
                    steering: -1.0,
                    ..DisturbanceModel::default()
                },
                "steering",
            ),
            (
                DisturbanceModel {
                    axle_force: f64::NAN,
                    ..DisturbanceModel::default()
                },
                "axle_force",
            ),
            (
                DisturbanceModel {
                    steering: 0.0,
                    ..DisturbanceModel::default()
                },
                "axle_force",
            ),
        ] {
            let e = p
                .observer_polytope_disturbed(map.clone(), &both(0.0, 0.1), &d)
                .unwrap_err();
            assert!(e.to_string().contains(field), "{e}");
        }
    }
}
