//! Step 5, simulate: the estimation tests on the nonlinear simulator, a
//! band-limited random steering (0.4 Hz) with a random speed profile in
//! `[2, 10]` m/s and a slalom (0.4 Hz sine at 7 m/s).  The observer is
//! replayed through the measured log and compared with the simulator's true
//! sideslip, and with the nominal model run open loop (`L = 0`) as the
//! baseline; the observer is also scheduled by the wheel-speed `v̂x` and by
//! the chapter-2 random-factor `v̂x` instead of the GPS speed, and the
//! tight design is replayed alongside.  The claim is that the observer
//! beats the open-loop model on the same data (docs/theory/ch3.md#results).

use lpvev_vehicle::manoeuvre::{SpeedProfile, SteerProfile, Steering};
use lpvev_vehicle::VehicleParams;
use serde_json::{json, Value};

use super::bands::BandDesigns;
use super::estimation::{replay, simulate, Run};
use super::model_fit::diff;
use crate::ch3::egv::{random_run, sensors};
use crate::error::AppError;
use crate::metrics::{norm2, norm_inf, rms};
use crate::{ChapterOutput, RunOptions};

/// An estimate `(β̂, ω̂)` along a log.
pub(super) type Estimate = (Vec<f64>, Vec<f64>);

/// One estimation test with both estimators replayed through its log.
pub(super) struct Trial {
    /// `random_steer` or `slalom`.
    pub name: &'static str,
    /// The simulated run and its measured log.
    pub run: Run,
    /// The observer's `(β̂, ω̂)`.
    pub observer: (Vec<f64>, Vec<f64>),
    /// The nominal model's `(β̂, ω̂)` with `L = 0`.
    pub open_loop: (Vec<f64>, Vec<f64>),
    /// The nominal model with `L = 0` scheduled by the wheel-speed `v̂x`.
    pub open_loop_wheel: Estimate,
    /// The tight design's `(β̂, ω̂)` (docs/theory/ch3.md#tight).
    pub tight: Estimate,
    /// The observer's `(β̂, ω̂)` scheduled by the other speed measurements:
    /// `("wheel_speeds", …)` and `("random_factor", …)`.
    pub by_speed: Vec<(&'static str, Estimate)>,
}

impl Trial {
    /// `β − β̂` of the observer against the true sideslip.
    pub fn beta_error(&self) -> Vec<f64> {
        diff(&self.run.beta_true, &self.observer.0)
    }

    /// The error statistics of the observer scheduled by each of the other
    /// speed measurements, in the order of `by_speed`.
    pub fn speed_stats(&self) -> Vec<(&'static str, Value)> {
        let run = &self.run;
        self.by_speed
            .iter()
            .map(|(name, (bh, rh))| {
                let e = diff(&run.beta_true, bh);
                let er = diff(&run.r_true, rh);
                (
                    *name,
                    json!({"rms_rad": rms(&e), "max_rad": norm_inf(&e), "norm2_rad": norm2(&e), "rms_r_radps": rms(&er)}),
                )
            })
            .collect()
    }

    /// The error statistics of the tight design.
    pub fn tight_stats(&self) -> Value {
        stats_of(&self.run, &self.tight).1
    }

