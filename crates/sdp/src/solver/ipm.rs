//! The iteration of the homogeneous self-dual method: the iterate and its
//! residuals, the start `x = 0, S = Y = I, τ = κ = 1`, the loop that keeps
//! the best iterate, and the solution read off at the end (optimal point or
//! normalised Farkas certificate).

use super::cone::BlockMat;
use super::ops::{apply_a, apply_at, dense_blocks, dot, inner_blocks, norm, scaled};
use super::scaling::ScaledProblem;
use super::schur::SchurPlan;
use crate::problem::{Block, Problem};
use crate::solution::{BlockValue, Info, Solution, Status};
use crate::Settings;
use std::time::Instant;

#[derive(Clone)]
pub(super) struct Iterate {
    pub(super) x: Vec<f64>,
    pub(super) s: Vec<BlockMat>,
    pub(super) y: Vec<BlockMat>,
    pub(super) tau: f64,
    pub(super) kappa: f64,
}

pub(super) struct Residuals {
    pub(super) rx: Vec<f64>,
    pub(super) rz: Vec<BlockMat>,
    pub(super) rtau: f64,
}

/// Convergence measures of the current iterate on the unscaled problem.
#[derive(Clone, Copy, Default)]
pub(super) struct Measures {
    pub(super) pobj: f64,
    pub(super) dobj: f64,
    pub(super) pres: f64,
    pub(super) dres: f64,
    pub(super) pres_unscaled: f64,
    pub(super) dres_unscaled: f64,
    pub(super) gap: f64,
    pub(super) rel_gap: f64,
}

pub(super) struct Ipm<'a> {
    pub(super) sp: &'a ScaledProblem<'a>,
    pub(super) settings: &'a Settings,
    pub(super) plan: SchurPlan,
    /// F̂₀ of the scaled problem, dense per block.
    pub(super) f0: Vec<BlockMat>,
    /// F₀ of the original problem, dense per block.
    pub(super) f0_original: Vec<BlockMat>,
    pub(super) nu: f64,
    pub(super) it: Iterate,
    pub(super) measures: Measures,
    pub(super) norm_f0: f64,
    pub(super) norm_c: f64,
    pub(super) reduced_accuracy: bool,
}

impl<'a> Ipm<'a> {
    pub(super) fn new(sp: &'a ScaledProblem<'a>, settings: &'a Settings) -> Self {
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

    pub(super) fn p(&self) -> &Problem {
        &self.sp.p
    }

    pub(super) fn residuals(&self) -> Residuals {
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
    pub(super) fn unscaled(&self) -> (Vec<f64>, Vec<BlockMat>, Vec<BlockMat>) {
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

    pub(super) fn run(&mut self, start: Instant) -> (Status, usize) {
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

    pub(super) fn solution(&self, status: Status) -> Solution {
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
