//! Chapter 2: sliding-mode H∞ sideslip observer with uncertain scheduling
//! measurements — Observer 1 (`kᵢ ∈ [0.9, 1.1]`) vs Observer 2 (`kᵢ = 1`)
//! on two tests, Tables 2.1 and 2.2 (spec ch. 2 §5.7, §7.7).
//!
//! 1. **Design** ([`design`]): Theorem 2.4 / Corollary 2.1
//!    (`lpvev_lpv::synthesis::sliding_mode_observer`) on the EGV model
//!    (2.35) with the values `c_f, c_r, I_z` that the chapter-3
//!    identification ([`crate::egv::identify_egv`], cost (3.3)) finds on a
//!    simulated log of the test vehicle — the book designs its chapter-2
//!    observers on the values identified in chapter 3 — and `m, l_f, l_r`
//!    of the preset; `vx ∈ [1, 10]` m/s, `C = [0 1]`, `D = 1`, `G = [1 0]`,
//!    `δ₁ = μ m g l_s/2`; both observers with the same options (λ grid +
//!    Nelder–Mead, `ψ₄ = 1`, `ψ₃ ≥ 10⁻³`, no decay-rate constraint), so
//!    the only difference is the `kᵢ` range.  Both certificates (LMI
//!    margins; frozen error systems on a 101-speed grid × every `k` corner)
//!    must hold.  The design model is compared with the simulator's
//!    linear-regime values ([`crate::egv::linear_model`]).
//! 2. **Tests** ([`scenario`]): the nonlinear two-track EGV (`egv_ch2`
//!    preset, understeer: `A₂₁ ≈ 6.1 s⁻²`) on test 1 (from rest,
//!    road-wheel steering up to 16°) and test 2 (non-zero initial state,
//!    observers from zero), with `v̂x` through the simulator's uniform
//!    factor `U[0.95, 1.05]` (0.1 s hold).  The reference sideslip is the
//!    INS ratio `v_y/v_x` as in the book, with the book's RT3003-class INS
//!    (100 Hz, 4 ms latency, 0.014 m/s velocity noise, `[ASSUMPTION]` from
//!    its datasheet's 0.05 km/h RMS).
//! 3. **Observers** ([`estimate`]): (2.8) with the discontinuous terms
//!    (2.16) and the dead zone of Remark 2.3 (`ε_y = 0.01` rad/s ≈ 3σ of
//!    the gyro), 1 kHz.  Test 1 starts from the measured initial state,
//!    test 2 from zero.
//! 4. **Metrics**: `e_β = β_meas − β̂` sampled every 0.1 s from `t = 0.1`
//!    s (the sample at `t = 0` is the initial guess, identical for both
//!    observers by construction); `‖e_β‖₂ = √Σ e²` (no `Δt`, spec §5.7
//!    inference; the `√Δt` version and the norms against the simulator's
//!    true sideslip are reported too) and `‖e_β‖∞`; relative improvement
//!    `100 (J₂ − J₁)/J₂`.  Several sensor seeds (noise and the speed
//!    factor) are run (2 in quick mode, 5 in full mode); the tables show
//!    the first.  The checks require Observer 1 to be lower on both norms,
//!    in both tests, on every seed.
//!
//! # Finding: on a model consistent with the vehicle, Observer 1 does not beat Observer 2
//!
//! The issue's comparative claim holds only in part, and the chapter's
//! checks report it as failing (never weakened).  Full run, 5 seeds,
//! identified model (`c_f` +1.26 %, `c_r` +3.10 %, `I_z` +4.22 % from the
//! simulator's linear regime):
//!
//! | test | `‖e_β‖₂` Obs. 1 / Obs. 2 | wins | `‖e_β‖∞` Obs. 1 / Obs. 2 | wins |
//! |---|---|---|---|---|
//! | 1 | 0.230–0.253 / 0.298–0.318 | 5 of 5 | 0.038–0.065 / 0.061–0.072 | 4 of 5 (seed 5: 0.0619 vs 0.0611) |
//! | 2 | 0.129–0.140 / 0.103–0.109 | 0 of 5 | 0.012–0.014 / 0.009–0.011 | 0 of 5 |
//!
//! Why (against the simulator's true sideslip, 0.1 s samples):
//!
//! * **Observer 2 is the consistent model itself.**  With `kᵢ = 1`
//!   Theorem 2.4 gives `L ≈ 0` (`γ* ≈ 10⁻⁴`, spec §5.6 item 4) and a `P`
//!   whose switching direction `P⁻¹Cᵀ` is almost pure yaw rate (β/r
//!   ratio 0.024 with the preset's linear-regime values).  The linear
//!   model with the identified values reproduces the simulator's sideslip
//!   within 0.3–0.7 mrad RMS in every 20 s window after the start (seed 1;
//!   tyres in their linear range, `|a_y| ≤ 4` m/s²), so Observer 2 sits at
//!   the noise floor of the INS reference (`reference_noise_norm2` =
//!   0.1049 in test 2, seed 1, against Observer 2's 0.103–0.109).
//! * **Observer 1 feeds gyro noise into β̂.**  Its gain is
//!   `L(5 m/s) ≈ [3.1, 5.5]ᵀ`, and its switching direction has β/r ratio
//!   0.51 (preset values): whatever the injection removes from the
//!   yaw-rate residual beyond `ε_y`, noise included, moves β̂ by half as
//!   much.  For `t ≥ 20` s its RMS error is 1.7–2.2 mrad on the 5 seeds of
//!   both tests, Observer 2's 0.5–0.6 mrad (`rms_true_settled`).
//! * **The yaw rate carries little sideslip information**: `A₂₁ ≈ 6.1 s⁻²`
//!   against `|A₂₂| = (l_f²c_f + l_r²c_r)/(I_z v_x) ≈ 152/v_x s⁻¹`, so a 1
//!   mrad β error leaves ≈ 0.2 mrad/s of steady yaw-rate error at 5 m/s,
//!   against ≈ 4.5 mrad/s of gyro noise; feedback cannot improve on an
//!   accurate model.
//! * **Test 1's wins come from the start from rest.**  In its first 20 s
//!   (speed below the design's 1 m/s for ≈ 3 s, model clamped) Observer 1
//!   has 10.8 mrad RMS against Observer 2's 18.1 mrad (seed 1); this
//!   window decides the 2-norm, and the ∞-norm is set there too (`t∞`
//!   2.3–3.1 s, `v_x` 0.44–0.72 m/s, where the INS reference noise
//!   `σ_v/v_x` is ≈ 0.02 rad — hence the lost seed 5).
//! * **The speed-measurement error, the reason for Observer 1, barely
//!   matters here**: with the factor held for 5 s instead of 0.1 s,
//!   Observer 2's true ∞-error in test 2 stays at ≈ 2 mrad (see below).
//!
//! The online dead zone stops the injection on the boundary `‖e_y‖ = ε_y`
//! (continuous-time semantics, `online` module); the first version snapped
//! `e_y` to 0 at every exit, a 5 mrad jump of Observer 1's β̂ each time
//! (test 2 `‖e_β‖₂` 0.159–0.178 then, 0.129–0.140 now).
//!
//! Levers tried, all with identical settings for both observers (preset
//! linear-regime model; test 2 `‖e_β‖₂` Observer 1 vs Observer 2 on seed
//! 1, wins over the seeds run): defaults 0.1395 vs 0.1087 (0 of 5);
//! switching off 0.1135 vs 0.1086 (0 of 5) — the limit of a large dead
//! zone, so no `ε_y` wins the 2-norm; dead zone `ε_y = 0.02` 0.1144 vs
//! 0.1087 (2-norm 0 of 5, ∞-norm 3 of 5); boundary layer `ε_y = 0.01`
//! 0.1958 vs 0.1087 (0 of 5); a common decay rate `α_d = 5` s⁻¹ 0.1600 vs
//! 0.1074 (0 of 5; Observer 2 keeps `L ≈ 0` because every vertex is faster
//! than 5 s⁻¹; `α_d` = 1, 2, 3 gave 0 of 5 as well); the speed factor held
//! 5 s 0.1357 vs 0.1086 (0 of 3; Observer 2's true ∞-error 1.8–2.5 mrad);
//! driver limit `a_y,max = 8` m/s² 0.1564 vs 0.1133 (0 of 3); the
//! identified instead of the preset model 0.1400 vs 0.1079.  With the
//! earlier snapping dead zone, an unknown direct yaw moment `M_z` = ±200 /
//! ±500 N·m from a left/right motor-torque difference alternating every 10
//! s (the design's `ω`) gave 0.270 / 0.564 vs 0.109 / 0.114: Observer 2's
//! yaw-only injection rejects it.  The book's improvement came from the
//! mismatch between its model and a real car; this simulator with a
//! consistent model has too little of it.
//!
//! A further study, with the current dead zone and the identified model, of
//! model mismatch a real test car has. Both observers were designed and run
//! under identical conditions every time. The numbers are test 2's
//! `‖e_β‖₂`, Observer 1 / Observer 2, seed 1 unless stated (without any
//! mismatch: 0.140 / 0.108). In all of these runs Observer 1 still won test 1
//! on both seeds of quick mode.
//!
//! * An unknown direct yaw moment from a left/right motor-torque imbalance of
//!   ±5 / ±15 N·m per wheel (≈ ±47 / ±142 N·m of `M_z`, i.e. 3–10 % of the
//!   150 N·m motor rating), with the sign alternating every 10 s, gave test 2
//!   0.145 / 0.108 and 0.182 / 0.108. Observer 2's yaw-only switching
//!   rejects it, while Observer 1's injection moves β̂.
//! * A δ encoder scaling error (measured / actual 0.95 and 1.05) gave test 2
//!   0.188 / 0.122 and 0.183 / 0.128.
//! * Steering compliance, with the road-wheel angle `κ a_y` below the
//!   measured one and `κ = 0.004` rad/(m/s²) (≈ 2.2°/g), gave test 2
//!   0.255 / 0.152.
//! * A process-disturbance channel `W = diag(w_β, w_r)` in `ν`, used for
//!   both designs, was tried in an experimental version of the Theorem 2.4
//!   LMI and its frozen certificate (not kept). With `w_β` = 3, Observer 2's gain stays small (`L(5
//!   m/s)` = [−0.02, 0.16]); `w_β` = 0.1 and 1 change the norms by less
//!   than 1 %. `w_β = w_r = 10` gives `L(5 m/s)` [7.7, 11.8] / [1.6, 5.5] and test 2
//!   0.149 / 0.117. `w_r = 30` gives [5.2, 27.7] / [0.6, 23.0] and test 2
//!   0.116 / 0.109. `w_r = 100` gives 0.109 / 0.108. Observer 1's gain always
//!   stays the larger one.
//! * With `w_r = 30`, adding the mismatches above: the yaw moment (±15 N·m)
//!   and the encoder scaling (0.95) still lose test 2's 2-norm. Compliance
//!   `κ = 0.004` wins every check in quick mode (test 2, seeds 1 and 2:
//!   0.124 / 0.131 and 0.120 / 0.129, ∞-norms 0.0111 / 0.0119 and 0.0099 /
//!   0.0105). It is not robust, though:
//!   * The full run (5 seeds) loses the ∞-norm on seed 5 in test 1
//!     (0.0593 vs 0.0582) and on seeds 4 and 5 in test 2 (0.0101 vs 0.0100,
//!     0.0109 vs 0.0108).
//!   * `κ = 0.002` loses the 2-norm in test 2 on 4 of 5 seeds.
//!   * The compliance was also missing from the identification log, so the
//!     design model does not see it. On a real car the identification would
//!     absorb most of it into `c_f`.
//!
//!   That setup is therefore not used as the test configuration.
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
//! | `design_model.design`, `.simulator` | `m`, `iz`, `lf`, `lr`, `cf`, `cr`, `a21` of the design model (identified) and of the simulator's linear regime | kg, kg·m², m, N/rad, s⁻² |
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
//!
//! (`T` ∈ {1, 2}, `N` ∈ {1, 2}.)

