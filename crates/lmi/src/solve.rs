//! Solving a compiled problem and mapping the answer back.
//!
//! The solver's status is translated into LMI terms, the decision vector is
//! recovered as `x = x₀ + N z`, and every constraint is re-checked at `x`
//! ([`crate::certificate`]).  A point whose certificate fails is an error,
//! never a silently returned design.

use crate::certificate::{check, Certificate};
use crate::compile::Compiled;
use crate::error::LmiError;
use crate::expr::Expr;
use crate::problem::{Problem, Relation};
use crate::settings::{Backend, Settings};
use faer::Mat;
use lpvev_sdp::{BlockValue, Status};

/// A certified solution of an LMI problem.
#[derive(Clone, Debug)]
pub struct Solution {
    owner: u64,
    x: Vec<f64>,
    certificate: Certificate,
}

impl Solution {
    /// The decision vector `x`.
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// The objective value recomputed at `x` (`None` for a feasibility problem).
    pub fn objective(&self) -> Option<f64> {
        self.certificate.objective
    }

    /// The certificate (one entry per constraint, all holding).
    pub fn certificate(&self) -> &Certificate {
        &self.certificate
    }

    /// The value of any expression of the problem's variables at `x`
    /// (e.g. a variable `P`, or `AᵀP + PA`).
    pub fn value(&self, expr: &Expr) -> Result<Mat<f64>, LmiError> {
        let a = expr.affine()?;
        if a.owner.is_some_and(|o| o != self.owner) {
            return Err(LmiError::ForeignVariables {
                op: "Solution::value".into(),
            });
        }
        expr.evaluate(&self.x)
    }

    /// The value of a 1 × 1 expression (e.g. `γ`).
    pub fn scalar(&self, expr: &Expr) -> Result<f64, LmiError> {
        let v = self.value(expr)?;
        if v.nrows() != 1 || v.ncols() != 1 {
            return Err(LmiError::BadShape {
                op: "Solution::scalar".into(),
                expected: "1×1 (scalar)",
                shape: (v.nrows(), v.ncols()),
            });
        }
        Ok(v[(0, 0)])
    }
}

fn run_backend(
    backend: Backend,
    problem: &lpvev_sdp::Problem,
    settings: &lpvev_sdp::Settings,
) -> Result<lpvev_sdp::Solution, LmiError> {
    let start = std::time::Instant::now();
    let solution = run_backend_untimed(backend, problem, settings)?;
    crate::record::note(problem, &solution, start.elapsed());
    Ok(solution)
}

fn run_backend_untimed(
    backend: Backend,
    problem: &lpvev_sdp::Problem,
    settings: &lpvev_sdp::Settings,
) -> Result<lpvev_sdp::Solution, LmiError> {
    match backend {
        Backend::Builtin => Ok(lpvev_sdp::solve(problem, settings)),
        Backend::Clarabel => {
            #[cfg(feature = "clarabel")]
            {
                Ok(lpvev_sdp::clarabel_backend::solve(problem, settings))
            }
            #[cfg(not(feature = "clarabel"))]
            {
                let _ = (problem, settings);
                Err(LmiError::BackendUnavailable(backend.name()))
            }
        }
    }
}

impl Problem {
    /// Compiles, solves with `settings.backend`, maps back and certifies.
    ///
    /// * With an objective: `min f(x)` (or `max`) with strict LMIs imposed
    ///   with the margin `ε` = [`Settings::strict_margin`]; if the solver's
    ///   residual makes a strict LMI fail its certificate by less than `10ε`,
    ///   the solve is repeated with `10ε` (at most
    ///   [`Settings::margin_retries`] times).
    /// * Without: a feasibility problem in the style of LMI Lab's `feasp`
    ///   (see [`crate::compile`]); success iff the optimal margin `t* ≤ −ε`.
    ///
    /// Errors: [`LmiError::Infeasible`] (naming the constraints that carry the
    /// solver's infeasibility certificate), [`LmiError::Unbounded`],
    /// [`LmiError::SolverFailed`], and [`LmiError::CertificateFailed`] when
    /// the returned point does not satisfy a constraint when re-checked.
    pub fn solve(&self, settings: &Settings) -> Result<Solution, LmiError> {
        let mut attempt = settings.clone();
        let mut retries = 0;
        loop {
            match self.solve_once(&attempt) {
                Err(LmiError::CertificateFailed {
                    constraint, value, ..
                }) if retries < settings.margin_retries
                    && self.objective.is_some()
                    && self.is_strict(&constraint)
                    && value.abs() <= attempt.strict_margin * 10.0 =>
                {
                    retries += 1;
                    attempt.strict_margin *= 10.0;
                }
                other => return other,
            }
        }
    }

    fn is_strict(&self, name: &str) -> bool {
        self.constraints
            .iter()
            .any(|c| c.name == name && c.relation.is_strict())
    }

