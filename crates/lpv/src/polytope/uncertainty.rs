//! Uncertainty descriptions attached to a polytope (docs/theory/ch1.md#polytope-two-vertex,
//! docs/theory/ch2.md#uncertain-weights).
//!
//! * [`NormBounded`]: `ẋ = Σᵢ ηᵢ (Aᵢ + Eᵢ N(t) Fᵢ) x + …`, `‖N(t)‖ ≤ 1`,
//!   one `(Eᵢ, Fᵢ)` per vertex (`Eᵢ` nx×q, `Fᵢ` r×nx).
//! * [`WeightError`]: weights measured with a multiplicative error,
//!   `αᵢ = kᵢ α̂ᵢ`, `kᵢ ∈ [k̲ᵢ, k̄ᵢ]` (2.4), with the bounds (2.6)–(2.7)
//!   the chapter-2 theorems use.

use faer::Mat;

use super::{check_matrix, PolytopicSystem};
use crate::error::LpvError;

/// `ΔAᵢ = Eᵢ N(t) Fᵢ` with `‖N(t)‖ ≤ 1`, per vertex.
#[derive(Clone, Debug, PartialEq)]
pub struct NormBounded {
    e: Vec<Mat<f64>>,
    f: Vec<Mat<f64>>,
}

impl NormBounded {
    /// Validates one `(Eᵢ, Fᵢ)` per vertex of `sys`, all `Eᵢ` nx×q and all
    /// `Fᵢ` r×nx, finite.
    pub fn new(
        e: Vec<Mat<f64>>,
        f: Vec<Mat<f64>>,
        sys: &PolytopicSystem,
    ) -> Result<Self, LpvError> {
        let n = sys.nvertices();
        for (what, got) in [
            ("norm-bounded E matrices", e.len()),
            ("norm-bounded F matrices", f.len()),
        ] {
            if got != n {
                return Err(LpvError::Count {
                    what,
                    got,
                    expected: n,
                });
            }
        }
        let (nx, ..) = sys.dims();
        let (q, r) = (e[0].ncols(), f[0].nrows());
        for i in 0..n {
            check_matrix(i + 1, "E_Δ", &e[i], nx, q)?;
            check_matrix(i + 1, "F_Δ", &f[i], r, nx)?;
        }
        Ok(NormBounded { e, f })
    }

    /// The same `(E, F)` at every vertex.
    pub fn common(e: Mat<f64>, f: Mat<f64>, sys: &PolytopicSystem) -> Result<Self, LpvError> {
        let n = sys.nvertices();
        NormBounded::new(vec![e; n], vec![f.clone(); n], sys)
    }

    /// The left factors `Eᵢ` (nx×q), one per vertex.
    pub fn e(&self) -> &[Mat<f64>] {
        &self.e
    }
    /// The right factors `Fᵢ` (r×nx), one per vertex.
    pub fn f(&self) -> &[Mat<f64>] {
        &self.f
    }
}

/// Multiplicative error of the measured weights, `αᵢ = kᵢ α̂ᵢ`,
/// `kᵢ ∈ [lower[i], upper[i]]` (book (2.4)).
#[derive(Clone, Debug, PartialEq)]
pub struct WeightError {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl WeightError {
    /// Validates `0 ≤ lower[i] ≤ upper[i]`, finite, equal lengths.
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Result<Self, LpvError> {
        if lower.len() != upper.len() {
            return Err(LpvError::Count {
                what: "upper bounds of kᵢ",
                got: upper.len(),
                expected: lower.len(),
            });
        }
        for (&lo, &hi) in lower.iter().zip(&upper) {
            if !(lo.is_finite() && lo >= 0.0) {
                return Err(LpvError::Parameter {
                    field: "k lower",
                    value: lo,
                    reason: "must be finite and ≥ 0",
                });
            }
            if !(hi.is_finite() && hi >= lo) {
                return Err(LpvError::Parameter {
                    field: "k upper",
                    value: hi,
                    reason: "must be finite and ≥ the lower bound",
                });
            }
        }
        Ok(WeightError { lower, upper })
    }

    /// `kᵢ ∈ [lo, hi]` for all `n` vertices.
    pub fn uniform(n: usize, lo: f64, hi: f64) -> Result<Self, LpvError> {
        WeightError::new(vec![lo; n], vec![hi; n])
    }

    /// The bounds `(k̲, k̄)`.
    pub fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lower, &self.upper)
    }

    /// `δ₃ᵢ = max(|k̄ᵢ − 1|, |k̲ᵢ − 1|)` (2.6).
    pub fn delta3(&self) -> Vec<f64> {
        self.lower
            .iter()
            .zip(&self.upper)
            .map(|(&lo, &hi)| (hi - 1.0).abs().max((lo - 1.0).abs()))
            .collect()
    }

    /// `ζᵢ = δ₃ᵢ ‖Aᵢ‖₂ ≥ ‖ΔAᵢ‖` (2.7), with the spectral norm.
    pub fn zeta(&self, sys: &PolytopicSystem) -> Result<Vec<f64>, LpvError> {
        if sys.nvertices() != self.lower.len() {
            return Err(LpvError::Count {
                what: "weight-error bounds",
                got: self.lower.len(),
                expected: sys.nvertices(),
            });
        }
        sys.vertices()
            .iter()
            .zip(self.delta3())
            .map(|(v, d)| {
                let s =
                    v.a.singular_values()
                        .map_err(|_| crate::LtiError::NoConvergence {
                            what: "singular values of Aᵢ",
                        })?;
                Ok(d * s.first().copied().unwrap_or(0.0))
            })
            .collect()
    }

    /// `δ₂ = δ₁ maxᵢ k̄ᵢ ≥ ‖kᵢ ω‖` for `‖ω‖ ≤ δ₁` (docs/theory/ch2.md#uncertain-weights, caveat 1).
    pub fn delta2(&self, delta1: f64) -> f64 {
        delta1 * self.upper.iter().copied().fold(0.0, f64::max)
    }
}
