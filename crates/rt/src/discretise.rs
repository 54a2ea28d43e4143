//! Exact per-vertex discretisation of a polytopic observer, so that it runs
//! at the ECU's own sample period `T` instead of with an explicit-Euler
//! step (which diverges once `|1 + T λ| > 1` for a fast error pole `λ`).
//!
//! Each vertex observer `x̂̇ = (Aⱼ − LⱼCⱼ) x̂ + Bⱼ u + Lⱼ y` is discretised
//! exactly under a zero-order hold of `u` and `y` over one period
//! ([`crate::output_feedback::zoh`]):
//!
//! ```text
//!   Φⱼ = e^{(Aⱼ − LⱼCⱼ) T},   Ψⱼ = ∫₀ᵀ e^{(Aⱼ − LⱼCⱼ) s} ds,
//!   Γuⱼ = Ψⱼ Bⱼ,   Γyⱼ = Ψⱼ Lⱼ,
//! ```
//!
//! and the vertices are blended online:
//! `x̂⁺ = Σⱼ ηⱼ (Φⱼ x̂ + Γuⱼ u + Γyⱼ y)`.  With a common output matrix `C`
//! (every `Cⱼ` equal) this is exactly the [`Form::Discrete`] step of
//! [`crate::observer::Observer`] with `A_dⱼ = Φⱼ + Γyⱼ C`, `B_dⱼ = Γuⱼ`,
//! `L_dⱼ = Γyⱼ` ([`observer_data`]): its innovation form
//! `x̂⁺ = A_d(η) x̂ + B_d(η) u + L_d(η)(y − C x̂)` expands to the blend above.
//! When the `Cⱼ` differ (a lateral-acceleration output) the innovation
//! form would add the cross terms `Γyⱼ Cₖ`; [`blend_data`] runs the blend
//! itself ([`Form::DiscreteBlend`], the gains on `y`).
//!
//! At each frozen `η` the blend `Σ ηⱼ Φⱼ` is an approximation of the exact
//! `e^{(A(η) − L(η)C) T}` (exact at the vertices); and a blend of stable
//! matrices need not be stable.  `lpvev export --sample-period` therefore
//! certifies the vertex maps with a common quadratic Lyapunov function and
//! reports the blending error over a grid of speeds (`crates/cli/SPECS.md`,
//! "ECU sample period"); an ECU application discretising at start-up with
//! this module should do the same check offline for its period.
//!
//! ```
//! use lpvev_rt::discretise::observer_vertex;
//! // x̂̇ = −a x̂ + l (y − x̂): Φ = e^{−(a + l)T}, Γy = l (1 − Φ)/(a + l).
//! let (a, l, t) = (2.0_f64, 898.0, 0.01);
//! let v = observer_vertex(&[[-a]], &[[0.0]], &[[1.0]], &[[l]], t).unwrap();
//! let phi = (-(a + l) * t).exp();
//! assert!((v.phi[0][0] - phi).abs() < 1e-15);
//! assert!((v.gamma_y[0][0] - l * (1.0 - phi) / (a + l)).abs() < 1e-12);
//! ```

use crate::blend::Mat;
use crate::error::RtError;
use crate::observer::{Form, ObserverData};
use crate::output_feedback::zoh;
use crate::real::{all_finite, Real};

/// The exact zero-order-hold discretisation of one vertex observer at a
/// period `T`: `x̂⁺ = Φ x̂ + Γu u + Γy y`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VertexZoh<R: Real, const NX: usize, const NU: usize, const NY: usize> {
    /// `Φ = e^{(A − LC) T}` (`NX × NX`).
    pub phi: Mat<R, NX, NX>,
    /// `Γu = ∫₀ᵀ e^{(A − LC) s} ds · B` (`NX × NU`).
    pub gamma_u: Mat<R, NX, NU>,
    /// `Γy = ∫₀ᵀ e^{(A − LC) s} ds · L` (`NX × NY`).
    pub gamma_y: Mat<R, NX, NY>,
}

fn finite<R: Real, const M: usize, const C: usize>(m: &Mat<R, M, C>) -> bool {
    m.iter().all(|r| all_finite(r))
}

