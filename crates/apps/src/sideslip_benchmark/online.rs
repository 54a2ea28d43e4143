//! The designs run online through the `lpvev-rt` blocks
//! (docs/theory/sideslip_benchmark.md#online): the Luenberger block's exact
//! zero-order-hold step (chapters 1 and 3, and the open-loop model with
//! `L = 0`), the sliding-mode block's exact step with a scheduled output
//! map (chapter 2), each with the steering feedthrough `D_δ(η)δ` removed
//! from the measurement first (`lpvev_rt::feedthrough::remove_feedthrough`)
//! and the identified sensor offsets subtracted; and the kinematic blend
//! of an estimate with the measured lateral acceleration and yaw rate
//! (`lpvev_rt::kinematic`, docs/theory/kinematic_blend.md).

use faer::Mat;
use lpvev_lpv::model::BicycleParams;
use lpvev_lpv::SchedulingMap;
use lpvev_rt::feedthrough::remove_feedthrough;
use lpvev_rt::kinematic::KinematicBlend;
use lpvev_rt::observer::{Form, Observer, ObserverData};
use lpvev_rt::roll_gravity::RollGravity;
use lpvev_rt::sliding_mode::{RectangleWeights, SlidingModeData, SlidingModeObserver, Switching};
use lpvev_rt::weights::ChordWeights;
use lpvev_rt::RtError;

use super::designs::Designed;
use super::logs::BenchLog;
use crate::error::AppError;

/// The measured-output offsets subtracted before the step `(b_r, b_a)`.
pub type Offsets = (f64, f64);

fn arr<const R: usize, const C: usize>(m: &Mat<f64>) -> [[f64; C]; R] {
    core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
}

fn rt(what: &str, k: usize) -> impl FnOnce(RtError) -> AppError + '_ {
    move |e| AppError::Runtime {
        what: what.to_owned(),
        message: format!("sample {k}: {e:?}"),
    }
}

fn measured<const NY: usize>(log: &BenchLog, k: usize, off: Offsets) -> [f64; NY] {
    core::array::from_fn(|i| {
        if i == 0 {
            log.r[k] - off.0
        } else {
            log.ay[k] - off.1
        }
    })
}

/// Chord-polytope vertex data `(Aⱼ, B_δ,ⱼ, Cⱼ, D_δ,ⱼ, Lⱼ)` along `log`
/// through the Luenberger block's exact step; returns `β̂` at every sample
/// (the estimate before the sample's update).
#[allow(clippy::type_complexity)]
fn luenberger<const NX: usize, const NY: usize>(
    verts: &[(Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>)],
    v_range: (f64, f64),
    log: &BenchLog,
    off: Offsets,
    what: &str,
) -> Result<Vec<f64>, AppError> {
    if verts.len() != 3 {
        return Err(AppError::Other(format!(
            "{what}: expected 3 chord vertices"
        )));
    }
    let data = ObserverData::<f64, NX, 1, NY, 3> {
        a: core::array::from_fn(|i| arr(&verts[i].0)),
        b: core::array::from_fn(|i| arr(&verts[i].1)),
        c: core::array::from_fn(|i| arr(&verts[i].2)),
        l: core::array::from_fn(|i| arr(&verts[i].4)),
        form: Form::Euler { h: 1e-3 },
    };
    let dv: [[[f64; 1]; NY]; 3] = core::array::from_fn(|i| arr(&verts[i].3));
    let w = ChordWeights::new(v_range.0, v_range.1).map_err(rt(what, 0))?;
    let mut obs = Observer::new(data, [0.0; NX]).map_err(rt(what, 0))?;
    let n = log.t.len();
    let mut beta = Vec::with_capacity(n);
    for k in 0..n {
        beta.push(obs.state()[0]);
        if k + 1 == n {
            break;
        }
        let h = log.t[k + 1] - log.t[k];
        let eta = w.weights(log.vx[k]).map_err(rt(what, k))?;
        let u = [log.delta[k]];
        let y =
            remove_feedthrough(&dv, &eta, &u, &measured::<NY>(log, k, off)).map_err(rt(what, k))?;
        obs.step_exact(&eta, &u, &y, h).map_err(rt(what, k))?;
    }
    Ok(beta)
}

