//! What the recipes of the bicycle-model layout share
//! ([`crate::recipe::Layout::Bicycle`]: `observer`,
//! `finite_frequency_observer`, `state_feedback_quadratic`,
//! `state_feedback_poly_quadratic`): the model context of a spec, the
//! design file assembled from a recipe's [`Parts`], the `[uncertainty]`
//! robustness check, and the online block's `simulate`, `replay` and
//! `export` (the block kind decides: an observer or a state feedback).
//!
//! | recipe (`[recipe] kind`) | theorem | plant |
//! |---|---|---|
//! | `observer` | Thm 1.5 / Cor 1.1 | `BicycleParams::observer_polytope`: `y = r`, `w = δ` |
//! | `state_feedback_quadratic` | Thm 1.3 | `BicycleParams::state_feedback_polytope`: `u = M_z`, `w = δ`, `z = [β, r, ρ_u M_z]` |
//! | `state_feedback_poly_quadratic` | Thm 1.4 | the same with `|v̇x| ≤ rate_max` |

use std::path::Path;

pub mod export;
pub mod frozen;
pub mod online;
pub mod period;
pub mod robustness;
pub mod simulate;
pub mod tightness;

use faer::Mat;
use lpvev_lpv::analysis::{Tightness, BOUND_REL_TOL};
use lpvev_lpv::model::{BicycleParams, MeasurementSet};
use lpvev_lpv::synthesis::{Design, DesignOptions};
use lpvev_lpv::{LpvError, PolytopicSystem};

use super::DesignSpec;
use super::{Exported, Recipe, ReplayInput, Replayed, Simulated, SimulationLimits};
use crate::error::CliError;
use crate::recipe::bicycle::online::{OnlineObserver, SideslipObserver};
use crate::recipe::design_file::NX;
use crate::recipe::design_file::{
    rows_of, v1, AnyDesign, BicycleData, BicycleDesign, CertificateJson, OnlineKind,
    SchedulingJson, VehicleJson, VertexJson, FORMAT,
};
use crate::recipe::kinematic::{BlendJson, Kinematic};
use crate::recipe::log_replay::{replay_with, Limits, Replay};
use crate::recipe::measurements::outputs_of;
use crate::recipe::sample_rate::{fastest_pole, grid, worst, PoleRate, RangeMode};
use crate::recipe::sideslip::LoopObserver;
use crate::spec::columns::Columns;
use crate::spec::design::{Scheduling, Uncertainty};
use crate::spec::scenario::Scenario;
use crate::spec::vehicle::bicycle_of;
use lpvev_vehicle::VehicleParams;
use simulate::run_case;

/// Grid speeds of the robustness check.
pub const ROBUST_GRID: usize = 41;

/// The error of a failed synthesis or model step.
pub fn failed(e: LpvError) -> CliError {
    CliError::DesignFailed(e.to_string())
}

/// The resolved sections of a bicycle-model spec.
pub struct Context {
    /// The vehicle preset.
    pub params: VehicleParams,
    /// Its bicycle model.
    pub bicycle: BicycleParams,
    /// The scheduling map and `|v̇x|` bound.
    pub sched: Scheduling,
    /// The `[uncertainty]` deviations.
    pub uncertainty: Uncertainty,
    /// The `[options]`.
    pub options: DesignOptions,
}

impl Context {
    /// Resolves the spec's sections (validated before).
    pub fn of(spec: &DesignSpec) -> Result<Context, CliError> {
        let bad = |e| CliError::DesignFailed(format!("spec: {e}"));
        let params = spec.vehicle.resolve().map_err(bad)?;
        Ok(Context {
            bicycle: bicycle_of(&params),
            params,
            sched: spec.scheduling.resolve().map_err(bad)?,
            uncertainty: spec.uncertainty.resolve().map_err(bad)?,
            options: spec.options.resolve().map_err(bad)?,
        })
    }
}

/// What a bicycle-model recipe's synthesis produced.
pub struct Parts {
    /// The online block kind.
    pub kind: OnlineKind,
    /// The polytopic plant of the online model and the robustness check.
    pub plant: PolytopicSystem,
    /// The plant the LMI certified when it differs from `plant` (an
    /// observer with a disturbance model); `None`: `plant`.
    pub designed: Option<PolytopicSystem>,
    /// The certified design.
    pub design: Design,
    /// The online model per vertex.
    pub online: Vec<VertexJson>,
    /// The performance weight `H_z` of an observer (`I` for a feedback).
    pub hz: Mat<f64>,
    /// Whether the steering angle is a known input of the observer.
    pub steering_known: bool,
    /// `ρ_u` of a state feedback (0 for an observer).
    pub input_weight: f64,
    /// The measured outputs of an observer (the yaw rate for a feedback).
    pub measurements: MeasurementSet,
    /// An observer's kinematic blend ([`crate::recipe::kinematic`];
    /// `None`: none).
    pub kinematic_blend: Option<crate::recipe::kinematic::BlendSettings>,
}

