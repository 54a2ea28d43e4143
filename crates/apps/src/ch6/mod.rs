//! Chapter 6: robust H∞ path following with network delay and packet
//! dropout (Controllers 1 and 2), docs/theory/ch6.md.
//!
//! * Designs ([`design`]): Controller 1 = Theorem 6.1 at `τ̄ = 40 ms`
//!   (30 ms delay + 4 dropouts × 2.5 ms), book form (6.26), **certified by
//!   the rigorous analysis LMI of docs/theory/ch6.md#thm-6-1-j** because the book's proof is
//!   not valid (docs/theory/ch6.md#book-proof); Controller 2 = Corollary 6.1 (delay-free), least
//!   gain at `γ₁ = 1.03 γ₁,min`.  The sound synthesis Thm 6.1-J is reported too.
//! * Independent delay truth: the Nyquist constant-delay margin of
//!   `det(sI − A − BK e^{−sτ})`, the lifted ZOH sampled-data loop and the
//!   constant-delay H∞ norm (all in `lpvev_lpv::synthesis::delayed_feedback`),
//!   for `λ ∈ {−1, −0.5, 0, 0.5, 1}`, at 40 ms and at the strict 42.5 ms.
//! * Simulations ([`scenario`]) on the nonlinear two-track vehicle with the
//!   networked channel in the loop: single lane change at 25 m/s on μ = 0.2
//!   and double lane change with curvature steps on μ = 0.6; Controller 1
//!   and Controller 2 with τ = 40 ms, Controller 2 with τ = 0, plus both on
//!   the random network of docs/theory/ch6.md#simulation (U[0, 30 ms] delay, 30 % drops, ≤ 4
//!   in a row).  The stability rule is documented in [`scenario`].
//! * The largest delay each controller tolerates, by bisection of
//!   constant-delay runs with that rule (the book gives no number).
//! * The claims on the book's tracking and cone-clearance comparisons
//!   (`claims`) and their diagnosis ([`diagnosis`]): the linear
//!   curvature response of each controller and Controller 2 re-designed
//!   over `γ₁`.
//!
//! # Deviations from the book
//!
//! Which controller is certified by which LMI, and why the book's (6.26)
//! is reported but not used as a bound, is in docs/theory/ch6.md#corrections
//! with the measured numbers in docs/theory/ch6.md#results; the run's own
//! numbers are in its `summary.md`.
//!
//! # summary.json keys
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `design.factorisation_error` | max deviation of `A₀ ± HE₁`, `B₀ ± HE₂` from the model at `C₀ ± C̃` | — |
//! | `design.c1.gain` | Controller 1 `K` = `[k_e, k_ψ, k_β, k_r]` | rad/m, rad/rad, rad/rad, rad/(rad/s) |
//! | `design.c1.gamma_lmi` | γ of the book LMI (6.26) (not a proven bound) | — |
//! | `design.c1.gamma_cert` | certified γ of the Thm 6.1-J analysis LMI at 40 ms | — |
//! | `design.c1.gamma_cert_strict` | the same at 42.5 ms | — |
//! | `design.c1.delay_margin_min_s` | least Nyquist delay margin over the λ grid | s |
//! | `design.c1.delayed_hinf_max` | largest constant-delay H∞ norm over λ grid, τ ∈ {0, 20, 40} ms | — |
//! | `design.c1.sampled_radius_max` | largest spectral radius of the lifted ZOH loop, D ≤ 17 | — |
//! | `design.c1.lmi_margin` | tightest strict margin of the synthesis LMI at the solution | — |
//! | `design.c1.delay_margins_s` | `[λ, τ_dm]` pairs, Nyquist margin per λ of the grid | —, s |
//! | `design.c1_jensen.*` | the same for Thm 6.1-J | |
//! | `design.c2_min.gamma`, `design.c2_min.gain` | Cor. 6.1 min γ₁ and its gain | —, as above |
//! | `design.c2.gamma` | γ₁ of Controller 2 (= 1.03 γ₁,min) | — |
//! | `design.c2.gain` | Controller 2 `K` | as above |
//! | `design.c2.delay_margin_s` | Nyquist delay margins at λ = −1, 0, 1 | s |
//! | `runs.<road>.<run>.<metric>` | run metrics, `road` ∈ {`slc`, `dlc`}, `run` ∈ {`c1_tau40`, `c2_tau40`, `c2_tau0`, `c1_network`, `c2_network`}; metrics: `e_rms_m`, `e_peak_m`, `psi_rms_rad`, `psi_peak_rad`, `delta_peak_rad`, `steer_total_variation_rad`, `steer_rate_rms_radps`, `max_age_s`, `ay_peak_mps2`, `vx_deviation_mps`, `cone_clearance_m` (DLC), `diverged`, `t_diverged_s`, `delta_decay_ratio`, `e_decay_ratio`, `delta_settle_peaks_rad` (`[A₁, A₂]`, peak \|δ_f\| over the second-to-last and last 2 s), `stable`, `in_lane` | SI as named |
//! | `design.c1_relaxation_delay_margin_s`, `design.c2_relaxation_delay_margin_s` | Nyquist margin of the design model with the simulator's tyre relaxation, λ = 0 (prediction of the tolerated delay) | s |
//! | `tolerated_delay_s.<road>.<c1\|c2>` | `[lower, upper]` bracket of the largest stable constant delay | s |
//! | `bisection.iterations`, `bisection.upper_start_s` | bisection settings | —, s |
//! | `diagnosis.responses` | linear curvature response per run (`run`, `tau_s`, `dc_m2` = \|e/ρ\|(0), `slc_m2` = \|e/ρ\|(j·1.047), `slc_amplitude_m`, `dlc_steady_m`) | s, m², m² , m, m |
//! | `diagnosis.gamma1_sweep` | Controller 2 at `γ₁ = factor·γ₁,min`: `factor`, `gamma1`, `gain`, `delay_margin_s`, and per road (`slc`, `dlc`) `e_rms_tau0_m`, `e_rms_tau40_m`, `residual_delta_tau40_rad`, `diverged_tau40` | –, –, as above, s, m, m, rad, – |
//!
//! # summary.json keys of the tightness sweeps
//!
//! Next to the γ they measure (docs/theory/tightness.md#rule):
//!
//! | key | meaning | unit |
//! |---|---|---|
//! | `design.c1.gamma_over_true_peak`, `design.c1.tightness` | `γ_cert` (40 ms) over the constant-delay frozen peak on λ × τ ∈ [0, 40 ms]: `{certified, true_peak, ratio, how}` (docs/theory/ch6.md#tightness) | — |
//! | `design.c1.gamma_cert_strict_over_true_peak`, `design.c1.tightness_strict` | the same at 42.5 ms | — |
//! | `design.c2_min.gamma_over_true_peak`, `design.c2_min.tightness`, `design.c2.gamma_over_true_peak`, `design.c2.tightness` | γ₁ over the delay-free frozen peak on the λ grid | — |
//! | `design.c2.gamma_least`, `design.c2.gamma_least_over_true_peak`, `design.c2.tightness_least` | the least γ₁ of Cor. 6.1 with Controller 2's gain fixed, and its tightness | — |

