//! Chapter 1: gain-scheduled H∞ observer (Thm 1.5 / Cor 1.1) and
//! gain-scheduled state feedback, quadratic (Thm 1.3) and poly-quadratic
//! (Thm 1.4), for the electric ground vehicle of chapters 2–4 scheduled on
//! vx ∈ [1, 10] m/s with the 3-vertex chord polytope, |v̇x| ≤ 3 m/s².
//!
//! Acceptance: every design's certificate holds (LMI margins recomputed in
//! f64; frozen loops on the scheduling grid stable with H∞ ≤ γ*; the true
//! peak of a denser sweep at most γ*), the poly-quadratic γ* is not worse
//! than the quadratic one (Remark 1.6), and the checks that can fail
//! (docs/theory/ch1.md#tightness): every γ* within [`TIGHT_FACTOR`] of the
//! true peak of its frozen loops, and every design's true peak below that
//! of the same loops with zero gains.

use faer::Mat;
use lpvev_lpv::analysis::Tightness;
use lpvev_lpv::model::BicycleParams;
use lpvev_lpv::synthesis::{
    observer, state_feedback_poly_quadratic, state_feedback_quadratic, Design, DesignOptions,
};
use lpvev_lpv::{LpvError, PolytopicSystem, SchedulingMap};

use super::{verdict, Experiment, Outcome};
use crate::error::CliError;
use crate::recipe::bicycle::tightness::{open_loop_peak, tightness, Loop, TRUE_PEAK_SPEEDS};
use lpvev_apps::{Check, RunOptions};

pub const EXPERIMENT: Experiment = Experiment {
    name: "ch1",
    title: "Chapter 1: certified gain-scheduled H∞ observer and state feedback (bicycle model)",
    run,
};

/// The largest `γ* / true peak` a chapter-1 design may have
/// (docs/theory/ch1.md#tightness).
const TIGHT_FACTOR: f64 = 2.0;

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
    /// `γ*` over the true peak of the frozen loops.
    gamma_over_true_peak: Option<f64>,
    /// The sweep behind it.
    tightness: Option<Tightness>,
    /// The largest frozen H∞ norm of the same loops with zero gains.
    open_loop_peak: Option<f64>,
    certified: bool,
    error: Option<String>,
    text: String,
}

