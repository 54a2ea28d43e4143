//! The online part of a `fault_detector` design (Corollary 4.1), run with
//! `lpvev-rt`: `replay` and `simulate` go through [`OnlineDetector`], the
//! design file's data in [`lpvev_rt::fault_detector::FaultDetector`] (the
//! detector (4.16), evaluation (4.18) and decision (4.20), exact ZOH per
//! step: docs/theory/ch4.md#runtime) behind the nominal actuator model.
//!
//! The steering input `δ` is the nominal actuator response to the
//! commanded road-wheel angle (`lpvev_apps::ch4::ActuatorModel`, the
//! design vehicle's servo lag and rate limit), as in chapter 4: the
//! detector compares the yaw rate with what a healthy actuator would do.

use lpvev_apps::ch4::ActuatorModel;
use lpvev_rt::fault_detector::{FaultDetector, FaultDetectorData};
use lpvev_rt::RtError;

use crate::error::CliError;
use crate::matrix::per_vertex_rows;
use crate::recipe::design_file::DetailedDesign;

/// One detector output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DetectorSample {
    /// Residual `Rₑ = y − r̂` [rad/s].
    pub residual: f64,
    /// `J` [(rad/s)²].
    pub j: f64,
    /// Alarm of (4.20).
    pub alarm: bool,
    /// `r̂` before the step [rad/s].
    pub r_hat: f64,
    /// `δ` fed to the detector (actuator-model output) `[rad]`.
    pub delta: f64,
}

/// The detector of a `fault_detector` design file.
#[derive(Clone, Debug)]
pub struct OnlineDetector {
    det: FaultDetector<f64>,
    actuator: ActuatorModel,
}

/// The vertex data of a detector design: `(Āⱼ, B̄ⱼ, G₂ⱼ, L̃ⱼ)`.
pub type DetectorData = (
    [[[f64; 2]; 2]; 4],
    [[[f64; 1]; 2]; 4],
    [[[f64; 2]; 2]; 4],
    [[[f64; 1]; 2]; 4],
);

/// Reads `vertices[j].a`, `.b`, `g2` and `gains` (`L̃ⱼ`).
pub fn detector_data(d: &DetailedDesign) -> Result<DetectorData, String> {
    let own: &super::Data =
        crate::recipe::detailed::own(d, "fault_detector").map_err(crate::recipe::field_message)?;
    Ok((
        per_vertex_rows(own.vertices.iter().map(|v| &v.a), "vertices[].a")?,
        per_vertex_rows(own.vertices.iter().map(|v| &v.b), "vertices[].b")?,
        per_vertex_rows(&own.g2, "g2")?,
        per_vertex_rows(&d.data.gains, "gains")?,
    ))
}

impl OnlineDetector {
    /// From a `fault_detector` design file, the threshold `J_th` (`+∞`:
    /// never alarms), the warm-up in samples and the actuator model.
    pub fn new(
        d: &DetailedDesign,
        threshold: f64,
        warmup_samples: u64,
        actuator: ActuatorModel,
    ) -> Result<Self, CliError> {
        if d.recipe != "fault_detector" {
            return Err(CliError::Usage(format!(
                "the design is a {} design, not a fault_detector",
                d.recipe
            )));
        }
        let (a, b, g2, l_tilde) = detector_data(d).map_err(CliError::Usage)?;
        let (lo, hi) = (d.scheduling.v_min_mps, d.scheduling.v_max_mps);
        if !(lo.is_finite() && lo > 0.0 && hi.is_finite() && hi > lo) {
            return Err(CliError::Usage(format!(
                "field `scheduling`: v_min_mps = {lo}, v_max_mps = {hi}: need 0 < v_min < v_max"
            )));
        }
        let data = FaultDetectorData {
            a,
            b,
            g2,
            l_tilde,
            v_range: (lo, hi),
        };
        let det = FaultDetector::new(data, threshold, warmup_samples)
            .map_err(|e| CliError::Runtime(format!("detector (threshold must be ≥ 0): {e:?}")))?;
        Ok(OnlineDetector { det, actuator })
    }

    /// One sample: commanded road-wheel angle `δ_d` `[rad]`, measured yaw
    /// rate `y` [rad/s] and speed `v̂x` [m/s]; then the state is propagated
    /// over `h` `[s]` (`h = 0`: evaluation only, e.g. the last row of a log).
    /// Errors leave the state unchanged.
    pub fn step(
        &mut self,
        delta_d: f64,
        y: f64,
        vx_hat: f64,
        h: f64,
    ) -> Result<DetectorSample, RtError> {
        // The rt detector checks the actuator output δ; the command δ_d is
        // this wrapper's input.
        if !delta_d.is_finite() {
            return Err(RtError::NonFinite);
        }
        let delta = self.actuator.delta;
        let s = self.det.step(delta, y, vx_hat, h)?;
        if h > 0.0 {
            self.actuator.step(delta_d, h);
        }
        Ok(DetectorSample {
            residual: s.residual,
            j: s.j,
            alarm: s.alarm,
            r_hat: s.r_hat,
            delta,
        })
    }

