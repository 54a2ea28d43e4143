//! The replay loop every observer recipe shares: reads the log with its
//! column map, holds row `k`'s inputs over `[t_k, t_{k+1})`, advances the
//! observer by one exact step per interval ([`replay_with`]), counts the
//! rows outside the scheduling range and checks the pole-rate rule
//! ([`Limits`]); the book norms and the trace figure.  The columns and
//! metrics are listed in [`crate::replay`]'s module doc.

use std::fmt::Write as _;
use std::path::Path;

use lpvev_apps::metrics::{norm2, norm_inf, rms, sample_every};
use lpvev_apps::plot::{Figure, Panel, Series};
use serde_json::{json, Map, Value};

use crate::csv_log::{check_time, line_of_row, read_columns};
use crate::error::CliError;
use crate::lateral_acceleration::{remove_roll_gravity, roll_angle};
use crate::recipe::closed_loop::innovation_columns;
use crate::recipe::gnss::GnssSample;
use crate::recipe::measurements::{Sensed, MAX_OUTPUTS};
use crate::recipe::sample_rate::{OutsideRange, PoleRate, RangeMode};
use crate::recipe::sideslip::SideslipObserver;
use crate::spec::columns::{Columns, Roll};
use lpvev_lpv::model::Measurement;
use lpvev_rt::RtError;

/// Largest gap between two rows, in s (`crates/cli/SPECS.md`).
pub const MAX_GAP: f64 = 1.0;

/// The replayed signals, one entry per row.
pub struct Replay {
    /// Column names of `replay.csv`.
    pub columns: Vec<String>,
    /// Rows of `replay.csv`.
    pub rows: Vec<Vec<f64>>,
    /// `metrics.json`.
    pub metrics: Map<String, Value>,
    /// Warnings for stderr (each printed once): the pole-rate rule and the
    /// rows outside the scheduling range.
    pub warnings: Vec<String>,
}

/// What a replay checks the log against: the design's scheduling range,
/// its pole rate ([`crate::recipe::sample_rate`]) and whether the metrics include
/// the rows outside the range.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// `[v_min, v_max]` in m/s.
    pub range: (f64, f64),
    /// The pole-rate rule (`None`: not applicable).
    pub pole_rate: Option<PoleRate>,
    /// `--outside-range`.
    pub mode: RangeMode,
}

/// The book norms ([`book_norms`]) of `e` over the rows not in `skip`:
/// the 0.1-s sample instants of the whole log, those on a skipped row
/// left out.
fn book_norms_except(t: &[f64], e: &[f64], skip: &[bool]) -> (f64, f64) {
    let idx: Vec<f64> = (0..t.len()).map(|i| i as f64).collect();
    let s: Vec<f64> = sample_every(t, &idx, NORM_PERIOD)
        .into_iter()
        .skip(1)
        .map(|i| i as usize)
        .filter(|&i| !skip[i])
        .map(|i| e[i])
        .collect();
    (norm2(&s), norm_inf(&s))
}

/// The columns of a log read with its map, in SI: time, speed and yaw
/// rate, then the optional ones at `slot` (steering, yaw moment, sideslip
/// and yaw-rate references).
struct LogColumns {
    values: Vec<Vec<f64>>,
    slot: [Option<usize>; 4],
    /// The lateral acceleration (read only for an observer that measures
    /// it): corrected for the roll gravity from the map's roll column, or
    /// the reading as it is for an observer that corrects it online.
    ay: Option<Vec<f64>>,
    /// The measured roll rate, for an observer that corrects the lateral
    /// acceleration online ([`SideslipObserver::needs_roll_rate`]).
    p: Option<Vec<f64>>,
    /// The GNSS receiver's held lateral velocity and its latency, for an
    /// observer with a GNSS anchor ([`SideslipObserver::uses_gnss`]).
    gnss: Option<(Vec<f64>, f64)>,
}

impl LogColumns {
    /// The optional column `k` at row `i`.
    fn get(&self, k: usize, i: usize) -> Option<f64> {
        self.slot[k].map(|s| self.values[s][i])
    }
}

