//! Tabulate: `summary.json` (design, input bound, allocation, wheel level;
//! the scenario entries are added by the caller) and the markdown report.

use serde_json::json;

use super::allocation::AllocationStep;
use super::design::DesignStep;
use super::eta_text;
use super::files::strip_samples;
use super::wheel_level::WheelStep;
use super::SPEC_PHI;
use crate::ch7::controller::LowerLevel;
use crate::ch7::model::DesignData;
use crate::ch7::scenarios::Metrics;
use crate::ch7::{self, PROTOTYPE_GAMMA1_STAR, PROTOTYPE_GAMMA2};

/// The `summary.json` object without the scenario entries.
pub(super) fn summary(
    data: &DesignData,
    ds: &DesignStep,
    al: &AllocationStep,
    wl: &WheelStep,
) -> serde_json::Value {
    let DesignStep {
        g1_star,
        des,
        gains,
        ex_abs,
        ex_hd,
        ex_hw,
        ib,
        tight,
    } = ds;
    let tj = super::tightness::tightness_json;
    let AllocationStep {
        qp_err,
        cases,
        sum709,
        mz709,
        f710_02,
        sums,
        box_err,
        box_cases,
        ..
    } = al;
    let WheelStep {
        hold,
        viol,
        layer,
        layer_spec,
    } = wl;
    let g: Vec<[f64; 2]> = gains.to_vec();
    json!({
        "design": {
            "gamma1_star": g1_star,
            "gamma1": des.gamma1,
            "gamma2": des.gamma2,
            "gains": g,
            "q": ch7::rows2(&des.q),
            "lmi_margin": des.lmi_margin(),
            "worst_hinf_d": des.grid_d.worst_hinf,
            "worst_hinf_w": des.grid_w.worst_hinf,
            "exact_worst_abscissa": ex_abs,
            "exact_worst_hinf_d": ex_hd,
            "exact_worst_hinf_w": ex_hw,
            "gamma_over_true_peak": tight.g2_corners.ratio,
            "tightness": tj(&tight.g2_corners),
            "gamma1_over_true_peak": tight.g1_corners.ratio,
            "tightness_gamma1": tj(&tight.g1_corners),
            "tightness_exact": { "gamma1": tj(&tight.g1_exact), "gamma2": tj(&tight.g2_exact) },
            "tightness_fixed_gains": { "gamma1": tj(&tight.g1_least), "gamma2": tj(&tight.g2_least) },
            "input_peak_nm": des.input_peak,
            "u_max_nm": data.u_max,
            "zeta": data.zeta,
            "prototype_gamma1_star": PROTOTYPE_GAMMA1_STAR,
            "prototype_gamma2": PROTOTYPE_GAMMA2,
        },
        "input_bound": ib,
        "allocation": {
            "qp_max_rel_error": qp_err,
            "cases": cases,
            "t709_sum_fx_n": sum709,
            "t709_mz_n": mz709,
            "t710_fx1_n": f710_02[0],
            "t710_fx3_n": f710_02[2],
            "t710_sum_fx_n": f710_02.iter().sum::<f64>(),
            "t710_sum_fx_psi005_n": sums[sums.len() - 1],
            "box_max_rel_error": box_err,
            "box_cases": box_cases,
        },
        "wheel": {
            "holds": strip_samples(hold),
            "violated": strip_samples(viol),
            "layer_loop": layer,
            "layer_loop_spec_phi": layer_spec,
        },
    })
}

/// Formats one metric of a run for the markdown table.
type MetricCell = fn(&Metrics) -> String;

