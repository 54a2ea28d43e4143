//! `lpvev simulate SCENARIO --design design.json -o RUN/` with an
//! `input_constrained` design (Theorem 7.2): the chapter-7 controller
//! stack (`lpvev_apps::ch7::controller::LateralController`: the
//! gain-scheduled yaw-moment law `M_z = K(ρ)[β, r]ᵀ` (7.39) with the
//! design's four vertex gains, saturated at the design's `u_max`, the
//! allocation (7.48) with the chapter's force bounds, the tyre-force
//! observer (7.53) and the sliding-mode motor law (7.61)) on the
//! scenario's vehicle and manoeuvre, against the same manoeuvre
//! uncontrolled (equal open-loop torque split), through
//! `lpvev_apps::ch7::scenarios::simulate` (1 ms plant step, ideal sensing
//! as the chapter assumes: the scenario's `[sensors]`, `[channel]`,
//! `[[faults]]` and `[simulation]` are not used).  The design model is
//! `ch7::model::DesignData` (Table 7.1) with the design's speed range
//! and `u_max`.
//!
//! `RUN/trace.csv` holds the controlled run (the simulator's columns, then
//! the stack's: `r_ref_radps`, `mz_cmd_nm`, …), `baseline.csv` the
//! uncontrolled run; figure `traces`.
//!
//! # metrics.json keys (input constrained)
//!
//! The metrics of `lpvev_apps::ch7::scenarios::Metrics` (docs/theory/ch7.md#scenarios) of the
//! controlled run, and the same with the prefix `uncontrolled_`; among them
//! `rms_yaw_error_radps` (RMS of `r − r_r`, `r_r` of (7.64) with the
//! friction limit), `max_abs_beta_rad`, `max_abs_mz_nm`, `spun_out`,
//! `max_slip_circle`.  `u_max_nm` is the design's moment bound.

use lpvev_apps::ch7::controller::LowerLevel;
use lpvev_apps::ch7::model::DesignData;
use lpvev_apps::ch7::scenarios::{metrics, simulate};
use lpvev_apps::plot::{Figure, Panel, Series};
use lpvev_vehicle::log::Trace;
use serde_json::{json, Map, Value};

use crate::error::CliError;
use crate::recipe::closed_loop::col;
use crate::recipe::design_file::DetailedDesign;
use crate::spec::scenario::Scenario;

/// The four vertex gains `[k_β, k_r]` of an `input_constrained` design.
pub fn gains_of(d: &DetailedDesign) -> Result<[[f64; 2]; 4], CliError> {
    let bad = |j: usize| {
        CliError::Usage(format!(
            "field `gains[{j}]`: expected one row of 2 finite numbers (4 vertices)"
        ))
    };
    if d.data.gains.len() != 4 {
        return Err(bad(d.data.gains.len()));
    }
    let mut k = [[0.0; 2]; 4];
    for (j, g) in d.data.gains.iter().enumerate() {
        match g.as_slice() {
            [row] if row.len() == 2 && row.iter().all(|x| x.is_finite()) => {
                k[j] = [row[0], row[1]];
            }
            _ => return Err(bad(j)),
        }
    }
    Ok(k)
}

/// The recipe's own data of `d`, its moment bound checked (`u_max > 0`).
pub fn own(d: &DetailedDesign) -> Result<&super::Data, CliError> {
    let own: &super::Data = crate::recipe::detailed::own(d, "input_constrained")?;
    if !(own.u_max.is_finite() && own.u_max > 0.0) {
        return Err(CliError::Usage(format!(
            "field `u_max` = {}: expected a positive moment bound",
            own.u_max
        )));
    }
    Ok(own)
}

/// One run: metrics, the traces and the figure.
pub struct ConstrainedRun {
    /// `metrics.json`.
    pub metrics: Map<String, Value>,
    /// The controlled trace.
    pub trace: Trace,
    /// `baseline.csv`: the uncontrolled run.
    pub extra: Vec<(String, Trace)>,
    /// The figure.
    pub figure: Figure,
}

/// Runs the scenario with the stack of `d` and without it.
pub fn run_case(s: &Scenario, d: &DetailedDesign) -> Result<ConstrainedRun, CliError> {
    let k = gains_of(d)?;
    let mut data = DesignData {
        v_range: (d.scheduling.v_min_mps, d.scheduling.v_max_mps),
        ..DesignData::default()
    };
    data.u_max = own(d)?.u_max;
    let app = |e: lpvev_apps::AppError| CliError::Simulation(e.to_string());
    let mu = s.manoeuvre.mu;
    let (ctl, ctl_spun) = simulate(
        &data,
        &s.params,
        &s.manoeuvre,
        Some(&k),
        LowerLevel::default(),
    )
    .map_err(app)?;
    let (base, base_spun) =
        simulate(&data, &s.params, &s.manoeuvre, None, LowerLevel::default()).map_err(app)?;
    let (r_ref, mc) = metrics(&data, &s.params, &ctl, mu, ctl_spun, None).map_err(app)?;
    let (_, mb) = metrics(&data, &s.params, &base, mu, base_spun, None).map_err(app)?;
    let mut m = Map::new();
    if let Value::Object(o) = serde_json::to_value(&mc)? {
        m.extend(o);
    }
    if let Value::Object(o) = serde_json::to_value(&mb)? {
        m.extend(o.into_iter().map(|(k, v)| (format!("uncontrolled_{k}"), v)));
    }
    m.insert("u_max_nm".into(), json!(data.u_max));

    let t = col(&ctl, "t_s")?;
    let tb = col(&base, "t_s")?;
    let deg = |v: Vec<f64>| v.into_iter().map(f64::to_degrees).collect::<Vec<_>>();
    let figure = Figure::new(format!("{} — closed-loop simulation", d.theorem))
        .panel(
            Panel::new("t [s]", "r [deg/s]")
                .title("yaw rate: reference (7.64), controlled, uncontrolled")
                .series(Series::trace("r_r (reference)", &t, &deg(r_ref)))
                .series(Series::trace(
                    "r (controlled)",
                    &t,
                    &deg(col(&ctl, "r_radps")?),
                ))
                .series(Series::dashed(
                    "r (uncontrolled)",
                    tb.iter().copied().zip(deg(col(&base, "r_radps")?)),
                )),
        )
        .panel(
            Panel::new("t [s]", "β [deg]")
                .title("sideslip")
                .series(Series::trace(
                    "controlled",
                    &t,
                    &deg(col(&ctl, "beta_rad")?),
                ))
                .series(Series::dashed(
                    "uncontrolled",
                    tb.iter().copied().zip(deg(col(&base, "beta_rad")?)),
                )),
        )
        .panel(
            Panel::new("t [s]", "M_z [N·m]")
                .title("yaw moment command (bound ±u_max)")
                .series(Series::trace("M_z", &t, &col(&ctl, "mz_cmd_nm")?))
                .hline(data.u_max, "u_max")
                .hline(-data.u_max, "−u_max"),
        );
    Ok(ConstrainedRun {
        metrics: m,
        trace: ctl,
        extra: vec![("baseline.csv".into(), base)],
        figure,
    })
}
