//! `lpvev simulate SCENARIO --design design.json -o RUN/` with a
//! `delayed_feedback` design (Theorem 6.1): the chapter-6 path-following
//! state feedback `δ_f = sat(K x)`, `x = [e, e_ψ, β, r]` (lateral offset
//! and heading error to the scenario's path, sideslip, yaw rate; fed back
//! noise-free, as the book assumes full state measurement), on the
//! nonlinear simulator.  The online block is the one of
//! `lpvev_apps::ch6::scenario`: `lpvev_rt::controller::Feedback` with the
//! design's gain, saturated at the steering limit `±δ_max`, replacing the
//! driver's steering.
//!
//! * **Controlled run**: the state travels through the scenario's
//!   `[channel]` (delay, dropouts; the controller runs at the channel's
//!   period on the newest delivered packet, held in between).  Without a
//!   `[channel]` the controller runs at every plant step.
//! * **τ = 0 run** (only with a `[channel]`): the same controller on the
//!   fresh state at every plant step.
//! * **Uncontrolled run**: the scenario's path-following driver alone.
//!
//! The manoeuvre must follow a path (`path`, `single_lane_change_path`,
//! `iso_double_lane_change`, …).  A run stops when it diverges (the
//! chapter-6 limits `|e| > 5 m`, `|e_ψ| > 0.6 rad`, `|β| > 0.3 rad`).
//!
//! **Stability verdict** (`stable`), the rule of `lpvev_apps::ch6::scenario`
//! applied to the logged trace: not diverged, and over the last two
//! 2 s windows the peaks `A₁`, `A₂` of `|δ_f|` and of `|e|` satisfy
//! `A₂ < 0.9 A₁` or `A₂` below a floor (0.05° for `δ_f`, 0.02 m for `e`).
//! The rule reads a growing or sustained oscillation as unstable; it
//! assumes that the path ends with at least 4 s of straight road (a
//! steady curve at the end would hold `δ_f` and read as not decaying).
//!
//! `RUN/trace.csv` holds the simulator's columns of the controlled run (at
//! 100 Hz), then `delta_fb_cmd_rad` (the saturated command) and
//! `rt_error`; `baseline.csv` the uncontrolled run and, with a channel,
//! `tau0.csv` the τ = 0 run; figure `traces`.
//!
//! # metrics.json keys (delayed feedback)
//!
//! Every metric is computed from the logged rows of `trace.csv` (resp.
//! `tau0.csv`, `baseline.csv`); the keys of the τ = 0 run carry the prefix
//! `tau0_`, those of the uncontrolled run `uncontrolled_`.
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `t_end_s` | simulated time | s |
//! | `e_rms_m`, `e_peak_m` | RMS and peak of the lateral offset `e_lat_m` | m |
//! | `psi_rms_rad`, `psi_peak_rad` | RMS and peak of the heading error `e_psi_rad` | rad |
//! | `delta_peak_rad` | peak road-wheel angle `delta_rad` | rad |
//! | `steer_total_variation_rad` | `Σ\|Δδ\|` over the logged rows | rad |
//! | `steer_rate_rms_radps` | RMS of `Δδ/Δt` between logged rows | rad/s |
//! | `max_age_s` | largest age of the data in use (`net_age_s`) | s |
//! | `max_abs_beta_rad`, `max_abs_ay_mps2` | peaks of `beta_rad`, `ay_mps2` | rad, m/s² |
//! | `diverged`, `t_diverged_s` | a divergence limit was hit, and when (`null` if not) | —, s |
//! | `delta_decay_ratio`, `e_decay_ratio` | settling envelope ratios `A₂/A₁` | — |
//! | `stable` | the stability verdict above | — |
//! | `in_lane` | not diverged and `e_peak_m` < half the lane width (1.75 m) | — |
//! | `tau_max_s` | the design's delay bound τ̄ | s |
//! | `gain` | the gain `K` used, `[k_e, k_ψ, k_β, k_r]` | rad/m, rad/rad, rad/rad, rad·s/rad |
//! | `rt_errors` | controller steps rejected (non-finite state; `δ_f = 0`) | — |

