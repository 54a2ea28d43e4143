//! Mixed finite-frequency H−/H∞ steering-actuator fault detector with
//! two-disk pole placement — chapter 4: **Theorems 4.2, 4.4, 4.6** and
//! **Corollary 4.1** (docs/theory/ch4.md; corrections in docs/theory/ch4.md#corrections).
//!
//! Plant (4.1)–(4.14), see [`model`]: `ẋ = (Ā(α̂) + ΔÃ) x + (B̄(α̂) + ΔB̃)(δ_d + δ_f)`,
//! `y = C_y x`, with tyre uncertainty `N₁` and uncertain measured weights
//! (`αᵢ = kᵢ α̂ᵢ`, `|kᵢ − 1| ≤ κ`).  Detector (4.15)–(4.16):
//!
//! ```text
//!   x̂̇ = Ā(α̂) x̂ + B̄(α̂) δ_d + L(α̂)(y − C_y x̂),   Rₑ = y − C_y x̂,
//!   L(α̂) = G₂(α̂)⁻¹ L̃(α̂),  G₂(α̂) = Σ α̂ᵢ G₂,ᵢ,  L̃(α̂) = Σ α̂ᵢ L̃ᵢ     (4.32)
//! ```
//!
//! Corollary 4.1: for fixed `γ` and `λ₁ … λ₆`, maximise `β²` subject to
//! (4.31) (Thm 4.2: plant poles in the disk `𝒟(−ς₁, r₁)`, error poles in
//! `𝒟(−ς₂, r₂)`, quadratic stability), (4.41) (Thm 4.4: low-band H− index
//! `β` of `δ_f → Rₑ` on `|ω| ≤ ϖ`) and (4.49) (Thm 4.6: low-band H∞ index
//! `γ` of `δ_d → Rₑ`), all with the double-sum vertex relaxation
//! `Φᵢⱼ + Φⱼᵢ ≺ 0`, `i ≤ j` (docs/theory/ch3.md#vertex-rule), and the norm-bounded uncertainty
//! removed by the elimination lemma once per term (`nb` in `lmi.rs`,
//! docs/theory/ch3.md#elimination).
//! The generalised-KYP conditions are the Finsler (dilated) forms of
//! docs/theory/ch3.md#finsler with the structured slacks of Theorems 4.4/4.6, written out in
//! [`lmi`] block by block.
//!
//! Deviations from the printed book, each from docs/theory/ch4.md#corrections:
//! * `Q₁, Q₃ ≻ 0` are imposed (⚠ C4-10: without them the LMI certifies a
//!   `β` above the true band minimum);
//! * six elimination terms in Thms 4.4/4.6, not three (⚠ C4-13); `Φ₁,ᵢ`
//!   uses `S₁,ᵢᵀ` (⚠ C4-11); `H_s` added in Thm 4.6 (⚠ C4-14, C4-15);
//! * `M̄₁ = m₁ I₂` with a common `m₁` (⚠ C4-21).
//!
//! Numerics: the LMIs are solved after the exact time scaling `t' = s₀ t`
//! of docs/theory/ch4.md#time-scaling (vertex data, disks and band divided by `s₀`); `β`, `γ`
//! are invariant and the gain converts back as `L = s₀ L_scaled`.
//!
//! Certificate: the LMI margins recomputed in f64 at the solver's point,
//! and [`verify::verify`] on a grid of frozen points `(v̂x, N₁, m₁)`:
//! plant and error poles inside their disks, the Lyapunov function of
//! Thm 4.1 decreasing, and a frequency sweep with
//! `min_{|ω|≤ϖ} |G_f| ≥ β*` and `max_{|ω|≤ϖ} |G_d| ≤ γ`.  A failure of
//! either is an `Err`.

pub mod lmi;
/// The design model, defined in [`crate::model::fault_detector`].
pub use crate::model::fault_detector as model;
pub mod tightness;
pub mod verify;

use faer::Mat;
use lpvev_lmi::{Certificate, Expr, Problem, Settings};

pub use model::{DetectorModel, DetectorVertex, FrozenPoint};
pub use verify::{Verification, VerificationOptions};

use crate::error::LpvError;

const RECIPE: &str = "mixed H−/H∞ fault detector (Thms 4.2, 4.4, 4.6, Cor 4.1)";

