//! Design and verify the higher level: Theorem 7.2 with Lemma 7.3, its
//! LMI certificate, the frozen-loop H∞ bounds, the input bound on the
//! ellipsoid, the exact (bilinear) plant family and linear simulations of
//! the input bound.

use lpvev_lpv::synthesis::input_constrained::InputConstrainedDesign;

use crate::ch7::model::DesignData;
use crate::ch7::{self, InputBoundSim, PROTOTYPE_GAMMA1_STAR, PROTOTYPE_GAMMA2};
use crate::{AppError, ChapterOutput};

/// The higher-level design and its verification numbers.
pub(super) struct DesignStep {
    /// `γ₁*` of step 0.
    pub(super) g1_star: f64,
    /// The certified design.
    pub(super) des: InputConstrainedDesign,
    /// Its vertex gains.
    pub(super) gains: [[f64; 2]; 4],
    /// Worst spectral abscissa of the exact plant family.
    pub(super) ex_abs: f64,
    /// Worst `‖T_dz‖∞` of the exact family.
    pub(super) ex_hd: f64,
    /// Worst `‖T_wz‖∞` of the exact family.
    pub(super) ex_hw: f64,
    /// The linear simulations of the input bound.
    pub(super) ib: InputBoundSim,
    /// How tight `γ₁` and `γ₂` are (docs/theory/ch7.md#tightness).
    pub(super) tight: super::tightness::Tightnesses,
}

/// Designs and records the design checks.
pub(super) fn design(
    out: &mut ChapterOutput,
    data: &DesignData,
    quick: bool,
) -> Result<DesignStep, AppError> {
    let grid = if quick { 41 } else { 101 };
    let (g1_star, des) = ch7::design(data, grid)?;
    let gains = ch7::gain_array(&des);
    out.check(
        "design_lmi_certificate",
        des.lmi.holds() && des.lmi_margin() > 0.0,
        format!(
            "{} LMIs, tightest strict margin {:.3e}",
            des.lmi.entries.len(),
            des.lmi_margin()
        ),
    );
    out.check(
        "design_hinf_d_bound",
        des.grid_d.holds() && des.grid_d.worst_hinf <= des.gamma1,
        format!(
            "27 corner plants × {} frozen loops: worst ‖T_dz‖∞ = {:.4} ≤ γ₁ = {:.4}, worst abscissa {:.3}",
            des.grid_d.points.len() / 27,
            des.grid_d.worst_hinf,
            des.gamma1,
            des.grid_d.worst_abscissa
        ),
    );
    out.check(
        "design_hinf_w_bound",
        des.grid_w.holds() && des.grid_w.worst_hinf <= des.gamma2,
        format!(
            "worst ‖T_wz‖∞ = {:.4} ≤ γ₂ = {:.4}",
            des.grid_w.worst_hinf, des.gamma2
        ),
    );
    out.check(
        "design_input_bound_on_ellipsoid",
        des.input_peak <= data.u_max * (1.0 + 1e-6),
        format!(
            "max √(ζ K Q Kᵀ) = {:.2} N·m ≤ u_max = {} N·m",
            des.input_peak, data.u_max
        ),
    );
    let (ex_abs, ex_hd, ex_hw) = ch7::exact_family_check(data, &des, if quick { 16 } else { 61 })?;
    out.check(
        "design_exact_plant_family",
        ex_abs < 0.0 && ex_hd <= des.gamma1 && ex_hw <= des.gamma2,
        format!(
            "exact bilinear plants: worst Re λ = {ex_abs:.3} 1/s, ‖T_dz‖∞ ≤ {ex_hd:.4}, ‖T_wz‖∞ ≤ {ex_hw:.4}"
        ),
    );
    let rel1 = g1_star / PROTOTYPE_GAMMA1_STAR - 1.0;
    let rel2 = des.gamma2 / PROTOTYPE_GAMMA2 - 1.0;
    out.check(
        "design_gammas_match_prototype",
        rel1.abs() < 0.02 && rel2.abs() < 0.02,
        format!(
            "γ₁* = {g1_star:.4} (prototype {PROTOTYPE_GAMMA1_STAR}, {:+.2} %), γ₂ = {:.4} (prototype {PROTOTYPE_GAMMA2}, {:+.2} %)",
            100.0 * rel1,
            des.gamma2,
            100.0 * rel2
        ),
    );
    let tight = super::tightness::tightness(data, &des)?;
    super::tightness::check(out, &tight);
    let ib = ch7::input_bound_simulation(data, &des)?;
    out.check(
        "input_bound_linear_simulation",
        ib.disturbance_max_u_ratio <= 1.0
            && ib.boundary_max_u_ratio <= 1.0 + 1e-9
            && ib.disturbance_max_v_over_zeta <= 1.0
            && ib.boundary_max_v_over_zeta <= 1.0 + 1e-9,
        format!(
            "{} runs: energy-bounded disturbances max |u|/u_max = {:.3e}, ξᵀPξ/ζ ≤ {:.3e}; from the ellipsoid boundary max |u|/u_max = {:.4}, ξᵀPξ/ζ ≤ {:.6}",
            ib.runs,
            ib.disturbance_max_u_ratio,
            ib.disturbance_max_v_over_zeta,
            ib.boundary_max_u_ratio,
            ib.boundary_max_v_over_zeta
        ),
    );
    Ok(DesignStep {
        g1_star,
        des,
        gains,
        ex_abs,
        ex_hd,
        ex_hw,
        ib,
        tight,
    })
}
