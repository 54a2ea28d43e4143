//! The plot step: the CSV traces and the figures of the chapter (cf. the
//! book's Figs 3.4–3.14 and Table 3.2), in the order they are written.

use std::f64::consts::PI;

use lpvev_lpv::synthesis::finite_frequency_observer::FfObserverDesign;

use super::bands::{BandDesigns, DECOUPLED_BANDS, PRINTED_BANDS};
use super::model_fit::ModelFit;
use super::trials::Trial;
use super::verify::{poles_of, Tightnesses, VertexPoles};
use super::{BOOK_TABLE_3_2, DISK, V_MAX, V_MIN};
use crate::error::AppError;
use crate::plot::{Figure, Panel, RefLine, Series};
use crate::ChapterOutput;

/// Every CSV and figure: the estimation tests, the identification and
/// validation logs, the poles, the singular values and γ* against the band.
pub(super) fn plot(
    out: &mut ChapterOutput,
    fit: &ModelFit,
    bands: &BandDesigns,
    poles: &VertexPoles,
    tightness: &Tightnesses,
    trials: &[Trial],
) -> Result<(), AppError> {
    for trial in trials {
        estimation(out, trial)?;
    }
    // --- Figures: identification, poles, singular values ------------------
    identification(out, fit)?;
    pole_map(out, bands, poles)?;
    singular_values(out, &bands.main, tightness.main.true_peak)?;
    gamma_against_band(out, bands)
}

/// `NAME.csv` and `fig_estimation_NAME` of one estimation test.
fn estimation(out: &mut ChapterOutput, trial: &Trial) -> Result<(), AppError> {
    let (name, run) = (trial.name, &trial.run);
    let (bh, rh) = &trial.observer;
    let bo = &trial.open_loop.0;
    let t = &run.log.t;
    out.add_csv(
        format!("{name}.csv"),
        &[
            ("t_s", t),
            ("vx_meas_mps", &run.log.vx),
            ("delta_rad", &run.log.delta),
            ("beta_true_rad", &run.beta_true),
            ("beta_meas_rad", &run.log.beta),
            ("beta_hat_rad", bh),
            ("beta_open_loop_rad", bo),
            ("r_true_radps", &run.r_true),
            ("r_meas_radps", &run.log.r),
            ("r_hat_radps", rh),
        ],
    )?;
    let beta = Panel::new("t [s]", "sideslip β [rad]")
        .title("sideslip: truth, GPS measurement, observer and the nominal model")
        .series(Series::trace("measured v_y/v_x (GPS)", t, &run.log.beta).colour(1))
        .series(Series::trace("true (simulator)", t, &run.beta_true).colour(0))
        .series(Series::trace("estimated β̂ (observer)", t, bh).colour(2))
        .series(
            Series::dashed(
                "nominal model, L = 0",
                t.iter().copied().zip(bo.iter().copied()),
            )
            .colour(4),
        );
    let yaw = Panel::new("t [s]", "yaw rate ω [rad/s]")
        .title("yaw rate: measured and estimated")
        .series(Series::trace("measured (filtered gyro)", t, &run.log.r))
        .series(Series::trace("estimated ω̂", t, rh));
    let fig = Figure::new(format!("Chapter 3 estimation, {name} (cf. Figs 3.11–3.14)"))
        .comparison(beta, "true (simulator)", "β̂ − β [rad]")
        .comparison(yaw, "measured (filtered gyro)", "ω̂ − ω [rad/s]")
        .panel(
            Panel::new("t [s]", "v_x [m/s]")
                .title("speed (scheduling parameter)")
                .series(Series::trace("measured speed", t, &run.log.vx)),
        );
    out.add_figure(&format!("fig_estimation_{name}"), &fig)
}

/// The identified model on the identification and the validation logs.
fn identification(out: &mut ChapterOutput, fit: &ModelFit) -> Result<(), AppError> {
    for (name, run, b, r) in [
        (
            "identification",
            &fit.ident,
            &fit.on_ident.0,
            &fit.on_ident.1,
        ),
        ("validation", &fit.valid, &fit.on_valid.0, &fit.on_valid.1),
    ] {
        let t = &run.log.t;
        out.add_csv(
            format!("{name}.csv"),
            &[
                ("t_s", t),
                ("vx_meas_mps", &run.log.vx),
                ("delta_rad", &run.log.delta),
                ("beta_meas_rad", &run.log.beta),
                ("beta_model_rad", b),
                ("r_meas_radps", &run.log.r),
                ("r_model_radps", r),
            ],
        )?;
        let fig = Figure::new(format!(
            "Identified model on the {name} log (cf. Figs 3.4–3.7)"
        ))
        .comparison(
            Panel::new("t [s]", "sideslip β [rad]")
                .title("sideslip")
                .series(Series::trace("measured v_y/v_x", t, &run.log.beta))
                .series(Series::trace("identified model", t, b)),
            "measured v_y/v_x",
            "model − measured β [rad]",
        )
        .comparison(
            Panel::new("t [s]", "yaw rate ω [rad/s]")
                .title("yaw rate")
                .series(Series::trace("measured", t, &run.log.r))
                .series(Series::trace("identified model", t, r)),
            "measured",
            "model − measured ω [rad/s]",
        )
        .panel(Panel::new("t [s]", "v_x [m/s]").series(Series::trace(
            "measured speed",
            t,
            &run.log.vx,
        )));
        out.add_figure(&format!("fig_{name}"), &fig)?;
    }
    Ok(())
}