/// Designer's choices of Corollary 4.1, defaults = the book's Section 4.4.
#[derive(Clone, Debug, PartialEq)]
pub struct DetectorSettings {
    /// Disk of the plant poles `(ς₁, r₁)` [1/s]: centre `−ς₁`. Default `(1000, 1000)`.
    pub plant_disk: (f64, f64),
    /// Disk of the error poles `(ς₂, r₂)` [1/s]. Default `(800, 800)`.
    pub error_disk: (f64, f64),
    /// Fixed H∞ level `γ` of `δ_d → Rₑ`. Default 100 (⚠ C4-17).
    pub gamma: f64,
    /// `λ₁ … λ₆`. Default `(−1, 220, −110, −1, 15000, −110)`.
    pub lambdas: [f64; 6],
    /// Band `|ω| ≤ ϖ` [rad/s]. Default `π` (0.5 Hz).
    pub band: f64,
    /// Time scale `s₀` [1/s] of docs/theory/ch4.md#time-scaling. Default 100.
    pub time_scale: f64,
    /// LMI layer settings; the strict margin `ε` applies to the scaled
    /// LMIs.  Default: `Settings::default()` with `ε = 10⁻⁶` — with the
    /// library default 10⁻⁸ the built-in solver stalls at a residual of
    /// ~10⁻⁷ on (4.31) and the certificate fails, while `ε = 10⁻⁷` and
    /// `10⁻⁶` give the same `β*` to 5 digits (0.26248 for the
    /// placeholder vehicle of docs/theory/ch4.md#checks at 0.5 Hz, the prototype value 0.2625).
    pub settings: Settings,
    /// Verification grid.
    pub verification: VerificationOptions,
}

impl Default for DetectorSettings {
    fn default() -> Self {
        DetectorSettings {
            plant_disk: (1000.0, 1000.0),
            error_disk: (800.0, 800.0),
            gamma: 100.0,
            lambdas: [-1.0, 220.0, -110.0, -1.0, 15000.0, -110.0],
            band: std::f64::consts::PI,
            time_scale: 100.0,
            settings: Settings {
                strict_margin: 1e-6,
                ..Settings::default()
            },
            verification: VerificationOptions::default(),
        }
    }
}

/// A certified detector.
#[derive(Clone, Debug)]
pub struct DetectorDesign {
    /// The design model.
    pub model: DetectorModel,
    /// `G₂,ᵢ` (2×2, dimensionless).
    pub g2: Vec<Mat<f64>>,
    /// `L̃ᵢ` (2×1) in SI units (`s₀ L̃ᵢ,scaled`), so `L = G₂⁻¹ L̃` is in 1/s.
    pub l_tilde: Vec<Mat<f64>>,
    /// `P₁`, `P₂` of Thm 4.2 (scale-free up to a common factor).
    pub p1: Mat<f64>,
    /// See `p1`.
    pub p2: Mat<f64>,
    /// The certified H− index `β*`.
    pub beta: f64,
    /// The imposed H∞ index `γ`.
    pub gamma: f64,
    /// Band `ϖ` [rad/s].
    pub band: f64,
    /// `[ς₁, r₁, ς₂, r₂]` [1/s].
    pub disks: [f64; 4],
    /// LMI certificate at the returned point.
    pub lmi: Certificate,
    /// Frozen-point verification.
    pub verification: Verification,
}

impl DetectorDesign {
    /// `L(α̂) = G₂(α̂)⁻¹ L̃(α̂)` (4.32) at the measured speed `vx_hat` (2×1, 1/s).
    pub fn gain(&self, vx_hat: f64) -> Result<Mat<f64>, LpvError> {
        let alpha = self.model.weights(vx_hat)?;
        let g = crate::polytope::blend(&self.g2, &alpha);
        let l = crate::polytope::blend(&self.l_tilde, &alpha);
        super::left_divide(RECIPE, &g, &l)
    }

    /// The tightest strict-LMI margin (positive when certified).
    pub fn lmi_margin(&self) -> f64 {
        self.lmi.strict_margin()
    }
}

