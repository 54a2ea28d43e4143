//! The chapter-6 design model and the two controllers.
//!
//! The plant (6.9)–(6.10) is [`lpvev_lpv::model::path_following`], built
//! with the preset `car_ch6` at the design speed 25 m/s (assumed, docs/theory/ch6.md#model);
//! `H`, `E₁`, `E₂` are the exact factorisation of docs/theory/ch6.md#uncertainty, read off the
//! model at `C = C₀ ± C̃` (the model is affine in the stiffnesses, checked).
//!
//! * **Controller 1**: Theorem 6.1 in the book's form (6.26) at
//!   `τ̄ = 40 ms`; because the book's proof is not valid (docs/theory/ch6.md#book-proof), the
//!   gain is accepted only through the rigorous analysis LMI of docs/theory/ch6.md#thm-6-1-j
//!   (`γ_cert`) and the independent delay tests of `lpvev-lpv`
//!   (`delayed_feedback`).  The sound variant Thm 6.1-J is designed as well
//!   and reported: its gain is about ten times smaller and tracks poorly.
//! * **Controller 2**: Corollary 6.1 at `γ₁ = 1.03 γ₁,min` with the
//!   least-gain objective (docs/theory/ch6.md#controller-2; the `γ₁,min` gain itself is of
//!   order 10⁴ and not usable on a 2.5 ms network).

use faer::Mat;
use lpvev_lpv::model::PathFollowingParams;
use lpvev_lpv::synthesis::delayed_feedback::{
    delay_free_least_gain, delay_free_state_feedback, delay_margin, delayed_state_feedback,
    omega_grid, DelayOptions, DelayedDesign, Thm61, UncertainPlant,
};
use lpvev_lpv::synthesis::Design;
use lpvev_vehicle::VehicleParams;

use crate::error::AppError;

/// Design speed [m/s] (assumed, docs/theory/ch6.md#model).
pub const DESIGN_SPEED: f64 = 25.0;
/// Controller 2's `γ₁` relative to `γ₁,min` (docs/theory/ch6.md#controller-2).
pub const GAMMA1_FACTOR: f64 = 1.03;

/// The plant and every design of the chapter.
pub struct Designs {
    /// (6.14) with the factorisation of docs/theory/ch6.md#uncertainty.
    pub plant: UncertainPlant,
    /// Largest deviation of `A₀ ± H E₁`, `B₀ ± H E₂` from the model at `C₀ ± C̃`.
    pub factorisation_error: f64,
    /// Controller 1 (Thm 6.1, book form, certified by the Thm 6.1-J analysis LMI).
    pub c1: DelayedDesign,
    /// Thm 6.1-J (sound synthesis), for the table.
    pub c1_jensen: DelayedDesign,
    /// Cor. 6.1 minimising `γ₁`.
    pub c2_min: Design,
    /// Controller 2 (Cor. 6.1, least gain at `1.03 γ₁,min`).
    pub c2: Design,
    /// Nyquist delay margins of Controller 2 at `λ ∈ {−1, 0, 1}` `[s]`.
    pub c2_delay_margins: [f64; 3],
    /// [`relaxation_delay_margin`] of Controller 1 `[s]`.
    pub c1_relaxation_margin: f64,
    /// [`relaxation_delay_margin`] of Controller 2 `[s]`.
    pub c2_relaxation_margin: f64,
}

/// The design-model constants of a vehicle: its bicycle constants with
/// the nominal axle stiffnesses and its stiffness uncertainty.
pub fn design_params(p: &VehicleParams) -> PathFollowingParams {
    PathFollowingParams {
        bicycle: crate::design_model::bicycle(p),
        uncertainty: p.cornering_uncertainty,
    }
}

/// The uncertain plant (6.14) of `p` at the speed `vx`
/// ([`PathFollowingParams::design_plant`]).
pub fn plant_at(p: &VehicleParams, vx: f64) -> Result<UncertainPlant, AppError> {
    design_params(p)
        .design_plant(vx)
        .map_err(AppError::design("chapter 6 plant"))
}

fn max_abs(m: &Mat<f64>) -> f64 {
    let mut v: f64 = 0.0;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            v = v.max(m[(i, j)].abs());
        }
    }
    v
}

