//! The scenario claims of chapter 6 (docs/theory/ch6.md#results): stability,
//! oscillation, tracking and cone clearance of Controllers 1 and 2 on both
//! roads, the tolerated delays, and the checks of those delays against the
//! Nyquist margin of the linear model.

use super::design::Designs;
use super::scenario::{self, Road, Run, RunMetrics, LANE_WIDTH};
use crate::output::ChapterOutput;

/// Residual steering amplitude on the final straight above which a run
/// oscillates: the peak `|δ_f|` over the last settling window `[rad]`,
/// 1°, twenty times the settling floor of the stability rule
/// (docs/theory/ch6.md#oscillation).
pub const OSCILLATION_AMPLITUDE: f64 = std::f64::consts::PI / 180.0;

/// "About as well": the RMS lateral offset of Controller 1 at 40 ms may
/// exceed Controller 2's at `τ = 0` by this factor
/// (docs/theory/ch6.md#tracking).
pub const TRACKING_TOLERANCE: f64 = 1.1;

/// One road's runs: `(key, title, run)`.
pub(super) type RoadRuns = (Road, Vec<(&'static str, &'static str, Run)>);
/// One road's bisection brackets for Controllers 1 and 2 [s].
pub(super) type Tolerated = (Road, (f64, f64), (f64, f64));

pub(super) fn find<'a>(runs: &'a [(&'static str, &'static str, Run)], key: &str) -> &'a Run {
    &runs
        .iter()
        .find(|r| r.0 == key)
        .expect("every run key is simulated")
        .2
}

pub(super) fn scenario_checks(
    out: &mut ChapterOutput,
    all: &[RoadRuns],
    tolerated: &[Tolerated],
    d: &Designs,
) {
    for (road, runs) in all {
        let k = road.key();
        let c1 = &find(runs, "c1_tau40").metrics;
        let c2 = &find(runs, "c2_tau40").metrics;
        let c20 = &find(runs, "c2_tau0").metrics;
        let c1n = &find(runs, "c1_network").metrics;
        out.claim(
            format!("{k}_c1_tau40_stable_in_lane"),
            format!(
                "{}: Controller 1 with the 40 ms delay is stable and keeps the car in the lane",
                road.key()
            ),
            format!(
                "stable {}, peak |e| {:.3} m (< {:.2} m), decay ratios δ {:.3}, e {:.3}",
                c1.stable,
                c1.e_peak_m,
                0.5 * LANE_WIDTH,
                c1.delta_decay_ratio,
                c1.e_decay_ratio
            ),
            c1.stable && c1.in_lane,
        );
        oscillation_claim(out, *road, c1, c2, c20);
        tracking_claims(out, *road, c1, c2, c20);
        out.claim(
            format!("{k}_c2_tau0_stable_in_lane"),
            format!(
                "{}: Controller 2 without delay is stable and keeps the car in the lane",
                road.key()
            ),
            format!("stable {}, peak |e| {:.3} m", c20.stable, c20.e_peak_m),
            c20.stable && c20.in_lane,
        );
        out.claim(
            format!("{k}_c1_tau40_smoother_than_c2_tau40"),
            format!("{}: with the 40 ms delay Controller 1 steers more smoothly than Controller 2 (lower RMS steering rate)", road.key()),
            format!(
                "RMS steering rate {:.4} vs {:.4} rad/s; total variation {:.3} vs {:.3} rad",
                c1.steer_rate_rms_radps,
                c2.steer_rate_rms_radps,
                c1.steer_total_variation_rad,
                c2.steer_total_variation_rad
            ),
            c1.steer_rate_rms_radps < c2.steer_rate_rms_radps,
        );
        out.claim(
            format!("{k}_c1_random_network_stable_age_bounded"),
            format!("{}: Controller 1 on the random network (delay and dropouts) is stable, in the lane, with data no older than 42.5 ms", road.key()),
            format!(
                "stable {}, peak |e| {:.3} m, largest data age {:.2} ms (≤ 42.5 ms)",
                c1n.stable,
                c1n.e_peak_m,
                1e3 * c1n.max_age_s
            ),
            c1n.stable && c1n.in_lane && c1n.max_age_s <= 0.0425 + 1e-9,
        );
    }
    for (road, t1, t2) in tolerated {
        let k = road.key();
        out.claim(
            format!("{k}_tolerated_delay_c1_above_40ms_c2_below"),
            format!("{}: the largest delay the simulated car tolerates is above 40 ms with Controller 1 and below it with Controller 2", road.key()),
            format!(
                "Controller 1 ∈ [{:.1}, {:.1}] ms, Controller 2 ∈ [{:.1}, {:.1}] ms",
                1e3 * t1.0,
                1e3 * t1.1,
                1e3 * t2.0,
                1e3 * t2.1
            ),
            t1.0 > 0.040 && t2.1 < 0.040,
        );
        // Independent truth: the Nyquist margin of the linear model with
        // the simulator's tyre relaxation (λ = 0), less the mean sampling
        // age h/2 of the 2.5 ms ZOH.
        for (name, t, predicted) in [
            ("c1", t1, d.c1_relaxation_margin),
            ("c2", t2, d.c2_relaxation_margin),
        ] {
            let predicted = predicted - 0.5 * scenario::SAMPLE_PERIOD;
            let mid = 0.5 * (t.0 + t.1);
            out.check(
                format!("{k}_{name}_tolerated_delay_matches_nyquist"),
                (mid - predicted).abs() <= 0.15 * predicted,
                format!(
                    "simulated {:.2} ms vs Nyquist margin of the linear model with tyre relaxation − h/2 = {:.2} ms (tolerance 15 %)",
                    1e3 * mid,
                    1e3 * predicted
                ),
            );
        }
    }
}

