//! `lpvev replay LOG.csv --design design.json --map columns.toml -o RUN/`:
//! runs a design's observer (the `lpvev-rt` step, [`crate::online`]) on a
//! recorded log, real or simulated.  A `sliding_mode_observer` design runs
//! the chapter-2 observer ([`crate::online_smo`], same loop, the steering
//! column required); a `fault_detector` design runs the chapter-4 detector
//! instead ([`crate::replay_detector`]); the controller designs of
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
//! `h_k`, `substeps` = 1, 0 on the last row; the innovation `y − C x̂`
//! before the step), for a sliding-mode
//! observer `kappa_1ps` (the switching gain `κ` of (2.16) at that step, 0
//! inside the dead zone), then `beta_ref_rad,
//! beta_error_rad` and `r_ref_radps, r_error_radps` when the map has
//! references.  Also `metrics.json`, `design.json`, `columns.toml`,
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
//! | `beta_error_norm2_rad`, `beta_error_norm_inf_rad` | the norms of Tables 2.1/2.2 of β_ref − β̂: `√Σₖ e(t_k)²`, `maxₖ \|e(t_k)\|` at `t_k = t₀ + 0.1 k` s, `k ≥ 1` (with a reference) | rad |
//! | `switching_active_fraction` | sliding-mode observer: share of steps with `κ > 0` | — |
//! | `r_error_rms_radps` | RMS of r_ref − r̂ (with a reference) | rad/s |
//! | `outside_range_rows`, `outside_range_fraction`, `outside_range_time_s` | rows with the speed outside the design range (or ≤ 0), their share, `Σ h_k` over them | —, —, s |
//! | `outside_range` | `include` or `exclude`: whether the error metrics above include those rows | — |
//! | `fastest_pole_1ps`, `max_sample_period_s` | observer designs: `\|λ\|max` of the frozen error dynamics and `h_max = 1/\|λ\|max` | 1/s, s |
//! | `largest_interval_s`, `intervals_above_max_sample_period` | the largest `h_k`; the intervals with `h_k > h_max` | s, — |

use std::fmt::Write as _;
use std::path::Path;
use std::process::ExitCode;

use lpvev_apps::metrics::{norm2, norm_inf, rms, sample_every};
use lpvev_apps::plot::{Figure, Panel, Series};
use serde_json::{json, Map, Value};

use crate::csv_log::{check_time, line_of_row, read_columns};
use crate::design_file::{not_applicable, AnyDesign, DesignFile};
use crate::error::CliError;
use crate::online::{OnlineObserver, SideslipObserver};
use crate::online_smo::OnlineSmo;
use crate::output_dir::Guard;
use crate::replay_detector::DetectorArgs;
use crate::sample_rate::{OutsideRange, PoleRate, RangeMode};
use crate::spec::columns::{ColumnMap, Columns};
use crate::spec::design::{RecipeSpec, SteeringInput};
use crate::spec::{in_file, read_toml};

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

fn uses_steering(d: &DesignFile) -> bool {
    matches!(
        d.spec.recipe,
        RecipeSpec::Observer {
            steering: SteeringInput::Known,
            ..
        } | RecipeSpec::FiniteFrequencyObserver { .. }
    )
}

/// What a replay checks the log against: the design's scheduling range,
/// its pole rate ([`crate::sample_rate`]) and whether the metrics include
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

