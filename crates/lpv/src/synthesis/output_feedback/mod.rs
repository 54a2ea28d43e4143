//! Robust H∞ gain-scheduled **dynamic output feedback** by the linearising
//! change of variables — chapter 5, **Theorems 5.1 and 5.2**, (5.21)–(5.42);
//! docs/theory/ch5.md.
//!
//! Plant ([`OutputFeedbackPlant`]) `ẋ = Σᵢ hᵢ [(A₀ᵢ + H Λ E₁ᵢ) x + B u + B₁ d]`,
//! `y = C₁ x`, `z = C₂ x`, `Λ = λ I`, `|λ| ≤ 1`; full-order controller
//! ([`DynamicController`], (5.25)) `x̂̇ = Σᵢⱼ hᵢhⱼ A_kij x̂ + Σⱼ hⱼ B_kj y`,
//! `u = Σⱼ hⱼ C_kj x̂ + D_k y`.  Guarantee: robust asymptotic stability and
//! `‖z‖₂ < γ ‖d‖₂` for every `|λ(t)| ≤ 1` and arbitrarily fast `h(t)` (one
//! constant `P`).
//!
//! [`output_feedback`] runs, in this order:
//!
//! 1. [`theorem52`]: for each `ε₁` of a log grid (the block `ε₁ R H` is
//!    bilinear, docs/theory/ch5.md#thm-5-2 finding 2) one SDP in `(R, S, Âᵢⱼ, B̂ⱼ, Ĉⱼ, D̂, γ²)`
//!    with the coupling constraint (5.40c), `R, S ⪯ r_max I`, the optional
//!    effort channel `w_u u` (X5.1) and pole disk (X5.2); the best `γ` is kept;
//! 2. [`change_of_variables::reconstruct`]: `M Nᵀ = I − S R` by SVD and
//!    (5.41); `P = F₂ F₁⁻¹`;
//! 3. the certificate, every part required (else `Err`):
//!    * the solver's LMI certificate (eigenvalues re-computed in f64);
//!    * Theorem 5.1 evaluated at the reconstructed `(P, ε₁, γ)` in SI units
//!      ([`theorem51::theorem51_margins`], T5.6 of docs/theory/ch5.md#checks);
//!    * Theorem 5.1 **solved again** as an analysis SDP for the reconstructed
//!      controller ([`theorem51::analyse`]): its `γ` must not exceed the
//!      synthesis `γ` (relative tolerance [`ANALYSIS_REL_TOL`]);
//!    * grid verification: frozen `vx` on a dense grid × the uncertainty
//!      grid `λ` (vertices ±1 included): the closed loop is Hurwitz and its
//!      H∞ norm (Bruinsma–Steinbuch, [`crate::lti`]) is at most `γ`; with a
//!      disk, the nominal (`λ = 0`) poles lie in it.
//!
//! Deviations from the book (docs/theory/ch5.md#corrections):
//! * block order of Theorem 5.1/5.2 corrected ([`theorem51::BlockOrder`]
//!   keeps the book's, equivalent under `P → γ² P`, `ε₁ → ε₁/γ²`);
//! * (5.40c) added; `ε₁` fixed per SDP; `Ē_i` (not `Ē_ij`); `B` in (5.41);
//! * minimising `γ` without regularisation is ill-posed (cheap control,
//!   `γ → 0` with unbounded gains; docs/theory/ch5.md#thm-5-2 finding 3): the defaults of
//!   [`OutputFeedbackOptions`] add the effort weight and pole disk of the
//!   regularisation (docs/theory/ch5.md#regularisation); `effort_weight = 0`, `pole_disk = None`
//!   and
//!   [`GammaObjective::Prescribed`] is the book's problem.
//! * the input is scaled inside the optimiser (`B → s B`, u in kN·m for
//!   `s = 1000`, docs/theory/ch5.md#algorithm); the returned controller is in the
//!   plant's units.

pub mod change_of_variables;
pub mod controller;
pub mod plant;
pub mod theorem51;
pub mod theorem52;
pub mod tightness;

use faer::c64;
use lpvev_lmi::{Certificate, Settings};

use crate::analysis::{GridLocation, GridPoint, GridReport, PoleRegion};
use crate::error::LpvError;

