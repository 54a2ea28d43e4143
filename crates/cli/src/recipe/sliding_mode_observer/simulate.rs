//! `lpvev simulate SCENARIO --design design.json -o RUN/` with a
//! `sliding_mode_observer` design (Theorem 2.1): the chapter-2 observer
//! ([`crate::recipe::sliding_mode_observer::online`], the `lpvev-rt` step) estimates `[β, r]` every
//! plant step from the gyro yaw rate, the encoder steering angle
//! `δ_sw/i_s` and — as in chapter 2 — the *uncertain* speed measurement
//! `v̂x = vx (1 + u)` of the simulator's sensors (`vx_factor_mps`), which
//! schedules the observer.  The observer does not act on the vehicle.
//!
//! `RUN/trace.csv` holds the simulator's columns, then `beta_hat_rad,
//! r_hat_radps, innovation_radps, kappa_1ps, rt_error` (`κ` of (2.16), 0
//! inside the dead zone); the figure is `traces.svg`/`.png`.
//!
//! # metrics.json keys (sliding-mode observer, besides the common ones)
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `beta_error_rms_rad`, `beta_error_max_rad` | RMS / max of β − β̂ (simulator's sideslip) | rad |
//! | `r_error_rms_radps` | RMS of r − r̂ (simulator's yaw rate) | rad/s |
//! | `beta_error_norm2_rad`, `beta_error_norm_inf_rad` | the norms of Tables 2.1/2.2: `√Σₖ e_β(t_k)²`, `maxₖ \|e_β(t_k)\|`, `e_β` = measured sideslip `v_y/v_x` (GPS) − β̂, `t_k = 0.1 k` s, `k ≥ 1` | rad |
//! | `beta_error_norm2_true_rad`, `beta_error_norm_inf_true_rad` | the same norms against the simulator's sideslip | rad |
//! | `yaw_error_rms_radps` | RMS of the measured yaw rate minus r̂ (the book's yaw-rate tracking) | rad/s |
//! | `switching_active_fraction` | share of steps with `κ > 0` | — |
//! | `eps_y_radps` | the dead-zone / boundary-layer width of the design | rad/s |

use lpvev_apps::metrics::rms;
use lpvev_apps::plot::{Figure, Panel, Series};
use lpvev_vehicle::log::Trace;
use serde_json::{json, Map, Value};

use crate::error::CliError;
use crate::recipe::closed_loop::col;
use crate::recipe::closed_loop::{
    base_metrics, observer_metrics, observer_panels, ObserverBlock, BETA_TRUTH, R_TRUTH,
};
use crate::recipe::design_file::DetailedDesign;
use crate::recipe::log_replay::{book_norms, every_period, NORM_PERIOD};
use crate::spec::scenario::Scenario;

/// One simulated run with the observer.
pub struct SmoRun {
    /// `metrics.json`.
    pub metrics: Map<String, Value>,
    /// The trace with the observer's columns.
    pub trace: Trace,
    /// `traces.svg`/`.png`.
    pub figure: Figure,
}

fn diff(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

/// Runs the scenario with the sliding-mode observer of `d`.
pub fn run_case(s: &Scenario, d: &DetailedDesign) -> Result<SmoRun, CliError> {
    let sim_err = |e: lpvev_vehicle::VehicleError| CliError::Simulation(e.to_string());
    let obs = super::blended(d)?;
    let eps_y = obs.inner().eps_y();
    let mut block = ObserverBlock::new(obs, s.step, s.params.steering_ratio, |y| y.vx_factor);
    block.log_kappa = true;
    let mut sim = crate::recipe::closed_loop::simulation(s)?.with_controller(Box::new(block));
    let summary = sim.run().map_err(sim_err)?;
    let trace = sim.trace().clone();
    let mut m = base_metrics(&summary, &trace)?;
    observer_metrics(&mut m, &trace)?;
    let t = col(&trace, "t_s")?;
    let bh = col(&trace, "beta_hat_rad")?;
    let (n2, ninf) = book_norms(&t, &diff(&col(&trace, "beta_meas_rad")?, &bh));
    m.insert("beta_error_norm2_rad".into(), json!(n2));
    m.insert("beta_error_norm_inf_rad".into(), json!(ninf));
    let (n2, ninf) = book_norms(&t, &diff(&col(&trace, "beta_rad")?, &bh));
    m.insert("beta_error_norm2_true_rad".into(), json!(n2));
    m.insert("beta_error_norm_inf_true_rad".into(), json!(ninf));
    let ey = diff(&col(&trace, "r_meas_radps")?, &col(&trace, "r_hat_radps")?);
    m.insert("yaw_error_rms_radps".into(), json!(rms(&ey)));
    let kappa = col(&trace, "kappa_1ps")?;
    let active = kappa.iter().filter(|&&k| k > 0.0).count();
    m.insert(
        "switching_active_fraction".into(),
        json!(active as f64 / kappa.len().max(1) as f64),
    );
    m.insert("eps_y_radps".into(), json!(eps_y));
    let figure = figure(&d.theorem, &trace, eps_y)?;
    Ok(SmoRun {
        metrics: m,
        trace,
        figure,
    })
}

fn figure(theorem: &str, trace: &Trace, eps_y: f64) -> Result<Figure, CliError> {
    let t = col(trace, "t_s")?;
    let deg = |v: Vec<f64>| v.into_iter().map(f64::to_degrees).collect::<Vec<_>>();
    let [_, r] = observer_panels(trace)?;
    let beta = Panel::new("t [s]", "β [deg]")
        .title("sideslip: measured (GPS), true and estimated")
        .series(
            Series::trace(
                "β measured (GPS v_y/v_x)",
                &t,
                &deg(col(trace, "beta_meas_rad")?),
            )
            .colour(7),
        )
        .series(Series::trace(BETA_TRUTH, &t, &deg(col(trace, "beta_rad")?)).colour(0))
        .series(
            Series::dashed(
                "β̂ (sliding-mode observer)",
                t.iter().copied().zip(deg(col(trace, "beta_hat_rad")?)),
            )
            .colour(1),
        );
    let ey = deg(diff(
        &col(trace, "r_meas_radps")?,
        &col(trace, "r_hat_radps")?,
    ));
    let residual = Panel::new("t [s]", "e_y [deg/s]")
        .title("yaw-rate residual and the switching band ±ε_y")
        .series(Series::points(
            "e_y = r_meas − r̂ (every 0.1 s)",
            every_period(t.iter().copied().zip(ey), NORM_PERIOD),
        ))
        .hline(eps_y.to_degrees(), format!("+ε_y = {eps_y} rad/s"))
        .hline(-eps_y.to_degrees(), "−ε_y");
    let speed = Panel::new("t [s]", "vx [m/s]")
        .title("speed: true and the uncertain measurement that schedules the observer")
        .series(Series::trace("vx (simulator)", &t, &col(trace, "vx_mps")?))
        .series(Series::dashed(
            "v̂x (measured)",
            t.iter().copied().zip(col(trace, "vx_factor_mps")?),
        ));
    Ok(Figure::new(format!("{theorem} — closed-loop simulation"))
        .comparison(beta, BETA_TRUTH, "β̂ − β [deg]")
        .comparison(r, R_TRUTH, "r̂ − r [deg/s]")
        .panel(residual)
        .panel(speed))
}
