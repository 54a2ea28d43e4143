//! Delay tests independent of the LMIs (T6.3(a)–(c), docs/theory/ch6.md#delay-tests).
//!
//! * [`delay_margin`]: for `u = K x(t − τ)` with constant `τ`, the closed-loop
//!   characteristic function is `det(sI − A − B K e^{−sτ}) =
//!   det(sI − A)(1 + L(s) e^{−sτ})` with the loop `L(s) = −K (sI − A)⁻¹ B`
//!   (single input).  If `A + B K` is Hurwitz, roots can reach the imaginary
//!   axis only at a crossover `|L(jω_c)| = 1`, for the smallest delay
//!   `τ_c = ((π + arg L(jω_c)) mod 2π)/ω_c`; the margin is the least `τ_c`.
//!   Crossovers are bracketed on a log grid and refined by bisection.
//! * [`delayed_hinf`]: `sup_ω σ̄(C (jωI − A − B K e^{−jωτ})⁻¹)` on the grid
//!   (with `ω = 0`, where this plant peaks) refined by golden section around
//!   the best grid point — the constant-delay H∞ norm from `w` to `z`.
//! * [`sampled_delay_radius`]: the spectral radius of the ZOH sampled loop
//!   `x_{k+1} = Φ x_k + Γ₀ K x_{k−D}`, `Φ = e^{Ah}`, `Γ₀ = ∫₀ʰ e^{As} ds B`,
//!   lifted to `[x_k; …; x_{k−D}]` — exact for a constant delay `D h`.

use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

use crate::error::LpvError;
use crate::lti::freqresp::logspace;
use crate::lti::StateSpace;

/// `ω = 0` followed by `n` log-spaced frequencies `10⁻³ … 10⁴` rad/s: the
/// grid of the delay tests (the delay margin skips `ω = 0`).
pub fn omega_grid(n: usize) -> Vec<f64> {
    let mut w = vec![0.0];
    w.extend(logspace(-3.0, 4.0, n));
    w
}

fn check_gain(a: &Mat<f64>, b: &Mat<f64>, k: &Mat<f64>) -> Result<(), LpvError> {
    let n = a.nrows();
    if a.ncols() != n || b.nrows() != n || b.ncols() != 1 {
        return Err(LpvError::Shape {
            vertex: 0,
            field: "B",
            rows: b.nrows(),
            cols: b.ncols(),
            expected: format!("{n}×1 (single input)"),
        });
    }
    if k.nrows() != 1 || k.ncols() != n {
        return Err(LpvError::Shape {
            vertex: 0,
            field: "K",
            rows: k.nrows(),
            cols: k.ncols(),
            expected: format!("1×{n}"),
        });
    }
    Ok(())
}

