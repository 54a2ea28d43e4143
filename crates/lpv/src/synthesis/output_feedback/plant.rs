//! The design model of the dynamic output-feedback recipe, (5.21)–(5.23):
//!
//! ```text
//!   ẋ = Σᵢ hᵢ [(A₀ᵢ + H Λ E₁ᵢ) x + B u + B₁ d],   y = C₁ x,   z = C₂ x,   Λ = λ I,  |λ| ≤ 1,
//! ```
//!
//! with `h(θ)` from a [`SchedulingMap`] (chapter 5: `θ = vx`, the map
//! [`SchedulingMap::InverseSpeed`], exact because `A₀` and `ΔA` are affine
//! in `1/vx`).  `B` carries no uncertainty (docs/theory/ch5.md#uncertainty, Remark 5.2:
//! `ΔB = 0`).

use crate::polytope::check_matrix;
use faer::Mat;

use crate::error::LpvError;
use crate::polytope::{blend, SchedulingMap};

/// The polytopic plant with norm-bounded uncertainty of Theorems 5.1/5.2.
///
/// Dimensions: `A₀ᵢ` n×n, `B` n×m, `B₁` n×n_d, `C₁` n_y×n, `C₂` n_z×n,
/// `H` n×q, `E₁ᵢ` q×n; one `A₀ᵢ` and one `E₁ᵢ` per vertex of the map.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputFeedbackPlant {
    a0: Vec<Mat<f64>>,
    b: Mat<f64>,
    b1: Mat<f64>,
    c1: Mat<f64>,
    c2: Mat<f64>,
    h: Mat<f64>,
    e1: Vec<Mat<f64>>,
    map: SchedulingMap,
}

impl OutputFeedbackPlant {
    /// Validates every shape against `A₀₁` and `B` (errors name the field
    /// and the vertex, from 1; 0 for the vertex-independent matrices) and
    /// that there is one `A₀ᵢ`, `E₁ᵢ` per vertex of `map`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        a0: Vec<Mat<f64>>,
        b: Mat<f64>,
        b1: Mat<f64>,
        c1: Mat<f64>,
        c2: Mat<f64>,
        h: Mat<f64>,
        e1: Vec<Mat<f64>>,
        map: SchedulingMap,
    ) -> Result<Self, LpvError> {
        map.validate()?;
        let nv = map.nvertices();
        for (what, got) in [("A₀ᵢ matrices", a0.len()), ("E₁ᵢ matrices", e1.len())] {
            if got != nv {
                return Err(LpvError::Count {
                    what,
                    got,
                    expected: nv,
                });
            }
        }
        let n = a0[0].nrows();
        if n == 0 {
            return Err(LpvError::Count {
                what: "states of A₀₁",
                got: 0,
                expected: 1,
            });
        }
        let (m, nd, ny, nz, q) = (b.ncols(), b1.ncols(), c1.nrows(), c2.nrows(), h.ncols());
        for (i, (a, e)) in a0.iter().zip(&e1).enumerate() {
            check_matrix(i + 1, "A₀ᵢ", a, n, n)?;
            check_matrix(i + 1, "E₁ᵢ", e, q, n)?;
        }
        check_matrix(0, "B", &b, n, m)?;
        check_matrix(0, "B₁", &b1, n, nd)?;
        check_matrix(0, "C₁", &c1, ny, n)?;
        check_matrix(0, "C₂", &c2, nz, n)?;
        check_matrix(0, "H", &h, n, q)?;
        for (what, got) in [
            ("inputs (columns of B)", m),
            ("disturbances (columns of B₁)", nd),
            ("measurements (rows of C₁)", ny),
            ("performance outputs (rows of C₂)", nz),
        ] {
            if got == 0 {
                return Err(LpvError::Count {
                    what,
                    got,
                    expected: 1,
                });
            }
        }
        Ok(OutputFeedbackPlant {
            a0,
            b,
            b1,
            c1,
            c2,
            h,
            e1,
            map,
        })
    }

    /// `(n, m, n_d, n_y, n_z, q)`.
    pub fn dims(&self) -> (usize, usize, usize, usize, usize, usize) {
        (
            self.a0[0].nrows(),
            self.b.ncols(),
            self.b1.ncols(),
            self.c1.nrows(),
            self.c2.nrows(),
            self.h.ncols(),
        )
    }

    /// Number of scheduling vertices.
    pub fn nvertices(&self) -> usize {
        self.a0.len()
    }
    /// `A₀ᵢ` (from 0).
    pub fn a0(&self, i: usize) -> &Mat<f64> {
        &self.a0[i]
    }
    /// `E₁ᵢ` (from 0).
    pub fn e1(&self, i: usize) -> &Mat<f64> {
        &self.e1[i]
    }
    /// `B`.
    pub fn b(&self) -> &Mat<f64> {
        &self.b
    }
    /// `B₁`.
    pub fn b1(&self) -> &Mat<f64> {
        &self.b1
    }
    /// `C₁` (measurement).
    pub fn c1(&self) -> &Mat<f64> {
        &self.c1
    }
    /// `C₂` (performance).
    pub fn c2(&self) -> &Mat<f64> {
        &self.c2
    }
    /// `H`.
    pub fn h(&self) -> &Mat<f64> {
        &self.h
    }
    /// The scheduling map.
    pub fn map(&self) -> &SchedulingMap {
        &self.map
    }

    /// The same plant with the input scaled, `B → s B` (the controller
    /// output in units of `1/s` of the original: docs/theory/ch5.md#algorithm (step 2) uses
    /// `s = 1000`, u in kN·m).
    pub fn with_input_scale(&self, s: f64) -> Self {
        let mut p = self.clone();
        p.b = faer::Scale(s) * &self.b;
        p
    }

    /// The frozen plant matrix `Σᵢ hᵢ (A₀ᵢ + λ H E₁ᵢ)` at weights `h` and a
    /// constant uncertainty `Λ = λ I`.
    pub fn a_at(&self, eta: &[f64], lambda: f64) -> Mat<f64> {
        let a = blend(&self.a0, eta);
        let e = blend(&self.e1, eta);
        a + faer::Scale(lambda) * (&self.h * &e)
    }
}

impl crate::model::DifferentialSteeringParams {
    /// The polytopic design plant (5.23) with `y = z = r` on the speed
    /// range `[v_min, v_max]`: vertices at `v_max`, `v_min` with the nominal
    /// stiffnesses, `B₁ = I₂`, the factorisation `H`, `E₁ᵢ` of (5.22).
    pub fn design_plant(&self, v_min: f64, v_max: f64) -> Result<OutputFeedbackPlant, LpvError> {
        let mut a0 = Vec::new();
        let mut e1 = Vec::new();
        let mut b = None;
        for vx in [v_max, v_min] {
            let (a, bv) = self.matrices(vx, self.cf, self.cr);
            a0.push(a);
            b = Some(bv);
            e1.push(self.e1(vx));
        }
        let b = b.unwrap_or_else(|| Mat::zeros(2, 1));
        let c = Self::c();
        OutputFeedbackPlant::new(
            a0,
            b,
            Mat::identity(2, 2),
            c.clone(),
            c,
            Self::h(),
            e1,
            SchedulingMap::InverseSpeed { v_min, v_max },
        )
    }
}
