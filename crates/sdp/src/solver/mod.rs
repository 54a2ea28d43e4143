//! Homogeneous self-dual interior-point method for SDPA-form problems.
//!
//! With `s = F(x)` and `z = Y`, problem (P)/(D) of [`crate::problem`] is the
//! conic pair `min cᵀx s.t. 𝒜x − F₀ = S ∈ 𝒦` / `max ⟨F₀, Y⟩ s.t. 𝒜*Y = c,
//! Y ∈ 𝒦` (`𝒜x = Σ xᵢFᵢ`, `(𝒜*Y)ᵢ = ⟨Fᵢ, Y⟩`).  We solve its homogeneous
//! self-dual embedding (Ye, Todd & Mizuno 1994; Andersen, Roos & Terlaky
//! 2003)
//!
//! ```text
//!   r_x = −𝒜*Y + c τ          = 0
//!   r_z = −𝒜x + S + F₀ τ      = 0
//!   r_τ = cᵀx − ⟨F₀, Y⟩ + κ   = 0,     S, Y ⪰ 0,  τ, κ ≥ 0,  S∘Y = 0,  τκ = 0,
//! ```
//!
//! from `x = 0, S = Y = I, τ = κ = 1`.  At the limit either `τ > 0` and
//! `(x, S, Y)/τ` is optimal, or `κ > 0` and `Y` (resp. `x`) is a Farkas
//! certificate of primal (resp. dual) infeasibility.
//!
//! Each iteration takes a Mehrotra predictor–corrector step (Mehrotra 1992)
//! along Nesterov–Todd directions (see `solver/cone.rs`).  Eliminating `ΔS`, `ΔY`
//! and `Δκ` leaves the m × m Schur complement `M = 𝒜*(W⁻¹ · W⁻¹)𝒜` (see
//! `solver/schur.rs`), factored once per iteration by Cholesky (with a diagonal
//! regularisation fallback and iterative refinement) and solved for three
//! right-hand sides: the `Δτ` column (two solves, reused by predictor and
//! corrector) and one per step.
//!
//! Before solving, variables are scaled so every `Fᵢ` has unit Frobenius
//! norm, and `F₀`, `c` are divided by `max(1, ‖·‖)`; all tolerances are
//! checked on the unscaled problem.

mod cone;
mod dense;
mod schur;

use crate::problem::{Block, BlockSparse, Problem};
use crate::solution::{BlockValue, Info, Solution, Status};
use crate::Settings;
use cone::{jordan, BlockMat, Scaling};
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use schur::SchurPlan;
use std::time::Instant;

/// Solves `problem` (see the module documentation for the method).
///
/// Never panics on a valid [`Problem`]; numerical trouble is reported as
/// [`Status::NumericalError`] with the last iterate.
pub fn solve(problem: &Problem, settings: &Settings) -> Solution {
    let start = Instant::now();
    let scaled = ScaledProblem::new(problem);
    let mut solver = Ipm::new(&scaled, settings);
    let (status, iterations) = solver.run(start);
    let mut solution = solver.solution(status);
    solution.info.iterations = iterations;
    solution.info.solve_seconds = start.elapsed().as_secs_f64();
    solution
}

/// The problem after variable and data scaling, with the factors to undo it.
struct ScaledProblem<'a> {
    original: &'a Problem,
    p: Problem,
    /// `x_i = beta · d_i · x̂_i`.
    d: Vec<f64>,
    /// `F̂₀ = F₀ / beta`, `S = beta · Ŝ`.
    beta: f64,
    /// `ĉ = d ⊙ c / zeta`, `Y = zeta · Ŷ`.
    zeta: f64,
}

/// The scaling that equilibrates a problem: `F̂ᵢ = dᵢFᵢ` (unit Frobenius
/// norm), `F̂₀ = F₀/β`, `ĉ = d ⊙ c / ζ`, so that `x = β d ⊙ x̂`, `S = βŜ`,
/// `Y = ζŶ`.
pub(crate) struct Equilibration {
    pub d: Vec<f64>,
    pub beta: f64,
    pub zeta: f64,
}

impl Equilibration {
    pub(crate) fn of(p: &Problem) -> Self {
        let d: Vec<f64> =
            p.f.iter()
                .map(|fi| {
                    let n = fi.frobenius_norm();
                    if n > 0.0 {
                        1.0 / n
                    } else {
                        1.0
                    }
                })
                .collect();
        let beta = p.f0.frobenius_norm().max(1.0);
        let dc: Vec<f64> = p.c.iter().zip(&d).map(|(c, d)| c * d).collect();
        let zeta = norm(&dc).max(1.0);
        Equilibration { d, beta, zeta }
    }
}

