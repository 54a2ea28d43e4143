//! The known-input feedthrough of a measurement (docs/theory/ch1.md#measurements):
//! a measured output such as the lateral acceleration contains the known
//! input directly, `y = C x + D u + …` with `D(η) = Σⱼ ηⱼ Dⱼ`.  The
//! observers' innovation is then `y − C x̂ − D u`; every observer block of
//! this crate takes it as its measurement `y − D(η) u`, so the blocks
//! themselves are unchanged (and a block without feedthrough pays nothing).

use crate::blend::Mat;
use crate::error::RtError;
use crate::real::{all_finite, Real};

/// `y − D(η) u` with `D(η) = Σⱼ ηⱼ Dⱼ` (`NY × NU` per vertex).  Errors:
/// [`RtError::NonFinite`] for a non-finite `η`, `u`, `y` or `Dⱼ`,
/// [`RtError::Overflow`] for a non-finite result.  Cost `NV·NY·NU`
/// multiply-adds.
pub fn remove_feedthrough<R: Real, const NY: usize, const NU: usize, const NV: usize>(
    d: &[Mat<R, NY, NU>; NV],
    eta: &[R; NV],
    u: &[R; NU],
    y: &[R; NY],
) -> Result<[R; NY], RtError> {
    if !(all_finite(eta)
        && all_finite(u)
        && all_finite(y)
        && d.iter().all(|m| m.iter().all(|r| all_finite(r))))
    {
        return Err(RtError::NonFinite);
    }
    let mut out = *y;
    for (dj, &e) in d.iter().zip(eta) {
        for (o, row) in out.iter_mut().zip(dj) {
            let mut s = R::ZERO;
            for (&dij, &uj) in row.iter().zip(u) {
                s += dij * uj;
            }
            *o -= e * s;
        }
    }
    if all_finite(&out) {
        Ok(out)
    } else {
        Err(RtError::Overflow)
    }
}
