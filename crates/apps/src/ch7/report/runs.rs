//! Simulate the scenarios S1 (lane change with braking, μ = 0.6) and S2
//! (J-turn, μ = 0.2), controlled and uncontrolled with the same driver
//! inputs, and the controlled car with the lower-level variants; the traces
//! go to CSV files and figures.

use lpvev_vehicle::manoeuvre::Manoeuvre;
use lpvev_vehicle::VehicleParams;
use serde_json::json;

use super::files::add_csv;
use super::{figures, SPEC_PHI};
use crate::ch7::controller::{LateralController, LowerLevel};
use crate::ch7::model::DesignData;
use crate::ch7::scenarios::{self, column, Metrics};
use crate::{AppError, ChapterOutput};

/// The closed loop under test: design data, vehicle, gains, lower level.
#[derive(Clone, Copy)]
pub(super) struct Closed<'a> {
    /// Design data.
    pub(super) data: &'a DesignData,
    /// The simulated vehicle.
    pub(super) p_veh: &'a VehicleParams,
    /// Vertex gains of the higher level.
    pub(super) gains: &'a [[f64; 2]; 4],
    /// This stack's lower level.
    pub(super) lower: LowerLevel,
}

/// Metrics of both scenarios.
#[derive(Default)]
pub(super) struct ScenarioStep {
    /// `summary.json` entries per scenario.
    pub(super) summary_scen: serde_json::Map<String, serde_json::Value>,
    /// `(controlled, uncontrolled)` per scenario.
    pub(super) scen_metrics: Vec<(Metrics, Metrics)>,
    /// Per scenario, the controlled car with each lower-level variant.
    pub(super) variant_metrics: Vec<Vec<(&'static str, Metrics)>>,
}

/// The lower-level variants run side by side (the book's stack first).
fn variants(lower: LowerLevel) -> [(&'static str, LowerLevel); 3] {
    [
        (
            "book",
            LowerLevel {
                phi: SPEC_PHI,
                force_bounds: None,
                ..lower
            },
        ),
        (
            "bounds_only",
            LowerLevel {
                phi: SPEC_PHI,
                ..lower
            },
        ),
        (
            "phi_only",
            LowerLevel {
                force_bounds: None,
                ..lower
            },
        ),
    ]
}

/// Runs S1 and S2.
pub(super) fn scenarios(out: &mut ChapterOutput, c: Closed<'_>) -> Result<ScenarioStep, AppError> {
    let s1 = Manoeuvre::ch7_s1(c.p_veh, 20f64.to_radians());
    let s2 = Manoeuvre::ch7_s2(c.p_veh, 90f64.to_radians());
    let variants = variants(c.lower);
    let mut step = ScenarioStep::default();
    for (key, m) in [("s1", &s1), ("s2", &s2)] {
        run_scenario(out, c, key, m, &variants, &mut step)?;
    }
    Ok(step)
}

/// One scenario: the runs, their CSV files, figures and summary entry.
fn run_scenario(
    out: &mut ChapterOutput,
    c: Closed<'_>,
    key: &str,
    m: &Manoeuvre,
    variants: &[(&'static str, LowerLevel); 3],
    step: &mut ScenarioStep,
) -> Result<(), AppError> {
    let Closed {
        data,
        p_veh,
        gains,
        lower,
    } = c;
    let lc = LateralController::new(data, p_veh, m.mu, gains, lower)?;
    let peaks = lc.peak_slips();
    let (tc, spin_c) = scenarios::simulate(data, p_veh, m, Some(gains), lower)?;
    let (tu, spin_u) = scenarios::simulate(data, p_veh, m, None, lower)?;
    let (rr_c, _) = scenarios::metrics(data, p_veh, &tc, m.mu, spin_c, None)?;
    let path = scenarios::desired_path(&column(&tc, "t_s")?, &column(&tc, "vx_mps")?, &rr_c);
    let (_, mc) = scenarios::metrics(data, p_veh, &tc, m.mu, spin_c, Some(&path))?;
    let (rr_u, mu_) = scenarios::metrics(data, p_veh, &tu, m.mu, spin_u, Some(&path))?;
    let mut vmap = serde_json::Map::new();
    let mut vm = Vec::new();
    let mut book_trace = None;
    for &(vname, vl) in variants {
        let (tv, spin_v) = scenarios::simulate(data, p_veh, m, Some(gains), vl)?;
        let (_, mv) = scenarios::metrics(data, p_veh, &tv, m.mu, spin_v, Some(&path))?;
        vmap.insert(
            vname.into(),
            json!({
                "phi_n": vl.phi,
                "force_bounds": vl.force_bounds,
                "max_slip_circle": mv.max_slip_circle,
                "rms_yaw_error_radps": mv.rms_yaw_error_radps,
                "max_abs_yaw_error_radps": mv.max_abs_yaw_error_radps,
                "mean_yaw_deficit_radps": mv.mean_yaw_deficit_radps,
                "max_path_deviation_m": mv.max_path_deviation_m,
                "final_vx_mps": mv.final_vx_mps,
                "max_abs_beta_rad": mv.max_abs_beta_rad,
                "torque_hf_rms_nm": mv.torque_hf_rms_nm,
                "torque_hf_freq_hz": mv.torque_hf_freq_hz,
                "spin_time_s": mv.spin_time_s,
            }),
        );
        if vname == "book" {
            book_trace = Some(tv);
        }
        vm.push((vname, mv));
    }
    add_csv(out, &format!("{key}_controlled.csv"), &tc, &rr_c, true)?;
    add_csv(out, &format!("{key}_uncontrolled.csv"), &tu, &rr_u, false)?;
    let book_trace = book_trace.ok_or_else(|| AppError::Other("book variant not run".into()))?;
    figures::scenario_figures(out, key, p_veh, m.mu, &tc, &tu, &book_trace, &rr_c, &path)?;
    step.summary_scen.insert(
        key.into(),
        json!({
            "controlled": mc,
            "uncontrolled": mu_,
            "peak_slips": { "kappa": peaks.0, "alpha_rad": peaks.1 },
            "variants": vmap,
        }),
    );
    step.scen_metrics.push((mc, mu_));
    step.variant_metrics.push(vm);
    Ok(())
}