impl<'a> ScaledProblem<'a> {
    fn new(original: &'a Problem) -> Self {
        let Equilibration { d, beta, zeta } = Equilibration::of(original);
        let mut p = original.clone();
        for (fi, di) in p.f.iter_mut().zip(&d) {
            scale_block_sparse(fi, *di);
        }
        scale_block_sparse(&mut p.f0, 1.0 / beta);
        p.c = p.c.iter().zip(&d).map(|(c, d)| c * d / zeta).collect();
        ScaledProblem {
            original,
            p,
            d,
            beta,
            zeta,
        }
    }
}

fn scale_block_sparse(f: &mut BlockSparse, alpha: f64) {
    for (_, s) in &mut f.parts {
        for e in &mut s.entries {
            e.2 *= alpha;
        }
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `Σ xᵢ Fᵢ` per block.
fn apply_a(p: &Problem, x: &[f64], template: &[BlockMat]) -> Vec<BlockMat> {
    let mut out: Vec<BlockMat> = template.iter().map(BlockMat::zeros_like).collect();
    for (xi, fi) in x.iter().zip(&p.f) {
        if *xi == 0.0 {
            continue;
        }
        for (b, s) in &fi.parts {
            out[b.to_owned()].add_sparse(*xi, s);
        }
    }
    out
}

/// `(⟨Fᵢ, Y⟩)ᵢ`.
fn apply_at(p: &Problem, y: &[BlockMat]) -> Vec<f64> {
    p.f.iter()
        .map(|fi| fi.parts.iter().map(|(b, s)| y[*b].inner_sparse(s)).sum())
        .collect()
}

fn norm_blocks(a: &[BlockMat]) -> f64 {
    a.iter().map(BlockMat::norm_sq).sum::<f64>().sqrt()
}

fn inner_blocks(a: &[BlockMat], b: &[BlockMat]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x.inner(y)).sum()
}

fn dense_blocks(p: &Problem, f: &BlockSparse) -> Vec<BlockMat> {
    let mut out: Vec<BlockMat> = p
        .blocks
        .iter()
        .map(|b| match *b {
            Block::Psd(n) => BlockMat::Psd(Mat::zeros(n, n)),
            Block::Diagonal(n) => BlockMat::Diag(vec![0.0; n]),
        })
        .collect();
    for (b, s) in &f.parts {
        out[*b].add_sparse(1.0, s);
    }
    out
}

fn combine(a: &[BlockMat], alpha: f64, b: &[BlockMat]) -> Vec<BlockMat> {
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            let mut z = x.clone();
            z.axpby(1.0, alpha, y);
            z
        })
        .collect()
}

#[derive(Clone)]
struct Iterate {
    x: Vec<f64>,
    s: Vec<BlockMat>,
    y: Vec<BlockMat>,
    tau: f64,
    kappa: f64,
}

struct Direction {
    dx: Vec<f64>,
    ds: Vec<BlockMat>,
    dy: Vec<BlockMat>,
    dtau: f64,
    dkappa: f64,
}

/// Right-hand side of the linear Newton system (see [`Ipm::solve_reduced`]).
struct NewtonRhs {
    r1: Vec<f64>,
    r2: Vec<BlockMat>,
    r3: f64,
    r4: Vec<BlockMat>,
    r5: f64,
}

impl NewtonRhs {
    fn norm(&self) -> f64 {
        (dot(&self.r1, &self.r1)
            + self.r2.iter().map(BlockMat::norm_sq).sum::<f64>()
            + self.r3 * self.r3
            + self.r4.iter().map(BlockMat::norm_sq).sum::<f64>()
            + self.r5 * self.r5)
            .sqrt()
    }
}

impl Direction {
    fn add(&mut self, o: &Direction) {
        for (a, b) in self.dx.iter_mut().zip(&o.dx) {
            *a += b;
        }
        for (a, b) in self.ds.iter_mut().zip(&o.ds) {
            a.axpby(1.0, 1.0, b);
        }
        for (a, b) in self.dy.iter_mut().zip(&o.dy) {
            a.axpby(1.0, 1.0, b);
        }
        self.dtau += o.dtau;
        self.dkappa += o.dkappa;
    }
}

struct Residuals {
    rx: Vec<f64>,
    rz: Vec<BlockMat>,
    rtau: f64,
}