mod claims;
pub mod design;
pub mod diagnosis;
pub mod scenario;
pub mod tightness;

use serde_json::json;

use crate::error::AppError;
use crate::output::ChapterOutput;
use crate::plot::{Figure, Panel, Series};
use crate::RunOptions;
use claims::{scenario_checks, RoadRuns, Tolerated};
use design::{designs, gain_array, Designs};
use lpvev_lpv::analysis::Tightness;
use lpvev_lpv::synthesis::delayed_feedback::DelayedDesign;
use scenario::{simulate, tolerated_delay, Link, Road, Run, LANE_WIDTH};
use tightness::tightness_json as tj;

/// The runs per road: key, title, which controller (1 or 2), link.
fn run_list() -> Vec<(&'static str, &'static str, usize, Link)> {
    vec![
        (
            "c1_tau40",
            "Controller 1, τ = 40 ms",
            1,
            Link::Constant(0.040),
        ),
        (
            "c2_tau40",
            "Controller 2, τ = 40 ms",
            2,
            Link::Constant(0.040),
        ),
        ("c2_tau0", "Controller 2, τ = 0", 2, Link::Ideal),
        (
            "c1_network",
            "Controller 1, random network",
            1,
            Link::book_network(0),
        ),
        (
            "c2_network",
            "Controller 2, random network",
            2,
            Link::book_network(0),
        ),
    ]
}

