//! The full-order gain-scheduled dynamic controller (5.25), its online
//! form (5.42) and the closed loop (5.26)–(5.27).
//!
//! ```text
//!   x̂̇ = Σᵢⱼ hᵢ hⱼ A_kij x̂ + Σⱼ hⱼ B_kj y,    u = Σⱼ hⱼ C_kj x̂ + D_k y,
//! ```
//!
//! `i` is the plant vertex (through `A₀ᵢ`, `E₁ᵢ`), `j` the controller
//! vertex; all `A_kij` are independent (docs/theory/ch5.md#controller, index convention).

use faer::Mat;

use super::plant::OutputFeedbackPlant;
use crate::error::LpvError;
use crate::lti::StateSpace;
use crate::polytope::{blend, SchedulingMap};

/// The vertex matrices of (5.25) and the scheduling map that blends them.
#[derive(Clone, Debug, PartialEq)]
pub struct DynamicController {
    /// `A_kij`, indexed `[i][j]` (from 0), each n_k×n_k.
    pub ak: Vec<Vec<Mat<f64>>>,
    /// `B_kj`, each n_k×n_y.
    pub bk: Vec<Mat<f64>>,
    /// `C_kj`, each m×n_k.
    pub ck: Vec<Mat<f64>>,
    /// `D_k`, m×n_y (not scheduled).
    pub dk: Mat<f64>,
    /// The map giving `h(θ)`.
    pub map: SchedulingMap,
}

/// The frozen controller `(A_k, B_k, C_k, D_k)` of (5.42).
#[derive(Clone, Debug, PartialEq)]
pub struct FrozenController {
    /// `Σᵢⱼ hᵢ hⱼ A_kij`.
    pub ak: Mat<f64>,
    /// `Σⱼ hⱼ B_kj`.
    pub bk: Mat<f64>,
    /// `Σⱼ hⱼ C_kj`.
    pub ck: Mat<f64>,
    /// `D_k`.
    pub dk: Mat<f64>,
}

impl DynamicController {
    /// (5.42) at weights `h`.
    pub fn at_weights(&self, eta: &[f64]) -> FrozenController {
        let n = self.ak.len();
        let mut ak = Mat::<f64>::zeros(self.ak[0][0].nrows(), self.ak[0][0].ncols());
        for i in 0..n {
            for j in 0..n {
                ak += faer::Scale(eta[i] * eta[j]) * &self.ak[i][j];
            }
        }
        FrozenController {
            ak,
            bk: blend(&self.bk, eta),
            ck: blend(&self.ck, eta),
            dk: self.dk.clone(),
        }
    }

    /// (5.42) at the measured parameters `θ` (e.g. `[vx]`), weights from
    /// the map (out-of-range values are an error, see
    /// [`SchedulingMap::weights`]).
    pub fn at(&self, theta: &[f64]) -> Result<FrozenController, LpvError> {
        Ok(self.at_weights(&self.map.weights(theta)?))
    }

    /// The controller with its output scaled, `C_kj → s C_kj`, `D_k → s D_k`:
    /// a controller designed for [`OutputFeedbackPlant::with_input_scale`]`(s)`
    /// becomes the same closed loop for the unscaled plant.
    pub fn with_output_scale(&self, s: f64) -> Self {
        let mut c = self.clone();
        for ck in &mut c.ck {
            *ck = faer::Scale(s) * &*ck;
        }
        c.dk = faer::Scale(s) * &self.dk;
        c
    }

    /// Controller order `n_k`.
    pub fn order(&self) -> usize {
        self.ak[0][0].nrows()
    }
}

/// The frozen closed loop (5.26)–(5.27) at weights `h` and constant
/// uncertainty `Λ = λ I`, from `d` to `z = [C₂ x; w_u u]` (the effort row
/// only when `effort_weight > 0`, X5.1 of docs/theory/ch5.md#regularisation):
///
/// ```text
///   Ā = [A(h, λ) + B D_k C₁   B C_k]     B̄ = [B₁]     C̄ = [C₂          0    ]
///       [B_k C₁               A_k  ],         [0 ],         [w_u D_k C₁   w_u C_k].
/// ```
///
/// Built from the frozen scheduled controller (5.42), which equals the
/// double sum `Σᵢⱼ hᵢ hⱼ Ā_ij` of (5.26).
pub fn closed_loop(
    plant: &OutputFeedbackPlant,
    controller: &DynamicController,
    eta: &[f64],
    lambda: f64,
    effort_weight: f64,
) -> Result<StateSpace, LpvError> {
    let (n, m, nd, _, nz, _) = plant.dims();
    let k = controller.at_weights(eta);
    let nk = k.ak.nrows();
    let a = plant.a_at(eta, lambda);
    let (b, c1, c2) = (plant.b(), plant.c1(), plant.c2());
    let a11 = &a + b * &k.dk * c1;
    let a12 = b * &k.ck;
    let a21 = &k.bk * c1;
    let abar = Mat::from_fn(n + nk, n + nk, |r, c| match (r < n, c < n) {
        (true, true) => a11[(r, c)],
        (true, false) => a12[(r, c - n)],
        (false, true) => a21[(r - n, c)],
        (false, false) => k.ak[(r - n, c - n)],
    });
    let bbar = Mat::from_fn(
        n + nk,
        nd,
        |r, c| {
            if r < n {
                plant.b1()[(r, c)]
            } else {
                0.0
            }
        },
    );
    let rows = nz + if effort_weight > 0.0 { m } else { 0 };
    let u_x = faer::Scale(effort_weight) * (&k.dk * c1);
    let u_xk = faer::Scale(effort_weight) * &k.ck;
    let cbar = Mat::from_fn(rows, n + nk, |r, c| match (r < nz, c < n) {
        (true, true) => c2[(r, c)],
        (true, false) => 0.0,
        (false, true) => u_x[(r - nz, c)],
        (false, false) => u_xk[(r - nz, c - n)],
    });
    Ok(StateSpace::new(abar, bbar, cbar, Mat::zeros(rows, nd))?)
}
