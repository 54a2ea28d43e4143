//! Chapter 2: sliding-mode H∞ sideslip observer with uncertain scheduling
//! measurements — Observer 1 (`kᵢ ∈ [0.9, 1.1]`) vs Observer 2 (`kᵢ = 1`)
//! on two tests, Tables 2.1 and 2.2 (docs/theory/ch2.md#egv, docs/theory/ch2.md#benchmark).
//!
//! 1. **Design** ([`design`]): Theorem 2.4 / Corollary 2.1
//!    (`lpvev_lpv::synthesis::sliding_mode_observer`) on the EGV model
//!    (2.35) with the values `c_f, c_r, I_z` that the chapter-3
//!    identification ([`crate::ch3::egv::identify_egv`], cost (3.3)) finds on a
//!    simulated log of the test vehicle — the book designs its chapter-2
//!    observers on the values identified in chapter 3 — and `m, l_f, l_r`
//!    of the preset; `vx ∈ [1, 10]` m/s, `C = [0 1]`, `D = 1`, `G = [1 0]`,
//!    `δ₁ = μ m g l_s/2`; both observers with the same options (λ grid +
//!    Nelder–Mead, `ψ₄ = 1`, `ψ₃ ≥ 10⁻³`, no decay-rate constraint), so
//!    the only difference is the `kᵢ` range.  Both certificates (LMI
//!    margins; frozen error systems on a 101-speed grid × every `k` corner)
//!    must hold, and each reports how far its `γ*` is above the true worst
//!    case of its frozen error systems (docs/theory/ch2.md#tightness).  The identification uses the book's model (3.2) only; the
//!    design model is compared with the simulator's linearised values
//!    ([`crate::ch3::egv::linear_model`]) and checked against Assumption A1.
//! 2. **Tests** ([`scenario`]): the nonlinear two-track EGV on the
//!    roll/pitch plant (`egv_ch2_rp`, understeer: `A₂₁ ≈ 6.1 s⁻²`) on test 1
//!    (from rest, road-wheel steering up to 16°) and test 2 (non-zero
//!    initial state, observers from zero), with `v̂x` from the wheel speeds
//!    (slip-correlated, persistent; the primary variant) and through the
//!    simulator's uniform factor `U[0.95, 1.05]` (0.1 s hold); the planar
//!    `egv_ch2` with both as two more variants ([`variants`]).  The
//!    reference sideslip is the
//!    INS ratio `v_y/v_x` as in the book, with the book's RT3003-class INS
//!    (100 Hz, 4 ms latency, 0.014 m/s velocity noise, `[ASSUMPTION]` from
//!    its datasheet's 0.05 km/h RMS).
//! 3. **Observers** ([`estimate`]): (2.8) with the discontinuous terms
//!    (2.16) and the dead zone of Remark 2.3 (`ε_y = 0.01` rad/s ≈ 3σ of
//!    the gyro), 1 kHz.  Test 1 starts from the measured initial state,
//!    test 2 from zero.
//! 4. **Metrics**: `e_β = β_meas − β̂` sampled every 0.1 s from `t = 0.1`
//!    s (the sample at `t = 0` is the initial guess, identical for both
//!    observers by construction); `‖e_β‖₂ = √Σ e²` (no `Δt`, docs/theory/ch2.md#egv
//!    inference; the `√Δt` version and the norms against the simulator's
//!    true sideslip are reported too) and `‖e_β‖∞`; relative improvement
//!    `100 (J₂ − J₁)/J₂`.  Several sensor seeds (noise and the speed
//!    factor) are run (2 in quick mode, 5 in full mode); the tables show
//!    the first.  The claims require Observer 1 to be lower on both norms,
//!    in both tests, on every seed.
//!
//! The comparison is the chapter's claim, not an assumption of the code:
//! the claims report it as not reproduced when it does not hold (never
//! weakened), and the generated report gives the numbers; the discussion
//! of why is in `docs/theory/ch2.md`.
//!
//! # Steps
//!
//! [`run`] runs every variant (`variant`: observers designed once per
//! vehicle, records simulated once per vehicle and replayed per speed
//! source); [`run_with`] runs one configuration, in this order, each step
//! in its own file:
//! identify and design (`observers`: the design model, both observers and
//! their certificates), simulate (`trials`: both tests on every seed),
//! tabulate (`tables`: Tables 2.1/2.2 and the comparison claims, every
//! seed, the design model; `summary`: the `summary.json` value) and plot
//! (`figures`: the CSV trace and the figures of each test on the first
//! seed).
//!
//! # summary.json keys
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `design.observer1.gamma`, `design.observer2.gamma` | certified `γ*` (Cor. 2.1) | – |
//! | `design.observerN.lambda` | `λ` of the returned solve | – |
//! | `design.observerN.lmi_margin` | tightest strict-LMI eigenvalue margin | – |
//! | `design.observerN.grid_worst_hinf` | largest frozen H∞ norm over grid × k corners | – |
//! | `design.observerN.k_corners` | number of `k` corners verified | – |
//! | `design.observerN.psi` | `[ψ₁, ψ₂, ψ₃]` | – |
//! | `design.observerN.gain_at_5mps` | `L(α̂)` at 5 m/s, `[L_β, L_r]` | 1, 1/s |
//! | `design_model.design`, `.simulator` | `m`, `iz`, `lf`, `lr`, `cf`, `cr`, `a21` of the design model (identified with the book's model) and of the simulator's linearisation | kg, kg·m², m, N/rad, s⁻² |
//! | `design_model.error_pct.cf`, `.cr`, `.iz` | (design − simulator)/simulator | % |
//! | `tables.testT.observerN.norm2` | `‖e_β‖₂` (Tables 2.1/2.2 column 2), primary seed | rad |
//! | `tables.testT.observerN.norm_inf` | `‖e_β‖∞` (column 3) | rad |
//! | `tables.testT.improvement_percent.norm2` / `.norm_inf` | `100 (J₂ − J₁)/J₂` | % |
//! | `tables.testT.observerN.norm2_dt` | `√(0.1 Σ e²)` | rad·√s |
//! | `tables.testT.observerN.norm2_true`, `.norm_inf_true` | norms against the true sideslip | rad |
//! | `tables.testT.observerN.yaw_rms`, `.yaw_meas_rms` | RMS yaw-rate error / RMS measured yaw rate | rad/s |
//! | `tables.testT.observerN.rms_true_settled` | RMS of `β − β̂` (true sideslip) over the samples with `t ≥ 20` s | rad |
//! | `tables.testT.reference_noise_norm2` | `‖β_INS − β‖₂` over the same samples (score of an error-free estimate) | rad |
//! | `seeds[k].seed`, `seeds[k].testT.observerN.*` | the same per sensor seed | |
//! | `tables.testT.observerN.norm_inf_t`, `.norm_inf_vx` | time and true speed of the sample setting `norm_inf` | s, m/s |
//! | `seeds_summary.testT.observer1_wins_norm2` / `_norm_inf` / `_norm_inf_true`, `.seeds` | seeds where Observer 1 is lower / seeds run | count |
//! | `book.testT.observerN.norm2`, `.norm_inf` | the book's Tables 2.1/2.2 (experimental, not reproducible) | rad |
//! | `primary_seed` | seed of the tables | – |
//! | `primary_variant` | title of the variant of the top-level keys | – |
//! | `variants.<key>.*` | every key above for the variant `<key>` (`rp_random_factor`, `planar_wheel_speeds`, `planar_random_factor`) | |
//!
//! (`T` ∈ {1, 2}, `N` ∈ {1, 2}.)
//!
//! # How tight the certificates are, in summary.json
//!
//! Beside the keys above, `design.observerN` (and `variants.<key>.design.observerN`) carries:
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `design.observerN.gamma_over_true_peak` | `γ*` over the true worst case of the frozen error systems (docs/theory/ch2.md#tightness) | – |
//! | `design.observerN.tightness` | `{certified, true_peak, ratio, how}`: the sweep (speeds × `k` corners, exact H∞, bounded-real LMI at the worst) | – |

pub mod design;
pub mod estimate;
pub mod scenario;

mod figures;
mod observers;
mod summary;
mod tables;
mod tightness;
mod trials;
mod variant;

use lpvev_lpv::synthesis::sliding_mode_observer::Switching;
use lpvev_vehicle::sensors::SensorConfig;
use lpvev_vehicle::VehicleParams;

use crate::{AppError, ChapterOutput, RunOptions};
use scenario::{Test, TestConfig, VxSource};

/// `(‖e_β‖₂, ‖e_β‖∞)` of one observer in one test.
pub type Norms = (f64, f64);

/// Tables 2.1 and 2.2 of the book: (test, observer 2 norms, observer 1 norms).
/// Table 2.1's printed 21.94 % does not follow from its rows (20.23 %,
/// docs/theory/ch2.md#egv).
pub const BOOK_TABLES: [(Test, Norms, Norms); 2] = [
    (Test::One, (0.7673, 0.0742), (0.6121, 0.0642)),
    (Test::Two, (0.6533, 0.0456), (0.5295, 0.0418)),
];

/// Everything the chapter run uses, with the defaults of the module doc.
#[derive(Clone, Debug, PartialEq)]
pub struct Ch2Config {
    /// Design settings shared by both observers.
    pub design: design::DesignConfig,
    /// Test settings.
    pub tests: TestConfig,
    /// Switching terms of the online observer (dead zone 0.01 rad/s).
    pub switching: Switching,
    /// Sensor seeds (the first gives the tables).
    pub seeds: Vec<u64>,
    /// Error sampling period `[s]` (0.1).
    pub sample_period: f64,
    /// Sensor settings apart from the seed (RT3003-class INS).
    pub sensors: SensorConfig,
    /// The simulated vehicle.
    pub vehicle: VehicleParams,
    /// Replace `design.model` by the values the chapter-3 identification
    /// finds on a simulated log of `vehicle` ([`crate::ch3::egv::identify_egv`]),
    /// as the book designs on its identified model (default `true`).
    pub identified_model: bool,
}

impl Ch2Config {
    /// The defaults: the roll/pitch EGV (`egv_ch2_rp`) with the wheel-speed
    /// `v̂x` of the book's car; `quick` runs 2 seeds instead of 5.
    pub fn new(quick: bool) -> Self {
        Self::on(
            lpvev_vehicle::presets::egv_ch2_rp(),
            VxSource::WheelSpeeds,
            quick,
        )
    }

    /// The defaults on the vehicle `vehicle` with the speed source `vx`.
    pub fn on(vehicle: VehicleParams, vx: VxSource, quick: bool) -> Self {
        let mut sensors = SensorConfig::default()
            .with_wheel_speed_errors(crate::ch3::egv::tyre_vertical_stiffness(&vehicle));
        sensors.gps.rate_hz = 100.0;
        sensors.gps.latency = 0.004;
        sensors.gps.sigma_v = 0.014;
        Ch2Config {
            design: design::DesignConfig::for_vehicle(&vehicle),
            tests: TestConfig {
                vx_source: vx,
                ..TestConfig::default()
            },
            switching: Switching::DeadZone { eps_y: 0.01 },
            seeds: if quick {
                vec![1, 2]
            } else {
                vec![1, 2, 3, 4, 5]
            },
            sample_period: 0.1,
            sensors,
            vehicle,
            identified_model: true,
        }
    }
}

/// One configuration of the chapter run: its key (the prefix of its checks
/// and its `variants` entry in `summary.json`; empty for the primary), a
/// title, and the settings.
pub struct Variant {
    /// `""` for the primary variant, else e.g. `rp_random_factor`.
    pub key: &'static str,
    /// Section title in the report.
    pub title: &'static str,
    /// The settings.
    pub cfg: Ch2Config,
}

/// The variants of the chapter run: the roll/pitch plant with the
/// wheel-speed `v̂x` (primary) and the random-factor `v̂x`, then the planar
/// plant with both.
pub fn variants(quick: bool) -> Vec<Variant> {
    use lpvev_vehicle::presets::{egv_ch2, egv_ch2_rp};
    vec![
        Variant {
            key: "",
            title: "Roll/pitch plant (egv_ch2_rp), wheel-speed v̂x",
            cfg: Ch2Config::on(egv_ch2_rp(), VxSource::WheelSpeeds, quick),
        },
        Variant {
            key: "rp_random_factor",
            title: "Roll/pitch plant (egv_ch2_rp), random-factor v̂x",
            cfg: Ch2Config::on(egv_ch2_rp(), VxSource::RandomFactor, quick),
        },
        Variant {
            key: "planar_wheel_speeds",
            title: "Planar plant (egv_ch2), wheel-speed v̂x",
            cfg: Ch2Config::on(egv_ch2(), VxSource::WheelSpeeds, quick),
        },
        Variant {
            key: "planar_random_factor",
            title: "Planar plant (egv_ch2), random-factor v̂x",
            cfg: Ch2Config::on(egv_ch2(), VxSource::RandomFactor, quick),
        },
    ]
}

/// Runs the chapter on every variant of [`variants`].
pub fn run(opts: &RunOptions) -> Result<ChapterOutput, AppError> {
    variant::run_variants(&variants(opts.quick))
}

/// Runs the chapter with explicit settings: identify and design, simulate,
/// tabulate, plot (see the module documentation).
pub fn run_with(cfg: &Ch2Config) -> Result<ChapterOutput, AppError> {
    if cfg.seeds.is_empty() {
        return Err(AppError::Other("no seeds".into()));
    }
    let observers = observers::design_observers(cfg)?;
    run_designed(cfg, &observers, &mut trials::Records::new(), true)
}

/// [`run_with`] on designed observers, reusing the records of `records`;
/// `figures` adds the CSV traces and figures.
fn run_designed(
    cfg: &Ch2Config,
    observers: &observers::Observers,
    records: &mut trials::Records,
    figures: bool,
) -> Result<ChapterOutput, AppError> {
    let mut out = ChapterOutput::new(
        "ch2",
        "Sliding-mode H∞ sideslip observer with uncertain scheduling measurements (Tables 2.1, 2.2)",
    );
    if cfg.seeds.is_empty() {
        return Err(AppError::Other("no seeds".into()));
    }
    observers.check(&mut out);
    let mut md = observers.markdown(cfg);

    let mut trials = Vec::new();
    for test in [Test::One, Test::Two] {
        trials.push(trials::run_seeds(cfg, &observers.designs, test, records)?);
    }

    for trial in &trials {
        md.push_str(&tables::test_table(&mut out, cfg, trial));
        if figures {
            figures::plot_test(&mut out, cfg, trial.test, &trial.primary)?;
        }
    }
    let seeds_json = summary::seeds_json(cfg, &trials);
    md.push_str(&tables::seeds_markdown(&seeds_json));
    md.push_str(&tables::seed_comparison(&mut out, cfg, &trials));
    let model_summary = summary::design_model_json(
        &observers.design_cfg.model,
        &design::design_model(&cfg.vehicle),
    );
    md.push_str(&tables::design_model_markdown(
        &model_summary,
        observers.identified,
        &cfg.vehicle.name,
    ));
    if observers.identified {
        tables::check_design_model(&mut out, &observers.design_cfg.model);
    }
    out.summary = summary::summary(cfg, observers, &trials, seeds_json, model_summary);

    let mut text = format!("# Chapter 2 — {}\n\n", out.title);
    text.push_str(&md);
    text.push_str(&out.markdown);
    out.markdown = text;
    Ok(out)
}