fn delayed_json(d: &DelayedDesign, t: [&Tightness; 2]) -> serde_json::Value {
    let tau = d.tau_max;
    json!({
        "gamma_over_true_peak": t[0].ratio,
        "tightness": tj(t[0]),
        "gamma_cert_strict_over_true_peak": t[1].ratio,
        "tightness_strict": tj(t[1]),
        "gain": gain_array(d.gain()),
        "gamma_lmi": d.gamma_lmi,
        "gamma_cert": d.gamma_certified(),
        "gamma_cert_strict": d.delay.analyses.get(1).map(|a| a.gamma),
        "delay_margin_min_s": d.delay.worst_delay_margin(),
        "delayed_hinf_max": d.delay.worst_delayed_hinf(tau),
        "sampled_radius_max": d.delay.worst_sampled_radius(),
        "lmi_margin": d.design.lmi_margin(),
        "delay_margins_s": d
            .delay
            .checks
            .iter()
            .filter(|c| c.bound == tau)
            .map(|c| [c.lambda, c.delay_margin])
            .collect::<Vec<_>>(),
    })
}

/// Runs chapter 6 (see the module documentation).
pub fn run(opts: &RunOptions) -> Result<ChapterOutput, AppError> {
    let p = lpvev_vehicle::presets::car_ch6();
    let mut out = ChapterOutput::new(
        "ch6",
        "Robust H∞ path following with network delay and packet dropout",
    );
    let d = designs(&p)?;
    let k1 = gain_array(d.c1.gain());
    let k2 = gain_array(&d.c2.gains[0]);

    design_checks(&mut out, &d);
    let tight = tightness::tightness(&d)?;
    tightness::check_tightness(&mut out, &tight);

    // Scenario runs.
    let mut runs_json = serde_json::Map::new();
    let mut all_runs: Vec<RoadRuns> = Vec::new();
    for road in [Road::SingleLaneChange, Road::DoubleLaneChange] {
        let mut road_runs = Vec::new();
        let mut rj = serde_json::Map::new();
        for (key, title, which, link) in run_list() {
            let k = if which == 1 { k1 } else { k2 };
            let r = simulate(&p, road, k, &link, true)?;
            rj.insert(
                key.into(),
                serde_json::to_value(&r.metrics).unwrap_or_default(),
            );
            road_runs.push((key, title, r));
        }
        runs_json.insert(road.key().into(), serde_json::Value::Object(rj));
        all_runs.push((road, road_runs));
    }

    // Bisection of the tolerated delay.
    let iterations = if opts.quick { 6 } else { 10 };
    let (hi1, hi2) = (0.4, 0.1);
    let mut tol_json = serde_json::Map::new();
    let mut tolerated = Vec::new();
    for road in [Road::SingleLaneChange, Road::DoubleLaneChange] {
        let t1 = tolerated_delay(&p, road, k1, hi1, iterations)?;
        let t2 = tolerated_delay(&p, road, k2, hi2, iterations)?;
        tol_json.insert(
            road.key().into(),
            json!({ "c1": [t1.0, t1.1], "c2": [t2.0, t2.1] }),
        );
        tolerated.push((road, t1, t2));
    }

    scenario_checks(&mut out, &all_runs, &tolerated, &d);
    let diag = diagnosis::diagnose(&p, &d)?;
    let slc = &all_runs[0].1;
    diag.check(
        &mut out,
        [
            claims::find(slc, "c1_tau40").metrics.e_peak_m,
            claims::find(slc, "c2_tau0").metrics.e_peak_m,
        ],
    );

    // Files.
    for (road, runs) in &all_runs {
        for (key, _, r) in runs {
            let tr = &r.trace;
            let every = |v: &[f64]| -> Vec<f64> { v.iter().step_by(5).copied().collect() };
            out.add_csv(
                format!("{}_{key}.csv", road.key()),
                &[
                    ("t_s", &every(&tr.t)),
                    ("e_m", &every(&tr.e)),
                    ("psi_rad", &every(&tr.psi)),
                    ("beta_rad", &every(&tr.beta)),
                    ("r_radps", &every(&tr.r)),
                    ("delta_f_rad", &every(&tr.delta)),
                    ("delta_f_rate_radps", &every(&tr.delta_dot)),
                    ("rho_1pm", &every(&tr.kappa)),
                    ("sigma_m", &every(&tr.s)),
                    ("x_m", &every(&tr.x)),
                    ("y_m", &every(&tr.y)),
                    ("vx_mps", &every(&tr.vx)),
                    ("ay_mps2", &every(&tr.ay)),
                ],
            )?;
        }
    }
    out.markdown = markdown(&d, &all_runs, &tolerated, iterations)
        + &tightness::markdown(&tight, d.c1.gamma_lmi)
        + &diag.markdown();
    for (road, runs) in &all_runs {
        out.add_figure(
            &format!("{}_errors_steering", road.key()),
            &time_figure(*road, runs),
        )?;
        out.add_figure(
            &format!("{}_trajectory", road.key()),
            &trajectory_figure(*road, runs)?,
        )?;
    }

    out.summary = json!({
        "design": {
            "factorisation_error": d.factorisation_error,
            "c1": delayed_json(&d.c1, [&tight.c1, &tight.c1_strict]),
            "c1_jensen": delayed_json(&d.c1_jensen, [&tight.c1_jensen, &tight.c1_jensen_strict]),
            "c2_min": {
                "gamma": d.c2_min.gamma,
                "gain": gain_array(&d.c2_min.gains[0]),
                "gamma_over_true_peak": tight.c2_min.ratio,
                "tightness": tj(&tight.c2_min),
            },
            "c2": {
                "gamma": d.c2.gamma,
                "gain": k2,
                "delay_margin_s": d.c2_delay_margins,
                "gamma_over_true_peak": tight.c2.ratio,
                "tightness": tj(&tight.c2),
                "gamma_least": tight.c2_least.certified,
                "gamma_least_over_true_peak": tight.c2_least.ratio,
                "tightness_least": tj(&tight.c2_least),
            },
            "c1_relaxation_delay_margin_s": d.c1_relaxation_margin,
            "c2_relaxation_delay_margin_s": d.c2_relaxation_margin,
        },
        "runs": runs_json,
        "tolerated_delay_s": tol_json,
        "bisection": { "iterations": iterations, "upper_start_s": [hi1, hi2] },
        "diagnosis": serde_json::to_value(&diag).unwrap_or_default(),
    });
    Ok(out)
}

