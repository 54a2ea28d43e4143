//! Running a designed observer (2.8) over a recorded test, and the
//! sideslip-error norms of Tables 2.1/2.2.

use lpvev_lpv::synthesis::sliding_mode_observer::{SlidingModeDesign, Switching};
use lpvev_rt::sliding_mode as rt;

use super::scenario::Sample;
use crate::error::AppError;
use crate::metrics;

/// Estimates along a record (one per sample).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Estimates {
    /// `β̂` `[rad]`.
    pub beta: Vec<f64>,
    /// `r̂` [rad/s].
    pub r: Vec<f64>,
    /// Fraction of steps with the switching terms active.
    pub switching_active: f64,
}

/// The `lpvev-rt` form of the observer of `design` (2 states, 1 known
/// input, 1 output, 4 vertices) with the step `h`, from `x̂ = x0`.
pub fn rt_observer(
    design: &SlidingModeDesign,
    switching: Switching,
    h: f64,
    x0: [f64; 2],
) -> Result<rt::SlidingModeObserver<f64, 2, 1, 1, 4>, AppError> {
    let v = design.problem.sys.vertices();
    let (n, nu, _, ny) = design.problem.sys.dims();
    if (n, nu, ny, v.len()) != (2, 1, 1, 4) {
        return Err(AppError::Other(format!(
            "chapter 2 runs a 2-state, 1-input, 1-output, 4-vertex observer; the design has n = {n}, nu = {nu}, ny = {ny}, {} vertices",
            v.len()
        )));
    }
    let unit = |i: usize| -> [f64; 4] { core::array::from_fn(|j| f64::from(u8::from(i == j))) };
    let data = rt::SlidingModeData {
        a: core::array::from_fn(|i| mat(&v[i].a)),
        b1: core::array::from_fn(|i| mat(&v[i].b)),
        f: core::array::from_fn(|i| mat(&design.f[i])),
        l_hat: core::array::from_fn(|i| mat(&design.l_hat[i])),
        c: mat(&v[0].c),
        p: mat(&design.p),
        c1: core::array::from_fn(|i| design.c1(&unit(i))),
        c2: core::array::from_fn(|i| design.c2(&unit(i))),
        h,
        switching: match switching {
            Switching::DeadZone { eps_y } => rt::Switching::DeadZone { eps_y },
            Switching::BoundaryLayer { eps_y } => rt::Switching::BoundaryLayer { eps_y },
            Switching::Off => rt::Switching::Off,
        },
    };
    rt::SlidingModeObserver::new(data, x0).map_err(|e| AppError::Runtime {
        what: "observer".into(),
        message: format!("{e:?}"),
    })
}

/// A fixed-size copy of a matrix (sizes checked by the caller).
fn mat<const R: usize, const C: usize>(m: &faer::Mat<f64>) -> [[f64; C]; R] {
    core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
}

