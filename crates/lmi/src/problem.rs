//! An LMI problem: decision variables, named constraints, a linear objective.
//!
//! ```text
//!   minimise   f(x)                      (or: find x — feasibility)
//!   subject to Fᵢ(x) ≺ 0, ⪯ 0, ≻ 0, ⪰ 0   (LMIs, each Fᵢ affine and symmetric)
//!              gⱼ(x) ≥ 0 elementwise      (scalar inequalities)
//!              hₗ(x) = 0                  (affine equalities)
//! ```
//!
//! Every matrix variable is parametrised by scalar decision variables
//! (entries of the decision vector `x`): a symmetric `n × n` variable by its
//! upper triangle, `X = Σ_{i≤j} xᵢⱼ Eᵢⱼ` with `Eᵢᵢ = eᵢeᵢᵀ` and
//! `Eᵢⱼ = eᵢeⱼᵀ + eⱼeᵢᵀ` (`n(n+1)/2` scalars), a full `r × c` variable by its
//! `rc` entries.  Structured variables are expressions of these: a zero
//! pattern simply omits the scalars of the zero entries, and block
//! structures sharing blocks (`Q = diag(Q₁, Q₂)`, `Dᵢ = [Q₁ D₁ᵢ; Q₁ D₂ᵢ]`)
//! are block matrices of variables (see [`crate::block!`]).

use crate::error::LmiError;
use crate::expr::{Affine, Expr};
use crate::sparse::Sparse;
use faer::Mat;
use std::sync::atomic::{AtomicU64, Ordering};

static NEXT_PROBLEM_ID: AtomicU64 = AtomicU64::new(1);

/// How a matrix variable is parametrised.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VariableKind {
    /// A 1 × 1 variable, one scalar.
    Scalar,
    /// A symmetric n × n variable, n(n+1)/2 scalars (upper triangle).
    Symmetric,
    /// A full rows × cols variable, rows·cols scalars.
    Full,
    /// A diagonal n × n variable, n scalars.
    Diagonal,
    /// Symmetric with a given zero pattern.
    SymmetricPattern,
    /// Full with a given zero pattern.
    FullPattern,
}

/// A declared matrix variable and the decision scalars that parametrise it.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    /// The name given at declaration (used in error messages and reports).
    pub name: String,
    /// How its entries are parametrised by decision scalars.
    pub kind: VariableKind,
    /// Number of rows of the matrix.
    pub rows: usize,
    /// Number of columns of the matrix.
    pub cols: usize,
    /// Indices into the decision vector `x` of its scalars, in declaration order.
    pub scalars: std::ops::Range<usize>,
}

/// The relation a constraint imposes on its expression `F(x)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Relation {
    /// `F ≺ 0` (imposed as `F ⪯ −ε I`, see [`crate::Settings::strict_margin`]).
    NegativeDefinite,
    /// `F ⪯ 0`.
    NegativeSemidefinite,
    /// `F ≻ 0` (imposed as `F ⪰ ε I`).
    PositiveDefinite,
    /// `F ⪰ 0`.
    PositiveSemidefinite,
    /// `F ≥ 0` entry by entry (any shape).
    Nonnegative,
    /// `F = 0` entry by entry (any shape); eliminated before solving.
    Zero,
}

impl Relation {
    /// True for `≺` and `≻`.
    pub fn is_strict(&self) -> bool {
        matches!(
            self,
            Relation::NegativeDefinite | Relation::PositiveDefinite
        )
    }

    /// True for the four matrix inequalities.
    pub fn is_lmi(&self) -> bool {
        !matches!(self, Relation::Nonnegative | Relation::Zero)
    }

    /// `+1` for `≻`/`⪰`/`≥` (the expression must be large), `−1` for `≺`/`⪯`.
    pub(crate) fn sign(&self) -> f64 {
        match self {
            Relation::NegativeDefinite | Relation::NegativeSemidefinite => -1.0,
            _ => 1.0,
        }
    }

    /// The relation as printed in reports, e.g. "≺ 0".
    pub fn symbol(&self) -> &'static str {
        match self {
            Relation::NegativeDefinite => "≺ 0",
            Relation::NegativeSemidefinite => "⪯ 0",
            Relation::PositiveDefinite => "≻ 0",
            Relation::PositiveSemidefinite => "⪰ 0",
            Relation::Nonnegative => "≥ 0 (entrywise)",
            Relation::Zero => "= 0",
        }
    }
}

