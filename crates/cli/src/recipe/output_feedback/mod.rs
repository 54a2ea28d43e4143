//! `output_feedback`: robust H∞ gain-scheduled dynamic output feedback of
//! the yaw rate with differential steering (Thms 5.1/5.2, `ε₁` line
//! search), the chapter-5 model of `[vehicle]`
//! (`lpvev_apps::ch5::model::design_plant_in`) on the 2-vertex polytope in
//! `1/vx` over `[scheduling]`'s speed range.
//!
//! `simulate` ([`simulate`]) runs the chapter-5 yaw-rate controller on the
//! simulator, `export` ([`export`]) writes its controller matrices; it has
//! no `replay`.

pub mod export;
pub mod simulate;

use std::path::Path;

use faer::Mat;
use lpvev_apps::ch5;
use lpvev_lpv::analysis::Tightness;
use lpvev_lpv::synthesis::output_feedback::output_feedback;
use lpvev_lpv::synthesis::output_feedback::tightness::{tightness, true_peak_grid};
use serde::{Deserialize, Serialize};

use super::design_file::{rows_of, AnyDesign, DetailedDesign};
use super::detailed::{assemble, bad_spec, detailed_methods, failed, speed_range, step, Certified};
use super::{detailed, field_message, DesignSpec, Exported, Recipe, RecipeOptions, Simulated};
use crate::error::CliError;
use crate::matrix::Rows;
use crate::recipe::wrong_spec;
use crate::recipe::Settings;
use crate::spec::scenario::Scenario;
use crate::spec::SpecError;

/// `[recipe]` of an `output_feedback` spec.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Effort weight `w_u` per kN·m (≥ 0); default 0.05 (chapter 5).
    pub effort_weight: Option<f64>,
    /// Radius of the pole disk of the nominal frozen loops [rad/s] (> 0);
    /// default 200.
    pub pole_disk: Option<f64>,
    /// Values of `ε₁` tried (one SDP each, every value > 0); default
    /// `1, √10, 10, √1000`.
    pub epsilons: Option<Vec<f64>>,
}

impl Settings for Spec {
    /// Validates the weight, the disk and the `ε₁` values.
    fn validate(&self) -> Result<(), SpecError> {
        let number = |v: Option<f64>, field: &str, ok: fn(f64) -> bool, why: &str| match v {
            Some(x) if !(x.is_finite() && ok(x)) => Err(SpecError::field(
                &format!("recipe.{field}"),
                format!("{x}"),
                why.to_string(),
            )),
            _ => Ok(()),
        };
        number(
            self.effort_weight,
            "effort_weight",
            |x| x >= 0.0,
            "must be finite and ≥ 0",
        )?;
        number(
            self.pole_disk,
            "pole_disk",
            |x| x > 0.0,
            "must be finite and > 0",
        )?;
        if let Some(e) = &self.epsilons {
            if e.is_empty() {
                return Err(SpecError::field(
                    "recipe.epsilons",
                    "[]",
                    "needs at least one value",
                ));
            }
            if let Some(x) = e.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
                return Err(SpecError::field(
                    "recipe.epsilons",
                    format!("{x}"),
                    "every ε₁ must be finite and > 0",
                ));
            }
        }
        Ok(())
    }
}

/// The design plant (5.22) per vertex, as the synthesis used it.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Plant {
    /// `A₀ⱼ` per vertex.
    pub a0: Vec<Rows>,
    /// `E₁ⱼ` per vertex (the norm-bounded uncertainty).
    pub e1: Vec<Rows>,
    /// `B` (the yaw-moment input).
    pub b: Rows,
    /// `B₁` (the disturbance).
    pub b1: Rows,
    /// `C₁` (the measured output).
    pub c1: Rows,
    /// `C₂` (the performance output).
    pub c2: Rows,
    /// `H` (the uncertainty's output map).
    pub h: Rows,
}

/// One point of the `ε₁` line search.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepPoint {
    /// `ε₁`.
    pub epsilon1: f64,
    /// The `γ` of Theorem 5.2 at that `ε₁` (`None`: infeasible there).
    pub gamma: Option<f64>,
}

/// The recipe's own keys of its design file (beside the envelope and the
/// gains, the controller per vertex).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Data {
    /// The `ε₁` of the design.
    pub epsilon1: f64,
    /// The effort weight `w_u` per kN·m.
    pub effort_weight_per_knm: f64,
    /// The effort weight in SI units (per N·m).
    pub effort_weight_si: f64,
    /// The pole disk radius [rad/s], if one was imposed.
    pub pole_disk_radps: Option<f64>,
    /// The `λ` points of the uncertainty checked.
    pub lambdas: Vec<f64>,
    /// `A_k,ij` (2 × 2), row `i` of vertex pairs.
    pub ak: Vec<Vec<Rows>>,
    /// `B_kj` (2 × 1) per vertex.
    pub bk: Vec<Rows>,
    /// `C_kj` (1 × 2) per vertex.
    pub ck: Vec<Rows>,
    /// `D_k` (1 × 1).
    pub dk: Rows,
    /// `γ` of Theorem 5.1 re-solved for the reconstructed controller.
    pub analysis_gamma: f64,
    /// The largest nominal closed-loop pole modulus [rad/s].
    pub max_nominal_pole_modulus_radps: f64,
    /// The design plant.
    pub plant: Plant,
    /// The `ε₁` line search.
    pub sweep: Vec<SweepPoint>,
}

