//! The online part of a design, run with `lpvev-rt`: scheduling weights
//! from the measured speed, the observer step and the state-feedback step.
//! `simulate`, `replay` and `campaign` all go through these types, so the
//! CLI's simulations execute the same code an ECU would.
//!
//! Weights per polytope (vertex order of `lpvev_lpv::SchedulingMap`):
//!
//! | polytope | runtime weights |
//! |---|---|
//! | `chord` | `ChordWeights` `((1−s)², 2s(1−s), s²)` |
//! | `two_vertex` | `InverseSpeedWeights` `(1 − s, s)` |
//! | `taylor` | `InverseSpeedWeights` reversed, `(s, 1 − s)` |
//! | `rectangle` | `BoxWeights` on `(1/vx, 1/vx²)` of the speed clipped to the range |

use lpvev_lpv::model::Measurement;
use lpvev_rt::blend::Mat;
use lpvev_rt::controller::Feedback;
use lpvev_rt::feedthrough::remove_feedthrough;
use lpvev_rt::observer::{Form, Observer, ObserverData};
use lpvev_rt::weights::{BoxWeights, ChordWeights, InverseSpeedWeights};
use lpvev_rt::RtError;

use crate::error::CliError;
use crate::recipe::design_file::{BicycleDesign, OnlineKind, SchedulingJson, NU, NX};
use crate::recipe::measurements::{of_outputs, Sensed, MAX_OUTPUTS};
pub use crate::recipe::sideslip::SideslipObserver;
use crate::spec::design::Polytope;

fn rt(what: &str) -> impl Fn(RtError) -> CliError + '_ {
    move |e| CliError::Runtime(format!("{what}: {e:?}"))
}

/// Scheduling weights `η(vx)`.
#[derive(Clone, Copy, Debug)]
pub enum Weights {
    /// Chord polytope, 3 vertices.
    Chord(ChordWeights<f64>),
    /// `(1 − s, s)` or, reversed, `(s, 1 − s)`.
    TwoVertex(InverseSpeedWeights<f64>, bool),
    /// Rectangle in `(1/vx, 1/vx²)`.
    Rectangle(BoxWeights<f64, 2, 4>, f64, f64),
}

impl Weights {
    /// The runtime weights of a design's scheduling.
    pub fn new(s: &SchedulingJson) -> Result<Self, CliError> {
        let (lo, hi) = (s.v_min_mps, s.v_max_mps);
        let polytope = s.polytope.ok_or_else(|| {
            CliError::Usage("field `scheduling.polytope`: missing in a bicycle-model design".into())
        })?;
        Ok(match polytope {
            Polytope::Chord => Weights::Chord(ChordWeights::new(lo, hi).map_err(rt("weights"))?),
            Polytope::TwoVertex => Weights::TwoVertex(
                InverseSpeedWeights::new(lo, hi).map_err(rt("weights"))?,
                false,
            ),
            Polytope::Taylor => Weights::TwoVertex(
                InverseSpeedWeights::new(lo, hi).map_err(rt("weights"))?,
                true,
            ),
            Polytope::Rectangle => {
                let (a, b) = (1.0 / hi, 1.0 / lo);
                Weights::Rectangle(
                    BoxWeights::new([a, a * a], [b, b * b]).map_err(rt("weights"))?,
                    lo,
                    hi,
                )
            }
        })
    }

    /// Number of vertices.
    pub fn nv(&self) -> usize {
        match self {
            Weights::Chord(_) => 3,
            Weights::TwoVertex(..) => 2,
            Weights::Rectangle(..) => 4,
        }
    }