/// `P · Q`.
fn mul<R: Real, const M: usize, const K: usize, const C: usize>(
    p: &Mat<R, M, K>,
    q: &Mat<R, K, C>,
) -> Mat<R, M, C> {
    let mut out = [[R::ZERO; C]; M];
    for i in 0..M {
        for k in 0..K {
            let pik = p[i][k];
            for j in 0..C {
                out[i][j] += pik * q[k][j];
            }
        }
    }
    out
}

/// The ZOH of the vertex observer `(A − LC, [B L])` at the period `t`
/// (seconds).  Errors: [`RtError::InvalidData`] for a non-finite entry or a
/// period that is not finite and `> 0`; [`RtError::Overflow`] when the
/// result is not finite (an unstable error dynamics far too fast for `t`).
pub fn observer_vertex<R: Real, const NX: usize, const NU: usize, const NY: usize>(
    a: &Mat<R, NX, NX>,
    b: &Mat<R, NX, NU>,
    c: &Mat<R, NY, NX>,
    l: &Mat<R, NX, NY>,
    t: R,
) -> Result<VertexZoh<R, NX, NU, NY>, RtError> {
    if !(finite(a) && finite(b) && finite(c) && finite(l) && t.is_finite() && t > R::ZERO) {
        return Err(RtError::InvalidData);
    }
    let lc = mul(l, c);
    let mut m = *a;
    for i in 0..NX {
        for j in 0..NX {
            m[i][j] -= lc[i][j];
        }
    }
    let (phi, psi) = zoh(&m, t);
    let out = VertexZoh {
        phi,
        gamma_u: mul(&psi, b),
        gamma_y: mul(&psi, l),
    };
    if finite(&out.phi) && finite(&out.gamma_u) && finite(&out.gamma_y) {
        Ok(out)
    } else {
        Err(RtError::Overflow)
    }
}

/// The [`Form::Discrete`] observer data that runs the per-vertex ZOH blend
/// `x̂⁺ = Σⱼ ηⱼ (Φⱼ x̂ + Γuⱼ u + Γyⱼ y)` at the period `t` (seconds), from
/// the continuous-time vertex data `(Aⱼ, Bⱼ, Cⱼ, Lⱼ)` of a design:
/// `A_dⱼ = Φⱼ + Γyⱼ C`, `B_dⱼ = Γuⱼ`, `C`, `L_dⱼ = Γyⱼ`.  Build the
/// observer with `Observer::new(observer_data(…)?, x̂₀)`.
///
/// Errors as [`observer_vertex`], and [`RtError::InvalidData`] when the
/// `Cⱼ` are not all equal (the innovation form blends `C` and `L_d`
/// separately, which is the vertex blend only for a common `C`).
pub fn observer_data<
    R: Real,
    const NX: usize,
    const NU: usize,
    const NY: usize,
    const NV: usize,
>(
    a: &[Mat<R, NX, NX>; NV],
    b: &[Mat<R, NX, NU>; NV],
    c: &[Mat<R, NY, NX>; NV],
    l: &[Mat<R, NX, NY>; NV],
    t: R,
) -> Result<ObserverData<R, NX, NU, NY, NV>, RtError> {
    if NV == 0 || c.iter().any(|cj| *cj != c[0]) {
        return Err(RtError::InvalidData);
    }
    let mut out = ObserverData {
        a: [[[R::ZERO; NX]; NX]; NV],
        b: [[[R::ZERO; NU]; NX]; NV],
        c: *c,
        l: [[[R::ZERO; NY]; NX]; NV],
        form: Form::Discrete,
    };
    for j in 0..NV {
        let v = observer_vertex(&a[j], &b[j], &c[j], &l[j], t)?;
        let gc = mul(&v.gamma_y, &c[j]);
        for r in 0..NX {
            for k in 0..NX {
                out.a[j][r][k] = v.phi[r][k] + gc[r][k];
            }
        }
        out.b[j] = v.gamma_u;
        out.l[j] = v.gamma_y;
    }
    if out.a.iter().all(finite) {
        Ok(out)
    } else {
        Err(RtError::Overflow)
    }
}

