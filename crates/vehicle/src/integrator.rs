//! Fixed-step classical Runge–Kutta (RK4), the integrator of R-20.
//!
//! `x⁺ = x + h/6 (k1 + 2k2 + 2k3 + k4)` with `k1 = f(x)`, `k2 = f(x + h/2 k1)`,
//! `k3 = f(x + h/2 k2)`, `k4 = f(x + h k3)`; inputs are held over the step (ZOH).
//! Local error O(h⁵), global O(h⁴); real-axis stability limit h·λ ≤ 2.785.

/// One RK4 step of `ẋ = f(x)` over `h` seconds; `f` is called four times.
#[inline(always)]
pub fn rk4_step<const N: usize>(
    x: &[f64; N],
    h: f64,
    mut f: impl FnMut(&[f64; N]) -> [f64; N],
) -> [f64; N] {
    let k1 = f(x);
    let k2 = f(&axpy(x, 0.5 * h, &k1));
    let k3 = f(&axpy(x, 0.5 * h, &k2));
    let k4 = f(&axpy(x, h, &k3));
    let mut out = *x;
    let h6 = h / 6.0;
    for i in 0..N {
        out[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
    out
}

#[inline(always)]
fn axpy<const N: usize>(x: &[f64; N], a: f64, k: &[f64; N]) -> [f64; N] {
    let mut out = *x;
    for i in 0..N {
        out[i] += a * k[i];
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Harmonic oscillator over one period: RK4 error shrinks 16× when h halves.
    #[test]
    fn fourth_order_convergence() {
        let err = |n: usize| {
            let h = 2.0 * std::f64::consts::PI / n as f64;
            let mut x = [1.0, 0.0];
            for _ in 0..n {
                x = rk4_step(&x, h, |x| [x[1], -x[0]]);
            }
            ((x[0] - 1.0).powi(2) + x[1].powi(2)).sqrt()
        };
        let ratio = err(100) / err(200);
        assert!((ratio - 16.0).abs() < 0.5, "{ratio}");
    }
}
