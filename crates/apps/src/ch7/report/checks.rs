//! The scenario claims: S1 spins without control and is stable with it,
//! S2 understeers without control; the controlled slips stay in the stable
//! region; lpvev's lower level removes the book stack's motor-torque
//! oscillation.  The book's claims about the controlled car are evaluated
//! on the book's stack (unbounded allocation (7.48), Φ = 100 N) under
//! their own ids, and on lpvev's stack (bounded allocation, wider boundary
//! layer; not the book's controller) under ids ending in `_lpvev_stack`
//! (docs/theory/ch7.md#results).

use super::runs::ScenarioStep;
use super::{seconds_or_never, SPEC_PHI};
use crate::ch7::scenarios::{Metrics, WHEELS};
use crate::ChapterOutput;

/// The controller stack a claim is evaluated on: the id suffix and the
/// words.
#[derive(Clone, Copy)]
struct Stack {
    suffix: &'static str,
    words: &'static str,
}

/// The book's stack: unbounded (7.48), Φ = 100 N.
const BOOK: Stack = Stack {
    suffix: "",
    words: "with the book's stack (unbounded allocation (7.48), Φ = 100 N)",
};
/// lpvev's stack: bounded allocation and Φ = 250 N.
const LPVEV: Stack = Stack {
    suffix: "_lpvev_stack",
    words: "with lpvev's stack (bounded allocation, Φ = 250 N; not the book's controller)",
};

/// Records every scenario claim.
pub(super) fn check(out: &mut ChapterOutput, step: &ScenarioStep) {
    let (s1u, s2u) = (&step.scen_metrics[0].1, &step.scen_metrics[1].1);
    out.claim(
        "s1_uncontrolled_spins",
        "S1 (lane change with hard braking, μ = 0.6): the uncontrolled car spins (|β| > 0.5 rad within 4 s)",
        format!(
            "uncontrolled: |β| > 0.5 rad at {}, max |β| = {:.2} rad, run stopped (|β| > 1) = {}",
            seconds_or_never(s1u.spin_time_s),
            s1u.max_abs_beta_rad,
            s1u.spun_out
        ),
        s1u.spin_time_s.is_some_and(|t| t < 4.0),
    );
    let book = |i: usize| {
        step.variant_metrics[i]
            .iter()
            .find(|(n, _)| *n == "book")
            .map(|(_, m)| m)
    };
    if let (Some(b1), Some(b2)) = (book(0), book(1)) {
        stability_checks(out, BOOK, [b1, b2], [s1u, s2u]);
        slip_checks(out, BOOK, [b1, b2], [s1u, s2u]);
    }
    let (s1c, s2c) = (&step.scen_metrics[0].0, &step.scen_metrics[1].0);
    stability_checks(out, LPVEV, [s1c, s2c], [s1u, s2u]);
    slip_checks(out, LPVEV, [s1c, s2c], [s1u, s2u]);
    torque_claim(out, step);
}

/// Spin, sideslip, yaw-rate tracking, understeer and final speed of the
/// controlled car `c` (S1, S2) against the uncontrolled `u`.
fn stability_checks(out: &mut ChapterOutput, st: Stack, c: [&Metrics; 2], u: [&Metrics; 2]) {
    let ([s1c, s2c], [s1u, s2u]) = (c, u);
    let (sfx, w) = (st.suffix, st.words);
    out.claim(
        format!("s1_controlled_stable{sfx}"),
        format!("S1: the controlled car {w} does not spin and keeps |β| below 0.1 rad"),
        format!(
            "controlled: max |β| = {:.3} rad < 0.1, no spin",
            s1c.max_abs_beta_rad
        ),
        s1c.spin_time_s.is_none() && s1c.max_abs_beta_rad < 0.1,
    );
    out.claim(
        format!("s1_controlled_tracks_yaw_rate{sfx}"),
        format!("S1: the controlled car {w} tracks the yaw-rate reference, with maximum and RMS errors below half the uncontrolled car's"),
        format!(
            "max |r − r_r|: controlled {:.3} vs uncontrolled {:.3} rad/s; RMS {:.4} vs {:.4} rad/s (uncontrolled until its spin stop at {:.2} s)",
            s1c.max_abs_yaw_error_radps, s1u.max_abs_yaw_error_radps, s1c.rms_yaw_error_radps, s1u.rms_yaw_error_radps, s1u.t_end_s
        ),
        s1c.max_abs_yaw_error_radps < 0.5 * s1u.max_abs_yaw_error_radps
            && s1c.rms_yaw_error_radps < 0.5 * s1u.rms_yaw_error_radps,
    );
    out.claim(
        format!("s2_controlled_beta_near_zero{sfx}"),
        format!("S2 (J-turn, μ = 0.2, 1.2× mass): the controlled car {w} keeps |β| below 0.06 rad"),
        format!(
            "controlled max |β| = {:.3} rad < 0.06",
            s2c.max_abs_beta_rad
        ),
        s2c.max_abs_beta_rad < 0.06,
    );
    out.claim(
        format!("s2_uncontrolled_understeers{sfx}"),
        format!("S2: the uncontrolled car understeers (yaw-rate deficit, growing radius) while the controlled one {w} tracks the reference"),
        format!(
            "RMS(r − r_r): uncontrolled {:.4} vs controlled {:.4} rad/s; mean yaw-rate deficit (understeer > 0) {:.4} vs {:.4} rad/s; β stays small uncontrolled ({:.3} rad < 0.06); the radius grows: distance to the desired path {:.2} vs {:.2} m",
            s2u.rms_yaw_error_radps, s2c.rms_yaw_error_radps, s2u.mean_yaw_deficit_radps, s2c.mean_yaw_deficit_radps, s2u.max_abs_beta_rad,
            s2u.max_path_deviation_m, s2c.max_path_deviation_m
        ),
        s2u.rms_yaw_error_radps > 1.5 * s2c.rms_yaw_error_radps
            && s2u.mean_yaw_deficit_radps > 0.0
            && s2u.mean_yaw_deficit_radps > 2.0 * s2c.mean_yaw_deficit_radps.abs()
            && s2u.max_abs_beta_rad < 0.06
            && s2u.max_path_deviation_m > 5.0 * s2c.max_path_deviation_m,
    );
    out.claim(
        format!("s2_controlled_ends_slower{sfx}"),
        format!("S2: the controlled car {w} ends the manoeuvre slower than the uncontrolled one"),
        format!(
            "final speed: controlled {:.2} vs uncontrolled {:.2} m/s",
            s2c.final_vx_mps, s2u.final_vx_mps
        ),
        s2c.final_vx_mps < s2u.final_vx_mps,
    );
}

