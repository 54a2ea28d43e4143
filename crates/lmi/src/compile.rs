//! Compilation of an LMI problem to the solver's SDPA form.
//!
//! After equality elimination `x = x₀ + N z` (see [`crate::elimination`]),
//! every inequality `F(x) ⋈ 0` with sign `σ` (`σ = −1` for `≺, ⪯`, `+1` for
//! `≻, ⪰, ≥`) becomes one slack block of the SDPA primal
//!
//! ```text
//!   Σⱼ zⱼ Fⱼ − F₀ ⪰ 0,   Fⱼ = σ Σₖ N_kj Mₖ,   F₀ = −σ (C + Σₖ x₀ₖ Mₖ) + ε I,
//! ```
//!
//! with `ε` = [`Settings::strict_margin`] for strict LMIs and `0` otherwise.
//! Without an objective the problem is a feasibility problem, solved like
//! LMI Lab's `feasp`: one extra variable `t` enters every strict LMI as
//! `σ F(x) + t I ⪰ 0`, the objective is `min t`, and `t ≥ −t_floor`
//! ([`Settings::feasibility_floor`]) keeps it bounded; the strict LMIs hold
//! iff `t* < 0` (reported feasible when `t* ≤ −ε`).
//!
//! Matrix inequalities larger than 1 × 1 get one dense PSD block each;
//! 1 × 1 inequalities, entrywise inequalities and the floor on `t` share one
//! diagonal (LP) block.  Only upper triangles are emitted.  Decision
//! directions `zⱼ` that occur in no inequality and not in the objective are
//! fixed at 0 and left out of the SDP (they would make its Schur complement
//! singular); one that occurs only in the objective makes the problem
//! unbounded.

use crate::elimination::{reduce, Reduction};
use crate::error::LmiError;
use crate::problem::{Constraint, Problem, Relation, Sense};
use crate::settings::Settings;
use lpvev_sdp::Block;

/// Where one constraint lives in the SDP.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Placement {
    /// Block index in the SDP.
    pub block: usize,
    /// First row of the constraint inside the block (0 for PSD blocks).
    pub offset: usize,
    /// Number of rows (`n` for an `n × n` LMI, `rows·cols` entries for an
    /// entrywise inequality).
    pub size: usize,
}

/// An LMI problem compiled to SDPA form, with what is needed to map a
/// solver point back to the decision variables.
#[derive(Clone, Debug)]
pub struct Compiled {
    pub(crate) sdp: lpvev_sdp::Problem,
    pub(crate) reduction: Reduction,
    /// Per constraint of the problem (in order); `None` for equalities.
    pub(crate) placements: Vec<Option<Placement>>,
    /// SDP variable index → index of `z`.
    pub(crate) columns: Vec<usize>,
    /// SDP variable index of the feasibility margin `t`.
    pub(crate) margin: Option<usize>,
    /// The shift ε applied to each constraint (0 for non-strict).
    pub(crate) shifts: Vec<f64>,
}

impl Compiled {
    /// The SDPA problem handed to the solver.
    pub fn sdp(&self) -> &lpvev_sdp::Problem {
        &self.sdp
    }

    /// Where constraint `index` (in the order added) sits, `None` for an equality.
    pub fn placement(&self, index: usize) -> Option<Placement> {
        self.placements.get(index).copied().flatten()
    }

    /// The shift `ε` imposed on constraint `index` (`σF(x) − εI ⪰ 0`).
    pub fn shift(&self, index: usize) -> f64 {
        self.shifts.get(index).copied().unwrap_or(0.0)
    }

    /// SDP variable index of the feasibility margin `t`, if any.
    pub fn margin_index(&self) -> Option<usize> {
        self.margin
    }

    /// Decision vector `x = x₀ + N z` of the problem at an SDP point `y`
    /// (`y.len()` = number of SDP variables).
    pub fn decision_vector(&self, y: &[f64]) -> Vec<f64> {
        let mut z = vec![0.0; self.reduction.num_free];
        for (col, &j) in self.columns.iter().enumerate() {
            z[j] = y[col];
        }
        self.reduction.expand(&z)
    }
}

/// The block structure of the SDP: one PSD block per matrix inequality
/// larger than 1 × 1, one shared diagonal block for the rest.
struct Layout {
    blocks: Vec<Block>,
    /// Per constraint, `None` for equalities.
    placements: Vec<Option<Placement>>,
    /// Index of the shared diagonal block (valid when it exists).
    diag_block: usize,
    /// Row of the floor `t ≥ −t_floor` in the diagonal block, for
    /// feasibility problems.
    floor_row: Option<usize>,
}

