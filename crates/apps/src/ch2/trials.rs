//! Simulate: both tests on the nonlinear simulator for every sensor seed,
//! both observers replayed through each record, the error norms, and the
//! per-seed comparison of Observer 1 with Observer 2.  The speed
//! measurement does not act on the plant, so a record simulated for one
//! speed source is kept ([`Records`]) and replayed by the next variant on
//! the same vehicle and sensors.

use lpvev_lpv::synthesis::sliding_mode_observer::SlidingModeDesign;
use lpvev_vehicle::sensors::SensorConfig;

use super::estimate::{self, ErrorNorms, Estimates};
use super::scenario::{self, Sample, Test};
use super::Ch2Config;
use crate::AppError;

/// Records kept between the speed-source variants of one vehicle, by test
/// and seed; a record is taken out (and dropped) by the variant that reuses it.
pub(super) type Records = std::collections::HashMap<(&'static str, u64), Vec<Sample>>;

/// One test run of both observers.
pub(super) struct TestRun {
    /// The simulated record (plant rate).
    pub record: Vec<Sample>,
    /// The estimates of Observer 1 and Observer 2.
    pub est: [Estimates; 2],
    /// Their error norms.
    pub norms: [ErrorNorms; 2],
}

/// One test over every seed.
pub(super) struct TestTrials {
    /// Which test.
    pub test: Test,
    /// The run of the primary (first) seed, which gives the tables.
    pub primary: TestRun,
    /// The norms of both observers per seed, in the order of the seeds.
    pub seeds: Vec<(u64, [ErrorNorms; 2])>,
    /// Seeds where Observer 1 is lower: [2-norm, ∞-norm, ∞-norm vs truth].
    pub wins: [usize; 3],
    /// One line per seed where Observer 1 does not have the lower ∞-norm.
    pub losses: Vec<String>,
    /// `‖β_INS − β‖₂` of the primary seed.
    pub ref_noise: f64,
}

fn run_test(
    cfg: &Ch2Config,
    d: &[SlidingModeDesign; 2],
    test: Test,
    seed: u64,
    records: &mut Records,
) -> Result<TestRun, AppError> {
    let record = match records.remove(&(test.key(), seed)) {
        Some(mut r) => {
            for s in &mut r {
                s.vx_meas = cfg.tests.vx_source.of(s);
            }
            r
        }
        None => {
            let sensors = SensorConfig {
                seed,
                ..cfg.sensors.clone()
            };
            let r = scenario::simulate_with(test, &cfg.tests, &cfg.vehicle, sensors)?;
            records.insert((test.key(), seed), r.clone());
            r
        }
    };
    let first = record
        .first()
        .ok_or_else(|| AppError::Other("empty record".into()))?;
    let x0 = match test {
        Test::One => [first.beta_meas, first.r_meas],
        Test::Two => [0.0, 0.0],
    };
    let e1 = estimate::run_observer(&d[0], cfg.switching, &record, x0)?;
    let e2 = estimate::run_observer(&d[1], cfg.switching, &record, x0)?;
    let n1 = estimate::error_norms(&record, &e1, cfg.sample_period);
    let n2 = estimate::error_norms(&record, &e2, cfg.sample_period);
    Ok(TestRun {
        record,
        est: [e1, e2],
        norms: [n1, n2],
    })
}

/// `√Σₖ (β_INS(t_k) − β(t_k))²` over the samples of the norms: the 2-norm
/// an error-free estimate would have against the INS reference.
fn reference_noise(record: &[Sample], period: f64) -> f64 {
    let t: Vec<f64> = record.iter().map(|s| s.t).collect();
    let e: Vec<f64> = record.iter().map(|s| s.beta_meas - s.beta).collect();
    let sampled: Vec<f64> = crate::metrics::sample_every(&t, &e, period)
        .into_iter()
        .skip(1)
        .collect();
    crate::metrics::norm2(&sampled)
}

/// The lines of `losses` for one seed where Observer 1 does not have the
/// lower ∞-norm, against the INS reference and against the true sideslip.
fn losses_of(test: Test, seed: u64, n: &[ErrorNorms; 2], losses: &mut Vec<String>) {
    if n[0].norm_inf >= n[1].norm_inf {
        losses.push(format!(
            "{} seed {seed}: ∞-norm against the INS reference {:.4} vs {:.4}, set at t = {:.1} s where v_x = {:.2} m/s (against the true sideslip {:.4} vs {:.4})",
            test.key(), n[0].norm_inf, n[1].norm_inf, n[0].norm_inf_t, n[0].norm_inf_vx, n[0].norm_inf_true, n[1].norm_inf_true
        ));
    }
    if n[0].norm_inf_true >= n[1].norm_inf_true {
        losses.push(format!(
            "{} seed {seed}: ∞-norm against the true sideslip {:.4} vs {:.4} ({:+.1} %)",
            test.key(),
            n[0].norm_inf_true,
            n[1].norm_inf_true,
            100.0 * (n[0].norm_inf_true / n[1].norm_inf_true - 1.0)
        ));
    }
}

/// Runs `test` for every seed of `cfg` with both designs, reusing (or
/// keeping) the records of `records`.
pub(super) fn run_seeds(
    cfg: &Ch2Config,
    designs: &[SlidingModeDesign; 2],
    test: Test,
    records: &mut Records,
) -> Result<TestTrials, AppError> {
    let primary_seed = *cfg
        .seeds
        .first()
        .ok_or_else(|| AppError::Other("no seeds".into()))?;
    let mut primary = None;
    let mut seeds = Vec::new();
    let mut wins = [0usize; 3];
    let mut losses = Vec::new();
    for &seed in &cfg.seeds {
        let run = run_test(cfg, designs, test, seed, records)?;
        for (m, (a, b)) in [
            (run.norms[0].norm2, run.norms[1].norm2),
            (run.norms[0].norm_inf, run.norms[1].norm_inf),
            (run.norms[0].norm_inf_true, run.norms[1].norm_inf_true),
        ]
        .into_iter()
        .enumerate()
        {
            if a < b {
                wins[m] += 1;
            }
        }
        losses_of(test, seed, &run.norms, &mut losses);
        seeds.push((seed, run.norms));
        if seed == primary_seed && primary.is_none() {
            primary = Some(run);
        }
    }
    let primary = primary.ok_or_else(|| AppError::Other("no seeds".into()))?;
    let ref_noise = reference_noise(&primary.record, cfg.sample_period);
    Ok(TestTrials {
        test,
        primary,
        seeds,
        wins,
        losses,
        ref_noise,
    })
}
