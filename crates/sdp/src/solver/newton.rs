//! The Newton system of the embedding and its solution through the Schur
//! complement, with iterative refinement on the full system.

use super::cone::{BlockMat, Scaling};
use super::factor::SchurSolver;
use super::ipm::{Ipm, Residuals};
use super::ops::{apply_a, apply_at, combine, dot, inner_blocks, scaled};

pub(super) struct Direction {
    pub(super) dx: Vec<f64>,
    pub(super) ds: Vec<BlockMat>,
    pub(super) dy: Vec<BlockMat>,
    pub(super) dtau: f64,
    pub(super) dkappa: f64,
}

/// Right-hand side of the linear Newton system (see [`Ipm::solve_reduced`]).
pub(super) struct NewtonRhs {
    pub(super) r1: Vec<f64>,
    pub(super) r2: Vec<BlockMat>,
    pub(super) r3: f64,
    pub(super) r4: Vec<BlockMat>,
    pub(super) r5: f64,
}

impl NewtonRhs {
    pub(super) fn norm(&self) -> f64 {
        (dot(&self.r1, &self.r1)
            + self.r2.iter().map(BlockMat::norm_sq).sum::<f64>()
            + self.r3 * self.r3
            + self.r4.iter().map(BlockMat::norm_sq).sum::<f64>()
            + self.r5 * self.r5)
            .sqrt()
    }
}

impl Direction {
    pub(super) fn add(&mut self, o: &Direction) {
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

/// Quantities fixed for one iteration: the `Δτ` column of the reduced system.
pub(super) struct TauColumn {
    pub(super) g: Vec<f64>,
    pub(super) dy_g: Vec<BlockMat>,
    pub(super) denom: f64,
}

impl Ipm<'_> {
    pub(super) fn tau_column(&self, scalings: &[Scaling], chol: &SchurSolver) -> Option<TauColumn> {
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
    pub(super) fn direction(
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
    pub(super) fn solve_reduced(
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
    pub(super) fn newton_residual(
        &self,
        scalings: &[Scaling],
        rhs: &NewtonRhs,
        d: &Direction,
    ) -> NewtonRhs {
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
}