pub mod design;
pub mod estimate;
pub mod scenario;

use serde_json::{json, Value};

use lpvev_lpv::synthesis::sliding_mode_observer::{SlidingModeDesign, Switching};
use lpvev_vehicle::sensors::SensorConfig;
use lpvev_vehicle::VehicleParams;

use crate::metrics::improvement_percent;
use crate::plot::{Figure, Panel, Series};
use crate::{AppError, ChapterOutput, RunOptions};
use estimate::{ErrorNorms, Estimates};
use scenario::{Sample, Test, TestConfig};

/// `(‖e_β‖₂, ‖e_β‖∞)` of one observer in one test.
pub type Norms = (f64, f64);

/// Tables 2.1 and 2.2 of the book: (test, observer 2 norms, observer 1 norms).
/// Table 2.1's printed 21.94 % does not follow from its rows (20.23 %,
/// spec FIX 26).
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
    /// finds on a simulated log of `vehicle` ([`crate::egv::identify_egv`]),
    /// as the book designs on its identified model (default `true`).
    pub identified_model: bool,
}

impl Ch2Config {
    /// The defaults; `quick` runs 2 seeds instead of 5.
    pub fn new(quick: bool) -> Self {
        let mut sensors = SensorConfig::default();
        sensors.gps.rate_hz = 100.0;
        sensors.gps.latency = 0.004;
        sensors.gps.sigma_v = 0.014;
        let vehicle = lpvev_vehicle::presets::egv_ch2();
        Ch2Config {
            design: design::DesignConfig::for_vehicle(&vehicle),
            tests: TestConfig::default(),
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

/// One test run of both observers.
struct TestRun {
    record: Vec<Sample>,
    est: [Estimates; 2],
    norms: [ErrorNorms; 2],
}

fn run_test(
    cfg: &Ch2Config,
    d: &[SlidingModeDesign; 2],
    test: Test,
    seed: u64,
) -> Result<TestRun, AppError> {
    let sensors = SensorConfig {
        seed,
        ..cfg.sensors.clone()
    };
    let record = scenario::simulate_with(test, &cfg.tests, &cfg.vehicle, sensors)?;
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

fn norms_json(n: &ErrorNorms) -> Value {
    serde_json::to_value(n).unwrap_or(Value::Null)
}

fn table_json(n: &[ErrorNorms; 2]) -> Value {
    json!({
        "observer1": norms_json(&n[0]),
        "observer2": norms_json(&n[1]),
        "improvement_percent": {
            "norm2": improvement_percent(n[1].norm2, n[0].norm2),
            "norm_inf": improvement_percent(n[1].norm_inf, n[0].norm_inf),
        }
    })
}

fn design_json(d: &SlidingModeDesign) -> Value {
    let map = d.problem.sys.map();
    let gain = map
        .weights(&[5.0])
        .ok()
        .and_then(|a| d.gain(&a).ok())
        .map(|l| vec![l[(0, 0)], l[(1, 0)]]);
    json!({
        "gamma": d.gamma,
        "lambda": d.lambda,
        "lmi_margin": d.lmi_margin(),
        "grid_worst_hinf": d.grid.worst_hinf,
        "grid_worst_abscissa": d.grid.worst_abscissa,
        "k_corners": d.k_corners,
        "psi": d.psi,
        "psi5": d.psi5,
        "gain_at_5mps": gain,
        "lambda_trials": d.lambda_trials,
    })
}

/// Runs the chapter with the defaults of [`Ch2Config::new`].
pub fn run(opts: &RunOptions) -> Result<ChapterOutput, AppError> {
    run_with(&Ch2Config::new(opts.quick))
}

/// Runs the chapter with explicit settings.
pub fn run_with(cfg: &Ch2Config) -> Result<ChapterOutput, AppError> {
    let mut out = ChapterOutput::new(
        "ch2",
        "Sliding-mode H∞ sideslip observer with uncertain scheduling measurements (Tables 2.1, 2.2)",
    );
    let primary = *cfg
        .seeds
        .first()
        .ok_or_else(|| AppError::Other("no seeds".into()))?;
    let identification = if cfg.identified_model {
        Some(crate::egv::identify_egv(&cfg.vehicle)?)
    } else {
        None
    };
    let design_cfg = match &identification {
        Some(id) => design::DesignConfig {
            model: id.model(&cfg.vehicle),
            ..cfg.design.clone()
        },
        None => cfg.design.clone(),
    };
    let (o1, o2) = design::design_both(&design_cfg)?;
    for (name, d) in [("observer1", &o1), ("observer2", &o2)] {
        out.check(
            format!("{name}_certificate"),
            d.lmi_margin() > 0.0 && d.lmi.holds() && d.grid.holds(),
            format!(
                "γ* = {:.4}, λ = {:.3e}, LMI margin {:.2e}, {} frozen error systems over {} k-corners, worst H∞ {:.4} ≤ γ*",
                d.gamma,
                d.lambda,
                d.lmi_margin(),
                d.grid.points.len(),
                d.k_corners,
                d.grid.worst_hinf
            ),
        );
    }
    let designs = [o1, o2];

    let mut seeds_json = Vec::new();
    // Seeds where Observer 1 is lower: [test][2-norm, ∞-norm, ∞-norm vs truth].
    let mut wins = [[0usize; 3]; 2];
    let mut losses: Vec<String> = Vec::new();
    let mut tables = serde_json::Map::new();
    // ‖β_INS − β‖₂ of the primary seed per test.
    let mut ref_noise = [0.0f64; 2];
    // RMS true error after the start, [test][observer], primary seed.
    let mut settled = [[0.0f64; 2]; 2];
    let mut md = String::new();
    md.push_str(
        "## Designs (Theorem 2.4, Corollary 2.1)\n\n| observer | k range | γ* | λ | ψ₁ | ψ₂ | ψ₃ | LMI margin | frozen systems (k corners) | worst frozen H∞ |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for (name, k, d) in [
        (
            "Observer 1",
            format!("[{}, {}]", cfg.design.k_range.0, cfg.design.k_range.1),
            &designs[0],
        ),
        ("Observer 2", "1".to_string(), &designs[1]),
    ] {
        md.push_str(&format!(
            "| {name} | {k} | {:.4} | {:.3e} | {:.3e} | {:.3e} | {:.3e} | {:.2e} | {} ({}) | {:.4} |\n",
            d.gamma,
            d.lambda,
            d.psi[0],
            d.psi[1],
            d.psi[2],
            d.lmi_margin(),
            d.grid.points.len(),
            d.k_corners,
            d.grid.worst_hinf
        ));
    }
    md.push_str("\nObserver 2 is designed with exact weights; the only channel to the sideslip error is then the noise through `−L D v`, so minimising γ drives its output-injection gain to (numerically) zero — it estimates the sideslip with the model and the switching terms only (spec §5.6 item 4).\n");

    for (ti, test) in [Test::One, Test::Two].into_iter().enumerate() {
        let mut per_seed = Vec::new();
        for &seed in &cfg.seeds {
            let run = run_test(cfg, &designs, test, seed)?;
            for (m, (a, b)) in [
                (run.norms[0].norm2, run.norms[1].norm2),
                (run.norms[0].norm_inf, run.norms[1].norm_inf),
                (run.norms[0].norm_inf_true, run.norms[1].norm_inf_true),
            ]
            .into_iter()
            .enumerate()
            {
                if a < b {
                    wins[ti][m] += 1;
                }
            }
            let n = &run.norms;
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
            per_seed.push((seed, table_json(&run.norms)));
            if seed == primary {
                ref_noise[ti] = reference_noise(&run.record, cfg.sample_period);
                settled[ti] = [run.norms[0].rms_true_settled, run.norms[1].rms_true_settled];
                report_test(&mut out, &mut md, cfg, test, &run)?;
                let mut t = table_json(&run.norms);
                t["reference_noise_norm2"] = json!(ref_noise[ti]);
                tables.insert(test.key().into(), t);
            }
        }
        for (seed, t) in per_seed {
            if seeds_json.len() <= cfg.seeds.iter().position(|&s| s == seed).unwrap_or(0) {
                seeds_json.push(json!({ "seed": seed }));
            }
            if let Some(entry) = seeds_json.iter_mut().find(|e| e["seed"] == json!(seed)) {
                entry[test.key()] = t;
            }
        }
    }

    // Several seeds.
    md.push_str("\n## All sensor seeds\n\nThe seed sets the gyro and INS noise and the speed factor; steering and speed are the same.  `t∞`, `v∞`: time and true speed of the sample that sets Observer 1's ∞-norm.\n\n| seed | test | ‖e_β‖₂ Obs. 2 | ‖e_β‖₂ Obs. 1 | impr. (%) | ‖e_β‖∞ Obs. 2 | ‖e_β‖∞ Obs. 1 | impr. (%) | t∞ [s] | v∞ [m/s] | ‖β − β̂‖∞ Obs. 2 | ‖β − β̂‖∞ Obs. 1 | RMS(β − β̂), t ≥ 20 s, Obs. 2 [mrad] | same, Obs. 1 [mrad] |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for s in &seeds_json {
        for test in [Test::One, Test::Two] {
            let t = &s[test.key()];
            let g = |o: &str, k: &str| t[o][k].as_f64().unwrap_or(f64::NAN);
            md.push_str(&format!(
                "| {} | {} | {:.4} | {:.4} | {:.2} | {:.4} | {:.4} | {:.2} | {:.1} | {:.2} | {:.4} | {:.4} | {:.2} | {:.2} |\n",
                s["seed"],
                test.key(),
                g("observer2", "norm2"),
                g("observer1", "norm2"),
                t["improvement_percent"]["norm2"].as_f64().unwrap_or(f64::NAN),
                g("observer2", "norm_inf"),
                g("observer1", "norm_inf"),
                t["improvement_percent"]["norm_inf"].as_f64().unwrap_or(f64::NAN),
                g("observer1", "norm_inf_t"),
                g("observer1", "norm_inf_vx"),
                g("observer2", "norm_inf_true"),
                g("observer1", "norm_inf_true"),
                1e3 * g("observer2", "rms_true_settled"),
                1e3 * g("observer1", "rms_true_settled"),
            ));
        }
    }
    let nseeds = cfg.seeds.len();
    for (ti, test) in [Test::One, Test::Two].into_iter().enumerate() {
        for (m, metric) in [(0, "norm2"), (1, "norm_inf")] {
            out.check(
                format!(
                    "observer1_beats_observer2_{}_{metric}_every_seed",
                    test.key()
                ),
                wins[ti][m] == nseeds,
                format!("Observer 1 lower on {} of {nseeds} seeds", wins[ti][m]),
            );
        }
        md.push_str(&format!(
            "- {}: Observer 1 has the lower ‖e_β‖₂ on {} of {nseeds} seeds, the lower ‖e_β‖∞ (against the INS reference) on {} and the lower ∞-norm against the true sideslip on {}.\n",
            test.key(),
            wins[ti][0],
            wins[ti][1],
            wins[ti][2]
        ));
    }
    if losses.is_empty() {
        md.push_str("- Observer 1 has the lower ∞-norm on every seed, against the INS reference and the true sideslip.\n");
    } else {
        md.push_str("- Where Observer 1 does not have the lower ∞-norm:\n");
        for l in &losses {
            md.push_str(&format!("  - {l}.\n"));
        }
    }
    md.push_str(&format!(
        "- After test 1's start from rest (t ≥ 20 s), against the true sideslip, first seed: RMS error Observer 1 {:.2} / Observer 2 {:.2} mrad (test 1), {:.2} / {:.2} mrad (test 2). Observer 2 (L ≈ 0) is the design model itself, which reproduces the simulator's sideslip closely; Observer 1's output injection carries the gyro noise into β̂. Its advantage in test 1 comes from the first seconds below the design's 1 m/s (module documentation, \"Finding\").\n",
        1e3 * settled[0][0], 1e3 * settled[0][1], 1e3 * settled[1][0], 1e3 * settled[1][1]
    ));
    md.push_str(&format!(
        "- Noise floor of the reference: ‖β_INS − β‖₂ over the same samples is {:.4} (test 1) and {:.4} (test 2) rad on the first seed — an observer with no error at all would score this.\n",
        ref_noise[0], ref_noise[1]
    ));

    let model_summary = design_model_json(&design_cfg.model, &design::design_model(&cfg.vehicle));
    md.push_str(&design_model_markdown(
        &model_summary,
        identification.is_some(),
    ));
    if identification.is_some() {
        let worst = ["cf", "cr", "iz"]
            .iter()
            .map(|k| {
                model_summary["error_pct"][k]
                    .as_f64()
                    .unwrap_or(f64::INFINITY)
                    .abs()
            })
            .fold(0.0, f64::max);
        out.check(
            "design_model_identified_within_5_percent",
            worst < 5.0,
            format!(
                "chapter-3 identification on a simulated log: largest error {worst:.2} % against the simulator's linear-regime c_f, c_r, I_z"
            ),
        );
    }

    let book: serde_json::Map<String, Value> = BOOK_TABLES
        .iter()
        .map(|(t, o2, o1)| {
            (
                t.key().to_string(),
                json!({
                    "observer1": {"norm2": o1.0, "norm_inf": o1.1},
                    "observer2": {"norm2": o2.0, "norm_inf": o2.1},
                }),
            )
        })
        .collect();
    out.summary = json!({
        "primary_seed": primary,
        "design": {
            "observer1": design_json(&designs[0]),
            "observer2": design_json(&designs[1]),
        },
        "tables": Value::Object(tables),
        "seeds": seeds_json,
        "seeds_summary": {
            "test1": {"observer1_wins_norm2": wins[0][0], "observer1_wins_norm_inf": wins[0][1], "observer1_wins_norm_inf_true": wins[0][2], "seeds": nseeds},
            "test2": {"observer1_wins_norm2": wins[1][0], "observer1_wins_norm_inf": wins[1][1], "observer1_wins_norm_inf_true": wins[1][2], "seeds": nseeds},
        },
        "book": Value::Object(book),
        "design_model": model_summary,
    });
    let mut text = format!("# Chapter 2 — {}\n\n", out.title);
    text.push_str(&md);
    text.push_str("\n## Checks\n\n");
    text.push_str(&out.checks_markdown());
    text.push_str(&out.markdown);
    out.markdown = text;
    Ok(out)
}

fn model_json(m: &lpvev_lpv::model::BicycleParams) -> Value {
    json!({
        "m": m.m, "iz": m.iz, "lf": m.lf, "lr": m.lr, "cf": m.cf, "cr": m.cr,
        "a21": (m.lr * m.cr - m.lf * m.cf) / m.iz,
    })
}

/// The design model and the simulator's linear-regime model, with the
/// design model's relative errors.
fn design_model_json(
    design: &lpvev_lpv::model::BicycleParams,
    sim: &lpvev_lpv::model::BicycleParams,
) -> Value {
    let pct = |a: f64, b: f64| 100.0 * (a - b) / b;
    json!({
        "design": model_json(design),
        "simulator": model_json(sim),
        "error_pct": {
            "cf": pct(design.cf, sim.cf),
            "cr": pct(design.cr, sim.cr),
            "iz": pct(design.iz, sim.iz),
        },
    })
}

fn design_model_markdown(m: &Value, identified: bool) -> String {
    let g = |w: &str, k: &str| m[w][k].as_f64().unwrap_or(f64::NAN);
    let mut s = format!(
        "\n## Design model\n\nBoth observers are designed on {}; the simulator's linear-regime values (twice the small-slip slope of its Magic Formula at the static axle load) are the reference.\n\n| parameter | design model | simulator (egv_ch2, linear regime) | error (%) |\n|---|---|---|---|\n",
        if identified {
            "the values the chapter-3 identification (cost (3.3)) finds on a simulated log, as the book designs on its identified model"
        } else {
            "the simulator's linear-regime values"
        }
    );
    for (k, label) in [
        ("m", "m [kg]"),
        ("iz", "I_z [kg·m²]"),
        ("lf", "l_f [m]"),
        ("lr", "l_r [m]"),
        ("cf", "C_f [N/rad]"),
        ("cr", "C_r [N/rad]"),
        ("a21", "A₂₁ = (l_r C_r − l_f C_f)/I_z [s⁻²]"),
    ] {
        let err = m["error_pct"][k]
            .as_f64()
            .map_or("—".to_string(), |e| format!("{e:+.2}"));
        s.push_str(&format!(
            "| {label} | {:.4} | {:.4} | {err} |\n",
            g("design", k),
            g("simulator", k)
        ));
    }
    s
}

/// The table, the checks, the CSV and the figures of one test (primary seed).
fn report_test(
    out: &mut ChapterOutput,
    md: &mut String,
    cfg: &Ch2Config,
    test: Test,
    run: &TestRun,
) -> Result<(), AppError> {
    let (num, book) = match test {
        Test::One => ("2.1", BOOK_TABLES[0]),
        Test::Two => ("2.2", BOOK_TABLES[1]),
    };
    let n = &run.norms;
    md.push_str(&format!(
        "\n## Table {num} — sideslip estimation error e_β in {} (seed {})\n\n| Method | 2 norm of e_β | ∞ norm of e_β |\n|---|---|---|\n| Observer 2 | {:.4} | {:.4} |\n| Observer 1 | {:.4} | {:.4} |\n| Relative improvement (%) | {:.2} | {:.2} |\n\nBook (measured data, not reproducible): Observer 2 {:.4} / {:.4}, Observer 1 {:.4} / {:.4}.  Against the simulator's true sideslip: Observer 2 {:.4} / {:.4}, Observer 1 {:.4} / {:.4}.\n",
        test.key(),
        cfg.seeds[0],
        n[1].norm2,
        n[1].norm_inf,
        n[0].norm2,
        n[0].norm_inf,
        improvement_percent(n[1].norm2, n[0].norm2),
        improvement_percent(n[1].norm_inf, n[0].norm_inf),
        book.1 .0,
        book.1 .1,
        book.2 .0,
        book.2 .1,
        n[1].norm2_true,
        n[1].norm_inf_true,
        n[0].norm2_true,
        n[0].norm_inf_true,
    ));
    for (metric, a, b) in [
        ("norm2", n[0].norm2, n[1].norm2),
        ("norm_inf", n[0].norm_inf, n[1].norm_inf),
    ] {
        out.check(
            format!("observer1_beats_observer2_{}_{metric}", test.key()),
            a < b,
            format!("Observer 1 {a:.4} < Observer 2 {b:.4}"),
        );
        md.push_str(&format!(
            "- Observer 1 {} Observer 2 on the {} of e_β in {} ({a:.4} vs {b:.4}).\n",
            if a < b { "beats" } else { "does NOT beat" },
            if metric == "norm2" {
                "2-norm"
            } else {
                "∞-norm"
            },
            test.key()
        ));
    }
    for (k, name) in [(0, "observer1"), (1, "observer2")] {
        let ratio = n[k].yaw_rms / n[k].yaw_meas_rms;
        out.check(
            format!("yaw_rate_tracks_measurement_{}_{name}", test.key()),
            ratio < 0.05,
            format!(
                "RMS(r_meas − r̂) = {:.4} rad/s = {:.2} % of RMS(r_meas)",
                n[k].yaw_rms,
                100.0 * ratio
            ),
        );
    }
    md.push_str(&format!(
        "- Both yaw-rate estimates track the measurement: RMS error {:.4} / {:.4} rad/s against an RMS yaw rate of {:.3} rad/s.\n",
        n[0].yaw_rms, n[1].yaw_rms, n[0].yaw_meas_rms
    ));

    // CSV at 100 Hz.
    let rec = &run.record;
    let idx: Vec<usize> = (0..rec.len()).step_by(10).collect();
    let col = |f: &dyn Fn(usize) -> f64| -> Vec<f64> { idx.iter().map(|&i| f(i)).collect() };
    let t = col(&|i| rec[i].t);
    let delta = col(&|i| rec[i].delta);
    let vx = col(&|i| rec[i].vx);
    let vxm = col(&|i| rec[i].vx_meas);
    let rm = col(&|i| rec[i].r_meas);
    let r1 = col(&|i| run.est[0].r[i]);
    let r2 = col(&|i| run.est[1].r[i]);
    let bm = col(&|i| rec[i].beta_meas);
    let bt = col(&|i| rec[i].beta);
    let b1 = col(&|i| run.est[0].beta[i]);
    let b2 = col(&|i| run.est[1].beta[i]);
    let e1: Vec<f64> = bm.iter().zip(&b1).map(|(m, b)| m - b).collect();
    let e2: Vec<f64> = bm.iter().zip(&b2).map(|(m, b)| m - b).collect();
    out.add_csv(
        format!("{}.csv", test.key()),
        &[
            ("t_s", &t),
            ("delta_rad", &delta),
            ("vx_true_mps", &vx),
            ("vx_meas_mps", &vxm),
            ("r_meas_radps", &rm),
            ("r_hat_obs1_radps", &r1),
            ("r_hat_obs2_radps", &r2),
            ("beta_meas_rad", &bm),
            ("beta_true_rad", &bt),
            ("beta_hat_obs1_rad", &b1),
            ("beta_hat_obs2_rad", &b2),
            ("e_beta_obs1_rad", &e1),
            ("e_beta_obs2_rad", &e2),
        ],
    )?;

    // Figures at 20 Hz.
    let pick = |v: &[f64]| -> Vec<(f64, f64)> {
        t.iter().zip(v).step_by(5).map(|(&a, &b)| (a, b)).collect()
    };
    let zoom = if test == Test::One {
        (40.0, 60.0)
    } else {
        (0.0, 10.0)
    };
    let zpick = |v: &[f64]| -> Vec<(f64, f64)> {
        t.iter()
            .zip(v)
            .filter(|(a, _)| **a >= zoom.0 && **a <= zoom.1)
            .map(|(&a, &b)| (a, b))
            .collect()
    };
    let title = format!("Chapter 2, {} (seed {})", test.key(), cfg.seeds[0]);
    let fig = Figure::new(format!("{title}: inputs"))
        .panel(
            Panel::new("t [s]", "δ [rad]")
                .title("front-wheel steering angle")
                .series(Series::line("δ (encoder)", pick(&delta))),
        )
        .panel(
            Panel::new("t [s]", "v_x [m/s]")
                .title("longitudinal speed")
                .series(Series::line("measured (uncertain factor)", pick(&vxm)).colour(0))
                .series(Series::dashed("actual", pick(&vx)).colour(3)),
        );
    out.add_figure(&format!("{}_inputs", test.key()), &fig)?;
    let fig = Figure::new(format!("{title}: yaw rate"))
        .panel(
            Panel::new("t [s]", "r [rad/s]")
                .title("yaw rate")
                .series(Series::line("measured", pick(&rm)).colour(0))
                .series(Series::dashed("Observer 1", pick(&r1)).colour(1))
                .series(Series::dashed("Observer 2", pick(&r2)).colour(2)),
        )
        .panel(
            Panel::new("t [s]", "r [rad/s]")
                .title(format!("zoom {}–{} s", zoom.0, zoom.1))
                .series(Series::line("measured", zpick(&rm)).colour(0))
                .series(Series::dashed("Observer 1", zpick(&r1)).colour(1))
                .series(Series::dashed("Observer 2", zpick(&r2)).colour(2)),
        );
    out.add_figure(&format!("{}_yaw_rate", test.key()), &fig)?;
    // The errors at the 0.1 s samples of the norms.
    let every = (cfg.sample_period / (t[1] - t[0])).round().max(1.0) as usize;
    let sampled = |e: &[f64]| -> Vec<(f64, f64)> {
        t.iter()
            .zip(e)
            .step_by(every)
            .skip(1)
            .map(|(&a, &b)| (a, b))
            .collect()
    };
    let et1: Vec<f64> = bt.iter().zip(&b1).map(|(m, b)| m - b).collect();
    let et2: Vec<f64> = bt.iter().zip(&b2).map(|(m, b)| m - b).collect();
    let true_peak = sampled(&et1)
        .iter()
        .chain(&sampled(&et2))
        .fold(1e-6, |m: f64, p| m.max(p.1.abs()));
    let fig = Figure::new(format!("{title}: sideslip angle"))
        .panel(
            Panel::new("t [s]", "β [rad]")
                .title("sideslip angle")
                .series(Series::line("measured (INS v_y/v_x)", pick(&bm)).colour(0))
                .series(Series::line("Observer 1", pick(&b1)).colour(1))
                .series(Series::line("Observer 2", pick(&b2)).colour(2)),
        )
        .panel(
            Panel::new("t [s]", "β [rad]")
                .title(format!("zoom {}–{} s", zoom.0, zoom.1))
                .series(Series::line("measured (INS v_y/v_x)", zpick(&bm)).colour(0))
                .series(Series::line("Observer 1", zpick(&b1)).colour(1))
                .series(Series::line("Observer 2", zpick(&b2)).colour(2))
                .series(Series::dashed("true (simulator)", zpick(&bt)).colour(3)),
        )
        .panel(
            Panel::new("t [s]", "e_β [rad]")
                .title("e_β = β_INS − β̂ at the 0.1 s samples of the norms")
                .series(Series::points("Observer 2", sampled(&e2)).colour(2))
                .series(Series::points("Observer 1", sampled(&e1)).colour(1)),
        )
        .panel(
            Panel::new("t [s]", "β − β̂ [rad]")
                .title("error against the simulator's true sideslip (0.1 s samples)")
                .y_range(-1.1 * true_peak, 1.1 * true_peak)
                .series(Series::line("Observer 1", sampled(&et1)).colour(1))
                .series(Series::line("Observer 2", sampled(&et2)).colour(2)),
        );
    out.add_figure(&format!("{}_sideslip", test.key()), &fig)?;
    Ok(())
}
