//! The benchmark as a `reproduce` experiment (`lpvev reproduce sideslip`):
//! the tables of every car, one figure per car (`fig_<car>`: the log on
//! which the chapter-1 observer's `r, a_y + blend` does worst, with the
//! estimates of `super::evaluate::TRACED`), the medians in `summary.json`
//! and two claims per car and recipe, the project's acceptance target: with the lateral
//! acceleration and the kinematic blend, and the same with the roll-rate
//! gyro's roll-gravity correction
//! (docs/theory/sideslip_benchmark.md#metrics).
//!
//! # summary.json keys
//!
//! | key | meaning |
//! |---|---|
//! | `<car>.<recipe>.<outputs>.median_rms_ratio` | median over the car's evaluation logs of the β RMS error ÷ the open-loop model's |
//! | `<car>.<recipe>.<outputs>.median_peak_ratio` | the same for the β peak error |
//! | `<car>.<recipe>.<outputs>.logs_passing` | logs with RMS ratio ≤ 0.7 and peak ratio ≤ 1 |
//! | `<car>.<recipe>.<outputs>.logs` | evaluation logs |
//!
//! `<car>` is `cr_vehicle3`, `sedan_c_class` or `commonroad_vehicle3`;
//! `<recipe>` `observer`, `sliding_mode_observer` or
//! `finite_frequency_observer`; `<outputs>` `yaw_rate`,
//! `yaw_rate_and_lateral_acceleration` or
//! `yaw_rate_and_lateral_acceleration_blended` (the observer blended with
//! the kinematics, docs/theory/kinematic_blend.md) or
//! `yaw_rate_lateral_acceleration_and_roll_rate_blended` (the same with the
//! lateral acceleration corrected for the roll gravity,
//! docs/theory/kinematic_blend.md#roll).
//!
//! The same keys under `identified_with_sideslip.<car>…` are the benchmark
//! with the model identified also on the navigation system's sideslip of
//! the identification log (the book's Step 2,
//! docs/theory/sideslip_benchmark.md#identification); its claims end in
//! `.identified_with_sideslip`.

use serde_json::{json, Map, Value};

use super::identify::Sideslip;
use super::table::{self, median, passes, rows_of, PEAK_RATIO_MAX, RMS_RATIO_MAX};
use super::{
    commonroad_benchmark, commonroad_dir, plant_benchmark, BenchmarkSettings, CarResult, Outputs,
    Recipe,
};
use crate::error::AppError;
use crate::output::{ChapterOutput, Claim};
use crate::plot::{Figure, Panel, Series};
use crate::RunOptions;

