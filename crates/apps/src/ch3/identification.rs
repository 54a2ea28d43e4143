//! Model identification, chapter 3 Steps 1–3 (cost (3.3), docs/theory/ch3.md#identification).
//!
//! The nominal bicycle model (3.2) is simulated along a recorded log
//! (measured `vx(t)`, road-wheel angle `δ(t)`, linearly interpolated
//! between samples;
//! `vx` clamped to `≥ 1` m/s; RK4 with [`SUBSTEPS`] sub-steps per 10 ms sample,
//! stable for the fastest pole ≈ −190 s⁻¹ at 1 m/s) from `x(0) =
//! [β_m(0); ω_m(0)]`, and the cost
//!
//! ```text
//!   J(θ) = Σₖ (|β_s,k − β_m,k| + λ |ω_s,k − ω_m,k|) Δtₖ,    θ = (c_f, c_r, I_z)
//! ```
//!
//! is minimised by Nelder–Mead on `log θ` (positivity for free) from
//! several starts (docs/theory/ch3.md#defaults).  `m, l_f, l_r` are known (Table 3.1).
//!
//! # Additions to the book's method (all optional; `KnownConstants::book`
//! and `Measurement::direct` give exactly the book's model and cost)
//!
//! The book identifies on a real vehicle and only states the model (3.2)
//! and the cost (3.3).  On the simulator, whose tyres and sensors are known
//! physical parameters, the plain method leaves a bias that is a property of
//! the model structure and of the measurement path, not of the estimator
//! (cost at the reference values above the optimum).  Each of the following
//! known effects can be put into the *simulated model output* without
//! changing the parameter vector or the cost's outputs (β and ω, as in
//! (3.3)):
//!
//! * **Tyre relaxation** (`sigma_f`, `sigma_r` `[m]`): the axle force acts on
//!   the lagged slip `σ α̇' + v α' = v α` (the simulator's transient slip,
//!   time constant σ/v ≈ 30–75 ms at 4–10 m/s), two extra model states.
//! * **Pneumatic trail** (`trail_f`, `trail_r` `[m]`): the aligning moment
//!   `−t_p F_y` of each axle enters the yaw equation, i.e. the moment arms
//!   are `l_f − t_p,f` and `l_r + t_p,r` (brush model: `t_p = a/3` at small
//!   slip).
//! * **GPS sideslip path** ([`Measurement`]): β is measured at 10 Hz,
//!   held, with a latency; the model's β is compared at the measurement's
//!   own sampling instant minus the latency (otherwise the mean 50 ms hold
//!   delay plus the latency read as yaw inertia).
//! * **Gyro bias**: optionally a constant additive bias `b` of the measured
//!   yaw rate is a fourth parameter (`ω_m − b` is compared with the model).

/// A measured log at the sample rate of the data.
#[derive(Clone, Debug, Default)]
pub struct Log {
    /// Time `[s]`.
    pub t: Vec<f64>,
    /// Longitudinal speed [m/s].
    pub vx: Vec<f64>,
    /// Road-wheel angle `[rad]` (hand-wheel angle / steering ratio).
    pub delta: Vec<f64>,
    /// Measured sideslip `v_y/v_x` `[rad]`.
    pub beta: Vec<f64>,
    /// Measured yaw rate [rad/s].
    pub r: Vec<f64>,
}

/// Known constants of the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KnownConstants {
    /// Mass `[kg]`.
    pub m: f64,
    /// CG → front axle `[m]`.
    pub lf: f64,
    /// CG → rear axle `[m]`.
    pub lr: f64,
    /// Front pneumatic trail `[m]` (0 in the book's model).
    pub trail_f: f64,
    /// Rear pneumatic trail `[m]` (0 in the book's model).
    pub trail_r: f64,
    /// Front lateral relaxation length `[m]` (0: no tyre lag, the book's model).
    pub sigma_f: f64,
    /// Rear lateral relaxation length `[m]` (0: no tyre lag, the book's model).
    pub sigma_r: f64,
}

impl KnownConstants {
    /// The book's model (3.2): no trail, no tyre lag.
    pub fn book(m: f64, lf: f64, lr: f64) -> Self {
        Self {
            m,
            lf,
            lr,
            trail_f: 0.0,
            trail_r: 0.0,
            sigma_f: 0.0,
            sigma_r: 0.0,
        }
    }
}

/// How the sideslip in the log was measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement {
    /// Latency of the β measurement `[s]`.
    pub beta_latency: f64,
    /// β is sampled and held (a new value whenever it changes); it is then
    /// compared with the model at the instant of its sample.
    pub beta_held: bool,
    /// Estimate a constant gyro bias as a fourth parameter.
    pub gyro_bias: bool,
}

