//! `sliding_mode_observer`: the two sliding-mode observers of sideslip of
//! chapter 2 (Thm 2.1 with the λ search), Observer 1 robust to the
//! tyre-weight errors `kᵢ ∈ [k_min, k_max]`; design model
//! `lpvev_apps::ch2::design::design_model` of `[vehicle]`, speed range
//! from `[scheduling]`.
//!
//! Its online block ([`online`], `lpvev_rt::sliding_mode`) is scheduled
//! by the chapter-2 uncertain speed measurement `v̂x` (the simulator's
//! `vx_factor_mps`); `simulate` ([`simulate`]), `replay` (the shared loop
//! of [`crate::recipe::log_replay`]) and `export` ([`export`]) run it, and
//! it can be the `--observer` of an observer-based state feedback.

pub mod export;
mod export_common;
pub mod export_two;
pub mod online;
pub mod simulate;
pub mod switching;

use std::path::Path;

use lpvev_apps::ch2;
use lpvev_lpv::analysis::BOUND_REL_TOL;
use lpvev_lpv::model::MeasurementSet;
use lpvev_lpv::synthesis::sliding_mode_observer::{
    egv_polytope_with, frozen_error_system_of, sliding_mode_observer, weight_error_corners_of,
    SmoProblem, TRUE_PEAK_SPEEDS,
};
use serde::{Deserialize, Serialize};

use super::design_file::{rows_of, AnyDesign, DetailedDesign};
use super::detailed::{
    assemble, bad_spec, detailed_methods, failed, refuse_period, speed_range, step, Certified,
};
use super::log_replay::{figure, replay_with, Limits};
use super::sample_rate::{fastest_pole, grid, worst, PoleRate};
use super::sideslip::LoopObserver;
use super::{
    detailed, DesignSpec, Exported, Recipe, RecipeOptions, RecipeSpec, ReplayInput, Replayed,
    Simulated, SimulationLimits,
};
use crate::error::CliError;
use crate::matrix::Rows;
use crate::recipe::kinematic::{BlendJson, Kinematic};
use crate::recipe::measurements::{measurement_set, outputs_of};
use crate::recipe::wrong_spec;
use crate::recipe::Settings;
use crate::spec::quantity::{positive, Dim, Quantity};
use crate::spec::scenario::Scenario;
use crate::spec::SpecError;
use online::OnlineSmo;

/// How the sliding-mode observer's discontinuous terms treat small
/// residuals online (Remark 2.3): `dead_zone` (`φ₁ = φ₂ = 0` while
/// `‖e_y‖ ≤ ε_y`, the book), `boundary_layer` (`e_yᵀe_y → max(e_yᵀe_y,
/// ε_y²)`, continuous) or `off` (no switching terms: the Luenberger part
/// alone, to see what the terms add): the runtime's one type, named in
/// specs and design files through the `switching` module.
pub use lpvev_rt::sliding_mode::SwitchingForm;

/// Default `ε_y` of the sliding-mode observer [rad/s].
pub const DEFAULT_EPS_Y: f64 = 0.01;

/// `[recipe]` of a `sliding_mode_observer` spec.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Lower end of the weight-error range `kᵢ` (0 < k_min ≤ 1); default 0.9.
    pub k_min: Option<f64>,
    /// Upper end of the weight-error range `kᵢ` (≥ 1); default 1.1.
    pub k_max: Option<f64>,
    /// Form of the discontinuous terms (2.16) online (Remark 2.3):
    /// `dead_zone` (the book, default), `boundary_layer` or `off`.
    #[serde(default, with = "switching::optional")]
    pub switching: Option<SwitchingForm>,
    /// Width `ε_y` of the dead zone / boundary layer on the yaw-rate
    /// residual (> 0), e.g. `"0.01 rad/s"` or `"0.5 deg/s"`; default
    /// 0.01 rad/s (as the chapter-2 study).
    pub eps_y: Option<Quantity>,
    /// The measured outputs, in order ([`crate::recipe::measurements`]):
    /// `["yaw_rate"]` (default) or `["yaw_rate", "lateral_acceleration"]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measurements: Option<Vec<String>>,
    /// One noise weight per measurement, in its unit (default
    /// [`YAW_RATE_NOISE`] for the yaw rate, [`crate::recipe::measurements::DEFAULT_AY_NOISE`] for the lateral acceleration).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_weights: Option<Vec<f64>>,
    /// The crossover `k` [rad/s] of the kinematic blend with the measured
    /// lateral acceleration ([`crate::recipe::kinematic`]); absent: no blend.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinematic_crossover: Option<f64>,
    /// The accelerometer's kinematic scale of the blend
    /// ([`crate::recipe::kinematic`]); absent: 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinematic_scale: Option<f64>,
    /// The crossover `ω` [1/s] of the online roll-gravity correction of
    /// the accelerometer from a roll-rate gyro
    /// ([`crate::recipe::kinematic`]); absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_crossover: Option<f64>,
    /// The roll gradient `K` [rad per m/s² of the reading] of that
    /// correction ([`crate::recipe::kinematic`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_gradient: Option<f64>,
    /// The crossover `ω` [1/s] of the GNSS anchor of the blend
    /// ([`crate::recipe::gnss`]); absent: no receiver.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gnss_crossover: Option<f64>,
    /// The receiver's timeout [s] ([`crate::recipe::gnss`]); absent: 1 s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gnss_timeout: Option<f64>,
}

