//! Published reference optima (SDPLIB-style tables) and the rule by which a
//! computed solution is held to them.
//!
//! A table row (`optima.csv`: `name,optimum,significant_digits,expect,rule`)
//! names the expected status and, for optimal problems, the published value
//! and how many significant digits it was printed with.  The `rule` column
//! says how the value is checked:
//!
//! * `published` — relative error ≤ 1e-6 when ≥ 6 digits are given, else
//!   agreement to the digits given (half a unit in the last printed place);
//! * `digits` — agreement to the digits given whatever their number (for
//!   problems whose published optima carry limited accuracy);
//! * `feasible_below` — the published value is not reproduced; instead the
//!   returned `x` must be feasible (F(x) ⪰ 0 up to 1e-9 of its largest
//!   eigenvalue, block by block) with `cᵀx` below the published value and a
//!   duality gap ≤ 1e-5 relative: independent evidence that the published
//!   value is not the infimum.

use crate::problem::Problem;
use crate::solution::{BlockValue, Solution, Status};
use faer::{Mat, Side};

/// Relative error |x − p| / |p| of `computed` against `published`
/// (the absolute error when `published` is 0).
pub fn relative_error(computed: f64, published: f64) -> f64 {
    let error = (computed - published).abs();
    if published == 0.0 {
        error
    } else {
        error / published.abs()
    }
}

/// Whether `computed` agrees with `published`, a value printed with
/// `digits` significant digits.
///
/// With 6 or more digits the relative error must be ≤ 1e-6.  With fewer,
/// `computed` must agree to the digits given: |x − p| ≤ ½·10^(e−d+1), where
/// e = ⌊log₁₀|p|⌋ is the decimal exponent of `p` and d = `digits` (half a
/// unit in the last printed place).  A non-finite `computed` never agrees.
pub fn agrees(computed: f64, published: f64, digits: u32) -> bool {
    if !computed.is_finite() || !published.is_finite() {
        return false;
    }
    if digits >= 6 {
        return relative_error(computed, published) <= 1e-6;
    }
    agrees_to_digits(computed, published, digits)
}

/// Agreement to the `digits` significant digits given: |x − p| ≤ ½·10^(e−d+1).
pub fn agrees_to_digits(computed: f64, published: f64, digits: u32) -> bool {
    if !computed.is_finite() || !published.is_finite() {
        return false;
    }
    if published == 0.0 {
        return computed == 0.0;
    }
    let e = decimal_exponent(published);
    let tolerance = 0.5 * 10f64.powi(e - digits as i32 + 1);
    (computed - published).abs() <= tolerance
}

/// ⌊log₁₀|v|⌋ for finite nonzero `v`, corrected for rounding of `log10`
/// near powers of ten.
fn decimal_exponent(v: f64) -> i32 {
    let a = v.abs();
    let mut e = a.log10().floor() as i32;
    if 10f64.powi(e) > a {
        e -= 1;
    } else if 10f64.powi(e + 1) <= a {
        e += 1;
    }
    e
}

/// How the objective of an optimal problem is checked (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    /// `published`: relative error ≤ 1e-6 with ≥ 6 digits, else agreement to
    /// the digits given.
    Published,
    /// `digits`: agreement to the digits given, however many.
    Digits,
    /// `feasible_below`: a feasible `x` with `cᵀx` below the published value
    /// and a small duality gap.
    FeasibleBelow,
}

/// What the table says about a problem.
#[derive(Clone, Debug, PartialEq)]
pub enum Expectation {
    /// Optimal with the published objective, printed with `digits` significant digits.
    Optimal {
        /// The published optimal objective `cᵀx`.
        optimum: f64,
        /// Significant digits the optimum was printed with.
        digits: u32,
        /// How a computed objective is held to `optimum`.
        rule: Rule,
    },
    /// The problem has no feasible `x`; the solver must prove it.
    PrimalInfeasible,
    /// The objective is unbounded below (the dual is infeasible).
    DualInfeasible,
}

