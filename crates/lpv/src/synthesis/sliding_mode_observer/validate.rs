//! Input checks of the sliding-mode recipe: the problem data and options,
//! the single `Δ` of (2.7), and measured weights.

use super::*;

pub(super) fn validate(problem: &SmoProblem, options: &SmoOptions) -> Result<(), LpvError> {
    let v = problem.sys.vertices();
    let (nx, ..) = problem.sys.dims();
    // A vertex-dependent output map needs exact weights: with `α ≠ α̂` the
    // innovation carries `(C(α) − C(α̂)) x`, which neither the LMI nor the
    // switching terms bound (docs/theory/ch2.md#measurements).
    let exact = problem
        .weight_error
        .as_ref()
        .is_none_or(|w| w.delta3().iter().all(|&d| d == 0.0));
    for (i, vi) in v.iter().enumerate() {
        for (field, got, want, may_vary) in [
            ("C", &vi.c, &v[0].c, exact),
            ("D (vertex field d)", &vi.d, &v[0].d, exact),
            ("D (vertex field f)", &vi.f, &v[0].f, false),
        ] {
            if !may_vary && (got - want).norm_max() != 0.0 {
                return Err(LpvError::Shape {
                    vertex: i + 1,
                    field,
                    rows: got.nrows(),
                    cols: got.ncols(),
                    expected:
                        "the same matrix at every vertex (chapter 2 assumes constant C, D; a \
                               vertex-dependent C or known-input feedthrough needs exact weights)"
                            .into(),
                });
            }
        }
    }
    crate::polytope::check_matrix(0, "G", &problem.g, problem.g.nrows(), nx)?;
    if problem.g.nrows() == 0 {
        return Err(LpvError::Shape {
            vertex: 0,
            field: "G",
            rows: 0,
            cols: problem.g.ncols(),
            expected: format!("nz×{nx} with nz ≥ 1"),
        });
    }
    let positive = |field: &'static str, value: f64, ok: bool| {
        if ok && value.is_finite() {
            Ok(())
        } else {
            Err(LpvError::Parameter {
                field,
                value,
                reason: "must be finite and in range",
            })
        }
    };
    positive("delta1", problem.delta1, problem.delta1 >= 0.0)?;
    positive("psi3_min", options.psi3_min, options.psi3_min > 0.0)?;
    positive("psi5_min", options.psi5_min, options.psi5_min > 0.0)?;
    positive("decay_rate", options.decay_rate, options.decay_rate >= 0.0)?;
    if let Some(p4) = options.psi4 {
        positive("psi4", p4, p4 > 0.0)?;
    }
    match &options.lambda {
        LambdaSearch::Fixed(l) => positive("lambda", *l, *l > 0.0)?,
        LambdaSearch::GridThenNelderMead { grid, .. } => {
            if grid.is_empty() {
                return Err(LpvError::Count {
                    what: "λ grid",
                    got: 0,
                    expected: 1,
                });
            }
            for &l in grid {
                positive("lambda grid", l, l > 0.0)?;
            }
        }
    }
    Ok(())
}

/// The common `Δ` of (2.7) needs, per input column, every `B₁ᵢ` column in
/// one closed orthant, and equal `δ₃ᵢ` (docs/theory/ch2.md#uncertain-weights caveat 2).
pub(super) fn check_common_delta(sys: &PolytopicSystem, delta3: &[f64]) -> Result<(), LpvError> {
    if delta3.iter().all(|&d| d == 0.0) {
        return Ok(());
    }
    if delta3
        .iter()
        .any(|&d| (d - delta3[0]).abs() > 1e-12 * (1.0 + d.abs()))
    {
        return Err(LpvError::Unsupported {
            what: RECIPE,
            reason: "the common Δ of (2.7) needs equal δ₃ᵢ at every vertex",
        });
    }
    let v = sys.vertices();
    let b0 = &v[0].b;
    for col in 0..b0.ncols() {
        for row in 0..b0.nrows() {
            let signs: Vec<f64> = v
                .iter()
                .map(|x| x.b[(row, col)])
                .filter(|&x| x != 0.0)
                .collect();
            if signs
                .iter()
                .any(|&x| x.signum() != signs.first().map_or(1.0, |s| s.signum()))
            {
                return Err(LpvError::Unsupported {
                    what: RECIPE,
                    reason: "the common Δ of (2.7) needs every B₁ᵢ column in one closed orthant",
                });
            }
        }
    }
    Ok(())
}

pub(super) fn check_weights(alpha_hat: &[f64], n: usize) -> Result<(), LpvError> {
    if alpha_hat.len() != n {
        return Err(LpvError::Count {
            what: "weights α̂",
            got: alpha_hat.len(),
            expected: n,
        });
    }
    if let Some(&a) = alpha_hat.iter().find(|a| !a.is_finite()) {
        return Err(LpvError::Parameter {
            field: "α̂",
            value: a,
            reason: "must be finite",
        });
    }
    Ok(())
}