/// The default noise weight of the yaw rate `[rad/s]`: 1, the chapter-2
/// model `y = r + v` (docs/theory/ch2.md#measurements).
pub const YAW_RATE_NOISE: f64 = 1.0;

impl Spec {
    /// The measurement set of `measurements` and `noise_weights`.
    pub fn measurement_set(&self) -> Result<MeasurementSet, SpecError> {
        measurement_set(
            self.measurements.as_deref(),
            self.noise_weights.as_deref(),
            YAW_RATE_NOISE,
        )
    }

    /// The kinematic blend (`None`: no blend), checked against the
    /// measurement set ([`crate::recipe::kinematic::settings`]).
    pub fn kinematic_blend(
        &self,
    ) -> Result<Option<crate::recipe::kinematic::BlendSettings>, SpecError> {
        crate::recipe::kinematic::settings(
            crate::recipe::kinematic::BlendKeys {
                crossover: self.kinematic_crossover,
                scale: self.kinematic_scale,
                roll_crossover: self.roll_crossover,
                roll_gradient: self.roll_gradient,
                gnss_crossover: self.gnss_crossover,
                gnss_timeout: self.gnss_timeout,
            },
            &self.measurement_set()?,
        )
    }
}

impl Settings for Spec {
    /// Validates `ε_y`, `k_min`, `k_max`, the measurements and the
    /// kinematic crossover.
    fn validate(&self) -> Result<(), SpecError> {
        self.kinematic_blend()?;
        if !self.measurement_set()?.is_yaw_rate_only() {
            for (field, k) in [("k_min", self.k_min), ("k_max", self.k_max)] {
                if let Some(k) = k.filter(|&k| k != 1.0) {
                    return Err(SpecError::field(
                        &format!("recipe.{field}"),
                        format!("{k}"),
                        "with the lateral acceleration the sliding-mode observer is designed with exact weights (Observer 2, docs/theory/ch2.md#measurements): leave k_min and k_max out or set them to 1",
                    ));
                }
            }
        }
        if let Some(q) = &self.eps_y {
            positive(q, "recipe.eps_y", Dim::AngularRate)?;
        }
        let number = |v: Option<f64>, field: &str, ok: fn(f64) -> bool, why: &str| match v {
            Some(x) if !(x.is_finite() && ok(x)) => Err(SpecError::field(
                &format!("recipe.{field}"),
                format!("{x}"),
                why.to_string(),
            )),
            _ => Ok(()),
        };
        number(
            self.k_min,
            "k_min",
            |x| x > 0.0 && x <= 1.0,
            "must lie in (0, 1]",
        )?;
        number(
            self.k_max,
            "k_max",
            |x| (1.0..10.0).contains(&x),
            "must lie in [1, 10)",
        )
    }
}

/// One vertex of the observer's design model.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Vertex {
    /// `Aⱼ` (2 × 2).
    pub a: Rows,
    /// `B₁ⱼ` (2 × 1, the steering angle `δ`).
    pub b1: Rows,
    /// `B₂ⱼ` (2 × 1, the yaw moment `M_z`, the design's disturbance `ω`).
    pub b2: Rows,
}

/// The output map at one vertex: `y = Cⱼ x + D_δⱼ δ + …`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OutputVertex {
    /// `Cⱼ` (p × 2).
    pub c: Rows,
    /// `D_δⱼ` (p × 1), subtracted from the measurement online.
    pub d: Rows,
}