/// Every wheel of the controlled car `c` inside the stable slip region,
/// the uncontrolled `u` outside.
fn slip_checks(out: &mut ChapterOutput, st: Stack, c: [&Metrics; 2], u: [&Metrics; 2]) {
    for (key, c, u) in [("s1", c[0], u[0]), ("s2", c[1], u[1])] {
        let per_wheel: Vec<String> = WHEELS
            .iter()
            .zip(&c.wheels)
            .map(|(w, s)| {
                format!(
                    "{} λ {:.3} (|κ|/κᵖ {:.3}, |α|/αᵖ {:.3})",
                    w.to_uppercase(),
                    s.max_radius,
                    s.max_kappa_ratio,
                    s.max_alpha_ratio
                )
            })
            .collect();
        out.claim(
            format!("{key}_controlled_slips_in_stable_region{}", st.suffix),
            format!("{}: every wheel of the controlled car {} stays inside the stable slip region (normalised slip circle ≤ 1) while the uncontrolled car leaves it", key.to_uppercase(), st.words),
            format!(
                "λ = √((κ/κ^peak)² + (α/α^peak)²) ≤ 1 on every wheel while vx > 2 m/s (peaks of the Magic-Formula curves at each sample's load, by scan): controlled {}; uncontrolled max λ = {:.2} (outside for {:.2} s)",
                per_wheel.join(", "),
                u.max_slip_circle,
                u.wheels.iter().fold(0.0f64, |m, w| m.max(w.time_outside_s))
            ),
            c.wheels.iter().all(|w| w.max_radius <= 1.0) && u.max_slip_circle > 1.0,
        );
    }
}

/// lpvev's lower level against the book stack's motor-torque oscillation.
fn torque_claim(out: &mut ChapterOutput, step: &ScenarioStep) {
    let (scen_metrics, variant_metrics) = (&step.scen_metrics, &step.variant_metrics);
    let (s1c, s2c) = (&scen_metrics[0].0, &scen_metrics[1].0);
    let book_osc: Vec<f64> = variant_metrics
        .iter()
        .map(|vm| vm[0].1.torque_hf_rms_nm)
        .collect();
    let book_circle: Vec<f64> = variant_metrics
        .iter()
        .map(|vm| vm[0].1.max_slip_circle)
        .collect();
    out.claim(
        "motor_torque_oscillation_removed",
        "lpvev's lower level (bounded allocation, Φ = 250 N; not the book's) removes the motor-torque oscillation of the book's stack: high-frequency torque RMS below 20 % of the book stack's in S1 and S2",
        format!(
            "high-pass RMS of the motor torques (worst wheel, > ≈ 9 Hz): S1 {:.1} N·m vs {:.1} N·m at {:.1} Hz with the book's stack (unbounded (7.48), Φ = {SPEC_PHI} N; max λ {:.2}); S2 {:.1} vs {:.1} N·m at {:.1} Hz (max λ {:.2})",
            s1c.torque_hf_rms_nm,
            book_osc[0],
            variant_metrics[0][0].1.torque_hf_freq_hz,
            book_circle[0],
            s2c.torque_hf_rms_nm,
            book_osc[1],
            variant_metrics[1][0].1.torque_hf_freq_hz,
            book_circle[1]
        ),
        s1c.torque_hf_rms_nm < 0.2 * book_osc[0] && s2c.torque_hf_rms_nm < 0.2 * book_osc[1],
    );
}