fn design_checks(out: &mut ChapterOutput, d: &Designs) {
    out.check(
        "model_factorisation_exact",
        d.factorisation_error < 1e-10,
        format!(
            "max |A(λ) − A₀ − λHE₁|, |B(λ) − B₀ − λHE₂| at λ = ±1: {:.2e}",
            d.factorisation_error
        ),
    );
    for (name, dd) in [("c1", &d.c1), ("c1_jensen", &d.c1_jensen)] {
        out.check(
            format!("{name}_lmi_certificate"),
            dd.design.lmi.holds() && dd.design.grid.holds(),
            format!(
                "synthesis LMI margin {:.2e}; delay-free frozen H∞ ≤ γ_cert on the λ grid: worst {:.3} vs {:.3}",
                dd.design.lmi_margin(),
                dd.design.grid.worst_hinf,
                dd.gamma_certified()
            ),
        );
        let strict = dd.delay.analyses.get(1).map_or(f64::NAN, |a| a.gamma);
        out.check(
            format!("{name}_delay_certificate"),
            dd.delay.failure().is_none() && dd.delay.worst_delay_margin() > 0.0425,
            format!(
                "Thm 6.1-J analysis LMI feasible: γ_cert = {:.3} (40 ms), {:.3} (42.5 ms); Nyquist delay margin ≥ {:.1} ms; lifted ZOH radius ≤ {:.6}; constant-delay H∞ ≤ {:.3}",
                dd.gamma_certified(),
                strict,
                1e3 * dd.delay.worst_delay_margin(),
                dd.delay.worst_sampled_radius(),
                dd.delay.worst_delayed_hinf(dd.tau_max)
            ),
        );
    }
    out.claim(
        "c1_book_gamma_is_certified_below_its_lmi_gamma",
        "the γ of the book's LMI (6.26) for Controller 1 bounds the γ a rigorous delay analysis (Thm 6.1 with Jensen's bound) certifies",
        format!(
            "book (6.26) γ = {:.3}; rigorous Thm 6.1-J analysis γ_cert = {:.3}",
            d.c1.gamma_lmi,
            d.c1.gamma_certified()
        ),
        d.c1.gamma_certified() <= d.c1.gamma_lmi,
    );
    out.check(
        "c2_certificate",
        d.c2.lmi.holds() && d.c2.grid.holds() && d.c2_min.lmi.holds() && d.c2_min.grid.holds(),
        format!(
            "Cor. 6.1: γ₁,min = {:.3}; Controller 2 at γ₁ = {:.3}: worst frozen H∞ {:.3}",
            d.c2_min.gamma, d.c2.gamma, d.c2.grid.worst_hinf
        ),
    );
    let worst2 = d
        .c2_delay_margins
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    let best2 = d.c2_delay_margins.iter().copied().fold(0.0, f64::max);
    out.claim(
        "c2_delay_margin_below_40ms",
        "Controller 2 (designed without the delay) tolerates less than the 40 ms delay: its Nyquist delay margin is below 40 ms at every λ vertex",
        format!(
            "Nyquist delay margins of Controller 2 at λ = −1, 0, 1: {:.1}, {:.1}, {:.1} ms",
            1e3 * d.c2_delay_margins[0],
            1e3 * d.c2_delay_margins[1],
            1e3 * d.c2_delay_margins[2]
        ),
        best2 < 0.040 && worst2 > 0.0,
    );
}

