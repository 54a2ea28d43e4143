//! The chapter-4 online detector at the application's fixed step: the
//! certified design's vertex data handed to [`lpvev_rt::fault_detector`]
//! (the scheduled residual generator (4.16), the evaluation (4.18) and the
//! decision (4.20); `docs/theory/ch4.md`), stepped at 100 Hz on the
//! simulator's measurements.

use faer::Mat;
use lpvev_lpv::synthesis::fault_detector::DetectorDesign;
use lpvev_rt::fault_detector::{FaultDetector, FaultDetectorData};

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

/// The detector state and its vertex data, stepped every `h`.
pub struct OnlineDetector {
    inner: FaultDetector<f64>,
    h: f64,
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

/// The online data of a certified design: the model's vertex matrices
/// `Āⱼ`, `B̄ⱼ`, the design's `G₂ⱼ`, `L̃ⱼ` and the speed range.
pub fn detector_data(design: &DetectorDesign) -> Result<FaultDetectorData<f64>, AppError> {
    let md = &design.model;
    let verts = md.vertices();
    if verts.len() != 4 || design.g2.len() != 4 || design.l_tilde.len() != 4 {
        return Err(runtime("expected four vertices"));
    }
    Ok(FaultDetectorData {
        a: std::array::from_fn(|i| arr2(&verts[i].a)),
        b: std::array::from_fn(|i| arr1(&verts[i].b)),
        g2: std::array::from_fn(|i| arr2(&design.g2[i])),
        l_tilde: std::array::from_fn(|i| arr1(&design.l_tilde[i])),
        v_range: (md.v_min, md.v_max),
    })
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
        let data = detector_data(design)?;
        let inner = FaultDetector::new(data, threshold, (warmup / h).round() as u64)
            .map_err(|e| runtime(format!("detector data: {e:?}")))?;
        Ok(OnlineDetector { inner, h })
    }

    /// One step at time `t` with the steering input `δ` `[rad]`, the
    /// measured yaw rate `y` [rad/s] and the measured speed `v̂x` [m/s].
    pub fn step(&mut self, t: f64, delta: f64, y: f64, vx_hat: f64) -> Result<Sample, AppError> {
        let s = self.inner.step(delta, y, vx_hat, self.h).map_err(|e| {
            runtime(format!(
                "at t = {t} (δ = {delta}, y = {y}, v̂x = {vx_hat}): {e:?}"
            ))
        })?;
        Ok(Sample {
            t,
            residual: s.residual,
            j: s.j,
            alarm: s.alarm,
            r_hat: s.r_hat,
        })
    }
}