/// Runs the observer of `design` over `record` from `x̂(0) = x0` with the
/// `lpvev-rt` step (the block `lpvev simulate` and an ECU run; it equals
/// `lpvev-lpv`'s offline `SlidingModeObserver` to ≈ 1e-12, see the rt
/// tests), the weights `α̂` computed from the measured speed clamped into
/// the design's range (docs/theory/ch2.md#online).
pub fn run_observer(
    design: &SlidingModeDesign,
    switching: Switching,
    record: &[Sample],
    x0: [f64; 2],
) -> Result<Estimates, AppError> {
    let runtime = |what: &str| {
        let what = what.to_string();
        move |e: lpvev_rt::RtError| AppError::Runtime {
            what: what.clone(),
            message: format!("{e:?}"),
        }
    };
    let (v_min, v_max) = design
        .problem
        .sys
        .map()
        .speed_range()
        .ok_or_else(|| AppError::Other("chapter 2 needs a speed map".into()))?;
    let weights = rt::RectangleWeights::new(v_min, v_max).map_err(runtime("weights"))?;
    let mut h_obs = f64::NAN;
    let mut obs = None;
    let mut x = x0;
    let mut out = Estimates {
        beta: Vec::with_capacity(record.len()),
        r: Vec::with_capacity(record.len()),
        ..Default::default()
    };
    let mut active = 0usize;
    for (k, s) in record.iter().enumerate() {
        out.beta.push(x[0]);
        out.r.push(x[1]);
        let h = match record.get(k + 1) {
            Some(next) => next.t - s.t,
            None => break,
        };
        if h != h_obs {
            obs = Some(rt_observer(design, switching, h, x)?);
            h_obs = h;
        }
        let Some(o) = obs.as_mut() else { break };
        let alpha = weights.weights(s.vx_meas).map_err(runtime("weights"))?;
        let info = o
            .step(&alpha, &[s.delta], &[s.r_meas])
            .map_err(runtime("observer step"))?;
        x = *o.state();
        if info.kappa > 0.0 {
            active += 1;
        }
    }
    while out.beta.len() < record.len() {
        out.beta.push(x[0]);
        out.r.push(x[1]);
    }
    out.switching_active = active as f64 / record.len().max(1) as f64;
    Ok(out)
}

/// The norms of one observer on one test (Tables 2.1/2.2 and extras).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct ErrorNorms {
    /// `‖e_β‖₂ = √Σₖ e_β(t_k)²`, `e_β` = GPS sideslip − `β̂`, `t_k = 0.1k` s (the book's).
    pub norm2: f64,
    /// `max_k |e_β(t_k)|` (the book's).
    pub norm_inf: f64,
    /// `√(0.1 Σₖ e_β²)`, the `√Δt`-weighted 2-norm (both are reported, docs/theory/ch2.md#egv).
    pub norm2_dt: f64,
    /// The 2-norm against the simulator's true sideslip.
    pub norm2_true: f64,
    /// The ∞-norm against the true sideslip.
    pub norm_inf_true: f64,
    /// Time of the sample that sets `norm_inf` `[s]`.
    pub norm_inf_t: f64,
    /// True speed at that sample [m/s] (below ≈ 2 m/s the reference
    /// `v_y/v_x` is dominated by the INS velocity noise).
    pub norm_inf_vx: f64,
    /// RMS of `β − β̂` (true sideslip) over the samples with `t ≥`
    /// [`SETTLED_AFTER`], i.e. after test 1's start from rest `[rad]`.
    pub rms_true_settled: f64,
    /// RMS of the yaw-rate error `r_meas − r̂` over the record [rad/s].
    pub yaw_rms: f64,
    /// RMS of the measured yaw rate [rad/s] (scale of `yaw_rms`).
    pub yaw_meas_rms: f64,
}

/// Start of the "settled" window of [`ErrorNorms::rms_true_settled`] `[s]`
/// (test 1 is below the design's 1 m/s for its first ≈ 3 s and below
/// 3 m/s until 8 s).
pub const SETTLED_AFTER: f64 = 20.0;