fn deg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x.to_degrees()).collect()
}

fn time_figure(road: Road, runs: &[(&'static str, &'static str, Run)]) -> Figure {
    let shown = ["c1_tau40", "c2_tau40", "c2_tau0"];
    let mut pe = Panel::new("t [s]", "lateral offset e [m]").title("lateral offset");
    let mut pp = Panel::new("t [s]", "heading error ψ [deg]").title("heading error");
    let mut pd = Panel::new("t [s]", "front-wheel angle δ_f [deg]").title("steering angle");
    let mut pz = Panel::new("t [s]", "front-wheel angle δ_f [deg]").title("steering angle (zoom)");
    let mut pr =
        Panel::new("t [s]", "curvature ρ [1/km]").title("road curvature at the projection");
    for (i, key) in shown.iter().enumerate() {
        let (_, title, r) = runs.iter().find(|x| x.0 == *key).expect("run present");
        let tr = &r.trace;
        pe = pe.series(Series::trace(*title, &tr.t, &tr.e).colour(i));
        pp = pp.series(Series::trace(*title, &tr.t, &deg(&tr.psi)).colour(i));
        pd = pd.series(Series::trace(*title, &tr.t, &deg(&tr.delta)).colour(i));
        pz = pz.series(Series::trace(*title, &tr.t, &deg(&tr.delta)).colour(i));
        if i == 0 {
            let k: Vec<f64> = tr.kappa.iter().map(|v| v * 1e3).collect();
            pr = pr.series(Series::trace("ρ(σ)", &tr.t, &k));
        }
    }
    pe = pe
        .hline(0.5 * LANE_WIDTH, "lane edge (CG)")
        .hline(-0.5 * LANE_WIDTH, "")
        .y_range(-3.0, 3.0);
    pp = pp.y_range(-10.0, 10.0);
    let zoom = match road {
        Road::SingleLaneChange => 1.0,
        Road::DoubleLaneChange => 5.0,
    };
    pz = pz.y_range(-zoom, zoom);
    Figure::new(format!("Chapter 6, {}", road.title()))
        .panel(pr)
        .panel(pe)
        .panel(pp)
        .panel(pd)
        .panel(pz)
}

