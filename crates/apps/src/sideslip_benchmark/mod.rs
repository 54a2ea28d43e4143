//! The acceptance benchmark of the sideslip observers on cars the design
//! never saw (docs/theory/sideslip_benchmark.md).
//!
//! For one car: identify the single-track model (3.2) on one log with the
//! output-error identification ([`identify`]), design the three observer
//! recipes — chapter 1 `observer`, chapter 2 `sliding_mode_observer`,
//! chapter 3 `finite_frequency_observer` — with the yaw rate alone and with
//! the yaw rate and the lateral acceleration ([`designs`]), run them online
//! through the `lpvev-rt` blocks on the other logs ([`online`]) and report
//! the sideslip RMS and peak errors against the open-loop identified model
//! (`L = 0`, the same block) ([`evaluate`], [`table`]).  The logs are drives
//! of the roll/pitch simulator with realistic sensors, and the CommonRoad
//! vehicle-3 multi-body logs with the same sensor errors added ([`logs`]).
//! Two trials that take the front axle out of the estimate follow the
//! recipes' rows ([`rear_axle`]).
//!
//! [`ObserverSettings`] holds every design setting of the observers, with
//! documented defaults, for the command line's recipes to use the same
//! values; [`BenchmarkSettings`] adds how the logs are made and used.

pub mod designs;
pub mod evaluate;
pub mod gnss;
pub mod identify;
pub mod logs;
pub mod online;
pub mod rear_axle;
pub mod report;
pub mod table;

use std::path::{Path, PathBuf};

pub use designs::{design, Designed, Outputs, Recipe};
pub use evaluate::{benchmark, plant_benchmark, CarResult, ErrorStats, Row};

use lpvev_lpv::model::DisturbanceModel;

use crate::error::AppError;

/// The design settings of the benchmark's observers (and of the command
/// line's observer recipes with a measurement set), with their defaults
/// (docs/theory/sideslip_benchmark.md#designs).
#[derive(Clone, Debug, PartialEq)]
pub struct ObserverSettings {
    /// Speed range of every polytope [m/s]; the measured speed is clamped
    /// into it.  Default `(5, 35)`.
    pub v_range: (f64, f64),
    /// Noise weight of the yaw rate [rad/s] (`noise_weights[0]` of a recipe).
    /// Default 0.5e-3.
    pub noise_yaw_rate: f64,
    /// Noise weight of the lateral acceleration [m/s²]
    /// (`noise_weights[1]`).  Default 0.1.
    pub noise_lateral_acceleration: f64,
    /// The unknown inputs of the chapter-1 observer's H∞ design
    /// (docs/theory/ch1.md#disturbance-model).  Default: steering-error
    /// scale 0.01 rad, axle lateral-force error scale 5000 N.
    pub disturbance: DisturbanceModel,
    /// Relative stiffness uncertainty `Δc/c` of the finite-frequency
    /// design.  Default 0.2 (docs/theory/ch3.md#defaults).
    pub ff_stiffness_uncertainty: f64,
    /// Decay rate `α_d` [1/s] of the sliding-mode design (exact weights
    /// need one, docs/theory/ch2.md#practical-settings).  Default 2.
    pub smo_decay_rate: f64,
    /// `δ₁/m` [N·m/kg]: the yaw-moment bound per unit mass,
    /// `g l_s/2` with `l_s = 1.372` m (docs/theory/ch2.md#defaults).  Default
    /// 9.81 · 1.372/2 ≈ 6.73.
    pub smo_delta1_per_kg: f64,
    /// Crossover `k` [1/s] of the kinematic blend
    /// (docs/theory/kinematic_blend.md#settings; its speed floor is
    /// `v_range.0`).  Default 2.
    pub kinematic_crossover: f64,
    /// Crossover `ω` [1/s] of the roll-gravity correction
    /// (docs/theory/kinematic_blend.md#roll).  Default 0.5.
    pub roll_crossover: f64,
    /// Dead zone `ε_y` of the sliding-mode observer (in the units of `y`,
    /// docs/theory/ch2.md#measurements).  Default 0.3.
    pub smo_eps_y: f64,
}

impl Default for ObserverSettings {
    fn default() -> Self {
        ObserverSettings {
            v_range: (5.0, 35.0),
            noise_yaw_rate: 0.5e-3,
            noise_lateral_acceleration: 0.1,
            disturbance: DisturbanceModel {
                steering: 0.01,
                axle_force: 5000.0,
            },
            ff_stiffness_uncertainty: 0.2,
            smo_decay_rate: 2.0,
            smo_delta1_per_kg: 9.81 * 1.372 / 2.0,
            smo_eps_y: 0.3,
            kinematic_crossover: 2.0,
            roll_crossover: 0.5,
        }
    }
}