use lpvev_apps::ch6::scenario::{DECAY_RATIO, DIVERGENCE, FLOORS, LANE_WIDTH, SETTLE_WINDOW};
use lpvev_apps::metrics::rms;
use lpvev_apps::plot::{Figure, Panel, Series};
use lpvev_rt::controller::Feedback;
use lpvev_vehicle::closed_loop::{ControlOutput, Controller};
use lpvev_vehicle::log::Trace;
use lpvev_vehicle::manoeuvre::Steering;
use lpvev_vehicle::sensors::Measurement;
use serde_json::{json, Map, Value};

use crate::error::CliError;
use crate::recipe::closed_loop::{col, max_abs};
use crate::recipe::design_file::DetailedDesign;
use crate::spec::scenario::Scenario;

/// `δ_f = sat(K x)` on the received state (`lpvev-rt`).
struct PathFeedback {
    feedback: Feedback<f64, 1, 4, 1>,
    period: f64,
    delta: f64,
    error: bool,
}

impl Controller for PathFeedback {
    fn period(&self) -> f64 {
        self.period
    }
    fn update(&mut self, _t: f64, y: &Measurement, _age: f64) -> ControlOutput {
        let pe = y.truth.path.unwrap_or_default();
        let x = [pe.e, pe.e_psi, y.truth.beta, y.truth.r];
        match self.feedback.step(&[1.0], &x) {
            Ok(c) => {
                self.delta = c.u[0];
                self.error = false;
            }
            Err(_) => {
                // Fallback of a rejected step: straight wheels.
                self.delta = 0.0;
                self.error = true;
            }
        }
        ControlOutput {
            delta: self.delta,
            replace_steer: true,
            ..Default::default()
        }
    }
    fn log_columns(&self) -> Vec<String> {
        vec!["delta_fb_cmd_rad".into(), "rt_error".into()]
    }
    fn log_values(&self, out: &mut Vec<f64>) {
        out.extend_from_slice(&[self.delta, f64::from(u8::from(self.error))]);
    }
}

/// The gain `K` (1 × 4) of a `delayed_feedback` design file.
pub fn gain_of(d: &DetailedDesign) -> Result<[f64; 4], CliError> {
    let bad = || CliError::Usage("field `gains[0]`: expected one row of 4 finite numbers".into());
    let row = match d.data.gains.first().map(Vec::as_slice) {
        Some([row]) if row.len() == 4 => row,
        _ => return Err(bad()),
    };
    if row.iter().any(|x| !x.is_finite()) {
        return Err(bad());
    }
    Ok([row[0], row[1], row[2], row[3]])
}

/// A simulated run: its trace and where it diverged.
struct RunTrace {
    trace: Trace,
    t_diverged: Option<f64>,
}

/// Runs the scenario with the gain `k` (none: the driver alone), over the
/// scenario's channel when `networked`, stopping at a divergence.
fn run_one(s: &Scenario, k: Option<[f64; 4]>, networked: bool) -> Result<RunTrace, CliError> {
    let sim_err = |e: lpvev_vehicle::VehicleError| CliError::Simulation(e.to_string());
    let mut sc = s.clone();
    if !networked {
        sc.channel = None;
    }
    let mut sim = crate::recipe::closed_loop::simulation(&sc)?;
    if let Some(k) = k {
        let dmax = s.params.steering.delta_max;
        let feedback = Feedback::new([[k]], [-dmax], [dmax])
            .map_err(|e| CliError::Runtime(format!("chapter 6 state feedback: {e:?}")))?;
        let period = sc.channel.as_ref().map_or(s.step, |c| c.period);
        sim = sim.with_controller(Box::new(PathFeedback {
            feedback,
            period,
            delta: 0.0,
            error: false,
        }));
    }
    let steps = (s.manoeuvre.duration / s.step).round() as usize;
    let (le, lp, lb) = DIVERGENCE;
    let mut t_diverged = None;
    for _ in 0..steps {
        sim.step().map_err(sim_err)?;
        let pe = sim.measurement().truth.path.unwrap_or_default();
        let beta = sim.plant().outputs().beta;
        if !(pe.e.abs() <= le && pe.e_psi.abs() <= lp && beta.abs() <= lb) {
            t_diverged = Some(sim.plant().time());
            break;
        }
    }
    Ok(RunTrace {
        trace: sim.trace().clone(),
        t_diverged,
    })
}

