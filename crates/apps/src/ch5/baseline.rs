//! The baseline the chapter-5 controller is compared with
//! (docs/theory/ch5.md#baseline): static yaw-rate feedback
//! `ΔM₁ = k (Ω_z − r_r)` on the same actuator (equal and opposite front
//! motor forces), the same gyro and the same failed steering motor, with
//! the gain `k < 0` tuned per manoeuvre by a sweep that minimises the
//! worst RMS tracking error over `λ ∈ {−1, 0, 1}`.

use lpvev_vehicle::closed_loop::{ControlOutput, Controller};
use lpvev_vehicle::manoeuvre::Manoeuvre;
use lpvev_vehicle::sensors::Measurement;
use lpvev_vehicle::VehicleParams;

use lpvev_lpv::synthesis::output_feedback::DynamicController;

use super::model::yaw_rate_reference;
use super::sim::{allocate, log_columns, simulate_with, Run, CONTROL_PERIOD};
use crate::error::AppError;
use crate::metrics::rms;

/// The swept magnitudes `|k|` \[N·m/(rad/s)\]: a log grid from 10³ to
/// 10⁷, four points per decade (the H∞ design's `|D_k|` is 3.4·10⁵).
pub fn gain_grid() -> Vec<f64> {
    (0..=16)
        .map(|i| 10f64.powf(3.0 + 0.25 * i as f64))
        .collect()
}

/// `ΔM₁ = k (Ω_z − r_r)` at the chapter's 1 kHz, `k` \[N·m/(rad/s)\].
pub struct StaticYawFeedback {
    k: f64,
    params: VehicleParams,
    values: [f64; 5],
}

impl StaticYawFeedback {
    /// The static law with gain `k` (negative: a yaw-rate excess gives a
    /// restoring moment, the sign of the H∞ design's `D_k`).
    pub fn new(k: f64, params: &VehicleParams) -> Self {
        StaticYawFeedback {
            k,
            params: params.clone(),
            values: [0.0; 5],
        }
    }
}

impl Controller for StaticYawFeedback {
    fn period(&self) -> f64 {
        CONTROL_PERIOD
    }

    fn update(&mut self, _t: f64, y: &Measurement, _age: f64) -> ControlOutput {
        let r_ref = yaw_rate_reference(&self.params, y.vx_wheel, y.driver.delta_cmd);
        let err = y.r - r_ref;
        let dm1 = if err.is_finite() { self.k * err } else { 0.0 };
        let (out, fx) = allocate(&self.params, dm1);
        self.values = [r_ref, err, dm1, -fx, fx];
        out
    }

    fn log_columns(&self) -> Vec<String> {
        log_columns()
    }

    fn log_values(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(&self.values);
    }
}

/// RMS of `Ω_z − r_r` over a run \[rad/s\].
pub fn rms_error(r: &Run) -> f64 {
    let e: Vec<f64> = r.r.iter().zip(&r.r_ref).map(|(a, b)| a - b).collect();
    rms(&e)
}

/// One gain of the sweep: `k` and the RMS errors at `λ = −1, 0, 1`.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    /// The gain \[N·m/(rad/s)\] (negative).
    pub k: f64,
    /// RMS(Ω_z − r_r) at `λ = −1, 0, 1` \[rad/s\] (`∞` if a run failed).
    pub rms: [f64; 3],
}

impl SweepPoint {
    /// The worst of the three RMS errors.
    pub fn worst(&self) -> f64 {
        self.rms.iter().copied().fold(0.0, f64::max)
    }
}

/// The sweep of one manoeuvre and its best gain.
#[derive(Clone, Debug)]
pub struct Sweep {
    /// Every gain of [`gain_grid`].
    pub points: Vec<SweepPoint>,
    /// Index of the gain with the least worst-case RMS error.
    pub best: usize,
    /// The runs of the best gain at `λ = −1, 0, 1`.
    pub best_runs: [Run; 3],
}

impl Sweep {
    /// The best point.
    pub fn best_point(&self) -> &SweepPoint {
        &self.points[self.best]
    }
}

