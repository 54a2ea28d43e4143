//! Plot: per scenario the yaw rate and sideslip, the slips against the
//! stable region, the slip plane, the wheel torques and yaw moment, the
//! trajectories and driver inputs; the quarter-car observer and
//! sliding-mode runs.

use lpvev_vehicle::log::Trace;
use lpvev_vehicle::VehicleParams;

use super::{CTL, REF, UNC};
use crate::ch7::model::DesignData;
use crate::ch7::scenarios::{self, column, WHEELS};
use crate::ch7::wheel;
use crate::plot::{Figure, Panel, Series};
use crate::{AppError, ChapterOutput};

fn series(label: &str, t: &[f64], y: &[f64], colour: usize) -> Series {
    Series::trace(label, t, y).colour(colour)
}

/// One scenario's traces and their time axes.
struct Traces<'a> {
    key: &'a str,
    name: &'a str,
    params: &'a VehicleParams,
    mu: f64,
    tc: &'a Trace,
    tu: &'a Trace,
    book: &'a Trace,
    t_c: Vec<f64>,
    t_u: Vec<f64>,
    t_b: Vec<f64>,
}

/// Label of the controlled car with lpvev's stack (`tc`).
const LPVEV: &str = "lpvev's stack (bounded allocation)";
/// Label of the controlled car with the book's stack.
const BOOK: &str = "book's stack ((7.48), Φ = 100 N)";
/// Colour of the book's stack.
const BOOK_COLOUR: usize = 7;

/// Every figure of one scenario: controlled with lpvev's stack `tc`,
/// uncontrolled `tu`, controlled with the book's stack `book`, the reference `rr_c` and the desired `path`.
#[allow(clippy::too_many_arguments)]
pub(super) fn scenario_figures(
    out: &mut ChapterOutput,
    key: &str,
    params: &VehicleParams,
    mu: f64,
    tc: &Trace,
    tu: &Trace,
    book: &Trace,
    rr_c: &[f64],
    path: &(Vec<f64>, Vec<f64>),
) -> Result<(), AppError> {
    let name = if key == "s1" {
        "S1 lane change with braking, μ = 0.6"
    } else {
        "S2 J-turn, μ = 0.2"
    };
    let s = Traces {
        key,
        name,
        params,
        mu,
        tc,
        tu,
        book,
        t_c: column(tc, "t_s")?,
        t_u: column(tu, "t_s")?,
        t_b: column(book, "t_s")?,
    };
    yaw_sideslip(out, &s, rr_c)?;
    slips(out, &s)?;
    torques(out, &s)?;
    trajectory_inputs(out, &s, path)
}

/// Yaw rate against the reference, and the sideslip.
fn yaw_sideslip(out: &mut ChapterOutput, s: &Traces<'_>, rr_c: &[f64]) -> Result<(), AppError> {
    let Traces {
        tu,
        tc,
        book,
        key,
        name,
        ..
    } = *s;
    let (t_c, t_u, t_b) = (&s.t_c, &s.t_u, &s.t_b);
    let c = |n: &str| column(tc, n);
    let u = |n: &str| column(tu, n);
    let b = |n: &str| column(book, n);
    // yaw rate and sideslip
    let fig = Figure::new(format!("{name}: yaw rate and sideslip"))
        .panel(
            Panel::new("t [s]", "r [rad/s]")
                .title("yaw rate: reference, the two controlled stacks, uncontrolled")
                .series(
                    Series::dashed(
                        "reference r_r (of lpvev's run: its speed)",
                        t_c.iter().copied().zip(rr_c.iter().copied()),
                    )
                    .colour(REF),
                )
                .series(series(LPVEV, t_c, &c("r_radps")?, CTL))
                .series(series(BOOK, t_b, &b("r_radps")?, BOOK_COLOUR))
                .series(series("uncontrolled", t_u, &u("r_radps")?, UNC)),
        )
        .panel(
            Panel::new("t [s]", "β [rad]")
                .title("sideslip angle")
                .series(series(LPVEV, t_c, &c("beta_rad")?, CTL))
                .series(series(BOOK, t_b, &b("beta_rad")?, BOOK_COLOUR))
                .series(series("uncontrolled", t_u, &u("beta_rad")?, UNC)),
        );
    out.add_figure(&format!("{key}_yaw_sideslip"), &fig)?;
    Ok(())
}

