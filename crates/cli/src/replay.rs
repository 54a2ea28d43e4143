//! `lpvev replay LOG.csv --design design.json --map columns.toml -o RUN/`:
//! runs a design's observer (the `lpvev-rt` step, [`crate::recipe::bicycle::online`]) on a
//! recorded log, real or simulated.  A `sliding_mode_observer` design runs
//! the chapter-2 observer ([`crate::recipe::sliding_mode_observer::online`], same loop, the steering
//! column required); a `fault_detector` design runs the chapter-4 detector
//! instead ([`crate::recipe::fault_detector::replay`]); the controller designs of
//! chapters 5–7 are refused by name (exit 2).
//!
//! The column map ([`crate::spec::columns`]) names the time, yaw-rate,
//! speed and steering columns and their units; values are converted to SI
//! once, on reading.  The inputs of row `k` are held over `[t_k, t_{k+1})`,
//! the scheduling frozen at row `k`'s speed, and the observer advanced by
//! one exact zero-order-hold step over `h_k = t_{k+1} − t_k`
//! (`lpvev_rt::observer::Observer::step_exact`,
//! `lpvev_rt::sliding_mode::SlidingModeObserver::step_exact`; the rule,
//! the pole-rate warning and the scheduling-range count are in
//! `crates/cli/SPECS.md`, "Stepping, sample rate and scheduling range");
//! the estimate written on row `k` is `x̂(t_k)` (zero on the first row),
//! *before* row `k`'s inputs are used.
//!
//! `RUN/replay.csv` columns: `t_s, vx_mps, mz_nm, delta_rad, r_meas_radps,
//! h_s, substeps, beta_hat_rad, r_hat_radps, innovation_radps` (`h_s` =
//! `h_k`, `substeps` = 1, 0 on the last row; the innovation `y − C x̂ − D u`
//! of the yaw rate before the step; a design with a kinematic blend,
//! `crate::recipe::kinematic`, writes the blend's `β̂` as `beta_hat_rad`
//! and its observer's own after it as `beta_observer_rad`), for a design that measures the
//! lateral acceleration `innovation_ay_mps2` and `ay_meas_mps2` (the
//! column map's `[lateral_acceleration]`, less `g sin φ` with a roll
//! column; with the online roll correction `p_meas_radps,
//! ay_corrected_mps2`), for a design with a GNSS anchor
//! (`crate::recipe::gnss`) `vy_gnss_mps` (the map's `[gnss]` column) and
//! `gnss_fresh` (1 while the receiver anchors the estimate of the row,
//! else 0), for a sliding-mode
//! observer `kappa_1ps` (the switching gain `κ` of (2.16) at that step, 0
//! inside the dead zone), then `beta_ref_rad,
//! beta_error_rad` (and `beta_observer_error_rad` of a blended design) and
//! `r_ref_radps, r_error_radps` when the map has references.  Also `metrics.json`, `design.json`, `columns.toml`,
//! `run.json` and `traces.svg`/`.png`.
//!
//! # metrics.json keys
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `rows` | data rows | — |
//! | `duration_s` | last minus first time stamp | s |
//! | `innovation_rms_radps` | RMS of the innovation | rad/s |
//! | `beta_error_rms_rad`, `beta_error_max_rad` | RMS / max of β_ref − β̂ (with a reference) | rad |
//! | `beta_ref_rms_rad` | RMS of β_ref (scale of the error) | rad |
//! | `beta_observer_error_rms_rad`, `beta_observer_error_max_rad` | a blended design: RMS / max of β_ref − `beta_observer_rad`, the observer without the blend (with a reference) | rad |
//! | `beta_error_norm2_rad`, `beta_error_norm_inf_rad` | the norms of Tables 2.1/2.2 of β_ref − β̂: `√Σₖ e(t_k)²`, `maxₖ \|e(t_k)\|` at `t_k = t₀ + 0.1 k` s, `k ≥ 1` (with a reference) | rad |
//! | `switching_active_fraction` | sliding-mode observer: share of steps with `κ > 0` | — |
//! | `r_error_rms_radps` | RMS of r_ref − r̂ (with a reference) | rad/s |
//! | `outside_range_rows`, `outside_range_fraction`, `outside_range_time_s` | rows with the speed outside the design range (or ≤ 0), their share, `Σ h_k` over them | —, —, s |
//! | `outside_range` | `include` or `exclude`: whether the error metrics above include those rows | — |
//! | `fastest_pole_1ps`, `max_sample_period_s` | observer designs: `\|λ\|max` of the frozen error dynamics and `h_max = 1/\|λ\|max` | 1/s, s |
//! | `largest_interval_s`, `intervals_above_max_sample_period` | the largest `h_k`; the intervals with `h_k > h_max` | s, — |