/// The [`Form::DiscreteBlend`] observer data that runs the per-vertex ZOH
/// blend `x̂⁺ = Σⱼ ηⱼ (Φⱼ x̂ + Γuⱼ u + Γyⱼ y)` at the period `t` (seconds)
/// for output matrices `Cⱼ` that may differ per vertex (an observer of the
/// lateral acceleration, whose row carries `1/vx`): `A_dⱼ = Φⱼ`,
/// `B_dⱼ = Γuⱼ`, `L_dⱼ = Γyⱼ`, and the `Cⱼ` kept for `ŷ` and the
/// innovation.  For a common `C` it is the step of [`observer_data`] with
/// the operations in another order.  `y` is the measurement the
/// continuous-time observer steps on (with a known-input feedthrough, the
/// measurement less `D(η) u`, [`crate::feedthrough::remove_feedthrough`]).
///
/// Errors as [`observer_vertex`], and [`RtError::InvalidData`] for no
/// vertex.
pub fn blend_data<R: Real, const NX: usize, const NU: usize, const NY: usize, const NV: usize>(
    a: &[Mat<R, NX, NX>; NV],
    b: &[Mat<R, NX, NU>; NV],
    c: &[Mat<R, NY, NX>; NV],
    l: &[Mat<R, NX, NY>; NV],
    t: R,
) -> Result<ObserverData<R, NX, NU, NY, NV>, RtError> {
    if NV == 0 {
        return Err(RtError::InvalidData);
    }
    let mut out = ObserverData {
        a: [[[R::ZERO; NX]; NX]; NV],
        b: [[[R::ZERO; NU]; NX]; NV],
        c: *c,
        l: [[[R::ZERO; NY]; NX]; NV],
        form: Form::DiscreteBlend,
    };
    for j in 0..NV {
        let v = observer_vertex(&a[j], &b[j], &c[j], &l[j], t)?;
        out.a[j] = v.phi;
        out.b[j] = v.gamma_u;
        out.l[j] = v.gamma_y;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observer::Observer;

    /// A chapter-1-like vertex pair (β-error pole slow, r-error pole near
    /// −900 1/s), `C = [0 1]`.
    type Vertices = (
        [Mat<f64, 2, 2>; 2],
        [Mat<f64, 2, 2>; 2],
        [Mat<f64, 1, 2>; 2],
        [Mat<f64, 2, 1>; 2],
    );

    fn vertices() -> Vertices {
        (
            [[[-9.2, -0.98], [6.1, -9.1]], [[-55.4, -0.31], [6.1, -54.8]]],
            [[[0.0, 2.1], [1e-3, 40.0]], [[0.0, 1.3], [1e-3, 25.0]]],
            [[[0.0, 1.0]], [[0.0, 1.0]]],
            [[[62.5], [755.5]], [[81.7], [759.1]]],
        )
    }

    #[test]
    fn vertex_zoh_matches_the_padé_exponential_of_lpvev_lpv() {
        // Independent: lpvev-lpv's c2d_zoh of (A − LC, [B L]).
        let (a, b, c, l) = vertices();
        for j in 0..2 {
            let t = 0.01;
            let v = observer_vertex(&a[j], &b[j], &c[j], &l[j], t).unwrap();
            let m: [[f64; 2]; 2] = core::array::from_fn(|r| {
                core::array::from_fn(|k| a[j][r][k] - l[j][r][0] * c[j][0][k])
            });
            let bl: [[f64; 3]; 2] = core::array::from_fn(|r| [b[j][r][0], b[j][r][1], l[j][r][0]]);
            let sys = lpvev_lpv::lti::ss(&m, &bl, &[[1.0, 0.0]], &[[0.0, 0.0, 0.0]]).unwrap();
            let d = sys.c2d_zoh(t).unwrap();
            for r in 0..2 {
                for k in 0..2 {
                    assert!((v.phi[r][k] - d.a()[(r, k)]).abs() < 1e-12);
                    assert!((v.gamma_u[r][k] - d.b()[(r, k)]).abs() < 1e-12);
                }
                assert!((v.gamma_y[r][0] - d.b()[(r, 2)]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn discrete_observer_runs_the_vertex_blend() {
        // Observer::step with observer_data equals Σ ηⱼ (Φⱼ x̂ + Γuⱼ u + Γyⱼ y)
        // formed here from observer_vertex, on a few steps.
        let (a, b, c, l) = vertices();
        let t = 0.01;
        let data = observer_data(&a, &b, &c, &l, t).unwrap();
        let v = [
            observer_vertex(&a[0], &b[0], &c[0], &l[0], t).unwrap(),
            observer_vertex(&a[1], &b[1], &c[1], &l[1], t).unwrap(),
        ];
        let mut obs = Observer::new(data, [0.01, -0.02]).unwrap();
        let mut x = [0.01, -0.02];
        for k in 0..50 {
            let s = k as f64 / 49.0;
            let eta = [1.0 - s, s];
            let u = [100.0 * libm::sin(0.3 * k as f64), 0.02];
            let y = [0.1 * libm::cos(0.2 * k as f64)];
            obs.step(&eta, &u, &y).unwrap();
            let mut next = [0.0; 2];
            for j in 0..2 {
                for r in 0..2 {
                    let mut s = v[j].phi[r][0] * x[0] + v[j].phi[r][1] * x[1];
                    s += v[j].gamma_u[r][0] * u[0] + v[j].gamma_u[r][1] * u[1];
                    s += v[j].gamma_y[r][0] * y[0];
                    next[r] += eta[j] * s;
                }
            }
            x = next;
            for r in 0..2 {
                assert!((obs.state()[r] - x[r]).abs() <= 1e-12 * (1.0 + x[r].abs()));
            }
        }
    }

    #[test]
    fn blend_data_runs_the_vertex_blend_with_outputs_that_differ() {
        // Two outputs whose second row differs per vertex (a lateral
        // acceleration, C carrying 1/vx): the step is Σ ηⱼ (Φⱼ x̂ + Γuⱼ u +
        // Γyⱼ y) with Φⱼ, Γⱼ from lpvev-lpv's Padé c2d_zoh of
        // (Aⱼ − LⱼCⱼ, [Bⱼ Lⱼ]); at a vertex it is the exact held-input step
        // of that vertex observer (Observer::step_exact, a second algorithm).
        let (a, b, _, _) = vertices();
        let c = [[[0.0, 1.0], [-46.0, 0.9]], [[0.0, 1.0], [-46.0, 0.2]]];
        let l = [[[62.5, -0.01], [755.5, 0.4]], [[81.7, -0.02], [759.1, 0.3]]];
        let t = 0.01;
        let data = blend_data(&a, &b, &c, &l, t).unwrap();
        assert_eq!(data.form, Form::DiscreteBlend);
        assert_eq!(observer_data(&a, &b, &c, &l, t), Err(RtError::InvalidData));
        let zoh: [_; 2] = core::array::from_fn(|j| {
            let m: [[f64; 2]; 2] = core::array::from_fn(|r| {
                core::array::from_fn(|k| {
                    a[j][r][k] - l[j][r][0] * c[j][0][k] - l[j][r][1] * c[j][1][k]
                })
            });
            let bl: [[f64; 4]; 2] =
                core::array::from_fn(|r| [b[j][r][0], b[j][r][1], l[j][r][0], l[j][r][1]]);
            let sys = lpvev_lpv::lti::ss(&m, &bl, &[[1.0, 0.0]], &[[0.0; 4]]).unwrap();
            sys.c2d_zoh(t).unwrap()
        });
        let mut obs = Observer::new(data, [0.01, -0.02]).unwrap();
        let mut x = [0.01, -0.02];
        for k in 0..50 {
            let s = k as f64 / 49.0;
            let eta = [1.0 - s, s];
            let u = [100.0 * libm::sin(0.3 * k as f64), 0.02];
            let y = [
                0.1 * libm::cos(0.2 * k as f64),
                2.0 * libm::sin(0.1 * k as f64),
            ];
            let nu = obs.step(&eta, &u, &y).unwrap();
            let w = [u[0], u[1], y[0], y[1]];
            let mut next = [0.0; 2];
            for j in 0..2 {
                let (ad, bd) = (zoh[j].a(), zoh[j].b());
                for r in 0..2 {
                    let mut s = ad[(r, 0)] * x[0] + ad[(r, 1)] * x[1];
                    for (i, wi) in w.iter().enumerate() {
                        s += bd[(r, i)] * wi;
                    }
                    next[r] += eta[j] * s;
                }
            }
            // The innovation is that of C(η) before the step.
            for i in 0..2 {
                let ci: f64 = (0..2)
                    .map(|q| (eta[0] * c[0][i][q] + eta[1] * c[1][i][q]) * x[q])
                    .sum();
                assert!((nu[i] - (y[i] - ci)).abs() <= 1e-12 * (1.0 + ci.abs()));
            }
            x = next;
            for r in 0..2 {
                assert!(
                    (obs.state()[r] - x[r]).abs() <= 1e-10 * (1.0 + x[r].abs()),
                    "step {k}: {:?} vs {x:?}",
                    obs.state()
                );
            }
        }
        // At each vertex: the exact held-input step of that vertex observer.
        for j in 0..2 {
            let eta = if j == 0 { [1.0, 0.0] } else { [0.0, 1.0] };
            let euler = ObserverData {
                a,
                b,
                c,
                l,
                form: Form::Euler { h: 1e-3 },
            };
            let mut exact = Observer::new(euler, [0.03, 0.1]).unwrap();
            let mut disc =
                Observer::new(blend_data(&a, &b, &c, &l, t).unwrap(), [0.03, 0.1]).unwrap();
            for k in 0..20 {
                let u = [50.0 * libm::cos(0.4 * k as f64), -0.01];
                let y = [0.05 * libm::sin(0.5 * k as f64), 1.0];
                exact.step_exact(&eta, &u, &y, t).unwrap();
                disc.step(&eta, &u, &y).unwrap();
                for r in 0..2 {
                    let (p, q) = (disc.state()[r], exact.state()[r]);
                    assert!(
                        (p - q).abs() <= 1e-11 * (1.0 + q.abs()),
                        "vertex {j}: {p} vs {q}"
                    );
                }
            }
        }
        // For a common C it is the innovation-form step of observer_data.
        let (a, b, c1, l1) = vertices();
        let mut inn = Observer::new(observer_data(&a, &b, &c1, &l1, t).unwrap(), [0.0; 2]).unwrap();
        let mut bl = Observer::new(blend_data(&a, &b, &c1, &l1, t).unwrap(), [0.0; 2]).unwrap();
        for k in 0..30 {
            let eta = [0.3, 0.7];
            let u = [10.0, 0.01 * k as f64];
            let y = [0.02 * libm::sin(k as f64)];
            assert!(inn.step(&eta, &u, &y).is_ok() && bl.step(&eta, &u, &y).is_ok());
            for r in 0..2 {
                let (p, q) = (bl.state()[r], inn.state()[r]);
                assert!((p - q).abs() <= 1e-12 * (1.0 + q.abs()), "{p} vs {q}");
            }
        }
        assert_eq!(
            blend_data::<f64, 2, 2, 1, 0>(&[], &[], &[], &[], t),
            Err(RtError::InvalidData)
        );
    }

    #[test]
    fn bad_data_is_refused() {
        let (a, b, mut c, l) = vertices();
        assert_eq!(
            observer_vertex(&a[0], &b[0], &c[0], &l[0], 0.0),
            Err(RtError::InvalidData)
        );
        assert_eq!(
            observer_vertex(&a[0], &b[0], &c[0], &l[0], f64::NAN),
            Err(RtError::InvalidData)
        );
        let mut an = a;
        an[1][0][0] = f64::INFINITY;
        assert!(observer_data(&an, &b, &c, &l, 0.01).is_err());
        c[1] = [[1e-3, 1.0]];
        assert_eq!(
            observer_data(&a, &b, &c, &l, 0.01),
            Err(RtError::InvalidData)
        );
        // An unstable vertex far too fast for the period overflows.
        assert_eq!(
            observer_vertex(&[[1e5]], &[[0.0]], &[[0.0]], &[[0.0]], 1.0),
            Err(RtError::Overflow)
        );
    }
}