/// The parts of a state-feedback design with input weight `w`.
pub fn feedback_parts(plant: PolytopicSystem, design: Design, w: f64) -> Parts {
    Parts {
        kind: OnlineKind::StateFeedback,
        online: feedback_vertices(&plant),
        plant,
        designed: None,
        design,
        hz: Mat::identity(2, 2),
        steering_known: true,
        input_weight: w,
        measurements: MeasurementSet::yaw_rate(0.0).expect("a valid set"),
        kinematic_blend: None,
    }
}

/// The online model of a state feedback: `A`, `B = [B₁ E]`, `C = I`-rows
/// (kept for the exported header; the feedback step uses only the gains).
fn feedback_vertices(plant: &PolytopicSystem) -> Vec<VertexJson> {
    plant
        .vertices()
        .iter()
        .map(|v| VertexJson {
            a: rows_of(&v.a),
            b: (0..2).map(|i| vec![v.b[(i, 0)], v.e[(i, 0)]]).collect(),
            c: vec![vec![0.0, 1.0]],
            d: None,
        })
        .collect()
}

/// Checks the certificate and the robustness of `p` and writes the design
/// file of the recipe `recipe` (`spec` echoed).
pub fn assemble(
    recipe: &dyn Recipe,
    spec: &DesignSpec,
    ctx: &Context,
    p: Parts,
) -> Result<BicycleDesign, CliError> {
    let design = &p.design;
    // The recipes return Err unless the certificate holds; re-check what is written.
    let holds = design.lmi_margin() > 0.0 && design.lmi.holds() && design.grid.holds();
    if !holds {
        return Err(CliError::DesignFailed(format!(
            "{}: certificate does not hold",
            design.recipe
        )));
    }
    let robustness = if ctx.uncertainty.is_some() {
        let r = robustness::check(&ctx.bicycle, &p, &ctx.uncertainty)?;
        if !r.holds {
            return Err(CliError::DesignFailed(format!(
                "robustness check of [uncertainty] failed: a frozen system is unstable (spectral abscissa {:e})",
                r.worst_spectral_abscissa
            )));
        }
        Some(r)
    } else {
        None
    };
    let tightness = certificate_tightness(ctx, &p)?;
    let (v_min, v_max) = ctx.sched.map.speed_range().unwrap_or((0.0, 0.0));
    let (states, inputs, mut outputs) = signal_names(p.kind);
    if p.kind == OnlineKind::Observer {
        outputs = outputs_of(&p.measurements);
    }
    let b = &ctx.bicycle;
    let map = spec.scheduling.polytope.map(v_min, v_max);
    let mut f = BicycleDesign {
        format: FORMAT.into(),
        software: format!("lpvev {}", env!("CARGO_PKG_VERSION")),
        recipe: recipe.name().into(),
        theorem: design.recipe.into(),
        spec: spec.clone(),
        scheduling: SchedulingJson {
            map: format!("{map:?}"),
            v_min_mps: v_min,
            v_max_mps: v_max,
            polytope: Some(spec.scheduling.polytope),
            rate_max_mps2: Some(ctx.sched.rate_max),
        },
        gamma: design.gamma,
        beta: None,
        certificate: CertificateJson {
            holds,
            lmi_margin: design.lmi_margin(),
            lmi_constraints: design.lmi.entries.len(),
            solver_status: design.lmi.status.as_str().to_string(),
            solver_iterations: Some(design.lmi.info.iterations),
            grid_points: design.grid.points.len(),
            grid_summary: v1::grid_summary(
                design.grid.points.len(),
                design.grid.worst_hinf,
                design.grid.worst_abscissa,
            ),
            grid_worst_hinf: Some(design.grid.worst_hinf),
            grid_worst_spectral_abscissa: Some(design.grid.worst_abscissa),
            tau: design.tau,
            relaxation: Some(format!("{:?}", design.relaxation)),
            robustness,
            band_radps: None,
            disk: None,
            worst_disk_excess: None,
            sample_rate: None,
            tightness: Some(tightness),
        },
        data: BicycleData {
            kind: p.kind,
            vehicle: VehicleJson {
                preset: ctx.params.name.clone(),
                m: b.m,
                iz: b.iz,
                lf: b.lf,
                lr: b.lr,
                cf: b.cf,
                cr: b.cr,
            },
            states,
            inputs,
            outputs,
            vertices: p.online,
            gains: design.gains.iter().map(rows_of).collect(),
            kinematic_blend: BlendJson::of(p.kinematic_blend, v_min),
        },
        integrity: None,
        source: None,
    };
    f.certificate.sample_rate = pole_rate(&f);
    Ok(f)
}

