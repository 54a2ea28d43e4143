//! Zero-order-hold discretisation and the matrix exponential.

use faer::linalg::solvers::Solve;
use faer::Mat;

use super::error::LtiError;
use super::state_space::StateSpace;

/// `e^M` by scaling and squaring with a diagonal Padé approximant of degree
/// 8 (Higham, "The scaling and squaring method for the matrix exponential
/// revisited", SIAM J. Matrix Anal. Appl. 26 (2005) 1179–1193, with the
/// simpler fixed degree): `M` is scaled by `2⁻ˢ` until `‖M‖₁ ≤ 0.5`, where
/// the (8, 8) approximant's relative error is below 1e-16, then squared `s`
/// times.  O(n³ (s + 8)).
pub fn expm(m: &Mat<f64>) -> Mat<f64> {
    let n = m.nrows();
    let norm1 = (0..n)
        .map(|j| (0..n).map(|i| m[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let s = if norm1 > 0.5 {
        (norm1 / 0.5).log2().ceil() as i32
    } else {
        0
    };
    let x = faer::Scale(0.5f64.powi(s)) * m;
    // Padé (8, 8): cₖ = (2q − k)! q! / ((2q)! k! (q − k)!), q = 8.
    let q = 8usize;
    let mut c = vec![1.0f64; q + 1];
    for k in 1..=q {
        c[k] = c[k - 1] * (q + 1 - k) as f64 / (k * (2 * q + 1 - k)) as f64;
    }
    let mut num = Mat::<f64>::identity(n, n);
    let mut den = Mat::<f64>::identity(n, n);
    let mut power = Mat::<f64>::identity(n, n);
    for (k, ck) in c.iter().enumerate().skip(1) {
        power = &power * &x;
        num += faer::Scale(*ck) * &power;
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        den += faer::Scale(sign * ck) * &power;
    }
    let mut e = den.partial_piv_lu().solve(&num);
    for _ in 0..s {
        e = &e * &e;
    }
    e
}

impl StateSpace {
    /// The zero-order-hold discretisation with sample time `h`:
    /// `A_d = e^{Ah}`, `B_d = ∫₀ʰ e^{Aτ} dτ B`, from
    /// `exp([[A, B], [0, 0]] h) = [[A_d, B_d], [0, I]]`; `C`, `D` unchanged.
    pub fn c2d_zoh(&self, h: f64) -> Result<StateSpace, LtiError> {
        self.require_continuous("c2d_zoh")?;
        if !(h.is_finite() && h > 0.0) {
            return Err(LtiError::SampleTime(h));
        }
        let (n, m) = (self.nstates(), self.ninputs());
        let big = Mat::from_fn(n + m, n + m, |i, j| {
            if i < n && j < n {
                self.a()[(i, j)] * h
            } else if i < n {
                self.b()[(i, j - n)] * h
            } else {
                0.0
            }
        });
        let e = expm(&big);
        let ad = Mat::from_fn(n, n, |i, j| e[(i, j)]);
        let bd = Mat::from_fn(n, m, |i, j| e[(i, n + j)]);
        StateSpace::new_discrete(ad, bd, self.c().clone(), self.d().clone(), h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::ss;

    #[test]
    fn exponential_of_a_rotation_generator() {
        // exp([[0, ω], [−ω, 0]]) = [[cos ω, sin ω], [−sin ω, cos ω]], ω = 7.
        let w = 7.0f64;
        let e = expm(&Mat::from_fn(2, 2, |i, j| [[0.0, w], [-w, 0.0]][i][j]));
        let want = [[w.cos(), w.sin()], [-w.sin(), w.cos()]];
        for i in 0..2 {
            for j in 0..2 {
                assert!((e[(i, j)] - want[i][j]).abs() < 1e-13, "{e:?}");
            }
        }
    }

    #[test]
    fn zoh_of_first_order_and_double_integrator() {
        let h = 0.1;
        // ẋ = −2x + 3u: A_d = e^{−2h}, B_d = 3(1 − e^{−2h})/2.
        let g = ss(&[[-2.0]], &[[3.0]], &[[1.0]], &[[0.0]])
            .unwrap()
            .c2d_zoh(h)
            .unwrap();
        assert!((g.a()[(0, 0)] - (-2.0 * h).exp()).abs() < 1e-15);
        assert!((g.b()[(0, 0)] - 1.5 * (1.0 - (-2.0 * h).exp())).abs() < 1e-15);
        // ẍ = u: A_d = [[1, h], [0, 1]], B_d = [h²/2, h].
        let g = ss(
            &[[0.0, 1.0], [0.0, 0.0]],
            &[[0.0], [1.0]],
            &[[1.0, 0.0]],
            &[[0.0]],
        )
        .unwrap()
        .c2d_zoh(h)
        .unwrap();
        assert!((g.a()[(0, 1)] - h).abs() < 1e-15 && (g.a()[(0, 0)] - 1.0).abs() < 1e-15);
        assert!((g.b()[(0, 0)] - h * h / 2.0).abs() < 1e-16 && (g.b()[(1, 0)] - h).abs() < 1e-15);
        assert_eq!(
            g.time_domain(),
            crate::lti::TimeDomain::Discrete { sample_time: h }
        );
        assert!(g.c2d_zoh(h).is_err());
    }
}
