//! Gain-scheduled Luenberger observer step (Thm 1.5 form of `lpvev-lpv`,
//! sign convention `e = x − x̂`):
//!
//! ```text
//!   ŷ = C(η) x̂,      ν = y − ŷ   (innovation),
//!   Euler:     x̂⁺ = x̂ + h (A(η) x̂ + B(η) u + L(η) ν)
//!   Discrete:  x̂⁺ =      A_d(η) x̂ + B_d(η) u + L_d(η) ν
//!   DiscreteBlend: x̂⁺ =  A_d(η) x̂ + B_d(η) u + L_d(η) y
//! ```
//!
//! with `M(η) = Σⱼ ηⱼ Mⱼ` for every vertex matrix.  [`Form::Euler`] takes
//! the continuous-time vertex matrices of the design and integrates them
//! with explicit Euler (a fixed step `h ≤ 1 ms`, docs/theory/ch2.md#online);
//! [`Form::Discrete`] takes matrices already discretised by the caller
//! (e.g. exact ZOH per vertex, `A_d = e^{A h}`; note that blending ZOH
//! vertex matrices is itself an approximation of the ZOH of `A(η)`).
//! [`Form::DiscreteBlend`] applies the discretised gains to the
//! measurement itself, so that the step is the vertex blend
//! `Σⱼ ηⱼ (Φⱼ x̂ + Γuⱼ u + Γyⱼ y)` also when the output matrices `Cⱼ` differ
//! per vertex (a lateral-acceleration output); the `Cⱼ` then give only `ŷ`
//! and the returned innovation (`crate::discretise::blend_data`).
//!
//! **Exact step for any interval** ([`Observer::step_exact`]): the
//! continuous-time vertex matrices (of a [`Form::Euler`] data, whose `h` it
//! does not use) discretised exactly over the interval `h` given at each
//! call, with the inputs `u`, `y` held and `η` frozen (zero-order hold):
//!
//! ```text
//!   M = A(η) − L(η) C(η),   Φ = e^{M h},   Ψ = ∫₀ʰ e^{M s} ds,
//!   x̂⁺ = Φ x̂ + Ψ (B(η) u + L(η) y)
//! ```
//!
//! (`Φ`, `Ψ` from [`crate::output_feedback::zoh`]).  For held inputs this is
//! the continuous-time observer's solution at `t + h`, and the step is
//! stable for every `h > 0` whenever the frozen `M` is Hurwitz (the
//! eigenvalues of `Φ` are `e^{λ h}`, `|e^{λ h}| < 1`), however fast its
//! poles: unlike Euler, whose `|1 + hλ| < 1` needs `h < 2|Re λ|/|λ|²`.
//! The last `(η, h)` and its `Φ`, `ΨB`, `ΨL` are cached, so a log with a
//! constant interval and a constant speed pays the exponential once.
//!
//! **Errors leave the state unchanged.** A non-finite `η`, `u`, `y` (or
//! supplied gain) returns [`RtError::NonFinite`]; a non-finite `x̂⁺` from
//! finite inputs returns [`RtError::Overflow`].  So `x̂` stays finite forever.
//! `η` is used as given: take it from [`crate::weights`] (on the simplex).

use crate::blend::{blend, Mat};
use crate::error::RtError;
use crate::output_feedback::zoh;
use crate::real::{all_finite, Real};

/// How the vertex matrices map `x̂` to `x̂⁺`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Form<R: Real> {
    /// Continuous-time `(Aⱼ, Bⱼ, Lⱼ)`, explicit Euler.
    Euler {
        /// The step `h > 0` (seconds).
        h: R,
    },
    /// Discrete-time `(A_dⱼ, B_dⱼ, L_dⱼ)` supplied by the caller.
    Discrete,
    /// Discrete-time `(A_dⱼ, B_dⱼ, L_dⱼ)` supplied by the caller, with
    /// `L_dⱼ` acting on the measurement `y` instead of the innovation:
    /// `x̂⁺ = Σⱼ ηⱼ (A_dⱼ x̂ + B_dⱼ u + L_dⱼ y)`; the `Cⱼ` give `ŷ = C(η) x̂`
    /// and the returned innovation only.
    DiscreteBlend,
}

