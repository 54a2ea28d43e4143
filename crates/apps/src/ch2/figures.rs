//! Plot: the CSV trace (100 Hz) and the figures (inputs, yaw rate,
//! sideslip angle) of one test on the primary seed.

use super::scenario::Test;
use super::trials::TestRun;
use super::Ch2Config;
use crate::plot::{Figure, Panel, Series, ERROR_PANEL_TITLE};
use crate::{AppError, ChapterOutput};

/// The traces of one test at 100 Hz.
struct Columns {
    t: Vec<f64>,
    delta: Vec<f64>,
    vx: Vec<f64>,
    vxm: Vec<f64>,
    rm: Vec<f64>,
    r1: Vec<f64>,
    r2: Vec<f64>,
    bm: Vec<f64>,
    bt: Vec<f64>,
    b1: Vec<f64>,
    b2: Vec<f64>,
    e1: Vec<f64>,
    e2: Vec<f64>,
}

impl Columns {
    fn new(run: &TestRun) -> Self {
        let rec = &run.record;
        let idx: Vec<usize> = (0..rec.len()).step_by(10).collect();
        let col = |f: &dyn Fn(usize) -> f64| -> Vec<f64> { idx.iter().map(|&i| f(i)).collect() };
        let bm = col(&|i| rec[i].beta_meas);
        let b1 = col(&|i| run.est[0].beta[i]);
        let b2 = col(&|i| run.est[1].beta[i]);
        let e1: Vec<f64> = bm.iter().zip(&b1).map(|(m, b)| m - b).collect();
        let e2: Vec<f64> = bm.iter().zip(&b2).map(|(m, b)| m - b).collect();
        Columns {
            t: col(&|i| rec[i].t),
            delta: col(&|i| rec[i].delta),
            vx: col(&|i| rec[i].vx),
            vxm: col(&|i| rec[i].vx_meas),
            rm: col(&|i| rec[i].r_meas),
            r1: col(&|i| run.est[0].r[i]),
            r2: col(&|i| run.est[1].r[i]),
            bm,
            bt: col(&|i| rec[i].beta),
            b1,
            b2,
            e1,
            e2,
        }
    }

    /// Every fifth sample (20 Hz) as points.
    fn pick(&self, v: &[f64]) -> Vec<(f64, f64)> {
        self.t
            .iter()
            .zip(v)
            .step_by(5)
            .map(|(&a, &b)| (a, b))
            .collect()
    }

    /// The samples inside `zoom` as points.
    fn zpick(&self, v: &[f64], zoom: (f64, f64)) -> Vec<(f64, f64)> {
        self.t
            .iter()
            .zip(v)
            .filter(|(a, _)| **a >= zoom.0 && **a <= zoom.1)
            .map(|(&a, &b)| (a, b))
            .collect()
    }
}

/// `testT.csv` and the figures `testT_inputs`, `testT_yaw_rate` and
/// `testT_sideslip`.
pub(super) fn plot_test(
    out: &mut ChapterOutput,
    cfg: &Ch2Config,
    test: Test,
    run: &TestRun,
) -> Result<(), AppError> {
    let c = Columns::new(run);
    out.add_csv(
        format!("{}.csv", test.key()),
        &[
            ("t_s", &c.t),
            ("delta_rad", &c.delta),
            ("vx_true_mps", &c.vx),
            ("vx_meas_mps", &c.vxm),
            ("r_meas_radps", &c.rm),
            ("r_hat_obs1_radps", &c.r1),
            ("r_hat_obs2_radps", &c.r2),
            ("beta_meas_rad", &c.bm),
            ("beta_true_rad", &c.bt),
            ("beta_hat_obs1_rad", &c.b1),
            ("beta_hat_obs2_rad", &c.b2),
            ("e_beta_obs1_rad", &c.e1),
            ("e_beta_obs2_rad", &c.e2),
        ],
    )?;
    // Figures at 20 Hz.
    let zoom = if test == Test::One {
        (40.0, 60.0)
    } else {
        (0.0, 10.0)
    };
    let title = format!("Chapter 2, {} (seed {})", test.key(), cfg.seeds[0]);
    out.add_figure(&format!("{}_inputs", test.key()), &inputs(&c, &title))?;
    out.add_figure(
        &format!("{}_yaw_rate", test.key()),
        &yaw_rate(&c, &title, zoom),
    )?;
    out.add_figure(
        &format!("{}_sideslip", test.key()),
        &sideslip(&c, &title, zoom, cfg.sample_period),
    )
}