/// `γ*` of `p` against the true peak of the frozen loops it certifies
/// ([`tightness::tightness`] on [`tightness::TRUE_PEAK_SPEEDS`] points);
/// with `[uncertainty]` the `how` adds the peak over the deviation corners,
/// which `γ*` does not cover (docs/theory/ch1.md#tightness).  Errors when the
/// true peak exceeds `γ*`.
fn certificate_tightness(ctx: &Context, p: &Parts) -> Result<Tightness, CliError> {
    let design = &p.design;
    let lp = match p.kind {
        OnlineKind::Observer => tightness::Loop::Observer(&p.hz),
        OnlineKind::StateFeedback => tightness::Loop::StateFeedback,
    };
    let settings = &ctx.options.settings;
    let mut t = tightness::tightness(
        p.designed.as_ref().unwrap_or(&p.plant),
        &design.gains,
        design.gamma,
        lp,
        tightness::TRUE_PEAK_SPEEDS,
        settings,
    )
    .map_err(failed)?;
    if t.true_peak > design.gamma * (1.0 + BOUND_REL_TOL) {
        return Err(CliError::DesignFailed(format!(
            "{}: a frozen loop exceeds γ* = {} ({})",
            design.recipe, design.gamma, t.how
        )));
    }
    if ctx.uncertainty.is_some() {
        let corners = robustness::corner_systems(&ctx.bicycle, p, &ctx.uncertainty, ROBUST_GRID)?;
        // Beyond what γ* covers: reported, never a reason to refuse the
        // design (the exact sweep stands when the LMI cross-check of a
        // corner misses its margin).
        let beyond = match tightness::scaled_tightness(
            design.gamma,
            "the [uncertainty] corners × the robustness grid",
            corners.clone(),
            settings,
        ) {
            Ok(b) => format!("{}, γ* over that peak {:.4}", b.how, b.ratio),
            Err(e) => {
                let mut worst: f64 = 0.0;
                for f in &corners {
                    worst = worst.max(f.system.hinf_norm().map_err(|e| failed(e.into()))?);
                }
                format!(
                    "the [uncertainty] corners × the robustness grid: exact H∞ norm (Bruinsma–Steinbuch) of {} frozen \
                     systems, worst {worst:.6}, γ* over that peak {:.4} (the bounded-real cross-check was not met: {e})",
                    corners.len(),
                    design.gamma / worst
                )
            }
        };
        t.how = format!(
            "{}; not covered by γ* (a frozen-parameter check): {beyond}",
            t.how
        );
    }
    Ok(t)
}

/// The pole rate of a bicycle observer design (`None` for a state
/// feedback or unusable data): the fastest pole of the frozen
/// `A(η) − L(η) C` over the speed range ([`crate::recipe::sample_rate`]).
pub fn pole_rate(d: &BicycleDesign) -> Option<PoleRate> {
    if d.data.kind != OnlineKind::Observer {
        return None;
    }
    let w = online::Weights::new(&d.scheduling).ok()?;
    let s = &d.scheduling;
    worst(grid(s.v_min_mps, s.v_max_mps).filter_map(|v| {
        let eta = w.eta(v).ok()?;
        let blend = |f: &dyn Fn(usize) -> f64| -> f64 { (0..d.nv()).map(|j| eta[j] * f(j)).sum() };
        // M(η) = A(η) − L(η) C(η), with the blends of A, L and C.
        let ny = d.data.outputs.len();
        let lc = |r: usize, k: usize| -> f64 {
            (0..ny)
                .map(|i| blend(&|j| d.data.gains[j][r][i]) * blend(&|j| d.data.vertices[j].c[i][k]))
                .sum()
        };
        let m: [[f64; NX]; NX] = core::array::from_fn(|r| {
            core::array::from_fn(|k| blend(&|j| d.data.vertices[j].a[r][k]) - lc(r, k))
        });
        Some((v, fastest_pole(&m)))
    }))
}