/// One named constraint `F(x) ⋈ 0`.
#[derive(Clone, Debug)]
pub(crate) struct Constraint {
    pub name: String,
    pub relation: Relation,
    pub expr: Affine,
}

/// Objective sense.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sense {
    /// Minimise the objective expression.
    Minimise,
    /// Maximise the objective expression (compiled as minimising its negative).
    Maximise,
}

#[derive(Clone, Debug)]
pub(crate) struct Objective {
    pub sense: Sense,
    pub expr: Affine,
}

/// An LMI problem under construction (see the module documentation).
#[derive(Clone, Debug)]
pub struct Problem {
    pub(crate) id: u64,
    pub(crate) num_scalars: usize,
    pub(crate) variables: Vec<Variable>,
    pub(crate) constraints: Vec<Constraint>,
    pub(crate) objective: Option<Objective>,
}

impl Default for Problem {
    fn default() -> Self {
        Problem::new()
    }
}

/// Relative tolerance of the symmetry check of an LMI.
const SYMMETRY_TOLERANCE: f64 = 1e-12;

impl Problem {
    /// An empty problem with its own identity: expressions built from its
    /// variables cannot be mixed with another problem's.
    pub fn new() -> Problem {
        Problem {
            id: NEXT_PROBLEM_ID.fetch_add(1, Ordering::Relaxed),
            num_scalars: 0,
            variables: Vec::new(),
            constraints: Vec::new(),
            objective: None,
        }
    }

    /// Number of scalar decision variables `m` (the length of `x`).
    pub fn num_scalars(&self) -> usize {
        self.num_scalars
    }

    /// The declared variables.
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// Number of constraints of every kind.
    pub fn num_constraints(&self) -> usize {
        self.constraints.len()
    }

    /// Names and relations of the constraints, in the order added.
    pub fn constraint_names(&self) -> impl Iterator<Item = (&str, Relation)> {
        self.constraints
            .iter()
            .map(|c| (c.name.as_str(), c.relation))
    }

    /// Declares a variable whose `(i, j)` entry is `Σ coefficient · x_{first + s}`
    /// for the `(s, i, j, coefficient)` given.
    fn declare(
        &mut self,
        name: &str,
        kind: VariableKind,
        rows: usize,
        cols: usize,
        count: usize,
        entries: Vec<(usize, usize, usize)>,
    ) -> Expr {
        let first = self.num_scalars;
        self.num_scalars += count;
        self.variables.push(Variable {
            name: name.to_string(),
            kind,
            rows,
            cols,
            scalars: first..first + count,
        });
        let mut per_scalar: Vec<Vec<(usize, usize, f64)>> = vec![Vec::new(); count];
        for (s, i, j) in entries {
            per_scalar[s].push((i, j, 1.0));
        }
        let terms = per_scalar
            .into_iter()
            .enumerate()
            .map(|(s, t)| (first + s, Sparse::from_triplets(rows, cols, t)))
            .collect();
        Expr::ok(Affine {
            owner: Some(self.id),
            constant: Mat::zeros(rows, cols),
            terms,
        })
    }

    /// A scalar variable (1 × 1), e.g. `γ`.
    pub fn scalar(&mut self, name: &str) -> Expr {
        self.declare(name, VariableKind::Scalar, 1, 1, 1, vec![(0, 0, 0)])
    }

    /// A symmetric `n × n` variable, `n(n+1)/2` scalars (upper triangle, row by row).
    pub fn symmetric(&mut self, name: &str, n: usize) -> Expr {
        self.symmetric_pattern_impl(name, n, VariableKind::Symmetric, |_, _| true)
    }

    /// A symmetric `n × n` variable whose entry `(i, j)` is free iff
    /// `pattern(min(i,j), max(i,j))` is true, and zero otherwise.
    pub fn symmetric_pattern(
        &mut self,
        name: &str,
        n: usize,
        pattern: impl Fn(usize, usize) -> bool,
    ) -> Expr {
        self.symmetric_pattern_impl(name, n, VariableKind::SymmetricPattern, pattern)
    }