fn trajectory_figure(
    road: Road,
    runs: &[(&'static str, &'static str, Run)],
) -> Result<Figure, AppError> {
    let m = road.manoeuvre()?;
    let path = match m.steering {
        lpvev_vehicle::manoeuvre::Steering::FollowPath(p) => p,
        lpvev_vehicle::manoeuvre::Steering::OpenLoop(_) => {
            return Err(AppError::Other("chapter 6 road without a path".into()))
        }
    };
    let step = 20;
    let idx: Vec<usize> = (0..path.s.len()).step_by(step).collect();
    let border = |sign: f64| -> Vec<(f64, f64)> {
        idx.iter()
            .map(|&i| {
                let h = 0.5 * LANE_WIDTH * sign;
                (
                    path.x[i] - h * path.psi[i].sin(),
                    path.y[i] + h * path.psi[i].cos(),
                )
            })
            .collect()
    };
    let mut panel = Panel::new("X [m]", "Y [m]")
        .title("trajectories against the reference path and its lane")
        .series(
            Series::dashed(
                "reference path",
                idx.iter().map(|&i| (path.x[i], path.y[i])),
            )
            .colour(7),
        )
        .series(Series::line("lane edge (left)", border(1.0)).colour(6))
        .series(Series::line("lane edge (right)", border(-1.0)).colour(5));
    for (i, key) in ["c1_tau40", "c2_tau40", "c2_tau0"].iter().enumerate() {
        let (_, title, r) = runs.iter().find(|x| x.0 == *key).expect("run present");
        panel = panel.series(
            Series::line(
                *title,
                r.trace.x.iter().copied().zip(r.trace.y.iter().copied()),
            )
            .colour(i),
        );
    }
    for (s, off) in road.cones() {
        let (x, y, psi, _) = path.at(s);
        panel = panel.circle(x - off * psi.sin(), y + off * psi.cos(), 0.3, "cone");
    }
    panel = panel.y_range(-3.0, 7.0);
    Ok(Figure::new(format!("Chapter 6, {}: trajectory", road.title())).panel(panel))
}