/// The recipe's own keys of its design file (beside the envelope and the
/// gains `L̂ⱼ`): everything the online step needs, and the numbers of
/// Theorem 2.1 it came from.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Data {
    /// The weight-error range `[k_min, k_max]`.
    pub k_range: [f64; 2],
    /// `λ` of Theorem 2.1.
    pub lambda: f64,
    /// The yaw-moment bound `δ₁` [N·m].
    pub delta1_nm: f64,
    /// `δ₂`.
    pub delta2: f64,
    /// `Fⱼ` (2 × 2) per vertex.
    pub f: Vec<Rows>,
    /// `P ≻ 0` (2 × 2).
    pub p: Rows,
    /// The design model per vertex.
    pub vertices: Vec<Vertex>,
    /// `C` (1 × 2, the yaw rate) of a constant output map (absent with
    /// `output_vertices`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c: Option<Rows>,
    /// The measured outputs (design-file names,
    /// [`crate::recipe::measurements::output_name`]); absent: the yaw rate
    /// alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outputs: Option<Vec<String>>,
    /// A scheduled output map (the lateral acceleration measured): `Cⱼ`
    /// and `D_δⱼ` per vertex.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output_vertices: Option<Vec<OutputVertex>>,
    /// `ψ₁, ψ₂, ψ₃`.
    pub psi: [f64; 3],
    /// `ψ₄`.
    pub psi4: f64,
    /// `ζⱼ` per vertex.
    pub zeta: Vec<f64>,
    /// `c₁ⱼ = δ₂²/ψ₃ ‖P B₂ⱼ‖²` per vertex (≥ 0).
    pub c1: Vec<f64>,
    /// `c₂ⱼ = ψ₁(1 + ψ₄) ζⱼ²` per vertex (≥ 0).
    pub c2: Vec<f64>,
    /// Dead zone, boundary layer or off.
    #[serde(with = "switching::form")]
    pub switching: SwitchingForm,
    /// `ε_y` [rad/s] (> 0).
    pub eps_y_radps: f64,
    /// The kinematic blend with the lateral acceleration
    /// ([`crate::recipe::kinematic`]); absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinematic_blend: Option<BlendJson>,
}

/// The kinematic blend of a `sliding_mode_observer` design file (`None`:
/// none, or not this recipe's data).
pub fn kinematic_blend(d: &DetailedDesign) -> Option<BlendJson> {
    crate::recipe::detailed::own::<Data>(d, "sliding_mode_observer")
        .ok()
        .and_then(|x| x.kinematic_blend)
}

/// The online observer of `d`, blended when its design has a blend.
fn blended(d: &DetailedDesign) -> Result<Kinematic<OnlineSmo>, CliError> {
    Ok(Kinematic::new(OnlineSmo::new(d)?, kinematic_blend(d)))
}

/// The recipe.
pub struct SlidingModeObserver;

/// The registry's instance.
pub static RECIPE: SlidingModeObserver = SlidingModeObserver;

/// The chapter-2 configuration, design problem and measured outputs of a
/// spec (no LMI).
fn problem_of(
    spec: &DesignSpec,
    s: &Spec,
) -> Result<(ch2::design::DesignConfig, SmoProblem, MeasurementSet), CliError> {
    let params = spec.vehicle.resolve().map_err(bad_spec)?;
    let (v_min, v_max) = speed_range(spec)?;
    let mut cfg = ch2::design::DesignConfig::for_vehicle(&params);
    cfg.v_range = (v_min, v_max);
    let set = s.measurement_set().map_err(bad_spec)?;
    cfg.k_range = if set.is_yaw_rate_only() {
        (s.k_min.unwrap_or(0.9), s.k_max.unwrap_or(1.1))
    } else {
        (1.0, 1.0)
    };
    let problem = if set == MeasurementSet::yaw_rate(1.0).map_err(failed)? {
        ch2::design::problem(&cfg, true).map_err(failed)?
    } else {
        SmoProblem {
            sys: egv_polytope_with(&cfg.model, v_min, v_max, &set).map_err(failed)?,
            // A scheduled output map needs exact weights
            // (docs/theory/ch2.md#measurements): Observer 2.
            weight_error: None,
            delta1: cfg.delta1,
            g: ch2::design::g_sideslip(),
        }
    };
    Ok((cfg, problem, set))
}

