//! Chapter 1: gain-scheduled H∞ observer (Thm 1.5 / Cor 1.1) and
//! gain-scheduled state feedback, quadratic (Thm 1.3) and poly-quadratic
//! (Thm 1.4), for the electric ground vehicle of chapters 2–4 scheduled on
//! vx ∈ [1, 10] m/s with the 3-vertex chord polytope, |v̇x| ≤ 3 m/s².
//!
//! Acceptance: every design's certificate holds (LMI margins recomputed in
//! f64; frozen loops on the scheduling grid stable with H∞ ≤ γ*), and the
//! poly-quadratic γ* is not worse than the quadratic one (Remark 1.6).

use faer::Mat;
use lpvev_lpv::model::BicycleParams;
use lpvev_lpv::synthesis::{
    observer, state_feedback_poly_quadratic, state_feedback_quadratic, Design, DesignOptions,
};
use lpvev_lpv::{LpvError, SchedulingMap};

use super::{verdict, Experiment, Outcome};
use crate::error::CliError;
use lpvev_apps::{Check, RunOptions};

pub const EXPERIMENT: Experiment = Experiment {
    name: "ch1",
    title: "Chapter 1: certified gain-scheduled H∞ observer and state feedback (bicycle model)",
    run,
};

/// One design as written to `ch1.json`.
#[derive(Debug, serde::Serialize)]
struct Row {
    recipe: String,
    gamma: Option<f64>,
    gains: Vec<Vec<Vec<f64>>>,
    lmi_margin: Option<f64>,
    grid_points: usize,
    grid_worst_hinf: Option<f64>,
    grid_worst_spectral_abscissa: Option<f64>,
    certified: bool,
    error: Option<String>,
    text: String,
}

fn rows_of(m: &Mat<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn row(name: &str, result: Result<Design, LpvError>) -> Row {
    match result {
        Ok(d) => Row {
            recipe: name.to_string(),
            gamma: Some(d.gamma),
            gains: d.gains.iter().map(rows_of).collect(),
            lmi_margin: Some(d.lmi_margin()),
            grid_points: d.grid.points.len(),
            grid_worst_hinf: Some(d.grid.worst_hinf),
            grid_worst_spectral_abscissa: Some(d.grid.worst_abscissa),
            certified: d.lmi_margin() > 0.0 && d.grid.holds(),
            error: None,
            text: d.to_string(),
        },
        Err(e) => Row {
            recipe: name.to_string(),
            gamma: None,
            gains: Vec::new(),
            lmi_margin: None,
            grid_points: 0,
            grid_worst_hinf: None,
            grid_worst_spectral_abscissa: None,
            certified: false,
            error: Some(e.to_string()),
            text: String::new(),
        },
    }
}

fn designs() -> Result<Vec<Row>, LpvError> {
    let vehicle = BicycleParams::egv();
    let chord = SchedulingMap::chord_polytope(1.0, 10.0)?;
    let options = DesignOptions::default();
    let obs_plant = vehicle.observer_polytope(chord.clone())?;
    let sf_plant = vehicle
        .state_feedback_polytope(chord, 1e-3)?
        .with_parameter_rates(&[(-3.0, 3.0)])?;
    Ok(vec![
        row(
            "observer (Thm 1.5, Cor 1.1)",
            observer(&obs_plant, &Mat::identity(2, 2), &options),
        ),
        row(
            "state feedback, quadratic (Thm 1.3)",
            state_feedback_quadratic(&sf_plant, &options),
        ),
        row(
            "state feedback, poly-quadratic (Thm 1.4)",
            state_feedback_poly_quadratic(&sf_plant, &options),
        ),
    ])
}

fn run(_options: &RunOptions) -> Result<Outcome, CliError> {
    super::log("  designing the chapter-1 observer and state feedbacks");
    let rows = designs().map_err(|e| CliError::Experiment {
        name: EXPERIMENT.name,
        message: e.to_string(),
    })?;
    let remark_1_6 = match (rows[1].gamma, rows[2].gamma) {
        (Some(quadratic), Some(poly)) => poly <= quadratic * (1.0 + 1e-6),
        _ => false,
    };
    let passed = rows.iter().all(|r| r.certified) && remark_1_6;
    let fmt = |v: Option<f64>| v.map_or_else(|| "—".to_string(), |x| format!("{x:.6}"));
    let mut md = String::from(
        "Electric ground vehicle (chapters 2–4 parameters), vx ∈ [1, 10] m/s, chord polytope \
         (3 vertices), |v̇x| ≤ 3 m/s². Certified: LMI margins recomputed in f64 and frozen loops \
         on a 101-point speed grid plus the vertices stable with H∞ ≤ γ*.\n\n\
         | design | γ* | worst frozen H∞ | LMI margin | grid points | certified |\n\
         |---|---:|---:|---:|---:|---|\n",
    );
    for r in &rows {
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            r.recipe,
            fmt(r.gamma),
            fmt(r.grid_worst_hinf),
            r.lmi_margin
                .map_or_else(|| "—".to_string(), |m| format!("{m:.2e}")),
            r.grid_points,
            verdict(r.certified),
        ));
    }
    md.push_str(&format!(
        "\nRemark 1.6 (poly-quadratic γ* ≤ quadratic γ*): {}\n",
        verdict(remark_1_6)
    ));
    for r in &rows {
        if let Some(e) = &r.error {
            md.push_str(&format!("\n{}: **failed**: {e}\n", r.recipe));
        } else {
            md.push_str(&format!("\n```text\n{}\n```\n", r.text.trim_end()));
        }
    }
    let mut checks: Vec<Check> = rows
        .iter()
        .map(|r| Check {
            name: format!("certified: {}", r.recipe),
            passed: r.certified,
            detail: match &r.error {
                Some(e) => format!("design failed: {e}"),
                None => format!(
                    "γ* = {}, worst frozen H∞ = {} on {} grid points, LMI margin {}",
                    fmt(r.gamma),
                    fmt(r.grid_worst_hinf),
                    r.grid_points,
                    r.lmi_margin
                        .map_or_else(|| "—".to_string(), |m| format!("{m:.2e}"))
                ),
            },
        })
        .collect();
    checks.push(Check {
        name: "Remark 1.6: poly-quadratic γ* ≤ quadratic γ*".to_string(),
        passed: remark_1_6,
        detail: format!(
            "poly-quadratic {} vs quadratic {}",
            fmt(rows[2].gamma),
            fmt(rows[1].gamma)
        ),
    });
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "experiment": EXPERIMENT.name,
        "passed": passed,
        "remark_1_6": remark_1_6,
        "claims": [],
        "designs": rows,
    }))?;
    let summary = format!(
        "ch1: observer γ* = {}, state feedback γ* = {} (quadratic) / {} (poly-quadratic); {}",
        fmt(rows[0].gamma),
        fmt(rows[1].gamma),
        fmt(rows[2].gamma),
        if passed { "all certified" } else { "FAILED" }
    );
    Ok(Outcome {
        passed,
        summary,
        details: md.clone(),
        markdown: md,
        checks,
        claims: Vec::new(),
        files: vec![("ch1.json".to_string(), json.into_bytes())],
    })
}
