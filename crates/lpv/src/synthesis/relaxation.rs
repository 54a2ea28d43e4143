//! Relaxations of a double convex sum `Σᵢ Σⱼ ηᵢ ηⱼ Γᵢⱼ ≺ 0`, `η` on the
//! simplex (docs/theory/ch1.md#relaxations).
//!
//! * [`Relaxation::Standard`] (1.37): `Γᵢᵢ ≺ 0`, `Γᵢⱼ + Γⱼᵢ ≺ 0` (`i < j`).
//! * [`Relaxation::Tuan`] (Tuan, Apkarian, Narikiyo & Yamamoto, IEEE TFS 9
//!   (2001) 324–332): `Γᵢᵢ ≺ 0`, `2/(N−1) Γᵢᵢ + Γᵢⱼ + Γⱼᵢ ≺ 0` for ordered
//!   `i ≠ j`; never more conservative than `Standard`.
//! * [`Relaxation::Polya`] of degree `d` (Sala & Ariño 2007):
//!   `(Σₖ ηₖ)ᵈ Γ(η) = Σ_{|a| = d+2} ηᵃ C_a` with every `C_a ≺ 0`;
//!   `d = 0` is `Standard`, larger `d` is less conservative.

use std::collections::BTreeMap;

use lpvev_lmi::{Expr, LmiError, Problem};

/// How a double convex sum is turned into finitely many LMIs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Relaxation {
    /// The book's (1.37).
    #[default]
    Standard,
    /// Tuan et al. (2001).
    Tuan,
    /// Pólya coefficients of degree `degree`.
    Polya {
        /// The Pólya degree `d` (0 is [`Relaxation::Standard`]).
        degree: usize,
    },
}

impl Relaxation {
    /// Adds `Γ(η) ≺ 0` for all `η` in the simplex, relaxed, as constraints
    /// named `"{name} …"`; `gamma(i, j)` builds `Γᵢⱼ` (indices from 0).
    // The vertex indices are the mathematics here; iterators would hide them.
    #[allow(clippy::needless_range_loop)]
    pub(crate) fn impose(
        self,
        lmi: &mut Problem,
        name: &str,
        n: usize,
        gamma: impl Fn(usize, usize) -> Expr,
    ) -> Result<(), LmiError> {
        let g: Vec<Vec<Expr>> = (0..n)
            .map(|i| (0..n).map(|j| gamma(i, j)).collect())
            .collect();
        match self {
            Relaxation::Standard | Relaxation::Polya { degree: 0 } => {
                for i in 0..n {
                    lmi.negative_definite(&format!("{name} Γ{0}{0}", i + 1), &g[i][i])?;
                    for j in i + 1..n {
                        lmi.negative_definite(
                            &format!("{name} Γ{}{} + Γ{}{}", i + 1, j + 1, j + 1, i + 1),
                            &(&g[i][j] + &g[j][i]),
                        )?;
                    }
                }
            }
            Relaxation::Tuan => {
                for i in 0..n {
                    lmi.negative_definite(&format!("{name} Γ{0}{0}", i + 1), &g[i][i])?;
                }
                if n > 1 {
                    let w = 2.0 / (n - 1) as f64;
                    for i in 0..n {
                        for j in 0..n {
                            if i != j {
                                lmi.negative_definite(
                                    &format!(
                                        "{name} 2/(N−1)Γ{0}{0} + Γ{0}{1} + Γ{1}{0}",
                                        i + 1,
                                        j + 1
                                    ),
                                    &(w * &g[i][i] + &g[i][j] + &g[j][i]),
                                )?;
                            }
                        }
                    }
                }
            }
            Relaxation::Polya { degree } => {
                let len = degree + 2;
                let mut coeffs: BTreeMap<Vec<usize>, Expr> = BTreeMap::new();
                let total = n.pow(len as u32);
                for code in 0..total {
                    let tuple: Vec<usize> =
                        (0..len).map(|k| (code / n.pow(k as u32)) % n).collect();
                    let mut key = tuple.clone();
                    key.sort_unstable();
                    let term = &g[tuple[0]][tuple[1]];
                    let entry = coeffs
                        .remove(&key)
                        .map_or_else(|| term.clone(), |acc| acc + term);
                    coeffs.insert(key, entry);
                }
                for (key, c) in coeffs {
                    let label: Vec<String> = key.iter().map(|k| (k + 1).to_string()).collect();
                    lmi.negative_definite(&format!("{name} C[{}]", label.join(",")), &c)?;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    /// Constant symmetric Γᵢⱼ (Γᵢⱼ ≠ Γⱼᵢ) from a simple hash of (i, j).
    fn gamma(i: usize, j: usize) -> Expr {
        let v = |k: usize| ((7 * i + 13 * j + 5 * k) % 11) as f64 - 5.0;
        Expr::from(Mat::from_fn(2, 2, |r, c| if r == c { v(r) } else { v(2) }))
    }

    fn gamma_at(eta: &[f64]) -> Mat<f64> {
        let mut g = Mat::<f64>::zeros(2, 2);
        for (i, ei) in eta.iter().enumerate() {
            for (j, ej) in eta.iter().enumerate() {
                g += faer::Scale(ei * ej) * gamma(i, j).evaluate(&[]).unwrap();
            }
        }
        g
    }

    #[test]
    fn counts_of_the_relaxations() {
        for (relax, count) in [
            (Relaxation::Standard, 6),
            (Relaxation::Tuan, 3 + 6),
            (Relaxation::Polya { degree: 1 }, 10),
            (Relaxation::Polya { degree: 2 }, 15),
        ] {
            let mut lmi = Problem::new();
            relax.impose(&mut lmi, "Γ", 3, gamma).unwrap();
            assert_eq!(lmi.num_constraints(), count, "{relax:?}");
        }
    }

    #[test]
    fn polya_coefficients_sum_back_to_the_double_sum() {
        // Σ_{|a| = d+2} ηᵃ C_a = (Σ η)ᵈ Γ(η) = Γ(η) on the simplex.
        let n = 3;
        for degree in [0, 1, 2] {
            let mut lmi = Problem::new();
            Relaxation::Polya { degree }
                .impose(&mut lmi, "Γ", n, gamma)
                .unwrap();
            let names: Vec<String> = lmi.constraint_names().map(|(s, _)| s.to_string()).collect();
            for eta in [[0.2, 0.3, 0.5], [0.6, 0.1, 0.3], [1.0, 0.0, 0.0]] {
                let mut sum = Mat::<f64>::zeros(2, 2);
                for (idx, name) in names.iter().enumerate() {
                    let c = lmi.constraint_value(idx, &[]).unwrap();
                    let weight: f64 = if let Some(list) = name.split('[').nth(1) {
                        list.trim_end_matches(']')
                            .split(',')
                            .map(|k| eta[k.parse::<usize>().unwrap() - 1])
                            .product()
                    } else {
                        // degree 0 uses the standard names: Γᵢᵢ and Γᵢⱼ + Γⱼᵢ
                        let digits: Vec<usize> = name
                            .chars()
                            .filter_map(|ch| ch.to_digit(10).map(|d| d as usize - 1))
                            .collect();
                        eta[digits[0]] * eta[digits[1]]
                    };
                    sum += faer::Scale(weight) * c;
                }
                let want = gamma_at(&eta);
                assert!(
                    (&sum - &want).norm_max() < 1e-12,
                    "degree {degree}, η {eta:?}"
                );
            }
        }
    }
}