/// Runs Thm 2.1 on the spec.
fn certified(spec: &DesignSpec, s: &Spec) -> Result<Certified, CliError> {
    let (cfg, problem, set) = problem_of(spec, s)?;
    let (v_min, v_max) = speed_range(spec)?;
    let eps_y = match &s.eps_y {
        Some(q) => q.si("recipe.eps_y", Dim::AngularRate).map_err(bad_spec)?,
        None => DEFAULT_EPS_Y,
    };
    let switching = s.switching.unwrap_or(SwitchingForm::DeadZone);
    let scheduled = !set.is_yaw_rate_only();
    let d = sliding_mode_observer(&problem, &cfg.options).map_err(failed)?;
    // γ* against the true peak of the frozen error systems it certifies
    // (docs/theory/ch2.md#tightness).
    let tightness = d
        .tightness(TRUE_PEAK_SPEEDS, &cfg.options.settings)
        .map_err(failed)?;
    let verts = d.problem.sys.vertices();
    let unit = |i: usize| -> Vec<f64> {
        (0..verts.len())
            .map(|j| f64::from(u8::from(i == j)))
            .collect()
    };
    Ok(Certified {
        theorem: if scheduled {
            "Theorem 2.1 (sliding-mode observer, Observer 2: exact weights, yaw rate and lateral acceleration)".into()
        } else {
            "Theorem 2.1 (sliding-mode observer, Observer 1)".into()
        },
        map: format!("{:?}", d.problem.sys.map()),
        range: (v_min, v_max),
        gains_meaning: "L̂ⱼ per vertex of the chapter-2 polytope",
        gains: d.l_hat.iter().map(rows_of).collect(),
        gamma: d.gamma,
        beta: None,
        details: Box::new(Data {
            k_range: [cfg.k_range.0, cfg.k_range.1],
            lambda: d.lambda,
            delta1_nm: cfg.delta1,
            delta2: d.delta2,
            f: d.f.iter().map(rows_of).collect(),
            p: rows_of(&d.p),
            vertices: verts
                .iter()
                .map(|v| Vertex {
                    a: rows_of(&v.a),
                    b1: rows_of(&v.b),
                    // `ω = M_z` alone (the plant of a measurement set pads
                    // `e` with zero columns, docs/theory/ch2.md#measurements).
                    b2: rows_of(&v.e.subcols(0, 1).to_owned()),
                })
                .collect(),
            c: (!scheduled).then(|| rows_of(&verts[0].c)),
            outputs: scheduled.then(|| outputs_of(&set)),
            output_vertices: scheduled.then(|| {
                verts
                    .iter()
                    .map(|v| OutputVertex {
                        c: rows_of(&v.c),
                        d: rows_of(&v.d),
                    })
                    .collect()
            }),
            psi: [d.psi[0], d.psi[1], d.psi[2]],
            psi4: d.psi4,
            zeta: d.zeta.clone(),
            c1: (0..verts.len()).map(|i| d.c1(&unit(i))).collect(),
            c2: (0..verts.len()).map(|i| d.c2(&unit(i))).collect(),
            switching,
            eps_y_radps: eps_y,
            kinematic_blend: BlendJson::of(s.kinematic_blend().map_err(bad_spec)?, v_min),
        }),
        sample_rate: None,
        lmi_margin: d.lmi_margin(),
        grid_holds: d.grid.holds() && tightness.true_peak <= d.gamma * (1.0 + BOUND_REL_TOL),
        grid_points: d.grid.points.len(),
        grid_summary: format!(
            "frozen error dynamics: worst spectral abscissa {:e} 1/s, worst H∞ {}",
            d.grid.worst_abscissa, d.grid.worst_hinf
        ),
        lmi: d.lmi,
        tightness: Some(tightness),
    })
}