/// Reads the columns of `text` named by `cols` and checks the time stamps
/// and the gaps between rows (errors name the log, the row and the line);
/// `needs_ay`: the observer measures the lateral acceleration;
/// `roll_online`: it corrects it for the roll gravity itself from the
/// measured roll rate (the map's `[roll_rate]`, read as it is);
/// `needs_gnss`: it fuses the map's `[gnss]` receiver.
fn read_log(
    log: &Path,
    text: &str,
    cols: &Columns,
    needs_steering: bool,
    (needs_ay, roll_online, needs_gnss): (bool, bool, bool),
) -> Result<LogColumns, CliError> {
    let input = |message: String| CliError::Input {
        path: log.to_path_buf(),
        message,
    };
    let steering = match (&cols.steering, needs_steering) {
        (Some(c), _) => Some(c),
        (None, false) => None,
        (None, true) => return Err(CliError::Usage(
            "the design uses the measured steering angle: the column map needs a [steering] table"
                .into(),
        )),
    };
    let mut wanted = vec![
        (cols.time.name.as_str(), "time", cols.time.factor),
        (cols.speed.name.as_str(), "speed", cols.speed.factor),
        (
            cols.yaw_rate.name.as_str(),
            "yaw_rate",
            cols.yaw_rate.factor,
        ),
    ];
    let optional = [
        (steering, "steering"),
        (cols.yaw_moment.as_ref(), "yaw_moment"),
        (cols.ref_sideslip.as_ref(), "reference.sideslip"),
        (cols.ref_yaw_rate.as_ref(), "reference.yaw_rate"),
    ];
    let mut slot = [None; 4];
    for (k, (c, role)) in optional.iter().enumerate() {
        if let Some(c) = c {
            slot[k] = Some(wanted.len());
            wanted.push((c.name.as_str(), role, c.factor));
        }
    }
    let ay_col = match (&cols.lateral_acceleration, needs_ay) {
        (Some(c), true) => Some(c),
        (_, false) => None,
        (None, true) => return Err(CliError::Usage(
            "the design measures the lateral acceleration: the column map needs a [lateral_acceleration] table"
                .into(),
        )),
    };
    let n_core = wanted.len();
    if let Some(c) = ay_col {
        wanted.push((c.name.as_str(), "lateral_acceleration", c.factor));
        match (&cols.roll, roll_online) {
            (Some(Roll::Rate(c)), _) => wanted.push((c.name.as_str(), "roll_rate", c.factor)),
            (Some(Roll::Angle(c)), false) => {
                wanted.push((c.name.as_str(), "roll_angle", c.factor))
            }
            (_, true) => return Err(CliError::Usage(
                "the design corrects the lateral acceleration for the roll gravity online from a roll-rate \
                 gyro (kinematic_blend.roll_gravity): the column map needs a [roll_rate] table"
                    .into(),
            )),
            (None, false) => {}
        }
    }
    let gnss = match (&cols.gnss, needs_gnss) {
        (Some(g), true) => {
            wanted.push((g.column.name.as_str(), "gnss", g.column.factor));
            Some(g.latency)
        }
        (_, false) => None,
        (None, true) => return Err(CliError::Usage(
            "the design anchors its kinematic blend to a GNSS receiver (kinematic_blend.gnss): \
             the column map needs a [gnss] table (column, unit, latency)"
                .into(),
        )),
    };
    let mut values = read_columns(text, &wanted).map_err(|e| input(e.to_string()))?;
    let gnss = gnss.and_then(|latency| values.pop().map(|v| (v, latency)));
    let mut extra = values.split_off(n_core).into_iter();
    let mut ay = extra.next();
    let roll = extra.next();
    let p = match (&mut ay, roll) {
        (Some(_), Some(x)) if roll_online => Some(x),
        (Some(a), Some(x)) => {
            if let Some(r) = &cols.roll {
                let phi = roll_angle(r, &values[0], x, a);
                remove_roll_gravity(a, &phi);
            }
            None
        }
        _ => None,
    };
    let t = &values[0];
    check_time(t, |row| line_of_row(text, row)).map_err(|e| input(e.to_string()))?;
    for i in 0..t.len().saturating_sub(1) {
        let dt = t[i + 1] - t[i];
        if dt > MAX_GAP {
            return Err(input(format!(
                "row {} (line {}): gap of {dt} s to the next row exceeds {MAX_GAP} s",
                i + 1,
                line_of_row(text, i + 1)
            )));
        }
    }
    Ok(LogColumns {
        values,
        slot,
        ay,
        p,
        gnss,
    })
}

