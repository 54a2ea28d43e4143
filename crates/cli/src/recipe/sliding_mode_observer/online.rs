//! The online part of a `sliding_mode_observer` design (Theorem 2.1, the
//! observer (2.8) with the discontinuous terms (2.16)), run with
//! `lpvev-rt`: `replay`, `simulate` and `export` go through
//! [`smo_data`] and [`OnlineSmo`].
//!
//! Per step (`lpvev_rt::sliding_mode`):
//!
//! 1. the *measured* speed `v̂x` clipped to the design range, weights `α̂`
//!    of the 4-vertex rectangle in `(1/v̂x, 1/v̂x²)`
//!    (`lpvev_rt::sliding_mode::RectangleWeights`, the canonical vertex order
//!    of the design file);
//! 2. `L(α̂) = F(α̂)⁻¹ L̂(α̂)`, the switching gain
//!    `κ = (c₁(α̂) + c₂(α̂) x̂ᵀx̂)/(2 e_yᵀe_y)` with the dead zone or boundary
//!    layer `ε_y` of the design file, and the linearly implicit step of
//!    `lpvev_rt::sliding_mode::SlidingModeObserver::step`.
//!
//! The design file carries everything the step needs, beside the envelope:
//! `vertices[j].a`, `.b1` (`Aⱼ`, `B₁ⱼ`), `c`, `f` (`Fⱼ`), `p`, `c1`, `c2`
//! (`c₁ⱼ = δ₂²/ψ₃ ‖P B₂ⱼ‖²`, `c₂ⱼ = ψ₁(1 + ψ₄) ζⱼ²`), `switching`,
//! `eps_y_radps`; `gains` are `L̂ⱼ`.

use lpvev_lpv::model::Measurement;
use lpvev_rt::feedthrough::remove_feedthrough;
use lpvev_rt::sliding_mode::{
    RectangleWeights, SlidingModeData, SlidingModeObserver, SmoStep, Switching,
};
use lpvev_rt::RtError;

use crate::error::CliError;
use crate::matrix::{from_rows, per_vertex_constants, per_vertex_rows as four};
use crate::recipe::design_file::DetailedDesign;
use crate::recipe::measurements::{of_outputs, Sensed, MAX_OUTPUTS};
use crate::recipe::sideslip::SideslipObserver;
use crate::recipe::sliding_mode_observer::SwitchingForm;

/// Number of vertices of the chapter-2 rectangle.
pub const NV: usize = 4;

/// A scheduled output map: `Cⱼ` (`NY × 2`) and the steering feedthrough
/// `D_δⱼ` (`NY × 1`) per vertex.
pub type ScheduledOutput<const NY: usize> = ([[[f64; 2]; NY]; NV], [[[f64; 1]; NY]; NV]);

/// Everything of a design file the online observer of `NY` outputs
/// needs, checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoFileData<const NY: usize = 1> {
    /// The measured outputs, in the order of the rows of `C`.
    pub outputs: [Measurement; NY],
    /// `Aⱼ`.
    pub a: [[[f64; 2]; 2]; NV],
    /// `B₁ⱼ` (the steering angle `δ`).
    pub b1: [[[f64; 1]; 2]; NV],
    /// `B₂ⱼ` (the yaw moment `M_z`, the design's disturbance `ω`).
    pub b2: [[[f64; 1]; 2]; NV],
    /// `Fⱼ`.
    pub f: [[[f64; 2]; 2]; NV],
    /// `L̂ⱼ`.
    pub l_hat: [[[f64; NY]; 2]; NV],
    /// `C`: the constant output map (the yaw rate alone), or the first
    /// vertex's of a scheduled one.
    pub c: [[f64; 2]; NY],
    /// A scheduled output map (the lateral acceleration measured): `Cⱼ`
    /// and the steering feedthrough `D_δⱼ` per vertex.
    pub scheduled: Option<ScheduledOutput<NY>>,
    /// `P ≻ 0`.
    pub p: [[f64; 2]; 2],
    /// `c₁ⱼ` (≥ 0).
    pub c1: [f64; NV],
    /// `c₂ⱼ` (≥ 0).
    pub c2: [f64; NV],
    /// Dead zone or boundary layer.
    pub switching: SwitchingForm,
    /// `ε_y` [rad/s] (> 0).
    pub eps_y: f64,
    /// Lowest scheduling speed [m/s].
    pub v_min: f64,
    /// Highest scheduling speed [m/s].
    pub v_max: f64,
}

