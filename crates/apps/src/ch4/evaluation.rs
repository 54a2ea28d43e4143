//! Residual evaluation of the chosen detector: the residual `Rₑ` of (4.16)
//! restricted to the design band, a sliding-window form of (4.18), the
//! effectiveness-loss statistic of the variant (an input-dependent
//! threshold), and the speed fusion of the scheduling input; all causal,
//! one sample at a time.
//!
//! * [`SpeedFusion`]: `v̇_f = a_x + (v̂x − v_f)/τ` — the accelerometer
//!   carries the speed, the perturbed `v̂x` (±5 %, held 0.1 s) corrects it
//!   (< 1 % RMS error left at `τ` = 2 s, see the chapter-4 tests).
//! * [`BandFilter`]: 2nd-order Butterworth low-pass at `f_c` (bilinear,
//!   pre-warped) followed by a 1st-order high-pass at `f_h`.  In-band the
//!   fault passes (the H− bound of Corollary 4.1 holds on `[0, ϖ]`); the
//!   gyro's white noise (σ = 0.003 rad/s, 9e-6 (rad/s)² of the ≈1.4e-5 of
//!   the unfiltered fault-free `J`) and its constant bias (0.002 rad/s,
//!   4e-6 (rad/s)²) carry no fault information and are removed.
//! * [`WindowedMeanSquare`]: `J_T(t) = (1/T) ∫_{t−T}^{t} R²` — (4.18) over
//!   the last `T` seconds instead of `[0, t]`, so a fault at 58.3 s is not
//!   diluted by the 58 s before it.
//! * [`LossEstimator`]: `θ̂(t) = ∫ R s / ∫ s²` over the last `T_θ` seconds,
//!   where `s` is the (filtered) residual that a complete loss of the
//!   steering (`δ_f = −δ`) would produce — the detector's own error system
//!   driven by the servo model's `δ`.  `θ̂` estimates the lost fraction of
//!   the commanded angle (0.05 for the 95 % fault); it is evaluated only
//!   while the window's RMS of `s` is at least `s_min` (enough steering to
//!   judge the effectiveness; otherwise 0).  The decision `θ̂ > θ_th` is the
//!   test `∫ R s > θ_th ∫ s²`: a threshold that scales with the steering
//!   activity, i.e. an input-dependent threshold.

use crate::error::AppError;

fn runtime(message: impl Into<String>) -> AppError {
    AppError::Runtime {
        what: "chapter-4 residual evaluation".into(),
        message: message.into(),
    }
}

/// Butterworth low-pass (2nd order) then first-order high-pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BandFilter {
    b: [f64; 3],
    a: [f64; 2],
    x: [f64; 2],
    y: [f64; 2],
    hp: f64,
    hp_in: f64,
    hp_out: f64,
}

impl BandFilter {
    /// Low-pass at `fc` `[Hz]`, high-pass at `fh` `[Hz]` (0: none), step `h` `[s]`.
    pub fn new(fc: f64, fh: f64, h: f64) -> Result<Self, AppError> {
        if !(h > 0.0 && fc > 0.0 && fc < 0.5 / h && fh >= 0.0 && fh < fc) {
            return Err(runtime(format!(
                "band filter: need 0 ≤ fh < fc < 1/(2h), got fc = {fc} Hz, fh = {fh} Hz, h = {h} s"
            )));
        }
        let k = (std::f64::consts::PI * fc * h).tan();
        let q = std::f64::consts::FRAC_1_SQRT_2;
        let n = 1.0 / (1.0 + k / q + k * k);
        Ok(BandFilter {
            b: [k * k * n, 2.0 * k * k * n, k * k * n],
            a: [2.0 * (k * k - 1.0) * n, (1.0 - k / q + k * k) * n],
            x: [0.0; 2],
            y: [0.0; 2],
            hp: if fh > 0.0 {
                1.0 / (1.0 + 2.0 * std::f64::consts::PI * fh * h)
            } else {
                1.0
            },
            hp_in: 0.0,
            hp_out: 0.0,
        })
    }

    /// One sample.
    pub fn step(&mut self, x0: f64) -> f64 {
        let y0 = self.b[0] * x0 + self.b[1] * self.x[0] + self.b[2] * self.x[1]
            - self.a[0] * self.y[0]
            - self.a[1] * self.y[1];
        self.x = [x0, self.x[0]];
        self.y = [y0, self.y[0]];
        if self.hp >= 1.0 {
            return y0;
        }
        let out = self.hp * (self.hp_out + y0 - self.hp_in);
        self.hp_in = y0;
        self.hp_out = out;
        out
    }
}

/// Mean of `x²` over the last `n` samples (fewer at the start).
#[derive(Clone, Debug, PartialEq)]
pub struct WindowedMeanSquare {
    buf: Vec<f64>,
    head: usize,
    filled: usize,
    sum: f64,
}

impl WindowedMeanSquare {
    /// Window of `n ≥ 1` samples.
    pub fn new(n: usize) -> Result<Self, AppError> {
        if n == 0 {
            return Err(runtime("window: need at least one sample"));
        }
        Ok(WindowedMeanSquare {
            buf: vec![0.0; n],
            head: 0,
            filled: 0,
            sum: 0.0,
        })
    }

