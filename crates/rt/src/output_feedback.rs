//! Gain-scheduled full-order dynamic output feedback — the online law
//! (5.42) of chapter 5, with the exact zero-order-hold discretisation of
//! the frozen controller at every step (docs/theory/ch5.md#online):
//!
//! ```text
//!   A_k(η) = Σᵢⱼ ηᵢ ηⱼ A_kij,   B_k(η) = Σⱼ ηⱼ B_kj,   C_k(η) = Σⱼ ηⱼ C_kj,   D_k,
//!   u[k]     = C_k x̂[k] + D_k y[k],
//!   x̂[k+1]  = Φ x̂[k] + Γ y[k],   Φ = e^{A_k T},   Γ = ∫₀ᵀ e^{A_k s} ds B_k.
//! ```
//!
//! `Φ` and `Ψ = ∫₀ᵀ e^{A s} ds` come from a degree-12 Taylor series at
//! `T/2ˢ` (`‖A T‖∞/2ˢ ≤ 1/2`) followed by `s` doublings
//! `Ψ(2h) = (I + Φ(h)) Ψ(h)`, `Φ(2h) = Φ(h)²`, which stays accurate for
//! the very fast controller poles of unregularised designs.  Cost per step
//! `O(NV² NK² + (12 + s) NK³)`.  Vertex order as `lpvev-lpv`'s
//! `DynamicController` (`[i][j]`, `i` the plant vertex).

use crate::blend::{blend, Mat};
use crate::error::RtError;
use crate::real::{all_finite, Real};

/// The vertex data of the controller and its state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DynamicOutputFeedback<
    R: Real,
    const NK: usize,
    const NY: usize,
    const NU: usize,
    const NV: usize,
> {
    ak: [[Mat<R, NK, NK>; NV]; NV],
    bk: [Mat<R, NK, NY>; NV],
    ck: [Mat<R, NU, NK>; NV],
    dk: Mat<R, NU, NY>,
    period: R,
    x: [R; NK],
}

fn mat_finite<R: Real, const M: usize, const C: usize>(m: &Mat<R, M, C>) -> bool {
    m.iter().all(|r| all_finite(r))
}

