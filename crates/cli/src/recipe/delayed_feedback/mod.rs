//! `delayed_feedback`: the delay-robust path-following state feedback
//! (Thm 6.1) of the `[vehicle]` designed at the middle speed of
//! `[scheduling]` (20–30 m/s: the book's 25 m/s) for input delays
//! `τ ≤ tau_max`, verified at frozen speeds over the whole range (delay
//! margin and closed-loop stability at every `λ`; a failure names the
//! speed), the plant of [`plant`].  `design --json` reports
//! `gamma_over_true_peak`: `γ_cert` over the constant-delay frozen peak at
//! the design speed (docs/theory/ch6.md#tightness).
//!
//! `simulate` ([`simulate`]) runs the chapter-6 path-following feedback
//! over the scenario's channel, `export` ([`export`]) writes the gain and
//! its step `δ_f = sat(K x)`; it has no `replay`.

pub mod export;
pub mod plant;
pub mod simulate;

use std::path::Path;

use lpvev_lpv::synthesis::delayed_feedback::{
    delayed_state_feedback, delayed_tightness, DelayOptions, DelaySweep, Thm61,
};
use lpvev_lpv::synthesis::DesignOptions;
use serde::{Deserialize, Serialize};

use super::design_file::{rows_of, AnyDesign, DetailedDesign};
use super::detailed::{
    assemble, bad_spec, detailed_methods, failed, refuse_period, speed_range, step, Certified,
};
use super::{detailed, field_message, DesignSpec, Exported, Recipe, RecipeOptions, Simulated};
use crate::error::CliError;
use crate::recipe::bicycle::period::show_period;
use crate::recipe::wrong_spec;
use crate::recipe::Settings;
use crate::spec::quantity::{positive, Dim, Quantity};
use crate::spec::scenario::Scenario;
use crate::spec::SpecError;
use plant::{ch6_plant, ch6_range_check, RANGE_SPEEDS};

/// Which Theorem 6.1 LMI the delayed-feedback recipe solves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DelayVariant {
    /// (6.26) as printed.
    Book,
    /// The Jensen-bound form (a sound synthesis LMI).
    Jensen,
}

/// `[recipe]` of a `delayed_feedback` spec.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Largest input delay `τ_max` `[s]` (e.g. `"40 ms"`, > 0); default 40 ms.
    pub tau_max: Option<Quantity>,
    /// `book` (6.26 as printed, default) or `jensen` (sound Jensen-bound LMI).
    pub variant: Option<DelayVariant>,
}

impl Settings for Spec {
    /// Validates `0 < τ_max ≤ 1 s`.
    fn validate(&self) -> Result<(), SpecError> {
        if let Some(q) = &self.tau_max {
            let t = positive(q, "recipe.tau_max", Dim::Time)?;
            if t > 1.0 {
                return Err(SpecError::field(
                    "recipe.tau_max",
                    q.as_written(),
                    "must be ≤ 1 s",
                ));
            }
        }
        Ok(())
    }
}

/// The delay margin of the gain at one frozen speed of the range.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RangeCheck {
    /// The speed [m/s].
    pub vx_mps: f64,
    /// The smallest Nyquist delay margin over `λ` there `[s]`.
    pub delay_margin_s: f64,
    /// The `λ` where it occurs.
    pub lambda: f64,
}

/// The recipe's own keys of its design file (beside the envelope and the
/// gain `K`).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Data {
    /// The delay bound `τ_max` `[s]`.
    pub tau_max_s: f64,
    /// The speed the gain is designed at [m/s].
    pub design_speed_mps: f64,
    /// The `γ` of the LMIs (before the delay-margin check).
    pub gamma_lmi: f64,
    /// The smallest delay margin at the design speed over `λ` `[s]`.
    pub worst_delay_margin_s: f64,
    /// The delay margin at each frozen speed of the range.
    pub range_delay_margins: Vec<RangeCheck>,
    /// The smallest of those `[s]`.
    pub worst_range_delay_margin_s: f64,
    /// The `λ` checked at the design speed.
    pub lambdas: Vec<f64>,
}

/// The recipe.
pub struct DelayedFeedback;

/// The registry's instance.
pub static RECIPE: DelayedFeedback = DelayedFeedback;