    fn solve_once(&self, settings: &Settings) -> Result<Solution, LmiError> {
        let compiled = self.compile(settings)?;
        let nothing_to_solve = compiled.sdp.num_vars() == 0
            || self
                .constraints
                .iter()
                .all(|c| c.relation == Relation::Zero);
        let sdp_solution = if nothing_to_solve {
            None
        } else {
            Some(run_backend(
                settings.backend,
                &compiled.sdp,
                &settings.solver,
            )?)
        };
        let (y, status, info) = match &sdp_solution {
            None => (
                vec![0.0; compiled.sdp.num_vars()],
                Status::Optimal,
                Default::default(),
            ),
            Some(s) => {
                match s.status {
                    Status::Optimal => {}
                    Status::PrimalInfeasible => {
                        return Err(LmiError::Infeasible(self.explain_infeasible(&compiled, &s.y)))
                    }
                    Status::DualInfeasible => {
                        return Err(LmiError::Unbounded(
                            "the solver found a direction along which every inequality stays \
                             satisfied and the objective decreases without bound (dual infeasible)"
                                .into(),
                        ))
                    }
                    status => {
                        return Err(LmiError::SolverFailed {
                            status,
                            detail: format!(
                                "after {} iterations: relative gap {:e}, primal residual {:e}, dual residual {:e}",
                                s.info.iterations,
                                s.info.relative_gap,
                                s.info.primal_residual,
                                s.info.dual_residual
                            ),
                        })
                    }
                }
                (s.x.clone(), s.status, s.info.clone())
            }
        };
        let x = compiled.decision_vector(&y);
        let entries = self
            .constraints
            .iter()
            .map(|c| check(c, &x, settings.certificate_tolerance))
            .collect::<Result<Vec<_>, _>>()?;
        let objective = self.objective.as_ref().map(|o| o.expr.evaluate(&x)[(0, 0)]);
        let margin = compiled.margin.map(|t| y[t]);
        let certificate = Certificate {
            status,
            objective,
            margin,
            entries,
            info,
        };
        if let Some(t) = margin {
            if t > -settings.strict_margin {
                let worst = certificate
                    .entries
                    .iter()
                    .filter(|e| e.relation.is_strict())
                    .max_by(|a, b| {
                        let va = a.value * a.relation.sign_of_violation();
                        let vb = b.value * b.relation.sign_of_violation();
                        va.total_cmp(&vb)
                    });
                let detail = match worst {
                    Some(e) => format!(
                        "the strict LMIs admit no common solution: the best margin is t* = {t:e} ≥ 0 \
                         (the tightest constraint is '{}' with {} = {:e})",
                        e.name,
                        e.measure.symbol(),
                        e.value
                    ),
                    None => format!("the best margin is t* = {t:e} ≥ 0"),
                };
                return Err(LmiError::Infeasible(detail));
            }
        }
        if let Some(e) = certificate.first_failure() {
            return Err(LmiError::CertificateFailed {
                constraint: e.name.clone(),
                quantity: e.measure.symbol(),
                value: e.value,
                requirement: e.requirement(),
            });
        }
        Ok(Solution {
            owner: self.id,
            x,
            certificate,
        })
    }

    /// Names the constraints carrying the weight of the solver's Farkas
    /// certificate `Y ⪰ 0` (`tr(FᵢY) = 0`, `tr(F₀Y) = 1`): no combination of
    /// the LMIs with these multipliers can be satisfied.
    fn explain_infeasible(&self, compiled: &Compiled, y: &[BlockValue]) -> String {
        let mut weights: Vec<(f64, &str)> = Vec::new();
        for (ci, c) in self.constraints.iter().enumerate() {
            let Some(p) = compiled.placement(ci) else {
                continue;
            };
            let Some(block) = y.get(p.block) else {
                continue;
            };
            let w: f64 = (p.offset..p.offset + p.size).map(|i| block.get(i, i)).sum();
            weights.push((w.abs(), c.name.as_str()));
        }
        let total: f64 = weights.iter().map(|w| w.0).sum();
        weights.sort_by(|a, b| b.0.total_cmp(&a.0));
        let named: Vec<String> = weights
            .iter()
            .take(4)
            .filter(|w| total > 0.0 && w.0 > 1e-6 * total)
            .map(|w| format!("'{}' ({:.0}%)", w.1, 100.0 * w.0 / total))
            .collect();
        let mode = if compiled.margin.is_some() {
            "the constraints have no common solution"
        } else {
            "no point satisfies all constraints (strict LMIs with margin ε)"
        };
        if named.is_empty() {
            format!("{mode}; the solver returned a Farkas certificate (primal infeasible)")
        } else {
            format!(
                "{mode}; the solver's Farkas certificate (primal infeasible) is carried by {}",
                named.join(", ")
            )
        }
    }
}

impl Relation {
    /// Multiplier turning the measured value into "how violated" (larger = worse).
    fn sign_of_violation(&self) -> f64 {
        match self {
            Relation::NegativeDefinite | Relation::NegativeSemidefinite | Relation::Zero => 1.0,
            _ => -1.0,
        }
    }
}
