//! Cross-check backend: solves an SDPA-form [`Problem`] with Clarabel
//! (Goulart & Chen, "Clarabel: an interior-point solver for conic programs
//! with quadratic objectives", 2024).
//!
//! Clarabel solves
//!
//! ```text
//!  minimise   ½ xᵀPx + qᵀx   subject to   A x + s = b,   s ∈ K
//!  maximise  −½ xᵀPx − bᵀz   subject to   P x + q + Aᵀz = 0,   z ∈ K*
//! ```
//!
//! and (P) of [`crate::problem`] is mapped to it with P = 0, q = c,
//! A = −[svec F₁ … svec Fₘ], b = −svec F₀, so that s = svec F(x), one
//! `PSDTriangleConeT(n)` per PSD block and one `NonnegativeConeT(n)` per
//! diagonal block.  `svec` is Clarabel's convention: the upper triangle by
//! columns, off-diagonal entries scaled by √2, so that svec(X)ᵀsvec(Y) =
//! tr(XY).  Clarabel's dual z then satisfies ⟨Fᵢ, smat z⟩ = cᵢ and
//! −bᵀz = tr(F₀ smat z): Y = smat z is the dual matrix of (D).
//!
//! Chordal decomposition is disabled: with it, clarabel 0.11.1 reports
//! `Solved` at 18.08 on SDPLIB control1 (published optimum 17.78463).

use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SupportedConeT};
use faer::Mat;

/// Clarabel's own status, as its [`ClarabelReport`] gives it.
pub use clarabel::solver::SolverStatus;

use crate::reference::PointAccuracy;
use crate::solver::Equilibration;
use crate::{Block, BlockSparse, BlockValue, Info, Problem, Settings, Solution, Status};

/// Why Clarabel refused the problem before iterating.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ClarabelError {
    /// Clarabel's setup refused the settings or the data (its message).
    #[error("clarabel rejected the settings or the problem data: {0}")]
    Setup(String),
}

/// Solves `problem` with Clarabel (see the module documentation for the
/// mapping).  A problem Clarabel refuses to set up is reported as
/// [`Status::NumericalError`] with zero iterates; use [`try_solve`] to get
/// the reason.
///
/// `info.solve_seconds` is the wall-clock time of the whole call: building
/// Clarabel's data, its setup (equilibration, KKT symbolic factorisation)
/// and its iterations.
pub fn solve(problem: &Problem, settings: &Settings) -> Solution {
    try_solve(problem, settings).unwrap_or_else(|_| zero_solution(problem))
}

/// As [`solve`], but returns Clarabel's setup error instead of a
/// [`Status::NumericalError`] solution.
///
/// Status mapping: `Solved`, `AlmostSolved` → [`Status::Optimal`];
/// `PrimalInfeasible`, `AlmostPrimalInfeasible` → [`Status::PrimalInfeasible`]
/// (Y normalised to tr(F₀Y) = 1); `DualInfeasible`, `AlmostDualInfeasible`
/// → [`Status::DualInfeasible`] (x normalised to cᵀx = −1, `s` = Σ xᵢFᵢ);
/// `MaxIterations`, `MaxTime` → [`Status::MaxIterations`]; anything else →
/// [`Status::NumericalError`].
pub fn try_solve(problem: &Problem, settings: &Settings) -> Result<Solution, ClarabelError> {
    solve_reported(problem, settings).map(|(solution, _)| solution)
}

