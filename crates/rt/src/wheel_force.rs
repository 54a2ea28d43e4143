//! Per-wheel tyre-force observer (7.53) and boundary-layer sliding-mode
//! motor law (7.61) of chapter 7; docs/theory/ch7.md#wheel.
//!
//! Wheel dynamics (7.51): `I ω̇ = k u_m − F_x R_T`.
//!
//! **Observer (7.53), corrected** (the book prints `+ϑω` where the
//! derivation (7.54) needs `−ϑ²ω`):
//!
//! ```text
//!   F̂ = −(I/R_T)(ζ + ϑ ω),    ζ̇ = −ϑ ζ − ϑ² ω − ϑ k u_m / I,
//! ```
//!
//! so that `dF̂/dt = −ϑ (F̂ − F_x)` whatever the torque.
//!
//! **Discretisation (deviation from A7-18, docs/theory/ch7.md#observer).** The "exact ZOH"
//! of the ζ-form, `ζₖ₊₁ = a ζₖ − (1 − a)(ϑ ωₖ + k u_m,ₖ/I)`, is not exact:
//! eliminating ζ gives `F̂ₖ₊₁ = a F̂ₖ + (1 − a)F̄ₖ + δ (F̄ₖ − k uₖ/R_T)` with
//! `δ = ϑT − (1 − a) ≈ (ϑT)²/2`, a bias that grows with the torque (for
//! `ϑ = 100 s⁻¹`, `T = 1 ms`, a constant 800 N with 100 N·m applied, the
//! error after 50 ms is +18.2 N instead of the −5.39 N of `e₀e^{−ϑt}`).
//! Here the error dynamics are discretised exactly instead:
//! `F̂ₖ₊₁ = a F̂ₖ + (1 − a) F̄ₖ`, `a = e^{−ϑT}`, with the step's mean tyre
//! force `F̄ₖ = (k uₖ − I(ωₖ₊₁ − ωₖ)/T)/R_T` from the wheel equation (7.51)
//! — the same signals (wheel speed and commanded torque) as (7.53), and
//! the same continuous-time limit.
//!
//! **Motor law (7.61)** with the boundary layer `Φ`:
//! `u_m = (R_T F̂ − L sat((F̂ − F_x0)/Φ))/k`.  With `σ = F̂ − F_x0` it gives
//! `σ̇ = −(ϑ/R_T)(L sat(σ/Φ) − I ω̇) − Ḟ_x0`, so the gain conditions (7.62),
//! in the dimensionally consistent form of docs/theory/ch7.md#motor-law,
//!
//! ```text
//!   L > I |ω̇|,      (ϑ/R_T)(L − I|ω̇|) > |Ḟ_x0|,
//! ```
//!
//! make `|σ|` decrease at the rate `η = (ϑ/R_T)(L − I|ω̇|) − |Ḟ_x0|` outside
//! the layer ([`gain_margin`]).  The torque is clipped to the actuator's
//! range, and a braking torque on a wheel turning slower than
//! `omega_guard` is dropped (the anti-reverse guard of A7-21).

use crate::error::RtError;
use crate::real::Real;

/// The observer (7.53) of one wheel, discretised exactly (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceObserver<R: Real> {
    /// `I/(R_T T)` \[kg·m/s\].
    i_over_rt: R,
    /// `k/R_T` \[1/m\].
    k_over_r: R,
    /// `a = e^{−ϑT}`.
    a: R,
    f_hat: R,
    /// `(ωₖ, u_m,ₖ)` of the step in progress.
    prev: Option<(R, R)>,
}

impl<R: Real> ForceObserver<R> {
    /// `iw` wheel inertia \[kg·m²\], `rt` rolling radius \[m\], `k` motor gain,
    /// `theta` the observer rate `ϑ` \[1/s\], `period` the sample time \[s\].
    pub fn new(iw: R, rt: R, k: R, theta: R, period: R) -> Result<Self, RtError> {
        let all = [iw, rt, k, theta, period];
        if !all.iter().all(|&x| x.is_finite() && x > R::ZERO) {
            return Err(RtError::InvalidData);
        }
        let a = R::from_f64(libm::exp(-(theta * period).to_f64()));
        Ok(ForceObserver {
            i_over_rt: iw / (rt * period),
            k_over_r: k / rt,
            a,
            f_hat: R::ZERO,
            prev: None,
        })
    }

    /// Starts from `F̂ = 0` with no step in progress (`omega0` unused, kept
    /// for the ζ-form's initialisation `ζ₀ = −ϑω₀`, which also gives 0).
    pub fn reset(&mut self, _omega0: R) {
        self.f_hat = R::ZERO;
        self.prev = None;
    }

    /// `F̂ₖ` \[N\] at the wheel speed `omega = ωₖ`, completing the step in
    /// progress: `a F̂ₖ₋₁ + (1 − a) F̄ₖ₋₁`.
    pub fn estimate(&self, omega: R) -> R {
        match self.prev {
            Some((w, u)) => {
                let f_bar = self.k_over_r * u - self.i_over_rt * (omega - w);
                self.a * self.f_hat + (R::ONE - self.a) * f_bar
            }
            None => self.f_hat,
        }
    }

