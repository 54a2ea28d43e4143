//! Polytopic LPV systems (docs/theory/ch1.md#lpv-model, (1.6)–(1.8)):
//!
//! ```text
//!   ẋ = Σᵢ ηᵢ(θ) (Aᵢ x + Bᵢ u + Eᵢ w),    y = Σᵢ ηᵢ(θ) (Cᵢ x + Dᵢ u + Fᵢ w),
//! ```
//!
//! `η(θ)` on the unit simplex from a [`SchedulingMap`], and optionally
//! bounds `η̇ᵢ ∈ [φᵢ₁, φᵢ₂]` (1.9) for the poly-quadratic theorems.  `y` is
//! the output of the analysis: the performance output of the state-feedback
//! theorems (with the `Dᵤ` extension of docs/theory/ch1.md#thm-1-3) or the measurement of the
//! observer theorem.

pub mod scheduling;
pub mod uncertainty;

use faer::Mat;

use crate::error::LpvError;
pub use scheduling::SchedulingMap;
pub use uncertainty::{NormBounded, WeightError};

/// The data of one vertex: `ẋ = A x + B u + E w`, `y = C x + D u + F w`.
///
/// Dimensions: `A` nx×nx, `B` nx×nu, `E` nx×nw, `C` ny×nx, `D` ny×nu,
/// `F` ny×nw.  Shapes and finiteness are checked when vertices enter a
/// [`PolytopicSystem`].
#[derive(Clone, Debug, PartialEq)]
pub struct VertexSystem {
    /// State matrix `A`, nx×nx.
    pub a: Mat<f64>,
    /// Control-input matrix `B`, nx×nu.
    pub b: Mat<f64>,
    /// Disturbance (or fault) input matrix `E`, nx×nw.
    pub e: Mat<f64>,
    /// Output matrix `C`, ny×nx.
    pub c: Mat<f64>,
    /// Control feedthrough `D`, ny×nu.
    pub d: Mat<f64>,
    /// Disturbance feedthrough `F`, ny×nw.
    pub f: Mat<f64>,
}

impl VertexSystem {
    /// Validates the shapes against `a`, `b`, `e`, `c` and the finiteness of
    /// every entry; `vertex` is the index reported in errors.
    pub fn check(&self, vertex: usize) -> Result<(), LpvError> {
        let (nx, nu, nw, ny) = self.dims();
        let shapes: [(&'static str, &Mat<f64>, usize, usize); 6] = [
            ("A", &self.a, nx, nx),
            ("B", &self.b, nx, nu),
            ("E", &self.e, nx, nw),
            ("C", &self.c, ny, nx),
            ("D", &self.d, ny, nu),
            ("F", &self.f, ny, nw),
        ];
        for (field, m, rows, cols) in shapes {
            check_matrix(vertex, field, m, rows, cols)?;
        }
        Ok(())
    }

    /// `(nx, nu, nw, ny)` read from `A`, `B`, `E`, `C`.
    pub fn dims(&self) -> (usize, usize, usize, usize) {
        (
            self.a.nrows(),
            self.b.ncols(),
            self.e.ncols(),
            self.c.nrows(),
        )
    }

    /// `Σᵢ ηᵢ Vᵢ` for vertices of equal shapes.
    pub fn combine(vertices: &[VertexSystem], eta: &[f64]) -> VertexSystem {
        let mix = |get: fn(&VertexSystem) -> &Mat<f64>| {
            let first = get(&vertices[0]);
            Mat::from_fn(first.nrows(), first.ncols(), |i, j| {
                vertices
                    .iter()
                    .zip(eta)
                    .map(|(v, &e)| e * get(v)[(i, j)])
                    .sum()
            })
        };
        VertexSystem {
            a: mix(|v| &v.a),
            b: mix(|v| &v.b),
            e: mix(|v| &v.e),
            c: mix(|v| &v.c),
            d: mix(|v| &v.d),
            f: mix(|v| &v.f),
        }
    }
}

/// `N` vertex systems sharing dimensions, with the scheduling map that
/// weights them and (optionally) bounds on the weight rates.
#[derive(Clone, Debug, PartialEq)]
pub struct PolytopicSystem {
    vertices: Vec<VertexSystem>,
    map: SchedulingMap,
    weight_rates: Option<Vec<(f64, f64)>>,
}

impl PolytopicSystem {
    /// Validates every vertex, the common dimensions and that the map has
    /// as many vertices as given.
    pub fn new(vertices: Vec<VertexSystem>, map: SchedulingMap) -> Result<Self, LpvError> {
        map.validate()?;
        if vertices.len() != map.nvertices() || vertices.is_empty() {
            return Err(LpvError::Count {
                what: "vertex systems for the scheduling map",
                got: vertices.len(),
                expected: map.nvertices(),
            });
        }
        let first = &vertices[0];
        for (i, v) in vertices.iter().enumerate() {
            v.check(i + 1)?;
            for (field, got, want) in [
                ("A", &v.a, &first.a),
                ("B", &v.b, &first.b),
                ("E", &v.e, &first.e),
                ("C", &v.c, &first.c),
            ] {
                if (got.nrows(), got.ncols()) != (want.nrows(), want.ncols()) {
                    return Err(LpvError::Shape {
                        vertex: i + 1,
                        field,
                        rows: got.nrows(),
                        cols: got.ncols(),
                        expected: format!("{}×{} as at vertex 1", want.nrows(), want.ncols()),
                    });
                }
            }
        }
        Ok(PolytopicSystem {
            vertices,
            map,
            weight_rates: None,
        })
    }