/// Sweeps `−|k|` over [`gain_grid`] on `m` with the three plants
/// `cars = [λ = −1, 0, 1]` and keeps the gain with the least worst RMS
/// error.  A run the simulator stops (divergence) counts as `∞`.
pub fn sweep(cars: &[VehicleParams; 3], m: &Manoeuvre, name: &str) -> Result<Sweep, AppError> {
    let run = |k: f64, car: &VehicleParams| -> Result<Run, AppError> {
        let c: Box<dyn Controller> = Box::new(StaticYawFeedback::new(k, car));
        simulate_with(car, m, Some(c), &format!("{name}, static k = {k:.3e}"))
    };
    let mut points = Vec::new();
    for mag in gain_grid() {
        let k = -mag;
        let mut rms_v = [f64::INFINITY; 3];
        for (slot, car) in rms_v.iter_mut().zip(cars) {
            if let Ok(r) = run(k, car) {
                let v = rms_error(&r);
                if v.is_finite() && finished(&r, m) {
                    *slot = v;
                }
            }
        }
        points.push(SweepPoint { k, rms: rms_v });
    }
    let best = (0..points.len())
        .min_by(|&a, &b| points[a].worst().total_cmp(&points[b].worst()))
        .ok_or_else(|| AppError::Other("chapter 5: empty gain sweep".into()))?;
    let k = points[best].k;
    let best_runs = [run(k, &cars[0])?, run(k, &cars[1])?, run(k, &cars[2])?];
    Ok(Sweep {
        points,
        best,
        best_runs,
    })
}

/// Whether a run reached the manoeuvre's end (the simulator stops a
/// diverging run early).
fn finished(r: &Run, m: &Manoeuvre) -> bool {
    r.t.last().is_some_and(|&t| t >= m.duration - 0.05)
}

/// The DC gain `K(0) = D_k − C_k A_k⁻¹ B_k` \[N·m/(rad/s)\] of the
/// frozen controller at `vertex` (`h = e_vertex`) of a SISO order-2
/// design (docs/theory/ch5.md#baseline); `NaN` for a singular `A_k`.
pub fn dc_gain(k: &DynamicController, vertex: usize) -> f64 {
    let a = &k.ak[vertex][vertex];
    let (b, c) = (&k.bk[vertex], &k.ck[vertex]);
    let det = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)];
    if det == 0.0 || k.order() != 2 {
        return f64::NAN;
    }
    // A⁻¹ B by the 2 × 2 adjugate.
    let x0 = (a[(1, 1)] * b[(0, 0)] - a[(0, 1)] * b[(1, 0)]) / det;
    let x1 = (-a[(1, 0)] * b[(0, 0)] + a[(0, 0)] * b[(1, 0)]) / det;
    k.dk[(0, 0)] - (c[(0, 0)] * x0 + c[(0, 1)] * x1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ch5::{design_options, model};
    use lpvev_lpv::synthesis::output_feedback::output_feedback;
    use lpvev_vehicle::presets;

    /// The closed-form DC gain equals the steady output of the online
    /// exact-ZOH block (an independent implementation of the same
    /// controller) held at each vertex with a constant unit input.
    #[test]
    fn dc_gain_matches_the_steady_output_of_the_online_block() {
        let p = presets::car_ch5();
        let plant = model::design_plant(&p).unwrap();
        let d = output_feedback(&plant, &design_options(true)).unwrap();
        let k = &d.controller;
        for vertex in 0..2 {
            let mut block = crate::ch5::sim::online_block(k).unwrap();
            let mut eta = [0.0; 2];
            eta[vertex] = 1.0;
            let mut u = 0.0;
            for _ in 0..60_000 {
                u = block.step(&eta, &[1.0]).unwrap()[0];
            }
            let want = dc_gain(k, vertex);
            assert!(
                (u - want).abs() <= 1e-6 * want.abs(),
                "vertex {vertex}: block {u} vs closed form {want}"
            );
        }
    }

    /// A static gain on the simulator: the steady J-turn error falls as
    /// |k| grows on the low-gain side (a proportional loop's steady error
    /// is ∝ 1/(1 + |k| G(0))), so the sweep's objective is informative.
    #[test]
    fn static_feedback_error_falls_with_the_gain_at_low_gains() {
        let p = presets::car_ch5();
        let m = Manoeuvre::ch5_j_turn(1.0);
        let err = |k: f64| {
            let c: Box<dyn Controller> = Box::new(StaticYawFeedback::new(k, &p));
            rms_error(&simulate_with(&p, &m, Some(c), "static").unwrap())
        };
        let (e1, e2, e3) = (err(-1e3), err(-1e4), err(-5e4));
        assert!(e1 > e2 && e2 > e3, "{e1} {e2} {e3}");
    }
}