/// The signal names of the online block: states, inputs, outputs.
pub fn signal_names(kind: OnlineKind) -> (Vec<String>, Vec<String>, Vec<String>) {
    match kind {
        OnlineKind::Observer => (
            vec!["beta_hat_rad".into(), "r_hat_radps".into()],
            vec!["mz_nm".into(), "delta_rad".into()],
            vec!["r_meas_radps".into()],
        ),
        OnlineKind::StateFeedback => (
            vec!["beta_rad".into(), "r_radps".into()],
            vec!["mz_nm".into(), "delta_rad".into()],
            vec!["beta_rad".into(), "r_radps".into()],
        ),
    }
}

/// The bicycle design of `any` (an error naming the file otherwise).
pub fn bicycle<'a>(
    recipe: &dyn Recipe,
    any: &'a AnyDesign,
    design: &Path,
) -> Result<&'a BicycleDesign, CliError> {
    match any {
        AnyDesign::Bicycle(d) => Ok(d),
        AnyDesign::Detailed(_) => Err(recipe.not_applicable(design)),
    }
}

/// Simulates the block of a bicycle design (an observer, or a state
/// feedback made observer-based by `observer`).
pub fn simulate(
    recipe: &dyn Recipe,
    s: &Scenario,
    any: &AnyDesign,
    observer: Option<&AnyDesign>,
    design: &Path,
) -> Result<Simulated, CliError> {
    let d = bicycle(recipe, any, design)?;
    let make = observer.map(|o| move || o.recipe().loop_observer(o, design));
    let source = make
        .as_ref()
        .map(|f| f as &dyn Fn() -> Result<LoopObserver, CliError>);
    let c = run_case(s, d, source)?;
    let fig = simulate::figure(d, &c)?;
    Ok(Simulated {
        trace: c.trace,
        metrics: c.metrics,
        figure: ("traces", fig),
        extra: Vec::new(),
    })
}

/// The scheduling of a simulated bicycle design: its own observer, or
/// the bicycle observer of an observer-based feedback (on the common
/// range); none with an observer of another layout.
pub fn simulation_limits(
    any: &AnyDesign,
    observer: Option<&AnyDesign>,
) -> Option<SimulationLimits> {
    let AnyDesign::Bicycle(d) = any else {
        return None;
    };
    let s = &d.scheduling;
    match observer {
        None => Some(SimulationLimits {
            speed_column: "vx_wheel_mps",
            range: (s.v_min_mps, s.v_max_mps),
            pole_rate: pole_rate(d),
            errors: d.data.kind == OnlineKind::Observer,
        }),
        Some(AnyDesign::Bicycle(o)) => Some(SimulationLimits {
            speed_column: "vx_wheel_mps",
            range: (
                s.v_min_mps.max(o.scheduling.v_min_mps),
                s.v_max_mps.min(o.scheduling.v_max_mps),
            ),
            pole_rate: pole_rate(o),
            errors: false,
        }),
        Some(AnyDesign::Detailed(_)) => None,
    }
}

/// The observer of an observer-based feedback from a bicycle design,
/// scheduled by the wheel-speed `vx`.
pub fn loop_observer(
    recipe: &dyn Recipe,
    any: &AnyDesign,
    design: &Path,
) -> Result<LoopObserver, CliError> {
    let o = blended(bicycle(recipe, any, design)?)?;
    Ok((
        Box::new(o) as Box<dyn SideslipObserver>,
        |y: &lpvev_vehicle::sensors::Measurement| y.vx_wheel,
    ))
}

/// The online observer of `d`, blended when its design has a
/// `kinematic_blend` ([`crate::recipe::kinematic`]).
pub fn blended(d: &BicycleDesign) -> Result<Kinematic<OnlineObserver>, CliError> {
    Ok(Kinematic::new(
        OnlineObserver::new(d)?,
        d.data.kinematic_blend,
    ))
}

/// Whether the observer of `d` uses the steering angle (its recipe's
/// [`Recipe::replay_needs_steering`] of the spec it was designed from).
pub fn uses_steering(d: &BicycleDesign) -> bool {
    d.spec.recipe.recipe().replay_needs_steering(&d.spec.recipe)
}

/// Replays `text` (the log read from `log`) with the map `cols` through
/// the observer of `d`.
pub fn replay(
    log: &Path,
    text: &str,
    cols: &Columns,
    d: &BicycleDesign,
    mode: RangeMode,
) -> Result<Replay, CliError> {
    let mut obs = blended(d)?;
    let limits = Limits {
        range: (d.scheduling.v_min_mps, d.scheduling.v_max_mps),
        pole_rate: pole_rate(d),
        mode,
    };
    replay_with(log, text, cols, &mut obs, uses_steering(d), false, limits)
}

