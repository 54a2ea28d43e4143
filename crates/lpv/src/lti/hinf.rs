//! The H∞ norm `‖G‖∞ = sup_ω σ̄(G(jω))` of a continuous-time system, and its
//! restriction to a frequency band.
//!
//! Three independent computations:
//!
//! * [`StateSpace::hinf_norm`] / [`StateSpace::linf_peak`] — the two-step
//!   algorithm of **N. A. Bruinsma and M. Steinbuch, "A fast algorithm to
//!   compute the H∞-norm of a transfer function matrix", Systems & Control
//!   Letters 14 (1990) 287–293**, with relative tolerance [`HINF_REL_TOL`].
//!   It keeps a lower bound `γ_lb` that is always an attained value of σ̄ and
//!   at each step (i) finds the frequencies where σ-curves cross
//!   `γ = (1 + 2 tol) γ_lb` as imaginary eigenvalues of the Hamiltonian
//!   `H(γ)` (see [`super::hamiltonian()`]), (ii) evaluates σ̄ at the (geometric)
//!   midpoints of the intervals they delimit and takes the largest as the new
//!   `γ_lb`.  When `H(γ)` has no imaginary eigenvalue, `γ` is an upper bound:
//!   the norm lies in `[γ_lb, (1 + 2 tol) γ_lb]` and the midpoint is
//!   returned.  Convergence is quadratic (Boyd & Balakrishnan 1990).
//! * [`StateSpace::hinf_norm_band`] — the same iteration restricted to
//!   `[ω₁, ω₂]`: crossings outside the band are dropped and the band end
//!   points are added both as initial candidates and as interval end points.
//! * [`StateSpace::hinf_norm_bisection`] — bisection on γ with the test "γ is
//!   an upper bound iff `H(γ)` has no imaginary-axis eigenvalue" (**S. Boyd,
//!   V. Balakrishnan and P. Kabamba, "A bisection method for computing the
//!   H∞ norm of a transfer matrix and related problems", Math. Control
//!   Signals Systems 2 (1989) 207–219**); linear convergence, used as a
//!   cross-check.
//! * [`StateSpace::hinf_lower_bound_sweep`] — max of σ̄ on a dense grid, a
//!   lower bound.
//!
//! Stability.  The H∞ norm of an unstable system is `+∞` (it is not in
//! RH∞): `hinf_norm` and `hinf_norm_bisection` return `Ok(f64::INFINITY)`.
//! [`StateSpace::linf_peak`] computes the L∞ norm `sup_ω σ̄(G(jω))`, finite
//! for any system without imaginary-axis poles, stable or not, and equal to
//! the H∞ norm for stable systems.  A pole on the imaginary axis (within
//! `100 ε ‖A‖_F`) makes σ̄ unbounded; the L∞ and band functions then return
//! [`LtiError::ImaginaryAxisPole`], `hinf_norm` returns `+∞` since such a
//! system is not stable.

use super::error::LtiError;
use super::freqresp::{check_frequency, logspace};
use super::hamiltonian::imaginary_axis_frequencies;
use super::state_space::StateSpace;

/// Relative tolerance of the Bruinsma–Steinbuch iteration: the returned
/// value is within `HINF_REL_TOL` of the norm (relative), the bracket
/// `[lower, upper]` has `upper = (1 + 2·HINF_REL_TOL)·lower`.
pub const HINF_REL_TOL: f64 = 1e-9;

/// Iteration limit of Bruinsma–Steinbuch; it converges quadratically and
/// needs well under 20 steps in practice.
const MAX_ITERATIONS: usize = 100;

/// The peak of σ̄(G(jω)) over a frequency range, with its certificate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peak {
    /// `σ̄(G(jω_peak))`, an attained value: a lower bound of the supremum.
    pub lower: f64,
    /// An upper bound: no σ-curve reaches it in the range (the Hamiltonian
    /// `H(upper)` has no imaginary eigenvalue in the range).
    pub upper: f64,
    /// Frequency (rad/s) where `lower` is attained (`+∞` if it is `σ̄(D)`
    /// reached at infinity).
    pub omega: f64,
    /// Number of Hamiltonian eigenvalue problems solved.
    pub iterations: usize,
}