/// The recipe.
pub struct OutputFeedback;

/// The registry's instance.
pub static RECIPE: OutputFeedback = OutputFeedback;

/// Runs Thms 5.1/5.2 on the spec.
fn certified(spec: &DesignSpec, s: &Spec) -> Result<Certified, CliError> {
    let params = spec.vehicle.resolve().map_err(bad_spec)?;
    let options = spec.options.resolve().map_err(bad_spec)?;
    let (v_min, v_max) = speed_range(spec)?;
    let plant = ch5::model::design_plant_in(&params, v_min, v_max).map_err(failed)?;
    let mut o = ch5::design_options(true);
    o.effort_weight = s.effort_weight.unwrap_or(ch5::EFFORT_WEIGHT);
    if let Some(r) = &s.pole_disk {
        o.pole_disk = Some(*r);
    }
    if let Some(e) = &s.epsilons {
        o.epsilons = e.clone();
    }
    o.grid_points = options.grid_points;
    let d = output_feedback(&plant, &o).map_err(failed)?;
    // docs/theory/ch5.md#tightness: γ against the true worst frozen loop.
    let (speeds, levels) = true_peak_grid(o.grid_points);
    let (t, analysed) = tightness(&plant, &d, speeds, levels, &o.settings).map_err(failed)?;
    let t = Tightness::new(
        t.certified,
        t.true_peak,
        format!(
            "{}; the γ of Theorem 5.1 re-solved for the controller is {:.6} (ratio {:.3})",
            t.how, analysed.certified, analysed.ratio
        ),
    );
    let k = &d.controller;
    let nv = k.bk.len();
    let gains = (0..nv)
        .map(|j| {
            let (nk, ny) = (k.bk[j].nrows(), k.bk[j].ncols());
            let m = k.ck[j].nrows();
            rows_of(&Mat::from_fn(nk + m, nk + ny, |r, c| {
                match (r < nk, c < nk) {
                    (true, true) => k.ak[j][j][(r, c)],
                    (true, false) => k.bk[j][(r, c - nk)],
                    (false, true) => k.ck[j][(r - nk, c)],
                    (false, false) => k.dk[(r - nk, c - nk)],
                }
            }))
        })
        .collect();
    let all = |ms: Vec<&Mat<f64>>| ms.into_iter().map(rows_of).collect::<Vec<_>>();
    Ok(Certified {
        theorem: format!(
            "Theorems 5.1/5.2 (robust H∞ dynamic output feedback), ε₁ = {}",
            d.epsilon1
        ),
        map: format!("{:?}", plant.map()),
        range: (v_min, v_max),
        gains_meaning: "controller vertex j: [A_k,jj B_kj; C_kj D_k] (A_k,ij for i ≠ j in ak)",
        gains,
        gamma: d.gamma,
        beta: None,
        details: Box::new(Data {
            epsilon1: d.epsilon1,
            effort_weight_per_knm: o.effort_weight,
            effort_weight_si: d.effort_weight_si,
            pole_disk_radps: o.pole_disk,
            lambdas: o.lambdas.clone(),
            ak: k.ak.iter().map(|row| all(row.iter().collect())).collect(),
            bk: all(k.bk.iter().collect()),
            ck: all(k.ck.iter().collect()),
            dk: rows_of(&k.dk),
            analysis_gamma: d.analysis.gamma,
            max_nominal_pole_modulus_radps: d.max_nominal_pole_modulus,
            plant: Plant {
                a0: all((0..plant.nvertices()).map(|i| plant.a0(i)).collect()),
                e1: all((0..plant.nvertices()).map(|i| plant.e1(i)).collect()),
                b: rows_of(plant.b()),
                b1: rows_of(plant.b1()),
                c1: rows_of(plant.c1()),
                c2: rows_of(plant.c2()),
                h: rows_of(plant.h()),
            },
            sweep: d
                .sweep
                .iter()
                .map(|t| SweepPoint {
                    epsilon1: t.epsilon1,
                    gamma: t.gamma,
                })
                .collect(),
        }),
        sample_rate: None,
        grid_holds: d.grid.failure().is_none() && d.grid.worst_hinf <= d.gamma * (1.0 + 1e-6),
        grid_points: d.grid.points.len(),
        grid_summary: format!(
            "frozen (vx, λ) loops: worst spectral abscissa {:e} 1/s, worst H∞ {} ≤ γ*; Theorem 5.1 re-solved for the controller: γ {}",
            d.grid.worst_abscissa, d.grid.worst_hinf, d.analysis.gamma
        ),
        lmi_margin: d.lmi.strict_margin(),
        lmi: d.lmi,
        tightness: Some(t),
    })
}

