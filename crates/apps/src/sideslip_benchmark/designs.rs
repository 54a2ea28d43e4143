//! The three observer recipes on the identified model, for a measurement
//! set (docs/theory/sideslip_benchmark.md#designs): the chapter-1 H∞
//! Luenberger observer (Thm 1.5 on `BicycleParams::observer_polytope_with`,
//! chord polytope), the chapter-2 sliding-mode observer (Thm 2.4 on
//! `egv_polytope_with`, exact weights, rectangle polytope) and the
//! chapter-3 finite-frequency observer (Thm 3.2,
//! `finite_frequency_observer_with`, chord polytope).  Each design is
//! turned into the vertex data of its `lpvev-rt` block ([`super::online`]).

use faer::Mat;
use lpvev_lpv::model::{BicycleParams, MeasuredOutput, Measurement, MeasurementSet};
use lpvev_lpv::synthesis::finite_frequency_observer::{
    finite_frequency_observer_with, FfObserverDesign, FfObserverOptions, UncertainBicycle,
};
use lpvev_lpv::synthesis::sliding_mode_observer::{
    egv_polytope_with, sliding_mode_observer, SlidingModeDesign, SmoOptions, SmoProblem,
};
use lpvev_lpv::synthesis::{observer, DesignOptions};
use lpvev_lpv::{PolytopicSystem, SchedulingMap};

use super::ObserverSettings;
use crate::error::AppError;

/// The observer recipes of the benchmark.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Recipe {
    /// Chapter 1, `observer` (Thm 1.5, H∞ Luenberger).
    Observer,
    /// Chapter 2, `sliding_mode_observer` (Thm 2.4, exact weights).
    SlidingModeObserver,
    /// Chapter 3, `finite_frequency_observer` (Thm 3.2).
    FiniteFrequencyObserver,
    /// A trial, not a registry recipe: chapter 1's Thm 1.5 with the H∞
    /// disturbance a front-axle force error of a large scale and a rear one
    /// of a small scale (`super::rear_axle::front_force_design`).
    ObserverFrontForce,
    /// A trial, not a registry recipe and no observer: the sideslip of the
    /// identified rear tyre law with the axle force from the measured `a_y`
    /// and `r` (`super::rear_axle`).
    RearAxle,
    /// A third sensor the criterion does not name: the kinematic blend
    /// with the sideslip of a GNSS receiver's velocity as its anchor, and
    /// the recipes' GNSS anchor (`[recipe] gnss_crossover`,
    /// docs/theory/sideslip_benchmark.md#gnss).
    GnssAnchor,
}

impl Recipe {
    /// Every recipe, in table order.
    pub const ALL: [Recipe; 3] = [
        Recipe::Observer,
        Recipe::SlidingModeObserver,
        Recipe::FiniteFrequencyObserver,
    ];

    /// The trials after the recipes, in table order (`r, a_y` and
    /// `r, a_y + blend` only; docs/theory/sideslip_benchmark.md#rear-axle).
    pub const TRIALS: [Recipe; 3] = [
        Recipe::ObserverFrontForce,
        Recipe::RearAxle,
        Recipe::GnssAnchor,
    ];

    /// The recipe's name in the command line's registry (for
    /// [`Recipe::ALL`]; the trials' names are the table's labels only).
    pub fn name(self) -> &'static str {
        match self {
            Recipe::Observer => "observer",
            Recipe::SlidingModeObserver => "sliding_mode_observer",
            Recipe::FiniteFrequencyObserver => "finite_frequency_observer",
            Recipe::ObserverFrontForce => "observer (front-force H∞)",
            Recipe::RearAxle => "rear-axle anchor",
            Recipe::GnssAnchor => "GNSS anchor (third sensor)",
        }
    }
}

