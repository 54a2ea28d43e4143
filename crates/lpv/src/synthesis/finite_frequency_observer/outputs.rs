//! The measured outputs of the finite-frequency observer on the uncertain
//! bicycle (docs/theory/ch3.md#measurements): the nominal output map and
//! its stiffness-uncertain part in the factorisation of (3.7), and the
//! augmented error system with `p` outputs and measurement noise.

use faer::Mat;

use super::UncertainBicycle;
use crate::error::LpvError;
use crate::lti::StateSpace;
use crate::model::{Measurement, MeasurementSet};

/// The output map at `ρ₁ = 1/vx`: `y = (C̄ + N E_C) x + (D̄ + N E_D F₂) δ + W v`
/// with `ΔC = E_C N̄ F₁` (`F₁ = I₂`) and `ΔD = E_D N̄ F₂` (`F₂ = [1 1]ᵀ`).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct OutputData {
    /// `C̄` (`p × 2`, nominal stiffnesses).
    pub(super) c: Mat<f64>,
    /// `E_C` (`p × 2`, the stiffness deviations).
    pub(super) ec: Mat<f64>,
    /// `D̄` (`p × 1`).
    pub(super) d: Mat<f64>,
    /// `E_D` (`p × 2`, first column `Δc_f/m` for `a_y`, second zero).
    pub(super) ed: Mat<f64>,
    /// `W` (`p × n_v`): `diag(w)` when some weight is positive, else `p × 0`.
    pub(super) w: Mat<f64>,
}

impl OutputData {
    /// Whether the map is the book's `C = [0 1]` without noise or
    /// uncertainty (the design then takes the book's code path exactly).
    pub(super) fn is_book_output(&self) -> bool {
        self.c.nrows() == 1
            && self.c[(0, 0)] == 0.0
            && self.c[(0, 1)] == 1.0
            && self.w.ncols() == 0
            && self.ec.norm_max() == 0.0
            && self.ed.norm_max() == 0.0
            && self.d.norm_max() == 0.0
    }
}

/// `a_y` of docs/theory/ch1.md#measurements with the stiffnesses `c₁`, `c₂`:
/// the row `[−(c₁ + c₂)/m, (c₂ l_r − c₁ l_f) ρ₁/m]` and the feedthrough `c₁/m`.
fn ay_row(model: &UncertainBicycle, c1: f64, c2: f64, rho1: f64) -> ([f64; 2], f64) {
    let m = model.m;
    (
        [-(c1 + c2) / m, (c2 * model.lr - c1 * model.lf) * rho1 / m],
        c1 / m,
    )
}

/// The output data of `set` at `ρ₁`.
pub(super) fn output_data(model: &UncertainBicycle, set: &MeasurementSet, rho1: f64) -> OutputData {
    let p = set.len();
    let nv = if set.has_noise() { p } else { 0 };
    let mut c = Mat::zeros(p, 2);
    let mut ec = Mat::zeros(p, 2);
    let mut d = Mat::zeros(p, 1);
    let mut ed = Mat::zeros(p, 2);
    for (k, o) in set.outputs().iter().enumerate() {
        match o.quantity {
            Measurement::YawRate => c[(k, 1)] = 1.0,
            Measurement::LateralAcceleration => {
                let (row, dd) = ay_row(model, model.cf, model.cr, rho1);
                let (drow, ddd) = ay_row(model, model.dcf, model.dcr, rho1);
                c[(k, 0)] = row[0];
                c[(k, 1)] = row[1];
                d[(k, 0)] = dd;
                ec[(k, 0)] = drow[0];
                ec[(k, 1)] = drow[1];
                ed[(k, 0)] = ddd;
            }
        }
    }
    let noise = set.noise_matrix();
    OutputData {
        c,
        ec,
        d,
        ed,
        w: Mat::from_fn(p, nv, |i, j| noise[(i, j)]),
    }
}

/// The frozen augmented system `ξ = [e; x]`, input `[δ; v]`, `z = β − β̂`
/// at the speed `vx` and the uncertainty value `n` (docs/theory/ch3.md#measurements):
///
/// ```text
///   ė = (Ā − L C̄) e + (A − Ā − L (C − C̄)) x + (B − B̄ − L (D − D̄)) δ − L W v,
///   ẋ = A x + B δ.
/// ```
pub(super) fn augmented(
    model: &UncertainBicycle,
    set: &MeasurementSet,
    l: &Mat<f64>,
    vx: f64,
    n: f64,
) -> Result<StateSpace, LpvError> {
    let (abar, bbar) = model.matrices(vx, 0.0);
    let (a, b) = model.matrices(vx, n);
    let out = output_data(model, set, 1.0 / vx);
    let p = out.c.nrows();
    let nv = out.w.ncols();
    // L M for a p-row M, summed in output order (one term for p = 1).
    let lm = |m: &Mat<f64>, i: usize, j: usize| {
        let mut s = 0.0;
        for k in 0..p {
            s += l[(i, k)] * m[(k, j)];
        }
        s
    };
    let dc = Mat::from_fn(p, 2, |i, j| n * out.ec[(i, j)]);
    let dd = Mat::from_fn(p, 1, |i, _| n * out.ed[(i, 0)]);
    let aa = Mat::from_fn(4, 4, |i, j| match (i < 2, j < 2) {
        (true, true) => abar[(i, j)] - lm(&out.c, i, j),
        (true, false) => a[(i, j - 2)] - abar[(i, j - 2)] - lm(&dc, i, j - 2),
        (false, true) => 0.0,
        (false, false) => a[(i - 2, j - 2)],
    });
    let bb = Mat::from_fn(4, 1 + nv, |i, j| match (i < 2, j == 0) {
        (true, true) => b[(i, 0)] - bbar[(i, 0)] - lm(&dd, i, 0),
        (true, false) => -lm(&out.w, i, j - 1),
        (false, true) => b[(i - 2, 0)],
        (false, false) => 0.0,
    });
    let g = Mat::from_fn(1, 4, |_, j| if j == 0 { 1.0 } else { 0.0 });
    Ok(StateSpace::new(aa, bb, g, Mat::zeros(1, 1 + nv))?)
}