fn rows_of(m: &Mat<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

fn failed_row(name: &str, e: &LpvError) -> Row {
    Row {
        recipe: name.to_string(),
        gamma: None,
        gains: Vec::new(),
        lmi_margin: None,
        grid_points: 0,
        grid_worst_hinf: None,
        grid_worst_spectral_abscissa: None,
        gamma_over_true_peak: None,
        tightness: None,
        open_loop_peak: None,
        certified: false,
        error: Some(e.to_string()),
        text: String::new(),
    }
}

/// The row of a design of `plant` whose `γ*` bounds the frozen loop `lp`.
fn row(name: &str, result: Result<Design, LpvError>, plant: &PolytopicSystem, lp: Loop) -> Row {
    let d = match result {
        Ok(d) => d,
        Err(e) => return failed_row(name, &e),
    };
    let measured = tightness(
        plant,
        &d.gains,
        d.gamma,
        lp,
        TRUE_PEAK_SPEEDS,
        &DesignOptions::default().settings,
    )
    .and_then(|t| Ok((open_loop_peak(plant, &d.gains, lp, TRUE_PEAK_SPEEDS)?, t)));
    let (open, t) = match measured {
        Ok(x) => x,
        Err(e) => return failed_row(name, &e),
    };
    Row {
        recipe: name.to_string(),
        gamma: Some(d.gamma),
        gains: d.gains.iter().map(rows_of).collect(),
        lmi_margin: Some(d.lmi_margin()),
        grid_points: d.grid.points.len(),
        grid_worst_hinf: Some(d.grid.worst_hinf),
        grid_worst_spectral_abscissa: Some(d.grid.worst_abscissa),
        gamma_over_true_peak: Some(t.ratio),
        certified: d.lmi_margin() > 0.0 && d.grid.holds() && t.within(f64::INFINITY, 1e-6),
        tightness: Some(t),
        open_loop_peak: Some(open),
        error: None,
        text: d.to_string(),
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
    let hz = Mat::identity(2, 2);
    Ok(vec![
        row(
            "observer (Thm 1.5, Cor 1.1)",
            observer(&obs_plant, &hz, &options),
            &obs_plant,
            Loop::Observer(&hz),
        ),
        row(
            "state feedback, quadratic (Thm 1.3)",
            state_feedback_quadratic(&sf_plant, &options),
            &sf_plant,
            Loop::StateFeedback,
        ),
        row(
            "state feedback, poly-quadratic (Thm 1.4)",
            state_feedback_poly_quadratic(&sf_plant, &options),
            &sf_plant,
            Loop::StateFeedback,
        ),
    ])
}

fn fmt(v: Option<f64>) -> String {
    v.map_or_else(|| "—".to_string(), |x| format!("{x:.6}"))
}

/// The checks of every design: soundness, then the two that can fail.
fn checks(rows: &[Row]) -> Vec<Check> {
    let mut checks = Vec::new();
    for r in rows {
        let Some(t) = &r.tightness else {
            checks.push(Check {
                name: format!("certified: {}", r.recipe),
                passed: false,
                detail: format!("design failed: {}", r.error.as_deref().unwrap_or("?")),
            });
            continue;
        };
        checks.push(Check {
            name: format!("certified: {}", r.recipe),
            passed: r.certified,
            detail: format!(
                "γ* = {}, worst frozen H∞ = {} on {} grid points, LMI margin {}; true peak {:.6} ≤ γ*, \
                 gamma_over_true_peak = {:.4} ({})",
                fmt(r.gamma),
                fmt(r.grid_worst_hinf),
                r.grid_points,
                r.lmi_margin
                    .map_or_else(|| "—".to_string(), |m| format!("{m:.2e}")),
                t.true_peak,
                t.ratio,
                t.how
            ),
        });
        checks.push(Check {
            name: format!("γ* within {TIGHT_FACTOR}× of the true peak: {}", r.recipe),
            passed: t.within(TIGHT_FACTOR, 1e-6),
            detail: format!(
                "γ* = {:.6}, true peak {:.6}: gamma_over_true_peak = {:.4} ≤ {TIGHT_FACTOR}",
                t.certified, t.true_peak, t.ratio
            ),
        });
        let open = r.open_loop_peak.unwrap_or(f64::NAN);
        checks.push(Check {
            name: format!("better than zero gains: {}", r.recipe),
            passed: t.true_peak < open * (1.0 - 1e-3),
            detail: format!(
                "true peak {:.6} against {open:.6} of the same frozen loops with every gain 0 ({:.1} % lower)",
                t.true_peak,
                100.0 * (1.0 - t.true_peak / open)
            ),
        });
    }
    checks
}

/// The report's table, tightness paragraph and design texts.
fn markdown(rows: &[Row], remark_1_6: bool) -> String {
    let mut md = format!(
        "Electric ground vehicle (chapters 2–4 parameters), vx ∈ [1, 10] m/s, chord polytope \
         (3 vertices), |v̇x| ≤ 3 m/s². Certified: LMI margins recomputed in f64 and frozen loops \
         on a 101-point speed grid plus the vertices stable with H∞ ≤ γ*. True peak: exact H∞ of the \
         frozen loops on {TRUE_PEAK_SPEEDS} speeds, the worst re-solved by the bounded-real LMI \
         (docs/theory/ch1.md#tightness).\n\n\
         | design | γ* | worst frozen H∞ | true peak | γ*/true peak | zero gains | LMI margin | grid points | certified |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---|\n",
    );
    for r in rows {
        let t = r.tightness.as_ref();
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.recipe,
            fmt(r.gamma),
            fmt(r.grid_worst_hinf),
            fmt(t.map(|t| t.true_peak)),
            t.map_or_else(|| "—".to_string(), |t| format!("{:.4}", t.ratio)),
            fmt(r.open_loop_peak),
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
    if let [Some(o), Some(q), Some(p)] = [0, 1, 2].map(|i| rows[i].tightness.as_ref()) {
        md.push_str(&format!(
            "\n**How tight the certificates are.** Observer: γ* = {:.4} against a true peak of {:.4} \
             (`gamma_over_true_peak` = {:.3}); quadratic state feedback: {:.4} against {:.4} ({:.4}); \
             poly-quadratic: {:.4} against {:.4} ({:.4}). Every certificate covers time-varying speeds \
             (arbitrarily fast, or |v̇x| ≤ 3 m/s² for Thm 1.4), so the frozen peak is a lower bound of \
             what it bounds and each ratio an upper bound.\n",
            o.certified, o.true_peak, o.ratio, q.certified, q.true_peak, q.ratio, p.certified, p.true_peak, p.ratio
        ));
    }
    for r in rows {
        if let Some(e) = &r.error {
            md.push_str(&format!("\n{}: **failed**: {e}\n", r.recipe));
        } else {
            md.push_str(&format!("\n```text\n{}\n```\n", r.text.trim_end()));
        }
    }
    md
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
    let md = markdown(&rows, remark_1_6);
    let mut checks = checks(&rows);
    checks.push(Check {
        name: "Remark 1.6: poly-quadratic γ* ≤ quadratic γ*".to_string(),
        passed: remark_1_6,
        detail: format!(
            "poly-quadratic {} vs quadratic {}",
            fmt(rows[2].gamma),
            fmt(rows[1].gamma)
        ),
    });
    let passed = checks.iter().all(|c| c.passed);
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "experiment": EXPERIMENT.name,
        "passed": passed,
        "remark_1_6": remark_1_6,
        "claims": [],
        "designs": rows,
    }))?;
    let summary = format!(
        "ch1: observer γ* = {}, state feedback γ* = {} (quadratic) / {} (poly-quadratic); γ*/true peak {}; {}",
        fmt(rows[0].gamma),
        fmt(rows[1].gamma),
        fmt(rows[2].gamma),
        rows.iter()
            .map(|r| r.gamma_over_true_peak.map_or("—".into(), |x| format!("{x:.3}")))
            .collect::<Vec<_>>()
            .join(" / "),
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