/// `λ(t)`, the slips with their peaks, and the slip plane.
fn slips(out: &mut ChapterOutput, s: &Traces<'_>) -> Result<(), AppError> {
    let Traces {
        key,
        name,
        params,
        mu,
        tc,
        tu,
        book,
        ..
    } = *s;
    let (t_c, t_u) = (&s.t_c, &s.t_u);
    // the stable slip region: λ(t), slips with the peaks, the slip plane
    let lam_c = scenarios::normalised_slips(params, tc, mu)?;
    let lam_u = scenarios::normalised_slips(params, tu, mu)?;
    let lam_b = scenarios::normalised_slips(params, book, mu)?;
    let book_clipped = format!("{BOOK}, axis clipped at 3");
    let (kp_f, ap_f) = scenarios::peak_slips_scan(params.tyre(0), params.fz_static_front(), mu);
    let (_, ap_r) = scenarios::peak_slips_scan(params.tyre(2), params.fz_static_rear(), mu);
    let mut fig = Figure::new(format!("{name}: slips and the stable region λ ≤ 1"));
    for (run, lam, clip) in [
        (LPVEV, &lam_c, None),
        (book_clipped.as_str(), &lam_b, Some(3.0)),
        ("uncontrolled (axis clipped at 3)", &lam_u, Some(3.0)),
    ] {
        let mut p = Panel::new("t [s]", "λ [-]")
            .title(format!(
                "λ = √((κ/κ^peak)² + (α/α^peak)²) per wheel, {run}, vx > 2 m/s"
            ))
            .hline(1.0, "stable-region boundary λ = 1");
        for (i, w) in WHEELS.iter().enumerate() {
            let pts = lam[i].iter().map(|s| (s.0, s.1));
            // The book stack's λ switches in a relay cycle: markers, not a
            // line whose joins would spike past the clipped axis.
            let series = if std::ptr::eq(lam, &lam_b) {
                Series::points(w.to_uppercase(), pts)
            } else {
                Series::line(w.to_uppercase(), pts)
            };
            p = p.series(series.colour(i + 3));
        }
        p = match clip {
            Some(c) => p.y_range(0.0, c),
            None => p.y_range(0.0, 1.2),
        };
        fig = fig.panel(p);
    }
    for (what, col, unit, lines) in [
        (
            "slip ratio κ",
            "kappa_{}",
            "κ [-]",
            vec![(kp_f, "±κ^peak (all wheels)")],
        ),
        (
            "slip angle α",
            "alpha_{}_rad",
            "α [rad]",
            vec![(ap_f, "±α^peak front"), (ap_r, "±α^peak rear")],
        ),
    ] {
        for (run, tr, t) in [(LPVEV, tc, t_c), ("uncontrolled", tu, t_u)] {
            let mut p = Panel::new("t [s]", unit).title(format!("{what}, {run}"));
            let (t0, t1) = (t[0], t[t.len() - 1]);
            for (j, (at, label)) in lines.iter().enumerate() {
                // both signs in one dashed series (a NaN gap between them)
                let pts = [
                    (t0, *at),
                    (t1, *at),
                    (f64::NAN, f64::NAN),
                    (t0, -*at),
                    (t1, -*at),
                ];
                p = p.series(Series::dashed(*label, pts).colour(if j == 0 { 0 } else { 7 }));
            }
            for (i, w) in WHEELS.iter().enumerate() {
                p = p.series(series(
                    &w.to_uppercase(),
                    t,
                    &column(tr, &col.replace("{}", w))?,
                    i + 3,
                ));
            }
            if run == "uncontrolled" {
                let lim = 3.0 * lines[0].0;
                p = p
                    .y_range(-lim, lim)
                    .title(format!("{what}, {run} (axis clipped at ±3 × peak)"));
            } else {
                let lim = 1.3 * lines[0].0;
                p = p.y_range(-lim, lim);
            }
            fig = fig.panel(p);
        }
    }
    out.add_figure(&format!("{key}_slips"), &fig.size(900, 230))?;
    let mut fig = Figure::new(format!(
        "{} (μ = {mu}): normalised slips, stable region = unit disc",
        key.to_uppercase()
    ));
    for (run, lam) in [(LPVEV, &lam_c), (BOOK, &lam_b), ("uncontrolled", &lam_u)] {
        let mut p = Panel::new("κ/κ^peak [-]", "α/α^peak [-]")
            .title(format!("{run} (vx > 2 m/s; axes clipped at ±2)"))
            .circle(0.0, 0.0, 1.0, "λ = 1")
            .equal_aspect()
            .x_range(-2.0, 2.0)
            .y_range(-2.0, 2.0);
        for (i, w) in WHEELS.iter().enumerate() {
            p = p.series(
                Series::line(w.to_uppercase(), lam[i].iter().map(|s| (s.2, s.3))).colour(i + 3),
            );
        }
        fig = fig.panel(p);
    }
    out.add_figure(&format!("{key}_slip_plane"), &fig.size(560, 520))?;
    Ok(())
}

