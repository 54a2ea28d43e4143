//! The chapter's files: the CSV traces of each manoeuvre, its figure, and
//! the design figure.

use lpvev_lpv::analysis::GridLocation;
use lpvev_lpv::synthesis::output_feedback::OutputFeedbackDesign;

use super::sim::Run;
use crate::error::AppError;
use crate::output::ChapterOutput;
use crate::plot::{Figure, Panel, Series};

pub(super) fn write_csv(
    out: &mut ChapterOutput,
    name: &str,
    c: &Run,
    minus: &Run,
    plus: &Run,
    u: &Run,
) -> Result<(), AppError> {
    let n = [c.t.len(), minus.t.len(), plus.t.len(), u.t.len()]
        .into_iter()
        .min()
        .unwrap_or(0);
    let cut = |v: &[f64]| v[..n].to_vec();
    let cols: Vec<(&str, Vec<f64>)> = vec![
        ("t_s", cut(&c.t)),
        ("vx_mps", cut(&c.vx)),
        ("delta_h_rad", cut(&c.delta_h)),
        ("r_ref_radps", cut(&c.r_ref)),
        ("r_controlled_radps", cut(&c.r)),
        ("r_controlled_lambda_m1_radps", cut(&minus.r)),
        ("r_controlled_lambda_p1_radps", cut(&plus.r)),
        ("r_uncontrolled_radps", cut(&u.r)),
        ("delta_controlled_rad", cut(&c.delta)),
        ("delta_uncontrolled_rad", cut(&u.delta)),
        ("dm1_cmd_nm", cut(&c.dm1_cmd)),
        ("fx_fl_controlled_n", cut(&c.fx_fl)),
        ("fx_fr_controlled_n", cut(&c.fx_fr)),
        ("x_controlled_m", cut(&c.x)),
        ("y_controlled_m", cut(&c.y)),
        ("x_uncontrolled_m", cut(&u.x)),
        ("y_uncontrolled_m", cut(&u.y)),
    ];
    let refs: Vec<(&str, &[f64])> = cols.iter().map(|(k, v)| (*k, v.as_slice())).collect();
    out.add_csv(format!("ch5_{name}.csv"), &refs)
}

fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x.to_degrees()).collect()
}

pub(super) fn manoeuvre_figure(
    name: &str,
    c: &Run,
    minus: &Run,
    plus: &Run,
    u: &Run,
    stat: (&Run, f64),
) -> Figure {
    let title = match name {
        "j_turn" => "Chapter 5, J-turn (steering motor failed)",
        _ => "Chapter 5, double lane change (steering motor failed)",
    };
    let yaw = Panel::new("t [s]", "yaw rate [deg/s]")
        .title("yaw rate: reference (5.43), H∞ controller, best static feedback, uncontrolled")
        .series(Series::dashed("reference r_r", c.t.iter().copied().zip(deg(&c.r_ref))).colour(0))
        .series(Series::trace("controlled (λ = 0)", &c.t, &deg(&c.r)).colour(1))
        .series(Series::trace("controlled, C −40 % (λ = −1)", &minus.t, &deg(&minus.r)).colour(3))
        .series(Series::trace("controlled, C +40 % (λ = +1)", &plus.t, &deg(&plus.r)).colour(4))
        .series(Series::trace("uncontrolled", &u.t, &deg(&u.r)).colour(2))
        .series(
            Series::trace(
                format!("best static k = {:.2e} (λ = 0)", stat.1),
                &stat.0.t,
                &deg(&stat.0.r),
            )
            .colour(5),
        );
    let steer = Panel::new("t [s]", "angle [deg]")
        .title("front-wheel angle δ vs driver's intent δ_h")
        .series(Series::dashed("driver δ_h", c.t.iter().copied().zip(deg(&c.delta_h))).colour(0))
        .series(Series::trace("δ controlled", &c.t, &deg(&c.delta)).colour(1))
        .series(Series::trace("δ uncontrolled", &u.t, &deg(&u.delta)).colour(2));
    let forces = Panel::new("t [s]", "F_x [N]")
        .title("front longitudinal tyre forces (controlled, λ = 0)")
        .series(Series::trace("F_xfl", &c.t, &c.fx_fl).colour(5))
        .series(Series::trace("F_xfr", &c.t, &c.fx_fr).colour(6))
        .series(
            Series::dashed(
                "F_xfr commanded = ΔM₁/(2 l_s) (F_xfl = −F_xfr)",
                c.t.iter().zip(&c.dm1_cmd).map(|(&t, &m)| (t, m / 2.0)),
            )
            .colour(0),
        );
    let speed = Panel::new("t [s]", "v_x [m/s]")
        .title("longitudinal speed")
        .series(Series::trace("controlled", &c.t, &c.vx).colour(1))
        .series(Series::trace("uncontrolled", &u.t, &u.vx).colour(2));
    let traj = Panel::new("X [m]", "Y [m]")
        .title("trajectory")
        .series(Series::line("controlled", c.x.iter().copied().zip(c.y.iter().copied())).colour(1))
        .series(
            Series::line("uncontrolled", u.x.iter().copied().zip(u.y.iter().copied())).colour(2),
        );
    Figure::new(title)
        .panel(yaw)
        .panel(steer)
        .panel(forces)
        .panel(speed)
        .panel(traj)
        .size(1000, 300)
}

/// `true_peak`: the true worst frozen closed loop's H∞ norm, against
/// which the certified γ is drawn.
pub(super) fn design_figure(d: &OutputFeedbackDesign, true_peak: f64) -> Figure {
    let sweep = Panel::new("ε₁ [-]", "γ [-]")
        .title("ε₁ line search of Theorem 5.2")
        .series(Series::points(
            "certified γ",
            d.sweep
                .iter()
                .filter_map(|s| s.gamma.map(|g| (s.epsilon1, g))),
        ))
        .log_x();
    let mut grid = Panel::new("v_x [m/s]", "‖T_zd‖∞ [-]")
        .title("frozen closed loops: H∞ norm (weighted z/d) vs speed for each λ")
        .certified_bound(d.gamma, Some(true_peak));
    let mut lambdas: Vec<f64> = Vec::new();
    for p in &d.grid.points {
        if let GridLocation::Theta(t) = &p.location {
            if t.len() == 2 && !lambdas.contains(&t[1]) {
                lambdas.push(t[1]);
            }
        }
    }
    for (k, &l) in lambdas.iter().enumerate() {
        let pts: Vec<(f64, f64)> = d
            .grid
            .points
            .iter()
            .filter_map(|p| match &p.location {
                GridLocation::Theta(t) if t.len() == 2 && t[1] == l => Some((t[0], p.hinf)),
                _ => None,
            })
            .collect();
        grid = grid.series(Series::line(format!("λ = {l:+.1}"), pts).colour(k));
    }
    Figure::new("Chapter 5 design: γ line search and grid verification")
        .panel(sweep)
        .panel(grid)
        .size(900, 320)
}
