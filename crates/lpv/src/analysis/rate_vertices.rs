//! Vertex sets for the derivative of a poly-quadratic Lyapunov matrix
//! (docs/theory/ch1.md#rate-vertices).
//!
//! With `P(θ) = Σᵢ ηᵢ (Pᵢ + X)` and `Σᵢ η̇ᵢ = 0`,
//! `Ṗ = Σ_{k<N} η̇ₖ (Pₖ + X − P_N) + η̇_N X`.  For `η̇ᵢ ∈ [φᵢ₁, φᵢ₂]`, `Ṗ`
//! lies in the convex hull of the matrices
//! `D_v = Σ_{k<N} cₖ (Pₖ + X − P_N) + c_N X` listed here:
//!
//! * [`RateVertices::Exact`] (option E): `cₖ = φ_{k,lₖ}` for every
//!   `(l₁, …, l_N) ∈ {1, 2}ᴺ` — `2ᴺ` vertices, the tightest.
//! * [`RateVertices::Split`] (option S): `c_k = (N−1) φ_{kl}` for one `k`
//!   (the others 0) and `c_N = φ_{Nl'}` — `4(N−1)` vertices.
//!
//! The book's printed `Θ_kl` (1.17) is neither and is **not** sufficient
//! (docs/theory/ch1.md#thm-1-2): it misses the factor `N − 1` and ties `l` across
//! `k` and `N`.

/// Which enumeration of `Ṗ`'s vertices to use.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RateVertices {
    /// Option E, `2ᴺ` vertices (default for `N ≤ 4`).
    #[default]
    Exact,
    /// Option S, `4(N − 1)` vertices (cheaper for `N ≥ 8`).
    Split,
}

/// One vertex `D_v = Σ_{k<N} c[k] (P_k + X − P_N) + c_last X`.
#[derive(Clone, Debug, PartialEq)]
pub struct RateVertex {
    /// Coefficients of `Pₖ + X − P_N`, `k = 1..N−1`.
    pub c: Vec<f64>,
    /// Coefficient of `X`.
    pub c_last: f64,
}

impl RateVertices {
    /// The vertices for the bounds `rates[i] = (φᵢ₁, φᵢ₂)`; duplicates
    /// (from `φᵢ₁ = φᵢ₂`) are removed.
    pub fn enumerate(self, rates: &[(f64, f64)]) -> Vec<RateVertex> {
        let n = rates.len();
        let pick = |i: usize, l: usize| if l == 0 { rates[i].0 } else { rates[i].1 };
        let mut out: Vec<RateVertex> = Vec::new();
        match self {
            RateVertices::Exact => {
                for v in 0..(1usize << n) {
                    out.push(RateVertex {
                        c: (0..n.saturating_sub(1))
                            .map(|k| pick(k, (v >> k) & 1))
                            .collect(),
                        c_last: pick(n - 1, (v >> (n - 1)) & 1),
                    });
                }
            }
            RateVertices::Split => {
                if n == 1 {
                    for l in 0..2 {
                        out.push(RateVertex {
                            c: vec![],
                            c_last: pick(0, l),
                        });
                    }
                }
                for k in 0..n.saturating_sub(1) {
                    for l in 0..2 {
                        for l2 in 0..2 {
                            let mut c = vec![0.0; n - 1];
                            c[k] = (n - 1) as f64 * pick(k, l);
                            out.push(RateVertex {
                                c,
                                c_last: pick(n - 1, l2),
                            });
                        }
                    }
                }
            }
        }
        let mut unique: Vec<RateVertex> = Vec::new();
        for v in out {
            if !unique.contains(&v) {
                unique.push(v);
            }
        }
        unique
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_hull_containment() {
        let rates = [(-0.1, 0.14), (-0.3, 0.2), (-0.05, 0.05), (-0.2, 0.4)];
        let e = RateVertices::Exact.enumerate(&rates);
        let s = RateVertices::Split.enumerate(&rates);
        assert_eq!(e.len(), 16);
        assert_eq!(s.len(), 12);
        // For N = 2 both options describe the same set.
        let two = [(-0.1, 0.14), (-0.14, 0.1)];
        let (e2, s2) = (
            RateVertices::Exact.enumerate(&two),
            RateVertices::Split.enumerate(&two),
        );
        assert_eq!(e2.len(), 4);
        for v in &e2 {
            assert!(s2.contains(v));
        }
    }
}