impl<const NY: usize> SmoFileData<NY> {
    /// The runtime switching form.
    pub fn rt_switching(&self) -> Switching<f64> {
        match self.switching {
            SwitchingForm::DeadZone => Switching::DeadZone { eps_y: self.eps_y },
            SwitchingForm::BoundaryLayer => Switching::BoundaryLayer { eps_y: self.eps_y },
            SwitchingForm::Off => Switching::Off,
        }
    }

    /// The runtime data with the step `h` `[s]`.
    pub fn rt_data(&self, h: f64) -> SlidingModeData<f64, 2, 1, NY, NV> {
        SlidingModeData {
            a: self.a,
            b1: self.b1,
            f: self.f,
            l_hat: self.l_hat,
            c: self.c,
            p: self.p,
            c1: self.c1,
            c2: self.c2,
            h,
            switching: self.rt_switching(),
        }
    }
}

/// The measured outputs of a `sliding_mode_observer` design file.
pub fn smo_outputs(d: &DetailedDesign) -> Result<Vec<Measurement>, String> {
    let x: &super::Data = crate::recipe::detailed::own(d, "sliding_mode_observer")
        .map_err(crate::recipe::field_message)?;
    match &x.outputs {
        Some(names) => of_outputs(names),
        None => Ok(vec![Measurement::YawRate]),
    }
}

/// Reads and checks the observer data of a `sliding_mode_observer` design
/// file of `NY` outputs (errors name the field).
pub fn smo_data<const NY: usize>(d: &DetailedDesign) -> Result<SmoFileData<NY>, String> {
    let x: &super::Data = crate::recipe::detailed::own(d, "sliding_mode_observer")
        .map_err(crate::recipe::field_message)?;
    let eps_y = x.eps_y_radps;
    if !(eps_y.is_finite() && eps_y > 0.0) {
        return Err(format!(
            "field `eps_y_radps` = {eps_y}: expected a finite number > 0"
        ));
    }
    let (v_min, v_max) = (d.scheduling.v_min_mps, d.scheduling.v_max_mps);
    if !(v_min.is_finite() && v_min > 0.0 && v_max.is_finite() && v_max > v_min) {
        return Err(format!(
            "field `scheduling`: v_min_mps = {v_min}, v_max_mps = {v_max}: need 0 < v_min < v_max"
        ));
    }
    if !d.scheduling.map.starts_with("InverseSpeedRectangle") {
        return Err(format!(
            "field `scheduling.map` = \"{}\": the sliding-mode observer runs on the InverseSpeedRectangle map",
            d.scheduling.map
        ));
    }
    let verts = &x.vertices;
    let outputs = smo_outputs(d)?;
    if outputs.len() != NY {
        return Err(format!(
            "field `outputs`: {} measured outputs; this reader takes {NY}",
            outputs.len()
        ));
    }
    let scheduled = match &x.output_vertices {
        None => None,
        Some(ov) => Some((
            four(ov.iter().map(|v| &v.c), "output_vertices[].c")?,
            four(ov.iter().map(|v| &v.d), "output_vertices[].d")?,
        )),
    };
    let c = match (&x.c, &scheduled) {
        (Some(c), _) => from_rows(c, "c")?,
        (None, Some((cv, _))) => cv[0],
        (None, None) => return Err("field `c`: missing (and no `output_vertices`)".into()),
    };
    if NY > 1 && scheduled.is_none() {
        return Err(
            "field `output_vertices`: missing for a design with the lateral acceleration".into(),
        );
    }
    Ok(SmoFileData {
        outputs: core::array::from_fn(|k| outputs[k]),
        scheduled,
        a: four(verts.iter().map(|v| &v.a), "vertices[].a")?,
        b1: four(verts.iter().map(|v| &v.b1), "vertices[].b1")?,
        b2: four(verts.iter().map(|v| &v.b2), "vertices[].b2")?,
        f: four(&x.f, "f")?,
        l_hat: four(&d.data.gains, "gains")?,
        c,
        p: from_rows(&x.p, "p")?,
        c1: per_vertex_constants(&x.c1, "c1")?,
        c2: per_vertex_constants(&x.c2, "c2")?,
        switching: x.switching,
        eps_y,
        v_min,
        v_max,
    })
}

fn rt(what: &str) -> impl Fn(RtError) -> CliError + '_ {
    move |e| CliError::Runtime(format!("{what}: {e:?}"))
}

/// The runtime observer of `NY` outputs with its data.
#[derive(Clone, Copy, Debug)]
struct Block<const NY: usize> {
    data: SmoFileData<NY>,
    obs: SlidingModeObserver<f64, 2, 1, NY, NV>,
}