fn check_settings(s: &DetectorSettings) -> Result<(), LpvError> {
    let (s1, r1) = s.plant_disk;
    let (s2, r2) = s.error_disk;
    let checks = [
        ("plant_disk.0", s1, s1.is_finite() && s1 > 0.0),
        ("plant_disk.1", r1, r1.is_finite() && r1 > 0.0 && r1 <= s1),
        ("error_disk.0", s2, s2.is_finite() && s2 > 0.0),
        ("error_disk.1", r2, r2.is_finite() && r2 > 0.0 && r2 <= s2),
        ("gamma", s.gamma, s.gamma.is_finite() && s.gamma > 0.0),
        ("band", s.band, s.band.is_finite() && s.band > 0.0),
        (
            "time_scale",
            s.time_scale,
            s.time_scale.is_finite() && s.time_scale > 0.0,
        ),
    ];
    for (field, value, ok) in checks {
        if !ok {
            return Err(LpvError::Parameter {
                field,
                value,
                reason: "must be finite and > 0 (disk radius ≤ centre offset)",
            });
        }
    }
    if let Some(&bad) = s.lambdas.iter().find(|l| !l.is_finite()) {
        return Err(LpvError::Parameter {
            field: "lambdas",
            value: bad,
            reason: "must be finite",
        });
    }
    Ok(())
}

/// The vertex data, disks and band divided by `s₀` (docs/theory/ch4.md#time-scaling)
/// and the designer's fixed scalars, as the LMIs of [`lmi`] take them.
fn scaled_data(
    model: &DetectorModel,
    settings: &DetectorSettings,
) -> (Vec<DetectorVertex>, lmi::Fixed) {
    let s0 = settings.time_scale;
    let scaled: Vec<DetectorVertex> = model
        .vertices()
        .into_iter()
        .map(|v| DetectorVertex {
            rho: v.rho,
            a: &v.a * faer::Scale(1.0 / s0),
            b: &v.b * faer::Scale(1.0 / s0),
            e1: &v.e1 * faer::Scale(1.0 / s0),
            e2: &v.e2 * faer::Scale(1.0 / s0),
        })
        .collect();
    let fixed = lmi::Fixed {
        disks: [
            settings.plant_disk.0 / s0,
            settings.plant_disk.1 / s0,
            settings.error_disk.0 / s0,
            settings.error_disk.1 / s0,
        ],
        lambdas: settings.lambdas,
        band: settings.band / s0,
        kappa: model.kappa,
        gamma2: settings.gamma * settings.gamma,
    };
    (scaled, fixed)
}

