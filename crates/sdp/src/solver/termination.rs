//! Termination tests: the objectives and relative residuals of the current
//! iterate on the unscaled problem, the Farkas tests of infeasibility, and
//! the merit that compares them with the tolerances.

use super::ipm::{Ipm, Measures, Residuals};
use super::ops::{apply_a, apply_at, dot, inner_blocks, norm, norm_blocks};
use crate::solution::Status;

impl Ipm<'_> {
    /// Objectives and residuals.  `pres`/`dres` are measured on the
    /// equilibrated problem (unit-norm `Fᵢ`), the quantities the method
    /// drives to zero; the unscaled residuals are reported alongside.
    pub(super) fn measure(&self, res: &Residuals) -> Measures {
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
    pub(super) fn infeasibility(&self) -> Option<Status> {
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
    pub(super) fn merit(m: &Measures, feas: f64, gap_abs: f64, gap_rel: f64) -> f64 {
        let gap = (m.gap / gap_abs).min(m.rel_gap / gap_rel);
        (m.pres / feas).max(m.dres / feas).max(gap)
    }
}
