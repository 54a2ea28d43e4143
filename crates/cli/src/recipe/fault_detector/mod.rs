//! `fault_detector`: the finite-frequency H−/H∞ fault detector (Cor 4.1)
//! of the `egv_ch4` design model (`lpvev_apps::ch4::design_model`, ±20 %
//! stiffness) over `[scheduling]`'s speed range.
//!
//! Its online block ([`online`]) evaluates the residual of the detector
//! observer and the windowed energy `J`; `simulate` ([`simulate`]) and
//! `replay` ([`replay`]) run it with the recipe's options `--threshold`
//! and `--warmup` ([`Options`]), `export` ([`export`]) writes its vertex
//! data and gain.

pub mod export;
pub mod online;
pub mod replay;
pub mod simulate;

use std::path::Path;

use lpvev_apps::ch4;
use lpvev_lpv::analysis::Tightness;
use lpvev_lpv::synthesis::fault_detector::tightness::{
    tightness, DetectorTightness, TRUE_PEAK_GRID,
};
use lpvev_lpv::synthesis::fault_detector::{fault_detector, DetectorSettings};
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::design_file::{rows_of, AnyDesign, DetailedDesign};
use super::detailed::{
    assemble, detailed_methods, failed, refuse_period, speed_range, step, Certified,
};
use super::{
    detailed, field_message, DesignSpec, Exported, Recipe, RecipeOptions, RecipeSpec, ReplayInput,
    Replayed, Simulated,
};
use crate::error::CliError;
use crate::matrix::Rows;
use crate::recipe::wrong_spec;
use crate::recipe::Settings;
use crate::spec::scenario::Scenario;
use crate::spec::SpecError;

/// `[recipe]` of a `fault_detector` spec.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Half-width `f` of the design band `[−f, f]` `[Hz]` (> 0); default 0.5 Hz (Table 4.1).
    pub band_hz: Option<f64>,
}

impl Settings for Spec {
    /// Validates the band.
    fn validate(&self) -> Result<(), SpecError> {
        match self.band_hz {
            Some(x) if !(x.is_finite() && x > 0.0 && x <= 1e3) => Err(SpecError::field(
                "recipe.band_hz",
                format!("{x}"),
                "must lie in (0, 1000] Hz",
            )),
            _ => Ok(()),
        }
    }
}

/// The detector's own options of `simulate` and `replay`.
#[derive(clap::Args, Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Options {
    /// Fault detector: alarm threshold J_th [(rad/s)²] (default: never alarm).
    #[arg(long, allow_negative_numbers = true)]
    pub threshold: Option<f64>,
    /// Fault detector: warm-up before an alarm may be raised `[s]`.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub warmup: f64,
}

impl Default for Options {
    /// No threshold (the detector never alarms), 1 s warm-up.
    fn default() -> Self {
        Options {
            threshold: None,
            warmup: 1.0,
        }
    }
}

impl Options {
    /// Checks `--threshold ≥ 0` and `--warmup ≥ 0` (finite).
    pub fn validate(&self) -> Result<(), CliError> {
        if let Some(t) = self.threshold {
            if !(t.is_finite() && t >= 0.0) {
                return Err(CliError::Usage(format!(
                    "--threshold {t}: must be finite and ≥ 0"
                )));
            }
        }
        if !(self.warmup.is_finite() && self.warmup >= 0.0) {
            return Err(CliError::Usage(format!(
                "--warmup {}: must be finite and ≥ 0 (seconds)",
                self.warmup
            )));
        }
        Ok(())
    }
}

/// The recipe.
pub struct FaultDetector;

/// The registry's instance.
pub static RECIPE: FaultDetector = FaultDetector;

/// One vertex of the detector's design model.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Vertex {
    /// `Āⱼ` (2 × 2).
    pub a: Rows,
    /// `B̄ⱼ` (2 × 1, the steering input).
    pub b: Rows,
}

/// The recipe's own keys of its design file (beside the envelope and the
/// gains `L̃ⱼ`).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Data {
    /// The band `[0, ω̄]` in Hz.
    pub band_hz: f64,
    /// `ω̄` [rad/s].
    pub band_radps: f64,
    /// The design model per vertex.
    pub vertices: Vec<Vertex>,
    /// `G₂ⱼ` (2 × 2) per vertex.
    pub g2: Vec<Rows>,
    /// The smallest in-band fault gain over the frozen points (≥ β*).
    pub worst_fault_gain: f64,
    /// The largest in-band disturbance gain over the frozen points (≤ γ*).
    pub worst_disturbance_gain: f64,
}

/// The fixed `γ`'s record with the least `γ` and `β*` of the same design
/// in its `how` (docs/theory/ch4.md#tightness): `design --json` prints one
/// `gamma_over_true_peak`, the one of the `γ` in the design file.
fn combined(t: &DetectorTightness) -> Tightness {
    let (f, l, b) = (&t.fixed_gamma, &t.least_gamma, &t.beta);
    Tightness::new(
        f.certified,
        f.true_peak,
        format!(
            "{}; the least γ of Thm 4.6 for these gains is {:.6} (ratio {:.2}: {}); β* = {:.6} against a true \
             band minimum of |G_f| of {:.6} (true minimum / β* = {:.3}: {})",
            f.how, l.certified, l.ratio, l.how, b.certified, b.true_peak, b.ratio, b.how
        ),
    )
}