    /// The error statistics of the observer and of the open-loop model.
    pub fn stats(&self) -> (Value, Value) {
        let run = &self.run;
        let (bh, rh) = &self.observer;
        let (bo, ro) = &self.open_loop;
        let eo = diff(&run.beta_true, bh);
        let el = diff(&run.beta_true, bo);
        let stats = |e: &[f64], er: &[f64]| json!({"rms_rad": rms(e), "max_rad": norm_inf(e), "norm2_rad": norm2(e), "rms_r_radps": rms(er)});
        (
            stats(&eo, &diff(&run.r_true, rh)),
            stats(&el, &diff(&run.r_true, ro)),
        )
    }
}

/// The β and ω errors of `estimate` along `run` and their statistics.
pub(super) fn stats_of(run: &Run, estimate: &Estimate) -> (Vec<f64>, Value) {
    let e = diff(&run.beta_true, &estimate.0);
    let er = diff(&run.r_true, &estimate.1);
    let v = json!({"rms_rad": rms(&e), "max_rad": norm_inf(&e), "norm2_rad": norm2(&e), "rms_r_radps": rms(&er)});
    (e, v)
}

/// Runs the two tests and replays the estimators.
pub(super) fn simulate_trials(
    p: &VehicleParams,
    bands: &BandDesigns,
    opts: &RunOptions,
) -> Result<Vec<Trial>, AppError> {
    let main = &bands.main;
    // The identification logs are the same in quick mode (the checks must not change).
    let t_test = if opts.quick { 60.0 } else { 200.0 };
    let kt = crate::ch3::egv::tyre_vertical_stiffness(p);
    // --- Estimation on the nonlinear simulator -----------------------------
    let test_random = random_run(
        p,
        "random_steer",
        21,
        t_test,
        (0.4, 0.04),
        (2.0, 10.0),
        sensors(21, true, kt),
    )?;
    let slalom_len = if opts.quick { 30.0 } else { 40.0 };
    let test_slalom = simulate(
        p,
        "slalom",
        Steering::OpenLoop(SteerProfile::Sine {
            t0: 2.0,
            amplitude: 0.06,
            period: 2.5,
            cycles: ((slalom_len - 4.0) / 2.5f64).floor(),
        }),
        SpeedProfile::Constant(7.0),
        7.0,
        slalom_len,
        sensors(22, true, kt),
    )?;
    let mut trials = Vec::new();
    for (name, run) in [("random_steer", test_random), ("slalom", test_slalom)] {
        let observer = replay(main, &run.log, false)?;
        let open_loop = replay(main, &run.log, true)?;
        let open_loop_wheel = replay(main, &run.log_with_speed(&run.vx_wheel), true)?;
        let tight = replay(&bands.tight, &run.log, false)?;
        let mut by_speed = Vec::new();
        for (speed, vx) in [
            ("wheel_speeds", &run.vx_wheel),
            ("random_factor", &run.vx_factor),
        ] {
            by_speed.push((speed, replay(main, &run.log_with_speed(vx), false)?));
        }
        trials.push(Trial {
            name,
            run,
            observer,
            open_loop,
            open_loop_wheel,
            tight,
            by_speed,
        });
    }
    Ok(trials)
}

/// The claim that the observer estimates the sideslip better than the
/// nominal model run open loop (`L = 0`) on the same log, in each test,
/// scheduled by the GPS speed and by the wheel-speed `v̂x` (both estimators
/// with the same speed source).  Not reproduced when the output injection
/// does not lower the RMS error.
pub(super) fn check_trials(out: &mut ChapterOutput, trials: &[Trial]) {
    for trial in trials {
        let name = trial.name;
        let beta = &trial.run.beta_true;
        let wheel = trial
            .by_speed
            .iter()
            .find(|(s, _)| *s == "wheel_speeds")
            .map(|(_, e)| diff(beta, &e.0));
        let pairs = [
            ("", Some(trial.beta_error()), diff(beta, &trial.open_loop.0)),
            (
                "_wheel_speed_vx",
                wheel,
                diff(beta, &trial.open_loop_wheel.0),
            ),
        ];
        for (suffix, e, e0) in pairs {
            let Some(e) = e else { continue };
            let (obs, open) = (rms(&e), rms(&e0));
            out.claim(
                format!("observer_beats_open_loop_{name}{suffix}"),
                format!(
                    "the finite-frequency observer estimates the sideslip better than the nominal model without output injection (L = 0) \
                     in the {name} test{}",
                    if suffix.is_empty() { "" } else { ", both scheduled by v̂x from the wheel speeds" }
                ),
                format!(
                    "RMS β error {obs:.5} rad (observer) vs {open:.5} rad (L = 0, same log): {:+.1} %",
                    100.0 * (obs / open - 1.0)
                ),
                obs < open,
            );
        }
    }
}
