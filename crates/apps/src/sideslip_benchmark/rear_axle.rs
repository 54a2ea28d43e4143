//! Two trials that take the front axle out of the sideslip estimate
//! (docs/theory/sideslip_benchmark.md#rear-axle), with the same sensors
//! (`r`, `a_y`) as the kinematic blend.
//!
//! With the measured `a_y` and `r` the two axle forces follow from the
//! force and moment balance, `m a_y = F_f + F_r`, `I_z ṙ = l_f F_f − l_r F_r`:
//!
//! ```text
//!   F_r = (m l_f a_y − I_z ṙ)/L,   L = l_f + l_r,
//! ```
//!
//! and the identified rear tyre law `F_r = c_r (l_r r/v_x − β)` of the
//! model (3.2) gives the sideslip from the rear axle alone,
//!
//! ```text
//!   β_rear = l_r r/v_x − m l_f a_y/(L c_r) + I_z ṙ/(L c_r).
//! ```
//!
//! The front tyre law, the steering (ratio, compliance, roll steer) and
//! the front saturation do not enter.
//!
//! * (a) [`rear_axle_anchor`] and [`rear_axle_blend`]: `β_rear` itself, and
//!   the kinematic blend with `β_rear` as its anchor.  The blend passes the
//!   anchor through `k/(s+k)`, so its `ṙ` term is `c k/(s+k) s r =
//!   c k (r − r_f)` with `r_f = k/(s+k) r` a filter state (`c = I_z/(L c_r)`,
//!   the speed taken as slowly varying): no numeric differentiation.  The
//!   anchor alone uses the same band-limited derivative.
//! * (b) [`front_force_design`]: the chapter-1 observer (Thm 1.5) whose H∞
//!   disturbance is a front-axle force error with a large scale and a rear
//!   one with a small scale ([`FrontForceWeights`]).  The front force error
//!   is cancelled exactly by the `a_y` gain column `[1/v_x; m l_f/I_z]`
//!   (its columns `[1/(m v_x); l_f/I_z]` in `E` and `1/m` in `F`), so as
//!   the front scale grows the optimum approaches that unknown-input
//!   observer, whose steady state is `β_rear`.

use faer::Mat;
use lpvev_lpv::model::{BicycleParams, DisturbanceModel};
use lpvev_lpv::synthesis::{observer, DesignOptions};
use lpvev_lpv::{PolytopicSystem, SchedulingMap, VertexSystem};
use lpvev_rt::kinematic::KinematicBlend;

use super::designs::{sideslip_output, Designed, Outputs};
use super::logs::BenchLog;
use super::ObserverSettings;
use crate::error::AppError;

/// The unknown inputs of the front-force design (b).  Chosen before the
/// run, not tuned on the evaluation logs: a front-axle force error ten
/// times the benchmark's default axle-force scale, a rear one a tenth of
/// it, and a steering error a tenth of the default (a steering error is a
/// front force error, the front column covers it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrontForceWeights {
    /// Steering-error scale `s_δ` `[rad]`.  Default 0.001.
    pub steering: f64,
    /// Front-axle lateral-force error scale `[N]`.  Default 50 000.
    pub front: f64,
    /// Rear-axle lateral-force error scale `[N]`.  Default 500.
    pub rear: f64,
}

impl Default for FrontForceWeights {
    fn default() -> Self {
        FrontForceWeights {
            steering: 0.001,
            front: 50_000.0,
            rear: 500.0,
        }
    }
}

