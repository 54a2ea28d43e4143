//! Step 5, simulate: the estimation tests on the nonlinear simulator, a
//! band-limited random steering (0.4 Hz) with a random speed profile in
//! `[2, 10]` m/s and a slalom (0.4 Hz sine at 7 m/s).  The observer is
//! replayed through the measured log and compared with the simulator's true
//! sideslip, and with the nominal model run open loop (`L = 0`) as the
//! baseline.  See `docs/theory/ch3.md`.

use lpvev_lpv::synthesis::finite_frequency_observer::FfObserverDesign;
use lpvev_vehicle::manoeuvre::{SpeedProfile, SteerProfile, Steering};
use lpvev_vehicle::VehicleParams;
use serde_json::{json, Value};

use super::estimation::{replay, simulate, Run};
use super::model_fit::diff;
use crate::ch3::egv::{random_run, sensors};
use crate::error::AppError;
use crate::metrics::{norm2, norm_inf, rms};
use crate::{ChapterOutput, RunOptions};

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
}

impl Trial {
    /// `β − β̂` of the observer against the true sideslip.
    pub fn beta_error(&self) -> Vec<f64> {
        diff(&self.run.beta_true, &self.observer.0)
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

/// Runs the two tests and replays both estimators.
pub(super) fn simulate_trials(
    p: &VehicleParams,
    main: &FfObserverDesign,
    opts: &RunOptions,
) -> Result<Vec<Trial>, AppError> {
    // The identification logs are the same in quick mode (the checks must not change).
    let t_test = if opts.quick { 60.0 } else { 200.0 };
    // --- Estimation on the nonlinear simulator -----------------------------
    let test_random = random_run(
        p,
        "random_steer",
        21,
        t_test,
        (0.4, 0.04),
        (2.0, 10.0),
        sensors(21, true),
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
        sensors(22, true),
    )?;
    let mut trials = Vec::new();
    for (name, run) in [("random_steer", test_random), ("slalom", test_slalom)] {
        let observer = replay(main, &run.log, false)?;
        let open_loop = replay(main, &run.log, true)?;
        trials.push(Trial {
            name,
            run,
            observer,
            open_loop,
        });
    }
    Ok(trials)
}

/// The check that the observer tracks the true sideslip in each test.
pub(super) fn check_trials(out: &mut ChapterOutput, trials: &[Trial]) {
    for trial in trials {
        let name = trial.name;
        let eo = trial.beta_error();
        let beta_rms = rms(&trial.run.beta_true);
        out.check(
            format!("observer_tracks_sideslip_{name}"),
            rms(&eo) < 0.5 * beta_rms,
            format!(
                "RMS β error {:.5} rad < half the RMS of β ({:.5} rad)",
                rms(&eo),
                beta_rms
            ),
        );
    }
}