pub use change_of_variables::{
    change_of_variables, reconstruct, Factorisation, Hats, Reconstruction,
};
pub use controller::{closed_loop, DynamicController, FrozenController};
pub use plant::OutputFeedbackPlant;
pub use theorem51::{analyse, theorem51_margins, BlockOrder, Theorem51Analysis, Theorem51Margins};
pub use theorem52::GammaObjective;

/// Relative slack of "analysis γ ≤ synthesis γ" (the SDP accuracy).
pub const ANALYSIS_REL_TOL: f64 = 1e-4;

/// Tunables of [`output_feedback`], with the regularised defaults of docs/theory/ch5.md#algorithm.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputFeedbackOptions {
    /// `ε₁` values tried (one SDP each). Default `10^{-3}, 10^{-2.5}, …, 10³` (13 points).
    pub epsilons: Vec<f64>,
    /// Minimise `γ` or check a prescribed one. Default [`GammaObjective::Minimise`].
    pub gamma: GammaObjective,
    /// `w_u` of the effort channel `z₂ = w_u u_s` in units of the *scaled*
    /// input `u_s = u / input_scale` (X5.1). Default 0.1 (per kN·m); 0 is the book.
    pub effort_weight: f64,
    /// `s` of `B → s B` inside the optimiser. Default 1000.
    pub input_scale: f64,
    /// Radius `r_d` [rad/s] of the pole disk of the nominal frozen loops (X5.2). Default `Some(200)`.
    pub pole_disk: Option<f64>,
    /// Bound `R, S ⪯ r_max I`. Default 10⁶.
    pub r_max: f64,
    /// How `I − S R` is factorised. Default [`Factorisation::Svd`].
    pub factorisation: Factorisation,
    /// Speed-grid points of the verification. Default 101.
    pub grid_points: usize,
    /// Uncertainty values `λ` of the verification. Default `{−1, −0.5, 0, 0.5, 1}`.
    pub lambdas: Vec<f64>,
    /// LMI settings. Default: `Settings::default()` with strict margin 1e-7
    /// (docs/theory/ch5.md#algorithm).
    pub settings: Settings,
}

impl Default for OutputFeedbackOptions {
    fn default() -> Self {
        OutputFeedbackOptions {
            epsilons: (0..13).map(|k| 10f64.powf(-3.0 + 0.5 * k as f64)).collect(),
            gamma: GammaObjective::Minimise,
            effort_weight: 0.1,
            input_scale: 1000.0,
            pole_disk: Some(200.0),
            r_max: 1e6,
            factorisation: Factorisation::Svd,
            grid_points: 101,
            lambdas: vec![-1.0, -0.5, 0.0, 0.5, 1.0],
            settings: Settings {
                strict_margin: 1e-7,
                ..Settings::default()
            },
        }
    }
}

/// One point of the `ε₁` line search.
#[derive(Clone, Debug, PartialEq)]
pub struct EpsilonTrial {
    /// `ε₁`.
    pub epsilon1: f64,
    /// The `γ` found, `None` if the SDP was infeasible or failed.
    pub gamma: Option<f64>,
}

/// A certified robust gain-scheduled dynamic output-feedback design.
#[derive(Clone, Debug)]
pub struct OutputFeedbackDesign {
    /// The controller (5.25) in the plant's units; online law (5.42) via
    /// [`DynamicController::at`].
    pub controller: DynamicController,
    /// Certified `γ` of Theorem 5.2.
    pub gamma: f64,
    /// The `ε₁` of the kept design.
    pub epsilon1: f64,
    /// Effort weight in the plant's units (`w_u / input_scale`), as used by
    /// [`closed_loop`] for the performance output.
    pub effort_weight_si: f64,
    /// The hats and `R`, `S` (in scaled units).
    pub hats: Hats,
    /// `M`, `N`, `P`, `cond(I − S R)`.
    pub reconstruction: Reconstruction,
    /// The Theorem 5.2 LMI certificate.
    pub lmi: Certificate,
    /// Theorem 5.1 at the reconstructed `(P, ε₁, γ)`.
    pub a_posteriori: Theorem51Margins,
    /// Theorem 5.1 solved for the reconstructed controller.
    pub analysis: Theorem51Analysis,
    /// Frozen loops on the `vx × λ` grid (locations `Theta([vx, λ])`).
    pub grid: GridReport,
    /// Largest `|pole|` of the nominal (`λ = 0`) frozen loops [rad/s].
    pub max_nominal_pole_modulus: f64,
    /// Largest `|pole|` over the whole grid [rad/s].
    pub max_pole_modulus: f64,
    /// The `ε₁` line search.
    pub sweep: Vec<EpsilonTrial>,
}

