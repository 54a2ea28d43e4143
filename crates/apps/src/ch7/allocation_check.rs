//! An independent minimiser of the allocation cost (7.44), to check the
//! closed form (7.48) of `lpvev-rt` (T7-09, docs/theory/ch7.md#checks).
//!
//! The cost is coded term by term as printed in (7.44); its gradient and
//! Hessian are taken by central differences of the cost alone (exact for a
//! quadratic up to rounding), and Newton steps solved by Gaussian
//! elimination with partial pivoting.  Nothing of the closed form (`M`, the
//! right-hand side, Cholesky) is reused.

// Wheel and matrix indices are the mathematics here; iterators would hide them.
#![allow(clippy::needless_range_loop)]

use lpvev_rt::allocation::AllocationParams;

/// `J(F_x)` of (7.44).
pub fn cost(
    p: &AllocationParams<f64>,
    f_d: f64,
    m_z: f64,
    c: &[f64; 4],
    w_dag: &[f64; 4],
    fx: &[f64; 4],
) -> f64 {
    let energy: f64 = (0..4).map(|i| w_dag[i] * fx[i] * fx[i]).sum();
    let split: f64 = (0..4)
        .map(|i| p.w_star * (fx[i] - c[i] * f_d).powi(2))
        .sum();
    let total = fx.iter().sum::<f64>() - f_d;
    let yaw = p.ls * (-fx[0] + fx[1] - fx[2] + fx[3]) - m_z;
    0.5 * (energy + split + p.r1 * total * total + p.r2 * yaw * yaw)
}

/// The minimiser of [`cost`] by three finite-difference Newton steps from 0.
pub fn minimise(
    p: &AllocationParams<f64>,
    f_d: f64,
    m_z: f64,
    c: &[f64; 4],
    w_dag: &[f64; 4],
) -> [f64; 4] {
    let j = |x: &[f64; 4]| cost(p, f_d, m_z, c, w_dag, x);
    let h = 10.0;
    let shift = |x: &[f64; 4], k: usize, d: f64| {
        let mut y = *x;
        y[k] += d;
        y
    };
    let mut x = [0.0; 4];
    for _ in 0..3 {
        let mut g = [0.0; 4];
        let mut hess = [[0.0; 4]; 4];
        for k in 0..4 {
            g[k] = (j(&shift(&x, k, h)) - j(&shift(&x, k, -h))) / (2.0 * h);
            for l in 0..4 {
                let pp = j(&shift(&shift(&x, k, h), l, h));
                let pm = j(&shift(&shift(&x, k, h), l, -h));
                let mp = j(&shift(&shift(&x, k, -h), l, h));
                let mm = j(&shift(&shift(&x, k, -h), l, -h));
                hess[k][l] = (pp - pm - mp + mm) / (4.0 * h * h);
            }
        }
        let dx = gauss(hess, g);
        for k in 0..4 {
            x[k] -= dx[k];
        }
    }
    x
}

/// `A x = b` by Gaussian elimination with partial pivoting.
fn gauss(mut a: [[f64; 4]; 4], mut b: [f64; 4]) -> [f64; 4] {
    for col in 0..4 {
        let piv = (col..4)
            .max_by(|&i, &k| a[i][col].abs().total_cmp(&a[k][col].abs()))
            .unwrap_or(col);
        a.swap(col, piv);
        b.swap(col, piv);
        for row in col + 1..4 {
            let f = a[row][col] / a[col][col];
            for k in col..4 {
                a[row][k] -= f * a[col][k];
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 4];
    for row in (0..4).rev() {
        let s: f64 = (row + 1..4).map(|k| a[row][k] * x[k]).sum();
        x[row] = (b[row] - s) / a[row][row];
    }
    x
}

/// The minimiser of [`cost`] on the box `lo ≤ F_x ≤ hi`, by projected
/// gradient descent (gradient by central differences of [`cost`], step
/// `1/L` with `L` a bound on the Hessian's largest eigenvalue from
/// finite differences, accelerated by FISTA momentum, 20 000 iterations):
/// an independent check of `lpvev_rt::allocation::allocate_bounded`.
#[allow(clippy::too_many_arguments)]
pub fn minimise_box(
    p: &AllocationParams<f64>,
    f_d: f64,
    m_z: f64,
    c: &[f64; 4],
    w_dag: &[f64; 4],
    lo: &[f64; 4],
    hi: &[f64; 4],
) -> [f64; 4] {
    let grad = |x: &[f64; 4]| -> [f64; 4] {
        std::array::from_fn(|i| {
            let h = 1e-3 * (1.0 + x[i].abs());
            let (mut a, mut b) = (*x, *x);
            a[i] += h;
            b[i] -= h;
            (cost(p, f_d, m_z, c, w_dag, &a) - cost(p, f_d, m_z, c, w_dag, &b)) / (2.0 * h)
        })
    };
    // Gershgorin bound of the Hessian from finite differences of the gradient
    let g0 = grad(&[0.0; 4]);
    let mut lmax = 0.0f64;
    for i in 0..4 {
        let mut e = [0.0; 4];
        e[i] = 1.0;
        let gi = grad(&e);
        let row: f64 = (0..4).map(|k| (gi[k] - g0[k]).abs()).sum();
        lmax = lmax.max(row);
    }
    let proj = |x: [f64; 4]| -> [f64; 4] { std::array::from_fn(|i| x[i].clamp(lo[i], hi[i])) };
    let mut x = proj([0.0; 4]);
    let mut y = x;
    let mut t = 1.0f64;
    for _ in 0..20_000 {
        let g = grad(&y);
        let xn = proj(std::array::from_fn(|i| y[i] - g[i] / lmax));
        let tn = 0.5 * (1.0 + (1.0 + 4.0 * t * t).sqrt());
        y = std::array::from_fn(|i| xn[i] + (t - 1.0) / tn * (xn[i] - x[i]));
        x = xn;
        t = tn;
    }
    x
}