/// The SDP variables: the directions `zⱼ` that occur in an inequality,
/// their costs, and the margin `t` of a feasibility problem.
struct Columns {
    /// SDP variable index → index of `z`.
    columns: Vec<usize>,
    /// Index of `z` → SDP variable index (`usize::MAX` when left out).
    col_of: Vec<usize>,
    /// The cost vector of the SDP.
    c: Vec<f64>,
    /// SDP variable index of the margin `t`.
    margin: Option<usize>,
}

impl Problem {
    /// Eliminates the equalities and builds the SDPA problem (see the module
    /// documentation of `compile`).  Cost: linear in the number of nonzero
    /// coefficients, plus one SVD of the equality system if there is one.
    pub fn compile(&self, settings: &Settings) -> Result<Compiled, LmiError> {
        settings.validate()?;
        if self.num_scalars == 0 {
            return Err(LmiError::EmptyProblem("no decision variables".into()));
        }
        if self.constraints.is_empty() {
            return Err(LmiError::EmptyProblem("no constraints".into()));
        }
        let reduction = reduce(
            self.num_scalars,
            &self.constraints,
            settings.equality_rank_tolerance,
        )?;
        let feasibility =
            self.objective.is_none() && self.constraints.iter().any(|c| c.relation.is_strict());
        let layout = self.layout(feasibility);
        let cols = self.columns(&reduction, feasibility)?;
        if layout.blocks.is_empty() {
            // Only equalities: nothing for the solver to do.
            return Ok(Compiled {
                sdp: lpvev_sdp::Problem::new(vec![Block::Diagonal(1)], cols.c)?.finish(),
                reduction,
                placements: layout.placements,
                columns: cols.columns,
                margin: cols.margin,
                shifts: vec![0.0; self.constraints.len()],
            });
        }

        let mut sdp = lpvev_sdp::Problem::new(layout.blocks, cols.c)?;
        let mut shifts = vec![0.0; self.constraints.len()];
        for (ci, con) in self.constraints.iter().enumerate() {
            let Some(place) = layout.placements[ci] else {
                continue;
            };
            let eps = if con.relation.is_strict() && !feasibility {
                settings.strict_margin
            } else {
                0.0
            };
            shifts[ci] = eps;
            add_constraint(
                &mut sdp,
                con,
                place,
                eps,
                &reduction,
                &cols.col_of,
                cols.margin,
            )?;
        }
        if let (Some(t), Some(row)) = (cols.margin, layout.floor_row) {
            sdp.add_entry(t + 1, layout.diag_block, row, row, 1.0)?;
            sdp.add_entry(0, layout.diag_block, row, row, -settings.feasibility_floor)?;
        }
        Ok(Compiled {
            sdp: sdp.finish(),
            reduction,
            placements: layout.placements,
            columns: cols.columns,
            margin: cols.margin,
            shifts,
        })
    }

    /// The block layout (module doc): PSD blocks in constraint order, then
    /// the diagonal block with the 1 × 1 and entrywise constraints and, for a
    /// feasibility problem, the floor row last.
    fn layout(&self, feasibility: bool) -> Layout {
        let mut blocks = Vec::new();
        let mut placements = Vec::with_capacity(self.constraints.len());
        let mut diag_rows = 0usize;
        let mut diag_members = Vec::new();
        for (ci, c) in self.constraints.iter().enumerate() {
            let (r, cols) = c.expr.shape();
            match c.relation {
                Relation::Zero => placements.push(None),
                rel if rel.is_lmi() && r > 1 => {
                    placements.push(Some(Placement {
                        block: blocks.len(),
                        offset: 0,
                        size: r,
                    }));
                    blocks.push(Block::Psd(r));
                }
                _ => {
                    let size = r * cols;
                    placements.push(Some(Placement {
                        block: usize::MAX,
                        offset: diag_rows,
                        size,
                    }));
                    diag_members.push(ci);
                    diag_rows += size;
                }
            }
        }
        let floor_row = feasibility.then(|| {
            diag_rows += 1;
            diag_rows - 1
        });
        let diag_block = blocks.len();
        if diag_rows > 0 {
            blocks.push(Block::Diagonal(diag_rows));
            for ci in diag_members {
                if let Some(p) = placements[ci].as_mut() {
                    p.block = diag_block;
                }
            }
        }
        Layout {
            blocks,
            placements,
            diag_block,
            floor_row,
        }
    }