/// Runs Cor 4.1 on the spec, verifies the design on the frozen points and
/// measures the tightness of its bounds.
fn certified(spec: &DesignSpec, s: &Spec) -> Result<Certified, CliError> {
    let (v_min, v_max) = speed_range(spec)?;
    let band_hz = s.band_hz.unwrap_or(0.5);
    let mut model = ch4::design_model();
    model.v_min = v_min;
    model.v_max = v_max;
    let mut settings = DetectorSettings {
        band: 2.0 * std::f64::consts::PI * band_hz,
        ..DetectorSettings::default()
    };
    // `[options]` strict_margin / solver_tolerance override the detector's
    // own LMI settings (docs/theory/ch4.md#time-scaling).
    spec.options
        .apply_lmi(&mut settings.settings)
        .map_err(crate::recipe::detailed::bad_spec)?;
    let d = fault_detector(&model, &settings).map_err(failed)?;
    let (speeds, levels) = TRUE_PEAK_GRID;
    let t = tightness(&d, &settings, speeds, levels).map_err(failed)?;
    let v = &d.verification;
    let ok = v.points.iter().all(|c| {
        c.min_gain_fault >= d.beta * (1.0 - 1e-6)
            && c.max_gain_disturbance <= d.gamma * (1.0 + 1e-6)
    });
    Ok(Certified {
        theorem: "Corollary 4.1 (finite-frequency H−/H∞ fault detector)".into(),
        map: format!("inverse speed 1/vx, vx ∈ [{v_min}, {v_max}] m/s"),
        range: (v_min, v_max),
        gains_meaning: "L̃ⱼ per vertex",
        gains: d.l_tilde.iter().map(rows_of).collect(),
        gamma: d.gamma,
        beta: Some(d.beta),
        details: Box::new(Data {
            band_hz,
            band_radps: d.band,
            vertices: d
                .model
                .vertices()
                .iter()
                .map(|v| Vertex {
                    a: rows_of(&v.a),
                    b: rows_of(&v.b),
                })
                .collect(),
            g2: d.g2.iter().map(rows_of).collect(),
            worst_fault_gain: v.worst_fault_gain,
            worst_disturbance_gain: v.worst_disturbance_gain,
        }),
        sample_rate: None,
        lmi_margin: d.lmi_margin(),
        grid_holds: ok,
        grid_points: v.points.len(),
        grid_summary: format!(
            "frozen (speed, stiffness) points, dense in-band sweep: min |G_f| {} ≥ β*, max |G_d| {} ≤ γ*",
            v.worst_fault_gain, v.worst_disturbance_gain
        ),
        lmi: d.lmi,
        tightness: Some(combined(&t)),
    })
}

/// The frozen loop of a design at `vx` (docs/theory/ch4.md#tightness):
/// the residual generator's disturbance channel `G_d` (`δ_d → Rₑ`, the
/// one `γ*` bounds over the band) of the design model rebuilt from the
/// spec the file echoes, with the file's `G₂ⱼ` and `L̃ⱼ`, at the measured
/// speed `v̂x = vx` and the worst at this speed of the tightness sweep's
/// values of the uncertainties `N₁`, `m₁`.
fn frozen_loop(d: &DetailedDesign, design: &Path, vx: f64) -> Result<super::FrozenLoop, CliError> {
    use super::bicycle::frozen::{in_range, matrices};
    use lpvev_lpv::synthesis::fault_detector::verify::{linspace, residual_channels_of};
    use lpvev_lpv::synthesis::fault_detector::FrozenPoint;
    let input = |message: String| CliError::Input {
        path: design.to_path_buf(),
        message,
    };
    let (v_min, v_max) = (d.scheduling.v_min_mps, d.scheduling.v_max_mps);
    in_range((v_min, v_max), design, vx)?;
    let data = crate::recipe::detailed::own::<Data>(d, RECIPE.name())?;
    let mut model = ch4::design_model();
    model.v_min = v_min;
    model.v_max = v_max;
    let g2 = matrices(&data.g2, design)?;
    let l_tilde = matrices(&d.data.gains, design)?;
    let levels = TRUE_PEAK_GRID.1;
    let points = linspace(-1.0, 1.0, levels).into_iter().flat_map(|n1| {
        linspace(-1.0, 1.0, levels)
            .into_iter()
            .map(move |m1| FrozenPoint { vx_hat: vx, n1, m1 })
    });
    let (p, system) = crate::recipe::detailed::worst_of(points, |point| {
        let (_, gd) = residual_channels_of(&model, &g2, &l_tilde, point)?;
        Ok::<_, lpvev_lpv::LpvError>((gd.hinf_norm_band(0.0, data.band_radps)?, gd))
    })
    .map_err(|e| input(e.to_string()))?
    .ok_or_else(|| input("no uncertainty value swept".into()))?;
    let nx = system.a().nrows();
    Ok(super::FrozenLoop {
        what: format!(
            "residual generator's disturbance channel G_d (δ_d → residual), plant and detector error states, at \
             the measured speed v̂x = vx and the uncertainties N₁ = {:+.2}, m₁ = {:+.2}, the worst at this speed \
             of the design's tightness sweep's {levels} × {levels} values in [−1, 1]; γ* bounds its peak over the \
             band [0, ϖ] = [0, {}] rad/s, not its H∞ norm (β* bounds the fault channel from below, not returned)",
            p.n1, p.m1, data.band_radps
        ),
        states: super::bicycle::frozen::names("x", nx),
        inputs: vec!["delta_d".into()],
        outputs: vec!["residual".into()],
        system,
        vx,
        gamma: d.gamma,
    })
}

