//! Observer 1 and Observer 2 of Section 2.4 (docs/theory/ch2.md#egv), designed under identical
//! conditions.

use faer::Mat;
use lpvev_lpv::model::BicycleParams;
use lpvev_lpv::polytope::WeightError;
use lpvev_lpv::synthesis::sliding_mode_observer::{
    egv_polytope, sliding_mode_observer, SlidingModeDesign, SmoOptions, SmoProblem,
};
use lpvev_vehicle::VehicleParams;

use crate::error::AppError;

/// The design settings shared by both observers (docs/theory/ch2.md#defaults, with
/// the design model of the simulated vehicle).
#[derive(Clone, Debug, PartialEq)]
pub struct DesignConfig {
    /// The design model's parameters.
    pub model: BicycleParams,
    /// Speed range of the polytope [m/s] (`[1, 10]`).
    pub v_range: (f64, f64),
    /// Weight-error range of Observer 1 (2.36): `kᵢ ∈ [0.9, 1.1]`.
    pub k_range: (f64, f64),
    /// `δ₁ ≥ |M_z|` [N·m]: `μ m g l_s/2` with μ = 1, l_s = 1.372 m.
    pub delta1: f64,
    /// LMI and λ-search options (identical for both observers; the
    /// defaults of `SmoOptions`, no decay-rate constraint).
    pub options: SmoOptions,
}

/// The bicycle model of the simulated vehicle `p` in its linear regime
/// ([`crate::ch3::egv::linear_model`]: `m`, `iz`, `lf`, `lr` of the preset and
/// the small-slip axle stiffnesses `2·B·C·D` of its Magic Formula at the
/// static axle loads).
pub fn design_model(p: &VehicleParams) -> BicycleParams {
    crate::ch3::egv::linear_model(p)
}

impl DesignConfig {
    /// The defaults with the design model of the simulated vehicle `p`
    /// ([`design_model`]) and `δ₁ = μ m g l_s/2` with its mass.
    pub fn for_vehicle(p: &VehicleParams) -> Self {
        Self::with_model(design_model(p))
    }

    /// The defaults with the design model `model` and `δ₁ = μ m g l_s/2`
    /// with its mass (μ = 1, l_s = 1.372 m).
    pub fn with_model(model: BicycleParams) -> Self {
        DesignConfig {
            delta1: model.m * 9.81 * 1.372 / 2.0,
            model,
            ..DesignConfig::default()
        }
    }
}

impl Default for DesignConfig {
    /// The linear-regime model of the simulated EGV (`presets::egv_ch2`).
    fn default() -> Self {
        let model = design_model(&lpvev_vehicle::presets::egv_ch2());
        DesignConfig {
            delta1: model.m * 9.81 * 1.372 / 2.0,
            model,
            v_range: (1.0, 10.0),
            k_range: (0.9, 1.1),
            options: SmoOptions::default(),
        }
    }
}

/// `G = [1 0]`: the performance output is the sideslip error.
pub fn g_sideslip() -> Mat<f64> {
    Mat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.0 })
}

/// The design problem of Observer 1 (`uncertain`) or Observer 2.
pub fn problem(cfg: &DesignConfig, uncertain: bool) -> Result<SmoProblem, AppError> {
    let what = if uncertain {
        "chapter 2, Observer 1"
    } else {
        "chapter 2, Observer 2"
    };
    let sys =
        egv_polytope(&cfg.model, cfg.v_range.0, cfg.v_range.1).map_err(AppError::design(what))?;
    let weight_error = if uncertain {
        Some(
            WeightError::uniform(sys.nvertices(), cfg.k_range.0, cfg.k_range.1)
                .map_err(AppError::design(what))?,
        )
    } else {
        None
    };
    Ok(SmoProblem {
        sys,
        weight_error,
        delta1: cfg.delta1,
        g: g_sideslip(),
    })
}

/// Designs Observer 1 (`kᵢ ∈ k_range`) and Observer 2 (`kᵢ = 1`).
pub fn design_both(cfg: &DesignConfig) -> Result<(SlidingModeDesign, SlidingModeDesign), AppError> {
    let o1 = sliding_mode_observer(&problem(cfg, true)?, &cfg.options)
        .map_err(AppError::design("chapter 2, Observer 1"))?;
    let o2 = sliding_mode_observer(&problem(cfg, false)?, &cfg.options)
        .map_err(AppError::design("chapter 2, Observer 2"))?;
    Ok((o1, o2))
}