    fn symmetric_pattern_impl(
        &mut self,
        name: &str,
        n: usize,
        kind: VariableKind,
        pattern: impl Fn(usize, usize) -> bool,
    ) -> Expr {
        let mut entries = Vec::new();
        let mut s = 0;
        for i in 0..n {
            for j in i..n {
                if pattern(i, j) {
                    entries.push((s, i, j));
                    if i != j {
                        entries.push((s, j, i));
                    }
                    s += 1;
                }
            }
        }
        self.declare(name, kind, n, n, s, entries)
    }

    /// A full `rows × cols` variable, `rows·cols` scalars (row by row).
    pub fn full(&mut self, name: &str, rows: usize, cols: usize) -> Expr {
        self.full_pattern_impl(name, rows, cols, VariableKind::Full, |_, _| true)
    }

    /// A full `rows × cols` variable whose entry `(i, j)` is free iff
    /// `pattern(i, j)` is true, and zero otherwise.
    pub fn full_pattern(
        &mut self,
        name: &str,
        rows: usize,
        cols: usize,
        pattern: impl Fn(usize, usize) -> bool,
    ) -> Expr {
        self.full_pattern_impl(name, rows, cols, VariableKind::FullPattern, pattern)
    }

    fn full_pattern_impl(
        &mut self,
        name: &str,
        rows: usize,
        cols: usize,
        kind: VariableKind,
        pattern: impl Fn(usize, usize) -> bool,
    ) -> Expr {
        let mut entries = Vec::new();
        for i in 0..rows {
            for j in 0..cols {
                if pattern(i, j) {
                    entries.push((entries.len(), i, j));
                }
            }
        }
        let count = entries.len();
        self.declare(name, kind, rows, cols, count, entries)
    }

    /// A diagonal `n × n` variable, `n` scalars.
    pub fn diagonal(&mut self, name: &str, n: usize) -> Expr {
        let entries = (0..n).map(|i| (i, i, i)).collect();
        self.declare(name, VariableKind::Diagonal, n, n, n, entries)
    }

    /// A symmetric block-diagonal variable `diag(X₁, …, X_k)` with symmetric
    /// `Xᵢ` of the given orders; returns the whole matrix and its blocks.
    pub fn block_diagonal(&mut self, name: &str, orders: &[usize]) -> (Expr, Vec<Expr>) {
        let blocks: Vec<Expr> = orders
            .iter()
            .enumerate()
            .map(|(i, &n)| self.symmetric(&format!("{name}[{}]", i + 1), n))
            .collect();
        let refs: Vec<&Expr> = blocks.iter().collect();
        (Expr::block_diag(&refs), blocks)
    }

    fn owned(&self, expr: &Expr, context: &str) -> Result<Affine, LmiError> {
        let a = expr.affine().map_err(|e| e.within(context))?;
        if a.owner.is_some_and(|o| o != self.id) {
            return Err(LmiError::ForeignVariables {
                op: context.to_string(),
            });
        }
        Ok(a.clone())
    }

    /// Adds the named constraint `expr ⋈ 0`.  Matrix inequalities need a
    /// square expression that is symmetric to a relative 1e-12 (constant and
    /// every coefficient); it is then symmetrised exactly.
    pub fn constrain(
        &mut self,
        name: &str,
        expr: &Expr,
        relation: Relation,
    ) -> Result<(), LmiError> {
        let mut a = self.owned(expr, name)?;
        if relation.is_lmi() {
            let (r, c) = a.shape();
            if r != c {
                return Err(LmiError::BadShape {
                    op: format!("matrix inequality '{name}'"),
                    expected: "square",
                    shape: (r, c),
                }
                .within(name));
            }
            symmetrise(&mut a, name)?;
        }
        self.constraints.push(Constraint {
            name: name.to_string(),
            relation,
            expr: a,
        });
        Ok(())
    }

    /// `F ≺ 0`.
    pub fn negative_definite(&mut self, name: &str, f: &Expr) -> Result<(), LmiError> {
        self.constrain(name, f, Relation::NegativeDefinite)
    }

    /// `F ⪯ 0`.
    pub fn negative_semidefinite(&mut self, name: &str, f: &Expr) -> Result<(), LmiError> {
        self.constrain(name, f, Relation::NegativeSemidefinite)
    }

    /// `F ≻ 0`.
    pub fn positive_definite(&mut self, name: &str, f: &Expr) -> Result<(), LmiError> {
        self.constrain(name, f, Relation::PositiveDefinite)
    }