/// The measured outputs of a design.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Outputs {
    /// The yaw rate alone.
    YawRate,
    /// The yaw rate and the lateral acceleration.
    YawRateAndLateralAcceleration,
    /// The yaw rate and the lateral acceleration, the observer's estimate
    /// blended with the kinematics `v̇_y = a_y − v_x r`
    /// (docs/theory/kinematic_blend.md): the design is the
    /// [`Outputs::YawRateAndLateralAcceleration`] one.
    KinematicBlend,
    /// The blend of [`Outputs::KinematicBlend`] with the lateral
    /// acceleration corrected for the roll gravity from a roll-rate gyro
    /// (`lpvev_rt::roll_gravity`, docs/theory/kinematic_blend.md#roll),
    /// for the observer and the blend alike.
    RollCorrectedBlend,
    /// The recipes' GNSS anchor, a second-order filter with offset
    /// estimation (`super::gnss::gnss_filter`, `lpvev_rt::gnss`): the yaw
    /// rate, the lateral acceleration and the GNSS velocity, the chapter-1
    /// observer as anchor only before the receiver's first sample.
    GnssFilter,
    /// The same with the lateral acceleration corrected for the roll
    /// gravity as in [`Outputs::RollCorrectedBlend`].
    GnssRollFilter,
}

impl Outputs {
    /// Every set, in table order.
    pub const ALL: [Outputs; 4] = [
        Outputs::YawRate,
        Outputs::YawRateAndLateralAcceleration,
        Outputs::KinematicBlend,
        Outputs::RollCorrectedBlend,
    ];

    /// The sets of the trials only, after [`Outputs::ALL`] in the tables.
    pub const TRIALS: [Outputs; 2] = [Outputs::GnssFilter, Outputs::GnssRollFilter];

    /// `r`, `r, a_y`, `r, a_y + blend` or `r, a_y, p + blend`.
    pub fn label(self) -> &'static str {
        match self {
            Outputs::YawRate => "r",
            Outputs::YawRateAndLateralAcceleration => "r, a_y",
            Outputs::KinematicBlend => "r, a_y + blend",
            Outputs::RollCorrectedBlend => "r, a_y, p + blend",
            Outputs::GnssFilter => "r, a_y, v_gnss + bias filter",
            Outputs::GnssRollFilter => "r, a_y, p, v_gnss + bias filter",
        }
    }

    /// The set whose design this set runs: itself, or the yaw rate and the
    /// lateral acceleration for the blends (and the GNSS filter, which runs
    /// no design).
    pub fn designed(self) -> Outputs {
        match self {
            Outputs::KinematicBlend
            | Outputs::RollCorrectedBlend
            | Outputs::GnssFilter
            | Outputs::GnssRollFilter => Outputs::YawRateAndLateralAcceleration,
            o => o,
        }
    }

    /// The measurement set with the noise weights of `s`.
    pub fn set(self, s: &ObserverSettings) -> Result<MeasurementSet, AppError> {
        let r = MeasuredOutput {
            quantity: Measurement::YawRate,
            noise_weight: s.noise_yaw_rate,
        };
        let ay = MeasuredOutput {
            quantity: Measurement::LateralAcceleration,
            noise_weight: s.noise_lateral_acceleration,
        };
        let outs = match self {
            Outputs::YawRate => vec![r],
            Outputs::YawRateAndLateralAcceleration
            | Outputs::KinematicBlend
            | Outputs::RollCorrectedBlend
            | Outputs::GnssFilter
            | Outputs::GnssRollFilter => vec![r, ay],
        };
        MeasurementSet::new(outs).map_err(AppError::design("measurement set"))
    }
}

/// A certified design of one recipe for one measurement set.
#[derive(Clone, Debug)]
pub enum Designed {
    /// Thm 1.5: the observer plant and its gains `Lⱼ` (chord polytope).
    Luenberger {
        /// The plant of `observer_polytope_disturbed`.
        sys: PolytopicSystem,
        /// The design model (the known-input matrices of the online block).
        model: BicycleParams,
        /// The measured outputs.
        set: MeasurementSet,
        /// `Lⱼ`, one per vertex.
        gains: Vec<Mat<f64>>,
        /// `γ*`.
        gamma: f64,
    },
    /// Thm 2.4 (exact weights).
    SlidingMode(Box<SlidingModeDesign>),
    /// Thm 3.2.
    FiniteFrequency(Box<FfObserverDesign>),
}