/// Peak of `|v|` over the rows with `lo < t ≤ hi`.
fn window_peak(t: &[f64], v: &[f64], lo: f64, hi: f64) -> f64 {
    t.iter()
        .zip(v)
        .filter(|(t, _)| **t > lo && **t <= hi)
        .fold(0.0, |m: f64, (_, x)| m.max(x.abs()))
}

/// The metrics of one run (keys of the module doc), prefixed.
fn metrics_of(
    r: &RunTrace,
    t_end: f64,
    prefix: &str,
    m: &mut Map<String, Value>,
) -> Result<(), CliError> {
    let tr = &r.trace;
    let t = col(tr, "t_s")?;
    let e = col(tr, "e_lat_m")?;
    let psi = col(tr, "e_psi_rad")?;
    let delta = col(tr, "delta_rad")?;
    // Steering rate between logged rows (the simulator's `delta_dot_radps`
    // is that of one plant step, 0 between the updates of a held command).
    let rate: Vec<f64> = t
        .windows(2)
        .zip(delta.windows(2))
        .map(|(t, d)| (d[1] - d[0]) / (t[1] - t[0]))
        .collect();
    let tv: f64 = delta.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
    let ratio = |v: &[f64], floor: f64| -> (f64, bool) {
        let a1 = window_peak(&t, v, t_end - 2.0 * SETTLE_WINDOW, t_end - SETTLE_WINDOW);
        let a2 = window_peak(&t, v, t_end - SETTLE_WINDOW, t_end + 1.0);
        let ratio = if a1 > 0.0 { a2 / a1 } else { 0.0 };
        (ratio, a2 < DECAY_RATIO * a1 || a2 < floor)
    };
    let (rd, okd) = ratio(&delta, FLOORS.0);
    let (re, oke) = ratio(&e, FLOORS.1);
    let diverged = r.t_diverged.is_some();
    let last = t.last().copied().unwrap_or(0.0);
    let mut put = |k: &str, v: Value| {
        m.insert(format!("{prefix}{k}"), v);
    };
    put("t_end_s", json!(last));
    put("e_rms_m", json!(rms(&e)));
    put("e_peak_m", json!(max_abs(&e)));
    put("psi_rms_rad", json!(rms(&psi)));
    put("psi_peak_rad", json!(max_abs(&psi)));
    put("delta_peak_rad", json!(max_abs(&delta)));
    put("steer_total_variation_rad", json!(tv));
    put("steer_rate_rms_radps", json!(rms(&rate)));
    put("max_age_s", json!(max_abs(&col(tr, "net_age_s")?)));
    put("max_abs_beta_rad", json!(max_abs(&col(tr, "beta_rad")?)));
    put("max_abs_ay_mps2", json!(max_abs(&col(tr, "ay_mps2")?)));
    put("diverged", json!(diverged));
    put("t_diverged_s", json!(r.t_diverged));
    put("delta_decay_ratio", json!(rd));
    put("e_decay_ratio", json!(re));
    put("stable", json!(!diverged && okd && oke));
    put(
        "in_lane",
        json!(!diverged && max_abs(&e) < 0.5 * LANE_WIDTH),
    );
    Ok(())
}

/// One run: metrics, the traces and the figure.
pub struct DelayedRun {
    /// `metrics.json`.
    pub metrics: Map<String, Value>,
    /// The controlled trace.
    pub trace: Trace,
    /// Further CSV files: `baseline.csv` and, with a channel, `tau0.csv`.
    pub extra: Vec<(String, Trace)>,
    /// The figure.
    pub figure: Figure,
}