/// Vertex data of a polytopic observer with `NX` states, `NU` inputs,
/// `NY` outputs and `NV` vertices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObserverData<R: Real, const NX: usize, const NU: usize, const NY: usize, const NV: usize>
{
    /// `Aⱼ` (`NX × NX`).
    pub a: [Mat<R, NX, NX>; NV],
    /// `Bⱼ` (`NX × NU`).
    pub b: [Mat<R, NX, NU>; NV],
    /// `Cⱼ` (`NY × NX`); repeat one `C` for a constant output matrix.
    pub c: [Mat<R, NY, NX>; NV],
    /// `Lⱼ` (`NX × NY`), the vertex gains of the design.
    pub l: [Mat<R, NX, NY>; NV],
    /// Euler or discrete.
    pub form: Form<R>,
}

/// The discretisation of the last [`Observer::step_exact`] call.
#[derive(Clone, Copy, Debug, PartialEq)]
struct ExactCache<R: Real, const NX: usize, const NU: usize, const NY: usize, const NV: usize> {
    eta: [R; NV],
    h: R,
    phi: Mat<R, NX, NX>,
    gamma_u: Mat<R, NX, NU>,
    gamma_y: Mat<R, NX, NY>,
    c: Mat<R, NY, NX>,
}

/// The observer: vertex data and the estimate `x̂`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observer<R: Real, const NX: usize, const NU: usize, const NY: usize, const NV: usize> {
    data: ObserverData<R, NX, NU, NY, NV>,
    x: [R; NX],
    exact: Option<ExactCache<R, NX, NU, NY, NV>>,
}

fn mats_finite<R: Real, const M: usize, const C: usize>(m: &[Mat<R, M, C>]) -> bool {
    m.iter().all(|g| g.iter().all(|r| all_finite(r)))
}

/// `acc += e · M v`.
#[inline(always)]
fn add_scaled_matvec<R: Real, const M: usize, const C: usize>(
    acc: &mut [R; M],
    e: R,
    m: &Mat<R, M, C>,
    v: &[R; C],
) {
    for (a, row) in acc.iter_mut().zip(m) {
        let mut s = R::ZERO;
        for (&mij, &vj) in row.iter().zip(v) {
            s += mij * vj;
        }
        *a += e * s;
    }
}

/// `A B`.
fn mat_mul<R: Real, const M: usize, const K: usize, const C: usize>(
    a: &Mat<R, M, K>,
    b: &Mat<R, K, C>,
) -> Mat<R, M, C> {
    let mut out = [[R::ZERO; C]; M];
    for i in 0..M {
        for k in 0..K {
            let aik = a[i][k];
            for j in 0..C {
                out[i][j] += aik * b[k][j];
            }
        }
    }
    out
}