/// Clarabel's own account of the point it returned: its status before it is
/// mapped to a [`Status`], and the accuracy measures its termination test
/// used (Clarabel's `DefaultInfo`), with the full tolerances it held them to.
///
/// In Clarabel's form (module documentation) with x, s, z its returned
/// point, `res_primal` = ‖Ax + s − b‖ / max(1, ‖b‖∞ + ‖x‖ + ‖s‖) and
/// `res_dual` = ‖Aᵀz + q‖ / max(1, ‖q‖∞ + ‖x‖ + ‖z‖) (Euclidean norms but
/// for the two ∞-norms), and `Solved` means gap (absolute or relative) and
/// both residuals below the full tolerances.
#[derive(Clone, Debug, PartialEq)]
pub struct ClarabelReport {
    /// Clarabel's status: `Solved`, `PrimalInfeasible` and `DualInfeasible`
    /// claim full accuracy, the `Almost…` variants only the reduced one.
    pub status: SolverStatus,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Its primal cost qᵀx (cᵀx of (P)).
    pub cost_primal: f64,
    /// Its dual cost −bᵀz (tr(F₀Y) of (D)).
    pub cost_dual: f64,
    /// |`cost_primal` − `cost_dual`|.
    pub gap_abs: f64,
    /// `gap_abs` / max(1, min(|`cost_primal`|, |`cost_dual`|)).
    pub gap_rel: f64,
    /// Its relative primal residual (see the type's documentation).
    pub res_primal: f64,
    /// Its relative dual residual (see the type's documentation).
    pub res_dual: f64,
    /// The absolute primal residual ‖F(x) − S‖ that `res_primal` stands
    /// for: `res_primal` · max(1, ‖b‖∞ + ‖x‖ + ‖s‖).
    pub primal_residual_norm: f64,
    /// The absolute dual residual ‖(tr(Fᵢ Y) − cᵢ)ᵢ‖ that `res_dual` stands
    /// for: `res_dual` · max(1, ‖q‖∞ + ‖x‖ + ‖z‖).
    pub dual_residual_norm: f64,
    /// ‖x‖ of the returned point.
    pub x_norm: f64,
    /// ‖z‖ = ‖Y‖ (Frobenius) of the returned point.
    pub z_norm: f64,
    /// The full tolerance on `gap_abs`.
    pub tol_gap_abs: f64,
    /// The full tolerance on `gap_rel`.
    pub tol_gap_rel: f64,
    /// The full tolerance on `res_primal` and `res_dual`.
    pub tol_feas: f64,
}

impl ClarabelReport {
    /// Whether Clarabel claims full accuracy (`Solved`, `PrimalInfeasible`
    /// or `DualInfeasible`; not an `Almost…` status nor a failure).
    pub fn full_accuracy(&self) -> bool {
        matches!(
            self.status,
            SolverStatus::Solved | SolverStatus::PrimalInfeasible | SolverStatus::DualInfeasible
        )
    }

    /// Whether the reported measures meet the full tolerances of an optimum
    /// (the test behind `Solved`).
    pub fn meets_full_tolerances(&self) -> bool {
        (self.gap_abs < self.tol_gap_abs || self.gap_rel < self.tol_gap_rel)
            && self.res_primal < self.tol_feas
            && self.res_dual < self.tol_feas
    }

    /// What the report claims about p*, in the terms of [`PointAccuracy`]:
    /// its costs, the absolute residuals it stands for and the norms of its
    /// point.
    pub fn claimed_accuracy(&self) -> PointAccuracy {
        PointAccuracy {
            primal_objective: self.cost_primal,
            dual_objective: self.cost_dual,
            primal_residual: self.primal_residual_norm,
            dual_residual: self.dual_residual_norm,
            x_norm: self.x_norm,
            y_norm: self.z_norm,
        }
    }
}

/// The verdict of [`cross_check`].
#[derive(Clone, Debug, PartialEq)]
pub enum CrossCheck {
    /// Clarabel does not claim full accuracy, or the built-in solver no
    /// optimum (the reason): nothing is asserted.
    NotComparable(String),
    /// Both claim an optimum and the intervals their claims prove for p*
    /// overlap (the two intervals, built-in first).
    Agree {
        /// The built-in solver's interval for p*.
        builtin: (f64, f64),
        /// Clarabel's interval for p*.
        clarabel: (f64, f64),
    },
    /// Both claim an optimum and the intervals are disjoint: one of the two
    /// claims is false (or an optimal pair is more than twice as large as
    /// both solvers' points, see [`cross_check`]).
    Disagree {
        /// The built-in solver's interval for p*.
        builtin: (f64, f64),
        /// Clarabel's interval for p*.
        clarabel: (f64, f64),
    },
}