impl<const NY: usize> Block<NY> {
    fn new(d: &DetailedDesign) -> Result<Self, CliError> {
        let data = smo_data::<NY>(d).map_err(CliError::Usage)?;
        // The runtime data's Euler step is not used by `step_exact`.
        let obs = SlidingModeObserver::new(data.rt_data(1e-3), [0.0; 2]).map_err(rt("observer"))?;
        Ok(Block { data, obs })
    }

    /// The exact step with the known yaw moment (see [`OnlineSmo::step`]);
    /// a scheduled output map with its feedthrough removed from `y`.
    fn step(
        &mut self,
        alpha: &[f64; NV],
        delta: f64,
        y: [f64; MAX_OUTPUTS],
        mz: f64,
        h: f64,
    ) -> Result<SmoStep<f64, MAX_OUTPUTS>, RtError> {
        let y: [f64; NY] = core::array::from_fn(|k| y[k]);
        let b2 = &self.data.b2;
        let s = match &self.data.scheduled {
            None => self
                .obs
                .step_exact_with_known_input(alpha, &[delta], &y, h, b2, &[mz])?,
            Some((c, d)) => {
                let y = remove_feedthrough(d, alpha, &[delta], &y)?;
                self.obs.step_exact_scheduled_output_with_known_input(
                    alpha,
                    c,
                    &[delta],
                    &y,
                    h,
                    b2,
                    &[mz],
                )?
            }
        };
        Ok(SmoStep {
            innovation: core::array::from_fn(|k| if k < NY { s.innovation[k] } else { 0.0 }),
            kappa: s.kappa,
        })
    }

    /// `C(α̂) x̂ + D(α̂) δ`.
    fn predicted(&self, alpha: &[f64; NV], delta: f64) -> [f64; MAX_OUTPUTS] {
        let x = self.obs.state();
        let (c, dd) = match &self.data.scheduled {
            None => (self.data.c, [[0.0]; NY]),
            Some((c, d)) => (
                lpvev_rt::blend::blend(c, alpha),
                lpvev_rt::blend::blend(d, alpha),
            ),
        };
        core::array::from_fn(|k| {
            if k < NY {
                c[k][0] * x[0] + c[k][1] * x[1] + dd[k][0] * delta
            } else {
                0.0
            }
        })
    }
}

#[derive(Clone, Debug)]
enum Inner {
    P1(Box<Block<1>>),
    P2(Box<Block<2>>),
}

/// The sliding-mode observer of a design file: weights from the measured
/// speed, then the exact `lpvev-rt` step over each interval
/// (`lpvev_rt::sliding_mode::SlidingModeObserver::step_exact`, with the
/// scheduled output map of `step_exact_scheduled_output` when the design
/// measures the lateral acceleration).
#[derive(Clone, Debug)]
pub struct OnlineSmo {
    weights: RectangleWeights<f64>,
    inner: Inner,
    outputs: Vec<Measurement>,
    eps_y: f64,
    range: (f64, f64),
}

impl OnlineSmo {
    /// The observer of `d` from `x̂ = 0`.
    pub fn new(d: &DetailedDesign) -> Result<Self, CliError> {
        let outputs = smo_outputs(d).map_err(CliError::Usage)?;
        let inner = match outputs.len() {
            1 => Inner::P1(Box::new(Block::new(d)?)),
            _ => Inner::P2(Box::new(Block::new(d)?)),
        };
        let (eps_y, range) = match &inner {
            Inner::P1(b) => (b.data.eps_y, (b.data.v_min, b.data.v_max)),
            Inner::P2(b) => (b.data.eps_y, (b.data.v_min, b.data.v_max)),
        };
        let weights = RectangleWeights::new(range.0, range.1).map_err(rt("weights"))?;
        Ok(OnlineSmo {
            weights,
            inner,
            outputs,
            eps_y,
            range,
        })
    }

    /// The estimate `x̂ = [β̂, r̂]`.
    pub fn state(&self) -> [f64; 2] {
        match &self.inner {
            Inner::P1(b) => *b.obs.state(),
            Inner::P2(b) => *b.obs.state(),
        }
    }

    /// `ε_y` of the design [rad/s].
    pub fn eps_y(&self) -> f64 {
        self.eps_y
    }

    /// The scheduling range `[v_min, v_max]` [m/s].
    pub fn range(&self) -> (f64, f64) {
        self.range
    }

