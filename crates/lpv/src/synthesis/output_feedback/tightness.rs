//! How tight the certified `γ` of an output-feedback design is
//! (docs/theory/ch5.md#tightness): the exact H∞ norms of the frozen closed
//! loops `d → z` on a dense grid of speeds × uncertainty values `λ`
//! (corners `±1` included), the worst one re-solved by the bounded-real
//! LMI ([`crate::analysis::hinf_tightness`]).
//!
//! The closed loops mix plant states of order one with controller states
//! whose gains reach 10⁵ (the frozen `D_k`, `C_k`); before the LMI sees
//! them each frozen system is balanced by a diagonal similarity of its
//! state (powers of two, Osborne's iteration on `[A B; C 0]`), which leaves
//! its transfer function, hence its norm, unchanged.

use lpvev_lmi::Settings;

use super::{closed_loop, OutputFeedbackDesign, OutputFeedbackPlant};
use crate::analysis::{hinf_tightness, Frozen, Tightness};
use crate::error::LpvError;
use crate::lti::StateSpace;

/// Values of `λ` (equally spaced in `[−1, 1]`) of [`true_peak_grid`].
pub const LAMBDA_LEVELS: usize = 9;

/// The grid of [`tightness`] for a design verified on `grid_points`
/// speeds × `λ ∈ {−1, −½, 0, ½, 1}`: four times as dense in speed
/// (`4 (grid_points − 1) + 1` speeds, so it contains the verification's)
/// × [`LAMBDA_LEVELS`] values of `λ` (containing its five).
pub fn true_peak_grid(grid_points: usize) -> (usize, usize) {
    (4 * (grid_points.max(2) - 1) + 1, LAMBDA_LEVELS)
}

/// `T⁻¹ A T`, `T⁻¹ B`, `C T` with the diagonal `T` (powers of two) that
/// makes, for every state `i`, the norm of row `i` of `[A B]` and of
/// column `i` of `[A; C]` (off-diagonal part of `A`) about equal.  The
/// transfer function is unchanged.
pub fn balance(sys: &StateSpace) -> Result<StateSpace, LpvError> {
    let (mut a, mut b, mut c) = (sys.a().clone(), sys.b().clone(), sys.c().clone());
    let n = a.nrows();
    for _ in 0..50 {
        let mut changed = false;
        for i in 0..n {
            let mut row = 0.0f64;
            let mut col = 0.0f64;
            for j in 0..n {
                if j != i {
                    row += a[(i, j)].abs();
                    col += a[(j, i)].abs();
                }
            }
            row += (0..b.ncols()).map(|j| b[(i, j)].abs()).sum::<f64>();
            col += (0..c.nrows()).map(|j| c[(j, i)].abs()).sum::<f64>();
            if row == 0.0 || col == 0.0 {
                continue;
            }
            // x_i → f x_i: row i scales by 1/f, column i by f.
            let mut f = 1.0f64;
            while col * f < row / f / 4.0 {
                f *= 2.0;
            }
            while col * f > 4.0 * row / f {
                f /= 2.0;
            }
            if f != 1.0 {
                changed = true;
                for j in 0..n {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
                for j in 0..b.ncols() {
                    b[(i, j)] /= f;
                }
                for j in 0..c.nrows() {
                    c[(j, i)] *= f;
                }
            }
        }
        if !changed {
            break;
        }
    }
    Ok(StateSpace::new(a, b, c, sys.d().clone())?)
}

/// The frozen closed loops of `design` on `speeds` values of the
/// scheduling map's grid × `levels` values of `λ` in `[−1, 1]`, each
/// balanced ([`balance`]), labelled by `vx` and `λ`.
pub fn frozen_loops(
    plant: &OutputFeedbackPlant,
    design: &OutputFeedbackDesign,
    speeds: usize,
    levels: usize,
) -> Result<Vec<Frozen>, LpvError> {
    let map = plant.map();
    let nl = levels.max(2);
    let mut out = Vec::new();
    for theta in map.grid(speeds) {
        let eta = map.weights(&theta)?;
        for k in 0..nl {
            let lambda = -1.0 + 2.0 * k as f64 / (nl - 1) as f64;
            let t = closed_loop(
                plant,
                &design.controller,
                &eta,
                lambda,
                design.effort_weight_si,
            )?;
            let at = theta
                .iter()
                .map(|v| format!("{v:.3}"))
                .collect::<Vec<_>>()
                .join(", ");
            out.push(Frozen {
                label: format!("vx = {at} m/s, λ = {lambda:+.2}"),
                system: balance(&t)?,
            });
        }
    }
    Ok(out)
}

/// The synthesis `γ` and the Theorem 5.1 analysis `γ` of `design` against
/// the largest frozen closed-loop H∞ norm on `speeds × levels` (see the
/// module docs); the second record's `how` names the analysis.
pub fn tightness(
    plant: &OutputFeedbackPlant,
    design: &OutputFeedbackDesign,
    speeds: usize,
    levels: usize,
    settings: &Settings,
) -> Result<(Tightness, Tightness), LpvError> {
    let loops = frozen_loops(plant, design, speeds, levels)?;
    let grid = format!(
        "frozen closed loops d → z (effort channel included) on {} speeds × {} values of λ in [−1, 1], \
         states balanced by a diagonal similarity",
        plant.map().grid(speeds).len(),
        levels.max(2)
    );
    let synthesis = hinf_tightness(design.gamma, &grid, loops, settings)?;
    let analysis = Tightness::new(
        design.analysis.gamma,
        synthesis.true_peak,
        format!(
            "γ of Theorem 5.1 re-solved for the reconstructed controller; {}",
            synthesis.how
        ),
    );
    Ok((synthesis, analysis))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::ss;

    /// A badly scaled 2-state system and its balanced form have the same
    /// frequency response (a similarity), and the balanced `A` has
    /// off-diagonal entries of comparable size.
    #[test]
    fn balancing_keeps_the_response_and_evens_the_entries() {
        let sys = ss(
            &[[-1.0, 1e-5], [-3e5, -20.0]],
            &[[1.0], [0.0]],
            &[[1.0, 1e-4]],
            &[[0.0]],
        )
        .unwrap();
        let bal = balance(&sys).unwrap();
        for w in [0.0, 0.3, 1.0, 7.0, 100.0] {
            let (s0, s1) = (sys.sigma(w).unwrap()[0], bal.sigma(w).unwrap()[0]);
            assert!(
                (s0 - s1).abs() <= 1e-12 * s0.max(1e-300),
                "ω = {w}: {s0} vs {s1}"
            );
        }
        let a = bal.a();
        let ratio = a[(1, 0)].abs() / a[(0, 1)].abs();
        assert!(ratio < 16.0 && ratio > 1.0 / 16.0, "{ratio}");
        assert!(a.norm_max() < sys.a().norm_max());
    }
}
