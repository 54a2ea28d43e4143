//! How tight the `γ` of a delayed (or delay-free) state feedback is: the
//! certified bound against the true worst case of the frozen loops it
//! covers (docs/theory/ch6.md#tightness).
//!
//! For `u = K x(t − τ)` with a constant delay `τ` and a frozen `λ` the
//! closed loop from `w` to `z = C x` is `T(jω) = C (jωI − A(λ) − B(λ) K
//! e^{−jωτ})⁻¹`, exact in the frequency domain.  The true peak is the
//! largest [`delayed_hinf`] over a dense grid of `λ ∈ [−1, 1]` and of
//! constant delays `τ ∈ [0, τ̄]`, each loop first checked stable by its
//! Nyquist [`delay_margin`] (an unstable frozen loop is an error: no finite
//! `γ` bounds it).  There is no lossless LMI of a delayed loop, so the
//! second algorithm is the delay-free one: at `τ = 0` the frozen systems
//! `(A(λ) + B(λ)K, I, C, 0)` go through [`hinf_tightness`] (exact
//! Bruinsma–Steinbuch norm per `λ`, the worst re-solved by the
//! bounded-real LMI), and the frequency sweep at `τ = 0` must agree with
//! it to [`SWEEP_AGREEMENT`] or the computation is an error.
//!
//! A constant delay is one admissible `τ(t)` of the certificates of
//! docs/theory/ch6.md#thm-6-1-j (which cover every piecewise-continuous
//! `τ(t) ∈ [0, τ̄]`: the sampling saw-tooth and the dropouts), so the sweep
//! is a lower bound of the covered worst case and the ratio an upper bound.

use faer::Mat;
use lpvev_lmi::Settings;

use super::{delay_margin, delayed_hinf, omega_grid, UncertainPlant};
use crate::analysis::{hinf_tightness, Frozen, Tightness};
use crate::error::LpvError;
use crate::lti::StateSpace;

/// Largest relative difference allowed between the frequency sweep at
/// `τ = 0` and the exact H∞ norm of the delay-free frozen loops.
pub const SWEEP_AGREEMENT: f64 = 1e-4;

/// The grid of a delayed tightness sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DelaySweep {
    /// Number of frozen `λ`, uniform on `[−1, 1]` (≥ 2).
    pub lambdas: usize,
    /// Number of constant delays, uniform on `[0, τ̄]` (≥ 2; `1` for a
    /// delay-free certificate, `τ = 0` only).
    pub delays: usize,
    /// Log-spaced frequencies `10⁻³ … 10⁴` rad/s (with `ω = 0`) of the
    /// σ̄ sweep, refined by golden section around the peak.
    pub omega_points: usize,
}

impl Default for DelaySweep {
    /// 11 values of `λ` (step 0.2), 5 delays (step `τ̄/4`), 1000 frequencies.
    fn default() -> Self {
        DelaySweep {
            lambdas: 11,
            delays: 5,
            omega_points: 1000,
        }
    }
}

