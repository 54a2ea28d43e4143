//! The online detector (4.16) with the residual evaluation (4.18) and the
//! decision (4.20), stepped at 100 Hz on the simulator's measurements.
//!
//! Per step (spec §F.3): clamp `v̂x`, weights `α̂` from
//! [`lpvev_rt::weights::BoxWeights`] on `(1/v̂x, 1/v̂x²)`, gain
//! `L(α̂) = G₂(α̂)⁻¹ L̃(α̂)` from [`lpvev_rt::blend::slack_gain`], residual
//! `Rₑ = y − C_y x̂` into [`lpvev_rt::detector::Detector`] (growing window:
//! `J_k = (1/k) Σ Rₑ²`, the discrete (4.18)), then `x̂` propagated by the
//! exact ZOH discretisation of the frozen `(Ā − L C_y, [B̄ L])` (explicit
//! Euler would be unstable for error poles down to −1600 s⁻¹).

use faer::Mat;
use lpvev_lpv::lti::discretize::expm;
use lpvev_lpv::synthesis::fault_detector::DetectorDesign;
use lpvev_rt::blend::{blend, slack_gain};
use lpvev_rt::detector::{Detector, Evaluation};
use lpvev_rt::weights::BoxWeights;

use crate::error::AppError;

/// One detector sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Time `[s]`.
    pub t: f64,
    /// Residual `Rₑ` [rad/s].
    pub residual: f64,
    /// `J(t)` [(rad/s)²].
    pub j: f64,
    /// Alarm flag of (4.20).
    pub alarm: bool,
    /// Estimated yaw rate [rad/s].
    pub r_hat: f64,
}

/// The detector state and its vertex data.
pub struct OnlineDetector {
    weights: BoxWeights<f64, 2, 4>,
    a: [[[f64; 2]; 2]; 4],
    b: [[[f64; 1]; 2]; 4],
    g2: [[[f64; 2]; 2]; 4],
    l_tilde: [[[f64; 1]; 2]; 4],
    v_range: (f64, f64),
    h: f64,
    x: [f64; 2],
    eval: Detector<f64, 1, 1, 0>,
}

fn runtime(message: impl Into<String>) -> AppError {
    AppError::Runtime {
        what: "chapter-4 detector".into(),
        message: message.into(),
    }
}

fn arr2(m: &Mat<f64>) -> [[f64; 2]; 2] {
    [[m[(0, 0)], m[(0, 1)]], [m[(1, 0)], m[(1, 1)]]]
}

fn arr1(m: &Mat<f64>) -> [[f64; 1]; 2] {
    [[m[(0, 0)]], [m[(1, 0)]]]
}

impl OnlineDetector {
    /// From a certified design, the step `h` `[s]`, the threshold `J_th`
    /// (`+∞`: never alarms) and the warm-up `t_w` `[s]`.
    pub fn new(
        design: &DetectorDesign,
        h: f64,
        threshold: f64,
        warmup: f64,
    ) -> Result<Self, AppError> {
        let md = &design.model;
        let (a, b) = md.rho_range();
        let weights = BoxWeights::new([a, a * a], [b, b * b])
            .map_err(|e| runtime(format!("weights: {e:?}")))?;
        let verts = md.vertices();
        if verts.len() != 4 || design.g2.len() != 4 || design.l_tilde.len() != 4 {
            return Err(runtime("expected four vertices"));
        }
        let mut av = [[[0.0; 2]; 2]; 4];
        let mut bv = [[[0.0; 1]; 2]; 4];
        let mut g2 = [[[0.0; 2]; 2]; 4];
        let mut lt = [[[0.0; 1]; 2]; 4];
        for i in 0..4 {
            av[i] = arr2(&verts[i].a);
            bv[i] = arr1(&verts[i].b);
            g2[i] = arr2(&design.g2[i]);
            lt[i] = arr1(&design.l_tilde[i]);
        }
        let eval = Detector::new(
            [[1.0]],
            threshold,
            (warmup / h).round() as u64,
            Evaluation::MeanSquare,
        )
        .map_err(|e| runtime(format!("evaluation: {e:?}")))?;
        Ok(OnlineDetector {
            weights,
            a: av,
            b: bv,
            g2,
            l_tilde: lt,
            v_range: (md.v_min, md.v_max),
            h,
            x: [0.0; 2],
            eval,
        })
    }

    /// One step at time `t` with the driver's command `δ_d` `[rad]`, the
    /// measured yaw rate `y` [rad/s] and the measured speed `v̂x` [m/s].
    pub fn step(&mut self, t: f64, delta_d: f64, y: f64, vx_hat: f64) -> Result<Sample, AppError> {
        if !(delta_d.is_finite() && y.is_finite() && vx_hat.is_finite()) {
            return Err(runtime(format!(
                "non-finite input at t = {t}: δ_d = {delta_d}, y = {y}, v̂x = {vx_hat}"
            )));
        }
        let v = vx_hat.clamp(self.v_range.0, self.v_range.1);
        let alpha = self
            .weights
            .weights(&[1.0 / v, 1.0 / (v * v)])
            .map_err(|e| runtime(format!("weights at v̂x = {v}: {e:?}")))?;
        let l = slack_gain(&self.g2, &self.l_tilde, &alpha)
            .map_err(|e| runtime(format!("gain at v̂x = {v}: {e:?}")))?;
        let a = blend(&self.a, &alpha);
        let b = blend(&self.b, &alpha);
        let r_hat = self.x[1];
        let d = self
            .eval
            .update(&[y - r_hat])
            .map_err(|e| runtime(format!("evaluation at t = {t}: {e:?}")))?;
        // Augmented [[Ā − L C_y, B̄, L], [0, 0, 0]] h → (Φ, Γ_δ, Γ_y).
        let mut m = Mat::<f64>::zeros(4, 4);
        for i in 0..2 {
            for j in 0..2 {
                m[(i, j)] = a[i][j] * self.h;
            }
            m[(i, 1)] -= l[i][0] * self.h;
            m[(i, 2)] = b[i][0] * self.h;
            m[(i, 3)] = l[i][0] * self.h;
        }
        let e = expm(&m);
        let x = self.x;
        let next = [
            e[(0, 0)] * x[0] + e[(0, 1)] * x[1] + e[(0, 2)] * delta_d + e[(0, 3)] * y,
            e[(1, 0)] * x[0] + e[(1, 1)] * x[1] + e[(1, 2)] * delta_d + e[(1, 3)] * y,
        ];
        if !(next[0].is_finite() && next[1].is_finite()) {
            return Err(runtime(format!("state overflow at t = {t}")));
        }
        self.x = next;
        Ok(Sample {
            t,
            residual: d.residual[0],
            j: d.j,
            alarm: d.alarm,
            r_hat,
        })
    }
}