impl Peak {
    /// The midpoint of the bracket, within `(upper − lower)/2` of the supremum.
    pub fn value(&self) -> f64 {
        0.5 * (self.lower + self.upper)
    }
}

impl StateSpace {
    /// The H∞ norm `sup_{ω ≥ 0} σ̄(G(jω))` by Bruinsma & Steinbuch (1990),
    /// relative accuracy [`HINF_REL_TOL`]; `+∞` if the system is not stable.
    pub fn hinf_norm(&self) -> Result<f64, LtiError> {
        self.require_continuous("hinf_norm")?;
        if !self.is_stable()? {
            return Ok(f64::INFINITY);
        }
        Ok(self.linf_peak()?.value())
    }

    /// The L∞ norm `sup_{ω ≥ 0} σ̄(G(jω))` with its peak frequency and
    /// bracket, by Bruinsma & Steinbuch (1990).  Needs no stability, only no
    /// pole on the imaginary axis.  Cost O(n³) per iteration.
    pub fn linf_peak(&self) -> Result<Peak, LtiError> {
        self.linf_peak_with_tol(HINF_REL_TOL)
    }

    /// [`StateSpace::linf_peak`] with a relative tolerance `tol` (e.g. 1e-6
    /// for a quick estimate).
    pub fn linf_peak_with_tol(&self, tol: f64) -> Result<Peak, LtiError> {
        self.require_continuous("linf_peak")?;
        bruinsma_steinbuch(self, 0.0, f64::INFINITY, tol)
    }

    /// The peak of σ̄(G(jω)) over the band `ω ∈ [omega_low, omega_high]`
    /// (rad/s; `omega_high` may be `+∞`), the finite-frequency H∞ index.
    ///
    /// Bruinsma–Steinbuch restricted to the band, end points included as
    /// candidates.  Needs no stability, only no pole on the imaginary axis.
    pub fn hinf_norm_band(&self, omega_low: f64, omega_high: f64) -> Result<f64, LtiError> {
        Ok(self.peak_band(omega_low, omega_high)?.value())
    }

    /// [`StateSpace::hinf_norm_band`] with its peak frequency and bracket.
    pub fn peak_band(&self, omega_low: f64, omega_high: f64) -> Result<Peak, LtiError> {
        self.require_continuous("hinf_norm_band")?;
        check_frequency("omega_low", omega_low)?;
        check_frequency("omega_high", omega_high)?;
        if omega_low > omega_high || omega_low == f64::INFINITY {
            return Err(LtiError::Band {
                low: omega_low,
                high: omega_high,
            });
        }
        bruinsma_steinbuch(self, omega_low, omega_high, HINF_REL_TOL)
    }

    /// The H∞ norm by Hamiltonian bisection (Boyd, Balakrishnan & Kabamba
    /// 1989) to relative accuracy `tol`; `+∞` if the system is not stable.
    ///
    /// Starts from a lower bound of attained σ̄ values, doubles an upper
    /// bound until `H(γ)` has no imaginary eigenvalue, then halves the bracket
    /// until `upper − lower ≤ 2·tol·lower`.  "H(γ) has imaginary
    /// eigenvalues" is confirmed by a witness frequency where σ̄ > γ (see
    /// `crosses`), so every lower bound is exceeded by an attained value.
    pub fn hinf_norm_bisection(&self, tol: f64) -> Result<f64, LtiError> {
        self.require_continuous("hinf_norm_bisection")?;
        if !self.is_stable()? {
            return Ok(f64::INFINITY);
        }
        let (mut lower, _) = initial_lower_bound(self, 0.0, f64::INFINITY)?;
        if lower == 0.0 {
            return Ok(0.0);
        }
        let mut upper = 2.0 * lower;
        while crosses(self, upper)? {
            lower = upper;
            upper *= 2.0;
        }
        while upper - lower > 2.0 * tol * lower {
            let mid = 0.5 * (lower + upper);
            if crosses(self, mid)? {
                lower = mid;
            } else {
                upper = mid;
            }
        }
        Ok(0.5 * (lower + upper))
    }