    /// One exact step over the interval `h` (in s) with the measured speed
    /// `vx` (in m/s), steering angle `δ` (rad), the measured outputs `y`
    /// (in the design's order: the yaw rate in rad/s, the lateral
    /// acceleration in m/s²) and a *known* part `M_z` (N·m) of the
    /// yaw-moment disturbance `ω` (e.g. the moment a feedback applies; 0
    /// when none is known) held over it: the `lpvev-rt`
    /// `step_exact_with_known_input`, `M_z` entering the zero-order hold
    /// through `B₂(α̂)`; the unknown remainder is what the design
    /// attenuates.  Errors leave `x̂` unchanged.
    pub fn step(
        &mut self,
        vx: f64,
        delta: f64,
        y: [f64; MAX_OUTPUTS],
        mz: f64,
        h: f64,
    ) -> Result<SmoStep<f64, MAX_OUTPUTS>, RtError> {
        if !mz.is_finite() {
            return Err(RtError::NonFinite);
        }
        let alpha = self.weights.weights(vx)?;
        match &mut self.inner {
            Inner::P1(b) => b.step(&alpha, delta, y, mz, h),
            Inner::P2(b) => b.step(&alpha, delta, y, mz, h),
        }
    }
}

impl SideslipObserver for OnlineSmo {
    fn estimate(&self) -> [f64; 2] {
        self.state()
    }
    fn outputs(&self) -> &[Measurement] {
        &self.outputs
    }
    fn predicted(&self, vx: f64, _mz: f64, delta: f64) -> Result<[f64; MAX_OUTPUTS], RtError> {
        let alpha = self.weights.weights(vx)?;
        Ok(match &self.inner {
            Inner::P1(b) => b.predicted(&alpha, delta),
            Inner::P2(b) => b.predicted(&alpha, delta),
        })
    }
    /// `M_z` is the disturbance `ω` of (2.8); a known `M_z` (an applied
    /// yaw moment) enters through `B₂`, see
    /// [`OnlineSmo::step`].
    fn advance(
        &mut self,
        vx: f64,
        mz: f64,
        delta: f64,
        y: &Sensed,
        h: f64,
    ) -> Result<([f64; MAX_OUTPUTS], f64), RtError> {
        let y = y.pick(&self.outputs).ok_or(RtError::NonFinite)?;
        let s = self.step(vx, delta, y, mz, h)?;
        Ok((s.innovation, s.kappa))
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::recipe::DesignSpec;
    use serde_json::Value;
    use std::sync::OnceLock;

    /// The design of `examples/ch2_sliding_mode_observer.toml` (made once
    /// per test binary).
    pub(crate) fn design() -> &'static DetailedDesign {
        static D: OnceLock<DetailedDesign> = OnceLock::new();
        D.get_or_init(|| {
            let spec: DesignSpec = toml::from_str(include_str!(
                "../../../../../examples/ch2_sliding_mode_observer.toml"
            ))
            .expect("spec");
            crate::recipe::detailed_design(&spec).expect("design")
        })
    }