    /// `η(vx)` in the first `nv()` entries (out-of-range speeds are clipped).
    pub fn eta(&self, vx: f64) -> Result<[f64; 4], RtError> {
        let mut out = [0.0; 4];
        match self {
            Weights::Chord(w) => out[..3].copy_from_slice(&w.weights(vx)?),
            Weights::TwoVertex(w, reversed) => {
                let e = w.weights(vx)?;
                out[..2].copy_from_slice(&if *reversed { [e[1], e[0]] } else { e });
            }
            Weights::Rectangle(w, lo, hi) => {
                if !vx.is_finite() {
                    return Err(RtError::NonFinite);
                }
                let v = vx.clamp(*lo, *hi);
                out = w.weights(&[1.0 / v, 1.0 / (v * v)])?;
            }
        }
        Ok(out)
    }
}

/// The continuous-time vertex data (the `Form::Euler` step `h` is not
/// used by `step_exact`).
fn observer_data<const NY: usize, const NV: usize>(
    d: &BicycleDesign,
    h: f64,
) -> ObserverData<f64, NX, NU, NY, NV> {
    ObserverData {
        a: core::array::from_fn(|j| crate::matrix::checked(&d.data.vertices[j].a)),
        b: core::array::from_fn(|j| crate::matrix::checked(&d.data.vertices[j].b)),
        c: core::array::from_fn(|j| crate::matrix::checked(&d.data.vertices[j].c)),
        l: core::array::from_fn(|j| crate::matrix::checked(&d.data.gains[j])),
        form: Form::Euler { h },
    }
}

/// The runtime observer of `NY` outputs and `NV` vertices, with the
/// known-input feedthrough `D(η)` of its outputs (`None`: none), removed
/// from the measurement before each step (`lpvev_rt::feedthrough`).
#[derive(Clone, Copy, Debug)]
struct Block<const NY: usize, const NV: usize> {
    obs: Observer<f64, NX, NU, NY, NV>,
    d: Option<[Mat<f64, NY, NU>; NV]>,
}

impl<const NY: usize, const NV: usize> Block<NY, NV> {
    fn new(d: &BicycleDesign) -> Result<Self, CliError> {
        let obs = Observer::new(observer_data(d, 1e-3), [0.0; NX]).map_err(rt("observer"))?;
        let vertices = &d.data.vertices;
        let d = if vertices.iter().all(|v| v.d.is_none()) {
            None
        } else {
            Some(core::array::from_fn(|j| {
                vertices[j]
                    .d
                    .as_ref()
                    .map_or([[0.0; NU]; NY], |m| crate::matrix::checked(m))
            }))
        };
        Ok(Block { obs, d })
    }

    fn step(
        &mut self,
        eta: &[f64; 4],
        u: [f64; NU],
        y: [f64; MAX_OUTPUTS],
        h: f64,
    ) -> Result<[f64; MAX_OUTPUTS], RtError> {
        let eta: [f64; NV] = first(eta);
        let y: [f64; NY] = first(&y);
        let y = match &self.d {
            Some(d) => remove_feedthrough(d, &eta, &u, &y)?,
            None => y,
        };
        let nu = self.obs.step_exact(&eta, &u, &y, h)?;
        Ok(core::array::from_fn(|k| if k < NY { nu[k] } else { 0.0 }))
    }

    /// `C(η) x̂ + D(η) u`.
    fn predicted(&self, eta: &[f64; 4], u: [f64; NU]) -> [f64; MAX_OUTPUTS] {
        let eta: [f64; NV] = first(eta);
        let cx = self.obs.output(&eta);
        let du: [f64; NY] = match &self.d {
            Some(d) => {
                let dm = lpvev_rt::blend::blend(d, &eta);
                core::array::from_fn(|k| (0..NU).map(|j| dm[k][j] * u[j]).sum())
            }
            None => [0.0; NY],
        };
        core::array::from_fn(|k| if k < NY { cx[k] + du[k] } else { 0.0 })
    }
}

/// A runtime observer of 1 or 2 outputs and 2, 3 or 4 vertices.
#[derive(Clone, Copy, Debug)]
enum AnyObserver {
    P1V2(Block<1, 2>),
    P1V3(Block<1, 3>),
    P1V4(Block<1, 4>),
    P2V2(Block<2, 2>),
    P2V3(Block<2, 3>),
    P2V4(Block<2, 4>),
}