/// `replay` of a bicycle design.
pub fn replay_design(
    recipe: &dyn Recipe,
    input: &ReplayInput,
    any: &AnyDesign,
) -> Result<Replayed, CliError> {
    let d = bicycle(recipe, any, input.design)?;
    let rp = replay(input.log, input.text, input.cols, d, input.mode)?;
    let fig = crate::recipe::log_replay::figure(&d.theorem, &rp, None);
    Ok(Replayed {
        replay: rp,
        figure: ("traces", fig),
    })
}

/// `export` of a bicycle design: the step at the sample period, the
/// header and the module ([`crate::recipe::codegen`]).
pub fn export(
    recipe: &dyn Recipe,
    any: &AnyDesign,
    design: &Path,
    period: Option<f64>,
    max_blend_error: f64,
) -> Result<Exported, CliError> {
    let d = bicycle(recipe, any, design)?;
    let (step, observer) = period::block_step(d, design, period, max_blend_error)?;
    let o = observer.as_ref();
    Ok(Exported {
        header: export::c_header(d, o),
        module: export::rust_module(d, o),
        step,
    })
}

/// The campaign metric of a bicycle design: by its online block.
pub fn campaign_metric(any: &AnyDesign) -> &'static str {
    match any {
        AnyDesign::Bicycle(d) if d.data.kind == OnlineKind::StateFeedback => "max_abs_beta_rad",
        _ => "beta_error_rms_rad",
    }
}

/// The methods of [`Recipe`] every bicycle-layout recipe shares, its
/// settings read as the calling module's `Spec` (its `impl Recipe` adds
/// `name`, `design` and, when it differs, `validate` and
/// `replay_needs_steering`).
macro_rules! bicycle_methods {
    () => {
        fn layout(&self) -> $crate::recipe::Layout {
            $crate::recipe::Layout::Bicycle
        }

        fn read_spec(
            &self,
            table: serde_json::Value,
        ) -> Result<Box<dyn $crate::recipe::Settings>, String> {
            $crate::recipe::erased::read_settings::<Spec>(table)
        }

        fn simulate(
            &self,
            s: &$crate::spec::scenario::Scenario,
            any: &$crate::recipe::design_file::AnyDesign,
            observer: Option<&$crate::recipe::design_file::AnyDesign>,
            _options: &$crate::recipe::RecipeOptions,
            design: &std::path::Path,
        ) -> Result<$crate::recipe::Simulated, $crate::error::CliError> {
            $crate::recipe::bicycle::simulate(self, s, any, observer, design)
        }

        fn simulation_limits(
            &self,
            any: &$crate::recipe::design_file::AnyDesign,
            observer: Option<&$crate::recipe::design_file::AnyDesign>,
        ) -> Option<$crate::recipe::SimulationLimits> {
            $crate::recipe::bicycle::simulation_limits(any, observer)
        }

        fn loop_observer(
            &self,
            any: &$crate::recipe::design_file::AnyDesign,
            design: &std::path::Path,
        ) -> Result<$crate::recipe::sideslip::LoopObserver, $crate::error::CliError> {
            $crate::recipe::bicycle::loop_observer(self, any, design)
        }

        fn replay(
            &self,
            input: &$crate::recipe::ReplayInput,
            any: &$crate::recipe::design_file::AnyDesign,
            _options: &$crate::recipe::RecipeOptions,
        ) -> Result<$crate::recipe::Replayed, $crate::error::CliError> {
            $crate::recipe::bicycle::replay_design(self, input, any)
        }

        fn export(
            &self,
            any: &$crate::recipe::design_file::AnyDesign,
            design: &std::path::Path,
            period: Option<f64>,
            max_blend_error: f64,
        ) -> Result<$crate::recipe::Exported, $crate::error::CliError> {
            $crate::recipe::bicycle::export(self, any, design, period, max_blend_error)
        }

        fn campaign_metric(&self, any: &$crate::recipe::design_file::AnyDesign) -> &'static str {
            $crate::recipe::bicycle::campaign_metric(any)
        }

        fn campaign_kind(&self, any: &$crate::recipe::design_file::AnyDesign) -> String {
            match any {
                $crate::recipe::design_file::AnyDesign::Bicycle(d) => format!("{:?}", d.data.kind),
                _ => self.name().to_string(),
            }
        }
    };
}
pub(crate) use bicycle_methods;

#[cfg(test)]
mod tests;