/// The frozen loop of a design at `vx` (docs/theory/ch2.md#tightness):
/// the error system of the certificate with the file's `Fᵢ` and `L̂ᵢ`, the
/// design problem rebuilt from the spec the file echoes, at the worst at
/// this speed of the tightness sweep's weight-error corners `k` (at
/// `k = 1` the steering does not reach the error).
fn frozen_loop(d: &DetailedDesign, design: &Path, vx: f64) -> Result<super::FrozenLoop, CliError> {
    use super::bicycle::frozen::{in_range, matrices, names};
    let input = |message: String| CliError::Input {
        path: design.to_path_buf(),
        message,
    };
    in_range((d.scheduling.v_min_mps, d.scheduling.v_max_mps), design, vx)?;
    let Some(s) = d.spec.recipe.settings::<Spec>() else {
        return Err(wrong_spec(&d.spec, &RECIPE));
    };
    let data = crate::recipe::detailed::own::<Data>(d, RECIPE.name())?;
    let (_, problem, _) = problem_of(&d.spec, s)?;
    let f = matrices(&data.f, design)?;
    let l_hat = matrices(&d.data.gains, design)?;
    let alpha = problem
        .sys
        .map()
        .weights(&[vx])
        .map_err(|e| input(e.to_string()))?;
    let corners = weight_error_corners_of(&problem);
    let (i, system) = crate::recipe::detailed::worst_of(0..corners.len(), |&i| {
        let sys = frozen_error_system_of(&problem, &f, &l_hat, &alpha, &corners[i])
            .map_err(|e| input(e.to_string()))?;
        Ok::<_, CliError>((sys.hinf_norm().map_err(|e| input(e.to_string()))?, sys))
    })?
    .ok_or_else(|| input("no weight-error corner".into()))?;
    let nu = problem.sys.vertices()[0].b.ncols();
    let mut inputs = names("delta", nu);
    if nu == 1 {
        inputs = vec!["delta".into()];
    }
    inputs.extend(names("v", system.b().ncols() - nu));
    Ok(super::FrozenLoop {
        what: format!(
            "sliding-mode observer error system (Σ α̂ᵢ kᵢ Aᵢ − L C, [Σ α̂ᵢ (kᵢ − 1) B₁ᵢ, −L D], G, 0): steering and \
             measurement noise to the sideslip error, at the tyre-weight errors k = {:?}, the worst at this speed \
             of the design's {} weight-error corners; γ* bounds its H∞ norm",
            corners[i],
            corners.len()
        ),
        states: vec!["e_beta".into(), "e_r".into()],
        inputs,
        outputs: vec!["e_beta".into()],
        system,
        vx,
        gamma: d.gamma,
    })
}

/// The pole rate of a `sliding_mode_observer` design (`None` for
/// unusable data): the fastest pole of the frozen `A(η) − L(η) C` over
/// the speed range ([`crate::recipe::sample_rate`]).
pub fn pole_rate(d: &DetailedDesign) -> Option<PoleRate> {
    match online::smo_outputs(d).ok()?.len() {
        1 => pole_rate_of(&online::smo_data::<1>(d).ok()?),
        _ => pole_rate_of(&online::smo_data::<2>(d).ok()?),
    }
}

fn pole_rate_of<const NY: usize>(data: &online::SmoFileData<NY>) -> Option<PoleRate> {
    let w = lpvev_rt::sliding_mode::RectangleWeights::new(data.v_min, data.v_max).ok()?;
    worst(grid(data.v_min, data.v_max).filter_map(|v| {
        let alpha = w.weights(v).ok()?;
        let a = lpvev_rt::blend::blend(&data.a, &alpha);
        let l = lpvev_rt::blend::slack_gain(&data.f, &data.l_hat, &alpha).ok()?;
        let c = match &data.scheduled {
            None => data.c,
            Some((c, _)) => lpvev_rt::blend::blend(c, &alpha),
        };
        let m: [[f64; 2]; 2] = core::array::from_fn(|r| {
            core::array::from_fn(|k| a[r][k] - (0..NY).map(|i| l[r][i] * c[i][k]).sum::<f64>())
        });
        Some((v, fastest_pole(&m)))
    }))
}

impl Recipe for SlidingModeObserver {
    fn fmu_block(
        &self,
        any: &AnyDesign,
        design: &Path,
    ) -> Result<crate::fmu::block::Block, CliError> {
        crate::fmu::block::sliding_mode_observer(detailed(self, any, design)?, design)
    }