/// The columns of `replay.csv` (`kappa`: with `kappa_1ps`; `anchor`: a
/// blended observer, with `beta_observer_rad`).
fn output_columns(
    kappa: bool,
    anchor: bool,
    log: &LogColumns,
    outputs: &[Measurement],
) -> Vec<String> {
    let mut columns: Vec<String> = [
        "t_s",
        "vx_mps",
        "mz_nm",
        "delta_rad",
        "r_meas_radps",
        "h_s",
        "substeps",
        "beta_hat_rad",
        "r_hat_radps",
    ]
    .map(String::from)
    .to_vec();
    if anchor {
        columns.push("beta_observer_rad".into());
    }
    columns.extend(innovation_columns(outputs));
    if log.ay.is_some() {
        columns.push("ay_meas_mps2".into());
    }
    if log.p.is_some() {
        columns.extend(["p_meas_radps".into(), "ay_corrected_mps2".into()]);
    }
    if log.gnss.is_some() {
        columns.extend(["vy_gnss_mps".into(), "gnss_fresh".into()]);
    }
    if kappa {
        columns.push("kappa_1ps".into());
    }
    if log.slot[2].is_some() {
        columns.extend(["beta_ref_rad".into(), "beta_error_rad".into()]);
        if anchor {
            columns.push("beta_observer_error_rad".into());
        }
    }
    if log.slot[3].is_some() {
        columns.extend(["r_ref_radps".into(), "r_error_radps".into()]);
    }
    columns
}

/// The signals the metrics are computed from (the rows left out by
/// `--outside-range exclude` skipped, except in `eb_all`).
#[derive(Default)]
struct Errors {
    innov: Vec<f64>,
    eb: Vec<f64>,
    /// The inner observer's sideslip error of a blended observer.
    eo: Vec<f64>,
    er: Vec<f64>,
    bref: Vec<f64>,
    eb_all: Vec<f64>,
    steps_total: usize,
    steps_active: usize,
    intervals: Vec<f64>,
}

/// Steps `obs` over every row interval of the log: the rows of
/// `replay.csv` and the error signals.
fn step_rows(
    log: &Path,
    text: &str,
    data: &LogColumns,
    obs: &mut dyn SideslipObserver,
    kappa: bool,
    skip: &[bool],
) -> Result<(Vec<Vec<f64>>, Errors), CliError> {
    let (t, vx, r) = (&data.values[0], &data.values[1], &data.values[2]);
    let n = t.len();
    let mut rows = Vec::with_capacity(n);
    let mut e = Errors::default();
    for i in 0..n {
        let x = obs.estimate();
        let anchor = obs.anchor();
        let fresh = obs.gnss_fresh();
        let corrected = data
            .ay
            .as_ref()
            .and_then(|a| obs.corrected_ay(a[i]))
            .or(data.p.as_ref().map(|_| f64::NAN));
        let delta = data.get(0, i).unwrap_or(0.0);
        let mz = data.get(1, i).unwrap_or(0.0);
        let (h, steps) = if i + 1 < n {
            (t[i + 1] - t[i], 1usize)
        } else {
            (0.0, 0)
        };
        let sensed = Sensed {
            r: r[i],
            ay: data.ay.as_ref().map(|a| a[i]),
            p: data.p.as_ref().map(|p| p[i]),
            gnss: data.gnss.as_ref().and_then(|(v, latency)| {
                (i == 0 || v[i] != v[i - 1]).then_some(GnssSample {
                    lateral_velocity: v[i],
                    age: *latency,
                })
            }),
        };
        let failed = |err: RtError| CliError::Input {
            path: log.to_path_buf(),
            message: format!(
                "row {} (line {}): the observer step failed ({err:?})",
                i + 1,
                line_of_row(text, i + 1)
            ),
        };
        let (nu0, kappa0) = if steps > 0 {
            e.intervals.push(h);
            let (nu, k) = obs.advance(vx[i], mz, delta, &sensed, h).map_err(failed)?;
            if !skip[i] {
                e.steps_total += 1;
                e.steps_active += usize::from(k > 0.0);
            }
            (nu, k)
        } else {
            let p = obs.predicted(vx[i], mz, delta).map_err(failed)?;
            let y = sensed
                .pick::<MAX_OUTPUTS>(obs.outputs())
                .ok_or_else(|| failed(RtError::NonFinite))?;
            (core::array::from_fn(|k| y[k] - p[k]), 0.0)
        };
        let keep = !skip[i];
        let ny = obs.outputs().len();
        if keep {
            e.innov.push(nu0[0]);
        }
        let mut row = vec![t[i], vx[i], mz, delta, r[i], h, steps as f64, x[0], x[1]];
        row.extend(anchor);
        row.extend_from_slice(&nu0[..ny]);
        if let Some(a) = sensed.ay {
            row.push(a);
        }
        if let (Some(p), Some(c)) = (sensed.p, corrected) {
            row.extend([p, c]);
        }
        if let Some((v, _)) = &data.gnss {
            row.extend([v[i], f64::from(u8::from(fresh))]);
        }
        if kappa {
            row.push(kappa0);
        }
        if let Some(b) = data.get(2, i) {
            row.extend([b, b - x[0]]);
            row.extend(anchor.map(|a| b - a));
            e.eb_all.push(b - x[0]);
            if keep {
                e.eb.push(b - x[0]);
                e.eo.extend(anchor.map(|a| b - a));
                e.bref.push(b);
            }
        }
        if let Some(rr) = data.get(3, i) {
            row.extend([rr, rr - x[1]]);
            if keep {
                e.er.push(rr - x[1]);
            }
        }
        rows.push(row);
    }
    Ok((rows, e))
}