    /// The state estimate `x̂ = [β̂ r̂]`.
    #[cfg(test)]
    pub fn state(&self) -> [f64; 2] {
        self.det.state()
    }
}

/// The nominal actuator model of a design's vehicle (its steering servo).
pub fn actuator_of(d: &DetailedDesign) -> Result<ActuatorModel, CliError> {
    let p = d
        .spec
        .vehicle
        .resolve()
        .map_err(|e| CliError::Usage(format!("field `spec.vehicle`: {e}")))?;
    Ok(ActuatorModel {
        tau: p.steering.tau_actuator,
        rate_max: p.steering.rate_max,
        delta: 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recipe::DesignSpec;

    fn book_design() -> DetailedDesign {
        let spec: DesignSpec = toml::from_str(include_str!(
            "../../../../../examples/ch4_fault_detector.toml"
        ))
        .unwrap();
        crate::recipe::detailed_design(&spec).unwrap()
    }

    #[test]
    fn matches_the_chapter_4_detector_on_a_recorded_input() {
        // Independent implementation: the chapter-4 application's detector
        // (matrix exponential of the augmented system, its own data path
        // from the lpv design), same design settings, same inputs.
        let file = book_design();
        let design = lpvev_apps::ch4::design(&lpvev_apps::ch4::design_model(), 0.5).unwrap();
        let h = 0.01;
        let th = 1e-4;
        let mut app = lpvev_apps::ch4::OnlineDetector::new(&design, h, th, 0.5).unwrap();
        let act = ActuatorModel {
            tau: 0.05,
            rate_max: 1.0,
            delta: 0.0,
        };
        let mut model = act;
        let mut ours = OnlineDetector::new(&file, th, 50, act).unwrap();
        let mut worst: f64 = 0.0;
        let mut alarms = 0;
        for k in 0..1500 {
            let t = k as f64 * h;
            let delta_d = 0.05 * (1.3 * t).sin() + 0.02 * (4.1 * t).cos();
            let vx = 3.0 + 2.5 * (0.2 * t).sin() + if t > 9.0 { 6.0 } else { 0.0 };
            // A yaw rate that departs from the model after 10 s.
            let y = 0.3 * delta_d * vx.min(10.0) / 2.0 + if t > 10.0 { 0.05 } else { 0.0 };
            let delta_m = model.delta;
            model.step(delta_d, h);
            let a = app.step(t, delta_m, y, vx).unwrap();
            let b = ours.step(delta_d, y, vx, h).unwrap();
            assert_eq!(b.delta, delta_m);
            let scale = a.j.abs().max(1e-12);
            worst = worst.max((a.j - b.j).abs() / scale);
            assert!(
                (a.r_hat - b.r_hat).abs() <= 1e-9 * (1.0 + a.r_hat.abs()),
                "t {t}: r̂ {} vs {}",
                a.r_hat,
                b.r_hat
            );
            assert_eq!(a.alarm, b.alarm, "t {t}");
            alarms += usize::from(b.alarm);
        }
        assert!(worst < 1e-7, "J relative difference {worst}");
        assert!(alarms > 0, "the departure after 10 s is flagged");
    }

    #[test]
    fn bad_inputs_leave_the_state_unchanged() {
        let file = book_design();
        let act = ActuatorModel {
            tau: 0.05,
            rate_max: 1.0,
            delta: 0.0,
        };
        let mut d = OnlineDetector::new(&file, 1.0, 0, act).unwrap();
        d.step(0.02, 0.1, 5.0, 0.01).unwrap();
        let before = d.state();
        assert_eq!(d.step(f64::NAN, 0.1, 5.0, 0.01), Err(RtError::NonFinite));
        assert_eq!(d.step(0.0, 0.1, 5.0, -1.0), Err(RtError::InvalidData));
        assert_eq!(d.state(), before);
        // Missing vertex data is a usage error naming the field.
        let mut broken = file.clone();
        let mut own: crate::recipe::fault_detector::Data = broken
            .data
            .own
            .get::<crate::recipe::fault_detector::Data>()
            .unwrap()
            .clone();
        own.g2.clear();
        broken.data.own = crate::recipe::design_file::RecipeData(Box::new(own));
        let e = OnlineDetector::new(&broken, 1.0, 0, act).unwrap_err();
        assert!(e.to_string().contains("g2"), "{e}");
        assert!(OnlineDetector::new(&file, -1.0, 0, act).is_err());
    }
}