impl Expectation {
    /// The `expect` column's spelling: `optimal`, `primal_infeasible` or
    /// `dual_infeasible`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Expectation::Optimal { .. } => "optimal",
            Expectation::PrimalInfeasible => "primal_infeasible",
            Expectation::DualInfeasible => "dual_infeasible",
        }
    }
}

/// One row of a reference table.
#[derive(Clone, Debug, PartialEq)]
pub struct Published {
    /// Problem name (the file stem, e.g. `control1`).
    pub name: String,
    /// The expected outcome.
    pub expect: Expectation,
}

/// A malformed reference table.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("optima table line {line}: {message}")]
pub struct OptimaError {
    /// The 1-based line of the table.
    pub line: usize,
    /// What is wrong with it.
    pub message: String,
}

/// Parses `name,optimum,significant_digits,expect,rule` lines after a header
/// line; `optimum` and `significant_digits` are empty for infeasible problems
/// and `rule` may be empty (meaning `published`).
pub fn parse_optima(csv: &str) -> Result<Vec<Published>, OptimaError> {
    let mut rows = Vec::new();
    for (index, line) in csv.lines().enumerate().skip(1) {
        let line_no = index + 1;
        let bad = |message: String| OptimaError {
            line: line_no,
            message,
        };
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let (name, optimum, digits, expect, rule) = match fields.as_slice() {
            [a, b, c, d] => (*a, *b, *c, *d, ""),
            [a, b, c, d, e] => (*a, *b, *c, *d, *e),
            _ => return Err(bad(format!("expected 5 fields, found {}", fields.len()))),
        };
        let rule = match rule {
            "" | "published" => Rule::Published,
            "digits" => Rule::Digits,
            "feasible_below" => Rule::FeasibleBelow,
            other => return Err(bad(format!("unknown rule '{other}'"))),
        };
        let expect = match expect {
            "optimal" => {
                let optimum: f64 = optimum
                    .parse()
                    .map_err(|_| bad(format!("optimum '{optimum}' is not a number")))?;
                let digits: u32 = digits
                    .parse()
                    .map_err(|_| bad(format!("significant_digits '{digits}' is not a count")))?;
                if !optimum.is_finite() || digits == 0 {
                    return Err(bad(format!("bad optimum {optimum} or digits {digits}")));
                }
                Expectation::Optimal {
                    optimum,
                    digits,
                    rule,
                }
            }
            "primal_infeasible" => Expectation::PrimalInfeasible,
            "dual_infeasible" => Expectation::DualInfeasible,
            other => return Err(bad(format!("unknown expectation '{other}'"))),
        };
        rows.push(Published {
            name: name.to_string(),
            expect,
        });
    }
    Ok(rows)
}

/// Smallest eigenvalue of F(x) = Σ xᵢFᵢ − F₀ relative to its largest
/// magnitude (≥ 1), minimised over blocks; computed densely from `x` alone.
pub fn relative_feasibility(problem: &Problem, x: &[f64]) -> f64 {
    let mut worst = f64::INFINITY;
    for (b, kind) in problem.blocks().iter().enumerate() {
        let n = kind.size();
        let mut f = Mat::<f64>::zeros(n, n);
        let mut add = |coefficient: f64, part: Option<&crate::SparseSym>| {
            if let Some(sp) = part {
                for &(i, j, v) in &sp.entries {
                    f[(i, j)] += coefficient * v;
                    if i != j {
                        f[(j, i)] += coefficient * v;
                    }
                }
            }
        };
        add(-1.0, problem.f0().block(b));
        for (i, xi) in x.iter().enumerate() {
            add(*xi, problem.f(i).block(b));
        }
        let Ok(ev) = f.self_adjoint_eigenvalues(Side::Lower) else {
            return f64::NEG_INFINITY;
        };
        let (lo, hi) = (ev[0], ev[n - 1]);
        worst = worst.min(lo / hi.abs().max(lo.abs()).max(1.0));
    }
    worst
}