/// Quantities fixed for one iteration: the `Δτ` column of the reduced system.
struct TauColumn {
    g: Vec<f64>,
    dy_g: Vec<BlockMat>,
    denom: f64,
}

/// Convergence measures of the current iterate on the unscaled problem.
#[derive(Clone, Copy, Default)]
struct Measures {
    pobj: f64,
    dobj: f64,
    pres: f64,
    dres: f64,
    pres_unscaled: f64,
    dres_unscaled: f64,
    gap: f64,
    rel_gap: f64,
}

struct Ipm<'a> {
    sp: &'a ScaledProblem<'a>,
    settings: &'a Settings,
    plan: SchurPlan,
    /// F̂₀ of the scaled problem, dense per block.
    f0: Vec<BlockMat>,
    /// F₀ of the original problem, dense per block.
    f0_original: Vec<BlockMat>,
    nu: f64,
    it: Iterate,
    measures: Measures,
    norm_f0: f64,
    norm_c: f64,
    reduced_accuracy: bool,
}

impl<'a> Ipm<'a> {
    fn new(sp: &'a ScaledProblem<'a>, settings: &'a Settings) -> Self {
        let p = &sp.p;
        let identity: Vec<BlockMat> = p
            .blocks
            .iter()
            .map(|b| match *b {
                Block::Psd(n) => BlockMat::identity_psd(n),
                Block::Diagonal(n) => BlockMat::identity_diag(n),
            })
            .collect();
        let it = Iterate {
            x: vec![0.0; p.num_vars()],
            s: identity.clone(),
            y: identity,
            tau: 1.0,
            kappa: 1.0,
        };
        Ipm {
            plan: SchurPlan::new(p),
            f0: dense_blocks(p, &p.f0),
            f0_original: dense_blocks(sp.original, &sp.original.f0),
            nu: p.degree() as f64,
            it,
            measures: Measures::default(),
            norm_f0: sp.original.f0.frobenius_norm(),
            norm_c: norm(&sp.original.c),
            reduced_accuracy: false,
            sp,
            settings,
        }
    }

    fn p(&self) -> &Problem {
        &self.sp.p
    }

    fn residuals(&self) -> Residuals {
        let p = self.p();
        let it = &self.it;
        let aty = apply_at(p, &it.y);
        let rx = aty.iter().zip(&p.c).map(|(a, c)| -a + c * it.tau).collect();
        let ax = apply_a(p, &it.x, &it.s);
        let rz =
            it.s.iter()
                .zip(&ax)
                .zip(&self.f0)
                .map(|((s, a), f0)| {
                    let mut r = s.clone();
                    r.axpby(1.0, -1.0, a);
                    r.axpby(1.0, it.tau, f0);
                    r
                })
                .collect();
        let rtau = dot(&p.c, &it.x) - inner_blocks(&self.f0, &it.y) + it.kappa;
        Residuals { rx, rz, rtau }
    }

    /// The current iterate mapped back to the unscaled problem, divided by τ.
    fn unscaled(&self) -> (Vec<f64>, Vec<BlockMat>, Vec<BlockMat>) {
        let sp = self.sp;
        let it = &self.it;
        let x =
            it.x.iter()
                .zip(&sp.d)
                .map(|(x, d)| x * d * sp.beta / it.tau)
                .collect();
        let s = it.s.iter().map(|b| scaled(b, sp.beta / it.tau)).collect();
        let y = it.y.iter().map(|b| scaled(b, sp.zeta / it.tau)).collect();
        (x, s, y)
    }

    /// Objectives and residuals.  `pres`/`dres` are measured on the
    /// equilibrated problem (unit-norm `Fᵢ`), the quantities the method
    /// drives to zero; the unscaled residuals are reported alongside.
    fn measure(&self, res: &Residuals) -> Measures {
        let orig = self.sp.original;
        let (x, s, y) = self.unscaled();
        let pobj = dot(&orig.c, &x);
        let f0 = &self.f0_original;
        let dobj = inner_blocks(f0, &y);
        let ax = apply_a(orig, &x, &s);
        let mut pres_sq = 0.0;
        for ((a, f0b), sb) in ax.iter().zip(f0).zip(&s) {
            let mut r = a.clone();
            r.axpby(1.0, -1.0, f0b);
            r.axpby(1.0, -1.0, sb);
            pres_sq += r.norm_sq();
        }
        let aty = apply_at(orig, &y);
        let dres_v: Vec<f64> = aty.iter().zip(&orig.c).map(|(a, c)| a - c).collect();
        let gap = (pobj - dobj).abs();
        let p = self.p();
        let tau = self.it.tau;
        Measures {
            pobj,
            dobj,
            pres: norm_blocks(&res.rz) / tau / (1.0 + p.f0.frobenius_norm()),
            dres: norm(&res.rx) / tau / (1.0 + norm(&p.c)),
            pres_unscaled: pres_sq.sqrt() / (1.0 + self.norm_f0),
            dres_unscaled: norm(&dres_v) / (1.0 + self.norm_c),
            gap,
            rel_gap: gap / 1f64.max(pobj.abs()).max(dobj.abs()),
        }
    }

