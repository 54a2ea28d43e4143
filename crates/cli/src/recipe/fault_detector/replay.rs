//! `lpvev replay LOG.csv --design design.json --map columns.toml -o RUN/
//! [--threshold J_TH] [--warmup T]` with a `fault_detector` design: runs
//! the chapter-4 detector ([`crate::recipe::fault_detector::online`], the `lpvev-rt`
//! blocks) on a recorded log.
//!
//! The column map needs `[time]`, `[speed]`, `[yaw_rate]` and `[steering]`
//! (the *commanded* road-wheel angle, e.g. `delta_cmd_rad` of a simulated
//! trace; it goes through the design vehicle's nominal actuator model).
//! Row `k` is evaluated with `x̂(t_k)` (zero on the first row), then `x̂` is
//! propagated exactly (ZOH) to `t_{k+1}` with row `k`'s inputs held.  The
//! warm-up counts the rows with `t < t₀ + warmup`.  Without `--threshold`
//! the detector never alarms (`J_th = +∞`) and `J(t)` is reported, e.g. to
//! calibrate a threshold on fault-free logs.
//!
//! `RUN/replay.csv` columns: `t_s, vx_mps, delta_cmd_rad, delta_model_rad,
//! r_meas_radps, r_hat_radps, residual_radps, j_rad2ps2, alarm`.  Also
//! `metrics.json`, `design.json`, `columns.toml`, `run.json` and
//! `detector.svg`/`.png` (`J(t)` with the threshold and the alarm time).
//!
//! # metrics.json keys (fault detector)
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `rows` | data rows | — |
//! | `duration_s` | last minus first time stamp | s |
//! | `threshold` | `J_th` (`null`: none) | (rad/s)² |
//! | `warmup_s` | warm-up | s |
//! | `max_j` | largest `J` after the warm-up | (rad/s)² |
//! | `residual_rms_radps` | RMS of the residual | rad/s |
//! | `first_alarm_s` | time of the first alarm (`null`: none) | s |
//! | `alarm_fraction` | share of rows in alarm | — |
//! | `outside_range_rows`, `outside_range_fraction`, `outside_range_time_s`, `outside_range` | rows with the speed outside the design range (or ≤ 0), their share and time; with `exclude` they are left out of `residual_rms_radps` and `alarm_fraction` (`crates/cli/SPECS.md`) | —, —, s, — |

use std::path::Path;

use lpvev_apps::metrics::rms;
use lpvev_apps::plot::{Figure, Panel, Series};
use serde_json::{json, Map, Value};

use crate::csv_log::{check_time, line_of_row, read_columns};
use crate::error::CliError;
use crate::recipe::design_file::DetailedDesign;
use crate::recipe::fault_detector::online::{actuator_of, OnlineDetector};
use crate::recipe::log_replay::Replay;
use crate::recipe::sample_rate::{OutsideRange, RangeMode};
use crate::spec::columns::Columns;

/// Largest gap between two rows `[s]`.
const MAX_GAP: f64 = 1.0;

/// The detector settings of `--threshold` and `--warmup`.
pub use super::Options as DetectorArgs;

/// Column names of `replay.csv` for a detector.
pub const COLUMNS: [&str; 9] = [
    "t_s",
    "vx_mps",
    "delta_cmd_rad",
    "delta_model_rad",
    "r_meas_radps",
    "r_hat_radps",
    "residual_radps",
    "j_rad2ps2",
    "alarm",
];