/// Compares the built-in solver's `builtin` with Clarabel's `clarabel` (and
/// its `report`) on `problem`, asserting only what each claims.
///
/// Comparable only when Clarabel reports `Solved` (not `AlmostSolved`) and
/// the built-in solver `Optimal`; the latter also at reduced accuracy
/// (`info.reduced_accuracy`), since its interval is built from the
/// residuals it reports, whatever tolerance they met, so that its own
/// claims are held to.  Each claim then proves an interval for p*
/// ([`PointAccuracy::bounds`]): Clarabel's from its reported costs and the
/// absolute residuals its `res_primal`, `res_dual` stand for
/// ([`ClarabelReport::claimed_accuracy`]), the built-in solver's from its
/// reported objectives and unscaled residuals ([`PointAccuracy::claimed`]).
/// The unknown ‖x*‖ and ‖Y*‖ are taken as twice the larger of the two
/// solvers' ‖x‖ and ‖Y‖, and rounding is allowed 1e-12 relative.  The two
/// agree iff the intervals overlap, so the tolerance is what the two
/// solvers' own gaps and residuals justify, wide on a degenerate problem
/// and tight on a well-posed one.
pub fn cross_check(
    problem: &Problem,
    builtin: &Solution,
    clarabel: &Solution,
    report: &ClarabelReport,
) -> CrossCheck {
    if report.status != SolverStatus::Solved {
        return CrossCheck::NotComparable(format!(
            "clarabel reports {:?}, not full accuracy",
            report.status
        ));
    }
    if builtin.status != Status::Optimal {
        return CrossCheck::NotComparable(format!(
            "the built-in solver reports {:?}",
            builtin.status
        ));
    }
    let theirs = report.claimed_accuracy();
    let Some(ours) = PointAccuracy::claimed(problem, builtin) else {
        return CrossCheck::NotComparable(
            "the built-in solution does not match the problem's blocks".into(),
        );
    };
    // Clarabel's own point enters only through the norms that estimate the
    // optimal pair's.
    let (x_measured, y_measured) =
        PointAccuracy::of(problem, &clarabel.x, &clarabel.y, &clarabel.s)
            .map_or((0.0, 0.0), |m| (m.x_norm, m.y_norm));
    let x_bound = 2.0 * ours.x_norm.max(theirs.x_norm).max(x_measured);
    let y_bound = 2.0 * ours.y_norm.max(theirs.y_norm).max(y_measured);
    let builtin_bounds = ours.bounds(x_bound, y_bound);
    let clarabel_bounds = theirs.bounds(x_bound, y_bound);
    let slack = 1e-12
        * 1f64
            .max(ours.primal_objective.abs())
            .max(theirs.primal_objective.abs());
    if builtin_bounds.0 <= clarabel_bounds.1 + slack
        && clarabel_bounds.0 <= builtin_bounds.1 + slack
    {
        CrossCheck::Agree {
            builtin: builtin_bounds,
            clarabel: clarabel_bounds,
        }
    } else {
        CrossCheck::Disagree {
            builtin: builtin_bounds,
            clarabel: clarabel_bounds,
        }
    }
}