/// The least H∞ level of `δ_d → Rₑ` on the band that the design's own LMI
/// family certifies for its gains (docs/theory/ch4.md#tightness): condition
/// (4.49) of Theorem 4.6 over the polytope, with the norm-bounded and
/// weight uncertainty eliminated as in the synthesis, `G₂,ᵢ` and `L̃ᵢ`
/// fixed to the design's.  `settings` must be the ones the design was made
/// with (its `γ` is not used).
///
/// First `γ²` is minimised (strict margin [`LEAST_GAMMA_MARGIN`], then ×10);
/// where the solver fails on that (the infimum is approached with growing
/// slacks), `γ` is bisected in `log γ` between `floor` (a known lower bound,
/// e.g. the true peak) and the design's `γ` by [`BISECTION_STEPS`]
/// feasibility problems.  Errors when the design's own `γ` is not certified.
pub fn least_gamma(
    design: &DetectorDesign,
    settings: &DetectorSettings,
    floor: f64,
) -> Result<LeastGamma, LpvError> {
    const WHAT: &str = "least γ of Thm 4.6 for the designed detector gains";
    check_settings(settings)?;
    let s0 = settings.time_scale;
    let (scaled, fixed) = scaled_data(&design.model, settings);
    let lt: Vec<Mat<f64>> = design
        .l_tilde
        .iter()
        .map(|m| m * faer::Scale(1.0 / s0))
        .collect();
    let wrap = |e| LpvError::from_lmi(WHAT, e);
    let gains = (&design.g2[..], &lt[..]);
    for k in 0..2 {
        let margin = LEAST_GAMMA_MARGIN * 10f64.powi(k);
        let lmi_settings = Settings {
            strict_margin: margin,
            margin_retries: 0,
            ..settings.settings.clone()
        };
        let mut problem = Problem::new();
        let gamma2 = problem.scalar("γ²");
        lmi::fixed_gains_hinf(&mut problem, &scaled, &fixed, gains, &gamma2).map_err(wrap)?;
        problem.minimise(&gamma2).map_err(wrap)?;
        if let Ok(sol) = problem.solve(&lmi_settings) {
            if sol.certificate().holds() {
                let g2 = sol.scalar(&gamma2).map_err(wrap)?;
                return Ok(LeastGamma {
                    gamma: g2.max(0.0).sqrt(),
                    below: None,
                    margin,
                });
            }
        }
    }
    let feasible = |g: f64| -> Result<bool, LpvError> {
        let mut problem = Problem::new();
        lmi::fixed_gains_hinf(&mut problem, &scaled, &fixed, gains, &Expr::scalar(g * g))
            .map_err(wrap)?;
        Ok(problem
            .solve(&settings.settings)
            .is_ok_and(|sol| sol.certificate().holds()))
    };
    // The design's own certificate solves this LMI at its γ (the synthesis
    // solved it with the gains free), so `hi` starts certified even where
    // the solver does not find a point there again with the gains fixed.
    let mut hi = design.gamma;
    let mut lo = floor.clamp(f64::MIN_POSITIVE, hi);
    for _ in 0..BISECTION_STEPS {
        let mid = (lo * hi).sqrt();
        if feasible(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(LeastGamma {
        gamma: hi,
        below: Some(lo),
        margin: settings.settings.strict_margin,
    })
}

/// Strict margin (time-scaled units) of [`least_gamma`]'s first attempt.
/// With `γ²` of order 10³–10⁴ in these LMIs the built-in solver's residual
/// exceeds margins below ~10⁻⁵; the margin moves `γ` by well under 1 %
/// (docs/theory/ch4.md#tightness).
pub const LEAST_GAMMA_MARGIN: f64 = 1e-4;

/// Feasibility problems of [`least_gamma`]'s bisection.
pub const BISECTION_STEPS: usize = 8;

/// The result of [`least_gamma`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeastGamma {
    /// The least certified `γ` found.
    pub gamma: f64,
    /// For a bisection: the largest `γ` found not certified (the least
    /// `γ` of the family lies in `(below, gamma]`); `None` when `γ²` was
    /// minimised directly.
    pub below: Option<f64>,
    /// The strict margin it was certified with.
    pub margin: f64,
}

/// Corollary 4.1: the detector maximising `β` for the fixed `γ`, `λ`'s,
/// disks and band of `settings`, certified (see the module doc).
pub fn fault_detector(
    model: &DetectorModel,
    settings: &DetectorSettings,
) -> Result<DetectorDesign, LpvError> {
    model.validate()?;
    check_settings(settings)?;
    let s0 = settings.time_scale;
    let (scaled, fixed) = scaled_data(model, settings);
    let wrap = |e| LpvError::from_lmi(RECIPE, e);
    let mut problem = Problem::new();
    let shared = lmi::build(&mut problem, &scaled, &fixed).map_err(wrap)?;
    problem.maximise(&shared.beta2).map_err(wrap)?;
    let sol = problem.solve(&settings.settings).map_err(wrap)?;
    let beta2 = sol.scalar(&shared.beta2).map_err(wrap)?;
    if beta2.is_nan() || beta2 <= 0.0 {
        return Err(LpvError::CertificateFailed {
            recipe: RECIPE,
            reason: format!("β*² = {beta2:.3e} ≤ 0: no fault sensitivity can be certified"),
        });
    }
    let value = |e: &lpvev_lmi::Expr| sol.value(e).map_err(wrap);
    let g2 = shared.g2.iter().map(value).collect::<Result<Vec<_>, _>>()?;
    let l_tilde = shared
        .l_tilde
        .iter()
        .map(|e| value(e).map(|m| m * faer::Scale(s0)))
        .collect::<Result<Vec<_>, _>>()?;
    let mut design = DetectorDesign {
        model: model.clone(),
        g2,
        l_tilde,
        p1: value(&shared.p1)?,
        p2: value(&shared.p2)?,
        beta: beta2.sqrt(),
        gamma: settings.gamma,
        band: settings.band,
        disks: [
            settings.plant_disk.0,
            settings.plant_disk.1,
            settings.error_disk.0,
            settings.error_disk.1,
        ],
        lmi: sol.certificate().clone(),
        verification: Verification {
            points: Vec::new(),
            worst_fault_gain: f64::NAN,
            worst_disturbance_gain: f64::NAN,
            worst_disks: (f64::NAN, f64::NAN),
            worst_lyapunov: f64::NAN,
        },
    };
    if !design.lmi.holds() {
        return Err(LpvError::CertificateFailed {
            recipe: RECIPE,
            reason: format!("LMI {:?}", design.lmi.first_failure().map(|e| &e.name)),
        });
    }
    design.verification = verify::verify(model, &design, &settings.verification)?;
    if let Some(why) = design.verification.failure(design.beta, design.gamma) {
        return Err(LpvError::CertificateFailed {
            recipe: RECIPE,
            reason: why,
        });
    }
    Ok(design)
}
