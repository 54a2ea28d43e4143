//! Plot: per fault, the statistics against their thresholds, the residual
//! and the steering angles around the onset; the pole map of the online
//! design over the speed range and the uncertainty set.

use lpvev_lpv::synthesis::fault_detector::{DetectorDesign, DetectorModel, FrozenPoint};

use super::faults::FaultRun;
use super::variants::{BEYOND, CHOSEN, CUSUM, LOSS, SINGLE, WINDOW};
use super::FAULT_TIME;
use crate::error::AppError;
use crate::output::ChapterOutput;
use crate::plot::{Figure, Panel, Series};

/// Every figure of the chapter.
pub(super) fn figures(
    out: &mut ChapterOutput,
    model: &DetectorModel,
    d: &DetectorDesign,
    records: &[FaultRun],
    thresholds: &[f64; SINGLE],
) -> Result<(), AppError> {
    for r in records {
        fault_figure(out, r, thresholds)?;
    }
    pole_map(out, model, d)
}

/// The statistics, residual and steering of one fault run.
fn fault_figure(
    out: &mut ChapterOutput,
    r: &FaultRun,
    thresholds: &[f64; SINGLE],
) -> Result<(), AppError> {
    let FaultRun {
        name, rec, times, ..
    } = r;
    let title = match *name {
        "stuck" => "Case 1: stuck steering actuator from 58.3 s",
        _ => "Case 2: actuator delivers 95 % of the commanded angle from 58.3 s",
    };
    let t_end = rec.t.last().copied().unwrap_or(80.0);
    let within = |x: &[f64], lo: f64, hi: f64| -> Vec<(f64, f64)> {
        rec.t
            .iter()
            .zip(x)
            .filter(|(t, _)| **t >= lo && **t <= hi)
            .map(|(t, x)| (*t, *x))
            .collect()
    };
    let zoom = |x: &[f64]| within(x, 50.0, t_end);
    let scaled = |x: &[f64], th: f64| -> Vec<f64> { x.iter().map(|v| v / th).collect() };
    let cap = 4.0;
    let clip = |v: Vec<(f64, f64)>| -> Vec<(f64, f64)> {
        v.into_iter().map(|(t, x)| (t, x.min(cap))).collect()
    };
    let jw = scaled(&rec.j_window, thresholds[WINDOW]);
    let th = scaled(&rec.theta, thresholds[LOSS]);
    let g = scaled(&rec.cusum, thresholds[CUSUM]);
    let jb = scaled(&rec.j_book, thresholds[1]);
    // The alarm as a solid coloured line (the reference lines share one colour).
    let alarm_line = |p: Panel, t: Option<f64>, who: &str, colour: usize| match t {
        Some(t) => p.series(
            Series::line(
                format!("alarm of {who} {t:.2} s (delay {:.2} s)", t - FAULT_TIME),
                vec![(t, 0.0), (t, cap * 1.05)],
            )
            .colour(colour),
        ),
        None => p,
    };
    let stats_panel = |lo: f64, hi: f64, title: String| {
        let p = Panel::new("t [s]", "statistic / its threshold [-]")
            .title(title)
            .series(Series::line(
                "chosen: J_T / J_th (band-limited, T = 1 s)",
                clip(within(&jw, lo, hi)),
            ))
            .series(Series::line(
                "variant: θ̂ / θ_th (loss statistic)",
                clip(within(&th, lo, hi)),
            ))
            .series(Series::line(
                "beyond the book: g / g_th (loss CUSUM)",
                clip(within(&g, lo, hi)),
            ))
            .series(Series::dashed(
                "book J (4.18) / its threshold",
                clip(within(&jb, lo, hi)),
            ))
            .hline(1.0, "threshold")
            .vline(FAULT_TIME, "fault onset 58.3 s")
            .x_range(lo, hi)
            .y_range(0.0, cap * 1.05);
        let p = alarm_line(p, times[CHOSEN], "the chosen detector", 3);
        alarm_line(p, times[BEYOND], "J_T or g", 5)
    };
    let p_stats = stats_panel(
        50.0,
        t_end,
        format!(
            "J_th = {:.2e} (rad/s)², θ_th = {:.3}, g_th = {:.2e} (rad/s)²; ratios clipped at {cap}",
            thresholds[WINDOW], thresholds[LOSS], thresholds[CUSUM]
        ),
    );
    let p_zoom = stats_panel(
        FAULT_TIME - 1.0,
        FAULT_TIME + 6.0,
        "zoom on the onset".to_string(),
    );
    let p_res = Panel::new("t [s]", "Rₑ [rad/s]")
        .series(Series::line("residual Rₑ = r − r̂", zoom(&rec.residual)))
        .series(Series::line(
            "band-limited residual",
            zoom(&rec.residual_band),
        ))
        .vline(FAULT_TIME, "fault onset")
        .x_range(50.0, t_end);
    let p_delta = Panel::new("t [s]", "δ [rad]")
        .series(Series::line("commanded δ_d", zoom(&rec.delta_d)))
        .series(Series::dashed("actual δ", zoom(&rec.delta)))
        .vline(FAULT_TIME, "fault onset")
        .x_range(50.0, t_end);
    let j5: Vec<f64> = rec.j_book.iter().map(|j| j * 1e5).collect();
    let p_book = Panel::new("t [s]", "J(t) [10⁻⁵ (rad/s)²]")
        .title("the book's J (4.18) from t = 0 over the whole run (servo-model input, fixed threshold)")
        .series(Series::trace("J(t) (4.18)", &rec.t, &j5))
        .hline(thresholds[1] * 1e5, "its threshold")
        .vline(FAULT_TIME, "fault onset");
    let p_book = match times[1] {
        Some(t) => p_book.vline(t, format!("its alarm {t:.2} s")),
        None => p_book,
    };
    let fig = Figure::new(title)
        .panel(p_stats)
        .panel(p_zoom)
        .panel(p_res)
        .panel(p_delta)
        .panel(p_book);
    out.add_figure(&format!("fault_{name}"), &fig)?;
    Ok(())
}