    /// Farkas tests on the scaled iterate (unit-norm `Fᵢ`, so the ratios
    /// are scale free).
    fn infeasibility(&self) -> Option<Status> {
        let p = self.p();
        let it = &self.it;
        if it.tau >= it.kappa {
            return None;
        }
        let tol = self.settings.tol_infeas;
        let b_y = inner_blocks(&self.f0, &it.y);
        if b_y > 0.0 {
            let aty = apply_at(p, &it.y);
            if norm(&aty) <= tol * b_y {
                return Some(Status::PrimalInfeasible);
            }
        }
        let c_x = dot(&p.c, &it.x);
        if c_x < 0.0 {
            let ax = apply_a(p, &it.x, &it.s);
            let r: f64 = ax
                .iter()
                .zip(&it.s)
                .map(|(a, s)| {
                    let mut d = a.clone();
                    d.axpby(1.0, -1.0, s);
                    d.norm_sq()
                })
                .sum::<f64>()
                .sqrt();
            if r <= -tol * c_x {
                return Some(Status::DualInfeasible);
            }
        }
        None
    }

    /// How far `m` is from the tolerances `(feas, gap_abs, gap_rel)`: ≤ 1 means met.
    fn merit(m: &Measures, feas: f64, gap_abs: f64, gap_rel: f64) -> f64 {
        let gap = (m.gap / gap_abs).min(m.rel_gap / gap_rel);
        (m.pres / feas).max(m.dres / feas).max(gap)
    }

    fn run(&mut self, start: Instant) -> (Status, usize) {
        let max_iter = self.settings.max_iterations;
        let st = self.settings;
        // The best iterate seen, by the full-accuracy merit, is kept so that a
        // stall in the last iterations (loss of accuracy of the Schur
        // complement near the boundary) does not throw away a good point.
        let mut best: Option<(f64, Iterate, Measures)> = None;
        let mut outcome = (Status::MaxIterations, max_iter);
        for k in 0..=max_iter {
            let res = self.residuals();
            self.measures = self.measure(&res);
            if st.verbose {
                let m = &self.measures;
                eprintln!(
                    "{k:3} pobj {:+.8e} dobj {:+.8e} pres {:.1e} dres {:.1e} gap {:.1e} tau {:.1e} kappa {:.1e}",
                    m.pobj, m.dobj, m.pres, m.dres, m.rel_gap, self.it.tau, self.it.kappa
                );
            }
            let merit = Self::merit(&self.measures, st.tol_feas, st.tol_gap_abs, st.tol_gap_rel);
            if merit <= 1.0 {
                return (Status::Optimal, k);
            }
            if let Some(status) = self.infeasibility() {
                return (status, k);
            }
            if merit.is_finite() && best.as_ref().is_none_or(|b| merit < b.0) {
                best = Some((merit, self.it.clone(), self.measures));
            }
            if k == max_iter {
                break;
            }
            if let Some(limit) = st.time_limit {
                if start.elapsed().as_secs_f64() > limit {
                    outcome = (Status::MaxIterations, k);
                    break;
                }
            }
            if let Err(why) = self.step(res) {
                if st.verbose {
                    eprintln!("stopped: {why}");
                }
                outcome = (Status::NumericalError, k);
                break;
            }
        }
        if let Some((_, it, measures)) = best {
            let reduced = Self::merit(
                &measures,
                st.reduced_tol_feas,
                st.reduced_tol_gap_abs,
                st.reduced_tol_gap_rel,
            );
            self.it = it;
            self.measures = measures;
            if reduced <= 1.0 {
                self.reduced_accuracy = true;
                return (Status::Optimal, outcome.1);
            }
        }
        outcome
    }