/// As [`try_solve`], with Clarabel's own [`ClarabelReport`] of its result.
pub fn solve_reported(
    problem: &Problem,
    settings: &Settings,
) -> Result<(Solution, ClarabelReport), ClarabelError> {
    let start = Instant::now();
    let layout = Layout::new(problem.blocks());
    let data = ConicData::new(problem, &layout);

    let m = problem.num_vars();
    let p = CscMatrix::<f64>::zeros((m, m));
    let clarabel = clarabel_settings(settings);
    let (tol_gap_abs, tol_gap_rel, tol_feas) = (
        clarabel.tol_gap_abs,
        clarabel.tol_gap_rel,
        clarabel.tol_feas,
    );
    let mut solver = DefaultSolver::new(&p, problem.c(), &data.a, &data.b, &data.cones, clarabel)
        .map_err(|e| ClarabelError::Setup(e.to_string()))?;
    solver.solve();
    let sol = &solver.solution;
    let report = {
        let info = &solver.info;
        let inf_norm = |v: &[f64]| v.iter().fold(0f64, |a, x| a.max(x.abs()));
        let (x_norm, s_norm, z_norm) = (norm(&sol.x), norm(&sol.s), norm(&sol.z));
        ClarabelReport {
            status: sol.status,
            iterations: sol.iterations,
            cost_primal: info.cost_primal,
            cost_dual: info.cost_dual,
            gap_abs: info.gap_abs,
            gap_rel: info.gap_rel,
            res_primal: info.res_primal,
            res_dual: info.res_dual,
            primal_residual_norm: info.res_primal * 1f64.max(inf_norm(&data.b) + x_norm + s_norm),
            dual_residual_norm: info.res_dual * 1f64.max(inf_norm(problem.c()) + x_norm + z_norm),
            x_norm,
            z_norm,
            tol_gap_abs,
            tol_gap_rel,
            tol_feas,
        }
    };

    let status = match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Status::Optimal,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            Status::PrimalInfeasible
        }
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => Status::DualInfeasible,
        SolverStatus::MaxIterations | SolverStatus::MaxTime => Status::MaxIterations,
        _ => Status::NumericalError,
    };

    let mut x = sol.x.clone();
    let mut z = sol.z.clone();
    let mut s = sol.s.clone();
    match status {
        Status::PrimalInfeasible => {
            // Farkas: Aᵀz = 0, bᵀz < 0  ⇒  tr(F₀ Y) = −bᵀz > 0; scale it to 1.
            let f0y = -dot(&data.b, &z);
            if f0y > 0.0 {
                z.iter_mut().for_each(|v| *v /= f0y);
            }
        }
        Status::DualInfeasible => {
            // qᵀx < 0 and −A x ∈ K  ⇒  Σ xᵢFᵢ ⪰ 0; scale to cᵀx = −1.
            let cx = -dot(problem.c(), &x);
            if cx > 0.0 {
                x.iter_mut().for_each(|v| *v /= cx);
            }
            s = data.a_times(&x).iter().map(|v| -v).collect();
        }
        _ => {}
    }

    let y = layout.unpack(&z);
    let s = layout.unpack(&s);
    let primal_objective = dot(problem.c(), &x);
    let dual_objective = block_inner(problem.f0(), &y);
    let residuals = Residuals::new(problem, &x, &y, &s);
    let info = Info {
        iterations: sol.iterations as usize,
        solve_seconds: start.elapsed().as_secs_f64(),
        primal_residual: residuals.primal_equilibrated,
        dual_residual: residuals.dual_equilibrated,
        primal_residual_unscaled: residuals.primal,
        dual_residual_unscaled: residuals.dual,
        relative_gap: (primal_objective - dual_objective).abs()
            / 1f64.max(primal_objective.abs()).max(dual_objective.abs()),
        reduced_accuracy: sol.status == SolverStatus::AlmostSolved,
    };
    Ok((
        Solution {
            status,
            x,
            y,
            s,
            primal_objective,
            dual_objective,
            info,
        },
        report,
    ))
}

/// Clarabel settings from ours: same tolerances (full and reduced; Clarabel's
/// `AlmostSolved` is our `reduced_accuracy`), iteration and time limits and
/// step fraction; chordal decomposition off.
fn clarabel_settings(settings: &Settings) -> DefaultSettings<f64> {
    DefaultSettings {
        max_iter: u32::try_from(settings.max_iterations).unwrap_or(u32::MAX),
        time_limit: settings.time_limit.unwrap_or(f64::INFINITY),
        verbose: settings.verbose,
        max_step_fraction: settings.step_fraction,
        tol_gap_abs: settings.tol_gap_abs,
        tol_gap_rel: settings.tol_gap_rel,
        tol_feas: settings.tol_feas,
        tol_infeas_abs: settings.tol_infeas,
        tol_infeas_rel: settings.tol_infeas,
        reduced_tol_gap_abs: settings.reduced_tol_gap_abs,
        reduced_tol_gap_rel: settings.reduced_tol_gap_rel,
        reduced_tol_feas: settings.reduced_tol_feas,
        chordal_decomposition_enable: false,
        ..DefaultSettings::default()
    }
}