fn markdown(d: &Designs, all: &[RoadRuns], tolerated: &[Tolerated], iterations: usize) -> String {
    let mut s = String::from(
        "# Chapter 6 — robust H∞ path following with network delay and packet dropout\n\n",
    );
    s.push_str("Design model (6.10) of `car_ch6` at 25 m/s, ±20 % cornering stiffness (λ ∈ [−1, 1]); τ̄ = 40 ms from 30 ms delay + 4 dropouts × 2.5 ms (strict bound 42.5 ms also checked).\n\n");
    s.push_str("## Designs\n\n| design | γ (LMI) | γ certified (Thm 6.1-J analysis, 40 ms) | K = [k_e, k_ψ, k_β, k_r] | min delay margin [ms] |\n|---|---|---|---|---|\n");
    let gk = |k: [f64; 4]| format!("[{:.4}, {:.4}, {:.4}, {:.4}]", k[0], k[1], k[2], k[3]);
    for (name, dd) in [
        ("Controller 1: Thm 6.1, book form (6.26)", &d.c1),
        ("Thm 6.1-J (rigorous synthesis)", &d.c1_jensen),
    ] {
        s.push_str(&format!(
            "| {name} | {:.3} | {:.3} | {} | {:.1} |\n",
            dd.gamma_lmi,
            dd.gamma_certified(),
            gk(gain_array(dd.gain())),
            1e3 * dd.delay.worst_delay_margin()
        ));
    }
    s.push_str(&format!(
        "| Cor. 6.1, min γ₁ | {:.3} | infeasible | {} | — |\n",
        d.c2_min.gamma,
        gk(gain_array(&d.c2_min.gains[0]))
    ));
    s.push_str(&format!(
        "| Controller 2: Cor. 6.1, least gain at γ₁ = 1.03 γ₁,min | {:.3} | infeasible | {} | {:.1} |\n\n",
        d.c2.gamma,
        gk(gain_array(&d.c2.gains[0])),
        1e3 * d.c2_delay_margins.iter().copied().fold(f64::INFINITY, f64::min)
    ));
    s.push_str("The book's LMI (6.26) is not a valid proof (docs/theory/ch6.md#book-proof); Controller 1 is therefore certified by the rigorous Jensen-based analysis LMI of docs/theory/ch6.md#thm-6-1-j, which is feasible at 40 ms and 42.5 ms with a γ below the book LMI's own γ. The sound synthesis (Thm 6.1-J) gives a gain about ten times smaller, hence its larger γ, and is not used in the simulations.\n\n");
    for (road, runs) in all {
        s.push_str(&format!("## {}\n\n| run | e RMS [m] | e peak [m] | ψ RMS [deg] | ψ peak [deg] | δ_f peak [deg] | steering TV [deg] | RMS δ̇_f [deg/s] | max data age [ms] | cone clearance [m] | stable | in lane |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n", road.title()));
        for (_, title, r) in runs {
            let m = &r.metrics;
            s.push_str(&format!(
                "| {title} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} | {:.3} | {:.1} | {} | {} | {} |\n",
                m.e_rms_m,
                m.e_peak_m,
                m.psi_rms_rad.to_degrees(),
                m.psi_peak_rad.to_degrees(),
                m.delta_peak_rad.to_degrees(),
                m.steer_total_variation_rad.to_degrees(),
                m.steer_rate_rms_radps.to_degrees(),
                1e3 * m.max_age_s,
                if m.cone_clearance_m.is_nan() { "—".to_string() } else { format!("{:.3}", m.cone_clearance_m) },
                if m.stable { "yes" } else if m.diverged { "no (diverged)" } else { "no (oscillates)" },
                if m.in_lane { "yes" } else { "no" },
            ));
        }
        s.push('\n');
    }
    s.push_str(&format!("## Largest tolerated constant delay (bisection, {iterations} halvings, stability rule of the scenario module)\n\n| road | Controller 1 [ms] | Controller 2 [ms] |\n|---|---|---|\n"));
    for (road, t1, t2) in tolerated {
        s.push_str(&format!(
            "| {} | {:.1} – {:.1} | {:.1} – {:.1} |\n",
            road.title(),
            1e3 * t1.0,
            1e3 * t1.1,
            1e3 * t2.0,
            1e3 * t2.1
        ));
    }
    s.push_str(&format!(
        "\nFor reference, the Nyquist constant-delay margins of the linear design model at λ = 0 are {:.1} ms (Controller 1: ≥ {:.1} ms over λ) and {:.1} ms (Controller 2); with the simulator's lateral tyre relaxation (σ_α = 0.3 m, 12 ms at 25 m/s) added to the model they become {:.1} ms and {:.1} ms, which is what the nonlinear loop tolerates (less about h/2 = 1.25 ms of sampling age).\n\nStability rule: a run is unstable if it diverges (|e| > 5 m, |ψ| > 0.6 rad or |β| > 0.3 rad) or if, on the final straight, the peak |δ_f| or |e| over the last 2 s is not below 0.9 × the peak over the 2 s before (floors 0.05° and 0.02 m).\n",
        1e3 * d
            .c1
            .delay
            .checks
            .iter()
            .find(|c| c.lambda == 0.0)
            .map_or(f64::NAN, |c| c.delay_margin),
        1e3 * d.c1.delay.worst_delay_margin(),
        1e3 * d.c2_delay_margins[1],
        1e3 * d.c1_relaxation_margin,
        1e3 * d.c2_relaxation_margin
    ));
    s
}