    /// One predictor–corrector iteration; `Err` names the numerical failure.
    fn step(&mut self, res: Residuals) -> Result<(), &'static str> {
        let it = &self.it;
        let mu = (inner_blocks(&it.s, &it.y) + it.tau * it.kappa) / (self.nu + 1.0);
        let scalings: Vec<Scaling> =
            it.s.iter()
                .zip(&it.y)
                .map(|(s, y)| Scaling::new(s, y))
                .collect::<Option<_>>()
                .ok_or("iterate left the cone")?;
        let m = self.plan.assemble(&scalings);
        let chol = SchurSolver::new(m).ok_or("Schur complement not positive definite")?;
        if self.settings.verbose && chol.regularised {
            eprintln!("    Schur complement regularised");
        }
        let col = self
            .tau_column(&scalings, &chol)
            .ok_or("degenerate tau equation")?;

        // Predictor (affine scaling): ξ = −S, d_κ = τκ, η = 1.
        let xi_aff: Vec<BlockMat> = it.s.iter().map(|s| scaled(s, -1.0)).collect();
        let aff = self.direction(
            &scalings,
            &chol,
            &col,
            &res,
            &xi_aff,
            it.tau * it.kappa,
            1.0,
        );
        let (aff_scaled_s, aff_scaled_y) = scaled_dirs(&scalings, &aff);
        let alpha_aff = self
            .max_step(&scalings, &aff, &aff_scaled_s, &aff_scaled_y)
            .ok_or("step length failed")?
            .min(1.0);
        let sigma = (1.0 - alpha_aff).powi(3);