/// Runs Thm 6.1 at the middle speed and verifies the gain over the range.
fn certified(spec: &DesignSpec, s: &Spec) -> Result<Certified, CliError> {
    let params = spec.vehicle.resolve().map_err(bad_spec)?;
    let options = spec.options.resolve().map_err(bad_spec)?;
    let (v_min, v_max) = speed_range(spec)?;
    let bad = bad_spec;
    let speed = 0.5 * (v_min + v_max);
    let plant = ch6_plant(&params, speed)?;
    let mut opts = DelayOptions::default();
    if let Some(q) = &s.tau_max {
        let t = q.si("recipe.tau_max", Dim::Time).map_err(bad)?;
        let ratio = opts.tau_strict.map(|s| s / opts.tau_max);
        opts.tau_max = t;
        opts.tau_strict = ratio.map(|r| r * t);
    }
    opts.design = DesignOptions {
        grid_points: options.grid_points,
        ..opts.design
    };
    let thm = match s.variant.unwrap_or(DelayVariant::Book) {
        DelayVariant::Book => Thm61::Book,
        DelayVariant::Jensen => Thm61::Jensen,
    };
    let d = delayed_state_feedback(&plant, thm, &opts).map_err(failed)?;
    let checks = &d.delay.checks;
    let worst_margin = checks
        .iter()
        .map(|c| c.delay_margin)
        .fold(f64::INFINITY, f64::min);
    // γ_cert against the constant-delay frozen peak at the design speed
    // (docs/theory/ch6.md#tightness).
    let tightness = delayed_tightness(
        d.gamma_certified(),
        &plant,
        d.gain(),
        d.tau_max,
        &DelaySweep::default(),
        &opts.design.settings,
    )
    .map_err(failed)?;
    let over_range = ch6_range_check(&params, (v_min, v_max), d.gain())?;
    let range_margin = over_range.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
    if range_margin <= d.tau_max {
        let (vx, m, lambda) = over_range
            .iter()
            .copied()
            .fold(
                (0.0, f64::INFINITY, 0.0),
                |a, c| if c.1 < a.1 { c } else { a },
            );
        return Err(CliError::DesignFailed(format!(
            "scheduling: the gain designed at {speed} m/s (middle of [{v_min}, {v_max}] m/s) has delay margin {m} s ≤ τ_max = {} s at vx = {vx} m/s, λ = {lambda}: narrow scheduling.v_min / scheduling.v_max",
            d.tau_max
        )));
    }
    Ok(Certified {
        theorem: format!("Theorem 6.1 ({thm:?}), τ ≤ {} s, designed at {speed} m/s", d.tau_max),
        map: format!(
            "one gain, designed at vx = {speed} m/s, delay margin verified at {} frozen speeds of [{v_min}, {v_max}] m/s",
            RANGE_SPEEDS
        ),
        range: (v_min, v_max),
        gains_meaning: "K (1 × 4, δ_f = K [e, e_ψ, β, r]ᵀ)",
        gains: d.design.gains.iter().map(rows_of).collect(),
        gamma: d.design.gamma,
        beta: None,
        details: Box::new(Data {
            tau_max_s: d.tau_max,
            design_speed_mps: speed,
            gamma_lmi: d.gamma_lmi,
            worst_delay_margin_s: worst_margin,
            range_delay_margins: over_range
                .iter()
                .map(|c| RangeCheck {
                    vx_mps: c.0,
                    delay_margin_s: c.1,
                    lambda: c.2,
                })
                .collect(),
            worst_range_delay_margin_s: range_margin,
            lambdas: checks.iter().map(|c| c.lambda).collect(),
        }),
        sample_rate: None,
        grid_holds: d.design.grid.holds()
            && worst_margin > d.tau_max
            && range_margin > d.tau_max,
        grid_points: d.design.grid.points.len() + checks.len() + over_range.len(),
        grid_summary: format!(
            "frozen loops: worst spectral abscissa {:e} 1/s; Nyquist delay margin {} s > τ_max at every λ; over the speed range {} s > τ_max",
            d.design.grid.worst_abscissa, worst_margin, range_margin
        ),
        lmi_margin: d.design.lmi_margin(),
        lmi: d.design.lmi,
        tightness: Some(tightness),
    })
}