/// The error metrics of a replay (keys in [`crate::replay`]'s module doc).
fn error_metrics(
    m: &mut Map<String, Value>,
    data: &LogColumns,
    e: &Errors,
    kappa: bool,
    skip: &[bool],
) {
    let t = &data.values[0];
    let n = t.len();
    m.insert("rows".into(), json!(n));
    m.insert("duration_s".into(), json!(t[n - 1] - t[0]));
    m.insert("innovation_rms_radps".into(), json!(rms(&e.innov)));
    if kappa {
        m.insert(
            "switching_active_fraction".into(),
            json!(e.steps_active as f64 / e.steps_total.max(1) as f64),
        );
    }
    if data.slot[2].is_some() {
        m.insert("beta_error_rms_rad".into(), json!(rms(&e.eb)));
        m.insert(
            "beta_error_max_rad".into(),
            json!(e.eb.iter().fold(0.0f64, |a, x| a.max(x.abs()))),
        );
        m.insert("beta_ref_rms_rad".into(), json!(rms(&e.bref)));
        if !e.eo.is_empty() {
            m.insert("beta_observer_error_rms_rad".into(), json!(rms(&e.eo)));
            m.insert(
                "beta_observer_error_max_rad".into(),
                json!(e.eo.iter().fold(0.0f64, |a, x| a.max(x.abs()))),
            );
        }
        let (n2, ninf) = book_norms_except(t, &e.eb_all, skip);
        m.insert("beta_error_norm2_rad".into(), json!(n2));
        m.insert("beta_error_norm_inf_rad".into(), json!(ninf));
    }
    if data.slot[3].is_some() {
        m.insert("r_error_rms_radps".into(), json!(rms(&e.er)));
    }
}

/// Replays `text` through `obs` (which starts from its current `x̂`);
/// `needs_steering`: the observer's known input includes `δ`; `kappa`: the
/// observer has switching terms (a `kappa_1ps` column and the
/// `switching_active_fraction` metric).  Each row interval is one exact
/// step ([`SideslipObserver::advance`]).
pub fn replay_with(
    log: &Path,
    text: &str,
    cols: &Columns,
    obs: &mut dyn SideslipObserver,
    needs_steering: bool,
    kappa: bool,
    limits: Limits,
) -> Result<Replay, CliError> {
    let outputs = obs.outputs().to_vec();
    let needs_ay = outputs.contains(&Measurement::LateralAcceleration);
    let roll_online = needs_ay && obs.needs_roll_rate();
    let needs_gnss = obs.uses_gnss();
    let data = read_log(
        log,
        text,
        cols,
        needs_steering,
        (needs_ay, roll_online, needs_gnss),
    )?;
    let (t, vx) = (&data.values[0], &data.values[1]);
    let n = t.len();
    let outside = OutsideRange::count(t, vx, limits.range.0, limits.range.1);
    let skip: Vec<bool> = match limits.mode {
        RangeMode::Include => vec![false; n],
        RangeMode::Exclude => outside.mask.clone(),
    };
    let columns = output_columns(kappa, obs.anchor().is_some(), &data, &outputs);
    let (rows, errors) = step_rows(log, text, &data, obs, kappa, &skip)?;
    let mut m = Map::new();
    let mut warnings = Vec::new();
    error_metrics(&mut m, &data, &errors, kappa, &skip);
    m.extend(outside.metrics(limits.mode));
    warnings.extend(outside.warning("rows", limits.mode));
    if let Some(p) = &limits.pole_rate {
        let (pm, w) = crate::recipe::sample_rate::rate_metrics(p, &errors.intervals);
        m.extend(pm);
        warnings.extend(w);
    }
    Ok(Replay {
        columns,
        rows,
        metrics: m,
        warnings,
    })
}