/// Where each block of the problem sits in Clarabel's stacked slack vector.
struct Layout {
    blocks: Vec<Block>,
    offsets: Vec<usize>,
    len: usize,
}

impl Layout {
    fn new(blocks: &[Block]) -> Self {
        let mut offsets = Vec::with_capacity(blocks.len());
        let mut len = 0;
        for b in blocks {
            offsets.push(len);
            len += match *b {
                Block::Psd(n) => n * (n + 1) / 2,
                Block::Diagonal(n) => n,
            };
        }
        Layout {
            blocks: blocks.to_vec(),
            offsets,
            len,
        }
    }

    /// Row of entry `(row, col)`, `row ≤ col`, of block `block`, and the
    /// factor (1 or √2) that svec applies to it.
    fn index(&self, block: usize, row: usize, col: usize) -> (usize, f64) {
        let off = self.offsets[block];
        match self.blocks[block] {
            Block::Psd(_) => {
                let scale = if row == col {
                    1.0
                } else {
                    std::f64::consts::SQRT_2
                };
                (off + col * (col + 1) / 2 + row, scale)
            }
            Block::Diagonal(_) => (off + row, 1.0),
        }
    }

    /// smat per block: the symmetric block-diagonal matrix whose svec is `v`.
    fn unpack(&self, v: &[f64]) -> Vec<BlockValue> {
        self.blocks
            .iter()
            .zip(&self.offsets)
            .map(|(b, &off)| match *b {
                Block::Psd(n) => {
                    let mut m = Mat::<f64>::zeros(n, n);
                    for col in 0..n {
                        for row in 0..=col {
                            let w = v[off + col * (col + 1) / 2 + row];
                            if row == col {
                                m[(row, col)] = w;
                            } else {
                                let w = w * std::f64::consts::FRAC_1_SQRT_2;
                                m[(row, col)] = w;
                                m[(col, row)] = w;
                            }
                        }
                    }
                    BlockValue::Psd(m)
                }
                Block::Diagonal(n) => BlockValue::Diagonal(v[off..off + n].to_vec()),
            })
            .collect()
    }
}