/// The open-loop poles over the speed range and the vertex error poles,
/// with the disk.
fn pole_map(
    out: &mut ChapterOutput,
    bands: &BandDesigns,
    poles: &VertexPoles,
) -> Result<(), AppError> {
    let mut open_pts = Vec::new();
    for k in 0..=45 {
        let v = V_MIN + (V_MAX - V_MIN) * k as f64 / 45.0;
        let (a, _) = bands.model.matrices(v, 0.0);
        open_pts.extend(poles_of(&a)?);
    }
    let mut pole_panel = Panel::new("Re λ [1/s]", "Im λ [1/s]")
        .series(Series::crosses(
            "open loop A(vx), vx ∈ [1, 10] m/s",
            open_pts.clone(),
        ))
        .circle(-DISK, 0.0, DISK, "disk D(−500, 500)")
        .equal_aspect();
    for (l, pe) in poles.error.iter().enumerate() {
        pole_panel = pole_panel.series(Series::points(
            format!("Ā{} − L{}C (vertex {})", l + 1, l + 1, l + 1),
            pe.clone(),
        ));
    }
    let fig = Figure::new(
        "Poles: plant A(vx) and observer error Āᵢ − LᵢC at the vertices (cf. Figs 3.9, 3.10)",
    )
    .panel(pole_panel)
    .size(900, 700);
    out.add_figure("fig_poles", &fig)
}

/// `σ̄` of five frozen error systems over frequency (CSV and figure).
/// `true_peak`: the band peak of the frozen error systems on the dense
/// grid, against which the certified γ* is drawn.
fn singular_values(
    out: &mut ChapterOutput,
    main: &FfObserverDesign,
    true_peak: f64,
) -> Result<(), AppError> {
    let omega_b = 0.8 * PI;
    let wgrid = lpvev_lpv::lti::logspace(-2.0, 2.0, 400);
    // In dB: the bound sits an order of magnitude above the curves.
    let db = |v: f64| 20.0 * v.log10();
    let mut sig_panel = Panel::new("ω [rad/s]", "σ̄(δ → β − β̂) [dB]").log_x().band(
        1e-2,
        omega_b,
        "design band |ω| ≤ 0.8π",
    );
    sig_panel.hlines.push(RefLine {
        at: db(main.gamma),
        label: format!(
            "certified γ* = {:.3} ({:.1} dB; γ / true peak = {:.3})",
            main.gamma,
            db(main.gamma),
            main.gamma / true_peak
        ),
    });
    sig_panel.hlines.push(RefLine {
        at: db(true_peak),
        label: format!(
            "true worst-case band peak = {true_peak:.4} ({:.1} dB)",
            db(true_peak)
        ),
    });
    let mut sigma_cols: Vec<(String, Vec<f64>)> = vec![("omega_radps".into(), wgrid.clone())];
    for (ci, (v, nn)) in [
        (1.0, 1.0),
        (3.0, 1.0),
        (10.0, 1.0),
        (3.0, -1.0),
        (10.0, -1.0),
    ]
    .iter()
    .enumerate()
    {
        let sys = main
            .augmented_system(*v, *nn)
            .map_err(AppError::design("frozen error system"))?;
        let s = sys
            .sigma_sweep(&wgrid)
            .map_err(|e| AppError::Other(format!("sweep: {e}")))?;
        sig_panel = sig_panel.series(
            Series::line(
                format!("vx = {v} m/s, N = {nn}"),
                wgrid.iter().copied().zip(s.iter().map(|&v| db(v))),
            )
            .colour(ci),
        );
        sigma_cols.push((format!("sigma_vx{v}_n{nn}"), s));
    }
    let cols: Vec<(&str, &[f64])> = sigma_cols
        .iter()
        .map(|(n, v)| (n.as_str(), v.as_slice()))
        .collect();
    out.add_csv("singular_values.csv", &cols)?;
    out.add_figure(
        "fig_singular_values",
        &Figure::new("Frozen error systems: σ̄ over frequency, certified γ* and the design band")
            .panel(sig_panel),
    )
}

/// γ* of the designs against the band upper bound, with the book's values.
fn gamma_against_band(out: &mut ChapterOutput, bands: &BandDesigns) -> Result<(), AppError> {
    let (printed, decoupled, entire) = (&bands.printed, &bands.decoupled, &bands.entire);
    let block_diagonal = bands.block_diagonal.gamma;
    // The as-printed ϖ = 10 value (hundreds) is listed in the table, not drawn.
    let mut gam_panel = Panel::new("band upper bound ϖ [rad/s]", "γ* [rad/rad]")
        .log_x()
        .y_range(0.0, 3.5);
    gam_panel = gam_panel
        .series(Series::points(
            "Theorem 3.2 as printed (ϖ = 10 off scale, see table)",
            PRINTED_BANDS
                .iter()
                .zip(printed)
                .filter_map(|(w, g)| g.filter(|g| *g < 3.5).map(|g| (*w, g))),
        ))
        .series(Series::points(
            "decoupled multiplier",
            DECOUPLED_BANDS
                .iter()
                .zip(decoupled)
                .filter_map(|(w, g)| g.map(|g| (*w, g))),
        ))
        .series(Series::crosses(
            "book Table 3.2",
            BOOK_TABLE_3_2.iter().take(4).copied(),
        ))
        .hline(
            entire.gamma,
            format!("entire range, decoupled family (ϖ → ∞) {:.3}", entire.gamma),
        )
        .hline(
            block_diagonal,
            format!("bounded-real, block-diagonal (no family) {block_diagonal:.3}"),
        )
        .hline(
            BOOK_TABLE_3_2[4].1,
            format!("book, entire range {:.3}", BOOK_TABLE_3_2[4].1),
        );
    out.add_figure(
        "fig_gamma_vs_band",
        &Figure::new("γ* against the band (cf. Table 3.2)").panel(gam_panel),
    )
}