/// Runs the scenario with the controller of `d` over the channel, at
/// τ = 0, and without it.
pub fn run_case(s: &Scenario, d: &DetailedDesign) -> Result<DelayedRun, CliError> {
    if !matches!(s.manoeuvre.steering, Steering::FollowPath(_)) {
        return Err(CliError::Usage(format!(
            "field `manoeuvre.kind`: a delayed_feedback design follows a path, but the manoeuvre `{}` steers open loop (use kind = \"path\", \"single_lane_change_path\" or \"iso_double_lane_change\")",
            s.manoeuvre.name
        )));
    }
    let k = gain_of(d)?;
    let t_end = s.manoeuvre.duration;
    let ctl = run_one(s, Some(k), true)?;
    let base = run_one(s, None, false)?;
    let tau0 = match s.channel {
        Some(_) => Some(run_one(s, Some(k), false)?),
        None => None,
    };
    let mut m = Map::new();
    metrics_of(&ctl, t_end, "", &mut m)?;
    if let Some(r) = &tau0 {
        metrics_of(r, t_end, "tau0_", &mut m)?;
    }
    metrics_of(&base, t_end, "uncontrolled_", &mut m)?;
    let own: &super::Data = crate::recipe::detailed::own(d, "delayed_feedback")?;
    m.insert("tau_max_s".into(), json!(own.tau_max_s));
    m.insert("gain".into(), json!(k));
    let rt_errors = col(&ctl.trace, "rt_error")?
        .iter()
        .filter(|&&e| e != 0.0)
        .count();
    m.insert("rt_errors".into(), json!(rt_errors));

    let series = |tr: &Trace, name: &str, scale: f64| -> Result<Vec<(f64, f64)>, CliError> {
        Ok(col(tr, "t_s")?
            .into_iter()
            .zip(col(tr, name)?.into_iter().map(|v| v * scale))
            .collect())
    };
    let deg = 180.0 / std::f64::consts::PI;
    let label = match &s.channel {
        Some(_) => format!(
            "controlled, network (data age ≤ {:.1} ms)",
            1e3 * max_abs(&col(&ctl.trace, "net_age_s")?)
        ),
        None => "controlled".into(),
    };
    let mut pe = Panel::new("t [s]", "e [m]")
        .title("lateral offset to the path (lane edges ±1.75 m)")
        .series(Series::line(
            label.clone(),
            series(&ctl.trace, "e_lat_m", 1.0)?,
        ));
    let mut pp = Panel::new("t [s]", "e_ψ [deg]")
        .title("heading error")
        .series(Series::line(
            label.clone(),
            series(&ctl.trace, "e_psi_rad", deg)?,
        ));
    let mut pd = Panel::new("t [s]", "δ_f [deg]")
        .title("road-wheel angle")
        .series(Series::line(label, series(&ctl.trace, "delta_rad", deg)?));
    if let Some(r) = &tau0 {
        pe = pe.series(Series::dashed(
            "controlled, τ = 0",
            series(&r.trace, "e_lat_m", 1.0)?,
        ));
        pp = pp.series(Series::dashed(
            "controlled, τ = 0",
            series(&r.trace, "e_psi_rad", deg)?,
        ));
        pd = pd.series(Series::dashed(
            "controlled, τ = 0",
            series(&r.trace, "delta_rad", deg)?,
        ));
    }
    pe = pe
        .series(Series::dashed(
            "uncontrolled (driver)",
            series(&base.trace, "e_lat_m", 1.0)?,
        ))
        .hline(0.5 * LANE_WIDTH, "lane edge")
        .hline(-0.5 * LANE_WIDTH, "lane edge");
    pp = pp.series(Series::dashed(
        "uncontrolled (driver)",
        series(&base.trace, "e_psi_rad", deg)?,
    ));
    pd = pd.series(Series::dashed(
        "uncontrolled (driver)",
        series(&base.trace, "delta_rad", deg)?,
    ));
    let figure = Figure::new(format!("{} — path following on the simulator", d.theorem))
        .panel(pe)
        .panel(pp)
        .panel(pd)
        .panel(
            Panel::new("t [s]", "κ [1/m]")
                .title("path curvature at the vehicle")
                .series(Series::line(
                    "κ",
                    series(&ctl.trace, "kappa_path_1pm", 1.0)?,
                )),
        );
    let mut extra = vec![("baseline.csv".to_string(), base.trace)];
    if let Some(r) = tau0 {
        extra.push(("tau0.csv".into(), r.trace));
    }
    Ok(DelayedRun {
        metrics: m,
        trace: ctl.trace,
        extra,
        figure,
    })
}