/// Designs, reconstructs and certifies the controller (module docs).
pub fn output_feedback(
    plant: &OutputFeedbackPlant,
    options: &OutputFeedbackOptions,
) -> Result<OutputFeedbackDesign, LpvError> {
    validate(options)?;
    let scaled = plant.with_input_scale(options.input_scale);
    let (epsilon1, sol, sweep) = epsilon_sweep(&scaled, options)?;
    let rec_scaled = reconstruct(&scaled, &sol.hats, options.factorisation)?;
    let controller = rec_scaled.controller.with_output_scale(options.input_scale);
    let effort_weight_si = options.effort_weight / options.input_scale;
    let gamma = sol.gamma;

    let a_posteriori = theorem51_margins(
        plant,
        &controller,
        effort_weight_si,
        &rec_scaled.p,
        epsilon1,
        gamma,
        BlockOrder::Corrected,
    )?;
    if !a_posteriori.holds() {
        return Err(LpvError::CertificateFailed {
            recipe: theorem52::RECIPE,
            reason: format!(
                "Theorem 5.1 at the reconstructed P fails: worst λmax {:e}, λmin(P) {:e}",
                a_posteriori.worst(),
                a_posteriori.p_min_eigenvalue
            ),
        });
    }
    let analysis = analyse(
        plant,
        &controller,
        effort_weight_si,
        BlockOrder::Corrected,
        &options.settings,
    )?;
    if analysis.gamma > gamma * (1.0 + ANALYSIS_REL_TOL) {
        return Err(LpvError::CertificateFailed {
            recipe: theorem52::RECIPE,
            reason: format!(
                "Theorem 5.1 analysis of the reconstructed loop gives γ = {} > synthesis γ = {gamma}",
                analysis.gamma
            ),
        });
    }
    let region = options.pole_disk.map(|r| PoleRegion::Disk {
        center: 0.0,
        radius: r,
    });
    let (grid, max_nominal, max_all) = verify_grid(
        plant,
        &controller,
        effort_weight_si,
        gamma,
        options.grid_points,
        &options.lambdas,
        region.as_ref(),
    )?;
    if let Some(why) = grid.failure() {
        return Err(LpvError::CertificateFailed {
            recipe: theorem52::RECIPE,
            reason: why,
        });
    }
    Ok(OutputFeedbackDesign {
        controller,
        gamma,
        epsilon1,
        effort_weight_si,
        hats: sol.hats,
        reconstruction: rec_scaled,
        lmi: sol.certificate,
        a_posteriori,
        analysis,
        grid,
        max_nominal_pole_modulus: max_nominal,
        max_pole_modulus: max_all,
        sweep,
    })
}

/// Theorem 5.2 at every `ε₁` of the grid on the input-scaled plant: the
/// certified solution with the smallest `γ`, its `ε₁`, and the trials; the
/// last error (or a certificate failure) when none is certified.
fn epsilon_sweep(
    scaled: &OutputFeedbackPlant,
    options: &OutputFeedbackOptions,
) -> Result<(f64, theorem52::Theorem52Solution, Vec<EpsilonTrial>), LpvError> {
    let mut sweep = Vec::with_capacity(options.epsilons.len());
    let mut best: Option<(f64, theorem52::Theorem52Solution)> = None;
    let mut last_err = None;
    for &eps in &options.epsilons {
        let problem = theorem52::Theorem52Problem {
            plant: scaled,
            epsilon1: eps,
            effort_weight: options.effort_weight,
            pole_disk: options.pole_disk,
            r_max: options.r_max,
            gamma: options.gamma,
        };
        match problem.solve(&options.settings) {
            Ok(sol) if sol.certificate.holds() => {
                sweep.push(EpsilonTrial {
                    epsilon1: eps,
                    gamma: Some(sol.gamma),
                });
                if best.as_ref().is_none_or(|(_, b)| sol.gamma < b.gamma) {
                    best = Some((eps, sol));
                }
            }
            Ok(_) => sweep.push(EpsilonTrial {
                epsilon1: eps,
                gamma: None,
            }),
            Err(e) => {
                sweep.push(EpsilonTrial {
                    epsilon1: eps,
                    gamma: None,
                });
                last_err = Some(e);
            }
        }
    }
    let Some((epsilon1, sol)) = best else {
        return Err(last_err.unwrap_or(LpvError::CertificateFailed {
            recipe: theorem52::RECIPE,
            reason: "no ε₁ of the grid gave a certified solution".into(),
        }));
    };
    Ok((epsilon1, sol, sweep))
}

