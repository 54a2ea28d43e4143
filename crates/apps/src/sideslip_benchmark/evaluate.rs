//! The benchmark runs (docs/theory/sideslip_benchmark.md#metrics): identify
//! on one log, design every recipe for both measurement sets, estimate the
//! sideslip along every other log and compare with the open-loop model.

use lpvev_vehicle::VehicleParams;

use super::designs::{design, Designed, Outputs, Recipe};
use super::gnss::gnss_filter;
use super::identify::{identify_model, IdentifiedModel};
use super::logs::{simulate, BenchLog, Drive};
use super::online::{estimate, kinematic_blend, open_loop, roll_corrected};
use super::rear_axle::{front_force_design, rear_axle_anchor, rear_axle_blend, RearChannel};
use super::BenchmarkSettings;
use crate::error::AppError;

/// The sideslip error of one estimate along one log.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorStats {
    /// RMS of `β − β̂` `[rad]`.
    pub rms: f64,
    /// Largest `|β − β̂|` `[rad]`.
    pub peak: f64,
}

impl ErrorStats {
    /// The statistics of `estimate − truth` over every sample.
    pub fn of(estimate: &[f64], truth: &[f64]) -> ErrorStats {
        let n = estimate.len().min(truth.len()).max(1);
        let (mut s, mut peak) = (0.0, 0.0f64);
        for (e, t) in estimate.iter().zip(truth) {
            let d = e - t;
            s += d * d;
            peak = peak.max(d.abs());
        }
        ErrorStats {
            rms: (s / n as f64).sqrt(),
            peak,
        }
    }
}

/// One row of the table: a recipe with a measurement set on one log.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The car (preset name or `commonroad_vehicle3`).
    pub car: String,
    /// The evaluation log.
    pub log: String,
    /// Largest |a_y| of the log [m/s²].
    pub peak_ay: f64,
    /// The recipe.
    pub recipe: Recipe,
    /// The measurement set.
    pub outputs: Outputs,
    /// The observer's error.
    pub observer: ErrorStats,
    /// The open-loop model's error on the same log.
    pub open_loop: ErrorStats,
}

impl Row {
    /// Observer RMS over open-loop RMS.
    pub fn rms_ratio(&self) -> f64 {
        self.observer.rms / self.open_loop.rms
    }

    /// Observer peak over open-loop peak.
    pub fn peak_ratio(&self) -> f64 {
        self.observer.peak / self.open_loop.peak
    }
}

/// A design's summary for the report.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignSummary {
    /// The recipe.
    pub recipe: Recipe,
    /// The measurement set.
    pub outputs: Outputs,
    /// Its certified `γ*`.
    pub gamma: f64,
    /// Its largest gain entry.
    pub max_gain: f64,
}

/// Everything one car's benchmark produced.
#[derive(Clone, Debug, PartialEq)]
pub struct CarResult {
    /// The car.
    pub car: String,
    /// The identified design model.
    pub model: IdentifiedModel,
    /// The designs.
    pub designs: Vec<DesignSummary>,
    /// One row per evaluation log × recipe × measurement set.
    pub rows: Vec<Row>,
    /// The sideslip estimates of [`TRACED`] along every evaluation log,
    /// for the report's figures.
    pub traces: Vec<Trace>,
}

/// The estimates kept along every log for the figures: the chapter-1
/// observer's blends with and without the roll-rate gyro, and the GNSS
/// trial's filter with it.
pub const TRACED: [(Recipe, Outputs); 3] = [
    (Recipe::Observer, Outputs::KinematicBlend),
    (Recipe::Observer, Outputs::RollCorrectedBlend),
    (Recipe::GnssAnchor, Outputs::GnssRollFilter),
];

/// The true sideslip and the estimates along one evaluation log.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    /// The log.
    pub log: String,
    /// Time `[s]`.
    pub t: Vec<f64>,
    /// The true sideslip `[rad]`.
    pub beta_true: Vec<f64>,
    /// The identified open-loop model's sideslip `[rad]`.
    pub open_loop: Vec<f64>,
    /// The estimates of [`TRACED`], in its order `[rad]`.
    pub estimates: Vec<(Recipe, Outputs, Vec<f64>)>,
}