/// Runs the benchmark on the three cars (the same with `quick`: the runs
/// are short and the claims must not change).
pub fn run(_opts: &RunOptions) -> Result<ChapterOutput, AppError> {
    let mut out = ChapterOutput::new(
        "sideslip",
        "Sideslip observers on cars the design never saw: yaw rate alone, with the lateral acceleration and with a roll-rate gyro, against the identified open-loop model",
    );
    let mut md = String::from(
        "Every observer recipe, designed on the single-track model identified from one log, on the \
         other logs of the car; ratios to the identified open-loop model (docs/theory/sideslip_benchmark.md).\n\n",
    );
    let mut summary = Map::new();
    let mut figures = Vec::new();
    for identification in [Sideslip::None, Sideslip::Navigation] {
        let s = BenchmarkSettings {
            identification,
            ..BenchmarkSettings::default()
        };
        let cars = [
            plant_benchmark(&lpvev_vehicle::presets::cr_vehicle3(), &s)?,
            plant_benchmark(&lpvev_vehicle::presets::sedan_c_class(), &s)?,
            commonroad_benchmark(&commonroad_dir(), &s)?,
        ];
        let (tag, heading) = match identification {
            Sideslip::None => (
                "",
                "Identified from the yaw rate and the lateral acceleration",
            ),
            Sideslip::Navigation => (
                ".identified_with_sideslip",
                "Identified also on the navigation system's sideslip (the book's Step 2)",
            ),
        };
        md.push_str(&format!("### {heading}\n\n"));
        let mut by_car = Map::new();
        for car in &cars {
            md.push_str(&table::markdown(car));
            md.push('\n');
            by_car.insert(car.car.clone(), car_summary(car));
            runs_check(&mut out, car, tag);
            for recipe in Recipe::ALL {
                for outputs in [Outputs::KinematicBlend, Outputs::RollCorrectedBlend] {
                    out.claims.push(claim(car, recipe, outputs, tag));
                }
            }
        }
        match identification {
            Sideslip::None => {
                summary.extend(by_car);
                for car in &cars {
                    figures.extend(worst_log_figure(car));
                }
            }
            Sideslip::Navigation => {
                summary.insert("identified_with_sideslip".into(), Value::Object(by_car));
            }
        }
    }
    md.push_str(
        "### Figures\n\nPer car, the evaluation log on which the chapter-1 observer's `r, a_y + blend` has its \
         largest RMS ratio, with the same observer and the roll-rate gyro, and the recipes' GNSS anchor \
         (docs/theory/sideslip_benchmark.md#gnss).\n",
    );
    out.markdown = md;
    for (stem, fig) in &figures {
        out.add_figure(stem, fig)?;
    }
    out.summary = Value::Object(summary);
    Ok(out)
}

/// The figure of `car`'s log on which the chapter-1 observer's
/// `r, a_y + blend` has its largest RMS ratio: the true sideslip, the
/// identified open-loop model and the estimates of
/// [`super::evaluate::TRACED`], with their errors (`None` without rows).
fn worst_log_figure(car: &CarResult) -> Option<(String, Figure)> {
    let worst = rows_of(car, Recipe::Observer, Outputs::KinematicBlend)
        .into_iter()
        .max_by(|a, b| a.rms_ratio().total_cmp(&b.rms_ratio()))?;
    let tr = car.traces.iter().find(|t| t.log == worst.log)?;
    let t = &tr.t;
    let mrad = |b: &[f64]| b.iter().map(|v| 1e3 * v).collect::<Vec<f64>>();
    let mut panel = Panel::new("t [s]", "sideslip β [mrad]")
        .title(format!(
            "{}: RMS ratio {:.2} of the chapter-1 r, a_y blend, the worst of the car's logs",
            tr.log,
            worst.rms_ratio()
        ))
        .series(Series::trace("true sideslip", t, &mrad(&tr.beta_true)).colour(0))
        .series(
            Series::dashed(
                "identified model, L = 0",
                t.iter().copied().zip(mrad(&tr.open_loop)),
            )
            .colour(4),
        );
    for (k, (recipe, outputs, b)) in tr.estimates.iter().enumerate() {
        panel = panel.series(
            Series::trace(
                format!("{}, {}", recipe.name(), outputs.label()),
                t,
                &mrad(b),
            )
            .colour(1 + k),
        );
    }
    let fig = Figure::new(format!(
        "{}: sideslip on the log where the chapter-1 (r, a_y) blend does worst",
        car.car
    ))
    .comparison(panel, "true sideslip", "estimate − true β [mrad]");
    Some((format!("fig_{}", car.car), fig))
}

fn key(outputs: Outputs) -> &'static str {
    match outputs {
        Outputs::YawRate => "yaw_rate",
        Outputs::YawRateAndLateralAcceleration => "yaw_rate_and_lateral_acceleration",
        Outputs::KinematicBlend => "yaw_rate_and_lateral_acceleration_blended",
        Outputs::RollCorrectedBlend => "yaw_rate_lateral_acceleration_and_roll_rate_blended",
        Outputs::GnssFilter => "yaw_rate_lateral_acceleration_and_gnss_filtered",
        Outputs::GnssRollFilter => "yaw_rate_lateral_acceleration_roll_rate_and_gnss_filtered",
    }
}