    /// The error of reading the design file with `edit` applied to its
    /// JSON.
    fn read_edited(edit: impl FnOnce(&mut Value)) -> String {
        let mut v = serde_json::to_value(design()).expect("json");
        edit(&mut v);
        let p = std::path::Path::new("design.json");
        match crate::recipe::design_file::AnyDesign::from_text(p, &v.to_string()) {
            Ok(_) => panic!("an edited design file was read"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn a_corrupted_field_is_named() {
        let e = read_edited(|v| v["c1"] = serde_json::json!([1.0, 2.0, -3.0, 4.0]));
        assert!(e.contains("c1"), "{e}");
        let e = read_edited(|v| v["switching"] = serde_json::json!("sometimes"));
        assert!(e.contains("switching") && e.contains("sometimes"), "{e}");
        let e = read_edited(|v| v["vertices"][2]["b1"] = serde_json::json!([[1.0]]));
        assert!(e.contains("vertices[2].b1") || e.contains("b1"), "{e}");
    }

    #[test]
    fn the_frozen_luenberger_part_of_the_chapter_2_design_is_a_p_norm_contraction() {
        // The hypothesis of the stability proof of the exact step
        // (lpvev_rt::sliding_mode module doc): P M + Mᵀ P ≺ 0 with
        // M = A(α̂) − F(α̂)⁻¹L̂(α̂) C on 2001 speeds of the range, checked by
        // the 2×2 test trace < 0, det > 0 of the symmetric matrix.
        let s = smo_data::<1>(design()).unwrap();
        let w = RectangleWeights::new(s.v_min, s.v_max).unwrap();
        let mut worst = f64::NEG_INFINITY;
        for k in 0..=2000 {
            let v = s.v_min + (s.v_max - s.v_min) * k as f64 / 2000.0;
            let alpha = w.weights(v).unwrap();
            let a = lpvev_rt::blend::blend(&s.a, &alpha);
            let l = lpvev_rt::blend::slack_gain(&s.f, &s.l_hat, &alpha).unwrap();
            let m: [[f64; 2]; 2] =
                core::array::from_fn(|i| core::array::from_fn(|j| a[i][j] - l[i][0] * s.c[0][j]));
            let q: [[f64; 2]; 2] = core::array::from_fn(|i| {
                core::array::from_fn(|j| {
                    (0..2)
                        .map(|k| s.p[i][k] * m[k][j] + m[k][i] * s.p[k][j])
                        .sum::<f64>()
                })
            });
            let (tr, det) = (q[0][0] + q[1][1], q[0][0] * q[1][1] - q[0][1] * q[1][0]);
            assert!(tr < 0.0 && det > 0.0, "vx {v}: P M + Mᵀ P = {q:?}");
            // Largest eigenvalue of the symmetric Q.
            let lmax = 0.5 * tr + (0.25 * tr * tr - det).max(0.0).sqrt();
            worst = worst.max(lmax);
        }
        assert!(worst < 0.0, "{worst}");
        // The design file records the pole rate of the same sweep.
        let written: crate::recipe::sample_rate::PoleRate =
            design().certificate.sample_rate.unwrap();
        let mut fastest = 0.0f64;
        for k in 0..=2000 {
            let v = s.v_min + (s.v_max - s.v_min) * k as f64 / 2000.0;
            let alpha = w.weights(v).unwrap();
            let a = lpvev_rt::blend::blend(&s.a, &alpha);
            let l = lpvev_rt::blend::slack_gain(&s.f, &s.l_hat, &alpha).unwrap();
            let (m00, m01) = (a[0][0] - l[0][0] * s.c[0][0], a[0][1] - l[0][0] * s.c[0][1]);
            let (m10, m11) = (a[1][0] - l[1][0] * s.c[0][0], a[1][1] - l[1][0] * s.c[0][1]);
            // Quadratic formula for the eigenvalues.
            let (tr, det) = (m00 + m11, m00 * m11 - m01 * m10);
            let disc = 0.25 * tr * tr - det;
            let modulus = if disc < 0.0 {
                det.sqrt()
            } else {
                (0.5 * tr - disc.sqrt())
                    .abs()
                    .max((0.5 * tr + disc.sqrt()).abs())
            };
            fastest = fastest.max(modulus);
        }
        assert!(
            (written.fastest_pole_1ps - fastest).abs() <= 1e-3 * fastest,
            "{} vs {fastest}",
            written.fastest_pole_1ps
        );
    }

    #[test]
    fn the_constants_are_the_design_formulas() {
        // Independent truth: c₁ⱼ = δ₂²/ψ₃ ‖P B₂ⱼ‖² and c₂ⱼ = ψ₁(1 + ψ₄) ζⱼ²
        // recomputed from the written P, B₂ⱼ, ψ, ζ (‖·‖ of a 2-vector).
        let d = design();
        let x = &serde_json::to_value(design()).expect("json");
        let s = smo_data::<1>(d).unwrap();
        let num = |v: &Value| v.as_f64().unwrap();
        let (psi1, psi3, psi4, delta2) = (
            num(&x["psi"][0]),
            num(&x["psi"][2]),
            num(&x["psi4"]),
            num(&x["delta2"]),
        );
        for j in 0..NV {
            let b2 = [
                num(&x["vertices"][j]["b2"][0][0]),
                num(&x["vertices"][j]["b2"][1][0]),
            ];
            let pb = [
                s.p[0][0] * b2[0] + s.p[0][1] * b2[1],
                s.p[1][0] * b2[0] + s.p[1][1] * b2[1],
            ];
            let c1 = delta2 * delta2 / psi3 * (pb[0] * pb[0] + pb[1] * pb[1]);
            let zeta = num(&x["zeta"][j]);
            let c2 = psi1 * (1.0 + psi4) * zeta * zeta;
            assert!(
                (s.c1[j] - c1).abs() <= 1e-9 * c1.abs(),
                "c1[{j}] {} vs {c1}",
                s.c1[j]
            );
            assert!((s.c2[j] - c2).abs() <= 1e-12 * c2.abs().max(1.0), "c2[{j}]");
        }
        assert_eq!(s.c, [[0.0, 1.0]]);
        assert_eq!(s.switching, SwitchingForm::DeadZone);
        assert_eq!(s.eps_y, crate::recipe::sliding_mode_observer::DEFAULT_EPS_Y);
    }
}