/// Identifies on `train`, designs every recipe for both sets, evaluates on `evals`.
pub fn benchmark(
    car: &str,
    (m, lf, lr): (f64, f64, f64),
    train: &BenchLog,
    evals: &[BenchLog],
    bs: &BenchmarkSettings,
) -> Result<CarResult, AppError> {
    let s = &bs.observers;
    let model = identify_model(train, (m, lf, lr), bs.identification)?;
    let off = if bs.subtract_offsets {
        (model.yaw_rate_offset, model.lateral_acceleration_offset)
    } else {
        (0.0, 0.0)
    };
    let mut designs: Vec<(Recipe, Outputs, Designed)> = Vec::new();
    for recipe in Recipe::ALL {
        for outputs in Outputs::ALL {
            let known = designs
                .iter()
                .find(|(r, o, _)| *r == recipe && *o == outputs.designed())
                .map(|(_, _, d)| d.clone());
            let d = match known {
                Some(d) => d,
                None => design(recipe, outputs, &model.params, s)?,
            };
            designs.push((recipe, outputs, d));
        }
    }
    // The anchor of the GNSS fusion while the receiver is silent: the
    // chapter-1 (r, a_y) observer, as in a design with gnss_crossover.
    let ch1 = designs
        .iter()
        .find(|(r, o, _)| *r == Recipe::Observer && *o == Outputs::YawRateAndLateralAcceleration)
        .map(|(_, _, d)| d.clone())
        .ok_or_else(|| AppError::Other("no chapter-1 (r, a_y) design".into()))?;
    // The trials (docs/theory/sideslip_benchmark.md#rear-axle): the
    // front-force design, alone and blended; the rear-axle anchor below.
    let front = front_force_design(&model.params, s, &bs.front_force)?;
    for outputs in [
        Outputs::YawRateAndLateralAcceleration,
        Outputs::KinematicBlend,
    ] {
        designs.push((Recipe::ObserverFrontForce, outputs, front.clone()));
    }
    let plain = kinematic_channel(&model, bs);
    let rolled_ch = rolled_channel(&model, bs);
    let rear = RearChannel {
        offsets: plain.offsets,
        scale: plain.scale,
        crossover: s.kinematic_crossover,
        v_min: s.v_range.0,
        rate_bandwidth: REAR_RATE_BANDWIDTH,
    };
    let rear_rolled = RearChannel {
        offsets: rolled_ch.offsets,
        scale: rolled_ch.scale,
        ..rear
    };
    let mut rows = Vec::new();
    let mut traces = Vec::new();
    for log in evals {
        let ol_beta = open_loop(&model.params, s.v_range, log)?;
        let ol = ErrorStats::of(&ol_beta, &log.beta_true);
        let mut trace = Trace {
            log: log.name.clone(),
            t: log.t.clone(),
            beta_true: log.beta_true.clone(),
            open_loop: ol_beta,
            estimates: Vec::new(),
        };
        let mut keep = |recipe: Recipe, outputs: Outputs, b: &[f64]| {
            if TRACED.contains(&(recipe, outputs)) {
                trace.estimates.push((recipe, outputs, b.to_vec()));
            }
        };
        let rolled = roll_corrected(log, rolled_ch.roll, s.roll_crossover)?;
        for (recipe, outputs, d) in &designs {
            let blend = (s.kinematic_crossover, s.v_range.0);
            let b = match outputs {
                Outputs::KinematicBlend => {
                    let b = estimate(d, s.v_range, log, off, s.smo_eps_y)?;
                    kinematic_blend(&b, log, plain.offsets, plain.scale, blend)?
                }
                Outputs::RollCorrectedBlend => {
                    let b = estimate(d, s.v_range, &rolled, off, s.smo_eps_y)?;
                    kinematic_blend(&b, &rolled, rolled_ch.offsets, rolled_ch.scale, blend)?
                }
                _ => estimate(d, s.v_range, log, off, s.smo_eps_y)?,
            };
            keep(*recipe, *outputs, &b);
            rows.push(Row {
                car: car.to_owned(),
                log: log.name.clone(),
                peak_ay: log.peak_ay(),
                recipe: *recipe,
                outputs: *outputs,
                observer: ErrorStats::of(&b, &log.beta_true),
                open_loop: ol,
            });
        }
        for (outputs, b) in [
            (
                Outputs::YawRateAndLateralAcceleration,
                rear_axle_anchor(&model.params, log, &rear)?,
            ),
            (
                Outputs::KinematicBlend,
                rear_axle_blend(&model.params, log, &rear)?,
            ),
            (
                Outputs::RollCorrectedBlend,
                rear_axle_blend(&model.params, &rolled, &rear_rolled)?,
            ),
        ] {
            rows.push(Row {
                car: car.to_owned(),
                log: log.name.clone(),
                peak_ay: log.peak_ay(),
                recipe: Recipe::RearAxle,
                outputs,
                observer: ErrorStats::of(&b, &log.beta_true),
                open_loop: ol,
            });
        }
        // The GNSS trial (docs/theory/sideslip_benchmark.md#gnss): the same
        // blends with the receiver's sideslip as the anchor.
        let blend = (s.kinematic_crossover, s.v_range.0);
        for (outputs, b) in [
            (
                Outputs::KinematicBlend,
                kinematic_blend(&log.beta_gnss, log, plain.offsets, plain.scale, blend)?,
            ),
            (
                Outputs::RollCorrectedBlend,
                kinematic_blend(
                    &rolled.beta_gnss,
                    &rolled,
                    rolled_ch.offsets,
                    rolled_ch.scale,
                    blend,
                )?,
            ),
            (
                Outputs::GnssFilter,
                gnss_filter(
                    log,
                    (plain.offsets, plain.scale),
                    &super::logs::sensors(0).gps,
                    (s.roll_crossover, s.kinematic_crossover, s.v_range.0),
                    &estimate(&ch1, s.v_range, log, off, s.smo_eps_y)?,
                )?,
            ),
            (
                Outputs::GnssRollFilter,
                gnss_filter(
                    &rolled,
                    (rolled_ch.offsets, rolled_ch.scale),
                    &super::logs::sensors(0).gps,
                    (s.roll_crossover, s.kinematic_crossover, s.v_range.0),
                    &estimate(&ch1, s.v_range, &rolled, off, s.smo_eps_y)?,
                )?,
            ),
        ] {
            keep(Recipe::GnssAnchor, outputs, &b);
            rows.push(Row {
                car: car.to_owned(),
                log: log.name.clone(),
                peak_ay: log.peak_ay(),
                recipe: Recipe::GnssAnchor,
                outputs,
                observer: ErrorStats::of(&b, &log.beta_true),
                open_loop: ol,
            });
        }
        traces.push(trace);
    }
    Ok(CarResult {
        car: car.to_owned(),
        model,
        designs: designs
            .iter()
            .map(|(recipe, outputs, d)| DesignSummary {
                recipe: *recipe,
                outputs: *outputs,
                gamma: d.gamma(),
                max_gain: d.max_gain(),
            })
            .collect(),
        rows,
        traces,
    })
}

