//! The kinematic sideslip anchored to a GNSS receiver's lateral velocity
//! (docs/theory/kinematic_blend.md#gnss).
//!
//! The kinematic blend ([`crate::kinematic`]) keeps the model-free
//! `v̇_y = a_y − v_x r` above its crossover and the observer's estimate
//! below it: in steady cornering it is the observer, that is the tyre law.
//! A receiver that measures the body's lateral velocity `v_g` (a GNSS
//! velocity rotated into the body axes by the heading) observes the steady
//! sideslip without a tyre law, late (its latency `τ`) and at its own rate.
//! [`GnssFusion`] anchors the kinematics to it while it speaks and to the
//! observer when it is silent:
//!
//! ```text
//!   receiver fresh:   v̇_y = a_y/s − v_x r − c
//!   receiver silent:  v̇_y = a_y/s − v_x r − c + k (v_x β̂ₐ − v_y)
//! ```
//!
//! with `c` the estimated offset of the kinematic rate (the sensors'
//! biases).  A sample `v_g` of measurement time `t_m = t − τ` is fused at
//! its arrival `t` against the estimate at its own time, kept in a history
//! of the last `N` steps: with `e = v_g − v̂_y(t_m)` and `Δ` the time
//! between its measurement and the previous sample's,
//!
//! ```text
//!   v_y += k₁ e + k₂ e τ,   c −= k₂ e,   k₁ = 2ωΔ,  k₂ = ω²Δ,  Δ ≤ 1/(2ω),
//! ```
//!
//! the discrete form of the second-order complementary filter of
//! crossover `ω` (`v̂_y = (2ωs + ω²)/(s + ω)² v_g` plus the kinematics
//! above `ω`), the correction applied at `t_m` and carried to `t` (the
//! history's newer entries get the same correction, so that a later sample
//! is compared with the corrected past).  The first sample after a silence
//! starts the receiver's clock and corrects nothing, so the estimate stays
//! continuous.  The receiver is fresh while the last fused sample's
//! measurement is at most `timeout` old.
//!
//! Within a step the history is interpolated linearly (exact for a fresh
//! step, whose `v_y` is linear in time with held inputs).

use crate::error::RtError;
use crate::kinematic::{sideslip_at, speed_floor};
use crate::real::{all_finite, Real};

/// The history length of the lpvev recipes' fusion: 256 steps, 2.56 s at
/// 100 Hz.
pub const HISTORY: usize = 256;

/// The lpvev recipes' default timeout `[s]` of the receiver.
pub const DEFAULT_TIMEOUT: f64 = 1.0;

/// The GNSS-anchored kinematic sideslip with a history of `N` steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GnssFusion<R: Real, const N: usize> {
    omega: R,
    crossover: R,
    v_min: R,
    scale: R,
    timeout: R,
    vy: R,
    offset: R,
    since: Option<R>,
    history: [(R, R); N],
    len: usize,
    head: usize,
}

/// The settings of a [`GnssFusion`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GnssSettings<R> {
    /// The receiver's crossover `ω` `[1/s]` (> 0).
    pub omega: R,
    /// The observer anchor's crossover `k` `[1/s]` while the receiver is
    /// silent (> 0; the kinematic blend's).
    pub crossover: R,
    /// The lowest speed used `v_min` `[m/s]` (> 0).
    pub v_min: R,
    /// The longest age `[s]` of the last fused sample's measurement for
    /// the receiver to count as fresh (> 0).
    pub timeout: R,
}

impl<R: Real, const N: usize> GnssFusion<R, N> {
    /// A fusion with `settings`, silent, from the sideslip `beta0` at the
    /// speed `vx0`, offset 0, scale 1.  Errors: [`RtError::InvalidData`]
    /// for a non-finite or non-positive setting, [`RtError::NonFinite`]
    /// for a non-finite `beta0` or `vx0`, [`RtError::Overflow`] for a
    /// non-finite `v_y`.
    pub fn new(settings: GnssSettings<R>, beta0: R, vx0: R) -> Result<Self, RtError> {
        let GnssSettings {
            omega,
            crossover,
            v_min,
            timeout,
        } = settings;
        let all = [omega, crossover, v_min, timeout];
        if !(all_finite(&all) && all.iter().all(|&x| x > R::ZERO)) {
            return Err(RtError::InvalidData);
        }
        if !all_finite(&[beta0, vx0]) {
            return Err(RtError::NonFinite);
        }
        let vy = beta0 * Self::speed(vx0, v_min);
        if !vy.is_finite() {
            return Err(RtError::Overflow);
        }
        Ok(GnssFusion {
            omega,
            crossover,
            v_min,
            scale: R::ONE,
            timeout,
            vy,
            offset: R::ZERO,
            since: None,
            history: [(R::ZERO, R::ZERO); N],
            len: 0,
            head: 0,
        })
    }

    /// The fusion with the accelerometer's kinematic scale `s > 0`
    /// (docs/theory/kinematic_blend.md#scale).  Errors:
    /// [`RtError::InvalidData`] for a non-finite or non-positive `s`.
    pub fn with_scale(mut self, scale: R) -> Result<Self, RtError> {
        if !(scale.is_finite() && scale > R::ZERO) {
            return Err(RtError::InvalidData);
        }
        self.scale = scale;
        Ok(self)
    }

    fn speed(vx: R, v_min: R) -> R {
        speed_floor(vx, v_min)
    }