/// Replays `text` (the log read from `log`) through the detector of `d`.
pub fn replay(
    log: &Path,
    text: &str,
    cols: &Columns,
    d: &DetailedDesign,
    args: DetectorArgs,
    mode: RangeMode,
) -> Result<Replay, CliError> {
    args.validate()?;
    let input = |message: String| CliError::Input {
        path: log.to_path_buf(),
        message,
    };
    let steering = cols.steering.as_ref().ok_or_else(|| {
        CliError::Usage(
            "a fault_detector design needs the commanded road-wheel angle: the column map needs a [steering] table"
                .into(),
        )
    })?;
    let wanted = [
        (cols.time.name.as_str(), "time", cols.time.factor),
        (cols.speed.name.as_str(), "speed", cols.speed.factor),
        (
            cols.yaw_rate.name.as_str(),
            "yaw_rate",
            cols.yaw_rate.factor,
        ),
        (steering.name.as_str(), "steering", steering.factor),
    ];
    let v = read_columns(text, &wanted).map_err(|e| input(e.to_string()))?;
    let (t, vx, r, delta) = (&v[0], &v[1], &v[2], &v[3]);
    check_time(t, |row| line_of_row(text, row)).map_err(|e| input(e.to_string()))?;
    let n = t.len();
    let outside = OutsideRange::count(t, vx, d.scheduling.v_min_mps, d.scheduling.v_max_mps);
    let keep = |i: usize| mode == RangeMode::Include || !outside.mask[i];
    let warmup_rows = t.iter().filter(|&&x| x < t[0] + args.warmup).count() as u64;
    let mut det = OnlineDetector::new(
        d,
        args.threshold.unwrap_or(f64::INFINITY),
        warmup_rows,
        actuator_of(d)?,
    )?;
    let mut rows = Vec::with_capacity(n);
    let (mut res, mut max_j, mut first_alarm, mut alarms) = (vec![], 0.0f64, None, 0usize);
    for i in 0..n {
        let h = if i + 1 < n {
            let dt = t[i + 1] - t[i];
            if dt > MAX_GAP {
                return Err(input(format!(
                    "row {} (line {}): gap of {dt} s to the next row exceeds {MAX_GAP} s",
                    i + 1,
                    line_of_row(text, i + 1)
                )));
            }
            dt
        } else {
            0.0
        };
        let s = det.step(delta[i], r[i], vx[i], h).map_err(|e| {
            input(format!(
                "row {} (line {}): the detector step failed ({e:?})",
                i + 1,
                line_of_row(text, i + 1)
            ))
        })?;
        if keep(i) {
            res.push(s.residual);
        }
        if (i as u64) >= warmup_rows {
            max_j = max_j.max(s.j);
        }
        if s.alarm {
            alarms += usize::from(keep(i));
            first_alarm.get_or_insert(t[i]);
        }
        rows.push(vec![
            t[i],
            vx[i],
            delta[i],
            s.delta,
            r[i],
            s.r_hat,
            s.residual,
            s.j,
            f64::from(u8::from(s.alarm)),
        ]);
    }
    let mut m = Map::new();
    m.insert("rows".into(), json!(n));
    m.insert("duration_s".into(), json!(t[n - 1] - t[0]));
    m.insert("threshold".into(), json!(args.threshold));
    m.insert("warmup_s".into(), json!(args.warmup));
    m.insert("max_j".into(), json!(max_j));
    m.insert("residual_rms_radps".into(), json!(rms(&res)));
    m.insert("first_alarm_s".into(), json!(first_alarm));
    let counted = (0..n).filter(|&i| keep(i)).count();
    m.insert(
        "alarm_fraction".into(),
        json!(alarms as f64 / counted.max(1) as f64),
    );
    m.extend(outside.metrics(mode));
    Ok(Replay {
        columns: COLUMNS.map(String::from).to_vec(),
        rows,
        metrics: m,
        warnings: outside.warning("rows", mode).into_iter().collect(),
    })
}

/// `J(t)` with the threshold and the alarm time, the residual, the yaw
/// rate and the speed.  `rows` have the [`COLUMNS`] layout (the first
/// column is the time); `fault` marks a known fault onset.
pub fn figure(
    title: &str,
    rows: &[Vec<f64>],
    threshold: Option<f64>,
    first_alarm: Option<f64>,
    fault: Option<f64>,
) -> Figure {
    let series = |k: usize| rows.iter().map(move |r| (r[0], r[k]));
    let mut j = Panel::new("t [s]", "J [(rad/s)²]")
        .title("residual evaluation J(t) = mean Rₑ²")
        .series(Series::line("J(t)", series(7)));
    if let Some(th) = threshold {
        j = j.hline(th, format!("threshold J_th = {th:.3e}"));
    }
    if let Some(ta) = first_alarm {
        j = j.vline(ta, format!("alarm at {ta:.2} s"));
    }
    if let Some(tf) = fault {
        j = j.vline(tf, format!("fault at {tf:.2} s"));
    }
    Figure::new(format!("{title} — fault detection"))
        .panel(j)
        .panel(
            Panel::new("t [s]", "Rₑ [rad/s]")
                .title("residual Rₑ = r − r̂")
                .series(Series::line("Rₑ", series(6))),
        )
        .panel(
            Panel::new("t [s]", "r [deg/s]")
                .title("yaw rate: measured and detector estimate")
                .series(Series::line(
                    "r (measured)",
                    rows.iter().map(|r| (r[0], r[4].to_degrees())),
                ))
                .series(Series::dashed(
                    "r̂ (detector)",
                    rows.iter().map(|r| (r[0], r[5].to_degrees())),
                )),
        )
        .panel(
            Panel::new("t [s]", "vx [m/s]")
                .title("speed (scheduling parameter)")
                .series(Series::line("vx", series(1))),
        )
}

/// `first_alarm_s` of the metrics.
pub fn first_alarm(m: &Map<String, Value>) -> Option<f64> {
    m.get("first_alarm_s").and_then(Value::as_f64)
}
