//! The model (3.2) discretised exactly on the log's own sample grid
//! (docs/theory/ch3.md#output-error): per interval `[t_k, t_{k+1})` the
//! road-wheel angle and the speed are held at row `k`, and the state is
//! advanced by `x_{k+1} = Φ_k x_k + Γ_k δ_k`, `Φ_k = e^{A(v_k) h_k}`,
//! `Γ_k = ∫₀^{h_k} e^{A(v_k) s} ds B(v_k)` (`lpvev_rt::output_feedback::zoh`).
//!
//! States `x = [β, r]` (the book's model), or `x = [β, r, α_f', α_r']`
//! with a tyre relaxation length `σ`: the axle forces act on the lagged
//! slips `σ α̇' + v α' = v α`.  Outputs: the yaw rate `r`, the lateral
//! acceleration `a_y = (F_yf + F_yr)/m = C(v) x + D(v) δ` and the sideslip
//! `β` (the first state).

use lpvev_rt::output_feedback::zoh;

/// The physical parameters of one model evaluation (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Physical {
    /// Mass `[kg]`.
    pub m: f64,
    /// CG to front axle `[m]`.
    pub lf: f64,
    /// CG to rear axle `[m]`.
    pub lr: f64,
    /// Front axle cornering stiffness [N/rad].
    pub cf: f64,
    /// Rear axle cornering stiffness [N/rad].
    pub cr: f64,
    /// Yaw inertia [kg·m²].
    pub iz: f64,
    /// Tyre relaxation length `[m]` (0: none, the book's model).
    pub sigma: f64,
}

/// `(A, B, C_ay, D_ay)` of the two-state model at speed `v`.
fn matrices2(p: &Physical, v: f64) -> ([[f64; 2]; 2], [f64; 2], [f64; 2], f64) {
    let (m, lf, lr, cf, cr, iz) = (p.m, p.lf, p.lr, p.cf, p.cr, p.iz);
    let a = [
        [
            -(cf + cr) / (m * v),
            (cr * lr - cf * lf) / (m * v * v) - 1.0,
        ],
        [
            (cr * lr - cf * lf) / iz,
            -(cf * lf * lf + cr * lr * lr) / (iz * v),
        ],
    ];
    let b = [cf / (m * v), cf * lf / iz];
    let c = [-(cf + cr) / m, (cr * lr - cf * lf) / (m * v)];
    (a, b, c, cf / m)
}

/// `(A, B, C_ay, D_ay)` of the four-state model with tyre lag at speed `v`.
fn matrices4(p: &Physical, v: f64) -> ([[f64; 4]; 4], [f64; 4], [f64; 4], f64) {
    let (m, lf, lr, cf, cr, iz, s) = (p.m, p.lf, p.lr, p.cf, p.cr, p.iz, p.sigma);
    let k = v / s;
    let a = [
        [0.0, -1.0, cf / (m * v), cr / (m * v)],
        [0.0, 0.0, lf * cf / iz, -lr * cr / iz],
        [-k, -lf / s, -k, 0.0],
        [-k, lr / s, 0.0, -k],
    ];
    (a, [0.0, 0.0, k, 0.0], [0.0, 0.0, cf / m, cr / m], 0.0)
}

/// The output responses of [`responses`] on one segment, each
/// `rows × cols` row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Responses {
    /// The yaw rate [rad/s].
    pub r: Vec<f64>,
    /// The lateral acceleration [m/s²].
    pub ay: Vec<f64>,
    /// The sideslip `[rad]`.
    pub beta: Vec<f64>,
    /// Columns per row.
    pub cols: usize,
}

/// The responses of the model on one segment of rows `rows` (a range of
/// row indices), as columns: column 0 is the response to the measured
/// input `delta` from `x = 0`; columns `1..=N` the free responses from
/// `x = e_j`; with `unit_input`, a last column is the response to the
/// constant input `−1` (a steering offset) from `x = 0`.  `None` when the
/// model is not finite.
pub fn responses(
    p: &Physical,
    t: &[f64],
    vx: &[f64],
    delta: &[f64],
    rows: std::ops::Range<usize>,
    unit_input: bool,
) -> Option<Responses> {
    if p.sigma > 0.0 {
        run::<4>(t, vx, delta, rows, unit_input, |v| matrices4(p, v))
    } else {
        run::<2>(t, vx, delta, rows, unit_input, |v| matrices2(p, v))
    }
}

/// The number of model states.
pub fn states(p: &Physical) -> usize {
    if p.sigma > 0.0 {
        4
    } else {
        2
    }
}

type Mats<const N: usize> = ([[f64; N]; N], [f64; N], [f64; N], f64);