    /// The estimated lateral velocity `v_y` `[m/s]`.
    pub fn lateral_velocity(&self) -> R {
        self.vy
    }

    /// The estimated offset `c` of the kinematic rate `[m/s²]`.
    pub fn offset(&self) -> R {
        self.offset
    }

    /// Whether the receiver is fresh: a sample was fused whose
    /// measurement is at most `timeout` old.
    pub fn is_fresh(&self) -> bool {
        self.since.is_some_and(|s| s <= self.timeout)
    }

    /// The sideslip `v_y / max(v_x, v_min)` at the speed `vx`.  Errors:
    /// [`RtError::NonFinite`] for a non-finite `vx`, [`RtError::Overflow`]
    /// for a non-finite quotient.
    pub fn sideslip(&self, vx: R) -> Result<R, RtError> {
        sideslip_at(self.vy, vx, self.v_min)
    }

    /// One exact zero-order-hold step over `h > 0` with the observer's
    /// sideslip `beta_anchor` (used only while the receiver is silent), the
    /// measured lateral acceleration `ay` `[m/s²]`, yaw rate `r` `[rad/s]`
    /// and speed `vx` `[m/s]` held; returns the new `v_y`.  Errors:
    /// [`RtError::NonFinite`] for a non-finite input or `h ≤ 0`,
    /// [`RtError::Overflow`] for a non-finite result (the state is then
    /// unchanged).
    pub fn step(&mut self, beta_anchor: R, ay: R, r: R, vx: R, h: R) -> Result<R, RtError> {
        if !(all_finite(&[beta_anchor, ay, r, vx, h]) && h > R::ZERO) {
            return Err(RtError::NonFinite);
        }
        let v = Self::speed(vx, self.v_min);
        let rate = ay / self.scale - v * r - self.offset;
        let vy = if self.is_fresh() {
            self.vy + h * rate
        } else {
            let phi = (-(self.crossover * h)).exp();
            phi * self.vy + (R::ONE - phi) * (v * beta_anchor + rate / self.crossover)
        };
        let since = self.since.map(|s| s + h);
        if !(vy.is_finite() && since.is_none_or(|s| s.is_finite())) {
            return Err(RtError::Overflow);
        }
        if N > 0 {
            self.history[self.head] = (self.vy, h);
            self.head = (self.head + 1) % N;
            self.len = (self.len + 1).min(N);
        }
        self.vy = vy;
        self.since = since;
        Ok(vy)
    }

    /// The index of the `j`-th newest history entry (`j < len`).
    fn entry(&self, j: usize) -> usize {
        (self.head + N - 1 - j) % N
    }

    /// `v̂_y` at `age` before now, from the history.
    fn past(&self, age: R) -> Result<R, RtError> {
        let (mut elapsed, mut end) = (R::ZERO, self.vy);
        if age <= R::ZERO {
            return Ok(end);
        }
        for j in 0..self.len {
            let (v0, h) = self.history[self.entry(j)];
            if elapsed + h >= age {
                let back = (age - elapsed) / h;
                return Ok(end + (v0 - end) * back);
            }
            elapsed += h;
            end = v0;
        }
        // Before the first step the estimate was its initial value; a
        // full history that does not reach back is a sample too old.
        if self.len < N {
            Ok(end)
        } else {
            Err(RtError::InvalidData)
        }
    }

    /// Fuses the receiver's lateral velocity `vg` `[m/s]` measured `age`
    /// `[s]` ago (its latency; `0 ≤ age` within the last `N` steps, or
    /// before the first step: the initial estimate).  The
    /// first sample after a silence corrects nothing and starts the
    /// receiver's clock.  Errors: [`RtError::NonFinite`] for a non-finite
    /// input or a negative `age`, [`RtError::InvalidData`] for a sample
    /// older than the history or not newer than the last one fused,
    /// [`RtError::Overflow`] for a non-finite result; the state is then
    /// unchanged.
    pub fn fuse(&mut self, vg: R, age: R) -> Result<(), RtError> {
        if !(all_finite(&[vg, age]) && age >= R::ZERO) {
            return Err(RtError::NonFinite);
        }
        let past = self.past(age)?;
        if !self.is_fresh() {
            self.since = Some(age);
            return Ok(());
        }
        let since = self.since.unwrap_or(R::ZERO);
        let interval = since - age;
        if interval <= R::ZERO {
            return Err(RtError::InvalidData);
        }
        let two = R::from_f64(2.0);
        let longest = R::ONE / (two * self.omega);
        let interval = if interval < longest {
            interval
        } else {
            longest
        };
        let e = vg - past;
        let (k1, k2) = (
            two * self.omega * interval,
            self.omega * self.omega * interval,
        );
        let vy = self.vy + k1 * e + k2 * e * age;
        let offset = self.offset - k2 * e;
        if !all_finite(&[vy, offset]) {
            return Err(RtError::Overflow);
        }
        // The history's entries measured after t_m get the same correction.
        let mut start = R::ZERO;
        for j in 0..self.len {
            let i = self.entry(j);
            start += self.history[i].1;
            if start > age {
                break;
            }
            self.history[i].0 += k1 * e + k2 * e * (age - start);
        }
        self.vy = vy;
        self.offset = offset;
        self.since = Some(age);
        Ok(())
    }
}

#[cfg(test)]
#[path = "gnss_tests.rs"]
mod tests;