fn inputs(c: &Columns, title: &str) -> Figure {
    Figure::new(format!("{title}: inputs"))
        .panel(
            Panel::new("t [s]", "δ [rad]")
                .title("front-wheel steering angle")
                .series(Series::line("δ (encoder)", c.pick(&c.delta))),
        )
        .panel(
            Panel::new("t [s]", "v_x [m/s]")
                .title("longitudinal speed")
                .series(Series::line("measured (uncertain factor)", c.pick(&c.vxm)).colour(0))
                .series(Series::dashed("actual", c.pick(&c.vx)).colour(3)),
        )
}

fn yaw_rate(c: &Columns, title: &str, zoom: (f64, f64)) -> Figure {
    Figure::new(format!("{title}: yaw rate"))
        .comparison(
            Panel::new("t [s]", "r [rad/s]")
                .title("yaw rate")
                .series(Series::line("measured", c.pick(&c.rm)).colour(0))
                .series(Series::dashed("Observer 1", c.pick(&c.r1)).colour(1))
                .series(Series::dashed("Observer 2", c.pick(&c.r2)).colour(2)),
            "measured",
            "r̂ − r_meas [rad/s]",
        )
        .panel(
            Panel::new("t [s]", "r [rad/s]")
                .title(format!("zoom {}–{} s", zoom.0, zoom.1))
                .series(Series::line("measured", c.zpick(&c.rm, zoom)).colour(0))
                .series(Series::dashed("Observer 1", c.zpick(&c.r1, zoom)).colour(1))
                .series(Series::dashed("Observer 2", c.zpick(&c.r2, zoom)).colour(2)),
        )
}

fn sideslip(c: &Columns, title: &str, zoom: (f64, f64), sample_period: f64) -> Figure {
    let t = &c.t;
    // The errors at the 0.1 s samples of the norms.
    let every = (sample_period / (t[1] - t[0])).round().max(1.0) as usize;
    let sampled = |e: &[f64]| -> Vec<(f64, f64)> {
        t.iter()
            .zip(e)
            .step_by(every)
            .skip(1)
            .map(|(&a, &b)| (a, b))
            .collect()
    };
    let et1: Vec<f64> = c.bt.iter().zip(&c.b1).map(|(m, b)| b - m).collect();
    let et2: Vec<f64> = c.bt.iter().zip(&c.b2).map(|(m, b)| b - m).collect();
    let true_peak = sampled(&et1)
        .iter()
        .chain(&sampled(&et2))
        .fold(1e-6, |m: f64, p| m.max(p.1.abs()));
    Figure::new(format!("{title}: sideslip angle"))
        .panel(
            Panel::new("t [s]", "β [rad]")
                .title("sideslip angle")
                .series(Series::line("measured (INS v_y/v_x)", c.pick(&c.bm)).colour(0))
                .series(Series::line("Observer 1", c.pick(&c.b1)).colour(1))
                .series(Series::line("Observer 2", c.pick(&c.b2)).colour(2)),
        )
        .panel(
            Panel::new("t [s]", "β [rad]")
                .title(format!("zoom {}–{} s", zoom.0, zoom.1))
                .series(Series::line("measured (INS v_y/v_x)", c.zpick(&c.bm, zoom)).colour(0))
                .series(Series::line("Observer 1", c.zpick(&c.b1, zoom)).colour(1))
                .series(Series::line("Observer 2", c.zpick(&c.b2, zoom)).colour(2))
                .series(Series::dashed("true (simulator)", c.zpick(&c.bt, zoom)).colour(3)),
        )
        .panel(
            Panel::new("t [s]", "e_β [rad]")
                .title("e_β = β_INS − β̂ at the 0.1 s samples of the norms")
                .series(Series::points("Observer 2", sampled(&c.e2)).colour(2))
                .series(Series::points("Observer 1", sampled(&c.e1)).colour(1)),
        )
        .panel(
            Panel::new("t [s]", "β̂ − β [rad]")
                .title(format!(
                    "{ERROR_PANEL_TITLE} (truth: the simulator's sideslip, 0.1 s samples)"
                ))
                .y_range(-1.1 * true_peak, 1.1 * true_peak)
                .series(Series::line("Observer 1", sampled(&et1)).colour(1))
                .series(Series::line("Observer 2", sampled(&et2)).colour(2)),
        )
}