    /// Adds `x` and returns the current mean square.
    pub fn step(&mut self, x: f64) -> f64 {
        let sq = x * x;
        self.sum += sq - self.buf[self.head];
        self.buf[self.head] = sq;
        self.head = (self.head + 1) % self.buf.len();
        self.filled = (self.filled + 1).min(self.buf.len());
        // Re-sum once per pass to keep the running sum free of drift.
        if self.head == 0 {
            self.sum = self.buf.iter().sum();
        }
        self.sum.max(0.0) / self.filled as f64
    }
}

/// `θ̂ = Σ r s / Σ s²` over the last `n` samples, 0 while `RMS(s) < s_min`.
#[derive(Clone, Debug, PartialEq)]
pub struct LossEstimator {
    rs: Vec<f64>,
    ss: Vec<f64>,
    head: usize,
    filled: usize,
    sum_rs: f64,
    sum_ss: f64,
    s_min: f64,
}

impl LossEstimator {
    /// Window of `n ≥ 1` samples, activity gate `s_min` [rad/s].
    pub fn new(n: usize, s_min: f64) -> Result<Self, AppError> {
        if n == 0 || s_min.is_nan() || s_min <= 0.0 {
            return Err(runtime(format!(
                "loss estimator: need n ≥ 1 and s_min > 0, got n = {n}, s_min = {s_min}"
            )));
        }
        Ok(LossEstimator {
            rs: vec![0.0; n],
            ss: vec![0.0; n],
            head: 0,
            filled: 0,
            sum_rs: 0.0,
            sum_ss: 0.0,
            s_min,
        })
    }

    /// Adds the filtered residual `r` and signature `s`; returns `θ̂`.
    pub fn step(&mut self, r: f64, s: f64) -> f64 {
        let (a, b) = (r * s, s * s);
        self.sum_rs += a - self.rs[self.head];
        self.sum_ss += b - self.ss[self.head];
        self.rs[self.head] = a;
        self.ss[self.head] = b;
        self.head = (self.head + 1) % self.rs.len();
        self.filled = (self.filled + 1).min(self.rs.len());
        if self.head == 0 {
            self.sum_rs = self.rs.iter().sum();
            self.sum_ss = self.ss.iter().sum();
        }
        if self.sum_ss / (self.filled as f64) < self.s_min * self.s_min {
            0.0
        } else {
            self.sum_rs / self.sum_ss
        }
    }
}

/// Complementary speed filter `v̇_f = a_x + (v̂x − v_f)/τ`: the measured
/// longitudinal acceleration carries the speed between samples, the noisy
/// speed measurement `v̂x` corrects it with time constant `τ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedFusion {
    tau: f64,
    v: Option<f64>,
}

impl SpeedFusion {
    /// Time constant `τ > 0` `[s]`.
    pub fn new(tau: f64) -> Result<Self, AppError> {
        if tau.is_nan() || tau <= 0.0 {
            return Err(runtime(format!("speed fusion: need τ > 0, got {tau}")));
        }
        Ok(SpeedFusion { tau, v: None })
    }

    /// One step of length `h` `[s]` with the measured speed [m/s] and
    /// longitudinal acceleration [m/s²]; returns the filtered speed.
    pub fn step(&mut self, vx_meas: f64, ax: f64, h: f64) -> f64 {
        let v = match self.v {
            None => vx_meas,
            Some(v) => {
                let a = (-h / self.tau).exp();
                // Exact step of the first-order correction, acceleration integrated.
                a * (v + h * ax) + (1.0 - a) * vx_meas
            }
        };
        self.v = Some(v);
        v
    }
}

/// Page's CUSUM of the loss signature (docs/theory/ch4.md#loss-cusum):
/// `g_k = max(0, g_{k−1} + s_k (r_k − θ₁ s_k / 2))`, the cumulative
/// log-likelihood ratio of "`r = θ₁ s` + white noise" against "`r` = white
/// noise" (up to the noise variance), reset at 0.  A fault-free residual
/// uncorrelated with `s` drifts it down at `θ₁ s²/2` per sample; a loss of
/// the fraction `θ` up at `(θ − θ₁/2) s²`.  Unlike the windowed `θ̂` it
/// accumulates the evidence over as long as the fault lasts, and it needs
/// no activity gate (without steering, `s = 0` and `g` stays put).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LossCusum {
    theta1: f64,
    g: f64,
}

impl LossCusum {
    /// The CUSUM tuned to the lost fraction `θ₁ > 0`.
    pub fn new(theta1: f64) -> Result<Self, AppError> {
        if !(theta1.is_finite() && theta1 > 0.0) {
            return Err(runtime(format!(
                "loss CUSUM: need a finite θ₁ > 0, got {theta1}"
            )));
        }
        Ok(LossCusum { theta1, g: 0.0 })
    }

    /// Adds the filtered residual `r` and signature `s`; returns `g`.
    pub fn step(&mut self, r: f64, s: f64) -> f64 {
        self.g = (self.g + s * (r - 0.5 * self.theta1 * s)).max(0.0);
        self.g
    }
}