        // Corrector: d_s = Λ∘Λ + (R⁻¹ΔSₐR⁻ᵀ)∘(RᵀΔYₐR) − σμI.
        let xi: Vec<BlockMat> = scalings
            .iter()
            .zip(aff_scaled_s.iter().zip(&aff_scaled_y))
            .map(|(sc, (ds, dy))| {
                let mut d = sc.lambda_sq();
                d.axpby(1.0, 1.0, &jordan(ds, dy));
                d.add_identity(-sigma * mu);
                sc.complementarity_rhs(&d)
            })
            .collect();
        let dkappa = it.tau * it.kappa + aff.dtau * aff.dkappa - sigma * mu;
        let dir = self.direction(&scalings, &chol, &col, &res, &xi, dkappa, 1.0 - sigma);
        let (ss, sy) = scaled_dirs(&scalings, &dir);
        let alpha = (self.settings.step_fraction
            * self
                .max_step(&scalings, &dir, &ss, &sy)
                .ok_or("step length failed")?)
        .min(1.0);
        if self.settings.verbose {
            let (lo, hi) = scalings
                .iter()
                .flat_map(|sc| sc.lambda().iter().map(|l| l * l / mu))
                .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
                    (lo.min(v), hi.max(v))
                });
            eprintln!(
                "    mu {mu:.2e} sigma {sigma:.2e} alpha_aff {alpha_aff:.3} alpha {alpha:.3} centrality [{lo:.1e}, {hi:.1e}]"
            );
        }
        // NaN-safe: a NaN step length fails here too.
        if alpha.is_nan() || alpha <= 1e-12 {
            return Err("step length below 1e-12");
        }

        let it = &mut self.it;
        for (x, d) in it.x.iter_mut().zip(&dir.dx) {
            *x += alpha * d;
        }
        for (s, d) in it.s.iter_mut().zip(&dir.ds) {
            s.axpby(1.0, alpha, d);
        }
        for (y, d) in it.y.iter_mut().zip(&dir.dy) {
            y.axpby(1.0, alpha, d);
        }
        it.tau += alpha * dir.dtau;
        it.kappa += alpha * dir.dkappa;
        let finite =
            it.x.iter().all(|v| v.is_finite()) && it.tau.is_finite() && it.kappa.is_finite();
        if finite {
            Ok(())
        } else {
            Err("non-finite iterate")
        }
    }

    fn tau_column(&self, scalings: &[Scaling], chol: &SchurSolver) -> Option<TauColumn> {
        let p = self.p();
        let gf0g: Vec<BlockMat> = scalings
            .iter()
            .zip(&self.f0)
            .map(|(sc, f0)| sc.apply_inv(f0))
            .collect();
        let f0g = apply_at(p, &gf0g);
        let g1 = chol.solve(&f0g)?;
        let g2 = chol.solve(&p.c)?;
        let g: Vec<f64> = g1.iter().zip(&g2).map(|(a, b)| a - b).collect();
        let ag = apply_a(p, &g, &self.f0);
        let dy_g = gf0g
            .iter()
            .zip(scalings.iter().zip(&ag))
            .map(|(k, (sc, a))| {
                let mut d = k.clone();
                d.axpby(1.0, -1.0, &sc.apply_inv(a));
                d
            })
            .collect();
        let proj = (inner_blocks(&self.f0, &gf0g) - dot(&f0g, &g1)).max(0.0);
        let denom = -dot(&p.c, &g2) - proj - self.it.kappa / self.it.tau;
        (denom < 0.0 && denom.is_finite()).then_some(TauColumn { g, dy_g, denom })
    }

    /// Solves the Newton system for complementarity right-hand side `ξ`
    /// (`ΔS + WΔYW = ξ`), `τΔκ + κΔτ = −d_κ` and residual weight `η`, with
    /// iterative refinement on the full (unreduced) system.
    #[allow(clippy::too_many_arguments)]
    fn direction(
        &self,
        scalings: &[Scaling],
        chol: &SchurSolver,
        col: &TauColumn,
        res: &Residuals,
        xi: &[BlockMat],
        d_kappa: f64,
        eta: f64,
    ) -> Direction {
        let rhs = NewtonRhs {
            r1: res.rx.iter().map(|r| -eta * r).collect(),
            r2: res.rz.iter().map(|r| scaled(r, -eta)).collect(),
            r3: -eta * res.rtau,
            r4: xi.to_vec(),
            r5: -d_kappa,
        };
        let mut dir = self.solve_reduced(scalings, chol, col, &rhs);
        let rhs_norm = rhs.norm();
        let mut r = self.newton_residual(scalings, &rhs, &dir);
        let mut r_norm = r.norm();
        // Refine while it helps; a correction that increases the residual
        // (an inaccurate factorisation near the boundary) is discarded.
        for _ in 0..4 {
            if self.settings.verbose {
                eprintln!("    refine {:.2e}", r_norm / rhs_norm);
            }
            if r_norm.is_nan() || rhs_norm.is_nan() || r_norm <= 1e-14 * rhs_norm {
                break;
            }
            let mut trial = self.solve_reduced(scalings, chol, col, &r);
            trial.add(&dir);
            let r_trial = self.newton_residual(scalings, &rhs, &trial);
            let n_trial = r_trial.norm();
            if n_trial.is_nan() || n_trial >= 0.5 * r_norm {
                break;
            }
            dir = trial;
            r = r_trial;
            r_norm = n_trial;
        }
        dir
    }

    /// One solve of the linear Newton system
    ///
    /// ```text
    ///   −𝒜*ΔY + cΔτ = r₁,   −𝒜Δx + ΔS + F₀Δτ = r₂,   cᵀΔx − ⟨F₀,ΔY⟩ + Δκ = r₃,
    ///   ΔS + WΔYW = r₄,     κΔτ + τΔκ = r₅
    /// ```
    ///
    /// through the Schur complement.
    fn solve_reduced(
        &self,
        scalings: &[Scaling],
        chol: &SchurSolver,
        col: &TauColumn,
        rhs: &NewtonRhs,
    ) -> Direction {
        let p = self.p();
        let it = &self.it;
        // K = W⁻¹(r₄ − r₂)W⁻¹
        let k: Vec<BlockMat> = scalings
            .iter()
            .zip(rhs.r4.iter().zip(&rhs.r2))
            .map(|(sc, (r4, r2))| {
                let mut v = r4.clone();
                v.axpby(1.0, -1.0, r2);
                sc.apply_inv(&v)
            })
            .collect();
        let a = apply_at(p, &k);
        let mrhs: Vec<f64> = rhs.r1.iter().zip(&a).map(|(r, a)| r + a).collect();
        let pvec = chol
            .solve(&mrhs)
            .unwrap_or_else(|| vec![f64::NAN; mrhs.len()]);
        let ap = apply_a(p, &pvec, &k);
        let dy_p: Vec<BlockMat> = k
            .iter()
            .zip(scalings.iter().zip(&ap))
            .map(|(k, (sc, a))| {
                let mut d = k.clone();
                d.axpby(1.0, -1.0, &sc.apply_inv(a));
                d
            })
            .collect();
        let num = rhs.r3 - dot(&p.c, &pvec) + inner_blocks(&self.f0, &dy_p) - rhs.r5 / it.tau;
        let dtau = num / col.denom;
        let dx: Vec<f64> = pvec.iter().zip(&col.g).map(|(p, g)| p + g * dtau).collect();
        let dy = combine(&dy_p, dtau, &col.dy_g);
        // ΔS from the linear equation keeps the residual reduction exact.
        let adx = apply_a(p, &dx, &k);
        let ds = adx
            .iter()
            .zip(self.f0.iter().zip(&rhs.r2))
            .map(|(a, (f0, r2))| {
                let mut d = a.clone();
                d.axpby(1.0, -dtau, f0);
                d.axpby(1.0, 1.0, r2);
                d
            })
            .collect();
        let dkappa = (rhs.r5 - it.kappa * dtau) / it.tau;
        Direction {
            dx,
            ds,
            dy,
            dtau,
            dkappa,
        }
    }

    /// `rhs − J·dir` for the linear system of [`Ipm::solve_reduced`].
    fn newton_residual(&self, scalings: &[Scaling], rhs: &NewtonRhs, d: &Direction) -> NewtonRhs {
        let p = self.p();
        let it = &self.it;
        let aty = apply_at(p, &d.dy);
        let r1 = rhs
            .r1
            .iter()
            .zip(aty.iter().zip(&p.c))
            .map(|(r, (a, c))| r - (-a + c * d.dtau))
            .collect();
        let adx = apply_a(p, &d.dx, &d.ds);
        let r2 = rhs
            .r2
            .iter()
            .zip(adx.iter().zip(d.ds.iter().zip(&self.f0)))
            .map(|(r, (a, (ds, f0)))| {
                let mut v = r.clone();
                v.axpby(1.0, 1.0, a);
                v.axpby(1.0, -1.0, ds);
                v.axpby(1.0, -d.dtau, f0);
                v
            })
            .collect();
        let r3 = rhs.r3 - (dot(&p.c, &d.dx) - inner_blocks(&self.f0, &d.dy) + d.dkappa);
        let r4 = rhs
            .r4
            .iter()
            .zip(scalings.iter().zip(d.ds.iter().zip(&d.dy)))
            .map(|(r, (sc, (ds, dy)))| {
                let mut v = r.clone();
                v.axpby(1.0, -1.0, ds);
                v.axpby(1.0, -1.0, &sc.apply(dy));
                v
            })
            .collect();
        let r5 = rhs.r5 - (it.kappa * d.dtau + it.tau * d.dkappa);
        NewtonRhs { r1, r2, r3, r4, r5 }
    }

    fn max_step(
        &self,
        scalings: &[Scaling],
        dir: &Direction,
        scaled_s: &[BlockMat],
        scaled_y: &[BlockMat],
    ) -> Option<f64> {
        let mut alpha = f64::INFINITY;
        for (sc, (ds, dy)) in scalings.iter().zip(scaled_s.iter().zip(scaled_y)) {
            alpha = alpha.min(sc.max_step(ds)?).min(sc.max_step(dy)?);
        }
        if dir.dtau < 0.0 {
            alpha = alpha.min(-self.it.tau / dir.dtau);
        }
        if dir.dkappa < 0.0 {
            alpha = alpha.min(-self.it.kappa / dir.dkappa);
        }
        Some(alpha)
    }

    fn solution(&self, status: Status) -> Solution {
        let sp = self.sp;
        let it = &self.it;
        let to_values = |v: &[BlockMat]| -> Vec<BlockValue> {
            v.iter()
                .map(|b| match b {
                    BlockMat::Psd(m) => BlockValue::Psd(m.clone()),
                    BlockMat::Diag(d) => BlockValue::Diagonal(d.clone()),
                })
                .collect()
        };
        let m = self.measures;
        let info = Info {
            iterations: 0,
            solve_seconds: 0.0,
            primal_residual: m.pres,
            dual_residual: m.dres,
            relative_gap: m.rel_gap,
            primal_residual_unscaled: m.pres_unscaled,
            dual_residual_unscaled: m.dres_unscaled,
            reduced_accuracy: self.reduced_accuracy,
        };
        match status {
            Status::PrimalInfeasible => {
                // Y ⪰ 0 with 𝒜*Y ≈ 0, normalised to ⟨F₀, Y⟩ = 1 on the original data.
                let orig = sp.original;
                let t = inner_blocks(&self.f0_original, &it.y);
                let y: Vec<BlockMat> = it.y.iter().map(|b| scaled(b, 1.0 / t)).collect();
                Solution {
                    status,
                    x: vec![f64::NAN; orig.num_vars()],
                    y: to_values(&y),
                    s: to_values(&it.s.iter().map(|b| scaled(b, f64::NAN)).collect::<Vec<_>>()),
                    primal_objective: f64::INFINITY,
                    dual_objective: f64::INFINITY,
                    info,
                }
            }
            Status::DualInfeasible => {
                // 𝒜x ⪰ 0 with cᵀx = −1 on the original data.
                let orig = sp.original;
                let x0: Vec<f64> = it.x.iter().zip(&sp.d).map(|(x, d)| x * d).collect();
                let t = -dot(&orig.c, &x0);
                let x: Vec<f64> = x0.iter().map(|v| v / t).collect();
                let s = apply_a(orig, &x, &it.s);
                Solution {
                    status,
                    x,
                    y: to_values(&it.y.iter().map(|b| scaled(b, f64::NAN)).collect::<Vec<_>>()),
                    s: to_values(&s),
                    primal_objective: f64::NEG_INFINITY,
                    dual_objective: f64::NEG_INFINITY,
                    info,
                }
            }
            _ => {
                let (x, s, y) = self.unscaled();
                Solution {
                    status,
                    x,
                    y: to_values(&y),
                    s: to_values(&s),
                    primal_objective: m.pobj,
                    dual_objective: m.dobj,
                    info,
                }
            }
        }
    }
}