#[allow(clippy::type_complexity)]
fn chord_vertices(
    d: &Designed,
) -> Result<Vec<(Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>, Mat<f64>)>, AppError> {
    match d {
        Designed::Luenberger {
            sys,
            gains,
            model,
            set,
            ..
        } => sys
            .map()
            .vertex_premises()
            .iter()
            .zip(sys.vertices())
            .zip(gains)
            .map(|((rho, v), l)| {
                // The known steering's input and feedthrough matrices (the
                // plant's `e`, `f` columns are scaled disturbances).
                let mm = model
                    .matrices(rho)
                    .map_err(AppError::design("observer vertex data"))?;
                let out = model
                    .output_map(rho, set)
                    .map_err(AppError::design("observer vertex data"))?;
                let nx = v.a.nrows();
                let b = Mat::from_fn(nx, 1, |i, _| if i < 2 { mm.b2[(i, 0)] } else { 0.0 });
                Ok((v.a.clone(), b, v.c.clone(), out.d_delta, l.clone()))
            })
            .collect(),
        Designed::FiniteFrequency(f) => {
            let m = &f.model;
            let nominal = BicycleParams {
                m: m.m,
                iz: m.iz,
                lf: m.lf,
                lr: m.lr,
                cf: m.cf,
                cr: m.cr,
            };
            let outs = f.vertex_output_maps();
            f.map()
                .vertex_premises()
                .iter()
                .zip(outs)
                .zip(&f.gains)
                .map(|((rho, o), l)| {
                    let mm = nominal
                        .matrices(rho)
                        .map_err(AppError::design("finite_frequency_observer vertex data"))?;
                    Ok((mm.a, mm.b2, o.c, o.d_delta, l.clone()))
                })
                .collect()
        }
        Designed::SlidingMode(_) => Err(AppError::Other("not a chord-polytope design".into())),
    }
}

/// `β̂` of the design `d` along `log` (one value per sample); `v_range` is
/// the design's speed range (the measured speed is clamped into it).
pub fn estimate(
    d: &Designed,
    v_range: (f64, f64),
    log: &BenchLog,
    off: Offsets,
    eps_y: f64,
) -> Result<Vec<f64>, AppError> {
    match d {
        Designed::SlidingMode(s) => {
            let p = s.problem.sys.vertices()[0].c.nrows();
            match p {
                1 => sliding::<1>(s, v_range, log, off, eps_y),
                _ => sliding::<2>(s, v_range, log, off, eps_y),
            }
        }
        _ => {
            let verts = chord_vertices(d)?;
            let what = "Luenberger block";
            match (verts[0].0.nrows(), verts[0].2.nrows()) {
                (2, 1) => luenberger::<2, 1>(&verts, v_range, log, off, what),
                (2, 2) => luenberger::<2, 2>(&verts, v_range, log, off, what),
                (3, 2) => luenberger::<3, 2>(&verts, v_range, log, off, what),
                (nx, ny) => Err(AppError::Other(format!(
                    "{what}: no block for {nx} states and {ny} outputs"
                ))),
            }
        }
    }
}

/// `β̂` of the kinematic blend (`lpvev_rt::kinematic::KinematicBlend`,
/// crossover `k` [1/s], speed floor `v_min`) of the estimate `anchor` with
/// the measured lateral acceleration (offset subtracted, divided by the
/// kinematic scale `scale`) and yaw rate (offset subtracted) of `log`, one
/// value per sample, started at `anchor[0]`.  Each step holds the
/// sample's anchor, `a_y`, `r` and `v_x` over the interval.
pub fn kinematic_blend(
    anchor: &[f64],
    log: &BenchLog,
    off: Offsets,
    scale: f64,
    (k, v_min): (f64, f64),
) -> Result<Vec<f64>, AppError> {
    let what = "kinematic blend";
    let n = log.t.len().min(anchor.len());
    let Some(&b0) = anchor.first() else {
        return Ok(Vec::new());
    };
    let mut blend = KinematicBlend::new(k, v_min, b0, log.vx[0])
        .and_then(|b| b.with_scale(scale))
        .map_err(rt(what, 0))?;
    let mut beta = Vec::with_capacity(n);
    for (j, &a) in anchor.iter().enumerate().take(n) {
        beta.push(blend.sideslip(log.vx[j]).map_err(rt(what, j))?);
        if j + 1 == n {
            break;
        }
        let [r, ay] = measured::<2>(log, j, off);
        let h = log.t[j + 1] - log.t[j];
        blend.step(a, ay, r, log.vx[j], h).map_err(rt(what, j))?;
    }
    Ok(beta)
}