/// Whether `solution` of `problem` meets the published expectation.
pub fn judge(problem: &Problem, solution: &Solution, expect: &Expectation) -> bool {
    match *expect {
        Expectation::Optimal {
            optimum,
            digits,
            rule,
        } => {
            if solution.status != Status::Optimal {
                return false;
            }
            let value = solution.primal_objective;
            match rule {
                Rule::Published => agrees(value, optimum, digits),
                Rule::Digits => agrees_to_digits(value, optimum, digits),
                Rule::FeasibleBelow => {
                    let gap = (value - solution.dual_objective).abs();
                    value < optimum
                        && gap <= 1e-5 * value.abs().max(1.0)
                        && relative_feasibility(problem, &solution.x) >= -1e-9
                }
            }
        }
        Expectation::PrimalInfeasible => solution.status == Status::PrimalInfeasible,
        Expectation::DualInfeasible => solution.status == Status::DualInfeasible,
    }
}

/// What a point (x, Y, S) proves about the optimal value p* of a problem,
/// whichever solver returned it, measured from the point and the data alone.
///
/// Y and S are first projected on the cone (negative eigenvalues set to 0),
/// giving Y₊ and S₊; then for any optimal pair x* of (P) and Y* of (D) with
/// p* = cᵀx* = tr(F₀Y*):
///
/// ```text
///  cᵀx − p*         = tr(F(x) Y*) = tr((S₊ + R) Y*)    ≥ −‖R‖ ‖Y*‖,   R = F(x) − S₊
///  p* − tr(F₀ Y₊)   = tr(F(x*) Y₊) − x*ᵀ r              ≥ −‖x*‖ ‖r‖,  rᵢ = tr(Fᵢ Y₊) − cᵢ
/// ```
///
/// so that tr(F₀Y₊) − ‖r‖ ‖x*‖ ≤ p* ≤ cᵀx + ‖R‖ ‖Y*‖ (Frobenius and
/// Euclidean norms): see [`PointAccuracy::bounds`].  Two solvers' points of
/// the same problem thus agree when their intervals overlap; how wide the
/// intervals are is decided by each point's own gap and residuals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointAccuracy {
    /// cᵀx.
    pub primal_objective: f64,
    /// tr(F₀ Y₊).
    pub dual_objective: f64,
    /// ‖F(x) − S₊‖ (Frobenius norm over all blocks).
    pub primal_residual: f64,
    /// ‖(tr(Fᵢ Y₊) − cᵢ)ᵢ‖ (Euclidean norm).
    pub dual_residual: f64,
    /// ‖x‖ (Euclidean norm).
    pub x_norm: f64,
    /// ‖Y₊‖ (Frobenius norm over all blocks).
    pub y_norm: f64,
}

impl PointAccuracy {
    /// Measures the point `(x, y, s)` of `problem` (`y`, `s` one value per
    /// block; `None` if a block has the wrong size or an eigenvalue
    /// decomposition fails).
    pub fn of(
        problem: &Problem,
        x: &[f64],
        y: &[BlockValue],
        s: &[BlockValue],
    ) -> Option<PointAccuracy> {
        let blocks = problem.blocks();
        if x.len() != problem.num_vars() || y.len() != blocks.len() || s.len() != blocks.len() {
            return None;
        }
        let y_plus = y
            .iter()
            .zip(blocks)
            .map(|(v, b)| project_on_cone(v, b.size()))
            .collect::<Option<Vec<_>>>()?;
        let s_plus = s
            .iter()
            .zip(blocks)
            .map(|(v, b)| project_on_cone(v, b.size()))
            .collect::<Option<Vec<_>>>()?;

        // R = F(x) − S₊ block by block, dense.
        let mut r: Vec<Mat<f64>> = s_plus.iter().map(|m| -m).collect();
        let mut add = |coefficient: f64, f: &crate::BlockSparse| {
            for (k, part) in &f.parts {
                for &(i, j, v) in &part.entries {
                    r[*k][(i, j)] += coefficient * v;
                    if i != j {
                        r[*k][(j, i)] += coefficient * v;
                    }
                }
            }
        };
        add(-1.0, problem.f0());
        for (xi, fi) in x.iter().zip(problem.constraints()) {
            add(*xi, fi);
        }
        let trace_with = |f: &crate::BlockSparse| -> f64 {
            f.parts
                .iter()
                .map(|(k, part)| part.inner_with(|i, j| y_plus[*k][(i, j)]))
                .sum()
        };
        let dual_residual = problem
            .constraints()
            .iter()
            .zip(problem.c())
            .map(|(fi, ci)| (trace_with(fi) - ci).powi(2))
            .sum::<f64>()
            .sqrt();
        Some(PointAccuracy {
            primal_objective: problem.c().iter().zip(x).map(|(c, x)| c * x).sum(),
            dual_objective: trace_with(problem.f0()),
            primal_residual: frobenius(&r),
            dual_residual,
            x_norm: x.iter().map(|v| v * v).sum::<f64>().sqrt(),
            y_norm: frobenius(&y_plus),
        })
    }

