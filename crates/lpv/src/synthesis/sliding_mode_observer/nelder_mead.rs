//! Derivative-free minimisation by the Nelder–Mead simplex (Nelder & Mead,
//! Computer Journal 7 (1965) 308–313), the method of MATLAB's `fminsearch`
//! that the book suggests for tuning `λ` (Remark 2.5).
//!
//! Standard coefficients: reflection 1, expansion 2, contraction ½,
//! shrink ½.  The objective may return `+∞` (e.g. an infeasible LMI); such
//! points are simply worse than every finite one.

/// The best point found and its value.
#[derive(Clone, Debug, PartialEq)]
pub struct Minimum {
    /// The minimiser.
    pub x: Vec<f64>,
    /// `f(x)`.
    pub value: f64,
    /// Number of objective evaluations.
    pub evaluations: usize,
}

/// Minimises `f` from `x0` with initial simplex edges `step` along each
/// axis, stopping after `max_evaluations` or when the spread of the simplex
/// values falls below `tol` (absolute, or relative to the best value).
pub fn nelder_mead(
    mut f: impl FnMut(&[f64]) -> f64,
    x0: &[f64],
    step: f64,
    tol: f64,
    max_evaluations: usize,
) -> Minimum {
    let n = x0.len();
    let mut evals = 0usize;
    let mut eval = |x: &[f64], evals: &mut usize| {
        *evals += 1;
        let v = f(x);
        if v.is_nan() {
            f64::INFINITY
        } else {
            v
        }
    };
    let mut simplex: Vec<(Vec<f64>, f64)> = Vec::with_capacity(n + 1);
    let v0 = eval(x0, &mut evals);
    simplex.push((x0.to_vec(), v0));
    for k in 0..n {
        let mut x = x0.to_vec();
        x[k] += step;
        let v = eval(&x, &mut evals);
        simplex.push((x, v));
    }
    let order = |s: &mut Vec<(Vec<f64>, f64)>| s.sort_by(|a, b| a.1.total_cmp(&b.1));
    order(&mut simplex);
    while evals < max_evaluations {
        let best = simplex[0].1;
        let worst = simplex[n].1;
        if worst.is_finite() && (worst - best).abs() <= tol * (1.0 + best.abs()) {
            break;
        }
        let centroid: Vec<f64> = (0..n)
            .map(|k| simplex[..n].iter().map(|(x, _)| x[k]).sum::<f64>() / n as f64)
            .collect();
        let along = |t: f64| -> Vec<f64> {
            (0..n)
                .map(|k| centroid[k] + t * (simplex[n].0[k] - centroid[k]))
                .collect()
        };
        let xr = along(-1.0);
        let vr = eval(&xr, &mut evals);
        if vr < simplex[0].1 {
            let xe = along(-2.0);
            let ve = eval(&xe, &mut evals);
            simplex[n] = if ve < vr { (xe, ve) } else { (xr, vr) };
        } else if vr < simplex[n - 1].1 {
            simplex[n] = (xr, vr);
        } else {
            let (xc, vc) = if vr < simplex[n].1 {
                let xc = along(-0.5);
                let vc = eval(&xc, &mut evals);
                (xc, vc)
            } else {
                let xc = along(0.5);
                let vc = eval(&xc, &mut evals);
                (xc, vc)
            };
            if vc < simplex[n].1.min(vr) {
                simplex[n] = (xc, vc);
            } else {
                let x_best = simplex[0].0.clone();
                for item in simplex.iter_mut().skip(1) {
                    let xs: Vec<f64> = (0..n)
                        .map(|k| x_best[k] + 0.5 * (item.0[k] - x_best[k]))
                        .collect();
                    let vs = eval(&xs, &mut evals);
                    *item = (xs, vs);
                }
            }
        }
        order(&mut simplex);
    }
    let (x, value) = simplex.swap_remove(0);
    Minimum {
        x,
        value,
        evaluations: evals,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_the_rosenbrock_function() {
        // Independent truth: the known minimiser (1, 1) with value 0.
        let rosen = |x: &[f64]| (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2);
        let m = nelder_mead(rosen, &[-1.2, 1.0], 0.5, 1e-14, 2000);
        assert!(
            (m.x[0] - 1.0).abs() < 1e-3 && (m.x[1] - 1.0).abs() < 1e-3,
            "{m:?}"
        );
    }

    #[test]
    fn infinite_values_are_avoided() {
        // A 1-D parabola with an infeasible half-line (the λ search's shape).
        let f = |x: &[f64]| {
            if x[0] > 0.5 {
                f64::INFINITY
            } else {
                (x[0] + 1.0).powi(2)
            }
        };
        let m = nelder_mead(f, &[0.0], 0.25, 1e-12, 200);
        assert!((m.x[0] + 1.0).abs() < 1e-4, "{m:?}");
    }
}