fn uniform(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n <= 1 {
        return vec![lo];
    }
    (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect()
}

/// `certified` (a `γ` for every `|λ| ≤ 1` and every delay up to
/// `tau_max`; `tau_max = 0` for a delay-free certificate) against the
/// largest constant-delay H∞ norm of `u = K x(t − τ)` on the `sweep` grid
/// (module docs).  Errors when a frozen delayed loop is unstable or when
/// the sweep and the exact delay-free norm disagree at `τ = 0`.
pub fn delayed_tightness(
    certified: f64,
    plant: &UncertainPlant,
    k: &Mat<f64>,
    tau_max: f64,
    sweep: &DelaySweep,
    settings: &Settings,
) -> Result<Tightness, LpvError> {
    let failed = |reason: String| LpvError::CertificateFailed {
        recipe: "true worst case of the delayed frozen loops",
        reason,
    };
    if !(tau_max.is_finite() && tau_max >= 0.0) {
        return Err(LpvError::Parameter {
            field: "tau_max",
            value: tau_max,
            reason: "must be finite and ≥ 0",
        });
    }
    let omegas = omega_grid(sweep.omega_points.max(10));
    let lambdas = uniform(-1.0, 1.0, sweep.lambdas.max(2));
    let delays = if tau_max > 0.0 {
        uniform(0.0, tau_max, sweep.delays.max(2))
    } else {
        vec![0.0]
    };
    // (peak, λ, τ) over the whole grid, and the worst at τ = 0.
    let mut worst = (f64::NEG_INFINITY, 0.0, 0.0);
    let mut at_zero = f64::NEG_INFINITY;
    let mut frozen = Vec::with_capacity(lambdas.len());
    for &lambda in &lambdas {
        let (a, b) = (plant.a(lambda), plant.b(lambda));
        let margin = delay_margin(&a, &b, k, &omegas)?;
        if margin.is_nan() || margin <= tau_max {
            return Err(failed(format!(
                "λ = {lambda}: the delayed loop is unstable for a constant delay ≤ {tau_max} s \
                 (Nyquist delay margin {margin} s)"
            )));
        }
        for &tau in &delays {
            let g = delayed_hinf(&a, &b, k, &plant.c, tau, &omegas)?;
            if g > worst.0 {
                worst = (g, lambda, tau);
            }
            if tau == 0.0 {
                at_zero = at_zero.max(g);
            }
        }
        frozen.push((lambda, &a + &b * k));
    }
    // The bounded-real LMI is solved on the loops with the output scaled by
    // 1/(the sweep's peak at τ = 0), so that their norm is about one: a
    // known scalar factor of the norm, and an LMI that stays well posed
    // (unscaled, the norm of order 20 leaves its certificate at the solver's
    // residual).
    if !(at_zero.is_finite() && at_zero > 0.0) {
        return Err(failed(format!("the sweep's peak at τ = 0 is {at_zero}")));
    }
    let scale = 1.0 / at_zero;
    let c = faer::Scale(scale) * &plant.c;
    let n = plant.a0.nrows();
    let realise = |balance: bool| -> Result<Vec<Frozen>, LpvError> {
        frozen
            .iter()
            .map(|(lambda, acl)| {
                let (b, d) = (Mat::identity(n, n), Mat::zeros(c.nrows(), n));
                let system = if balance {
                    balanced(acl.clone(), b, c.clone(), d)?
                } else {
                    StateSpace::new(acl.clone(), b, c.clone(), d)?
                };
                Ok(Frozen {
                    label: format!("λ = {lambda:.2}"),
                    system,
                })
            })
            .collect()
    };
    let grid = |how: &str| {
        format!(
            "τ = 0, λ ∈ [−1, 1] ({} values), output scaled by {scale:.6e}{how}",
            lambdas.len()
        )
    };
    // The state as modelled first; if its LMI fails, the balanced
    // realisation (the same transfer functions).
    // realisation (the same transfer functions); if that fails too (a
    // stiff loop: Cor. 6.1's min-γ₁ gain of order 10⁵ puts poles six
    // decades apart), the exact norms alone, cross-checked by the sweep.
    let exact = match hinf_tightness(certified * scale, &grid(""), realise(false)?, settings) {
        Ok(t) => Ok(t),
        Err(_) => hinf_tightness(
            certified * scale,
            &grid(", state balanced"),
            realise(true)?,
            settings,
        ),
    };
    let exact = match exact {
        Ok(mut t) => {
            t.true_peak /= scale;
            t
        }
        Err(e) => exact_norms_only(certified, &realise(false)?, scale, &e)?,
    };
    let agree = (at_zero - exact.true_peak).abs() / exact.true_peak.max(f64::MIN_POSITIVE);
    if agree.is_nan() || agree > SWEEP_AGREEMENT {
        return Err(failed(format!(
            "at τ = 0 the frequency sweep gives {at_zero} and the exact H∞ norm {}: they disagree",
            exact.true_peak
        )));
    }
    let peak = worst.0.max(exact.true_peak);
    let how = if tau_max > 0.0 {
        format!(
            "{} values of λ ∈ [−1, 1] × {} constant delays τ ∈ [0, {:.1} ms]: σ̄ of C(jωI − A − BK e^{{−jωτ}})⁻¹ \
             on ω = 0 and {} log-spaced frequencies 10⁻³…10⁴ rad/s (golden-section refined), every loop \
             stable by its Nyquist delay margin; worst at λ = {:.2}, τ = {:.1} ms: {:.6}. Second algorithm \
             at τ = 0: {}; the sweep at τ = 0 gives {:.6} (relative difference {agree:.1e}). A constant \
             delay is one admissible τ(t): the peak is a lower bound of the certified set's worst case",
            lambdas.len(),
            delays.len(),
            1e3 * tau_max,
            omegas.len() - 1,
            worst.1,
            1e3 * worst.2,
            worst.0,
            exact.how,
            at_zero
        )
    } else {
        format!(
            "delay-free: {}; the σ̄ sweep on ω = 0 and {} log-spaced frequencies gives {:.6} \
             (relative difference {agree:.1e})",
            exact.how,
            omegas.len() - 1,
            at_zero
        )
    };
    Ok(Tightness::new(certified, peak, how))
}

/// The largest exact (Bruinsma–Steinbuch) norm of `systems` (output
/// scaled by `scale`), when the bounded-real LMI failed with `lmi_error`.
fn exact_norms_only(
    certified: f64,
    systems: &[Frozen],
    scale: f64,
    lmi_error: &LpvError,
) -> Result<Tightness, LpvError> {
    let mut worst = (f64::NEG_INFINITY, String::new());
    for f in systems {
        let g = f.system.hinf_norm()? / scale;
        if !g.is_finite() {
            return Err(LpvError::CertificateFailed {
                recipe: "true worst case of the delayed frozen loops",
                reason: format!("the frozen loop at {} is not stable", f.label),
            });
        }
        if g > worst.0 {
            worst = (g, f.label.clone());
        }
    }
    let how = format!(
        "τ = 0: exact H∞ norm (Bruinsma–Steinbuch) of {} frozen systems; worst at {}: {:.6}; the bounded-real \
         LMI of that system could not be solved on the modelled nor on the balanced state ({lmi_error})",
        systems.len(),
        worst.1,
        worst.0
    );
    Ok(Tightness::new(certified, worst.0, how))
}

/// `(D⁻¹AD, D⁻¹B, CD, D₀)` with the diagonal `D` (powers of two) that
/// balances the off-diagonal row and column norms of `A` (Osborne's
/// iteration): the same transfer function, hence the same H∞ norm, and a
/// better scaled bounded-real LMI (a least-γ gain of order 10⁵ makes rows
/// of `A + BK` ten decades larger than the kinematic ones).
fn balanced(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, d: Mat<f64>) -> Result<StateSpace, LpvError> {
    let n = a.nrows();
    let mut a = a;
    let mut scale = vec![1.0f64; n];
    for _ in 0..100 {
        let mut changed = false;
        for i in 0..n {
            let (mut col, mut row) = (0.0f64, 0.0f64);
            for j in (0..n).filter(|&j| j != i) {
                col += a[(j, i)].abs();
                row += a[(i, j)].abs();
            }
            if col == 0.0 || row == 0.0 {
                continue;
            }
            let f = (row / col).sqrt().log2().round().exp2();
            if f != 1.0 {
                // D⁻¹AD with D = diag(…, f, …): column i times f, row i over f.
                for j in 0..n {
                    a[(j, i)] *= f;
                    a[(i, j)] /= f;
                }
                scale[i] *= f;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let b = Mat::from_fn(b.nrows(), b.ncols(), |i, j| b[(i, j)] / scale[i]);
    let c = Mat::from_fn(c.nrows(), c.ncols(), |i, j| c[(i, j)] * scale[j]);
    Ok(StateSpace::new(a, b, c, d)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthesis::delayed_feedback::delay_free_analysis;

    fn m(rows: usize, cols: usize, v: &[f64]) -> Mat<f64> {
        Mat::from_fn(rows, cols, |i, j| v[i * cols + j])
    }

    /// `ẋ = 0.2 λ x − k x(t − τ) + w`, `z = x`: a scalar delayed loop.
    fn scalar_plant() -> UncertainPlant {
        UncertainPlant::new(
            m(1, 1, &[0.0]),
            m(1, 1, &[1.0]),
            m(1, 1, &[1.0]),
            m(1, 1, &[0.2]),
            m(1, 1, &[0.0]),
            m(1, 1, &[1.0]),
        )
        .unwrap()
    }

    /// The scalar loop's `|T(jω)| = 1/|jω − 0.2λ + k e^{−jωτ}|` swept here
    /// on a fine linear grid (an independent evaluation, no LU, no SVD):
    /// the reported peak equals it to the grid's resolution, and at `τ = 0`
    /// the hand-derived `1/(k − 0.2)` (worst at `λ = 1`, DC).
    #[test]
    fn scalar_delayed_peak_matches_an_independent_sweep() {
        let (k, tau) = (2.0, 0.3);
        let plant = scalar_plant();
        let gain = m(1, 1, &[-k]);
        let sweep = DelaySweep {
            lambdas: 5,
            delays: 7,
            omega_points: 3000,
        };
        let t = delayed_tightness(3.0, &plant, &gain, tau, &sweep, &Settings::default()).unwrap();
        let mut truth: f64 = 0.0;
        for li in 0..5 {
            let a = 0.2 * (-1.0 + 0.5 * li as f64);
            for ti in 0..7 {
                let d = tau * ti as f64 / 6.0;
                for wi in 0..=200_000 {
                    let w = 20.0 * wi as f64 / 200_000.0;
                    let re = -a + k * (w * d).cos();
                    let im = w - k * (w * d).sin();
                    truth = truth.max(1.0 / (re * re + im * im).sqrt());
                }
            }
        }
        assert!(
            (t.true_peak - truth).abs() <= 1e-6 * truth,
            "{t:?} vs {truth}"
        );
        assert!(
            t.true_peak > 1.0 / (k - 0.2) * 1.01,
            "the delay raises the peak: {t:?}"
        );
        assert!((t.ratio - 3.0 / truth).abs() < 1e-9, "{t:?}");
        // Delay-free: the hand-derived 1/(k − 0.2).
        let t0 = delayed_tightness(3.0, &plant, &gain, 0.0, &sweep, &Settings::default()).unwrap();
        assert!((t0.true_peak - 1.0 / (k - 0.2)).abs() < 1e-6, "{t0:?}");
        // τ beyond the delay margin (about π/(2k) for this loop): an error, not a ratio.
        assert!(delayed_tightness(3.0, &plant, &gain, 1.0, &sweep, &Settings::default()).is_err());
    }

    /// Without uncertainty (`H = 0`) Cor. 6.1 with `K` fixed is the
    /// bounded-real lemma: its least `γ₁` is the H∞ norm of
    /// `(A + BK, I, C, 0)` (Bruinsma–Steinbuch, a second algorithm).  With
    /// uncertainty it bounds every frozen `λ` and is at least the worst.
    #[test]
    fn delay_free_analysis_is_the_bounded_real_lemma_without_uncertainty() {
        let a0 = m(2, 2, &[0.0, 1.0, -2.0, -0.5]);
        let b0 = m(2, 1, &[0.0, 1.0]);
        let k = m(1, 2, &[-1.0, -1.5]);
        let c = m(1, 2, &[1.0, 0.3]);
        let zero = UncertainPlant::new(
            a0.clone(),
            b0.clone(),
            m(2, 1, &[0.0, 0.0]),
            m(1, 2, &[0.0, 0.0]),
            m(1, 1, &[0.0]),
            c.clone(),
        )
        .unwrap();
        let g = delay_free_analysis(&zero, &k, &Settings::default()).unwrap();
        let sys = StateSpace::new(
            &a0 + &b0 * &k,
            Mat::identity(2, 2),
            c.clone(),
            Mat::zeros(1, 2),
        )
        .unwrap();
        let exact = sys.hinf_norm().unwrap();
        assert!((g - exact).abs() < 1e-4 * exact, "{g} vs {exact}");
        let unc = UncertainPlant::new(
            a0,
            b0,
            m(2, 1, &[0.0, 1.0]),
            m(1, 2, &[0.3, 0.1]),
            m(1, 1, &[0.2]),
            c,
        )
        .unwrap();
        let gu = delay_free_analysis(&unc, &k, &Settings::default()).unwrap();
        let t = delayed_tightness(
            gu,
            &unc,
            &k,
            0.0,
            &DelaySweep::default(),
            &Settings::default(),
        )
        .unwrap();
        assert!(t.true_peak <= gu * (1.0 + 1e-6) && gu > exact, "{gu} {t:?}");
    }

    /// Balancing is a similarity: the norm of a badly scaled system is
    /// unchanged (Bruinsma–Steinbuch on both), the rows are levelled.
    #[test]
    fn balancing_keeps_the_norm() {
        let a = m(2, 2, &[-1.0, 1e-4, -3e5, -40.0]);
        let (b, c) = (m(2, 1, &[1.0, 2.0]), m(1, 2, &[1.0, 1.0]));
        let raw = StateSpace::new(a.clone(), b.clone(), c.clone(), Mat::zeros(1, 1)).unwrap();
        let bal = balanced(a, b, c, Mat::zeros(1, 1)).unwrap();
        let (g0, g1) = (raw.hinf_norm().unwrap(), bal.hinf_norm().unwrap());
        assert!((g0 - g1).abs() < 1e-9 * g0, "{g0} vs {g1}");
        let ab = bal.a();
        assert!(ab[(1, 0)].abs() / ab[(0, 1)].abs() < 4.0, "{ab:?}");
    }
}