/// `log` with its lateral acceleration corrected for the roll gravity
/// (`lpvev_rt::roll_gravity::RollGravity`, crossover `omega` [1/s]) from
/// its measured roll rate, with the roll gradient per unit of the reading
/// and the gyro's starting bias estimate `(gradient, bias0)`
/// (docs/theory/kinematic_blend.md#roll).  Each sample's corrected value
/// uses the roll estimate after the step that reaches it.
pub fn roll_corrected(
    log: &BenchLog,
    (gradient, bias0): (f64, f64),
    omega: f64,
) -> Result<BenchLog, AppError> {
    let what = "roll-gravity correction";
    let g = lpvev_vehicle::params::G;
    let mut f = RollGravity::new(omega, gradient, g, bias0).map_err(rt(what, 0))?;
    let mut out = log.clone();
    let n = log.t.len().min(log.ay.len()).min(log.p.len());
    for j in 0..n {
        if j > 0 {
            let h = log.t[j] - log.t[j - 1];
            f.step(log.ay[j - 1], log.p[j - 1], h)
                .map_err(rt(what, j))?;
        }
        out.ay[j] = f.corrected(log.ay[j]).map_err(rt(what, j))?;
    }
    Ok(out)
}

/// The open-loop model (`L = 0`) of the identified bicycle model along
/// `log`, from the measured `δ` and `vx`, through the same block.
pub fn open_loop(
    model: &BicycleParams,
    v_range: (f64, f64),
    log: &BenchLog,
) -> Result<Vec<f64>, AppError> {
    let map = SchedulingMap::chord_polytope(v_range.0, v_range.1)
        .map_err(AppError::design("open-loop model"))?;
    let verts = map
        .vertex_premises()
        .iter()
        .map(|rho| {
            let mm = model
                .matrices(rho)
                .map_err(AppError::design("open-loop model"))?;
            Ok((
                mm.a,
                mm.b2,
                Mat::from_fn(1, 2, |_, j| j as f64),
                Mat::zeros(1, 1),
                Mat::zeros(2, 1),
            ))
        })
        .collect::<Result<Vec<_>, AppError>>()?;
    luenberger::<2, 1>(&verts, v_range, log, (0.0, 0.0), "open-loop model")
}

fn sliding<const NY: usize>(
    d: &lpvev_lpv::synthesis::sliding_mode_observer::SlidingModeDesign,
    v_range: (f64, f64),
    log: &BenchLog,
    off: Offsets,
    eps_y: f64,
) -> Result<Vec<f64>, AppError> {
    let what = "sliding-mode block";
    let v = d.problem.sys.vertices();
    if v.len() != 4 {
        return Err(AppError::Other(format!(
            "{what}: expected 4 rectangle vertices"
        )));
    }
    let unit = |i: usize| -> Vec<f64> { (0..4).map(|j| f64::from(u8::from(i == j))).collect() };
    let cv: [[[f64; 2]; NY]; 4] = core::array::from_fn(|i| arr(&v[i].c));
    let dv: [[[f64; 1]; NY]; 4] = core::array::from_fn(|i| arr(&v[i].d));
    let data = SlidingModeData::<f64, 2, 1, NY, 4> {
        a: core::array::from_fn(|i| arr(&v[i].a)),
        b1: core::array::from_fn(|i| arr(&v[i].b)),
        f: core::array::from_fn(|i| arr(&d.f[i])),
        l_hat: core::array::from_fn(|i| arr(&d.l_hat[i])),
        c: cv[0],
        p: arr(&d.p),
        c1: core::array::from_fn(|i| d.c1(&unit(i))),
        c2: core::array::from_fn(|i| d.c2(&unit(i))),
        h: 1e-3,
        switching: Switching::DeadZone { eps_y },
    };
    let w = RectangleWeights::new(v_range.0, v_range.1).map_err(rt(what, 0))?;
    let mut obs = SlidingModeObserver::new(data, [0.0, 0.0]).map_err(rt(what, 0))?;
    let n = log.t.len();
    let mut beta = Vec::with_capacity(n);
    for k in 0..n {
        beta.push(obs.state()[0]);
        if k + 1 == n {
            break;
        }
        let h = log.t[k + 1] - log.t[k];
        let alpha = w.weights(log.vx[k]).map_err(rt(what, k))?;
        let u = [log.delta[k]];
        let y = remove_feedthrough(&dv, &alpha, &u, &measured::<NY>(log, k, off))
            .map_err(rt(what, k))?;
        obs.step_exact_scheduled_output(&alpha, &cv, &u, &y, h)
            .map_err(rt(what, k))?;
    }
    Ok(beta)
}