    /// Commits `F̂ₖ` and starts the step with `ωₖ = omega` and the command
    /// `u_m,ₖ = u_m`.  Leaves the state unchanged on a non-finite input.
    pub fn propagate(&mut self, omega: R, u_m: R) -> Result<(), RtError> {
        if !(omega.is_finite() && u_m.is_finite()) {
            return Err(RtError::NonFinite);
        }
        let next = self.estimate(omega);
        if !next.is_finite() {
            return Err(RtError::Overflow);
        }
        self.f_hat = next;
        self.prev = Some((omega, u_m));
        Ok(())
    }
}

/// The boundary-layer sliding-mode law (7.61) of one wheel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingModeTorque<R: Real> {
    /// Rolling radius `R_T` \[m\].
    pub rt: R,
    /// Motor gain `k` (torque = `k u_m`).
    pub k: R,
    /// Switching gain `L` \[N·m\].
    pub l_gain: R,
    /// Boundary-layer width `Φ` \[N\].
    pub phi: R,
    /// Lowest actuator torque \[N·m\] (≤ 0).
    pub t_min: R,
    /// Highest actuator torque \[N·m\] (≥ 0).
    pub t_max: R,
    /// Braking torques are dropped below this wheel speed \[rad/s\].
    pub omega_guard: R,
}

impl<R: Real> SlidingModeTorque<R> {
    /// Checks the signs and finiteness.
    pub fn validate(&self) -> Result<(), RtError> {
        let pos = [self.rt, self.k, self.l_gain, self.phi];
        let ok = pos.iter().all(|&x| x.is_finite() && x > R::ZERO)
            && self.t_min.is_finite()
            && self.t_max.is_finite()
            && self.omega_guard.is_finite()
            && self.t_min <= R::ZERO
            && self.t_max >= R::ZERO;
        if ok {
            Ok(())
        } else {
            Err(RtError::InvalidData)
        }
    }

    /// `u_m = (R_T F̂ − L sat((F̂ − F_x0)/Φ))/k`, clipped and guarded.
    pub fn command(&self, f_hat: R, f_x0: R, omega: R) -> Result<R, RtError> {
        if !(f_hat.is_finite() && f_x0.is_finite() && omega.is_finite()) {
            return Err(RtError::NonFinite);
        }
        let sat = ((f_hat - f_x0) / self.phi).clip(-R::ONE, R::ONE);
        let mut torque = (self.rt * f_hat - self.l_gain * sat).clip(self.t_min, self.t_max);
        if omega <= self.omega_guard && torque < R::ZERO {
            torque = R::ZERO;
        }
        Ok(torque / self.k)
    }
}

/// `η = (ϑ/R_T)(L − I|ω̇|) − |Ḟ_x0|`: positive iff the gain conditions
/// (7.62) hold at this instant (then also `L > I|ω̇|`).
pub fn gain_margin<R: Real>(theta: R, rt: R, l_gain: R, iw: R, omega_dot: R, fx0_dot: R) -> R {
    let slack = l_gain - iw * omega_dot.abs();
    if slack <= R::ZERO {
        return slack;
    }
    theta / rt * slack - fx0_dot.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn observer_error_decays_at_theta_for_a_constant_force() {
        // T7-11: a wheel with a constant true force F and a constant torque.
        let (iw, rt, theta, h) = (1.1, 0.3, 100.0, 1e-3);
        let mut obs = ForceObserver::new(iw, rt, 1.0, theta, h).unwrap();
        let (f, u) = (800.0, 100.0);
        let mut omega = 50.0;
        obs.reset(omega);
        let e0 = obs.estimate(omega) - f;
        for k in 1..=50 {
            obs.propagate(omega, u).unwrap();
            omega += h * (u - f * rt) / iw; // exact: ω̇ constant
            let e = obs.estimate(omega) - f;
            let want = e0 * (-theta * h * k as f64).exp();
            assert!((e - want).abs() < 1e-9 * e0.abs(), "k {k}: {e} vs {want}");
        }
    }

    #[test]
    fn guard_and_saturation() {
        let smc = SlidingModeTorque {
            rt: 0.3,
            k: 1.0,
            l_gain: 100.0,
            phi: 100.0,
            t_min: -1500.0,
            t_max: 500.0,
            omega_guard: 0.5,
        };
        assert_eq!(smc.command(-2000.0, -2000.0, 0.1).unwrap(), 0.0);
        assert_eq!(smc.command(5000.0, 0.0, 10.0).unwrap(), 500.0);
        // inside the layer the law is linear in σ
        let u1 = smc.command(0.0, 10.0, 10.0).unwrap();
        let u2 = smc.command(0.0, 20.0, 10.0).unwrap();
        assert!((u2 - 2.0 * u1).abs() < 1e-12 && u1 > 0.0);
        assert!(gain_margin(100.0, 0.3, 100.0, 1.1, 30.0, 0.0) > 2e4);
        assert!(gain_margin(100.0, 0.3, 10.0, 1.1, 30.0, 0.0) < 0.0);
    }
}