    fn name(&self) -> &'static str {
        "sliding_mode_observer"
    }

    detailed_methods!();

    fn runs_with(&self) -> &'static str {
        "; a sliding_mode_observer design runs with simulate, replay and export"
    }

    fn design(&self, spec: &DesignSpec) -> Result<AnyDesign, CliError> {
        let Some(s) = spec.recipe.settings::<Spec>() else {
            return Err(wrong_spec(spec, self));
        };
        let mut f = assemble(self, spec, certified(spec, s)?)?;
        f.certificate.sample_rate = pole_rate(&f);
        Ok(AnyDesign::Detailed(Box::new(f)))
    }

    fn check_data(&self, d: &DetailedDesign) -> Result<(), String> {
        let outputs = online::smo_outputs(d)?;
        match outputs.len() {
            1 => online::smo_data::<1>(d).map(|_| ())?,
            _ => online::smo_data::<2>(d).map(|_| ())?,
        }
        kinematic_blend(d).map_or(Ok(()), |b| b.check(&outputs))
    }

    fn simulate(
        &self,
        s: &Scenario,
        any: &AnyDesign,
        _observer: Option<&AnyDesign>,
        _options: &RecipeOptions,
        design: &Path,
    ) -> Result<Simulated, CliError> {
        let c = simulate::run_case(s, detailed(self, any, design)?)?;
        Ok(Simulated {
            trace: c.trace,
            metrics: c.metrics,
            figure: ("traces", c.figure),
            extra: Vec::new(),
        })
    }

    fn simulation_limits(
        &self,
        any: &AnyDesign,
        _observer: Option<&AnyDesign>,
    ) -> Option<SimulationLimits> {
        let AnyDesign::Detailed(d) = any else {
            return None;
        };
        Some(SimulationLimits {
            speed_column: "vx_factor_mps",
            range: (d.scheduling.v_min_mps, d.scheduling.v_max_mps),
            pole_rate: pole_rate(d),
            errors: true,
        })
    }

    fn observes(&self) -> bool {
        true
    }

    fn loop_observer(&self, any: &AnyDesign, design: &Path) -> Result<LoopObserver, CliError> {
        let o = blended(detailed(self, any, design)?)?;
        Ok((Box::new(o), |y: &lpvev_vehicle::sensors::Measurement| {
            y.vx_factor
        }))
    }

    fn replay_needs_steering(&self, _spec: &RecipeSpec) -> bool {
        true
    }

    fn replay(
        &self,
        input: &ReplayInput,
        any: &AnyDesign,
        _options: &RecipeOptions,
    ) -> Result<Replayed, CliError> {
        let d = detailed(self, any, input.design)?;
        let mut obs = blended(d)?;
        let eps = obs.inner().eps_y();
        let limits = Limits {
            range: obs.inner().range(),
            pole_rate: pole_rate(d),
            mode: input.mode,
        };
        let rp = replay_with(
            input.log, input.text, input.cols, &mut obs, true, true, limits,
        )?;
        let fig = figure(&d.theorem, &rp, Some(eps));
        Ok(Replayed {
            replay: rp,
            figure: ("traces", fig),
        })
    }

    fn export(
        &self,
        any: &AnyDesign,
        design: &Path,
        period: Option<f64>,
        _max_blend_error: f64,
    ) -> Result<Exported, CliError> {
        let d = detailed(self, any, design)?;
        let outputs = online::smo_outputs(d).map_err(CliError::Usage)?;
        let blend = kinematic_blend(d);
        if blend.is_some() && outputs.len() != 2 {
            return Err(crate::recipe::kinematic::refuse_export(design));
        }
        if period.is_some() {
            return Err(refuse_period(d, design,
                "its step lpvev_smo_step integrates the switching injection with a linearly implicit step of \
                 length h, which has no exact discretisation at a long period; export without \
                 --sample-period and call lpvev_smo_step with h <= 1 ms (several substeps per ECU task)"
                    .into(),
            ));
        }
        let step = step(
            "linearly_implicit",
            period,
            "sliding-mode observer step: linearly implicit, lpvev_smo_step(…, h, …) with the caller's h (lpvev simulate and replay use 1 ms)".into(),
        );
        // One output: constant C, a 1 × 1 implicit step; two: the scheduled
        // C(α̂), W(α̂) and a 2 × 2 implicit step (export_two).
        // The kinematic blend (two outputs only) closes the header and
        // the module like the chapter-1 observer's.
        let (header, module) = if outputs.len() == 1 {
            (export::c_header(d)?, export::rust_module(d)?)
        } else {
            let (mut h, mut m) = (export_two::c_header(d)?, export_two::rust_module(d)?);
            if let Some(b) = &blend {
                let end = h.rfind("#endif").unwrap_or(h.len());
                h.insert_str(end, &crate::recipe::kinematic::c_blend(b));
                m.push_str(&crate::recipe::kinematic::rs_blend(b));
            }
            (h, m)
        };
        Ok(Exported {
            header,
            module,
            step,
        })
    }

    fn campaign_metric(&self, _any: &AnyDesign) -> &'static str {
        "beta_error_rms_rad"
    }
}