use std::path::Path;
use std::process::ExitCode;

use serde_json::{json, Value};

use crate::error::CliError;
use crate::output_dir::Guard;
use crate::recipe::design_file::AnyDesign;
use crate::recipe::log_replay::csv_text;
use crate::recipe::{ReplayInput, Replayed};
use crate::simulate::RunArgs;
use crate::spec::columns::{ColumnMap, Columns};
use crate::spec::{in_file, read_toml};

/// The replay of a bicycle design (the observer designs of chapter 1).
#[cfg(test)]
pub use crate::recipe::bicycle::replay;

/// Errors (naming the map file and its `steering` field) when the design
/// `any` needs the steering angle and the column map `cols` read from
/// `map` has no `[steering]` table.
pub fn check_map(map: &Path, cols: &Columns, any: &AnyDesign) -> Result<(), CliError> {
    let needs = match any {
        AnyDesign::Bicycle(d) => crate::recipe::bicycle::uses_steering(d),
        AnyDesign::Detailed(d) => any.recipe().replay_needs_steering(&d.spec.recipe),
    };
    if needs && cols.steering.is_none() {
        return Err(CliError::Spec {
            path: map.to_path_buf(),
            source: crate::spec::SpecError::field(
                "steering",
                "(missing)",
                "the design uses the steering angle: add a [steering] table naming its column",
            ),
        });
    }
    Ok(())
}