/// Plant poles in disk 1, error poles in disk 2, over `v̂x` and the corners
/// of the uncertainty set.
fn pole_map(
    out: &mut ChapterOutput,
    model: &DetectorModel,
    d: &DetectorDesign,
) -> Result<(), AppError> {
    let mut plant = Vec::new();
    let mut error = Vec::new();
    for k in 0..=30 {
        let vx = model.v_min + (model.v_max - model.v_min) * k as f64 / 30.0;
        for (n1, m1) in [
            (-1.0, -1.0),
            (1.0, 1.0),
            (0.0, 0.0),
            (-1.0, 1.0),
            (1.0, -1.0),
        ] {
            let p = FrozenPoint { vx_hat: vx, n1, m1 };
            let (ap, _) = model
                .uncertain_plant(&p)
                .map_err(AppError::design("pole map"))?;
            let (an, _) = model.nominal(vx).map_err(AppError::design("pole map"))?;
            let l = d.gain(vx).map_err(AppError::design("pole map"))?;
            let ae = &an - &l * lpvev_lpv::synthesis::fault_detector::model::c_y();
            for (m, dst) in [(&ap, &mut plant), (&ae, &mut error)] {
                if let Ok(ev) = m.eigenvalues() {
                    dst.extend(ev.iter().map(|l: &faer::c64| (l.re, l.im)));
                }
            }
        }
    }
    let [s1, r1, s2, r2] = d.disks;
    let zoom_lo = plant
        .iter()
        .chain(&error)
        .map(|p| p.0)
        .fold(0.0f64, f64::min)
        * 1.1;
    let zoom_im = plant
        .iter()
        .chain(&error)
        .map(|p| p.1.abs())
        .fold(1.0f64, f64::max)
        * 1.5;
    let fig =
        Figure::new("Pole map of the 0.5 Hz design over v̂x ∈ [1, 10] m/s and the uncertainty set")
            .panel(
                Panel::new("Re λ [1/s]", "Im λ [1/s]")
                    .title("the two disks of Theorem 4.2")
                    .series(Series::crosses("plant poles (disk 1)", plant.clone()))
                    .series(Series::points(
                        "error poles λ(Ā − L C_y) (disk 2)",
                        error.clone(),
                    ))
                    .circle(-s1, 0.0, r1, "disk 1: centre −1000, radius 1000")
                    .circle(-s2, 0.0, r2, "disk 2: centre −800, radius 800")
                    .equal_aspect(),
            )
            .panel(
                Panel::new("Re λ [1/s]", "Im λ [1/s]")
                    .title("zoom on the poles")
                    .series(Series::crosses("plant poles", plant))
                    .series(Series::points("error poles", error))
                    .x_range(zoom_lo, -0.02 * zoom_lo)
                    .y_range(-zoom_im, zoom_im),
            );
    out.add_figure("pole_map", &fig)?;
    Ok(())
}
