//! The chapter's CSV traces (documented columns) and the quarter-car run
//! summaries without their samples.

use lpvev_vehicle::log::Trace;
use serde_json::json;

use crate::ch7::model::DesignData;
use crate::ch7::scenarios::{column, WHEELS};
use crate::ch7::wheel;
use crate::{AppError, ChapterOutput};

/// A quarter-car run's numbers for `summary.json` (without the samples).
pub(super) fn strip_samples(w: &wheel::WheelRun) -> serde_json::Value {
    json!({
        "design_margin_n_per_s": w.design_margin_n_per_s,
        "max_omega_dot_in_layer": w.max_omega_dot_in_layer,
        "posterior_margin_n_per_s": w.posterior_margin_n_per_s,
        "min_margin_in_layer_n_per_s": w.min_margin_in_layer_n_per_s,
        "predicted_reach_s": w.predicted_reach_s,
        "reach_s": w.reach_s,
        "max_sigma_after_reach_n": w.max_sigma_after_reach_n,
        "max_force_error_after_reach_n": w.max_force_error_after_reach_n,
        "phi_n": w.phi_n,
    })
}

/// Writes a scenario trace with the documented columns.
pub(super) fn add_csv(
    out: &mut ChapterOutput,
    name: &str,
    tr: &Trace,
    r_ref: &[f64],
    controlled: bool,
) -> Result<(), AppError> {
    let mut names: Vec<String> = [
        "t_s",
        "x_m",
        "y_m",
        "psi_rad",
        "vx_mps",
        "r_radps",
        "beta_rad",
        "ax_mps2",
        "ay_mps2",
        "asum_g",
        "delta_sw_rad",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for w in WHEELS {
        for q in ["kappa_{}", "alpha_{}_rad", "fx_{}_n", "fz_{}_n", "tm_{}_nm"] {
            names.push(q.replace("{}", w));
        }
    }
    if controlled {
        names.push("mz_cmd_nm".into());
        names.push("fd_driver_n".into());
        names.push("fd_alloc_n".into());
        names.push("mz_alloc_nm".into());
        for w in WHEELS {
            for q in [
                "fx0_{}_n",
                "fx_hat_{}_n",
                "psi_{}",
                "um_{}_nm",
                "fx_lo_{}_n",
                "fx_hi_{}_n",
            ] {
                names.push(q.replace("{}", w));
            }
        }
    }
    let mut cols: Vec<(String, Vec<f64>)> = Vec::new();
    for n in &names {
        cols.push((n.clone(), column(tr, n)?));
    }
    cols.insert(6, ("r_ref_radps".into(), r_ref.to_vec()));
    let fx: Vec<Vec<f64>> = WHEELS
        .iter()
        .map(|w| column(tr, &format!("fx_{w}_n")))
        .collect::<Result<_, _>>()?;
    let ls = DesignData::default().ls;
    let mz_ach: Vec<f64> = (0..fx[0].len())
        .map(|k| ls * (-fx[0][k] + fx[1][k] - fx[2][k] + fx[3][k]))
        .collect();
    cols.push(("mz_tyres_nm".into(), mz_ach));
    let refs: Vec<(&str, &[f64])> = cols
        .iter()
        .map(|(n, v)| (n.as_str(), v.as_slice()))
        .collect();
    out.add_csv(name, &refs)
}