/// A, b and the cones of Clarabel's form.
struct ConicData {
    a: CscMatrix<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

impl ConicData {
    fn new(problem: &Problem, layout: &Layout) -> Self {
        let mut b = vec![0.0; layout.len];
        for (k, f) in &problem.f0().parts {
            for &(i, j, v) in &f.entries {
                let (r, scale) = layout.index(*k, i, j);
                b[r] = -scale * v;
            }
        }

        let m = problem.num_vars();
        let nnz: usize = problem.constraints().iter().map(|f| f.nnz()).sum();
        let mut colptr = Vec::with_capacity(m + 1);
        let mut rowval = Vec::with_capacity(nnz);
        let mut nzval = Vec::with_capacity(nnz);
        let mut column: Vec<(usize, f64)> = Vec::new();
        colptr.push(0);
        for fi in problem.constraints() {
            column.clear();
            for (k, f) in &fi.parts {
                for &(i, j, v) in &f.entries {
                    let (r, scale) = layout.index(*k, i, j);
                    column.push((r, -scale * v));
                }
            }
            // Blocks are stored row-major within the upper triangle; svec is by columns.
            column.sort_unstable_by_key(|e| e.0);
            rowval.extend(column.iter().map(|e| e.0));
            nzval.extend(column.iter().map(|e| e.1));
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(layout.len, m, colptr, rowval, nzval);

        let cones = problem
            .blocks()
            .iter()
            .map(|b| match *b {
                Block::Psd(n) => SupportedConeT::PSDTriangleConeT(n),
                Block::Diagonal(n) => SupportedConeT::NonnegativeConeT(n),
            })
            .collect();
        ConicData { a, b, cones }
    }

    /// A x.
    fn a_times(&self, x: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.a.m];
        for (col, &xc) in x.iter().enumerate() {
            for p in self.a.colptr[col]..self.a.colptr[col + 1] {
                out[self.a.rowval[p]] += self.a.nzval[p] * xc;
            }
        }
        out
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(u, v)| u * v).sum()
}

/// The residuals of [`Info`] at (x, Y, S), both on the original data and on
/// the problem equilibrated as the built-in solver does (Fᵢ scaled to unit
/// Frobenius norm, F₀ and c divided by max(1, ‖·‖)), so that the two
/// backends report comparable numbers.
struct Residuals {
    primal: f64,
    dual: f64,
    primal_equilibrated: f64,
    dual_equilibrated: f64,
}

impl Residuals {
    fn new(problem: &Problem, x: &[f64], y: &[BlockValue], s: &[BlockValue]) -> Self {
        // R = F(x) − S, per block.
        let mut r: Vec<Mat<f64>> = problem
            .blocks()
            .iter()
            .zip(s)
            .map(|(b, sb)| {
                let n = b.size();
                Mat::from_fn(n, n, |i, j| -sb.get(i, j))
            })
            .collect();
        let mut add = |scale: f64, f: &BlockSparse| {
            for (k, part) in &f.parts {
                for &(i, j, v) in &part.entries {
                    r[*k][(i, j)] += scale * v;
                    if i != j {
                        r[*k][(j, i)] += scale * v;
                    }
                }
            }
        };
        add(-1.0, problem.f0());
        for (xi, fi) in x.iter().zip(problem.constraints()) {
            add(*xi, fi);
        }
        let r_norm = r.iter().map(|m| m.norm_l2().powi(2)).sum::<f64>().sqrt();

        // tr(Fᵢ Y) − cᵢ and the equilibration d, β, ζ.
        let rd: Vec<f64> = problem
            .constraints()
            .iter()
            .zip(problem.c())
            .map(|(fi, ci)| block_inner(fi, y) - ci)
            .collect();
        let Equilibration { d, beta, zeta } = Equilibration::of(problem);
        let norm_f0 = problem.f0().frobenius_norm();
        let dc: Vec<f64> = problem.c().iter().zip(&d).map(|(c, d)| c * d).collect();
        let rd_scaled: Vec<f64> = rd.iter().zip(&d).map(|(r, d)| r * d / zeta).collect();

        Residuals {
            primal: r_norm / (1.0 + norm_f0),
            dual: norm(&rd) / (1.0 + norm(problem.c())),
            primal_equilibrated: (r_norm / beta) / (1.0 + norm_f0 / beta),
            dual_equilibrated: norm(&rd_scaled) / (1.0 + norm(&dc) / zeta),
        }
    }
}

/// tr(F Y) for block-sparse F.
fn block_inner(f: &BlockSparse, y: &[BlockValue]) -> f64 {
    f.parts
        .iter()
        .map(|(k, part)| part.inner_with(|i, j| y[*k].get(i, j)))
        .sum()
}

fn norm(v: &[f64]) -> f64 {
    dot(v, v).sqrt()
}

/// All-zero iterate with [`Status::NumericalError`].
fn zero_solution(problem: &Problem) -> Solution {
    let zeros = || {
        problem
            .blocks()
            .iter()
            .map(|b| match *b {
                Block::Psd(n) => BlockValue::Psd(Mat::zeros(n, n)),
                Block::Diagonal(n) => BlockValue::Diagonal(vec![0.0; n]),
            })
            .collect()
    };
    Solution {
        status: Status::NumericalError,
        x: vec![0.0; problem.num_vars()],
        y: zeros(),
        s: zeros(),
        primal_objective: 0.0,
        dual_objective: 0.0,
        info: Info::default(),
    }
}

#[cfg(test)]
mod tests;