impl Designed {
    /// The certified `γ*` of the design.
    pub fn gamma(&self) -> f64 {
        match self {
            Designed::Luenberger { gamma, .. } => *gamma,
            Designed::SlidingMode(d) => d.gamma,
            Designed::FiniteFrequency(d) => d.gamma,
        }
    }

    /// The largest gain entry over the vertices (`L̂ⱼ` for the sliding-mode
    /// observer).
    pub fn max_gain(&self) -> f64 {
        let g: &[Mat<f64>] = match self {
            Designed::Luenberger { gains, .. } => gains,
            Designed::SlidingMode(d) => &d.l_hat,
            Designed::FiniteFrequency(d) => &d.gains,
        };
        g.iter()
            .flat_map(|m| (0..m.nrows()).flat_map(move |i| (0..m.ncols()).map(move |j| m[(i, j)])))
            .fold(0.0, |a, x| a.max(x.abs()))
    }
}

/// `H_z = [1 0 …]` (`1 × nx`): every recipe's performance output is the
/// sideslip error.
pub fn sideslip_output(nx: usize) -> Mat<f64> {
    Mat::from_fn(1, nx, |_, j| if j == 0 { 1.0 } else { 0.0 })
}

/// Designs `recipe` for `outputs` on the model `model` with the settings `s`.
pub fn design(
    recipe: Recipe,
    outputs: Outputs,
    model: &BicycleParams,
    s: &ObserverSettings,
) -> Result<Designed, AppError> {
    let set = outputs.set(s)?;
    let what = format!("{} ({})", recipe.name(), outputs.label());
    let (v_min, v_max) = s.v_range;
    match recipe {
        Recipe::Observer => {
            let map = SchedulingMap::chord_polytope(v_min, v_max)
                .map_err(AppError::design(what.clone()))?;
            let sys = model
                .observer_polytope_disturbed(map, &set, &s.disturbance)
                .map_err(AppError::design(what.clone()))?;
            let nx = sys.vertices()[0].a.nrows();
            let d = observer(&sys, &sideslip_output(nx), &DesignOptions::default())
                .map_err(AppError::design(what))?;
            Ok(Designed::Luenberger {
                sys,
                model: *model,
                set,
                gains: d.gains,
                gamma: d.gamma,
            })
        }
        Recipe::SlidingModeObserver => {
            let sys = egv_polytope_with(model, v_min, v_max, &set)
                .map_err(AppError::design(what.clone()))?;
            let problem = SmoProblem {
                sys,
                weight_error: None,
                delta1: s.smo_delta1_per_kg * model.m,
                g: sideslip_output(2),
            };
            let options = SmoOptions {
                decay_rate: s.smo_decay_rate,
                ..SmoOptions::default()
            };
            let d = sliding_mode_observer(&problem, &options).map_err(AppError::design(what))?;
            Ok(Designed::SlidingMode(Box::new(d)))
        }
        Recipe::FiniteFrequencyObserver => {
            let u = s.ff_stiffness_uncertainty;
            let m = UncertainBicycle {
                m: model.m,
                lf: model.lf,
                lr: model.lr,
                iz: model.iz,
                cf: model.cf,
                cr: model.cr,
                dcf: u * model.cf,
                dcr: u * model.cr,
            };
            let d = finite_frequency_observer_with(
                &m,
                v_min,
                v_max,
                &FfObserverOptions::default(),
                &set,
            )
            .map_err(AppError::design(what))?;
            Ok(Designed::FiniteFrequency(Box::new(d)))
        }
        Recipe::ObserverFrontForce => super::rear_axle::front_force_design(
            model,
            s,
            &super::rear_axle::FrontForceWeights::default(),
        ),
        Recipe::RearAxle | Recipe::GnssAnchor => Err(AppError::Other(format!(
            "{what}: the {} has no design",
            recipe.name()
        ))),
    }
}