/// The constant-delay margin `τ_dm` `[s]` of `u = K x(t − τ)` (module docs);
/// `0` when `A + B K` is not Hurwitz, `+∞` when `|L(jω)| < 1` everywhere.
/// `omegas` is the bracketing grid (ascending; `ω = 0` is skipped).
pub fn delay_margin(
    a: &Mat<f64>,
    b: &Mat<f64>,
    k: &Mat<f64>,
    omegas: &[f64],
) -> Result<f64, LpvError> {
    check_gain(a, b, k)?;
    let closed = StateSpace::new(a + b * k, b.clone(), k.clone(), Mat::zeros(1, 1))?;
    if closed.spectral_abscissa()? >= 0.0 {
        return Ok(0.0);
    }
    let loop_tf = StateSpace::new(a.clone(), b.clone(), -k, Mat::zeros(1, 1))?;
    let l = |w: f64| -> Result<c64, LpvError> { Ok(loop_tf.freqresp(w)?[(0, 0)]) };
    let mut grid: Vec<f64> = omegas.iter().copied().filter(|&w| w > 0.0).collect();
    // Extend upwards until the loop gain is below one (strictly proper L).
    while let Some(&last) = grid.last() {
        if l(last)?.norm() < 1.0 || last > 1e9 {
            break;
        }
        grid.push(last * 10.0);
    }
    let mut margin = f64::INFINITY;
    let mut prev: Option<(f64, f64)> = None;
    for &w in &grid {
        let g = match l(w) {
            Ok(v) => v.norm() - 1.0,
            Err(_) => continue,
        };
        if let Some((w0, g0)) = prev {
            if (g0 > 0.0) != (g > 0.0) {
                let (mut lo, mut hi) = (w0, w);
                for _ in 0..60 {
                    let mid = (lo * hi).sqrt();
                    let gm = l(mid)?.norm() - 1.0;
                    if (gm > 0.0) == (g0 > 0.0) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let wc = (lo * hi).sqrt();
                let phase = l(wc)?.arg();
                let tau =
                    (std::f64::consts::PI + phase).rem_euclid(2.0 * std::f64::consts::PI) / wc;
                margin = margin.min(tau);
            }
        }
        prev = Some((w, g));
    }
    Ok(margin)
}

fn delayed_sigma(
    a: &Mat<f64>,
    b: &Mat<f64>,
    k: &Mat<f64>,
    c: &Mat<f64>,
    tau: f64,
    w: f64,
) -> Result<f64, LpvError> {
    let n = a.nrows();
    let bk = b * k;
    let phase = c64::new((w * tau).cos(), -(w * tau).sin());
    let m = Mat::from_fn(n, n, |i, j| {
        let diag = if i == j {
            c64::new(0.0, w)
        } else {
            c64::new(0.0, 0.0)
        };
        diag - c64::new(a[(i, j)], 0.0) - phase * bk[(i, j)]
    });
    let lu = m.partial_piv_lu();
    let x = lu.solve(Mat::<c64>::identity(n, n));
    let cc = Mat::from_fn(c.nrows(), n, |i, j| c64::new(c[(i, j)], 0.0));
    let t = &cc * &x;
    let s = t.singular_values().map_err(|_| LpvError::Unsupported {
        what: "delayed H∞ norm",
        reason: "singular values did not converge",
    })?;
    let v = s.iter().copied().fold(0.0, f64::max);
    if v.is_finite() {
        Ok(v)
    } else {
        Ok(f64::INFINITY)
    }
}

/// `sup_ω σ̄(C (jωI − A − B K e^{−jωτ})⁻¹)` over `omegas` (which should
/// contain `ω = 0`), refined around the best point: the H∞ norm from `w`
/// to `z = C x` with a constant delay `τ` `[s]`.  Meaningful only when the
/// delayed loop is stable (`τ` below [`delay_margin`]).
pub fn delayed_hinf(
    a: &Mat<f64>,
    b: &Mat<f64>,
    k: &Mat<f64>,
    c: &Mat<f64>,
    tau: f64,
    omegas: &[f64],
) -> Result<f64, LpvError> {
    check_gain(a, b, k)?;
    if c.ncols() != a.nrows() {
        return Err(LpvError::Shape {
            vertex: 0,
            field: "C",
            rows: c.nrows(),
            cols: c.ncols(),
            expected: format!("p×{}", a.nrows()),
        });
    }
    let mut best = (0usize, f64::NEG_INFINITY);
    let mut values = Vec::with_capacity(omegas.len());
    for (i, &w) in omegas.iter().enumerate() {
        let v = delayed_sigma(a, b, k, c, tau, w)?;
        values.push(v);
        if v > best.1 {
            best = (i, v);
        }
    }
    // Golden-section refinement between the neighbours of the best point.
    let i = best.0;
    if i > 0 && i + 1 < omegas.len() {
        let (mut lo, mut hi) = (omegas[i - 1], omegas[i + 1]);
        let r = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..40 {
            let m1 = hi - r * (hi - lo);
            let m2 = lo + r * (hi - lo);
            let (f1, f2) = (
                delayed_sigma(a, b, k, c, tau, m1)?,
                delayed_sigma(a, b, k, c, tau, m2)?,
            );
            best.1 = best.1.max(f1).max(f2);
            if f1 > f2 {
                hi = m2;
            } else {
                lo = m1;
            }
        }
    }
    Ok(best.1)
}

/// Spectral radius of the lifted ZOH loop `x_{k+1} = Φ x_k + Γ₀ K x_{k−D}`
/// with sample period `h` `[s]` (module docs); `< 1` iff that loop is stable.
pub fn sampled_delay_radius(
    a: &Mat<f64>,
    b: &Mat<f64>,
    k: &Mat<f64>,
    h: f64,
    d: usize,
) -> Result<f64, LpvError> {
    check_gain(a, b, k)?;
    let n = a.nrows();
    let sys = StateSpace::new(a.clone(), b.clone(), Mat::identity(n, n), Mat::zeros(n, 1))?;
    let disc = sys.c2d_zoh(h)?;
    let (phi, gk) = (disc.a().clone(), disc.b() * k);
    let big = n * (d + 1);
    let mut lifted = Mat::<f64>::zeros(big, big);
    for i in 0..n {
        for j in 0..n {
            lifted[(i, j)] += phi[(i, j)];
            lifted[(i, d * n + j)] += gk[(i, j)];
        }
    }
    for blk in 1..=d {
        for i in 0..n {
            lifted[(blk * n + i, (blk - 1) * n + i)] = 1.0;
        }
    }
    let ev = lifted.eigenvalues().map_err(|_| LpvError::Unsupported {
        what: "lifted sampled-data loop",
        reason: "eigenvalues did not converge",
    })?;
    Ok(ev.iter().map(|z| z.norm()).fold(0.0, f64::max))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scalar(v: f64) -> Mat<f64> {
        Mat::from_fn(1, 1, |_, _| v)
    }

    /// ẋ = −k x(t − τ) (A = 0, B = 1, K = −k): margin π/(2k), the classic
    /// result; the lifted loop loses stability between the same delays.
    #[test]
    fn scalar_integrator_delay_margin_is_pi_over_2k() {
        let kk = 2.0;
        let (a, b, k) = (scalar(0.0), scalar(1.0), scalar(-kk));
        let tau = delay_margin(&a, &b, &k, &omega_grid(2000)).unwrap();
        assert!(
            (tau - std::f64::consts::FRAC_PI_2 / kk).abs() < 1e-9,
            "{tau}"
        );
        let h = 0.01;
        let d_stable = ((tau / h).floor() as usize).saturating_sub(2);
        let d_unstable = (tau / h).ceil() as usize + 2;
        assert!(sampled_delay_radius(&a, &b, &k, h, d_stable).unwrap() < 1.0);
        assert!(sampled_delay_radius(&a, &b, &k, h, d_unstable).unwrap() > 1.0);
    }

    /// ẋ = −x − k x(t−τ) + w: DC gain 1/(1 + k) for every τ; at τ = 0 the
    /// H∞ norm of 1/(s + 1 + k) is its DC gain.
    #[test]
    fn delayed_hinf_of_first_order_loop() {
        let (a, b, k, c) = (scalar(-1.0), scalar(1.0), scalar(-0.5), scalar(1.0));
        let g0 = delayed_hinf(&a, &b, &k, &c, 0.0, &omega_grid(500)).unwrap();
        assert!((g0 - 1.0 / 1.5).abs() < 1e-12, "{g0}");
        // With delay the peak can only grow and stays finite (|k| < 1: stable for all τ).
        let g1 = delayed_hinf(&a, &b, &k, &c, 1.0, &omega_grid(500)).unwrap();
        assert!(g1 >= g0 && g1.is_finite());
        let m = delay_margin(&a, &b, &k, &omega_grid(500)).unwrap();
        assert!(m.is_infinite(), "{m}");
    }
}