/// The frozen loop of a design (docs/theory/ch6.md#tightness): the
/// delayed loop `u = K x(t − τ)` has no finite-dimensional realisation, so
/// the delay-free one, `(A(λ) + B(λ) K, I, C, 0)` at `τ = 0` (an admissible
/// delay of the certificate, so `γ*` bounds its H∞ norm), of the plant at
/// the design speed rebuilt from the spec the file echoes, at the worst of
/// the tightness sweep's values of `λ`.  `γ*` is certified at the design
/// speed only (the rest of the range is verified for the delay margin), so
/// any other speed is an error naming it.
fn frozen_loop(d: &DetailedDesign, design: &Path, vx: f64) -> Result<super::FrozenLoop, CliError> {
    use super::bicycle::frozen::{in_range, matrices, names};
    let input = |message: String| CliError::Input {
        path: design.to_path_buf(),
        message,
    };
    let (v_min, v_max) = (d.scheduling.v_min_mps, d.scheduling.v_max_mps);
    in_range((v_min, v_max), design, vx)?;
    let data = crate::recipe::detailed::own::<Data>(d, RECIPE.name())?;
    let speed = data.design_speed_mps;
    if (vx - speed).abs() > 1e-9 * speed.abs().max(1.0) {
        return Err(input(format!(
            "speed {vx} m/s: the γ* of a {} design bounds its loop at the design speed {speed} m/s only \
             (the range [{v_min}, {v_max}] m/s is verified for the delay margin, not for γ*)",
            RECIPE.name()
        )));
    }
    let params = d.spec.vehicle.resolve().map_err(bad_spec)?;
    let plant = ch6_plant(&params, speed)?;
    let gains = matrices(&d.data.gains, design)?;
    let Some(k) = gains.first() else {
        return Err(input("`gains`: no gain".into()));
    };
    let lambdas = DelaySweep::default().lambdas;
    let n = plant.a0.nrows();
    let values = (0..lambdas).map(|i| -1.0 + 2.0 * i as f64 / (lambdas - 1) as f64);
    let (lambda, system) = crate::recipe::detailed::worst_of(values, |&lambda| {
        let sys = lpvev_lpv::StateSpace::new(
            plant.a(lambda) + plant.b(lambda) * k,
            faer::Mat::identity(n, n),
            plant.c.clone(),
            faer::Mat::zeros(plant.c.nrows(), n),
        )?;
        Ok::<_, lpvev_lpv::LpvError>((sys.hinf_norm()?, sys))
    })
    .map_err(|e| input(e.to_string()))?
    .ok_or_else(|| input("no value of λ swept".into()))?;
    Ok(super::FrozenLoop {
        what: format!(
            "delay-free closed loop (A(λ) + B(λ) K, I, C, 0), τ = 0, at the design speed {speed} m/s and λ = \
             {lambda:+.2}, the worst of the design's tightness sweep's {lambdas} values of λ in [−1, 1]: the delayed \
             loop u = K x(t − τ) has no finite-dimensional realisation; γ* bounds the H∞ norm of the loop for every \
             τ ≤ τ_max = {} s, this one included",
            data.tau_max_s
        ),
        states: if n == 4 {
            ["e", "e_psi", "beta", "r"].map(String::from).to_vec()
        } else {
            names("x", n)
        },
        inputs: names("w", n),
        outputs: names("z", system.c().nrows()),
        system,
        vx,
        gamma: d.gamma,
    })
}

impl Recipe for DelayedFeedback {
    fn fmu_block(
        &self,
        any: &AnyDesign,
        design: &Path,
    ) -> Result<crate::fmu::block::Block, CliError> {
        Ok(crate::fmu::block::delayed_feedback(detailed(
            self, any, design,
        )?))
    }

    fn name(&self) -> &'static str {
        "delayed_feedback"
    }

    detailed_methods!();

    fn runs_with(&self) -> &'static str {
        "; a delayed_feedback design runs with simulate and export"
    }

    fn design(&self, spec: &DesignSpec) -> Result<AnyDesign, CliError> {
        let Some(s) = spec.recipe.settings::<Spec>() else {
            return Err(wrong_spec(spec, self));
        };
        let f = assemble(self, spec, certified(spec, s)?)?;
        Ok(AnyDesign::Detailed(Box::new(f)))
    }

    fn check_data(&self, d: &DetailedDesign) -> Result<(), String> {
        simulate::gain_of(d).map(|_| ()).map_err(field_message)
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
            extra: c.extra,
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
        let verified = lpvev_apps::ch6::scenario::SAMPLE_PERIOD;
        if let Some(t) = period.filter(|t| *t > verified) {
            return Err(refuse_period(d, design, format!(
                "its delay margin tau_max was verified with the state sampled every {}; a sample period of {} \
                 holds the input longer, a delay the certificate does not cover; run the gain at {} or faster",
                show_period(verified),
                show_period(t),
                show_period(verified)
            )));
        }
        let step = step(
            "static",
            period,
            format!(
                "static gain delta_f = sat(K x): nothing integrates; sampled every {} or faster, as the delay margin was verified",
                show_period(verified)
            ),
        );
        Ok(Exported {
            header: export::c_header(d)?,
            module: export::rust_module(d)?,
            step,
        })
    }

    fn campaign_metric(&self, _any: &AnyDesign) -> &'static str {
        "e_peak_m"
    }
}