fn mul<R: Real, const M: usize, const K: usize, const C: usize>(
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

fn mat_vec<R: Real, const M: usize, const C: usize>(a: &Mat<R, M, C>, x: &[R; C]) -> [R; M] {
    let mut out = [R::ZERO; M];
    for i in 0..M {
        for j in 0..C {
            out[i] += a[i][j] * x[j];
        }
    }
    out
}

/// `(Φ, Ψ) = (e^{A T}, ∫₀ᵀ e^{A s} ds)`; see the module documentation.
pub fn zoh<R: Real, const N: usize>(a: &Mat<R, N, N>, t: R) -> (Mat<R, N, N>, Mat<R, N, N>) {
    let mut norm = R::ZERO;
    for row in a {
        let mut s = R::ZERO;
        for &v in row {
            s += v.abs();
        }
        if s > norm {
            norm = s;
        }
    }
    let half = R::from_f64(0.5);
    let mut h = t;
    let mut doublings = 0;
    while norm * h > half && doublings < 200 {
        h *= half;
        doublings += 1;
    }
    let mut ah = *a;
    for row in ah.iter_mut() {
        for v in row.iter_mut() {
            *v *= h;
        }
    }
    // Horner: Φ = I + Ah(I + Ah/2(I + …)), Ψ/h = I + Ah/2(I + Ah/3(…)).
    let mut phi = [[R::ZERO; N]; N];
    let mut psi = [[R::ZERO; N]; N];
    for i in 0..N {
        phi[i][i] = R::ONE;
        psi[i][i] = R::ONE;
    }
    for n in (1..=12).rev() {
        let p = mul(&ah, &phi);
        let q = mul(&ah, &psi);
        let inv_p = R::ONE / R::from_f64(n as f64);
        let inv_q = R::ONE / R::from_f64((n + 1) as f64);
        for i in 0..N {
            for j in 0..N {
                let id = if i == j { R::ONE } else { R::ZERO };
                phi[i][j] = id + p[i][j] * inv_p;
                psi[i][j] = id + q[i][j] * inv_q;
            }
        }
    }
    for row in psi.iter_mut() {
        for v in row.iter_mut() {
            *v *= h;
        }
    }
    for _ in 0..doublings {
        let fp = mul(&phi, &psi);
        for i in 0..N {
            for j in 0..N {
                psi[i][j] += fp[i][j];
            }
        }
        phi = mul(&phi, &phi);
    }
    (phi, psi)
}

impl<R: Real, const NK: usize, const NY: usize, const NU: usize, const NV: usize>
    DynamicOutputFeedback<R, NK, NY, NU, NV>
{
    /// Errors ([`RtError::InvalidData`]) for a non-finite entry or a
    /// sample period that is not finite and > 0; the state starts at 0.
    pub fn new(
        ak: [[Mat<R, NK, NK>; NV]; NV],
        bk: [Mat<R, NK, NY>; NV],
        ck: [Mat<R, NU, NK>; NV],
        dk: Mat<R, NU, NY>,
        period: R,
    ) -> Result<Self, RtError> {
        let ok = ak.iter().all(|row| row.iter().all(mat_finite))
            && bk.iter().all(mat_finite)
            && ck.iter().all(mat_finite)
            && mat_finite(&dk)
            && period.is_finite()
            && period > R::ZERO;
        if !ok {
            return Err(RtError::InvalidData);
        }
        Ok(DynamicOutputFeedback {
            ak,
            bk,
            ck,
            dk,
            period,
            x: [R::ZERO; NK],
        })
    }

    /// The controller state `x̂`.
    pub fn state(&self) -> &[R; NK] {
        &self.x
    }

    /// Sets `x̂ = 0`.
    pub fn reset(&mut self) {
        self.x = [R::ZERO; NK];
    }

    /// One sample: returns `u = C_k(η) x̂ + D_k y` and advances `x̂` by the
    /// ZOH map of the frozen `(A_k(η), B_k(η))` over one period.  On an
    /// error the state is unchanged.
    pub fn step(&mut self, eta: &[R; NV], y: &[R; NY]) -> Result<[R; NU], RtError> {
        if !(all_finite(eta) && all_finite(y)) {
            return Err(RtError::NonFinite);
        }
        let mut a = [[R::ZERO; NK]; NK];
        for i in 0..NV {
            for j in 0..NV {
                let w = eta[i] * eta[j];
                for r in 0..NK {
                    for c in 0..NK {
                        a[r][c] += w * self.ak[i][j][r][c];
                    }
                }
            }
        }
        let b = blend(&self.bk, eta);
        let c = blend(&self.ck, eta);
        let cx = mat_vec(&c, &self.x);
        let dy = mat_vec(&self.dk, y);
        let mut u = [R::ZERO; NU];
        for k in 0..NU {
            u[k] = cx[k] + dy[k];
        }
        let (phi, psi) = zoh(&a, self.period);
        let gamma = mul(&psi, &b);
        let px = mat_vec(&phi, &self.x);
        let gy = mat_vec(&gamma, y);
        let mut next = [R::ZERO; NK];
        for k in 0..NK {
            next[k] = px[k] + gy[k];
        }
        if !(all_finite(&u) && all_finite(&next)) {
            return Err(RtError::Overflow);
        }
        self.x = next;
        Ok(u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zoh_of_a_scalar_pole() {
        // e^{aT} and (e^{aT} − 1)/a, also for a very fast pole.
        for a in [-3.0f64, 0.5, -2.0e6] {
            let t = 1e-3;
            let (phi, psi) = zoh(&[[a]], t);
            let e = libm::exp(a * t);
            assert!((phi[0][0] - e).abs() <= 1e-13 * e.max(1e-300) + 1e-300);
            let want = (e - 1.0) / a;
            assert!((psi[0][0] - want).abs() <= 1e-12 * want.abs());
        }
    }

    #[test]
    fn zoh_matches_the_augmented_exponential_of_lpv() {
        // Independent: lpvev-lpv's c2d_zoh (Padé exponential of [[A, B], [0, 0]]).
        let a = [
            [-120.0, 35.0, 0.0],
            [-8.0, -0.4, 900.0],
            [0.0, -60.0, -2500.0],
        ];
        let b = [[1.0], [0.0], [-2.0]];
        let t = 1e-3;
        let (phi, psi) = zoh(&a, t);
        let gamma = mul(&psi, &b);
        let sys = lpvev_lpv::lti::ss(&a, &b, &[[1.0, 0.0, 0.0]], &[[0.0]]).unwrap();
        let d = sys.c2d_zoh(t).unwrap();
        for i in 0..3 {
            assert!((gamma[i][0] - d.b()[(i, 0)]).abs() < 1e-12);
            for j in 0..3 {
                assert!((phi[i][j] - d.a()[(i, j)]).abs() < 1e-12, "{i}{j}");
            }
        }
    }

    #[test]
    fn constant_input_reaches_the_dc_gain() {
        // x̂̇ = −2 x̂ + y, u = 3 x̂ + 0.5 y: DC gain 3/2 + 0.5 = 2.
        let k = DynamicOutputFeedback::<f64, 1, 1, 1, 2>::new(
            [[[[-2.0]], [[-2.0]]], [[[-2.0]], [[-2.0]]]],
            [[[1.0]], [[1.0]]],
            [[[3.0]], [[3.0]]],
            [[0.5]],
            1e-2,
        );
        let mut k = k.unwrap();
        let mut u = [0.0];
        for _ in 0..2000 {
            u = k.step(&[0.5, 0.5], &[1.0]).unwrap();
        }
        assert!((u[0] - 2.0).abs() < 1e-9);
        assert!(k.step(&[f64::NAN, 0.5], &[1.0]).is_err());
        assert!((k.state()[0] - 0.5).abs() < 1e-9);
    }
}