/// What the rear-axle anchor reads: the yaw-rate offset, the
/// accelerometer's kinematic offset and scale (the blend's, so the anchor
/// uses `(a_{y,m} − b)/s`), the crossover `k` and speed floor `v_min` of
/// the blend (the anchor's `ṙ` term is band-limited at `k`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RearChannel {
    /// Bandwidth [1/s] of the `ṙ` term of the anchor alone
    /// ([`rear_axle_anchor`]): `ω s/(s+ω) r`.  In the blend the term is
    /// realised through the blend's own low-pass (bandwidth `crossover`).
    pub rate_bandwidth: f64,
    /// Yaw-rate and lateral-acceleration offsets `(b_r, b)`.
    pub offsets: (f64, f64),
    /// Kinematic scale `s` of the accelerometer.
    pub scale: f64,
    /// Blend crossover `k` [1/s].
    pub crossover: f64,
    /// Speed floor [m/s].
    pub v_min: f64,
}

/// The two parts of `β_rear` along `log`, one value per sample: the static
/// part `l_r r/v_x − m l_f a_y/(L c_r)` and the `ṙ` part
/// `c k (r − r_f)`, `r_f = k/(s+k) r` (exact step, input held), `k` the
/// bandwidth `k`.
fn rear_parts(
    model: &BicycleParams,
    log: &BenchLog,
    ch: &RearChannel,
    k: f64,
) -> Result<(Vec<f64>, Vec<f64>), AppError> {
    let BicycleParams {
        m, iz, lf, lr, cr, ..
    } = *model;
    let l = lf + lr;
    if !(ch.scale.is_finite() && ch.scale > 0.0 && cr > 0.0 && k.is_finite() && k > 0.0) {
        return Err(AppError::Other(
            "rear-axle anchor: needs a finite positive kinematic scale, c_r and bandwidth".into(),
        ));
    }
    let c = iz / (l * cr);
    let n = log.t.len();
    let (mut stat, mut dyn_) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut r_f = log.r.first().map_or(0.0, |r| r - ch.offsets.0);
    for j in 0..n {
        let r = log.r[j] - ch.offsets.0;
        let ay = (log.ay[j] - ch.offsets.1) / ch.scale;
        let vx = log.vx[j].max(ch.v_min);
        stat.push(lr * r / vx - m * lf * ay / (l * cr));
        dyn_.push(c * k * (r - r_f));
        if j + 1 < n {
            let phi = (-k * (log.t[j + 1] - log.t[j])).exp();
            r_f = phi * r_f + (1.0 - phi) * r;
        }
    }
    Ok((stat, dyn_))
}

/// `β_rear` along `log` (the `ṙ` term band-limited at `rate_bandwidth`).
pub fn rear_axle_anchor(
    model: &BicycleParams,
    log: &BenchLog,
    ch: &RearChannel,
) -> Result<Vec<f64>, AppError> {
    let (s, d) = rear_parts(model, log, ch, ch.rate_bandwidth)?;
    Ok(s.iter().zip(&d).map(|(a, b)| a + b).collect())
}

/// The kinematic blend with `β_rear` as its anchor (a): the static part
/// through the blend, the `ṙ` part `c k (r − r_f)` added to its output.
pub fn rear_axle_blend(
    model: &BicycleParams,
    log: &BenchLog,
    ch: &RearChannel,
) -> Result<Vec<f64>, AppError> {
    let (stat, dyn_) = rear_parts(model, log, ch, ch.crossover)?;
    let what = "rear-axle blend";
    let err = |j: usize| {
        move |e: lpvev_rt::RtError| AppError::Runtime {
            what: what.to_owned(),
            message: format!("sample {j}: {e:?}"),
        }
    };
    let n = stat.len();
    if n == 0 {
        return Ok(Vec::new());
    }
    // Started at 0 like every estimate of the benchmark (each log starts
    // straight ahead); the anchor's first sample carries the whole `ṙ`
    // transient of a log that starts steering.
    let mut blend = KinematicBlend::new(ch.crossover, ch.v_min, 0.0, log.vx[0])
        .and_then(|b| b.with_scale(ch.scale))
        .map_err(err(0))?;
    let mut beta = Vec::with_capacity(n);
    for j in 0..n {
        beta.push(blend.sideslip(log.vx[j]).map_err(err(j))? + dyn_[j]);
        if j + 1 == n {
            break;
        }
        let r = log.r[j] - ch.offsets.0;
        let ay = log.ay[j] - ch.offsets.1;
        let h = log.t[j + 1] - log.t[j];
        blend.step(stat[j], ay, r, log.vx[j], h).map_err(err(j))?;
    }
    Ok(beta)
}