impl Measurement {
    /// The book's cost: samples compared as logged, no bias.
    pub fn direct() -> Self {
        Self {
            beta_latency: 0.0,
            beta_held: false,
            gyro_bias: false,
        }
    }
}

/// RK4 sub-steps per sample (5 ms at 100 Hz: `|hλ| ≤ 0.95` for the fastest
/// pole ≈ −190 s⁻¹ at 1 m/s, inside RK4's stability interval 2.78).
pub const SUBSTEPS: usize = 2;

/// Lowest speed used by the model [m/s] (the model has `1/vx` terms).
pub const V_MIN: f64 = 1.0;

/// The model's `(β, ω)` along the log for `θ = (c_f, c_r, I_z)`, from
/// `x(0) = [β_m(0); ω_m(0) − r0_offset]` (tyre-lag states start at the
/// kinematic slip).
pub fn simulate_from(
    theta: [f64; 3],
    k: &KnownConstants,
    log: &Log,
    r0_offset: f64,
) -> (Vec<f64>, Vec<f64>) {
    let [cf, cr, iz] = theta;
    let n = log.t.len();
    let mut beta = Vec::with_capacity(n);
    let mut r = Vec::with_capacity(n);
    let (b0, w0) = match (log.beta.first(), log.r.first()) {
        (Some(&b), Some(&w)) => (b, w - r0_offset),
        _ => return (beta, r),
    };
    let (af, ar) = (k.lf - k.trail_f, k.lr + k.trail_r);
    let lag_f = k.sigma_f > 0.0;
    let lag_r = k.sigma_r > 0.0;
    // x = [β, r, α_f', α_r'].
    let f = |x: [f64; 4], v: f64, d: f64| -> [f64; 4] {
        let alf = d - x[0] - k.lf * x[1] / v;
        let alr = -x[0] + k.lr * x[1] / v;
        let (ef, er) = (
            if lag_f { x[2] } else { alf },
            if lag_r { x[3] } else { alr },
        );
        let (fyf, fyr) = (cf * ef, cr * er);
        [
            (fyf + fyr) / (k.m * v) - x[1],
            (af * fyf - ar * fyr) / iz,
            if lag_f {
                v / k.sigma_f * (alf - x[2])
            } else {
                0.0
            },
            if lag_r {
                v / k.sigma_r * (alr - x[3])
            } else {
                0.0
            },
        ]
    };
    let v0 = log.vx.first().map_or(V_MIN, |v| v.max(V_MIN));
    let d0 = log.delta.first().copied().unwrap_or(0.0);
    let mut x = [b0, w0, d0 - b0 - k.lf * w0 / v0, -b0 + k.lr * w0 / v0];
    let add = |x: [f64; 4], s: f64, dx: [f64; 4]| {
        [
            x[0] + s * dx[0],
            x[1] + s * dx[1],
            x[2] + s * dx[2],
            x[3] + s * dx[3],
        ]
    };
    for i in 0..n {
        beta.push(x[0]);
        r.push(x[1]);
        if i + 1 == n {
            break;
        }
        let h = (log.t[i + 1] - log.t[i]) / SUBSTEPS as f64;
        // Inputs linearly interpolated between samples (first-order hold):
        // holding them would delay δ by half a sample (5 ms), which the
        // fit reads as a smaller yaw inertia.
        let (v0, v1) = (log.vx[i].max(V_MIN), log.vx[i + 1].max(V_MIN));
        let (d0, d1) = (log.delta[i], log.delta[i + 1]);
        let u = |s: f64| (v0 + s * (v1 - v0), d0 + s * (d1 - d0));
        let ds = 1.0 / SUBSTEPS as f64;
        for q in 0..SUBSTEPS {
            let s0 = q as f64 * ds;
            let (va, da) = u(s0);
            let (vm, dm) = u(s0 + 0.5 * ds);
            let (vb, db) = u(s0 + ds);
            let k1 = f(x, va, da);
            let k2 = f(add(x, 0.5 * h, k1), vm, dm);
            let k3 = f(add(x, 0.5 * h, k2), vm, dm);
            let k4 = f(add(x, h, k3), vb, db);
            for j in 0..4 {
                x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
    }
    (beta, r)
}

/// The model's `(β, ω)` along the log from `x(0) = [β_m(0); ω_m(0)]`.
pub fn simulate(theta: [f64; 3], k: &KnownConstants, log: &Log) -> (Vec<f64>, Vec<f64>) {
    simulate_from(theta, k, log, 0.0)
}

/// For each sample, the time at which the model's β is compared with the
/// measured one (see [`Measurement`]).
pub fn beta_instants(log: &Log, meas: &Measurement) -> Vec<f64> {
    let mut last = log.t.first().copied().unwrap_or(0.0);
    (0..log.t.len())
        .map(|i| {
            if !meas.beta_held || i == 0 || log.beta[i] != log.beta[i - 1] {
                last = log.t[i];
            }
            last - meas.beta_latency
        })
        .collect()
}

fn interp(t: &[f64], y: &[f64], tau: f64) -> f64 {
    match t.first() {
        None => f64::NAN,
        Some(&t0) if tau <= t0 => y[0],
        _ => {
            let j = t.partition_point(|&s| s <= tau).min(t.len() - 1).max(1);
            let (ta, tb) = (t[j - 1], t[j]);
            let w = if tb > ta {
                ((tau - ta) / (tb - ta)).clamp(0.0, 1.0)
            } else {
                1.0
            };
            y[j - 1] + w * (y[j] - y[j - 1])
        }
    }
}

/// The cost (3.3) (rectangle rule on the sample grid) with the measurement
/// path `meas` and gyro bias `bias` (book: [`Measurement::direct`], 0).
pub fn cost_with(
    theta: [f64; 3],
    bias: f64,
    k: &KnownConstants,
    log: &Log,
    lambda: f64,
    meas: &Measurement,
    instants: &[f64],
) -> f64 {
    let (b, r) = simulate_from(theta, k, log, bias);
    let mut j = 0.0;
    let aligned = meas.beta_held || meas.beta_latency != 0.0;
    for i in 0..log.t.len().saturating_sub(1) {
        let dt = log.t[i + 1] - log.t[i];
        let bm = if aligned {
            interp(&log.t, &b, instants[i])
        } else {
            b[i]
        };
        j += ((bm - log.beta[i]).abs() + lambda * (r[i] - (log.r[i] - bias)).abs()) * dt;
    }
    if j.is_finite() {
        j
    } else {
        f64::INFINITY
    }
}

/// The book's cost (3.3) (rectangle rule on the sample grid).
pub fn cost(theta: [f64; 3], k: &KnownConstants, log: &Log, lambda: f64) -> f64 {
    cost_with(theta, 0.0, k, log, lambda, &Measurement::direct(), &[])
}

/// Nelder–Mead minimisation of `f` over ℝᴺ (standard coefficients 1, 2,
/// ½, ½) from `x0` with initial simplex steps `step`; stops after `iters`
/// iterations or when the simplex' cost spread is below `tol` (relative).
/// Returns the best point, its value and the number of evaluations.
pub fn nelder_mead<const N: usize>(
    f: impl Fn([f64; N]) -> f64,
    x0: [f64; N],
    step: [f64; N],
    iters: usize,
    tol: f64,
) -> ([f64; N], f64, usize) {
    let mut evals = 0;
    let mut eval = |x: [f64; N]| {
        evals += 1;
        f(x)
    };
    let mut s: Vec<([f64; N], f64)> = Vec::with_capacity(N + 1);
    s.push((x0, eval(x0)));
    for d in 0..N {
        let mut x = x0;
        x[d] += step[d];
        s.push((x, eval(x)));
    }
    let comb = |a: &[f64; N], b: &[f64; N], t: f64| -> [f64; N] {
        std::array::from_fn(|i| a[i] + t * (b[i] - a[i]))
    };
    for _ in 0..iters {
        s.sort_by(|a, b| a.1.total_cmp(&b.1));
        if (s[N].1 - s[0].1).abs() <= tol * s[0].1.abs().max(1e-300) {
            break;
        }
        let mut c = [0.0; N];
        for p in &s[..N] {
            for (cd, pd) in c.iter_mut().zip(p.0) {
                *cd += pd / N as f64;
            }
        }
        let worst = s[N].0;
        let xr = comb(&c, &worst, -1.0);
        let fr = eval(xr);
        if fr < s[0].1 {
            let xe = comb(&c, &worst, -2.0);
            let fe = eval(xe);
            s[N] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < s[N - 1].1 {
            s[N] = (xr, fr);
        } else {
            let (xc, fc) = if fr < s[N].1 {
                let x = comb(&c, &xr, 0.5);
                (x, eval(x))
            } else {
                let x = comb(&c, &worst, 0.5);
                (x, eval(x))
            };
            if fc < s[N].1.min(fr) {
                s[N] = (xc, fc);
            } else {
                let best = s[0].0;
                for p in s.iter_mut().skip(1) {
                    let x = comb(&best, &p.0, 0.5);
                    *p = (x, eval(x));
                }
            }
        }
    }
    s.sort_by(|a, b| a.1.total_cmp(&b.1));
    (s[0].0, s[0].1, evals)
}

/// The identified parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Identified {
    /// Front axle stiffness [N/rad].
    pub cf: f64,
    /// Rear axle stiffness [N/rad].
    pub cr: f64,
    /// Yaw inertia [kg·m²].
    pub iz: f64,
    /// Gyro bias [rad/s] (0 unless estimated).
    pub gyro_bias: f64,
    /// Cost (3.3) at the optimum.
    pub cost: f64,
    /// Cost evaluations over all starts.
    pub evaluations: usize,
}

/// Minimises (3.3) from each start `(c_f, c_r, I_z)` (Nelder–Mead on
/// `log θ` (and `b` in mrad/s when estimated), restarted once from its own
/// optimum) and keeps the best.
pub fn identify(
    k: &KnownConstants,
    log: &Log,
    lambda: f64,
    starts: &[[f64; 3]],
    meas: &Measurement,
) -> Identified {
    let inst = beta_instants(log, meas);
    let f = |y: [f64; 4]| {
        let b = if meas.gyro_bias { 1e-3 * y[3] } else { 0.0 };
        cost_with(
            [y[0].exp(), y[1].exp(), y[2].exp()],
            b,
            k,
            log,
            lambda,
            meas,
            &inst,
        )
    };
    let mut best: Option<Identified> = None;
    let mut evaluations = 0;
    for s0 in starts {
        let y0 = [s0[0].ln(), s0[1].ln(), s0[2].ln(), 0.0];
        let (y, j) = if meas.gyro_bias {
            let (y1, _, e1) = nelder_mead(f, y0, [0.3, 0.3, 0.3, 1.0], 600, 1e-10);
            let (y, j, e2) = nelder_mead(f, y1, [0.05, 0.05, 0.05, 0.3], 600, 1e-12);
            evaluations += e1 + e2;
            (y, j)
        } else {
            let g = |y: [f64; 3]| f([y[0], y[1], y[2], 0.0]);
            let y3 = [y0[0], y0[1], y0[2]];
            let (y1, _, e1) = nelder_mead(g, y3, [0.3; 3], 400, 1e-10);
            let (y, j, e2) = nelder_mead(g, y1, [0.05; 3], 400, 1e-12);
            evaluations += e1 + e2;
            ([y[0], y[1], y[2], 0.0], j)
        };
        if best.as_ref().is_none_or(|b| j < b.cost) {
            best = Some(Identified {
                cf: y[0].exp(),
                cr: y[1].exp(),
                iz: y[2].exp(),
                gyro_bias: 1e-3 * y[3],
                cost: j,
                evaluations: 0,
            });
        }
    }
    let mut b = best.unwrap_or(Identified {
        cf: f64::NAN,
        cr: f64::NAN,
        iz: f64::NAN,
        gyro_bias: f64::NAN,
        cost: f64::INFINITY,
        evaluations: 0,
    });
    b.evaluations = evaluations;
    b
}

/// `fit = 1 − ‖y − ŷ‖₂ / ‖y − mean(y)‖₂` (1 = perfect, 0 = no better than the mean).
pub fn fit(measured: &[f64], model: &[f64]) -> f64 {
    let n = measured.len().max(1) as f64;
    let mean = measured.iter().sum::<f64>() / n;
    let e: f64 = measured
        .iter()
        .zip(model)
        .map(|(a, b)| (a - b).powi(2))
        .sum();
    let d: f64 = measured.iter().map(|a| (a - mean).powi(2)).sum();
    1.0 - (e / d.max(1e-300)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nelder_mead_finds_the_minimum_of_a_shifted_quadratic() {
        let (x, fx, _) = nelder_mead(
            |x| (x[0] - 1.0).powi(2) + 2.0 * (x[1] + 0.5).powi(2) + 3.0 * (x[2] - 2.0).powi(2),
            [0.0; 3],
            [0.5; 3],
            2000,
            1e-16,
        );
        assert!(fx < 1e-10 && (x[0] - 1.0).abs() < 1e-4 && (x[2] - 2.0).abs() < 1e-4);
    }

    #[test]
    fn identification_recovers_the_parameters_of_its_own_model() {
        // Data generated by the model itself (exact recovery expected).
        let k = KnownConstants::book(880.0, 1.082, 0.808);
        let n = 3000;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
        let vx: Vec<f64> = t.iter().map(|t| 6.0 + 3.0 * (0.1 * t).sin()).collect();
        let delta: Vec<f64> = t
            .iter()
            .map(|t| 0.02 * (1.3 * t).sin() + 0.01 * (3.1 * t).sin())
            .collect();
        let mut log = Log {
            t,
            vx,
            delta,
            beta: vec![0.0; n],
            r: vec![0.0; n],
        };
        let truth = [60_000.0, 75_000.0, 800.0];
        let (b, r) = simulate(truth, &k, &log);
        log.beta = b;
        log.r = r;
        let id = identify(
            &k,
            &log,
            1.0,
            &[[40_000.0, 40_000.0, 1500.0]],
            &Measurement::direct(),
        );
        for (got, want) in [(id.cf, truth[0]), (id.cr, truth[1]), (id.iz, truth[2])] {
            assert!((got / want - 1.0).abs() < 1e-3, "{got} vs {want}");
        }
    }
}