/// Replays `text` (the log read from `log`) with the map `cols` through
/// the observer of `d`.
pub fn replay(
    log: &Path,
    text: &str,
    cols: &Columns,
    d: &DesignFile,
    mode: RangeMode,
) -> Result<Replay, CliError> {
    let mut obs = OnlineObserver::new(d)?;
    let limits = Limits {
        range: (d.scheduling.v_min_mps, d.scheduling.v_max_mps),
        pole_rate: crate::sample_rate::of_block(d),
        mode,
    };
    replay_with(log, text, cols, &mut obs, uses_steering(d), false, limits)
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
    let v = read_columns(text, &wanted).map_err(|e| input(e.to_string()))?;
    let (t, vx, r) = (&v[0], &v[1], &v[2]);
    check_time(t, |row| line_of_row(text, row)).map_err(|e| input(e.to_string()))?;
    let get = |k: usize, i: usize| slot[k].map(|s| v[s][i]);
    let n = t.len();
    for i in 0..n.saturating_sub(1) {
        let dt = t[i + 1] - t[i];
        if dt > MAX_GAP {
            return Err(input(format!(
                "row {} (line {}): gap of {dt} s to the next row exceeds {MAX_GAP} s",
                i + 1,
                line_of_row(text, i + 1)
            )));
        }
    }
    let outside = OutsideRange::count(t, vx, limits.range.0, limits.range.1);
    let skip: Vec<bool> = match limits.mode {
        RangeMode::Include => vec![false; n],
        RangeMode::Exclude => outside.mask.clone(),
    };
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
        "innovation_radps",
    ]
    .map(String::from)
    .to_vec();
    if kappa {
        columns.push("kappa_1ps".into());
    }
    if slot[2].is_some() {
        columns.extend(["beta_ref_rad".into(), "beta_error_rad".into()]);
    }
    if slot[3].is_some() {
        columns.extend(["r_ref_radps".into(), "r_error_radps".into()]);
    }
    let mut rows = Vec::with_capacity(n);
    let (mut innov, mut eb, mut er, mut bref) = (vec![], vec![], vec![], vec![]);
    let mut eb_all = Vec::new();
    let (mut steps_total, mut steps_active) = (0usize, 0usize);
    let mut intervals = Vec::with_capacity(n);
    for i in 0..n {
        let x = obs.estimate();
        let delta = get(0, i).unwrap_or(0.0);
        let mz = get(1, i).unwrap_or(0.0);
        let (h, steps) = if i + 1 < n {
            (t[i + 1] - t[i], 1usize)
        } else {
            (0.0, 0)
        };
        let (nu0, kappa0) = if steps > 0 {
            intervals.push(h);
            let (nu, k) = obs.advance(vx[i], mz, delta, r[i], h).map_err(|e| {
                input(format!(
                    "row {} (line {}): the observer step failed ({e:?})",
                    i + 1,
                    line_of_row(text, i + 1)
                ))
            })?;
            if !skip[i] {
                steps_total += 1;
                steps_active += usize::from(k > 0.0);
            }
            (nu, k)
        } else {
            (r[i] - obs.output(), 0.0)
        };
        let keep = !skip[i];
        if keep {
            innov.push(nu0);
        }
        let mut row = vec![
            t[i],
            vx[i],
            mz,
            delta,
            r[i],
            h,
            steps as f64,
            x[0],
            x[1],
            nu0,
        ];
        if kappa {
            row.push(kappa0);
        }
        if let Some(b) = get(2, i) {
            row.extend([b, b - x[0]]);
            eb_all.push(b - x[0]);
            if keep {
                eb.push(b - x[0]);
                bref.push(b);
            }
        }
        if let Some(rr) = get(3, i) {
            row.extend([rr, rr - x[1]]);
            if keep {
                er.push(rr - x[1]);
            }
        }
        rows.push(row);
    }
    let mut m = Map::new();
    let mut warnings = Vec::new();
    m.insert("rows".into(), json!(n));
    m.insert("duration_s".into(), json!(t[n - 1] - t[0]));
    m.insert("innovation_rms_radps".into(), json!(rms(&innov)));
    if kappa {
        m.insert(
            "switching_active_fraction".into(),
            json!(steps_active as f64 / steps_total.max(1) as f64),
        );
    }
    if slot[2].is_some() {
        m.insert("beta_error_rms_rad".into(), json!(rms(&eb)));
        m.insert(
            "beta_error_max_rad".into(),
            json!(eb.iter().fold(0.0f64, |a, x| a.max(x.abs()))),
        );
        m.insert("beta_ref_rms_rad".into(), json!(rms(&bref)));
        let (n2, ninf) = book_norms_except(t, &eb_all, &skip);
        m.insert("beta_error_norm2_rad".into(), json!(n2));
        m.insert("beta_error_norm_inf_rad".into(), json!(ninf));
    }
    if slot[3].is_some() {
        m.insert("r_error_rms_radps".into(), json!(rms(&er)));
    }
    m.extend(outside.metrics(limits.mode));
    warnings.extend(outside.warning("rows", limits.mode));
    if let Some(p) = &limits.pole_rate {
        let (pm, w) = crate::sample_rate::rate_metrics(p, &intervals);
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
fn figure(theorem: &str, rp: &Replay, eps_y: Option<f64>) -> Figure {
    let col = |name: &str| rp.columns.iter().position(|c| c == name);
    let series = |k: usize| rp.rows.iter().map(move |r| (r[0], r[k].to_degrees()));
    let mut beta = Panel::new("t [s]", "β [deg]").title("sideslip estimate");
    if let Some(k) = col("beta_ref_rad") {
        beta = beta.series(Series::line("β (reference)", series(k)));
    }
    beta = beta.series(Series::dashed("β̂ (observer)", series(7)));
    let mut r = Panel::new("t [s]", "r [deg/s]")
        .title("yaw rate")
        .series(Series::line("r (measured)", series(4)))
        .series(Series::dashed("r̂ (observer)", series(8)));
    if let Some(k) = col("r_ref_radps") {
        r = r.series(Series::line("r (reference)", series(k)));
    }
    let mut fig = Figure::new(format!("{theorem} — log replay"))
        .panel(beta)
        .panel(r);
    if let Some(eps) = eps_y {
        fig = fig.panel(
            Panel::new("t [s]", "e_y [deg/s]")
                .title("yaw-rate residual and the switching band ±ε_y")
                .series(Series::points(
                    "e_y = r − r̂ (every 0.1 s)",
                    every_period(series(9), NORM_PERIOD),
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

/// The run options `replay` and `simulate` share.
#[derive(Clone, Copy, Debug)]
pub struct RunArgs {
    /// `--threshold`, `--warmup` (fault detector).
    pub detector: DetectorArgs,
    /// `--outside-range`.
    pub outside_range: RangeMode,
}

/// Errors (naming the map file and its `steering` field) when the design
/// `any` needs the steering angle and the column map `cols` read from
/// `map` has no `[steering]` table.
pub fn check_map(map: &Path, cols: &Columns, any: &AnyDesign) -> Result<(), CliError> {
    let needs = match any {
        AnyDesign::Block(d) => uses_steering(d),
        AnyDesign::Book(d) => {
            ["sliding_mode_observer", "fault_detector"].contains(&d.recipe.as_str())
        }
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
        detector,
        outside_range: mode,
    } = args;
    let guard = Guard::new(out, &[log, design, map])?;
    guard.check_folder()?;
    let any = AnyDesign::read(design)?;
    let integrity = crate::integrity::verify(design, &any, allow_uncertified)?;
    detector.validate()?;
    let spec: ColumnMap = read_toml(map)?;
    let cols = spec.resolve().map_err(in_file(map))?;
    check_map(map, &cols, &any)?;
    let text = crate::spec::read_text(log)?;
    let progress = crate::progress::spinner(quiet, "replaying");
    let (rp, design_json, figure) = match &any {
        AnyDesign::Block(d) => {
            let rp = replay(log, &text, &cols, d, mode)?;
            let fig = figure(&d.theorem, &rp, None);
            (rp, serde_json::to_vec_pretty(d)?, ("traces", fig))
        }
        AnyDesign::Book(d) if d.recipe == "sliding_mode_observer" => {
            let mut obs = OnlineSmo::new(d)?;
            let eps = obs.data().eps_y;
            let limits = Limits {
                range: (obs.data().v_min, obs.data().v_max),
                pole_rate: crate::sample_rate::of_smo(d),
                mode,
            };
            let rp = replay_with(log, &text, &cols, &mut obs, true, true, limits)?;
            let fig = figure(&d.theorem, &rp, Some(eps));
            (rp, serde_json::to_vec_pretty(d)?, ("traces", fig))
        }
        AnyDesign::Book(d) if d.recipe == "fault_detector" => {
            let rp = crate::replay_detector::replay(log, &text, &cols, d, detector, mode)?;
            let fig = crate::replay_detector::figure(
                &d.theorem,
                &rp.rows,
                detector.threshold,
                crate::replay_detector::first_alarm(&rp.metrics),
                None,
            );
            (rp, serde_json::to_vec_pretty(d)?, ("detector", fig))
        }
        AnyDesign::Book(d) => return Err(not_applicable(design, &d.recipe)),
    };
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
    use crate::spec::columns::Column;
    use proptest::prelude::*;
    use std::sync::OnceLock;

    fn design() -> &'static DesignFile {
        static D: OnceLock<DesignFile> = OnceLock::new();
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
        let a = &d.vertices[0].a;
        let e: Vec<f64> = d.vertices[0].b.iter().map(|r| r[1]).collect();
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