    /// A lower bound of the H∞ norm: the largest σ̄ over `points` frequencies
    /// log-spaced over three decades beyond the pole magnitudes on each
    /// side, plus the pole magnitudes themselves, `ω = 0` and `ω = ∞`.
    /// Returns `(σ̄, ω)` at the best point.
    pub fn hinf_lower_bound_sweep(&self, points: usize) -> Result<(f64, f64), LtiError> {
        self.require_continuous("hinf_lower_bound_sweep")?;
        let magnitudes: Vec<f64> = self
            .poles()?
            .iter()
            .map(|p| p.norm())
            .filter(|&w| w > 0.0)
            .collect();
        let low = magnitudes.iter().copied().fold(1.0, f64::min) * 1e-3;
        let high = magnitudes.iter().copied().fold(1.0, f64::max) * 1e3;
        let mut grid = logspace(low.log10(), high.log10(), points);
        grid.extend(magnitudes);
        grid.extend([0.0, f64::INFINITY]);
        let sigmas = self.sigma_sweep(&grid)?;
        Ok(grid.iter().zip(&sigmas).map(|(&w, &s)| (s, w)).fold(
            (0.0, f64::INFINITY),
            |best, cur| if cur.0 > best.0 { cur } else { best },
        ))
    }
}

/// Bruinsma–Steinbuch on the band `[low, high]` (`high` may be `+∞`).
fn bruinsma_steinbuch(sys: &StateSpace, low: f64, high: f64, tol: f64) -> Result<Peak, LtiError> {
    let (mut lower, mut omega) = initial_lower_bound(sys, low, high)?;
    // σ̄ vanishing at every candidate means G ≡ 0 on the band (up to
    // contrived zero placements); H(γ) would need γ → 0.
    if sys.nstates() == 0 || lower == 0.0 {
        return Ok(Peak {
            lower,
            upper: lower,
            omega,
            iterations: 0,
        });
    }
    // The end points enter every interval list: between a finite end point
    // and the first crossing σ̄ may exceed γ.
    let ends: Vec<f64> = [low, high].into_iter().filter(|w| w.is_finite()).collect();
    for iteration in 1..=MAX_ITERATIONS {
        let gamma = (1.0 + 2.0 * tol) * lower;
        let mut points: Vec<f64> = imaginary_axis_frequencies(sys, gamma)?
            .into_iter()
            .filter(|&w| w >= low && w <= high)
            .collect();
        if points.is_empty() {
            return Ok(Peak {
                lower,
                upper: gamma,
                omega,
                iterations: iteration,
            });
        }
        points.extend(&ends);
        points.sort_by(f64::total_cmp);
        points.dedup();
        let mut best = (f64::NEG_INFINITY, f64::NAN);
        for pair in points.windows(2) {
            let w = midpoint(pair[0], pair[1]);
            let s = sys.sigma_max(w)?;
            if s > best.0 {
                best = (s, w);
            }
        }
        if best.0 > lower {
            (lower, omega) = best;
        }
        // In exact arithmetic some midpoint lies above γ; if none does, the
        // flagged eigenvalues were not crossings (nearly undamped modes, or a
        // double eigenvalue at the peak perturbed by rounding): γ is an
        // upper bound to working accuracy.
        if best.0 <= gamma {
            return Ok(Peak {
                lower,
                upper: gamma.max(lower),
                omega,
                iterations: iteration,
            });
        }
    }
    Err(LtiError::NoConvergence {
        what: "Bruinsma–Steinbuch H∞ iteration",
    })
}

/// Geometric mean of two positive frequencies (the crossing frequencies of
/// one σ-bump are spread on a log scale), arithmetic mean if one is zero.
fn midpoint(a: f64, b: f64) -> f64 {
    if a > 0.0 {
        (a * b).sqrt()
    } else {
        0.5 * (a + b)
    }
}

