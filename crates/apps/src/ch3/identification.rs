//! Model identification, chapter 3 Steps 1–3 (cost (3.3), spec §3.3).
//!
//! The nominal bicycle model (3.2) is simulated along a recorded log
//! (measured `vx(t)`, road-wheel angle `δ(t)`, held between samples;
//! `vx` clamped to `≥ 1` m/s; RK4 with four sub-steps per 10 ms sample,
//! stable for the fastest pole ≈ −190 s⁻¹ at 1 m/s) from `x(0) =
//! [β_m(0); ω_m(0)]`, and the cost
//!
//! ```text
//!   J(θ) = Σₖ (|β_s,k − β_m,k| + λ |ω_s,k − ω_m,k|) Δtₖ,    θ = (c_f, c_r, I_z)
//! ```
//!
//! is minimised by Nelder–Mead on `log θ` (positivity for free) from
//! several starts (spec Part D).  `m, l_f, l_r` are known (Table 3.1).

/// A measured log at the sample rate of the data.
#[derive(Clone, Debug, Default)]
pub struct Log {
    /// Time [s].
    pub t: Vec<f64>,
    /// Longitudinal speed [m/s].
    pub vx: Vec<f64>,
    /// Road-wheel angle [rad] (hand-wheel angle / steering ratio).
    pub delta: Vec<f64>,
    /// Measured sideslip `v_y/v_x` [rad].
    pub beta: Vec<f64>,
    /// Measured yaw rate [rad/s].
    pub r: Vec<f64>,
}

/// Known constants of the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KnownConstants {
    /// Mass [kg].
    pub m: f64,
    /// CG → front axle [m].
    pub lf: f64,
    /// CG → rear axle [m].
    pub lr: f64,
}

/// Lowest speed used by the model [m/s] (the model has `1/vx` terms).
pub const V_MIN: f64 = 1.0;

/// The nominal model's `(β, ω)` along the log for `θ = (c_f, c_r, I_z)`.
pub fn simulate(theta: [f64; 3], k: &KnownConstants, log: &Log) -> (Vec<f64>, Vec<f64>) {
    let [cf, cr, iz] = theta;
    let n = log.t.len();
    let mut beta = Vec::with_capacity(n);
    let mut r = Vec::with_capacity(n);
    let (mut x0, mut x1) = match (log.beta.first(), log.r.first()) {
        (Some(&b), Some(&w)) => (b, w),
        _ => return (beta, r),
    };
    let f = |x0: f64, x1: f64, v: f64, d: f64| {
        let kk = k.lr * cr - k.lf * cf;
        (
            -(cf + cr) / (k.m * v) * x0 + (kk / (k.m * v * v) - 1.0) * x1 + cf / (k.m * v) * d,
            kk / iz * x0 - (k.lf * k.lf * cf + k.lr * k.lr * cr) / (iz * v) * x1
                + k.lf * cf / iz * d,
        )
    };
    for i in 0..n {
        beta.push(x0);
        r.push(x1);
        if i + 1 == n {
            break;
        }
        let h = (log.t[i + 1] - log.t[i]) / 4.0;
        let (v, d) = (log.vx[i].max(V_MIN), log.delta[i]);
        for _ in 0..4 {
            let k1 = f(x0, x1, v, d);
            let k2 = f(x0 + 0.5 * h * k1.0, x1 + 0.5 * h * k1.1, v, d);
            let k3 = f(x0 + 0.5 * h * k2.0, x1 + 0.5 * h * k2.1, v, d);
            let k4 = f(x0 + h * k3.0, x1 + h * k3.1, v, d);
            x0 += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            x1 += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        }
    }
    (beta, r)
}

/// The cost (3.3) (rectangle rule on the sample grid).
pub fn cost(theta: [f64; 3], k: &KnownConstants, log: &Log, lambda: f64) -> f64 {
    let (b, r) = simulate(theta, k, log);
    let mut j = 0.0;
    for i in 0..log.t.len().saturating_sub(1) {
        let dt = log.t[i + 1] - log.t[i];
        j += ((b[i] - log.beta[i]).abs() + lambda * (r[i] - log.r[i]).abs()) * dt;
    }
    if j.is_finite() {
        j
    } else {
        f64::INFINITY
    }
}

