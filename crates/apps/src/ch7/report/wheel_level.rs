//! Verify the lower level: the tyre-force observer and sliding-mode law on
//! a quarter car with the gain conditions (7.62) held and violated, and
//! the linearised boundary-layer loop with this stack's `Φ` and A7-20's.

use lpvev_vehicle::VehicleParams;

use super::{seconds_or_never, SPEC_PHI};
use crate::ch7::controller::LowerLevel;
use crate::ch7::model::DesignData;
use crate::ch7::wheel::{self, LayerLoopScan, WheelRun};
use crate::{AppError, ChapterOutput};

/// The quarter-car runs and the layer-loop scans.
pub(super) struct WheelStep {
    /// Ramps of 5 kN/s: the conditions hold.
    pub(super) hold: WheelRun,
    /// Ramps of 60 kN/s: violated.
    pub(super) viol: WheelRun,
    /// The layer loop with this stack's `Φ`.
    pub(super) layer: LayerLoopScan,
    /// The layer loop with A7-20's `Φ`.
    pub(super) layer_spec: LayerLoopScan,
}

/// Runs the lower-level checks on the vehicle `p_veh`.
pub(super) fn wheel_level(
    out: &mut ChapterOutput,
    data: &DesignData,
    p_veh: &VehicleParams,
    lower: &LowerLevel,
) -> Result<WheelStep, AppError> {
    let hold = wheel::run(p_veh, lower, 0.6, 20.0, 5000.0)?;
    let viol = wheel::run(p_veh, lower, 0.6, 20.0, 60000.0)?;
    let reached = hold
        .reach_s
        .is_some_and(|t| t <= hold.predicted_reach_s + 2e-3);
    out.check(
        "smc_conditions_imply_convergence",
        hold.design_margin_n_per_s > 0.0
            && hold.max_omega_dot_in_layer <= wheel::OMEGA_DOT_BOUND
            && hold.min_margin_in_layer_n_per_s > 0.0
            && reached
            && hold.max_sigma_after_reach_n <= 1.05 * lower.phi,
        format!(
            "ramps 5 kN/s: η = (ϑ/R)(L − IΩ) − max|Ḟ_x0| = {:.0} N/s > 0 (Ω = {} rad/s², max |ω̇| in the layer {:.1}); |σ| ≤ Φ at {} ≤ |σ₀|/η = {:.4} s; max |σ| afterwards {:.1} N ≤ 1.05 Φ; max |F_x − F_x0| {:.1} N",
            hold.design_margin_n_per_s,
            wheel::OMEGA_DOT_BOUND,
            hold.max_omega_dot_in_layer,
            seconds_or_never(hold.reach_s),
            hold.predicted_reach_s,
            hold.max_sigma_after_reach_n,
            hold.max_force_error_after_reach_n
        ),
    );
    out.check(
        "smc_violated_conditions_lose_tracking",
        viol.design_margin_n_per_s < 0.0 && viol.max_sigma_after_reach_n > 2.0 * lower.phi,
        format!(
            "ramps 60 kN/s: η = {:.0} N/s < 0, max |σ| after entry {:.0} N > 2Φ",
            viol.design_margin_n_per_s, viol.max_sigma_after_reach_n
        ),
    );

    // ---- boundary-layer loop (why Φ = 250 N rather than A7-20's 100 N) ---
    let (v_lo, v_hi) = data.v_range;
    let layer = wheel::scan_layer_loop(p_veh, lower, v_lo, v_hi)?;
    let spec_lower = LowerLevel {
        phi: SPEC_PHI,
        ..*lower
    };
    let layer_spec = wheel::scan_layer_loop(p_veh, &spec_lower, v_lo, v_hi)?;
    out.check(
        "smc_boundary_layer_loop_stable",
        layer.worst_abscissa < 0.0 && layer_spec.worst_abscissa > 0.0,
        format!(
            "linearised layer loop (wheel, tyre relaxation, 10 ms motor lag, observer, ½-period hold) over vx ∈ [{v_lo}, {v_hi}] m/s × F_z ∈ {{0.5, 1, 1.5}} F_z0: Φ = {} N worst Re λ = {:.1} 1/s, min damping {:.3} (stable); A7-20's Φ = {} N: {:+.1} 1/s (min damping {:+.3}) at {:.1} m/s, {:.0} N, {:.1} Hz (unstable)",
            layer.phi_n,
            layer.worst_abscissa,
            layer.min_damping,
            layer_spec.phi_n,
            layer_spec.worst_abscissa,
            layer_spec.min_damping,
            layer_spec.at_speed_mps,
            layer_spec.at_load_n,
            layer_spec.freq_hz
        ),
    );
    Ok(WheelStep {
        hold,
        viol,
        layer,
        layer_spec,
    })
}