/// The chapter-1 observer plant with separate front and rear axle-force
/// scales: `observer_polytope_disturbed` with the front scale for both,
/// the rear column rescaled.
pub fn front_force_polytope(
    model: &BicycleParams,
    s: &ObserverSettings,
    w: &FrontForceWeights,
) -> Result<PolytopicSystem, AppError> {
    let what = "observer (front-force H∞)";
    let set = Outputs::YawRateAndLateralAcceleration.set(s)?;
    let map =
        SchedulingMap::chord_polytope(s.v_range.0, s.v_range.1).map_err(AppError::design(what))?;
    let dist = DisturbanceModel {
        steering: w.steering,
        axle_force: w.front,
    };
    let sys = model
        .observer_polytope_disturbed(map.clone(), &set, &dist)
        .map_err(AppError::design(what))?;
    let q = w.rear / w.front;
    let rescale = |m: &Mat<f64>| {
        Mat::from_fn(m.nrows(), m.ncols(), |i, j| {
            if j == 2 {
                q * m[(i, j)]
            } else {
                m[(i, j)]
            }
        })
    };
    let verts = sys
        .vertices()
        .iter()
        .map(|v| VertexSystem {
            e: rescale(&v.e),
            f: rescale(&v.f),
            ..v.clone()
        })
        .collect();
    PolytopicSystem::new(verts, map).map_err(AppError::design(what))
}