/// Controller 2 at 40 ms diverges or keeps oscillating on the final
/// straight; the numbers state the margin of the criterion both ways.
fn oscillation_claim(
    out: &mut ChapterOutput,
    road: Road,
    c1: &RunMetrics,
    c2: &RunMetrics,
    c20: &RunMetrics,
) {
    let a2 = |m: &RunMetrics| m.delta_settle_peaks_rad[1];
    let deg = |x: f64| x.to_degrees();
    out.claim(
        format!("{}_c2_tau40_unstable", road.key()),
        format!(
            "{}: Controller 2 with the 40 ms delay is unstable (it diverges, or its steering keeps oscillating on the final straight with a residual amplitude above {:.0}°)",
            road.key(),
            deg(OSCILLATION_AMPLITUDE)
        ),
        format!(
            "diverged {}; residual peak |δ_f| over the last {:.0} s: Controller 2 at 40 ms {:.2}° ({:.0}× the {:.0}° threshold), Controller 1 at 40 ms {:.4}°, Controller 2 at τ = 0 {:.4}° ({:.0}× and {:.0}× below it); envelope ratio A₂/A₁ of Controller 2 {:.3} (the stability rule's {:.1}: margin {:.0} %); peak |e| {:.3} m",
            c2.diverged,
            scenario::SETTLE_WINDOW,
            deg(a2(c2)),
            a2(c2) / OSCILLATION_AMPLITUDE,
            deg(OSCILLATION_AMPLITUDE),
            deg(a2(c1)),
            deg(a2(c20)),
            OSCILLATION_AMPLITUDE / a2(c1).max(1e-12),
            OSCILLATION_AMPLITUDE / a2(c20).max(1e-12),
            c2.delta_decay_ratio,
            scenario::DECAY_RATIO,
            100.0 * (c2.delta_decay_ratio / scenario::DECAY_RATIO - 1.0),
            c2.e_peak_m
        ),
        c2.diverged || a2(c2) >= OSCILLATION_AMPLITUDE,
    );
}

/// The book's tracking and clearance comparisons of Controller 1 (40 ms)
/// with Controller 2 (40 ms and delay-free).
fn tracking_claims(
    out: &mut ChapterOutput,
    road: Road,
    c1: &RunMetrics,
    c2: &RunMetrics,
    c20: &RunMetrics,
) {
    let k = road.key();
    out.claim(
        format!("{k}_c1_tau40_tracks_better_than_c2_tau40"),
        format!("{k}: with the 40 ms delay, Controller 1 follows the path with a lower RMS lateral offset than Controller 2"),
        format!(
            "RMS e: Controller 1 {:.3} m vs Controller 2 {:.3} m (peak {:.3} vs {:.3} m)",
            c1.e_rms_m, c2.e_rms_m, c1.e_peak_m, c2.e_peak_m
        ),
        c1.e_rms_m < c2.e_rms_m,
    );
    out.claim(
        format!("{k}_c1_tau40_tracks_like_c2_tau0"),
        format!("{k}: Controller 1 with the 40 ms delay follows the path about as well as Controller 2 without delay (RMS lateral offset at most {TRACKING_TOLERANCE}× Controller 2's)"),
        format!(
            "RMS e: Controller 1 (40 ms) {:.3} m vs Controller 2 (τ = 0) {:.3} m, ratio {:.2}",
            c1.e_rms_m,
            c20.e_rms_m,
            c1.e_rms_m / c20.e_rms_m
        ),
        c1.e_rms_m <= TRACKING_TOLERANCE * c20.e_rms_m,
    );
    if !road.cones().is_empty() {
        out.claim(
            format!("{k}_c1_tau40_clears_the_cone"),
            format!("{k}: Controller 1 with the 40 ms delay passes the cone with no less clearance than Controller 2 with the delay or without it"),
            format!(
                "least clearance body edge–cone: Controller 1 (40 ms) {:.3} m, Controller 2 (40 ms) {:.3} m, Controller 2 (τ = 0) {:.3} m",
                c1.cone_clearance_m, c2.cone_clearance_m, c20.cone_clearance_m
            ),
            c1.cone_clearance_m >= c2.cone_clearance_m
                && c1.cone_clearance_m >= c20.cone_clearance_m,
        );
    }
}
