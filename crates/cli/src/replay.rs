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
//! once, on reading.  The inputs of row `k` are held over `[t_k, t_{k+1})`
//! and integrated with `n_k = ⌈(t_{k+1} − t_k)/1 ms⌉` Euler steps of
//! `h_k = (t_{k+1} − t_k)/n_k`; the estimate written on row `k` is `x̂(t_k)`
//! (zero on the first row), *before* row `k`'s inputs are used.
//!
//! `RUN/replay.csv` columns: `t_s, vx_mps, mz_nm, delta_rad, r_meas_radps,
//! h_s, substeps, beta_hat_rad, r_hat_radps, innovation_radps` (the
//! innovation `y − C x̂` of the row's first step), for a sliding-mode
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
use crate::spec::columns::{ColumnMap, Columns};
use crate::spec::design::{RecipeSpec, SteeringInput};
use crate::spec::{in_file, read_toml};

/// Largest Euler step `[s]`.
pub const H_MAX: f64 = 1e-3;

/// Largest gap between two rows `[s]`.
const MAX_GAP: f64 = 1.0;

/// The replayed signals, one entry per row.
pub struct Replay {
    /// Column names of `replay.csv`.
    pub columns: Vec<String>,
    /// Rows of `replay.csv`.
    pub rows: Vec<Vec<f64>>,
    /// `metrics.json`.
    pub metrics: Map<String, Value>,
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

/// Replays `text` (the log read from `log`) with the map `cols` through
/// the observer of `d`.
pub fn replay(log: &Path, text: &str, cols: &Columns, d: &DesignFile) -> Result<Replay, CliError> {
    let mut obs = OnlineObserver::new(d, H_MAX)?;
    replay_with(log, text, cols, &mut obs, uses_steering(d), false)
}

/// Replays `text` through `obs` (which starts from its current `x̂`);
/// `needs_steering`: the observer's known input includes `δ`; `kappa`: the
/// observer has switching terms (a `kappa_1ps` column and the
/// `switching_active_fraction` metric).
pub fn replay_with(
    log: &Path,
    text: &str,
    cols: &Columns,
    obs: &mut dyn SideslipObserver,
    needs_steering: bool,
    kappa: bool,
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
    let (mut steps_total, mut steps_active) = (0usize, 0usize);
    for i in 0..n {
        let x = obs.estimate();
        let delta = get(0, i).unwrap_or(0.0);
        let mz = get(1, i).unwrap_or(0.0);
        let (h, steps) = if i + 1 < n {
            let dt = t[i + 1] - t[i];
            if dt > MAX_GAP {
                return Err(input(format!(
                    "row {} (line {}): gap of {dt} s to the next row exceeds {MAX_GAP} s",
                    i + 1,
                    line_of_row(text, i + 1)
                )));
            }
            let steps = ((dt / H_MAX) * (1.0 - 1e-9)).ceil().max(1.0) as usize;
            (dt / steps as f64, steps)
        } else {
            (0.0, 0)
        };
        let (mut nu0, mut kappa0) = (f64::NAN, 0.0);
        if steps > 0 {
            obs.change_step(h)?;
            for s in 0..steps {
                let (nu, k) = obs.advance(vx[i], mz, delta, r[i]).map_err(|e| {
                    input(format!(
                        "row {} (line {}): the observer step failed ({e:?})",
                        i + 1,
                        line_of_row(text, i + 1)
                    ))
                })?;
                if s == 0 {
                    (nu0, kappa0) = (nu, k);
                }
                steps_total += 1;
                steps_active += usize::from(k > 0.0);
            }
        } else {
            nu0 = r[i] - obs.output();
        }
        innov.push(nu0);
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
            eb.push(b - x[0]);
            bref.push(b);
        }
        if let Some(rr) = get(3, i) {
            row.extend([rr, rr - x[1]]);
            er.push(rr - x[1]);
        }
        rows.push(row);
    }
    let mut m = Map::new();
    m.insert("rows".into(), json!(n));
    m.insert("duration_s".into(), json!(t[n - 1] - t[0]));
    m.insert("innovation_rms_radps".into(), json!(rms(&innov)));
    if kappa {
        m.insert(
            "switching_active_fraction".into(),
            json!(steps_active as f64 / steps_total.max(1) as f64),
        );
    }
    if !eb.is_empty() {
        m.insert("beta_error_rms_rad".into(), json!(rms(&eb)));
        m.insert(
            "beta_error_max_rad".into(),
            json!(eb.iter().fold(0.0f64, |a, x| a.max(x.abs()))),
        );
        m.insert("beta_ref_rms_rad".into(), json!(rms(&bref)));
        let (n2, ninf) = book_norms(t, &eb);
        m.insert("beta_error_norm2_rad".into(), json!(n2));
        m.insert("beta_error_norm_inf_rad".into(), json!(ninf));
    }
    if !er.is_empty() {
        m.insert("r_error_rms_radps".into(), json!(rms(&er)));
    }
    Ok(Replay {
        columns,
        rows,
        metrics: m,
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
pub fn run(
    log: &Path,
    design: &Path,
    map: &Path,
    out: &Path,
    detector: DetectorArgs,
    json: bool,
    quiet: bool,
) -> Result<ExitCode, CliError> {
    let guard = Guard::new(out, &[log, design, map])?;
    guard.check_folder()?;
    let any = AnyDesign::read(design)?;
    detector.validate()?;
    let spec: ColumnMap = read_toml(map)?;
    let cols = spec.resolve().map_err(in_file(map))?;
    check_map(map, &cols, &any)?;
    let text = crate::spec::read_text(log)?;
    let progress = crate::progress::spinner(quiet, "replaying");
    let (rp, design_json, figure) = match &any {
        AnyDesign::Block(d) => {
            let rp = replay(log, &text, &cols, d)?;
            let fig = figure(&d.theorem, &rp, None);
            (rp, serde_json::to_vec_pretty(d)?, ("traces", fig))
        }
        AnyDesign::Book(d) if d.recipe == "sliding_mode_observer" => {
            let mut obs = OnlineSmo::new(d, H_MAX)?;
            let eps = obs.data().eps_y;
            let rp = replay_with(log, &text, &cols, &mut obs, true, true)?;
            let fig = figure(&d.theorem, &rp, Some(eps));
            (rp, serde_json::to_vec_pretty(d)?, ("traces", fig))
        }
        AnyDesign::Book(d) if d.recipe == "fault_detector" => {
            let rp = crate::replay_detector::replay(log, &text, &cols, d, detector)?;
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
                "software": format!("lpvev {}", env!("CARGO_PKG_VERSION")),
            }))?,
        ),
    ];
    files.extend(crate::simulate::figure_files(figure.0, &figure.1)?);
    guard.write_folder("replay", &files)?;
    progress.finish_and_clear();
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
        let rp = replay(Path::new("log.csv"), &text, &cols(), d).unwrap();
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
            let _ = replay(Path::new("log.csv"), &text, &cols(), design());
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
            if let Ok(rp) = replay(Path::new("log.csv"), &text, &cols(), design()) {
                prop_assert!(rp.rows.iter().flatten().all(|x| x.is_finite()));
            }
        }
    }
}