/// The points of `pts` (increasing `x`) at least `period` apart: a legible
/// scatter of a noise-like signal.
pub(crate) fn every_period(
    pts: impl IntoIterator<Item = (f64, f64)>,
    period: f64,
) -> Vec<(f64, f64)> {
    let mut next = f64::NEG_INFINITY;
    pts.into_iter()
        .filter(|&(x, _)| {
            let keep = x >= next;
            if keep {
                next = x + period - 1e-9;
            }
            keep
        })
        .collect()
}

/// Sampling period of the book's error norms (Tables 2.1/2.2) `[s]`.
pub const NORM_PERIOD: f64 = 0.1;

/// The book's norms of an error trace `e(t)`: `(√Σₖ e(t_k)², maxₖ |e(t_k)|)`
/// over `t_k = t₀ + 0.1 k`, `k ≥ 1` (the sample at `t₀` is the initial
/// guess, the same for every observer).
pub fn book_norms(t: &[f64], e: &[f64]) -> (f64, f64) {
    let s: Vec<f64> = sample_every(t, e, NORM_PERIOD)
        .into_iter()
        .skip(1)
        .collect();
    (norm2(&s), norm_inf(&s))
}

/// CSV text of a table (shortest round-trip numbers).
pub fn csv_text(columns: &[String], rows: &[Vec<f64>]) -> String {
    let mut s = columns.join(",");
    s.push('\n');
    for r in rows {
        for (k, v) in r.iter().enumerate() {
            if k > 0 {
                s.push(',');
            }
            let _ = write!(s, "{v}");
        }
        s.push('\n');
    }
    s
}

/// The estimates against the log; `eps_y`: the dead-zone / boundary-layer
/// width of a sliding-mode observer (adds the residual panel with `±ε_y`).
/// The trace figure of a replay (`eps_y`: the dead-zone width of a
/// sliding-mode observer, drawn on the innovation panel).
pub fn figure(theorem: &str, rp: &Replay, eps_y: Option<f64>) -> Figure {
    let col = |name: &str| rp.columns.iter().position(|c| c == name);
    let series = |k: usize| rp.rows.iter().map(move |r| (r[0], r[k].to_degrees()));
    let mut beta = Panel::new("t [s]", "β [deg]").title("sideslip estimate");
    if let Some(k) = col("beta_ref_rad") {
        beta = beta.series(Series::line("β (reference)", series(k)));
    }
    match col("beta_observer_rad") {
        Some(k) => {
            beta = beta
                .series(Series::dashed("β̂ (kinematic blend)", series(7)))
                .series(Series::dashed("β̂ (observer alone)", series(k)));
        }
        None => beta = beta.series(Series::dashed("β̂ (observer)", series(7))),
    }
    let mut r = Panel::new("t [s]", "r [deg/s]")
        .title("yaw rate")
        .series(Series::line("r (measured)", series(4)))
        .series(Series::dashed("r̂ (observer)", series(8)));
    if let Some(k) = col("r_ref_radps") {
        r = r.series(Series::line("r (reference)", series(k)));
    }
    // The error panels against the log's reference, or the measured yaw
    // rate when the log has no reference.
    let r_truth = if col("r_ref_radps").is_some() {
        "r (reference)"
    } else {
        "r (measured)"
    };
    let mut fig = Figure::new(format!("{theorem} — log replay"))
        .comparison(beta, "β (reference)", "β̂ − β_ref [deg]")
        .comparison(r, r_truth, "r̂ − r [deg/s]");
    if let Some(eps) = eps_y {
        fig = fig.panel(
            Panel::new("t [s]", "e_y [deg/s]")
                .title("yaw-rate residual and the switching band ±ε_y")
                .series(Series::points(
                    "e_y = r − r̂ (every 0.1 s)",
                    every_period(series(col("innovation_radps").unwrap_or(9)), NORM_PERIOD),
                ))
                .hline(eps.to_degrees(), format!("+ε_y = {eps} rad/s"))
                .hline(-eps.to_degrees(), "−ε_y"),
        );
    }
    fig.panel(
        Panel::new("t [s]", "vx [m/s]")
            .title("speed (scheduling parameter)")
            .series(Series::line("vx", rp.rows.iter().map(|r| (r[0], r[1])))),
    )
}