fn validate(o: &OutputFeedbackOptions) -> Result<(), LpvError> {
    let bad = |field, value, reason| {
        Err(LpvError::Parameter {
            field,
            value,
            reason,
        })
    };
    if o.epsilons.is_empty() {
        return Err(LpvError::Count {
            what: "ε₁ grid",
            got: 0,
            expected: 1,
        });
    }
    for &e in &o.epsilons {
        if !(e.is_finite() && e > 0.0) {
            return bad("epsilons", e, "every ε₁ must be finite and > 0");
        }
    }
    if !(o.effort_weight.is_finite() && o.effort_weight >= 0.0) {
        return bad("effort_weight", o.effort_weight, "must be finite and ≥ 0");
    }
    if !(o.input_scale.is_finite() && o.input_scale > 0.0) {
        return bad("input_scale", o.input_scale, "must be finite and > 0");
    }
    if let Some(r) = o.pole_disk {
        if !(r.is_finite() && r > 0.0) {
            return bad("pole_disk", r, "must be finite and > 0");
        }
    }
    if !(o.r_max.is_finite() && o.r_max > 0.0) {
        return bad("r_max", o.r_max, "must be finite and > 0");
    }
    for &l in &o.lambdas {
        if !(l.is_finite() && l.abs() <= 1.0) {
            return bad("lambdas", l, "every λ must lie in [−1, 1]");
        }
    }
    Ok(())
}

/// Frozen closed loops on `points` values of the scheduling parameter ×
/// `lambdas`: stability and H∞ norm (to be ≤ `gamma`); with `region`, the
/// nominal (`λ = 0`) poles are held to it.  Returns the report and the
/// largest nominal and overall pole moduli.
pub fn verify_grid(
    plant: &OutputFeedbackPlant,
    controller: &DynamicController,
    effort_weight_si: f64,
    gamma: f64,
    points: usize,
    lambdas: &[f64],
    region: Option<&PoleRegion>,
) -> Result<(GridReport, f64, f64), LpvError> {
    let map = plant.map();
    let mut out = Vec::new();
    let (mut max_nominal, mut max_all) = (0.0f64, 0.0f64);
    for theta in map.grid(points) {
        let eta = map.weights(&theta)?;
        for &lambda in lambdas {
            let t = closed_loop(plant, controller, &eta, lambda, effort_weight_si)?;
            let poles: Vec<c64> = t.poles()?;
            let abscissa = poles.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
            let modulus = poles.iter().map(|p| p.norm()).fold(0.0, f64::max);
            max_all = max_all.max(modulus);
            let nominal = lambda == 0.0;
            if nominal {
                max_nominal = max_nominal.max(modulus);
            }
            let hinf = if abscissa < 0.0 {
                t.hinf_norm()?
            } else {
                f64::INFINITY
            };
            let in_region = !nominal || region.is_none_or(|r| poles.iter().all(|&z| r.contains(z)));
            let mut location = theta.clone();
            location.push(lambda);
            out.push(GridPoint {
                location: GridLocation::Theta(location),
                spectral_abscissa: abscissa,
                hinf,
                poles_in_region: in_region,
                poles,
            });
        }
    }
    let worst_abscissa = out
        .iter()
        .map(|p| p.spectral_abscissa)
        .fold(f64::NEG_INFINITY, f64::max);
    let worst_hinf = out.iter().map(|p| p.hinf).fold(0.0, f64::max);
    Ok((
        GridReport {
            points: out,
            bound: Some(gamma),
            region: region.cloned(),
            worst_abscissa,
            worst_hinf,
        },
        max_nominal,
        max_all,
    ))
}