/// Bandwidth [1/s] of the rear-axle anchor's `ṙ` term when it runs alone
/// (not blended): above the logs' steering band (random steering cut off at
/// 1.5 Hz ≈ 9.4 rad/s).  Fixed before the run.
pub const REAR_RATE_BANDWIDTH: f64 = 20.0;

/// What the blend's kinematic channel subtracts and divides by, and the
/// roll-gravity correction before it.
struct Channel {
    /// The yaw-rate and lateral-acceleration offsets.
    offsets: (f64, f64),
    /// The accelerometer's kinematic scale.
    scale: f64,
    /// The roll gradient and the roll-rate gyro's starting bias estimate.
    roll: (f64, f64),
}

/// The kinematic channel of the raw reading: the identified kinematic
/// scale and offset (docs/theory/kinematic_blend.md#scale); none of them
/// without `subtract_offsets`.
fn kinematic_channel(model: &IdentifiedModel, bs: &BenchmarkSettings) -> Channel {
    if bs.subtract_offsets {
        Channel {
            offsets: (model.yaw_rate_offset, model.kinematic_offset),
            scale: model.kinematic_scale,
            roll: (0.0, 0.0),
        }
    } else {
        Channel {
            offsets: (0.0, 0.0),
            scale: 1.0,
            roll: (0.0, 0.0),
        }
    }
}

/// The kinematic channel of the roll-corrected reading
/// (docs/theory/kinematic_blend.md#roll): the roll fit of the
/// identification log, the reading's kinematic offset and scale 1 (the
/// correction takes the roll's part of the scale).  Without
/// `subtract_offsets`, or without a roll fit, the static roll of the
/// kinematic scale.
fn rolled_channel(model: &IdentifiedModel, bs: &BenchmarkSettings) -> Channel {
    let plain = kinematic_channel(model, bs);
    let s = plain.scale;
    let roll = match model.roll.filter(|_| bs.subtract_offsets) {
        Some(fit) => (fit.gradient, fit.rate_offset),
        None => ((s - 1.0) / (lpvev_vehicle::params::G * s), 0.0),
    };
    Channel {
        offsets: plain.offsets,
        scale: 1.0,
        roll,
    }
}

/// The drives on the simulator: the identification drive (random steering,
/// seed 1) and the evaluation drives (random steering, seeds 2 and 3;
/// ISO 3888-2 at the entry speeds of `s`).
pub fn plant_drives(s: &BenchmarkSettings) -> (Drive, Vec<Drive>) {
    let random = |seed: u64| Drive::Random {
        cutoff_hz: 1.5,
        rms: 0.012,
        speeds: (10.0, 30.0),
        duration: s.random_duration,
        seed,
    };
    let mut evals = vec![random(2), random(3)];
    for (k, &v) in s.iso_speeds.iter().enumerate() {
        evals.push(Drive::Iso3888 {
            speed: v,
            seed: 10 + k as u64,
        });
    }
    (random(1), evals)
}

/// The benchmark on the roll/pitch simulator with the vehicle `p`.
pub fn plant_benchmark(p: &VehicleParams, s: &BenchmarkSettings) -> Result<CarResult, AppError> {
    let (train, evals) = plant_drives(s);
    let train = simulate(p, &train)?;
    let evals = evals
        .iter()
        .map(|d| simulate(p, d))
        .collect::<Result<Vec<_>, _>>()?;
    benchmark(&p.name, (p.m, p.lf, p.lr), &train, &evals, s)
}