macro_rules! each {
    ($value:expr, $o:ident => $body:expr) => {
        match $value {
            AnyObserver::P1V2($o) => $body,
            AnyObserver::P1V3($o) => $body,
            AnyObserver::P1V4($o) => $body,
            AnyObserver::P2V2($o) => $body,
            AnyObserver::P2V3($o) => $body,
            AnyObserver::P2V4($o) => $body,
        }
    };
}

/// The gain-scheduled observer of a design: `η` from the measured speed,
/// then `lpvev_rt::observer::Observer::step_exact`, the exact
/// zero-order-hold step over the interval `h` of each call (the same rule
/// in `replay` and `simulate`, `crates/cli/SPECS.md`), on the
/// measurement less its known-input feedthrough.
#[derive(Clone, Debug)]
pub struct OnlineObserver {
    weights: Weights,
    inner: AnyObserver,
    outputs: Vec<Measurement>,
}

impl OnlineObserver {
    /// Errors unless `d` is an observer design.
    pub fn new(d: &BicycleDesign) -> Result<Self, CliError> {
        if d.data.kind != OnlineKind::Observer {
            return Err(CliError::Usage(format!(
                "the design is a {} ({:?}), not an observer",
                d.recipe, d.data.kind
            )));
        }
        let weights = Weights::new(&d.scheduling)?;
        if weights.nv() != d.nv() {
            return Err(CliError::Runtime(format!(
                "{} vertex gains for a {}-vertex map",
                d.nv(),
                weights.nv()
            )));
        }
        let outputs = of_outputs(&d.data.outputs).map_err(CliError::Usage)?;
        let inner = match (outputs.len(), d.nv()) {
            (1, 2) => AnyObserver::P1V2(Block::new(d)?),
            (1, 3) => AnyObserver::P1V3(Block::new(d)?),
            (1, _) => AnyObserver::P1V4(Block::new(d)?),
            (_, 2) => AnyObserver::P2V2(Block::new(d)?),
            (_, 3) => AnyObserver::P2V3(Block::new(d)?),
            _ => AnyObserver::P2V4(Block::new(d)?),
        };
        Ok(OnlineObserver {
            weights,
            inner,
            outputs,
        })
    }

    /// The estimate `x̂ = [β̂, r̂]`.
    pub fn state(&self) -> [f64; NX] {
        each!(&self.inner, o => *o.obs.state())
    }

    /// One exact step over the interval `h` (in s) with the measured speed
    /// `vx`, inputs `u = [M_z, δ]` and the measured outputs `y` (in the
    /// design's order, [`SideslipObserver::outputs`]) held; returns the
    /// innovation `y − C x̂ − D u` (before the step) and `η`.
    pub fn step(
        &mut self,
        vx: f64,
        u: [f64; NU],
        y: [f64; MAX_OUTPUTS],
        h: f64,
    ) -> Result<([f64; MAX_OUTPUTS], [f64; 4]), RtError> {
        let eta = self.weights.eta(vx)?;
        let nu = each!(&mut self.inner, o => o.step(&eta, u, y, h)?);
        Ok((nu, eta))
    }
}

impl SideslipObserver for OnlineObserver {
    fn estimate(&self) -> [f64; NX] {
        self.state()
    }
    fn outputs(&self) -> &[Measurement] {
        &self.outputs
    }
    fn predicted(&self, vx: f64, mz: f64, delta: f64) -> Result<[f64; MAX_OUTPUTS], RtError> {
        let eta = self.weights.eta(vx)?;
        Ok(each!(&self.inner, o => o.predicted(&eta, [mz, delta])))
    }
    fn advance(
        &mut self,
        vx: f64,
        mz: f64,
        delta: f64,
        y: &Sensed,
        h: f64,
    ) -> Result<([f64; MAX_OUTPUTS], f64), RtError> {
        let y = y.pick(&self.outputs).ok_or(RtError::NonFinite)?;
        let (nu, _) = self.step(vx, [mz, delta], y, h)?;
        Ok((nu, 0.0))
    }
}