/// Runs the subcommand.
#[allow(clippy::too_many_arguments)] // one per command-line option
pub fn run(
    log: &Path,
    design: &Path,
    map: &Path,
    out: &Path,
    args: RunArgs,
    json: bool,
    quiet: bool,
    allow_uncertified: bool,
) -> Result<ExitCode, CliError> {
    let RunArgs {
        recipe: options,
        outside_range: mode,
    } = args;
    let guard = Guard::new(out, &[log, design, map])?;
    guard.check_folder()?;
    let any = AnyDesign::read(design)?;
    let integrity = crate::integrity::verify(design, &any, allow_uncertified)?;
    options.validate()?;
    let spec: ColumnMap = read_toml(map)?;
    let cols = spec.resolve().map_err(in_file(map))?;
    check_map(map, &cols, &any)?;
    let text = crate::spec::read_text(log)?;
    let progress = crate::progress::spinner(quiet, "replaying");
    let input = ReplayInput {
        log,
        text: &text,
        cols: &cols,
        mode,
        design,
    };
    let Replayed { replay: rp, figure } = any.recipe().replay(&input, &any, &options)?;
    let design_json = any.to_json_vec()?;
    let mut files: Vec<(String, Vec<u8>)> = vec![
        (
            "replay.csv".into(),
            csv_text(&rp.columns, &rp.rows).into_bytes(),
        ),
        (
            "metrics.json".into(),
            serde_json::to_vec_pretty(&Value::Object(rp.metrics.clone()))?,
        ),
        ("design.json".into(), design_json),
        (
            "columns.toml".into(),
            std::fs::read(map).map_err(|source| CliError::Read {
                path: map.to_path_buf(),
                source,
            })?,
        ),
        (
            "run.json".into(),
            serde_json::to_vec_pretty(&json!({
                "command": "replay",
                "log": log.display().to_string(),
                "design": design.display().to_string(),
                "map": map.display().to_string(),
                "design_integrity": integrity.record(allow_uncertified),
                "software": format!("lpvev {}", env!("CARGO_PKG_VERSION")),
            }))?,
        ),
    ];
    files.extend(crate::simulate::figure_files(figure.0, &figure.1)?);
    guard.write_folder("replay", &files)?;
    progress.finish_and_clear();
    if !quiet {
        for w in &rp.warnings {
            eprintln!("{w}");
        }
    }
    crate::simulate::print_metrics(&rp.metrics, out, json, quiet);
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recipe::design_file::BicycleDesign;
    use crate::recipe::log_replay::every_period;
    use crate::recipe::sample_rate::RangeMode;
    use crate::spec::columns::Column;
    use proptest::prelude::*;
    use std::sync::OnceLock;

    fn design() -> &'static BicycleDesign {
        static D: OnceLock<BicycleDesign> = OnceLock::new();
        D.get_or_init(|| {
            let spec =
                toml::from_str(include_str!("../../../examples/ch1_observer.toml")).expect("spec");
            crate::design::design(&spec).expect("design")
        })
    }

    fn cols() -> Columns {
        let c = |name: &str, factor| Column {
            name: name.into(),
            factor,
        };
        Columns {
            time: c("t", 1.0),
            yaw_rate: c("r", 1.0),
            speed: c("v", 1.0),
            steering: Some(c("d", 1.0)),
            yaw_moment: None,
            ref_sideslip: Some(c("b", 1.0)),
            ref_yaw_rate: None,
            lateral_acceleration: None,
            roll: None,
            gnss: None,
        }
    }

    #[test]
    fn a_constant_steer_log_converges_to_the_model_steady_state() {
        // Independent truth: the steady state x = −A⁻¹ E δ of the linear
        // bicycle model at the log's speed (here a vertex speed, where
        // A(η) = A_j exactly); the observer fed that model's yaw rate
        // converges to the same β.
        let d = design();
        let v = d.scheduling.v_max_mps;
        let a = &d.data.vertices[0].a;
        let e: Vec<f64> = d.data.vertices[0].b.iter().map(|r| r[1]).collect();
        let delta = 0.02;
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        let beta = -(a[1][1] * e[0] - a[0][1] * e[1]) * delta / det;
        let r = -(-a[1][0] * e[0] + a[0][0] * e[1]) * delta / det;
        let mut text = String::from("t,r,v,d,b\n");
        for k in 0..300 {
            text.push_str(&format!("{},{r},{v},{delta},{beta}\n", k as f64 * 0.01));
        }
        let rp = replay(Path::new("log.csv"), &text, &cols(), d, RangeMode::Include).unwrap();
        let last = rp.rows.last().unwrap();
        assert!(
            (last[7] - beta).abs() < 1e-9 * (1.0 + beta.abs()),
            "{} vs {beta}",
            last[7]
        );
        assert!((last[8] - r).abs() < 1e-9, "{} vs {r}", last[8]);
    }

    #[test]
    fn every_period_keeps_one_point_per_period() {
        let pts: Vec<(f64, f64)> = (0..=100).map(|k| (0.01 * k as f64, k as f64)).collect();
        let kept = every_period(pts, 0.1);
        let ys: Vec<f64> = kept.iter().map(|p| p.1).collect();
        assert_eq!(ys, (0..=10).map(|k| 10.0 * k as f64).collect::<Vec<_>>());
        // Irregular spacing: each kept point is ≥ 0.1 after the last kept.
        let kept = every_period(
            [
                (0.0, 0.0),
                (0.05, 1.0),
                (0.12, 2.0),
                (0.2, 3.0),
                (0.23, 4.0),
            ],
            0.1,
        );
        assert_eq!(
            kept.iter().map(|p| p.1).collect::<Vec<_>>(),
            vec![0.0, 2.0, 4.0]
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn arbitrary_numeric_logs_never_panic(rows in proptest::collection::vec(
            (any::<f64>(), -1e6f64..1e6, any::<f64>(), any::<f64>(), any::<f64>()), 0..40)) {
            let mut text = String::from("t,r,v,d,b\n");
            for (t, r, v, dl, b) in &rows {
                text.push_str(&format!("{t},{r},{v},{dl},{b}\n"));
            }
            let _ = replay(Path::new("log.csv"), &text, &cols(), design(), RangeMode::Include);
        }

        #[test]
        fn increasing_logs_with_wild_values_give_finite_estimates_or_an_error(
            steps in proptest::collection::vec((1e-4f64..0.5, -1e3f64..1e3, -50f64..100.0, -1e2f64..1e2), 2..60)) {
            let mut text = String::from("t,r,v,d,b\n");
            let mut t = 0.0;
            for (dt, r, v, dl) in &steps {
                text.push_str(&format!("{t},{r},{v},{dl},0\n"));
                t += dt;
            }
            if let Ok(rp) = replay(Path::new("log.csv"), &text, &cols(), design(), RangeMode::Include) {
                prop_assert!(rp.rows.iter().flatten().all(|x| x.is_finite()));
            }
        }
    }
}
