//! One Mehrotra predictor–corrector iteration along Nesterov–Todd
//! directions: the affine-scaling predictor, the centring parameter
//! `σ = (1 − α_aff)³`, the second-order corrector and the update.

use super::cone::{jordan, BlockMat, Scaling};
use super::factor::SchurSolver;
use super::ipm::{Ipm, Residuals};
use super::ops::{inner_blocks, scaled};
use super::step_length::scaled_dirs;

impl Ipm<'_> {
    /// One predictor–corrector iteration; `Err` names the numerical failure.
    pub(super) fn step(&mut self, res: Residuals) -> Result<(), &'static str> {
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
}
