//! A-posteriori certificates: every constraint re-evaluated in f64 at the
//! returned point.
//!
//! For an LMI the certificate is the extreme eigenvalue of `F(x)` computed
//! from scratch (faer's symmetric eigensolver): `λmax` for `≺`/`⪯`, `λmin`
//! for `≻`/`⪰`.  A strict LMI holds iff `λmax < 0` (resp. `λmin > 0`) — the
//! plain mathematical statement, independent of the margin the solver was
//! asked for.  Non-strict constraints are allowed a rounding slack of
//! `tol·(1 + ‖F(x)‖max)` ([`crate::Settings::certificate_tolerance`]).

use crate::error::LmiError;
use crate::problem::{Constraint, Problem, Relation};
use faer::{Mat, Side};

/// The measured quantity of one certificate entry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Measure {
    /// Largest eigenvalue (for `≺ 0`, `⪯ 0`).
    MaxEigenvalue,
    /// Smallest eigenvalue (for `≻ 0`, `⪰ 0`).
    MinEigenvalue,
    /// Smallest entry (for `≥ 0` entrywise).
    MinEntry,
    /// Largest absolute entry (for `= 0`).
    MaxAbsEntry,
}

impl Measure {
    /// The quantity as printed in reports and errors, e.g. "λmax".
    pub fn symbol(&self) -> &'static str {
        match self {
            Measure::MaxEigenvalue => "λmax",
            Measure::MinEigenvalue => "λmin",
            Measure::MinEntry => "min entry",
            Measure::MaxAbsEntry => "max |entry|",
        }
    }
}

/// One constraint re-checked at the returned point.
#[derive(Clone, Debug, PartialEq)]
pub struct CertificateEntry {
    /// Name of the constraint.
    pub name: String,
    /// The relation `F(x) ⋈ 0` it asserts.
    pub relation: Relation,
    /// Which quantity of `F(x)` was measured for that relation.
    pub measure: Measure,
    /// The measured value (e.g. `λmax(F(x))`).
    pub value: f64,
    /// The bound it is compared with: `0` for strict LMIs (strictly), the
    /// rounding slack for the others.
    pub bound: f64,
    /// Whether `value` meets `bound` (see [`CertificateEntry::requirement`]).
    pub holds: bool,
}

impl CertificateEntry {
    /// "λmax < 0", "λmin ≥ −1e-9", … as text.
    pub fn requirement(&self) -> String {
        let m = self.measure.symbol();
        match self.relation {
            Relation::NegativeDefinite => format!("{m} < 0"),
            Relation::PositiveDefinite => format!("{m} > 0"),
            Relation::NegativeSemidefinite | Relation::Zero => format!("{m} ≤ {:e}", self.bound),
            Relation::PositiveSemidefinite | Relation::Nonnegative => {
                format!("{m} ≥ {:e}", self.bound)
            }
        }
    }
}

/// The certificate of a solved problem.
#[derive(Clone, Debug, PartialEq)]
pub struct Certificate {
    /// Solver status (`Optimal` for every certificate returned in `Ok`).
    pub status: lpvev_sdp::Status,
    /// Objective value recomputed at the returned point (`None` for feasibility).
    pub objective: Option<f64>,
    /// Feasibility mode: the optimal margin `t*` (the strict LMIs hold with
    /// margin `−t*`).
    pub margin: Option<f64>,
    /// One entry per constraint, in the order added.
    pub entries: Vec<CertificateEntry>,
    /// Solver statistics.
    pub info: lpvev_sdp::Info,
}

impl Certificate {
    /// True iff every constraint holds.
    pub fn holds(&self) -> bool {
        self.entries.iter().all(|e| e.holds)
    }

    /// The first constraint that fails, if any.
    pub fn first_failure(&self) -> Option<&CertificateEntry> {
        self.entries.iter().find(|e| !e.holds)
    }

    /// The entry of the constraint called `name`.
    pub fn get(&self, name: &str) -> Option<&CertificateEntry> {
        self.entries.iter().find(|e| e.name == name)
    }