    /// `F ⪰ 0`.
    pub fn positive_semidefinite(&mut self, name: &str, f: &Expr) -> Result<(), LmiError> {
        self.constrain(name, f, Relation::PositiveSemidefinite)
    }

    /// `lhs ≤ rhs` entry by entry (scalar inequalities; any equal shapes).
    pub fn less_equal(&mut self, name: &str, lhs: &Expr, rhs: &Expr) -> Result<(), LmiError> {
        self.constrain(name, &(rhs - lhs), Relation::Nonnegative)
    }

    /// `lhs ≥ rhs` entry by entry.
    pub fn greater_equal(&mut self, name: &str, lhs: &Expr, rhs: &Expr) -> Result<(), LmiError> {
        self.constrain(name, &(lhs - rhs), Relation::Nonnegative)
    }

    /// `lhs = rhs` entry by entry (e.g. the structural constraint `C P = M C`).
    pub fn equal(&mut self, name: &str, lhs: &Expr, rhs: &Expr) -> Result<(), LmiError> {
        self.constrain(name, &(lhs - rhs), Relation::Zero)
    }

    /// `F(x)` of constraint `index` (in the order added) at the decision vector `x`.
    pub fn constraint_value(&self, index: usize, x: &[f64]) -> Result<Mat<f64>, LmiError> {
        let c = self
            .constraints
            .get(index)
            .ok_or_else(|| LmiError::BadShape {
                op: format!("constraint index {index}"),
                expected: "index below the number of constraints",
                shape: (self.constraints.len(), 1),
            })?;
        if x.len() != self.num_scalars {
            return Err(LmiError::mismatch(
                "constraint_value: decision vector",
                (x.len(), 1),
                (self.num_scalars, 1),
            ));
        }
        Ok(c.expr.evaluate(x))
    }

    fn set_objective(&mut self, f: &Expr, sense: Sense) -> Result<(), LmiError> {
        let a = self.owned(f, "objective")?;
        if a.shape() != (1, 1) {
            return Err(LmiError::BadShape {
                op: "objective".into(),
                expected: "1×1 (scalar)",
                shape: a.shape(),
            });
        }
        self.objective = Some(Objective { sense, expr: a });
        Ok(())
    }

    /// Minimise the 1 × 1 expression `f` (e.g. `γ`, or `tr(P)` via [`Expr::trace`]).
    pub fn minimise(&mut self, f: &Expr) -> Result<(), LmiError> {
        self.set_objective(f, Sense::Minimise)
    }

    /// Maximise the 1 × 1 expression `f`.
    pub fn maximise(&mut self, f: &Expr) -> Result<(), LmiError> {
        self.set_objective(f, Sense::Maximise)
    }
}

fn check_pair(v: f64, w: f64, scale: f64) -> Option<f64> {
    let d = (v - w).abs();
    (d > SYMMETRY_TOLERANCE * scale).then_some(d)
}

/// Checks `C = Cᵀ` and `Mₖ = Mₖᵀ` to a relative 1e-12, then replaces each by
/// its symmetric part so that the upper triangle represents it exactly.
fn symmetrise(a: &mut Affine, name: &str) -> Result<(), LmiError> {
    let n = a.constant.nrows();
    let scale = a.constant.norm_max().max(f64::MIN_POSITIVE);
    for j in 0..n {
        for i in 0..j {
            if let Some(d) = check_pair(a.constant[(i, j)], a.constant[(j, i)], scale) {
                return Err(LmiError::NotSymmetric {
                    constraint: name.to_string(),
                    row: i,
                    col: j,
                    difference: d,
                    variable: None,
                });
            }
            let v = 0.5 * (a.constant[(i, j)] + a.constant[(j, i)]);
            a.constant[(i, j)] = v;
            a.constant[(j, i)] = v;
        }
    }
    for (k, m) in &mut a.terms {
        let scale = m.max_abs();
        for &(i, j, v) in &m.entries {
            if i != j {
                if let Some(d) = check_pair(v, m.get(j, i), scale) {
                    return Err(LmiError::NotSymmetric {
                        constraint: name.to_string(),
                        row: i.min(j),
                        col: i.max(j),
                        difference: d,
                        variable: Some(*k),
                    });
                }
            }
        }
        *m = m.add_scaled(&m.transpose(), 1.0).scaled(0.5);
    }
    a.terms.retain(|(_, m)| !m.is_empty());
    Ok(())
}