    /// Which `z` directions matter, the objective in `z`, and the SDP
    /// variables; [`LmiError::Unbounded`] when the objective depends on a
    /// direction that no inequality constrains.
    fn columns(&self, reduction: &Reduction, feasibility: bool) -> Result<Columns, LmiError> {
        let nz = reduction.num_free;
        let mut used = vec![false; nz];
        for c in self
            .constraints
            .iter()
            .filter(|c| c.relation != Relation::Zero)
        {
            for (k, _) in &c.expr.terms {
                for &(j, _) in &reduction.basis[*k] {
                    used[j] = true;
                }
            }
        }
        let mut cz = vec![0.0; nz];
        if let Some(obj) = &self.objective {
            let s = match obj.sense {
                Sense::Minimise => 1.0,
                Sense::Maximise => -1.0,
            };
            for (k, m) in &obj.expr.terms {
                let fk = m.get(0, 0);
                for &(j, n) in &reduction.basis[*k] {
                    cz[j] += s * fk * n;
                }
            }
        }
        let cz_scale = cz.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if let Some(j) = (0..nz).find(|&j| !used[j] && cz[j].abs() > 1e-14 * cz_scale) {
            let name = self.scalar_name(reduction, j);
            return Err(LmiError::Unbounded(format!(
                "the objective depends on {name}, which occurs in no inequality constraint"
            )));
        }
        let columns: Vec<usize> = (0..nz).filter(|&j| used[j]).collect();
        let mut col_of = vec![usize::MAX; nz];
        for (col, &j) in columns.iter().enumerate() {
            col_of[j] = col;
        }
        let mut c: Vec<f64> = columns.iter().map(|&j| cz[j]).collect();
        let margin = feasibility.then(|| {
            c.push(1.0);
            c.len() - 1
        });
        Ok(Columns {
            columns,
            col_of,
            c,
            margin,
        })
    }

    /// A readable name for the reduced coordinate `zⱼ`.
    fn scalar_name(&self, reduction: &Reduction, j: usize) -> String {
        let k = reduction
            .basis
            .iter()
            .position(|row| row.iter().any(|&(jj, _)| jj == j));
        match k.and_then(|k| {
            self.variables
                .iter()
                .find(|v| v.scalars.contains(&k))
                .map(|v| (k, v))
        }) {
            Some((k, v)) => format!("variable '{}' (scalar {})", v.name, k - v.scalars.start + 1),
            None => format!("reduced coordinate {j}"),
        }
    }
}

/// Emits the entries of one inequality at `place`:
/// `F₀ = −σ (C + Σ x₀ₖ Mₖ) + ε I` and `Fⱼ = σ Σₖ N_kj Mₖ` (upper triangle
/// of a PSD block, the entries in row-major order down a diagonal block),
/// and the margin `t` on the diagonal of a strict one.
fn add_constraint(
    sdp: &mut lpvev_sdp::Problem,
    con: &Constraint,
    place: Placement,
    eps: f64,
    reduction: &Reduction,
    col_of: &[usize],
    margin: Option<usize>,
) -> Result<(), LmiError> {
    let sigma = con.relation.sign();
    let a = &con.expr;
    let (r, cols) = a.shape();
    let is_psd = con.relation.is_lmi() && r > 1;
    let slot = |i: usize, j: usize| -> Option<(usize, usize)> {
        if is_psd {
            (i <= j).then_some((i, j))
        } else {
            let d = place.offset + i * cols + j;
            Some((d, d))
        }
    };
    // F₀ = −σ (C + Σ x₀ₖ Mₖ) + ε I
    let mut c0 = a.constant.clone();
    for (k, m) in &a.terms {
        let x0 = reduction.x0[*k];
        if x0 != 0.0 {
            m.add_to_dense(&mut c0, x0);
        }
    }
    for i in 0..r {
        for j in 0..cols {
            let mut v = -sigma * c0[(i, j)];
            if i == j {
                v += eps;
            }
            if v != 0.0 {
                if let Some((p, q)) = slot(i, j) {
                    sdp.add_entry(0, place.block, p, q, v)?;
                }
            }
        }
    }
    // Fⱼ = σ Σₖ N_kj Mₖ
    for (k, m) in &a.terms {
        for &(j, n) in &reduction.basis[*k] {
            let col = col_of[j];
            for &(i, jj, v) in &m.entries {
                if let Some((p, q)) = slot(i, jj) {
                    sdp.add_entry(col + 1, place.block, p, q, sigma * n * v)?;
                }
            }
        }
    }
    if let (Some(t), true) = (margin, con.relation.is_strict()) {
        for i in 0..r {
            if let Some((p, q)) = slot(i, i) {
                sdp.add_entry(t + 1, place.block, p, q, 1.0)?;
            }
        }
    }
    Ok(())
}
