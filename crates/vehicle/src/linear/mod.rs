//! Linear design models derived from [`VehicleParams`](crate::VehicleParams), so that a design and
//! the nonlinear plant share every parameter (`C_f = 2 cKy,f F_z,f0`, …).
//!
//! Matrices are plain row-major arrays; `lpvev-lpv` turns them into state-space
//! objects with `ss(&a, &b, &c, &d)`.

pub mod bicycle;
pub mod differential_steering;
pub mod path_following;

pub use bicycle::{
    bicycle, bicycle_steady_state, bicycle_steady_state_with_trail, Bicycle, SteadyState,
};
pub use differential_steering::{
    differential_steering, AligningSign, DifferentialSteering, Kappa1Mode,
};
pub use path_following::{path_following, PathFollowing};

/// A continuous-time linear model `ẋ = A x + B u` with named signals.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearModel<const N: usize, const M: usize> {
    /// State matrix.
    pub a: [[f64; N]; N],
    /// Input matrix.
    pub b: [[f64; M]; N],
    /// State names with units, e.g. `beta [rad]`.
    pub states: [&'static str; N],
    /// Input names with units.
    pub inputs: [&'static str; M],
}

impl<const N: usize, const M: usize> LinearModel<N, M> {
    /// Steady state `x = −A⁻¹ B u` for a constant input (Gaussian elimination
    /// with partial pivoting); `None` when A is singular.
    pub fn steady_state(&self, u: &[f64; M]) -> Option<[f64; N]> {
        let mut a = self.a;
        let mut rhs = [0.0; N];
        for (i, row) in self.b.iter().enumerate() {
            rhs[i] = -row.iter().zip(u).map(|(b, u)| b * u).sum::<f64>();
        }
        for col in 0..N {
            let piv = (col..N).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
            if a[piv][col].abs() < 1e-300 {
                return None;
            }
            a.swap(col, piv);
            rhs.swap(col, piv);
            let pivot_row = a[col];
            for row in col + 1..N {
                let f = a[row][col] / pivot_row[col];
                for (x, p) in a[row][col..].iter_mut().zip(&pivot_row[col..]) {
                    *x -= f * p;
                }
                rhs[row] -= f * rhs[col];
            }
        }
        let mut x = [0.0; N];
        for row in (0..N).rev() {
            let s: f64 = (row + 1..N).map(|k| a[row][k] * x[k]).sum();
            x[row] = (rhs[row] - s) / a[row][row];
        }
        Some(x)
    }
}