pub(super) fn markdown(
    g1_star: f64,
    des: &lpvev_lpv::synthesis::input_constrained::InputConstrainedDesign,
    scen: &[(Metrics, Metrics)],
    variants: &[Vec<(&str, Metrics)>],
    lower: &LowerLevel,
) -> String {
    let mut s = String::from("# Chapter 7 — LPV lateral control of an FWIA EV\n\n");
    s.push_str("## Higher-level design (Theorem 7.2, Lemma 7.3)\n\n");
    s.push_str(&format!(
        "γ₁* = {g1_star:.4}, prescribed γ₁ = 1.5 γ₁* = {:.4}, minimised γ₂ = {:.4}; worst frozen H∞ norms {:.4} (d → z) and {:.4} (w → z); input peak on the ellipsoid {:.1} N·m of u_max = {:.0} N·m.\n\n",
        des.gamma1, des.gamma2, des.grid_d.worst_hinf, des.grid_w.worst_hinf, des.input_peak, des.constraint.u_max
    ));
    s.push_str("| vertex (1/vx, 1/vx²) | k_β [N·m/rad] | k_r [N·m·s/rad] |\n|---|---|---|\n");
    for (i, (k, rho)) in des.gains.iter().zip(des.map.vertex_premises()).enumerate() {
        s.push_str(&format!(
            "| {} ({:.4}, {:.5}) | {:.0} | {:.0} |\n",
            i + 1,
            rho[0],
            rho[1],
            k[(0, 0)],
            k[(0, 1)]
        ));
    }
    s.push_str("\n## Scenarios (same driver inputs)\n\n");
    s.push_str(&format!(
        "Two controller stacks share the higher level K(ρ): **the book's stack** — the closed-form allocation (7.48) without force bounds and the sliding-mode law with Φ = {SPEC_PHI} N (A7-20) — and **lpvev's stack** — the bounded allocation (per-wheel force bounds at λ = η = {}) and Φ = {} N, which are not in the book (docs/theory/ch7.md#corrections). The book's claims are evaluated on the book's stack; the `_lpvev_stack` claims on lpvev's.\n\n",
        eta_text(lower),
        lower.phi
    ));
    s.push_str("| metric | S1 book's stack | S1 lpvev's stack | S1 uncontrolled | S2 book's stack | S2 lpvev's stack | S2 uncontrolled |\n|---|---|---|---|---|---|---|\n");
    let book = |i: usize| {
        variants[i]
            .iter()
            .find(|(n, _)| *n == "book")
            .map(|(_, m)| m)
    };
    if let (Some(b1), Some(b2)) = (book(0), book(1)) {
        for (name, f) in scenario_rows() {
            s.push_str(&format!(
                "| {name} | {} | {} | {} | {} | {} | {} |\n",
                f(b1),
                f(&scen[0].0),
                f(&scen[0].1),
                f(b2),
                f(&scen[1].0),
                f(&scen[1].1)
            ));
        }
    }
    s.push_str("\nS1: without control the rear wheels lock under the equal brake split and the car spins. S2: on μ = 0.2 the uncontrolled car understeers (large yaw-rate error, small β) and its driven inner wheels spin up. Stable region: λ = √((κ/κ^peak)² + (α/α^peak)²) ≤ 1 with the peaks of each tyre's Magic-Formula curves at its load; the table gives the largest λ per wheel of each stack and the claims which of them stay inside.\n\n");
    s.push_str("### Lower-level variants (controlled, same design)\n\n| stack | S1 max λ | S1 RMS(r − r_r) | S1 torque HF RMS [N·m] | S2 max λ | S2 RMS(r − r_r) | S2 torque HF RMS [N·m] |\n|---|---|---|---|---|---|---|\n");
    let mut all: Vec<(String, &Metrics, &Metrics)> = vec![(
        format!(
            "lpvev's stack: bounds η = {}, Φ = {} N",
            eta_text(lower),
            lower.phi
        ),
        &scen[0].0,
        &scen[1].0,
    )];
    let names = [
        ("book", "book: unbounded (7.48), Φ = 100 N"),
        ("bounds_only", "bounds, Φ = 100 N"),
        ("phi_only", "unbounded (7.48), Φ = 250 N"),
    ];
    for (k, (name, _)) in variants[0].iter().enumerate() {
        let label = names
            .iter()
            .find(|(n, _)| n == name)
            .map_or(name.to_string(), |(_, l)| l.to_string());
        all.push((label, &variants[0][k].1, &variants[1][k].1));
    }
    for (label, a, b) in all {
        s.push_str(&format!(
            "| {label} | {:.2} | {:.4} | {:.1} | {:.2} | {:.4} | {:.1} |\n",
            a.max_slip_circle,
            a.rms_yaw_error_radps,
            a.torque_hf_rms_nm,
            b.max_slip_circle,
            b.rms_yaw_error_radps,
            b.torque_hf_rms_nm
        ));
    }
    s.push_str("\nThe book's allocation keeps asking saturated tyres for the driver's force, so the wheels pass their peak slip (max λ above 1 in both scenarios) and the slip weights switch in a relay cycle; with Φ = 100 N the linearised boundary-layer loop is also unstable below ≈ 5.5 m/s and barely damped below 8 m/s (S2 runs at 5–8.5 m/s). Both cause the motor-torque oscillation; lpvev's force bounds keep the slips inside, its Φ = 250 N stabilises the layer loop.\n");
    s
}

/// The rows of the scenario table: label and cell format.
fn scenario_rows() -> [(&'static str, MetricCell); 13] {
    [
        ("RMS(r − r_r) [rad/s]", |m| {
            format!("{:.4}", m.rms_yaw_error_radps)
        }),
        ("max \\|r − r_r\\| [rad/s]", |m| {
            format!("{:.3}", m.max_abs_yaw_error_radps)
        }),
        ("max \\|β\\| [rad]", |m| {
            format!("{:.3}", m.max_abs_beta_rad)
        }),
        ("max \\|αᵢ\\| [rad]", |m| {
            format!("{:.3}", m.max_abs_slip_angle_rad)
        }),
        ("max \\|κᵢ\\| (vx > 2 m/s)", |m| {
            format!("{:.3}", m.max_abs_slip_ratio)
        }),
        ("max λ FL / FR / RL / RR (vx > 2 m/s)", |m| {
            let w: Vec<String> = m
                .wheels
                .iter()
                .map(|w| format!("{:.2}", w.max_radius))
                .collect();
            w.join(" / ")
        }),
        ("time with some λ > 1 [s]", |m| {
            format!(
                "{:.2}",
                m.wheels.iter().fold(0.0f64, |a, w| a.max(w.time_outside_s))
            )
        }),
        ("motor-torque high-pass RMS [N·m] @ [Hz]", |m| {
            format!("{:.1} @ {:.1}", m.torque_hf_rms_nm, m.torque_hf_freq_hz)
        }),
        ("max a_sum [g]", |m| format!("{:.2}", m.max_asum_g)),
        ("share of the driver's force allocated", |m| {
            m.driver_force_ratio
                .map_or("—".into(), |r| format!("{:.0} %", 100.0 * r))
        }),
        ("spin-out (\\|β\\| > 0.5) [s]", |m| {
            m.spin_time_s.map_or("—".into(), |t| format!("{t:.2}"))
        }),
        ("final Y [m] / vx [m/s]", |m| {
            format!("{:.1} / {:.2}", m.final_y_m, m.final_vx_mps)
        }),
        ("max distance to desired path [m]", |m| {
            format!("{:.2}", m.max_path_deviation_m)
        }),
    ]
}