/// The uncertain plant of docs/theory/ch6.md#uncertainty and its factorisation error.
pub fn plant(p: &VehicleParams) -> Result<(UncertainPlant, f64), AppError> {
    let model = design_params(p);
    let u = model.uncertainty;
    let plant = plant_at(p, DESIGN_SPEED)?;
    let (ap, bp) = model.matrices(DESIGN_SPEED, 1.0 + u);
    let (am, bm) = model.matrices(DESIGN_SPEED, 1.0 - u);
    let err = [
        max_abs(&(plant.a(1.0) - &ap)),
        max_abs(&(plant.a(-1.0) - &am)),
        max_abs(&(plant.b(1.0) - &bp)),
        max_abs(&(plant.b(-1.0) - &bm)),
    ]
    .into_iter()
    .fold(0.0, f64::max);
    Ok((plant, err))
}

/// Runs every design; each is certified or an `Err`.
pub fn designs(p: &VehicleParams) -> Result<Designs, AppError> {
    let (plant, factorisation_error) = plant(p)?;
    let opts = DelayOptions::default();
    let c1 = delayed_state_feedback(&plant, Thm61::Book, &opts)
        .map_err(AppError::design("chapter 6, Controller 1 (Thm 6.1)"))?;
    let c1_jensen = delayed_state_feedback(&plant, Thm61::Jensen, &opts)
        .map_err(AppError::design("chapter 6, Thm 6.1-J"))?;
    let c2_min = delay_free_state_feedback(&plant, &opts.design)
        .map_err(AppError::design("chapter 6, Cor. 6.1 min γ₁"))?;
    let c2 = delay_free_least_gain(&plant, GAMMA1_FACTOR * c2_min.gamma, &opts.design)
        .map_err(AppError::design("chapter 6, Controller 2 (Cor. 6.1)"))?;
    let omegas = omega_grid(4000);
    let mut c2_delay_margins = [0.0; 3];
    for (slot, lambda) in c2_delay_margins.iter_mut().zip([-1.0, 0.0, 1.0]) {
        *slot = delay_margin(&plant.a(lambda), &plant.b(lambda), &c2.gains[0], &omegas)
            .map_err(AppError::design("chapter 6, Controller 2 delay margin"))?;
    }
    let c1_relaxation_margin = relaxation_delay_margin(p, gain_array(c1.gain()))?;
    let c2_relaxation_margin = relaxation_delay_margin(p, gain_array(&c2.gains[0]))?;
    Ok(Designs {
        c1_relaxation_margin,
        c2_relaxation_margin,
        plant,
        factorisation_error,
        c1,
        c1_jensen,
        c2_min,
        c2,
        c2_delay_margins,
    })
}

/// A 1 × 4 gain as an array.
pub fn gain_array(k: &Mat<f64>) -> [f64; 4] {
    std::array::from_fn(|j| k[(0, j)])
}

/// The constant-delay Nyquist margin `[s]` of gain `k` on the design model
/// (6.10) at the nominal stiffness augmented with the simulator's lateral
/// tyre relaxation `σ_α α̇ + v_x α = v_x α_kin` per axle (states
/// `[e, ψ, β, r, α_f, α_r]`): the linear prediction of the delay the
/// nonlinear loop tolerates (before the 2.5 ms sampling).
pub fn relaxation_delay_margin(p: &VehicleParams, k: [f64; 4]) -> Result<f64, AppError> {
    let (vx, m, iz, lf, lr) = (DESIGN_SPEED, p.m, p.iz, p.lf, p.lr);
    let (cf, cr) = (p.cf(), p.cr());
    let (gf, gr) = (vx / p.tyre_front.sigma_alpha, vx / p.tyre_rear.sigma_alpha);
    #[rustfmt::skip]
    let rows = [
        [0.0, vx,  vx,   0.0,            0.0,              0.0],
        [0.0, 0.0, 0.0,  1.0,            0.0,              0.0],
        [0.0, 0.0, 0.0, -1.0,            cf / (m * vx),    cr / (m * vx)],
        [0.0, 0.0, 0.0,  0.0,            lf * cf / iz,    -lr * cr / iz],
        [0.0, 0.0, -gf, -gf * lf / vx,  -gf,               0.0],
        [0.0, 0.0, -gr,  gr * lr / vx,   0.0,             -gr],
    ];
    let a = Mat::from_fn(6, 6, |i, j| rows[i][j]);
    let b = Mat::from_fn(6, 1, |i, _| if i == 4 { gf } else { 0.0 });
    let kk = Mat::from_fn(1, 6, |_, j| if j < 4 { k[j] } else { 0.0 });
    let omegas = omega_grid(4000);
    delay_margin(&a, &b, &kk, &omegas)
        .map_err(AppError::design("chapter 6, relaxation model delay margin"))
}