/// Largest σ̄ among the initial candidates of Bruinsma & Steinbuch (§3):
/// the band end points (`ω = ∞` gives σ̄(D)) and the pole magnitudes `|λᵢ|`
/// inside the band — the paper uses the single pole maximising
/// `|Im λ / (Re λ · |λ|)|`; taking all n is cheap and only tightens the
/// start.  Also checks that no pole lies on the imaginary axis.
fn initial_lower_bound(sys: &StateSpace, low: f64, high: f64) -> Result<(f64, f64), LtiError> {
    let poles = sys.poles()?;
    let axis_tol = 100.0 * f64::EPSILON * sys.a().norm_l2();
    if let Some(p) = poles.iter().find(|p| p.re.abs() <= axis_tol) {
        return Err(LtiError::ImaginaryAxisPole { re: p.re, im: p.im });
    }
    let mut candidates = vec![low, high];
    candidates.extend(
        poles
            .iter()
            .map(|p| p.norm())
            .filter(|&w| w >= low && w <= high),
    );
    let mut best = (f64::NEG_INFINITY, low);
    for w in candidates {
        let s = sys.sigma_max(w)?;
        if s > best.0 {
            best = (s, w);
        }
    }
    Ok(best)
}

/// The bisection test "some σ-curve exceeds `γ`", decided by a witness.
///
/// The frequencies flagged by `H(γ)` split the axis into intervals on each
/// of which the number of singular values above `γ` is constant; if `γ` is
/// below the norm, σ̄ > γ on one of them, in particular at its midpoint.  So
/// the test is "σ̄ > γ at the midpoint of two consecutive flagged
/// frequencies".  Requiring the witness (rather than trusting the mere
/// presence of near-imaginary eigenvalues) keeps the lower bound attained
/// when the tolerance of [`super::hamiltonian`] lets through the perturbed
/// double eigenvalue of a γ just above a sharp peak.
fn crosses(sys: &StateSpace, gamma: f64) -> Result<bool, LtiError> {
    let omegas = imaginary_axis_frequencies(sys, gamma)?;
    for pair in omegas.windows(2) {
        if sys.sigma_max(midpoint(pair[0], pair[1]))? > gamma {
            return Ok(true);
        }
    }
    Ok(false)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lti::state_space::ss;

    fn lag(a: f64) -> StateSpace {
        ss(&[[-a]], &[[1.0]], &[[1.0]], &[[0.0]]).unwrap()
    }

    #[test]
    fn band_peak_of_a_lag_is_at_the_low_end() {
        // |1/(jω + 2)| decreases: the band peak is at ω₁.
        let g = lag(2.0);
        let peak = g.peak_band(1.0, 10.0).unwrap();
        assert!((peak.value() - 1.0 / 5f64.sqrt()).abs() < 1e-9);
        assert_eq!(peak.omega, 1.0);
    }

    #[test]
    fn unstable_system_has_infinite_hinf_norm_but_finite_linf_norm() {
        // 1/(s − 1): |G(jω)| = 1/√(1 + ω²), L∞ norm 1.
        let g = lag(-1.0);
        assert_eq!(g.hinf_norm().unwrap(), f64::INFINITY);
        assert_eq!(g.hinf_norm_bisection(1e-9).unwrap(), f64::INFINITY);
        assert!((g.linf_peak().unwrap().value() - 1.0).abs() < 3e-9);
    }

    #[test]
    fn integrator_is_an_imaginary_axis_pole() {
        let g = lag(0.0);
        assert_eq!(g.hinf_norm().unwrap(), f64::INFINITY);
        assert!(matches!(
            g.linf_peak(),
            Err(LtiError::ImaginaryAxisPole { .. })
        ));
    }

    #[test]
    fn bad_bands_are_rejected() {
        let g = lag(1.0);
        assert!(matches!(g.peak_band(2.0, 1.0), Err(LtiError::Band { .. })));
        assert!(matches!(
            g.peak_band(-1.0, 1.0),
            Err(LtiError::Frequency {
                field: "omega_low",
                ..
            })
        ));
        assert!(matches!(
            g.peak_band(f64::NAN, 1.0),
            Err(LtiError::Frequency { .. })
        ));
    }
}