impl Recipe for FaultDetector {
    fn fmu_block(
        &self,
        any: &AnyDesign,
        design: &Path,
    ) -> Result<crate::fmu::block::Block, CliError> {
        crate::fmu::block::fault_detector(detailed(self, any, design)?)
    }

    fn name(&self) -> &'static str {
        "fault_detector"
    }

    detailed_methods!();

    fn augment_options(&self, cmd: clap::Command) -> clap::Command {
        <Options as clap::Args>::augment_args(cmd)
    }

    fn read_options(
        &self,
        matches: &clap::ArgMatches,
    ) -> Result<Option<Box<dyn super::erased::Typed>>, clap::Error> {
        let o = <Options as clap::FromArgMatches>::from_arg_matches(matches)?;
        Ok(Some(Box::new(o)))
    }

    fn validate_options(&self, options: &RecipeOptions) -> Result<(), CliError> {
        options.get::<Options>().map_or(Ok(()), Options::validate)
    }

    fn runs_with(&self) -> &'static str {
        "; a fault_detector design runs with simulate, replay and export"
    }

    fn design(&self, spec: &DesignSpec) -> Result<AnyDesign, CliError> {
        let Some(s) = spec.recipe.settings::<Spec>() else {
            return Err(wrong_spec(spec, self));
        };
        let f = assemble(self, spec, certified(spec, s)?)?;
        Ok(AnyDesign::Detailed(Box::new(f)))
    }

    fn check_data(&self, d: &DetailedDesign) -> Result<(), String> {
        online::actuator_of(d).map_err(field_message)?;
        online::detector_data(d).map(|_| ())
    }

    fn simulate(
        &self,
        s: &Scenario,
        any: &AnyDesign,
        _observer: Option<&AnyDesign>,
        options: &RecipeOptions,
        design: &Path,
    ) -> Result<Simulated, CliError> {
        let d = detailed(self, any, design)?;
        let detector = options.get::<Options>().copied().unwrap_or_default();
        let c = simulate::run_case(s, d, detector)?;
        let fig = replay::figure(
            &d.theorem,
            &c.rows,
            detector.threshold,
            replay::first_alarm(&c.metrics),
            c.metrics.get("fault_time_s").and_then(Value::as_f64),
        );
        Ok(Simulated {
            trace: c.trace,
            metrics: c.metrics,
            figure: ("detector", fig),
            extra: Vec::new(),
        })
    }

    fn replay_needs_steering(&self, _spec: &RecipeSpec) -> bool {
        true
    }

    fn replay(
        &self,
        input: &ReplayInput,
        any: &AnyDesign,
        options: &RecipeOptions,
    ) -> Result<Replayed, CliError> {
        let d = detailed(self, any, input.design)?;
        let detector = options.get::<Options>().copied().unwrap_or_default();
        let rp = replay::replay(input.log, input.text, input.cols, d, detector, input.mode)?;
        let fig = replay::figure(
            &d.theorem,
            &rp.rows,
            detector.threshold,
            replay::first_alarm(&rp.metrics),
            None,
        );
        Ok(Replayed {
            replay: rp,
            figure: ("detector", fig),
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
        if period.is_some() {
            return Err(refuse_period(d, design,
                "its export writes the vertex data and the gain L(eta) = G2(eta)^-1 Lt(eta) but no state step \
                 (the gain is rational in eta, so there is no per-vertex observer to discretise); discretise the \
                 frozen detector at every sample on the target (exact ZOH: lpvev_rt::output_feedback::zoh) and \
                 export without --sample-period"
                    .into(),
            ));
        }
        let step = step(
            "none",
            period,
            "fault detector: constants and gain only, the state propagation (exact ZOH at the ECU's period) is left to the target".into(),
        );
        Ok(Exported {
            header: export::c_header(d)?,
            module: export::rust_module(d)?,
            step,
        })
    }

    fn campaign_metric(&self, _any: &AnyDesign) -> &'static str {
        "max_j"
    }
}