    /// What `solution` claims about itself: its reported objectives, and the
    /// absolute residuals its reported `primal_residual_unscaled` and
    /// `dual_residual_unscaled` stand for (those are divided by 1 + ‖F₀‖ and
    /// 1 + ‖c‖, see [`crate::Info`]); the norms of x and Y₊ as in
    /// [`PointAccuracy::of`], `None` where that is.
    pub fn claimed(problem: &Problem, solution: &Solution) -> Option<PointAccuracy> {
        let measured = PointAccuracy::of(problem, &solution.x, &solution.y, &solution.s)?;
        let norm_c = problem.c().iter().map(|v| v * v).sum::<f64>().sqrt();
        Some(PointAccuracy {
            primal_objective: solution.primal_objective,
            dual_objective: solution.dual_objective,
            primal_residual: solution.info.primal_residual_unscaled
                * (1.0 + problem.f0().frobenius_norm()),
            dual_residual: solution.info.dual_residual_unscaled * (1.0 + norm_c),
            ..measured
        })
    }

    /// The interval `(lower, upper)` that contains p* for every optimal
    /// pair with ‖x*‖ ≤ `x_bound` and ‖Y*‖ ≤ `y_bound` (see the type's
    /// documentation): tr(F₀Y₊) − ‖r‖·`x_bound` and cᵀx + ‖R‖·`y_bound`.
    pub fn bounds(&self, x_bound: f64, y_bound: f64) -> (f64, f64) {
        (
            self.dual_objective - self.dual_residual * x_bound,
            self.primal_objective + self.primal_residual * y_bound,
        )
    }
}