/// The first `N` entries.
fn first<const N: usize, const M: usize>(eta: &[f64; M]) -> [f64; N] {
    core::array::from_fn(|i| eta[i])
}

/// The gain-scheduled state feedback `M_z = K(η) [β, r]ᵀ` of a design.
#[derive(Clone, Copy, Debug)]
pub struct OnlineFeedback {
    weights: Weights,
    inner: AnyFeedback,
}

#[derive(Clone, Copy, Debug)]
enum AnyFeedback {
    V2(Feedback<f64, 1, NX, 2>),
    V3(Feedback<f64, 1, NX, 3>),
    V4(Feedback<f64, 1, NX, 4>),
}

fn gains<const NV: usize>(d: &BicycleDesign) -> [[[f64; NX]; 1]; NV] {
    core::array::from_fn(|j| crate::matrix::checked(&d.data.gains[j]))
}

impl OnlineFeedback {
    /// Errors unless `d` is a state-feedback design; `limit` bounds |M_z| [N·m].
    pub fn new(d: &BicycleDesign, limit: f64) -> Result<Self, CliError> {
        if d.data.kind != OnlineKind::StateFeedback {
            return Err(CliError::Usage(format!(
                "the design is a {} ({:?}), not a state feedback",
                d.recipe, d.data.kind
            )));
        }
        let weights = Weights::new(&d.scheduling)?;
        let (lo, hi) = ([-limit], [limit]);
        let inner = match d.nv() {
            2 => AnyFeedback::V2(Feedback::new(gains(d), lo, hi).map_err(rt("feedback"))?),
            3 => AnyFeedback::V3(Feedback::new(gains(d), lo, hi).map_err(rt("feedback"))?),
            _ => AnyFeedback::V4(Feedback::new(gains(d), lo, hi).map_err(rt("feedback"))?),
        };
        Ok(OnlineFeedback { weights, inner })
    }

    /// `(M_z, saturated)` for the measured speed and `z = [β, r]`.
    pub fn step(&self, vx: f64, z: [f64; NX]) -> Result<(f64, bool), RtError> {
        let eta = self.weights.eta(vx)?;
        let c = match &self.inner {
            AnyFeedback::V2(f) => {
                let c = f.step(&first(&eta), &z)?;
                (c.u[0], c.saturated)
            }
            AnyFeedback::V3(f) => {
                let c = f.step(&first(&eta), &z)?;
                (c.u[0], c.saturated)
            }
            AnyFeedback::V4(f) => {
                let c = f.step(&first(&eta), &z)?;
                (c.u[0], c.saturated)
            }
        };
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runtime_weights_match_the_design_maps() {
        // Independent truth: lpvev-lpv's SchedulingMap, the map the LMIs used.
        for polytope in [
            Polytope::Chord,
            Polytope::TwoVertex,
            Polytope::Taylor,
            Polytope::Rectangle,
        ] {
            let s = SchedulingJson {
                map: String::new(),
                polytope: Some(polytope),
                v_min_mps: 2.0,
                v_max_mps: 25.0,
                rate_max_mps2: Some(3.0),
            };
            let map = polytope.map(2.0, 25.0);
            let w = Weights::new(&s).unwrap();
            assert_eq!(w.nv(), map.nvertices());
            for theta in map.grid(301) {
                let want = map.weights(&theta).unwrap();
                let got = w.eta(theta[0]).unwrap();
                for (i, x) in want.iter().enumerate() {
                    assert!(
                        (x - got[i]).abs() < 1e-12,
                        "{polytope:?} vx {} vertex {i}: {x} vs {}",
                        theta[0],
                        got[i]
                    );
                }
            }
            // Out of range: the weights of the nearest bound.
            assert_eq!(w.eta(0.0).unwrap(), w.eta(2.0).unwrap());
            assert_eq!(w.eta(99.0).unwrap(), w.eta(25.0).unwrap());
        }
    }
}