impl<R: Real, const NX: usize, const NU: usize, const NY: usize, const NV: usize>
    Observer<R, NX, NU, NY, NV>
{
    /// Errors ([`RtError::InvalidData`]) when a matrix entry or `x̂₀` is not
    /// finite, or `h` is not finite and positive.
    pub fn new(data: ObserverData<R, NX, NU, NY, NV>, x0: [R; NX]) -> Result<Self, RtError> {
        let ok = mats_finite(&data.a)
            && mats_finite(&data.b)
            && mats_finite(&data.c)
            && mats_finite(&data.l)
            && all_finite(&x0)
            && match data.form {
                Form::Euler { h } => h.is_finite() && h > R::ZERO,
                Form::Discrete | Form::DiscreteBlend => true,
            };
        if ok {
            Ok(Observer {
                data,
                x: x0,
                exact: None,
            })
        } else {
            Err(RtError::InvalidData)
        }
    }

    /// The estimate `x̂`.
    pub fn state(&self) -> &[R; NX] {
        &self.x
    }

    /// Overwrites `x̂` ([`RtError::NonFinite`] and no change if not finite).
    pub fn set_state(&mut self, x: [R; NX]) -> Result<(), RtError> {
        if !all_finite(&x) {
            return Err(RtError::NonFinite);
        }
        self.x = x;
        Ok(())
    }

    /// The vertex data.
    pub fn data(&self) -> &ObserverData<R, NX, NU, NY, NV> {
        &self.data
    }

    /// `ŷ = C(η) x̂`.
    pub fn output(&self, eta: &[R; NV]) -> [R; NY] {
        let mut yh = [R::ZERO; NY];
        for (c, &e) in self.data.c.iter().zip(eta) {
            add_scaled_matvec(&mut yh, e, c, &self.x);
        }
        yh
    }

    /// One step with the blended gain `L(η) = Σ ηⱼ Lⱼ`; returns the
    /// innovation `ν = y − C(η) x̂` of the estimate *before* the step (the
    /// input of [`crate::detector`]).  Cost `NV·NX·(NX+NU+2NY)` multiply-adds.
    pub fn step(&mut self, eta: &[R; NV], u: &[R; NU], y: &[R; NY]) -> Result<[R; NY], RtError> {
        self.step_inner(eta, u, y, None)
    }

    /// One step with a gain supplied by the caller (e.g. `F(η)⁻¹ L̂(η)` from
    /// [`crate::blend::slack_gain`]) in place of `Σ ηⱼ Lⱼ`.
    pub fn step_with_gain(
        &mut self,
        eta: &[R; NV],
        gain: &Mat<R, NX, NY>,
        u: &[R; NU],
        y: &[R; NY],
    ) -> Result<[R; NY], RtError> {
        if !gain.iter().all(|r| all_finite(r)) {
            return Err(RtError::NonFinite);
        }
        self.step_inner(eta, u, y, Some(gain))
    }

    /// One exact (zero-order-hold) step over the interval `h > 0` with `η`
    /// frozen and `u`, `y` held (module doc); returns the innovation
    /// `ν = y − C(η) x̂` of the estimate before the step.  The vertex
    /// matrices are the continuous-time ones of a [`Form::Euler`] data (its
    /// `h` is not used); [`Form::Discrete`] data, or an `h` that is not
    /// finite and positive, returns [`RtError::InvalidData`].  Cost: the
    /// blend and one `zoh` (`O((12 + s) NX³)`, `s` doublings with
    /// `‖M‖∞ h / 2ˢ ≤ 1/2`) when `(η, h)` differs from the previous call,
    /// else `NX·(NX + NU + 2NY)` multiply-adds.
    pub fn step_exact(
        &mut self,
        eta: &[R; NV],
        u: &[R; NU],
        y: &[R; NY],
        h: R,
    ) -> Result<[R; NY], RtError> {
        if let Form::Discrete | Form::DiscreteBlend = self.data.form {
            return Err(RtError::InvalidData);
        }
        if !(h.is_finite() && h > R::ZERO) {
            return Err(RtError::InvalidData);
        }
        if !(all_finite(eta) && all_finite(u) && all_finite(y)) {
            return Err(RtError::NonFinite);
        }
        let cache = match self.exact {
            Some(c) if c.h == h && c.eta == *eta => c,
            _ => {
                let c = self.discretise(eta, h)?;
                self.exact = Some(c);
                c
            }
        };
        let mut nu = [R::ZERO; NY];
        let mut cx = [R::ZERO; NY];
        add_scaled_matvec(&mut cx, R::ONE, &cache.c, &self.x);
        for i in 0..NY {
            nu[i] = y[i] - cx[i];
        }
        let mut next = [R::ZERO; NX];
        add_scaled_matvec(&mut next, R::ONE, &cache.phi, &self.x);
        add_scaled_matvec(&mut next, R::ONE, &cache.gamma_u, u);
        add_scaled_matvec(&mut next, R::ONE, &cache.gamma_y, y);
        if !(all_finite(&next) && all_finite(&nu)) {
            return Err(RtError::Overflow);
        }
        self.x = next;
        Ok(nu)
    }

    /// `Φ`, `ΨB`, `ΨL` and `C` of the frozen `η` over `h`.
    fn discretise(&self, eta: &[R; NV], h: R) -> Result<ExactCache<R, NX, NU, NY, NV>, RtError> {
        let d = &self.data;
        let a = blend(&d.a, eta);
        let b = blend(&d.b, eta);
        let c = blend(&d.c, eta);
        let l = blend(&d.l, eta);
        let mut m = a;
        for i in 0..NX {
            for j in 0..NX {
                let mut s = R::ZERO;
                for k in 0..NY {
                    s += l[i][k] * c[k][j];
                }
                m[i][j] -= s;
            }
        }
        let (phi, psi) = zoh(&m, h);
        let gamma_u = mat_mul(&psi, &b);
        let gamma_y = mat_mul(&psi, &l);
        let ok = phi.iter().all(|r| all_finite(r))
            && gamma_u.iter().all(|r| all_finite(r))
            && gamma_y.iter().all(|r| all_finite(r));
        if !ok {
            return Err(RtError::Overflow);
        }
        Ok(ExactCache {
            eta: *eta,
            h,
            phi,
            gamma_u,
            gamma_y,
            c,
        })
    }

    #[inline(always)]
    fn step_inner(
        &mut self,
        eta: &[R; NV],
        u: &[R; NU],
        y: &[R; NY],
        gain: Option<&Mat<R, NX, NY>>,
    ) -> Result<[R; NY], RtError> {
        if !(all_finite(eta) && all_finite(u) && all_finite(y)) {
            return Err(RtError::NonFinite);
        }
        let yh = self.output(eta);
        let mut nu = [R::ZERO; NY];
        for i in 0..NY {
            nu[i] = y[i] - yh[i];
        }
        let d = &self.data;
        // What the gains act on: the innovation, or the measurement itself.
        let drive = match d.form {
            Form::DiscreteBlend => y,
            _ => &nu,
        };
        let mut f = [R::ZERO; NX];
        for j in 0..NV {
            let e = eta[j];
            add_scaled_matvec(&mut f, e, &d.a[j], &self.x);
            add_scaled_matvec(&mut f, e, &d.b[j], u);
            if gain.is_none() {
                add_scaled_matvec(&mut f, e, &d.l[j], drive);
            }
        }
        if let Some(g) = gain {
            add_scaled_matvec(&mut f, R::ONE, g, drive);
        }
        let next = match d.form {
            Form::Euler { h } => {
                let mut n = self.x;
                for (ni, &fi) in n.iter_mut().zip(&f) {
                    *ni += h * fi;
                }
                n
            }
            Form::Discrete | Form::DiscreteBlend => f,
        };
        if !(all_finite(&next) && all_finite(&nu)) {
            return Err(RtError::Overflow);
        }
        self.x = next;
        Ok(nu)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chapter-1-like observer with a fast error pole: `A(η) − L(η) C`
    /// has poles near −37 000 1/s and −40 1/s at every `η`.
    fn fast() -> ObserverData<f64, 2, 2, 1, 2> {
        ObserverData {
            a: [
                [[-120.0, -0.98], [35.0, -9.0]],
                [[-40.0, -0.99], [12.0, -3.0]],
            ],
            b: [[[0.0, 80.0], [0.002, 150.0]], [[0.0, 25.0], [0.001, 60.0]]],
            c: [[[0.0, 1.0]], [[0.0, 1.0]]],
            l: [[[-900.0], [37_000.0]], [[-300.0], [36_000.0]]],
            form: Form::Euler { h: 1e-3 },
        }
    }

    /// `ẋ = A x + B u + L (y − C x)` by classical RK4 with `n` steps over `h`.
    fn rk4(
        d: &ObserverData<f64, 2, 2, 1, 2>,
        eta: &[f64; 2],
        x: [f64; 2],
        u: [f64; 2],
        y: f64,
        h: f64,
        n: usize,
    ) -> [f64; 2] {
        let a = blend(&d.a, eta);
        let b = blend(&d.b, eta);
        let c = blend(&d.c, eta);
        let l = blend(&d.l, eta);
        let f = |x: [f64; 2]| -> [f64; 2] {
            let nu = y - (c[0][0] * x[0] + c[0][1] * x[1]);
            core::array::from_fn(|i| {
                a[i][0] * x[0] + a[i][1] * x[1] + b[i][0] * u[0] + b[i][1] * u[1] + l[i][0] * nu
            })
        };
        let dt = h / n as f64;
        let mut x = x;
        for _ in 0..n {
            let k1 = f(x);
            let k2 = f(core::array::from_fn(|i| x[i] + 0.5 * dt * k1[i]));
            let k3 = f(core::array::from_fn(|i| x[i] + 0.5 * dt * k2[i]));
            let k4 = f(core::array::from_fn(|i| x[i] + dt * k3[i]));
            x = core::array::from_fn(|i| {
                x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        x
    }

    #[test]
    fn the_exact_step_is_the_held_input_solution() {
        // Independent truth: RK4 with |λ| dt ≤ 1/200 (local error ~ (λdt)⁵/120),
        // over intervals of 10 ms, 1 ms, 37 µs and 20 ms with varying η and inputs.
        let d = fast();
        let mut o = Observer::new(d, [0.01, -0.02]).unwrap();
        let mut x = *o.state();
        let rows = [
            (1e-2, [0.3, 0.7], [0.0, 0.02], 0.1),
            (1e-3, [0.3, 0.7], [50.0, 0.02], 0.12),
            (3.7e-5, [0.9, 0.1], [50.0, -0.01], -0.05),
            (2e-2, [0.5, 0.5], [-20.0, 0.0], 0.0),
            (1e-2, [0.5, 0.5], [-20.0, 0.0], 0.0),
        ];
        for (h, eta, u, y) in rows {
            let n = ((h * 37_000.0 * 200.0) as usize).max(50);
            let want = rk4(&d, &eta, x, u, y, h, n);
            let nu = o.step_exact(&eta, &u, &[y], h).unwrap();
            let got = *o.state();
            assert!(
                (nu[0] - (y - x[1])).abs() < 1e-15,
                "innovation before the step"
            );
            for i in 0..2 {
                assert!(
                    (got[i] - want[i]).abs() <= 1e-9 * (1.0 + want[i].abs()),
                    "h {h}: {got:?} vs RK4 {want:?}"
                );
            }
            x = got;
        }
    }

    #[test]
    fn the_exact_step_matches_the_pade_zoh_of_lpv() {
        // Independent truth: lpvev-lpv's c2d_zoh (Padé exponential of the
        // augmented [[M, [B L]], [0, 0]]) of the frozen error system.
        let d = fast();
        let eta = [0.25, 0.75];
        let (a, b, c, l) = (
            blend(&d.a, &eta),
            blend(&d.b, &eta),
            blend(&d.c, &eta),
            blend(&d.l, &eta),
        );
        let m: [[f64; 2]; 2] =
            core::array::from_fn(|i| core::array::from_fn(|j| a[i][j] - l[i][0] * c[0][j]));
        let bl: [[f64; 3]; 2] = core::array::from_fn(|i| [b[i][0], b[i][1], l[i][0]]);
        for h in [1e-4, 1e-3, 1e-2] {
            let sys = lpvev_lpv::lti::ss(&m, &bl, &[[1.0, 0.0]], &[[0.0, 0.0, 0.0]]).unwrap();
            let z = sys.c2d_zoh(h).unwrap();
            let (x0, u, y) = ([0.02, -0.1], [30.0, 0.01], 0.2);
            let want: [f64; 2] = core::array::from_fn(|i| {
                z.a()[(i, 0)] * x0[0]
                    + z.a()[(i, 1)] * x0[1]
                    + z.b()[(i, 0)] * u[0]
                    + z.b()[(i, 1)] * u[1]
                    + z.b()[(i, 2)] * y
            });
            let mut o = Observer::new(d, x0).unwrap();
            o.step_exact(&eta, &u, &[y], h).unwrap();
            for i in 0..2 {
                assert!(
                    (o.state()[i] - want[i]).abs() <= 1e-10 * (1.0 + want[i].abs()),
                    "h {h}"
                );
            }
        }
    }

    #[test]
    fn a_fast_design_is_stable_at_any_interval_and_reaches_the_steady_state() {
        // Hand-derived truth: with held inputs the fixed point is
        // x* = −M⁻¹ (B u + L y); Euler at 10 ms (|1 + hλ| ≈ 369) overflows.
        let d = fast();
        let eta = [0.6, 0.4];
        let (u, y) = ([10.0, 0.01], 0.05);
        let (a, b, c, l) = (
            blend(&d.a, &eta),
            blend(&d.b, &eta),
            blend(&d.c, &eta),
            blend(&d.l, &eta),
        );
        let m: [[f64; 2]; 2] =
            core::array::from_fn(|i| core::array::from_fn(|j| a[i][j] - l[i][0] * c[0][j]));
        let g: [f64; 2] = core::array::from_fn(|i| b[i][0] * u[0] + b[i][1] * u[1] + l[i][0] * y);
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        let xs = [
            -(m[1][1] * g[0] - m[0][1] * g[1]) / det,
            -(-m[1][0] * g[0] + m[0][0] * g[1]) / det,
        ];
        for h in [1e-2, 0.1, 1.0] {
            let mut o = Observer::new(d, [1.0, -1.0]).unwrap();
            for _ in 0..2000 {
                o.step_exact(&eta, &u, &[y], h).unwrap();
                assert!(o.state().iter().all(|v| v.abs() < 10.0));
            }
            for i in 0..2 {
                assert!(
                    (o.state()[i] - xs[i]).abs() <= 1e-9 * (1.0 + xs[i].abs()),
                    "h {h}"
                );
            }
        }
        let mut e = Observer::new(
            ObserverData {
                form: Form::Euler { h: 1e-2 },
                ..d
            },
            [1.0, -1.0],
        )
        .unwrap();
        let failed = (0..2000).any(|_| e.step(&eta, &u, &[y]).is_err());
        assert!(
            failed,
            "explicit Euler at 10 ms must overflow on this design"
        );
    }

    #[test]
    fn bad_intervals_and_discrete_data_are_refused_and_leave_the_state() {
        let d = fast();
        let mut o = Observer::new(d, [0.1, 0.2]).unwrap();
        for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
            assert_eq!(
                o.step_exact(&[0.5, 0.5], &[0.0, 0.0], &[0.0], h),
                Err(RtError::InvalidData)
            );
        }
        assert_eq!(
            o.step_exact(&[f64::NAN, 0.5], &[0.0, 0.0], &[0.0], 1e-3),
            Err(RtError::NonFinite)
        );
        assert_eq!(*o.state(), [0.1, 0.2]);
        let mut disc = Observer::new(
            ObserverData {
                form: Form::Discrete,
                ..d
            },
            [0.0; 2],
        )
        .unwrap();
        assert_eq!(
            disc.step_exact(&[0.5, 0.5], &[0.0, 0.0], &[0.0], 1e-3),
            Err(RtError::InvalidData)
        );
    }

    #[test]
    fn the_cache_gives_the_same_result_as_a_fresh_discretisation() {
        // Same (η, h) twice, then a change of h, then back: every step equal
        // to a fresh observer's single step from the same state.
        let d = fast();
        let mut o = Observer::new(d, [0.03, 0.1]).unwrap();
        for (eta, h) in [
            ([0.2, 0.8], 1e-2),
            ([0.2, 0.8], 1e-2),
            ([0.2, 0.8], 5e-3),
            ([0.2, 0.8], 1e-2),
            ([0.7, 0.3], 1e-2),
        ] {
            let mut fresh = Observer::new(d, *o.state()).unwrap();
            fresh.step_exact(&eta, &[5.0, 0.01], &[0.04], h).unwrap();
            o.step_exact(&eta, &[5.0, 0.01], &[0.04], h).unwrap();
            assert_eq!(o.state(), fresh.state());
        }
    }
}