/// Frobenius norm over a list of blocks.
fn frobenius(blocks: &[Mat<f64>]) -> f64 {
    blocks
        .iter()
        .map(|m| m.norm_l2().powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The dense projection of a block of order `n` on the PSD cone (on the
/// nonnegative orthant for a diagonal block).
fn project_on_cone(v: &BlockValue, n: usize) -> Option<Mat<f64>> {
    match v {
        BlockValue::Diagonal(d) if d.len() == n => {
            Some(Mat::from_fn(
                n,
                n,
                |i, j| {
                    if i == j {
                        d[i].max(0.0)
                    } else {
                        0.0
                    }
                },
            ))
        }
        BlockValue::Psd(m) if m.nrows() == n && m.ncols() == n => {
            let evd = m.self_adjoint_eigen(Side::Lower).ok()?;
            let (u, lambda) = (evd.U(), evd.S());
            let mut scaled = u.to_owned();
            for k in 0..n {
                let l = lambda[k].max(0.0);
                for i in 0..n {
                    scaled[(i, k)] *= l;
                }
            }
            Some(&scaled * u.transpose())
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_digits_means_half_a_unit_in_the_third_digit() {
        // hinf3: 5.69e+01, three digits, tolerance 0.05.
        assert!(agrees(56.94, 56.9, 3));
        assert!(agrees(56.86, 56.9, 3));
        assert!(!agrees(57.0, 56.9, 3));
        assert!(!agrees(56.84, 56.9, 3));
    }

    #[test]
    fn four_and_five_digits() {
        // hinf6: 4.490e+02, tolerance 0.05; qap5: -4.360e+02.
        assert!(agrees(449.04, 449.0, 4));
        assert!(!agrees(449.06, 449.0, 4));
        assert!(agrees(-436.04, -436.0, 4));
        assert!(!agrees(-436.1, -436.0, 4));
        // hinf1: 2.0326e+00, tolerance 5e-5.
        assert!(agrees(2.03264, 2.0326, 5));
        assert!(!agrees(2.0327, 2.0326, 5));
    }

    #[test]
    fn six_or_more_digits_means_relative_error_1e_6() {
        // control1: 1.778463e+01.
        assert!(agrees(17.78463 * (1.0 + 9e-7), 17.78463, 7));
        assert!(!agrees(17.78463 * (1.0 + 1.1e-6), 17.78463, 7));
        // arch0: 5.66517e-01, six digits.
        assert!(agrees(0.5665174, 0.566517, 6));
        assert!(!agrees(0.566518, 0.566517, 6));
        // truss1: negative optimum.
        assert!(agrees(-8.999996 - 5e-6, -8.999996, 7));
        assert!(!agrees(-9.000006, -8.999996, 7));
    }

    #[test]
    fn non_finite_values_never_agree() {
        assert!(!agrees(f64::NAN, 1.0, 3));
        assert!(!agrees(f64::INFINITY, 1.0, 7));
    }

    #[test]
    fn exponent_is_exact_at_powers_of_ten() {
        assert_eq!(decimal_exponent(100.0), 2);
        assert_eq!(decimal_exponent(99.99), 1);
        assert_eq!(decimal_exponent(1000.0), 3);
        assert_eq!(decimal_exponent(0.001), -3);
        assert_eq!(decimal_exponent(-363.0), 2);
        assert_eq!(decimal_exponent(0.566517), -1);
    }

    #[test]
    fn relative_error_of_zero_is_absolute() {
        assert_eq!(relative_error(0.5, 0.0), 0.5);
        assert_eq!(relative_error(11.0, 10.0), 0.1);
    }

    #[test]
    fn digits_rule_ignores_the_six_digit_threshold() {
        // hinf4: 2.74764e+02 printed with 6 digits, compared to the digits.
        assert!(!agrees(274.7645, 274.764, 6));
        assert!(agrees_to_digits(274.7645, 274.764, 6));
        assert!(!agrees_to_digits(274.7656, 274.764, 6));
    }

    #[test]
    fn optima_parse_with_rules_and_line_numbers() {
        let ok = "h\nhinf5,3.63e+02,3,optimal,feasible_below\nx,1,3,optimal\ninfp1,,,primal_infeasible,\n";
        let rows = parse_optima(ok).expect("valid");
        assert_eq!(
            rows[0].expect,
            Expectation::Optimal {
                optimum: 363.0,
                digits: 3,
                rule: Rule::FeasibleBelow
            }
        );
        assert_eq!(
            rows[1].expect,
            Expectation::Optimal {
                optimum: 1.0,
                digits: 3,
                rule: Rule::Published
            }
        );
        assert_eq!(rows[2].expect, Expectation::PrimalInfeasible);
        let bad = "h\nx,1.0,3,optimal\ny,abc,3,optimal\n";
        assert_eq!(parse_optima(bad).map_err(|e| e.line), Err(3));
        assert!(parse_optima("h\nx,1,3,maybe\n").is_err());
        assert!(parse_optima("h\nx,1,3\n").is_err());
        assert!(parse_optima("h\nx,1,3,optimal,sometimes\n").is_err());
    }

    #[test]
    fn feasibility_of_a_hand_case() {
        // F(x) = diag(x − 1, 2 − x): feasible for x in [1, 2].
        let mut p = Problem::new(vec![crate::Block::Diagonal(2)], vec![1.0]).unwrap();
        p.add_entry(1, 0, 0, 0, 1.0).unwrap();
        p.add_entry(1, 0, 1, 1, -1.0).unwrap();
        p.add_entry(0, 0, 0, 0, 1.0).unwrap();
        p.add_entry(0, 0, 1, 1, -2.0).unwrap();
        let p = p.finish();
        assert!(relative_feasibility(&p, &[1.5]) > 0.0);
        assert!(relative_feasibility(&p, &[2.5]) < 0.0);
    }

    /// min x₁ + x₂ s.t. [x₁ 1; 1 x₂] ⪰ 0: p* = 2 at x* = (1, 1), with
    /// Y* = [1 −1; −1 1] (‖x*‖ = √2, ‖Y*‖ = 2), derived by hand.
    fn two_by_two() -> Problem {
        let mut p = Problem::new(vec![crate::Block::Psd(2)], vec![1.0, 1.0]).unwrap();
        p.add_entry(0, 0, 0, 1, -1.0).unwrap();
        p.add_entry(1, 0, 0, 0, 1.0).unwrap();
        p.add_entry(2, 0, 1, 1, 1.0).unwrap();
        p.finish()
    }

    fn sym(a: f64, b: f64, d: f64) -> BlockValue {
        BlockValue::Psd(Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) => a,
            (1, 1) => d,
            _ => b,
        }))
    }

    #[test]
    fn point_accuracy_of_hand_points() {
        let p = two_by_two();
        let (xb, yb) = (2f64.sqrt(), 2.0);
        let close = |a: (f64, f64), b: (f64, f64)| {
            assert!(
                (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12,
                "{a:?} ≠ {b:?}"
            );
        };
        // The optimal pair: the interval is the point p* = 2.
        let exact = PointAccuracy::of(
            &p,
            &[1.0, 1.0],
            &[sym(1.0, -1.0, 1.0)],
            &[sym(1.0, 1.0, 1.0)],
        )
        .unwrap();
        assert!(exact.primal_residual < 1e-15 && exact.dual_residual < 1e-15);
        close(exact.bounds(xb, yb), (2.0, 2.0));
        // Feasible but suboptimal on both sides: cᵀx = 2.2, tr(F₀Y) = 1.8.
        let loose = PointAccuracy::of(
            &p,
            &[1.2, 1.0],
            &[sym(1.0, -0.9, 1.0)],
            &[sym(1.2, 1.0, 1.0)],
        )
        .unwrap();
        close(loose.bounds(xb, yb), (1.8, 2.2));
        // Y = [1 −2; −2 1] has eigenvalues 3 and −1: Y₊ = 1.5·[1 −1; −1 1],
        // tr(F₀Y₊) = 3, r = (½, ½), lower bound 3 − (1/√2)·√2 = 2 = p*.
        // S = 0 leaves R = F(x) = [1 1; 1 1], ‖R‖ = 2: upper 2 + 2·2 = 6.
        let indefinite = PointAccuracy::of(
            &p,
            &[1.0, 1.0],
            &[sym(1.0, -2.0, 1.0)],
            &[sym(0.0, 0.0, 0.0)],
        )
        .unwrap();
        assert!((indefinite.y_norm - 3.0).abs() < 1e-12);
        close(indefinite.bounds(xb, yb), (2.0, 6.0));
        // Wrong shapes are refused.
        assert!(
            PointAccuracy::of(&p, &[1.0], &[sym(1.0, 0.0, 1.0)], &[sym(1.0, 0.0, 1.0)]).is_none()
        );
        assert!(PointAccuracy::of(
            &p,
            &[1.0, 1.0],
            &[BlockValue::Diagonal(vec![1.0])],
            &[sym(1.0, 0.0, 1.0)]
        )
        .is_none());
    }
}