fn run<const N: usize>(
    t: &[f64],
    vx: &[f64],
    delta: &[f64],
    rows: std::ops::Range<usize>,
    unit_input: bool,
    mats: impl Fn(f64) -> Mats<N>,
) -> Option<Responses> {
    let cols = 1 + N + usize::from(unit_input);
    let len = rows.len();
    let mut r = Vec::with_capacity(len * cols);
    let mut ay = Vec::with_capacity(len * cols);
    let mut beta = Vec::with_capacity(len * cols);
    // x[j][c]: state j of column c.
    let mut x = vec![[0.0; N]; cols];
    for (j, xc) in x.iter_mut().enumerate().skip(1).take(N) {
        xc[j - 1] = 1.0;
    }
    let input = |c: usize, k: usize| -> f64 {
        if c == 0 {
            delta[k]
        } else if c > N {
            -1.0
        } else {
            0.0
        }
    };
    for k in rows.clone() {
        let (a, b, c, d) = mats(vx[k]);
        for (col, xc) in x.iter().enumerate() {
            r.push(xc[1]);
            beta.push(xc[0]);
            let mut y = d * input(col, k);
            for j in 0..N {
                y += c[j] * xc[j];
            }
            ay.push(y);
        }
        if k + 1 == rows.end {
            break;
        }
        let h = t[k + 1] - t[k];
        let (phi, psi) = zoh(&a, h);
        let mut gamma = [0.0; N];
        for i in 0..N {
            for j in 0..N {
                gamma[i] += psi[i][j] * b[j];
            }
        }
        for (col, xc) in x.iter_mut().enumerate() {
            let u = input(col, k);
            let mut nx = [0.0; N];
            for i in 0..N {
                let mut s = gamma[i] * u;
                for j in 0..N {
                    s += phi[i][j] * xc[j];
                }
                nx[i] = s;
            }
            *xc = nx;
        }
        if !x.iter().flatten().all(|v| v.is_finite()) {
            return None;
        }
    }
    Some(Responses { r, ay, beta, cols })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn car() -> Physical {
        Physical {
            m: 880.0,
            lf: 1.082,
            lr: 0.808,
            cf: 55_400.0,
            cr: 80_000.0,
            iz: 769.0,
            sigma: 0.0,
        }
    }

    #[test]
    fn constant_steer_reaches_the_analytic_steady_state() {
        // Independent truth: the steady-state yaw rate of the linear
        // single-track model, r = v δ / (L (1 + K v²)),
        // K = m (l_r C_r − l_f C_f) / (L² C_f C_r), a_y = v r, and
        // β = r (l_r / v − m v l_f / (L C_r)) (rear slip from the rear force).
        for sigma in [0.0, 0.3] {
            let p = Physical { sigma, ..car() };
            let n = 1500;
            let t: Vec<f64> = (0..n).map(|k| 0.01 * k as f64).collect();
            let v = 8.0;
            let (vx, delta) = (vec![v; n], vec![0.01; n]);
            let Responses { r, ay, beta, cols } =
                responses(&p, &t, &vx, &delta, 0..n, false).unwrap();
            let l = p.lf + p.lr;
            let k = p.m * (p.lr * p.cr - p.lf * p.cf) / (l * l * p.cf * p.cr);
            let r_ss = v * 0.01 / (l * (1.0 + k * v * v));
            let last = (n - 1) * cols;
            assert!((r[last] / r_ss - 1.0).abs() < 1e-9, "{} vs {r_ss}", r[last]);
            assert!((ay[last] / (v * r_ss) - 1.0).abs() < 1e-9);
            let beta_ss = r_ss * (p.lr / v - p.m * v * p.lf / (l * p.cr));
            assert!(
                (beta[last] / beta_ss - 1.0).abs() < 1e-9,
                "{} vs {beta_ss}",
                beta[last]
            );
        }
    }

    #[test]
    fn the_exact_step_matches_a_fine_rk4_integration_with_varying_speed() {
        // Independent truth: RK4 with 200 sub-steps per interval of the
        // continuous model with δ and v held over each interval.
        let p = car();
        let n = 300;
        let t: Vec<f64> = (0..n)
            .map(|k| 0.013 * k as f64 + 1e-3 * (k % 3) as f64)
            .collect();
        let vx: Vec<f64> = (0..n)
            .map(|k| 5.0 + 3.0 * (0.02 * k as f64).sin())
            .collect();
        let delta: Vec<f64> = (0..n).map(|k| 0.02 * (0.1 * k as f64).sin()).collect();
        let Responses { r, ay, cols, .. } = responses(&p, &t, &vx, &delta, 0..n, false).unwrap();
        let mut x = [0.0f64; 2];
        for k in 0..n {
            let (a, b, c, d) = matrices2(&p, vx[k]);
            assert!((r[k * cols] - x[1]).abs() < 1e-10);
            assert!((ay[k * cols] - (c[0] * x[0] + c[1] * x[1] + d * delta[k])).abs() < 1e-8);
            if k + 1 == n {
                break;
            }
            let f = |x: [f64; 2]| {
                [
                    a[0][0] * x[0] + a[0][1] * x[1] + b[0] * delta[k],
                    a[1][0] * x[0] + a[1][1] * x[1] + b[1] * delta[k],
                ]
            };
            let h = (t[k + 1] - t[k]) / 200.0;
            for _ in 0..200 {
                let k1 = f(x);
                let k2 = f([x[0] + 0.5 * h * k1[0], x[1] + 0.5 * h * k1[1]]);
                let k3 = f([x[0] + 0.5 * h * k2[0], x[1] + 0.5 * h * k2[1]]);
                let k4 = f([x[0] + h * k3[0], x[1] + h * k3[1]]);
                for j in 0..2 {
                    x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
                }
            }
        }
    }
}