/// The front-force design (b) on `model`: Thm 1.5 on
/// [`front_force_polytope`], performance output `e_β`, the benchmark's
/// noise weights.
pub fn front_force_design(
    model: &BicycleParams,
    s: &ObserverSettings,
    w: &FrontForceWeights,
) -> Result<Designed, AppError> {
    let sys = front_force_polytope(model, s, w)?;
    let set = Outputs::YawRateAndLateralAcceleration.set(s)?;
    let d = observer(&sys, &sideslip_output(2), &DesignOptions::default())
        .map_err(AppError::design("observer (front-force H∞)"))?;
    Ok(Designed::Luenberger {
        sys,
        model: *model,
        set,
        gains: d.gains,
        gamma: d.gamma,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn car() -> BicycleParams {
        BicycleParams::passenger_car()
    }

    #[test]
    fn the_anchor_is_the_sideslip_of_the_rear_tyre_law_in_steady_cornering() {
        // Hand-derived: the steady state of the linear model (3.2) at
        // 20 m/s and δ = 0.02 rad; β, r from A x + B₂ δ = 0, a_y = v_x r.
        let p = car();
        let vx = 20.0;
        let mm = p.matrices_at_speed(vx).unwrap();
        let (a, b) = (&mm.a, &mm.b2);
        let det = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)];
        let d = 0.02;
        let beta = -(a[(1, 1)] * b[(0, 0)] - a[(0, 1)] * b[(1, 0)]) * d / det;
        let r = -(a[(0, 0)] * b[(1, 0)] - a[(1, 0)] * b[(0, 0)]) * d / det;
        let n = 1000;
        let log = BenchLog {
            t: (0..n).map(|k| 0.01 * k as f64).collect(),
            vx: vec![vx; n],
            delta: vec![d; n],
            r: vec![r; n],
            ay: vec![vx * r; n],
            p: vec![0.0; n],
            ..BenchLog::default()
        };
        let ch = RearChannel {
            offsets: (0.0, 0.0),
            scale: 1.0,
            crossover: 2.0,
            v_min: 5.0,
            rate_bandwidth: 20.0,
        };
        let tol = 1e-12 * beta.abs();
        for x in rear_axle_anchor(&p, &log, &ch).unwrap() {
            assert!((x - beta).abs() <= tol, "{x} vs {beta}");
        }
        // The blend starts at 0 and reaches the anchor as e^{−k t}.
        let b = rear_axle_blend(&p, &log, &ch).unwrap();
        assert!(b[0] == 0.0);
        let last = b[n - 1];
        assert!((last - beta).abs() <= 1e-6 * beta.abs(), "{last} vs {beta}");
    }

    #[test]
    fn the_rate_term_is_the_band_limited_derivative() {
        // A yaw-rate ramp r = ρ t (a_y = 0): after a few 1/k the rate part
        // is c ρ (k/(s+k) of a constant ṙ = ρ), c = I_z/(L c_r).
        let p = car();
        let rho = 0.1;
        let n = 1000;
        let log = BenchLog {
            t: (0..n).map(|k| 0.01 * k as f64).collect(),
            vx: vec![20.0; n],
            r: (0..n).map(|k| rho * 0.01 * k as f64).collect(),
            ay: vec![0.0; n],
            ..BenchLog::default()
        };
        let ch = RearChannel {
            offsets: (0.0, 0.0),
            scale: 1.0,
            crossover: 2.0,
            v_min: 5.0,
            rate_bandwidth: 20.0,
        };
        let (_, d) = rear_parts(&p, &log, &ch, 2.0).unwrap();
        let want = p.iz / ((p.lf + p.lr) * p.cr) * rho;
        // The held-input step lags half a sample: k c ρ h/2 at most.
        let tol = 2.0 * p.iz / ((p.lf + p.lr) * p.cr) * rho * 0.01;
        assert!((d[n - 1] - want).abs() <= tol, "{} vs {want}", d[n - 1]);
    }

    #[test]
    fn the_front_force_plant_rescales_the_rear_column_only() {
        let p = car();
        let s = ObserverSettings::default();
        let w = FrontForceWeights::default();
        let sys = front_force_polytope(&p, &s, &w).unwrap();
        let v = &sys.vertices()[0];
        let rho = &sys.map().vertex_premises()[0];
        assert!((v.e[(1, 1)] - w.front * p.lf / p.iz).abs() <= 1e-9);
        assert!((v.e[(1, 2)] + w.rear * p.lr / p.iz).abs() <= 1e-9);
        assert!((v.e[(0, 2)] - w.rear * rho[0] / p.m).abs() <= 1e-12);
        assert!((v.f[(1, 1)] - w.front / p.m).abs() <= 1e-9);
        assert!((v.f[(1, 2)] - w.rear / p.m).abs() <= 1e-12);
    }

    #[test]
    fn the_front_force_design_cancels_the_front_force() {
        // E − L F = 0 in the front column needs L_{:,a_y} = [ρ₁; m l_f/I_z]
        // at every vertex (the unknown-input observer of the front force);
        // the design comes close to it.
        let p = car();
        let s = ObserverSettings::default();
        let Designed::Luenberger {
            sys, gains, gamma, ..
        } = front_force_design(&p, &s, &FrontForceWeights::default()).unwrap()
        else {
            panic!("a Luenberger design");
        };
        for (rho, l) in sys.map().vertex_premises().iter().zip(&gains) {
            let want = [rho[0], p.m * p.lf / p.iz];
            for i in 0..2 {
                let got = l[(i, 1)];
                // Measured: within 2–10 % (the H∞ optimum does not need the
                // exact cancellation once the rear column sets γ).
                let tol = 0.15 * want[i].abs();
                assert!(
                    (got - want[i]).abs() <= tol,
                    "L[{i}][1] {got} vs {}",
                    want[i]
                );
            }
        }
        // What is left is the rear force: at ω = 0 its gain to e_β is 1/c_r.
        let rear = FrontForceWeights::default().rear / p.cr;
        assert!(gamma >= rear && gamma <= 1.05 * rear, "γ {gamma} vs {rear}");
    }
}