/// Sideslip-error norms sampled every `period` s from `t = period` (the
/// sample at `t = 0` is the initial guess, the same for every observer).
pub fn error_norms(record: &[Sample], est: &Estimates, period: f64) -> ErrorNorms {
    let t: Vec<f64> = record.iter().map(|s| s.t).collect();
    let e_meas: Vec<f64> = record
        .iter()
        .zip(&est.beta)
        .map(|(s, b)| s.beta_meas - b)
        .collect();
    let e_true: Vec<f64> = record
        .iter()
        .zip(&est.beta)
        .map(|(s, b)| s.beta - b)
        .collect();
    let skip_first = |v: Vec<f64>| v.into_iter().skip(1).collect::<Vec<f64>>();
    let em = skip_first(metrics::sample_every(&t, &e_meas, period));
    let et = skip_first(metrics::sample_every(&t, &e_true, period));
    let ts = skip_first(metrics::sample_every(&t, &t, period));
    let vs = skip_first(metrics::sample_every(
        &t,
        &record.iter().map(|s| s.vx).collect::<Vec<_>>(),
        period,
    ));
    let k_max = em
        .iter()
        .enumerate()
        .fold((0usize, -1.0f64), |(k, m), (i, e)| {
            if e.abs() > m {
                (i, e.abs())
            } else {
                (k, m)
            }
        })
        .0;
    let ey: Vec<f64> = record
        .iter()
        .zip(&est.r)
        .map(|(s, r)| s.r_meas - r)
        .collect();
    let ymeas: Vec<f64> = record.iter().map(|s| s.r_meas).collect();
    let settled: Vec<f64> = et
        .iter()
        .zip(&ts)
        .filter(|(_, t)| **t >= SETTLED_AFTER)
        .map(|(e, _)| *e)
        .collect();
    ErrorNorms {
        rms_true_settled: metrics::rms(&settled),
        norm2: metrics::norm2(&em),
        norm_inf: metrics::norm_inf(&em),
        norm2_dt: metrics::norm2(&em) * period.sqrt(),
        norm2_true: metrics::norm2(&et),
        norm_inf_true: metrics::norm_inf(&et),
        norm_inf_t: ts.get(k_max).copied().unwrap_or(f64::NAN),
        norm_inf_vx: vs.get(k_max).copied().unwrap_or(f64::NAN),
        yaw_rms: metrics::rms(&ey),
        yaw_meas_rms: metrics::rms(&ymeas),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ch2::design::{design_both, DesignConfig};
    use lpvev_lpv::synthesis::sliding_mode_observer::SlidingModeObserver;

    #[test]
    fn the_runtime_step_equals_the_offline_observer_on_a_record() {
        // Independent truth: lpvev-lpv's offline observer (its own n × n
        // implicit solve and SchedulingMap weights) on the same record;
        // speed through and beyond the design range, fresh noisy y at
        // every step, so that the dead-zone decision is never a tie.
        let (o1, o2) = design_both(&DesignConfig::default()).unwrap();
        let mut seed = 7u64;
        let record: Vec<Sample> = (0..6000)
            .map(|k| {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                let t = 1e-3 * k as f64;
                Sample {
                    t,
                    delta: 0.1 * (1.3 * t).sin(),
                    r_meas: 0.4 * (1.3 * t - 0.3).sin() + 0.03 * u,
                    vx_meas: 5.5 + 5.0 * (0.9 * t).sin(),
                    ..Sample::default()
                }
            })
            .collect();
        for design in [&o1, &o2] {
            let sw = Switching::DeadZone { eps_y: 0.01 };
            let est = run_observer(design, sw, &record, [0.0, 0.0]).unwrap();
            let map = design.problem.sys.map();
            let (lo, hi) = map.speed_range().unwrap();
            let mut off = SlidingModeObserver::new(design, sw, &[0.0, 0.0]).unwrap();
            let mut worst = 0.0f64;
            let mut switched = 0;
            for (k, s) in record.iter().enumerate() {
                let x = off.state();
                worst = worst
                    .max((x[0] - est.beta[k]).abs())
                    .max((x[1] - est.r[k]).abs());
                if k + 1 < record.len() {
                    let alpha = map.weights(&[s.vx_meas.clamp(lo, hi)]).unwrap();
                    let info = off.step(1e-3, &alpha, &[s.delta], &[s.r_meas]).unwrap();
                    switched += usize::from(info.kappa > 0.0);
                }
            }
            assert!(worst < 1e-9, "rt vs offline: {worst:e}");
            assert!(switched > 0 && switched < record.len() - 1, "{switched}");
            assert!((est.switching_active - switched as f64 / record.len() as f64).abs() < 1e-12);
        }
    }
}
