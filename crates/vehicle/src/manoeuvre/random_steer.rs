//! Band-limited random steering for the estimator tests (docs/theory/simulator.md#manoeuvres).
//!
//! Seeded Gaussian white noise at 100 Hz through a 4th-order Butterworth
//! low-pass (two bilinear-transform biquads with pre-warped cut-off `f_c`),
//! scaled to the requested RMS road-wheel angle and soft-clipped by
//! `δ_max tanh(δ/δ_max)`; linear interpolation between samples.

use crate::error::VehicleError;
use crate::rng::{source, Stream};

/// Sample rate of the generated sequence `[Hz]`.
pub const RATE_HZ: f64 = 100.0;

/// A generated random steering sequence.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomSteer {
    /// Samples of δ `[rad]` every 1/RATE_HZ s from t = 0.
    pub samples: Vec<f64>,
}

/// Settings of [`RandomSteer::generate`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomSteerConfig {
    /// Cut-off f_c `[Hz]` (0.4 in chapter 3, 0.5 in chapter 4).
    pub cutoff_hz: f64,
    /// RMS road-wheel angle before clipping `[rad]` (0.06).
    pub rms: f64,
    /// Soft-clip level `[rad]` (0.28).
    pub clip: f64,
    /// Duration `[s]`.
    pub duration: f64,
    /// Global seed.
    pub seed: u64,
}

impl Default for RandomSteerConfig {
    fn default() -> Self {
        Self {
            cutoff_hz: 0.4,
            rms: 0.06,
            clip: 0.28,
            duration: 200.0,
            seed: 1,
        }
    }
}

/// One biquad section in direct form II transposed.
#[derive(Clone, Copy)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    z: [f64; 2],
}

impl Biquad {
    /// Butterworth low-pass section with pole-pair quality `q`.
    fn lowpass(fc: f64, fs: f64, q: f64) -> Self {
        let k = (std::f64::consts::PI * fc / fs).tan();
        let norm = 1.0 / (1.0 + k / q + k * k);
        let b0 = k * k * norm;
        Self {
            b: [b0, 2.0 * b0, b0],
            a: [2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm],
            z: [0.0; 2],
        }
    }
    fn run(&mut self, x: f64) -> f64 {
        let y = self.b[0] * x + self.z[0];
        self.z[0] = self.b[1] * x - self.a[0] * y + self.z[1];
        self.z[1] = self.b[2] * x - self.a[1] * y;
        y
    }
}

impl RandomSteer {
    /// Generates the sequence (reproducible for a given seed).
    pub fn generate(c: &RandomSteerConfig) -> Result<Self, VehicleError> {
        let bad = |field, reason: &str| {
            Err(VehicleError::InvalidManoeuvre {
                field,
                reason: reason.to_string(),
            })
        };
        if !(c.cutoff_hz > 0.0 && c.cutoff_hz < 0.5 * RATE_HZ) {
            return bad("cutoff_hz", "must be in (0, 50) Hz");
        }
        if !(c.rms > 0.0 && c.clip > 0.0 && c.duration > 0.0) {
            return bad("rms/clip/duration", "must be > 0");
        }
        // Butterworth 4th order: Q = 1/(2 cos(π/8)), 1/(2 cos(3π/8)).
        let q1 = 1.0 / (2.0 * (std::f64::consts::PI / 8.0).cos());
        let q2 = 1.0 / (2.0 * (3.0 * std::f64::consts::PI / 8.0).cos());
        let mut s1 = Biquad::lowpass(c.cutoff_hz, RATE_HZ, q1);
        let mut s2 = Biquad::lowpass(c.cutoff_hz, RATE_HZ, q2);
        let mut rng = Stream::new(c.seed, source::STEER);
        let n = (c.duration * RATE_HZ).ceil() as usize + 1;
        // Run-in so the filter starts in its stationary regime.
        let warm = (20.0 * RATE_HZ / c.cutoff_hz) as usize;
        let mut raw = Vec::with_capacity(n);
        for k in 0..warm + n {
            let y = s2.run(s1.run(rng.normal()));
            if k >= warm {
                raw.push(y);
            }
        }
        let rms = (raw.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        let gain = c.rms / rms;
        let samples = raw
            .into_iter()
            .map(|v| c.clip * (gain * v / c.clip).tanh())
            .collect();
        Ok(Self { samples })
    }

    /// δ(t) by linear interpolation; 0 outside the sequence.
    pub fn delta(&self, t: f64) -> f64 {
        if t < 0.0 || self.samples.is_empty() {
            return 0.0;
        }
        let u = t * RATE_HZ;
        let k = u.floor() as usize;
        if k + 1 >= self.samples.len() {
            return *self.samples.last().unwrap_or(&0.0);
        }
        let f = u - k as f64;
        self.samples[k] + f * (self.samples[k + 1] - self.samples[k])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Amplitude spectrum above 3 f_c (a 4th-order Butterworth is still at 70 % just
    /// above f_c, so the literal "above f_c" criterion of docs/theory/simulator.md#manoeuvres
    /// cannot hold; at 3 f_c
    /// the filter gain is 1.2 %) stays below 3 % of its maximum; reproducible by seed.

    #[test]
    fn band_limited_and_reproducible() {
        let c = RandomSteerConfig {
            duration: 100.0,
            ..Default::default()
        };
        let a = RandomSteer::generate(&c).unwrap();
        assert_eq!(a, RandomSteer::generate(&c).unwrap());
        assert!(a.samples.iter().all(|v| v.abs() <= 0.28));
        let n = a.samples.len();
        let mut spec = Vec::new();
        for k in 1..(n / 10) {
            let w = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            let (mut re, mut im) = (0.0, 0.0);
            for (j, v) in a.samples.iter().enumerate() {
                re += v * (w * j as f64).cos();
                im -= v * (w * j as f64).sin();
            }
            spec.push((k as f64 * RATE_HZ / n as f64, re.hypot(im)));
        }
        let max = spec.iter().map(|s| s.1).fold(0.0, f64::max);
        let above = spec
            .iter()
            .filter(|s| s.0 > 3.0 * c.cutoff_hz)
            .map(|s| s.1)
            .fold(0.0, f64::max);
        assert!(above < 0.03 * max, "{above} vs {max}");
    }
}