    /// How tightly the strict LMIs hold: the smallest of `−λmax(F)` over the
    /// `F ≺ 0` constraints and `λmin(F)` over the `F ≻ 0` ones (positive when
    /// every strict LMI holds; `+∞` when there is none).  The distance of the
    /// returned point from the boundary of the feasible set, in the units
    /// of the LMIs (docs/theory/solver.md).
    pub fn strict_margin(&self) -> f64 {
        self.entries
            .iter()
            .filter(|e| e.relation.is_strict())
            .map(|e| match e.measure {
                Measure::MaxEigenvalue => -e.value,
                _ => e.value,
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// Extreme eigenvalue of the symmetric part of `f` (`max` when `largest`).
pub(crate) fn extreme_eigenvalue(f: &Mat<f64>, largest: bool) -> Result<f64, LmiError> {
    let n = f.nrows();
    if n == 1 {
        return Ok(f[(0, 0)]);
    }
    let sym = Mat::from_fn(n, n, |i, j| 0.5 * (f[(i, j)] + f[(j, i)]));
    let ev = sym
        .self_adjoint_eigenvalues(Side::Lower)
        .map_err(|e| LmiError::LinearAlgebra(format!("symmetric eigenvalues: {e:?}")))?;
    let pick = if largest { ev.last() } else { ev.first() };
    pick.copied()
        .ok_or_else(|| LmiError::LinearAlgebra("empty spectrum".into()))
}

pub(crate) fn check(c: &Constraint, x: &[f64], tol: f64) -> Result<CertificateEntry, LmiError> {
    let f = c.expr.evaluate(x);
    let size = f.norm_max();
    let slack = tol * (1.0 + size);
    let (measure, value, bound, holds) = match c.relation {
        Relation::NegativeDefinite => {
            let v = extreme_eigenvalue(&f, true)?;
            (Measure::MaxEigenvalue, v, 0.0, v < 0.0)
        }
        Relation::PositiveDefinite => {
            let v = extreme_eigenvalue(&f, false)?;
            (Measure::MinEigenvalue, v, 0.0, v > 0.0)
        }
        Relation::NegativeSemidefinite => {
            let v = extreme_eigenvalue(&f, true)?;
            (Measure::MaxEigenvalue, v, slack, v <= slack)
        }
        Relation::PositiveSemidefinite => {
            let v = extreme_eigenvalue(&f, false)?;
            (Measure::MinEigenvalue, v, -slack, v >= -slack)
        }
        Relation::Nonnegative => {
            let v = f
                .col_iter()
                .flat_map(|col| col.iter().copied().collect::<Vec<_>>())
                .fold(f64::INFINITY, f64::min);
            (Measure::MinEntry, v, -slack, v >= -slack)
        }
        Relation::Zero => {
            let scale = c.expr.constant.norm_max()
                + c.expr
                    .terms
                    .iter()
                    .map(|(k, m)| m.max_abs() * x[*k].abs())
                    .sum::<f64>();
            let b = tol * (1.0 + scale);
            (Measure::MaxAbsEntry, size, b, size <= b)
        }
    };
    Ok(CertificateEntry {
        name: c.name.clone(),
        relation: c.relation,
        measure,
        value,
        bound,
        holds,
    })
}

impl Problem {
    /// Re-evaluates every constraint at the decision vector `x`
    /// (`x.len()` = [`Problem::num_scalars`]) — usable for points from any
    /// source, e.g. a hand-made or externally computed design.
    pub fn check(&self, x: &[f64], tolerance: f64) -> Result<Vec<CertificateEntry>, LmiError> {
        if x.len() != self.num_scalars {
            return Err(LmiError::mismatch(
                "check: decision vector",
                (x.len(), 1),
                (self.num_scalars, 1),
            ));
        }
        self.constraints
            .iter()
            .map(|c| check(c, x, tolerance))
            .collect()
    }
}
