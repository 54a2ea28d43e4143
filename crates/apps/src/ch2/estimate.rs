//! Running a designed observer (2.8) over a recorded test, and the
//! sideslip-error norms of Tables 2.1/2.2.

use lpvev_lpv::synthesis::sliding_mode_observer::{
    SlidingModeDesign, SlidingModeObserver, Switching,
};

use super::scenario::Sample;
use crate::error::AppError;
use crate::metrics;

/// Estimates along a record (one per sample).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Estimates {
    /// `β̂` [rad].
    pub beta: Vec<f64>,
    /// `r̂` [rad/s].
    pub r: Vec<f64>,
    /// Fraction of steps with the switching terms active.
    pub switching_active: f64,
}

/// Runs the observer of `design` over `record` from `x̂(0) = x0`, with the
/// weights `α̂` computed from the measured speed clamped into the design's
/// range (spec §5.4 step 1).
pub fn run_observer(
    design: &SlidingModeDesign,
    switching: Switching,
    record: &[Sample],
    x0: [f64; 2],
) -> Result<Estimates, AppError> {
    let err = |what: &str| {
        let what = what.to_string();
        move |e: lpvev_lpv::LpvError| AppError::Runtime {
            what: what.clone(),
            message: e.to_string(),
        }
    };
    let map = design.problem.sys.map();
    let (v_min, v_max) = map
        .speed_range()
        .ok_or_else(|| AppError::Other("chapter 2 needs a speed map".into()))?;
    let mut obs = SlidingModeObserver::new(design, switching, &x0).map_err(err("observer"))?;
    let mut out = Estimates {
        beta: Vec::with_capacity(record.len()),
        r: Vec::with_capacity(record.len()),
        ..Default::default()
    };
    let mut active = 0usize;
    for (k, s) in record.iter().enumerate() {
        let x = obs.state();
        out.beta.push(x[0]);
        out.r.push(x[1]);
        let h = match record.get(k + 1) {
            Some(next) => next.t - s.t,
            None => break,
        };
        let alpha = map
            .weights(&[s.vx_meas.clamp(v_min, v_max)])
            .map_err(err("weights"))?;
        let info = obs
            .step(h, &alpha, &[s.delta], &[s.r_meas])
            .map_err(err("observer step"))?;
        if info.kappa > 0.0 {
            active += 1;
        }
    }
    while out.beta.len() < record.len() {
        let x = obs.state();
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
    /// `√(0.1 Σₖ e_β²)`, the `√Δt`-weighted 2-norm (spec §5.7 asks for both).
    pub norm2_dt: f64,
    /// The 2-norm against the simulator's true sideslip.
    pub norm2_true: f64,
    /// The ∞-norm against the true sideslip.
    pub norm_inf_true: f64,
    /// Time of the sample that sets `norm_inf` [s].
    pub norm_inf_t: f64,
    /// True speed at that sample [m/s] (below ≈ 2 m/s the reference
    /// `v_y/v_x` is dominated by the INS velocity noise).
    pub norm_inf_vx: f64,
    /// RMS of `β − β̂` (true sideslip) over the samples with `t ≥`
    /// [`SETTLED_AFTER`], i.e. after test 1's start from rest [rad].
    pub rms_true_settled: f64,
    /// RMS of the yaw-rate error `r_meas − r̂` over the record [rad/s].
    pub yaw_rms: f64,
    /// RMS of the measured yaw rate [rad/s] (scale of `yaw_rms`).
    pub yaw_meas_rms: f64,
}

/// Start of the "settled" window of [`ErrorNorms::rms_true_settled`] [s]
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