/// Motor torques of the three stacks, commanded and achieved yaw moment.
fn torques(out: &mut ChapterOutput, s: &Traces<'_>) -> Result<(), AppError> {
    let Traces {
        key,
        name,
        tc,
        tu,
        book,
        ..
    } = *s;
    let t_c = &s.t_c;
    let c = |n: &str| column(tc, n);
    // torques
    let mut fig = Figure::new(format!("{name}: wheel torques and yaw moment"));
    for (run, tr) in [
        (LPVEV, tc),
        ("uncontrolled", tu),
        ("book's stack: unbounded (7.48), Φ = 100 N (A7-20)", book),
    ] {
        let t = column(tr, "t_s")?;
        let mut p = Panel::new("t [s]", "T [N·m]").title(format!("motor torques, {run}"));
        for (i, w) in WHEELS.iter().enumerate() {
            p = p.series(series(
                &w.to_uppercase(),
                &t,
                &column(tr, &format!("tm_{w}_nm"))?,
                i + 3,
            ));
        }
        fig = fig.panel(p);
    }
    let fx: Vec<Vec<f64>> = WHEELS
        .iter()
        .map(|w| c(&format!("fx_{w}_n")))
        .collect::<Result<_, _>>()?;
    let ls = DesignData::default().ls;
    let mz_ach: Vec<f64> = (0..fx[0].len())
        .map(|k| ls * (-fx[0][k] + fx[1][k] - fx[2][k] + fx[3][k]))
        .collect();
    fig = fig.panel(
        Panel::new("t [s]", "M_z [N·m]")
            .title("yaw moment, lpvev's stack: commanded (7.39) vs from the tyre forces")
            .series(series("commanded", t_c, &c("mz_cmd_nm")?, CTL))
            .series(
                Series::dashed("from tyre forces", t_c.iter().copied().zip(mz_ach)).colour(REF),
            ),
    );
    out.add_figure(&format!("{key}_torques"), &fig)?;
    Ok(())
}

/// Trajectories against the desired path; hand-wheel angle, speed, `a_sum`.
fn trajectory_inputs(
    out: &mut ChapterOutput,
    s: &Traces<'_>,
    path: &(Vec<f64>, Vec<f64>),
) -> Result<(), AppError> {
    let Traces {
        tu, tc, key, name, ..
    } = *s;
    let (t_c, t_u) = (&s.t_c, &s.t_u);
    let c = |n: &str| column(tc, n);
    let u = |n: &str| column(tu, n);
    // trajectory and driver inputs
    let fig = Figure::new(format!("{name}: trajectories")).panel(
        Panel::new("X [m]", "Y [m]")
            .series(
                Series::dashed(
                    "desired (integrated r_r)",
                    path.0.iter().copied().zip(path.1.iter().copied()),
                )
                .colour(REF),
            )
            .series(Series::line(LPVEV, c("x_m")?.into_iter().zip(c("y_m")?)).colour(CTL))
            .series(Series::line("uncontrolled", u("x_m")?.into_iter().zip(u("y_m")?)).colour(UNC)),
    );
    out.add_figure(&format!("{key}_trajectory"), &fig)?;
    let deg: Vec<f64> = c("delta_sw_rad")?.iter().map(|d| d.to_degrees()).collect();
    let fig = Figure::new(format!("{name}: driver input, speed, acceleration"))
        .panel(Panel::new("t [s]", "δ_sw [deg]").series(series("hand-wheel angle", t_c, &deg, REF)))
        .panel(
            Panel::new("t [s]", "vx [m/s]")
                .series(series(LPVEV, t_c, &c("vx_mps")?, CTL))
                .series(series("uncontrolled", t_u, &u("vx_mps")?, UNC)),
        )
        .panel(
            Panel::new("t [s]", "a_sum [g]")
                .series(series(LPVEV, t_c, &c("asum_g")?, CTL))
                .series(series("uncontrolled", t_u, &u("asum_g")?, UNC)),
        );
    out.add_figure(&format!("{key}_inputs"), &fig)
}

pub(super) fn wheel_figure(
    out: &mut ChapterOutput,
    hold: &wheel::WheelRun,
    viol: &wheel::WheelRun,
) -> Result<(), AppError> {
    let mut fig =
        Figure::new("Tyre-force observer (7.53) and sliding-mode law (7.61), quarter car, μ = 0.6");
    for (title, w) in [
        ("gain conditions (7.62) hold: ramps 5 kN/s", hold),
        ("violated: ramps 60 kN/s", viol),
    ] {
        let pick = |j: usize| w.samples.iter().map(move |s| (s[0], s[j]));
        let traces = Panel::new("t [s]", "F_x [N]")
            .title(title)
            .series(Series::dashed("reference F_x0", pick(1)).colour(REF))
            .series(Series::line("estimate F̂_x", pick(2)).colour(CTL))
            .series(Series::line("tyre force F_x", pick(3)).colour(UNC));
        // The observer's error only (the reference is the controller's).
        let observer = Panel {
            series: traces.series[1..].to_vec(),
            ..traces.clone()
        };
        fig = fig.panel(traces);
        if let Some(errors) = observer.errors_against("tyre force F_x", "F̂_x − F_x [N]") {
            fig = fig.panel(errors);
        }
    }
    out.add_figure("wheel_smc", &fig)
}