/// The frozen loop of a design at `vx` (docs/theory/ch5.md#tightness):
/// the closed loop `d → z` of the design plant rebuilt from the spec the
/// file echoes and the file's controller, at the worst at this speed of
/// the tightness sweep's values of `λ` (the uncertainty), its state
/// balanced as the sweep's.
fn frozen_loop(
    d: &DetailedDesign,
    design: &std::path::Path,
    vx: f64,
) -> Result<super::FrozenLoop, CliError> {
    use super::bicycle::frozen::{in_range, names};
    use lpvev_lpv::synthesis::output_feedback::closed_loop;
    use lpvev_lpv::synthesis::output_feedback::tightness::{balance, LAMBDA_LEVELS};
    let input = |message: String| CliError::Input {
        path: design.to_path_buf(),
        message,
    };
    let (v_min, v_max) = (d.scheduling.v_min_mps, d.scheduling.v_max_mps);
    in_range((v_min, v_max), design, vx)?;
    let data = crate::recipe::detailed::own::<Data>(d, RECIPE.name())?;
    let params = d.spec.vehicle.resolve().map_err(bad_spec)?;
    let plant = ch5::model::design_plant_in(&params, v_min, v_max).map_err(failed)?;
    let controller = simulate::controller_of(d)?;
    let eta = plant
        .map()
        .weights(&[vx])
        .map_err(|e| input(e.to_string()))?;
    let values = (0..LAMBDA_LEVELS).map(|k| -1.0 + 2.0 * k as f64 / (LAMBDA_LEVELS - 1) as f64);
    let (lambda, system) = crate::recipe::detailed::worst_of(values, |&lambda| {
        let sys = closed_loop(&plant, &controller, &eta, lambda, data.effort_weight_si)
            .and_then(|t| balance(&t))
            .map_err(|e| input(e.to_string()))?;
        Ok::<_, CliError>((sys.hinf_norm().map_err(|e| input(e.to_string()))?, sys))
    })?
    .ok_or_else(|| input("no value of λ swept".into()))?;
    let (np, nk) = (plant.dims().0, controller.bk[0].nrows());
    let mut states = names("x", np);
    states.extend(names("xk", nk));
    Ok(super::FrozenLoop {
        what: format!(
            "closed loop of the design plant and the dynamic controller (5.42): disturbance to the performance \
             output (effort channel included), at the uncertainty λ = {lambda:+.2}, the worst at this speed of the \
             design's tightness sweep's {LAMBDA_LEVELS} values of λ in [−1, 1]; states: plant then controller, \
             balanced by a diagonal similarity (powers of two) as the sweep's; γ* bounds its H∞ norm"
        ),
        states,
        inputs: names("d", system.b().ncols()),
        outputs: names("z", system.c().nrows()),
        system,
        vx,
        gamma: d.gamma,
    })
}

impl Recipe for OutputFeedback {
    fn fmu_block(
        &self,
        any: &AnyDesign,
        design: &Path,
    ) -> Result<crate::fmu::block::Block, CliError> {
        Ok(crate::fmu::block::output_feedback(detailed(
            self, any, design,
        )?))
    }

    fn name(&self) -> &'static str {
        "output_feedback"
    }

    detailed_methods!();

    fn runs_with(&self) -> &'static str {
        "; an output_feedback design runs with simulate and export"
    }

    fn design(&self, spec: &DesignSpec) -> Result<AnyDesign, CliError> {
        let Some(s) = spec.recipe.settings::<Spec>() else {
            return Err(wrong_spec(spec, self));
        };
        let f = assemble(self, spec, certified(spec, s)?)?;
        Ok(AnyDesign::Detailed(Box::new(f)))
    }

    fn check_data(&self, d: &DetailedDesign) -> Result<(), String> {
        simulate::controller_of(d)
            .map(|_| ())
            .map_err(field_message)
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

    fn export(
        &self,
        any: &AnyDesign,
        design: &Path,
        period: Option<f64>,
        _max_blend_error: f64,
    ) -> Result<Exported, CliError> {
        let d = detailed(self, any, design)?;
        let step = step(
            "zoh_frozen",
            period,
            "dynamic output feedback: runs at its own period, lpvev_rt::output_feedback discretises the frozen controller exactly (ZOH) at every step (Rust: controller(period))".into(),
        );
        Ok(Exported {
            header: export::c_header(d)?,
            module: export::rust_module(d)?,
            step,
        })
    }

    fn campaign_metric(&self, _any: &AnyDesign) -> &'static str {
        "yaw_error_rms_radps"
    }
}