/// The benchmark's own settings: the observers' design settings and how
/// the logs are made and used.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchmarkSettings {
    /// The design settings of every observer.  Default
    /// [`ObserverSettings::default`].
    pub observers: ObserverSettings,
    /// Subtract the identified yaw-rate and lateral-acceleration offsets
    /// from the measurements online.  Default `true`.
    pub subtract_offsets: bool,
    /// Duration of each random-steering drive `[s]`.  Default 60.
    pub random_duration: f64,
    /// Entry speeds of the ISO 3888-2 lane changes [m/s].  Default
    /// `[13, 15, 17]` (the last reaches |a_y| ≈ 0.8–0.9 g on μ = 1).
    pub iso_speeds: Vec<f64>,
    /// The unknown-input scales of the front-force trial design
    /// (docs/theory/sideslip_benchmark.md#rear-axle).  Default
    /// [`rear_axle::FrontForceWeights::default`].
    pub front_force: rear_axle::FrontForceWeights,
    /// Whether the identification fits the navigation system's sideslip of
    /// the identification log (docs/theory/sideslip_benchmark.md#identification).
    /// Default [`identify::Sideslip::None`].
    pub identification: identify::Sideslip,
}

impl Default for BenchmarkSettings {
    fn default() -> Self {
        BenchmarkSettings {
            observers: ObserverSettings::default(),
            subtract_offsets: true,
            random_duration: 60.0,
            iso_speeds: vec![13.0, 15.0, 17.0],
            front_force: rear_axle::FrontForceWeights::default(),
            identification: identify::Sideslip::None,
        }
    }
}

/// The CommonRoad vehicle-3 reference logs of this repository.
pub fn commonroad_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../vehicle/tests/data/commonroad/vehicle3")
}

/// The CommonRoad log the model is identified on.
pub const COMMONROAD_TRAIN: &str = "random_20";

/// The CommonRoad logs the observers are evaluated on (every log but the
/// identification log and `straight_20`, which has no steering).
pub const COMMONROAD_EVAL: [&str; 12] = [
    "random_10",
    "random_30",
    "sine_0p5hz_10",
    "sine_0p5hz_20",
    "sine_0p5hz_30",
    "sine_1p5hz_10",
    "sine_1p5hz_20",
    "sine_1p5hz_30",
    "step_ay2_10",
    "step_ay2_20",
    "step_ay2_30",
    "step_ay5_20",
];

/// Seed of the sensor errors added to the CommonRoad logs (log `k` of the
/// evaluation list gets `seed + 1 + k`, the identification log `seed`).
pub const COMMONROAD_SEED: u64 = 500;

/// The benchmark on the CommonRoad vehicle-3 logs in `dir`: `m`, `l_f`,
/// `l_r` and the steering ratio of `presets::cr_vehicle3` (CommonRoad's
/// parameter set 3), identification on [`COMMONROAD_TRAIN`], evaluation on
/// [`COMMONROAD_EVAL`], each with the benchmark's sensor errors added.
pub fn commonroad_benchmark(dir: &Path, s: &BenchmarkSettings) -> Result<CarResult, AppError> {
    commonroad_benchmark_with(dir, s, &logs::sensors(0))
}

/// [`commonroad_benchmark`] with the sensors `sensors` (their seed is
/// replaced per log as [`COMMONROAD_SEED`] says).
pub fn commonroad_benchmark_with(
    dir: &Path,
    s: &BenchmarkSettings,
    sensors: &lpvev_vehicle::sensors::SensorConfig,
) -> Result<CarResult, AppError> {
    let p = lpvev_vehicle::presets::cr_vehicle3();
    let read = |name: &str, seed: u64| {
        let cfg = lpvev_vehicle::sensors::SensorConfig {
            seed,
            ..sensors.clone()
        };
        logs::commonroad(&dir.join(format!("{name}.csv")), p.steering_ratio, &cfg)
    };
    let train = read(COMMONROAD_TRAIN, COMMONROAD_SEED)?;
    let evals = COMMONROAD_EVAL
        .iter()
        .enumerate()
        .map(|(k, n)| read(n, COMMONROAD_SEED + 1 + k as u64))
        .collect::<Result<Vec<_>, _>>()?;
    benchmark("commonroad_vehicle3", (p.m, p.lf, p.lr), &train, &evals, s)
}
