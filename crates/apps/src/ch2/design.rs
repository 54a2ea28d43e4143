//! Observer 1 and Observer 2 of §2.4, designed under identical conditions.

use faer::Mat;
use lpvev_lpv::model::BicycleParams;
use lpvev_lpv::polytope::WeightError;
use lpvev_lpv::synthesis::sliding_mode_observer::{
    egv_polytope, sliding_mode_observer, SlidingModeDesign, SmoOptions, SmoProblem,
};
use lpvev_vehicle::VehicleParams;

use crate::error::AppError;

/// The design settings shared by both observers (spec §6.1 defaults).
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

/// The bicycle design model of the simulated vehicle `p`: `m`, `iz`,
/// `lf`, `lr` of the preset and, as `cf`/`cr`, the preset's linear-regime
/// axle cornering stiffnesses — twice the small-slip slope `∂F_y/∂α|₀ =
/// B·C·D = K_y` of its Magic-Formula tyre at the static axle load and the
/// reference friction (`VehicleParams::cf`, `VehicleParams::cr`), so the
/// design and the simulation share every parameter.
pub fn design_model(p: &VehicleParams) -> BicycleParams {
    BicycleParams {
        m: p.m,
        iz: p.iz,
        lf: p.lf,
        lr: p.lr,
        cf: p.cf(),
        cr: p.cr(),
    }
}

impl DesignConfig {
    /// The defaults with the design model of the simulated vehicle `p`
    /// ([`design_model`]) and `δ₁ = μ m g l_s/2` with its mass.
    pub fn for_vehicle(p: &VehicleParams) -> Self {
        let model = design_model(p);
        DesignConfig {
            delta1: model.m * 9.81 * 1.372 / 2.0,
            model,
            ..DesignConfig::default()
        }
    }
}

impl Default for DesignConfig {
    fn default() -> Self {
        let model = BicycleParams::egv();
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn design_model_stiffness_is_the_simulator_tyre_slope() {
        // Independent of `VehicleParams::cf`: the slope of the simulator's
        // lateral tyre force at small slip (central difference, static load,
        // reference friction), times two tyres per axle.
        let p = lpvev_vehicle::presets::egv_ch2();
        let model = design_model(&p);
        let h = 1e-5;
        let slope = |t: &lpvev_vehicle::tyre::TyreParams, fz: f64| {
            (t.fy_pure(h, fz, t.mu_ref) - t.fy_pure(-h, fz, t.mu_ref)) / (2.0 * h)
        };
        let cf_fd = 2.0 * slope(&p.tyre_front, p.fz_static_front());
        let cr_fd = 2.0 * slope(&p.tyre_rear, p.fz_static_rear());
        assert!(
            (model.cf - cf_fd).abs() < 1e-6 * cf_fd,
            "{} vs {cf_fd}",
            model.cf
        );
        assert!(
            (model.cr - cr_fd).abs() < 1e-6 * cr_fd,
            "{} vs {cr_fd}",
            model.cr
        );
        // By hand: cKy = 15 /rad on both axles, F_z = m g l/(2L).
        let l = p.lf + p.lr;
        assert!((cf_fd - 2.0 * 15.0 * 880.0 * 9.81 * 0.808 / (2.0 * l)).abs() < 1.0);
        assert_eq!(
            (model.m, model.iz, model.lf, model.lr),
            (p.m, p.iz, p.lf, p.lr)
        );
        // Equal cKy front and rear with static loads ∝ l_r, l_f make the
        // preset exactly neutral-steer: l_r C_r − l_f C_f = 0 (A₂₁ = 0).
        let a21 = (model.lr * model.cr - model.lf * model.cf) / model.iz;
        assert!(a21.abs() < 1e-9 * model.cf, "A21 = {a21}");
    }
}