/// `a · b`.
fn scaled(b: &BlockMat, a: f64) -> BlockMat {
    let mut c = b.clone();
    c.scale(a);
    c
}

fn scaled_dirs(scalings: &[Scaling], dir: &Direction) -> (Vec<BlockMat>, Vec<BlockMat>) {
    let s = scalings
        .iter()
        .zip(&dir.ds)
        .map(|(sc, d)| sc.scale_primal(d))
        .collect();
    let y = scalings
        .iter()
        .zip(&dir.dy)
        .map(|(sc, d)| sc.scale_dual(d))
        .collect();
    (s, y)
}

/// Diagonal shift added to the equilibrated Schur complement (unit diagonal).
const STATIC_REGULARISATION: f64 = 1e-12;

/// Cholesky factorisation of the Schur complement, equilibrated by its
/// diagonal (`M̃ = D M D`, `D = diag(M)^{-1/2}`), with a diagonal
/// regularisation fallback; solves are refined against the unregularised `M`.
struct SchurSolver {
    m: Mat<f64>,
    d: Vec<f64>,
    llt: faer::linalg::solvers::Llt<f64>,
    regularised: bool,
}

impl SchurSolver {
    fn new(m: Mat<f64>) -> Option<Self> {
        let n = m.nrows();
        let d: Vec<f64> = (0..n)
            .map(|i| {
                let v = m[(i, i)];
                if v > 0.0 && v.is_finite() {
                    1.0 / v.sqrt()
                } else {
                    1.0
                }
            })
            .collect();
        let scaled = Mat::from_fn(n, n, |i, j| d[i] * m[(i, j)] * d[j]);
        // A small static regularisation of the equilibrated matrix bounds its
        // condition number near the optimum, where M becomes singular on
        // degenerate problems; refinement against the true M removes its effect
        // on well-determined directions.  Grown tenfold while Cholesky fails.
        let mut delta = STATIC_REGULARISATION;
        for attempt in 0..10 {
            let mut r = scaled.clone();
            for i in 0..n {
                r[(i, i)] += delta;
            }
            if let Ok(llt) = r.llt(Side::Lower) {
                return Some(SchurSolver {
                    m,
                    d,
                    llt,
                    regularised: attempt > 0,
                });
            }
            delta *= 10.0;
        }
        None
    }

    fn solve_scaled(&self, b: &Mat<f64>) -> Mat<f64> {
        let n = b.nrows();
        let mut x = Mat::from_fn(n, 1, |i, _| self.d[i] * b[(i, 0)]);
        self.llt.solve_in_place(x.as_mut());
        for i in 0..n {
            x[(i, 0)] *= self.d[i];
        }
        x
    }

    fn solve(&self, rhs: &[f64]) -> Option<Vec<f64>> {
        let n = rhs.len();
        let b = Mat::from_fn(n, 1, |i, _| rhs[i]);
        let mut x = self.solve_scaled(&b);
        let refinements = if self.regularised { 6 } else { 3 };
        for _ in 0..refinements {
            let r = &b - &self.m * &x;
            x += self.solve_scaled(&r);
        }
        let out: Vec<f64> = (0..n).map(|i| x[(i, 0)]).collect();
        out.iter().all(|v| v.is_finite()).then_some(out)
    }
}
