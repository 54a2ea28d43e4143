//! The figures of `lpvev identify`: measured against predicted yaw rate
//! (and lateral acceleration and sideslip) on the identification and
//! validation logs, over the whole log and over a 10 s excerpt where the
//! signals can be told apart.

use lpvev_apps::ch3::output_error::Prediction;
use lpvev_apps::plot::{Figure, Panel, Series};

/// Length of the excerpt `[s]`.
const EXCERPT: f64 = 10.0;

/// The rows of the excerpt: the 10 s window (on the used rows) with the
/// largest yaw-rate variance.
fn excerpt(p: &Prediction) -> std::ops::Range<usize> {
    let n = p.t.len();
    let mut best = (0..n, -1.0);
    let mut j = 0;
    for i in (0..n).step_by(50.max(n / 200)) {
        while j < n && p.t[j] - p.t[i] <= EXCERPT {
            j += 1;
        }
        let w = &p.r_meas[i..j];
        let mean = w.iter().sum::<f64>() / w.len().max(1) as f64;
        let var = w.iter().map(|v| (v - mean).powi(2)).sum::<f64>();
        if var > best.1 {
            best = (i..j, var);
        }
    }
    best.0
}

fn pair(panel: Panel, t: &[f64], m: &[f64], q: &[f64]) -> Panel {
    panel
        .series(Series::trace("measured", t, m))
        .series(Series::trace("model (3.2)", t, q))
}

/// The figure of one log (`what`: "identification" or "validation");
/// `beta_fitted`: on the identification log, whether the sideslip was an
/// output of the fit (`None` on the validation log).
pub fn figure(what: &str, log_name: &str, p: &Prediction, beta_fitted: Option<bool>) -> Figure {
    let title = format!(
        "{what} log {log_name}: measured and predicted (fit r {:.3}{}{})",
        p.r_fit,
        p.ay_fit
            .map(|f| format!(", a_y {f:.3}"))
            .unwrap_or_default(),
        p.beta_fit
            .map(|f| format!(", β {f:.3}"))
            .unwrap_or_default()
    );
    let w = excerpt(p);
    let t = &p.t[w.clone()];
    let mut fig = Figure::new(title)
        .panel(pair(
            Panel::new("t [s]", "yaw rate r [rad/s]").title("whole log"),
            &p.t,
            &p.r_meas,
            &p.r_pred,
        ))
        .panel(pair(
            Panel::new("t [s]", "yaw rate r [rad/s]").title("10 s excerpt"),
            t,
            &p.r_meas[w.clone()],
            &p.r_pred[w.clone()],
        ));
    if let (Some(m), Some(q)) = (&p.ay_meas, &p.ay_pred) {
        fig = fig.panel(pair(
            Panel::new("t [s]", "lateral acceleration a_y [m/s²]").title("10 s excerpt"),
            t,
            &m[w.clone()],
            &q[w.clone()],
        ));
    }
    if let (Some(m), Some(q)) = (&p.beta_meas, &p.beta_pred) {
        let note = match beta_fitted {
            Some(true) => " (fitted)",
            Some(false) => " (not fitted: a check)",
            None => "",
        };
        fig = fig.panel(pair(
            Panel::new("t [s]", "sideslip β [rad]").title(format!("10 s excerpt{note}")),
            t,
            &m[w.clone()],
            &q[w],
        ));
    }
    fig
}
