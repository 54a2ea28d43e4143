//! Seeded, independent random streams: one generator per noise source,
//! seeded by `(global_seed, source_id)` through SplitMix64, so adding a
//! source never shifts another source's numbers. No wall clock anywhere.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Identifiers of the noise sources (stable: changing one changes the traces).
pub mod source {
    /// Yaw-rate gyro noise and bias walk.
    pub const GYRO: u64 = 1;
    /// Accelerometers.
    pub const ACCEL: u64 = 2;
    /// Wheel-speed sensors.
    pub const WHEEL: u64 = 3;
    /// Chapter-2 uniform random factor on v_x.
    pub const VX_FACTOR: u64 = 4;
    /// GPS/INS.
    pub const GPS: u64 = 5;
    /// Network delays.
    pub const NET_DELAY: u64 = 6;
    /// Network dropouts.
    pub const NET_DROP: u64 = 7;
    /// Random steering manoeuvre.
    pub const STEER: u64 = 8;
    /// Random speed profile.
    pub const SPEED: u64 = 9;
    /// Roll-rate gyro noise and bias walk.
    pub const ROLL_GYRO: u64 = 10;
    /// A reference navigation system's sideslip (identification logs of
    /// the sideslip benchmark, not a simulator sensor).
    pub const NAVIGATION: u64 = 11;
}

fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A seeded stream with uniform and Gaussian draws.
#[derive(Clone, Debug)]
pub struct Stream {
    rng: StdRng,
    spare: Option<f64>,
}

impl Stream {
    /// The stream of source `source_id` under `global_seed`.
    pub fn new(global_seed: u64, source_id: u64) -> Self {
        let seed =
            splitmix64(splitmix64(global_seed) ^ source_id.wrapping_mul(0xA24B_AED4_963E_E407));
        Self {
            rng: StdRng::seed_from_u64(seed),
            spare: None,
        }
    }

    /// Uniform on `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.rng.gen::<f64>()
    }

    /// Bernoulli trial with probability `p`.
    pub fn bernoulli(&mut self, p: f64) -> bool {
        self.rng.gen::<f64>() < p
    }

    /// Standard normal draw (Marsaglia polar method).
    pub fn normal(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        loop {
            let u = 2.0 * self.rng.gen::<f64>() - 1.0;
            let v = 2.0 * self.rng.gen::<f64>() - 1.0;
            let s = u * u + v * v;
            if s > 0.0 && s < 1.0 {
                let f = (-2.0 * s.ln() / s).sqrt();
                self.spare = Some(v * f);
                return u * f;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_independent() {
        let a: Vec<f64> = (0..5)
            .map({
                let mut s = Stream::new(7, 1);
                move |_| s.normal()
            })
            .collect();
        let b: Vec<f64> = (0..5)
            .map({
                let mut s = Stream::new(7, 1);
                move |_| s.normal()
            })
            .collect();
        let c: Vec<f64> = (0..5)
            .map({
                let mut s = Stream::new(7, 2);
                move |_| s.normal()
            })
            .collect();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn normal_moments() {
        let mut s = Stream::new(1, 1);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| s.normal()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(
            mean.abs() < 0.01 && (var - 1.0).abs() < 0.01,
            "{mean} {var}"
        );
    }
}