    /// The polytope of a model given on premise space: vertex `i` is
    /// `model(ρ⁽ⁱ⁾)` (see [`SchedulingMap::vertex_premises`]).
    pub fn from_premises(
        map: SchedulingMap,
        model: impl Fn(&[f64]) -> Result<VertexSystem, LpvError>,
    ) -> Result<Self, LpvError> {
        map.validate()?;
        let vertices = map
            .vertex_premises()
            .iter()
            .map(|rho| model(rho))
            .collect::<Result<Vec<_>, _>>()?;
        PolytopicSystem::new(vertices, map)
    }

    /// A single-vertex (LTI) system.
    pub fn lti(vertex: VertexSystem) -> Result<Self, LpvError> {
        PolytopicSystem::new(vec![vertex], SchedulingMap::Single)?
            .with_weight_rates(vec![(0.0, 0.0)])
    }

    /// Adds the weight-rate bounds implied by `θ̇ⱼ ∈ [rates[j].0, rates[j].1]`.
    pub fn with_parameter_rates(self, rates: &[(f64, f64)]) -> Result<Self, LpvError> {
        let w = self.map.weight_rate_bounds(rates)?;
        self.with_weight_rates(w)
    }

    /// Sets the bounds `η̇ᵢ ∈ [φᵢ₁, φᵢ₂]` directly (one pair per vertex).
    pub fn with_weight_rates(mut self, rates: Vec<(f64, f64)>) -> Result<Self, LpvError> {
        if rates.len() != self.vertices.len() {
            return Err(LpvError::Count {
                what: "weight-rate bounds",
                got: rates.len(),
                expected: self.vertices.len(),
            });
        }
        for &(lo, hi) in &rates {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(LpvError::Parameter {
                    field: "weight-rate bound",
                    value: if lo.is_finite() { hi } else { lo },
                    reason: "needs finite φ₁ ≤ φ₂",
                });
            }
        }
        self.weight_rates = Some(rates);
        Ok(self)
    }

    /// The vertex systems, in the order of the weights `η`.
    pub fn vertices(&self) -> &[VertexSystem] {
        &self.vertices
    }
    /// How the weights `η(θ)` are computed from the measured parameters.
    pub fn map(&self) -> &SchedulingMap {
        &self.map
    }
    /// The bounds `[φᵢ₁, φᵢ₂]` of `η̇ᵢ`, if set.
    pub fn weight_rates(&self) -> Option<&[(f64, f64)]> {
        self.weight_rates.as_deref()
    }
    /// Number of vertices `N`.
    pub fn nvertices(&self) -> usize {
        self.vertices.len()
    }
    /// `(nx, nu, nw, ny)`.
    pub fn dims(&self) -> (usize, usize, usize, usize) {
        self.vertices[0].dims()
    }

    /// The weights `η(θ)`.
    pub fn weights(&self, theta: &[f64]) -> Result<Vec<f64>, LpvError> {
        self.map.weights(theta)
    }

    /// The frozen system `Σᵢ ηᵢ Vᵢ` at weights `η` (length `N`).
    pub fn at_weights(&self, eta: &[f64]) -> Result<VertexSystem, LpvError> {
        if eta.len() != self.vertices.len() {
            return Err(LpvError::Count {
                what: "weights η",
                got: eta.len(),
                expected: self.vertices.len(),
            });
        }
        Ok(VertexSystem::combine(&self.vertices, eta))
    }

    /// The frozen system at the measured parameters `θ`.
    pub fn at(&self, theta: &[f64]) -> Result<VertexSystem, LpvError> {
        self.at_weights(&self.weights(theta)?)
    }
}

/// Errors unless `m` is `rows × cols` with finite entries; `vertex` and
/// `field` name it in the error.
pub(crate) fn check_matrix(
    vertex: usize,
    field: &'static str,
    m: &Mat<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), LpvError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(LpvError::Shape {
            vertex,
            field,
            rows: m.nrows(),
            cols: m.ncols(),
            expected: format!("{rows}×{cols}"),
        });
    }
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if !m[(i, j)].is_finite() {
                return Err(LpvError::NonFinite {
                    vertex,
                    field,
                    row: i,
                    col: j,
                    value: m[(i, j)],
                });
            }
        }
    }
    Ok(())
}

/// `Σᵢ ηᵢ Mᵢ` of equally shaped matrices (gains, slack matrices).
pub fn blend(mats: &[Mat<f64>], eta: &[f64]) -> Mat<f64> {
    let (r, c) = (mats[0].nrows(), mats[0].ncols());
    Mat::from_fn(r, c, |i, j| {
        mats.iter().zip(eta).map(|(m, &e)| e * m[(i, j)]).sum()
    })
}