fn car_summary(car: &CarResult) -> Value {
    let mut by_recipe = Map::new();
    for recipe in Recipe::ALL {
        let mut by_outputs = Map::new();
        for outputs in Outputs::ALL {
            let rows = rows_of(car, recipe, outputs);
            let mut rr: Vec<f64> = rows.iter().map(|r| r.rms_ratio()).collect();
            let mut pr: Vec<f64> = rows.iter().map(|r| r.peak_ratio()).collect();
            by_outputs.insert(
                key(outputs).into(),
                json!({
                    "median_rms_ratio": median(&mut rr),
                    "median_peak_ratio": median(&mut pr),
                    "logs_passing": rows.iter().filter(|r| passes(r)).count(),
                    "logs": rows.len(),
                }),
            );
        }
        by_recipe.insert(recipe.name().into(), Value::Object(by_outputs));
    }
    Value::Object(by_recipe)
}

/// The check that every recipe and set of outputs ran on `car`: at least
/// one evaluation log each, every ratio finite (no estimate diverged).
fn runs_check(out: &mut ChapterOutput, car: &CarResult, tag: &str) {
    let mut logs = 0;
    let mut bad = Vec::new();
    for recipe in Recipe::ALL {
        for outputs in Outputs::ALL {
            let rows = rows_of(car, recipe, outputs);
            logs += rows.len();
            let finite = rows
                .iter()
                .all(|r| r.rms_ratio().is_finite() && r.peak_ratio().is_finite());
            if rows.is_empty() || !finite {
                bad.push(format!("{}/{}", recipe.name(), key(outputs)));
            }
        }
    }
    out.check(
        format!("{}_every_observer_runs{}", car.car, tag.replace('.', "_")),
        bad.is_empty(),
        if bad.is_empty() {
            format!("{logs} runs (recipe × outputs × log), every β error ratio finite")
        } else {
            format!("no log or a non-finite ratio: {}", bad.join(", "))
        },
    );
}

/// The acceptance target of `recipe` with the blended `outputs` on `car`,
/// as a claim: every log with RMS ratio ≤ 0.7 and peak ratio ≤ 1; `tag`
/// ends the claim's id (the identification).
fn claim(car: &CarResult, recipe: Recipe, outputs: Outputs, tag: &str) -> Claim {
    let rows = rows_of(car, recipe, outputs);
    let (suffix, with) = match outputs {
        Outputs::RollCorrectedBlend => (
            ".roll_rate",
            "the lateral acceleration corrected for the roll gravity by a roll-rate gyro and the kinematic blend",
        ),
        _ => ("", "the lateral acceleration and the kinematic blend"),
    };
    let pass = rows.iter().filter(|r| passes(r)).count();
    let worst = |f: &dyn Fn(&super::Row) -> f64| {
        rows.iter().map(|r| f(r)).fold(f64::NEG_INFINITY, f64::max)
    };
    Claim {
        id: format!("sideslip.{}.{}.acceptance{suffix}{tag}", car.car, recipe.name()),
        claim: format!(
            "on {}{}, the {} with {with} has a β RMS error ≤ {RMS_RATIO_MAX}× and a β peak error ≤ {PEAK_RATIO_MAX}× the identified open-loop model's on every evaluation log (acceptance target of the project)",
            car.car,
            if tag.is_empty() {
                ""
            } else {
                " (model identified also on the navigation system's sideslip)"
            },
            recipe.name()
        ),
        numbers: format!(
            "{pass}/{} logs within both ratios; worst ratios: RMS {:.3}, peak {:.3}",
            rows.len(),
            worst(&|r| r.rms_ratio()),
            worst(&|r| r.peak_ratio())
        ),
        reproduced: !rows.is_empty() && pass == rows.len(),
    }
}