/// Nelder–Mead minimisation of `f` over ℝ³ (standard coefficients 1, 2,
/// ½, ½) from `x0` with initial simplex steps `step`; stops after `iters`
/// iterations or when the simplex' cost spread is below `tol` (relative).
/// Returns the best point, its value and the number of evaluations.
pub fn nelder_mead(
    f: impl Fn([f64; 3]) -> f64,
    x0: [f64; 3],
    step: f64,
    iters: usize,
    tol: f64,
) -> ([f64; 3], f64, usize) {
    let mut evals = 0;
    let mut eval = |x: [f64; 3]| {
        evals += 1;
        f(x)
    };
    let mut s: Vec<([f64; 3], f64)> = Vec::with_capacity(4);
    s.push((x0, eval(x0)));
    for d in 0..3 {
        let mut x = x0;
        x[d] += step;
        s.push((x, eval(x)));
    }
    let comb = |a: &[f64; 3], b: &[f64; 3], t: f64| -> [f64; 3] {
        [
            a[0] + t * (b[0] - a[0]),
            a[1] + t * (b[1] - a[1]),
            a[2] + t * (b[2] - a[2]),
        ]
    };
    for _ in 0..iters {
        s.sort_by(|a, b| a.1.total_cmp(&b.1));
        if (s[3].1 - s[0].1).abs() <= tol * s[0].1.abs().max(1e-300) {
            break;
        }
        let mut c = [0.0; 3];
        for p in &s[..3] {
            for (cd, pd) in c.iter_mut().zip(p.0) {
                *cd += pd / 3.0;
            }
        }
        let worst = s[3].0;
        let xr = comb(&c, &worst, -1.0);
        let fr = eval(xr);
        if fr < s[0].1 {
            let xe = comb(&c, &worst, -2.0);
            let fe = eval(xe);
            s[3] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < s[2].1 {
            s[3] = (xr, fr);
        } else {
            let (xc, fc) = if fr < s[3].1 {
                let x = comb(&c, &xr, 0.5);
                (x, eval(x))
            } else {
                let x = comb(&c, &worst, 0.5);
                (x, eval(x))
            };
            if fc < s[3].1.min(fr) {
                s[3] = (xc, fc);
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
    /// Cost (3.3) at the optimum.
    pub cost: f64,
    /// Cost evaluations over all starts.
    pub evaluations: usize,
}

/// Minimises (3.3) from each start `(c_f, c_r, I_z)` (Nelder–Mead on
/// `log θ`, restarted once from its own optimum) and keeps the best.
pub fn identify(k: &KnownConstants, log: &Log, lambda: f64, starts: &[[f64; 3]]) -> Identified {
    let f = |y: [f64; 3]| cost([y[0].exp(), y[1].exp(), y[2].exp()], k, log, lambda);
    let mut best: Option<Identified> = None;
    let mut evaluations = 0;
    for s0 in starts {
        let y0 = [s0[0].ln(), s0[1].ln(), s0[2].ln()];
        let (y1, _, e1) = nelder_mead(f, y0, 0.3, 400, 1e-10);
        let (y, j, e2) = nelder_mead(f, y1, 0.05, 400, 1e-12);
        evaluations += e1 + e2;
        if best.as_ref().is_none_or(|b| j < b.cost) {
            best = Some(Identified {
                cf: y[0].exp(),
                cr: y[1].exp(),
                iz: y[2].exp(),
                cost: j,
                evaluations: 0,
            });
        }
    }
    let mut b = best.unwrap_or(Identified {
        cf: f64::NAN,
        cr: f64::NAN,
        iz: f64::NAN,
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
            0.5,
            2000,
            1e-16,
        );
        assert!(fx < 1e-10 && (x[0] - 1.0).abs() < 1e-4 && (x[2] - 2.0).abs() < 1e-4);
    }

    #[test]
    fn identification_recovers_the_parameters_of_its_own_model() {
        // Data generated by the model itself (exact recovery expected).
        let k = KnownConstants {
            m: 880.0,
            lf: 1.082,
            lr: 0.808,
        };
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
        let id = identify(&k, &log, 1.0, &[[40_000.0, 40_000.0, 1500.0]]);
        for (got, want) in [(id.cf, truth[0]), (id.cr, truth[1]), (id.iz, truth[2])] {
            assert!((got / want - 1.0).abs() < 1e-3, "{got} vs {want}");
        }
    }
}
