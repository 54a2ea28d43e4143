//! The longest step that keeps `S`, `Y`, `τ` and `κ` in their cones.

use super::cone::{BlockMat, Scaling};
use super::ipm::Ipm;
use super::newton::Direction;

impl Ipm<'_> {
    pub(super) fn max_step(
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
}

pub(super) fn scaled_dirs(scalings: &[Scaling], dir: &Direction) -> (Vec<BlockMat>, Vec<BlockMat>) {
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
