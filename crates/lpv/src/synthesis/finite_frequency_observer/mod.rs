//! Finite-frequency H∞ sideslip observer by the generalised KYP lemma —
//! **Theorem 3.2** and **Corollary 3.1** (3.18)–(3.24); docs/theory/ch3.md#thm-3-2.
//!
//! Plant (3.2) with norm-bounded stiffness uncertainty
//! `c̄_f = c_f + Δc_f N(t)`, `c̄_r = c_r + Δc_r N(t)`, `|N| ≤ 1`, scheduled by
//! `vx ∈ [v̲, v̄]` through the three-vertex triangle in `(1/vx, 1/vx²)`
//! ([`SchedulingMap::InverseSpeedTriangle`], vertex 1 at `v̄`).  Observer
//! `x̂̇ = Ā(α)x̂ + B̄(α)δ + L(α)(y − Cx̂)`, `C = [0 1]`, error `e = x − x̂`,
//! augmented state `ξ = [e; x]`, performance output `z = Gξ = β − β̂`.
//! [`finite_frequency_observer_with`] takes a measurement set instead of
//! `C = [0 1]`: `p` outputs with their stiffness uncertainty, the steering
//! feedthrough and the noise (docs/theory/ch3.md#measurements).
//!
//! Decision variables: `Q = diag(Q₁, Q₂) ≻ 0`, `P` (4 × 4 symmetric),
//! `Dᵢ = [Q₁ D₁ᵢ; Q₁ D₂ᵢ]`, `Hᵢ`, `L̂ᵢ = Q₁Lᵢ`, `φ₁ᵢ, φ₂ᵢ, φ₃ᵢ`, `γ²`.
//! The vertex LMIs are assembled from the shared builders of
//! [`crate::analysis::finite_frequency`]:
//!
//! * `Θᵢⱼ = NB(𝓕ᵢⱼ; (Ĝ₁, Ĥ₁, φ₁ᵢ), (Ĝ₂, Ĥ₂, φ₂ᵢ))` with `𝓕ᵢⱼ` the
//!   Finsler form of docs/theory/ch3.md#finsler for `X₂₁ = Dᵢ`, `X₃₂ = Hᵢ`, `X₂₁A = 𝔇ᵢⱼ`,
//!   `X₂₁B = Ψ₃ᵢⱼ`, `Ĝ₁ = [0; Ψ₄ᵢⱼ; 0; 0]`, `Ĝ₂ = [0; Ψ₅ᵢⱼ; 0; 0]`,
//!   `Ĥ₁ = [0 F̃₁ 0 0]`, `Ĥ₂ = [0 0 0 F̃₂]`; condition (3.23)
//!   `Θᵢⱼ + Θⱼᵢ ≺ 0`, `i ≤ j`;
//! * `Γᵢ = NB([−rQ  QÃᵢ + kQ; ∗  −rQ]; ([QẼ₁ᵢ; 0], [0 F̃₁], φ₃ᵢ)) ≺ 0`
//!   (3.24), the disk `𝒟(−k, r)` for the augmented poles.
//!
//! Corrections of the printed statement (docs/theory/ch3.md#corrections): the (1,2) block is
//! `P − Dᵢᵀ` (C3-3), row 4 / column 8 carry `φ₂ᵢ` (C3-4), `Γᵢ` uses
//! `F̃₁ᵀ = [0; I₂]` (C3-5).  Gain recovery `Lᵢ = Q₁⁻¹L̂ᵢ`,
//! `L(α) = Σ αᵢLᵢ`; Corollary 3.1: `γ* = √min γ²`.
//!
//! Variants ([`GkypCoupling`]): `AsPrinted` uses the Lyapunov matrix `Q`
//! as GKYP multiplier, which forces `Re λ(Āᵢ − LᵢC) < −ϖ²/2` (docs/theory/ch3.md#bands)
//! and makes `γ*` grow fast with `ϖ`; `Decoupled` uses a separate
//! multiplier `Q_f ⪰ 0` (not in the book, never a larger `γ*`), imposed
//! after the congruence `diag(ϖI₄, I)` so that its strict margin does not
//! scale with `ϖ` (docs/theory/ch3.md#margin).  The entire frequency range
//! ([`Band::Entire`]): with `Decoupled`, the family's `ϖ → ∞` member, the
//! Finsler-form bounded-real LMI with `Dᵢ = D = Dᵀ = P = [Q₁ Q₁; Q₁ D₂]`
//! and the same elimination and disk (docs/theory/ch3.md#entire-limit);
//! with `AsPrinted`, whose family has no such limit (infeasible for
//! `ϖ ≥ √(2(k + r))`), the separately named "bounded-real, block-diagonal"
//! LMI with `Q = diag(Q₁, Q₂)` and no slack (docs/theory/ch3.md#bands).  SI
//! units (seconds) throughout: the as-printed `γ*` depends on the time
//! unit (docs/theory/ch3.md#time-unit).
//!
//! Certificate: the LMI margins recomputed at the solver's point, plus a
//! frozen verification on a grid of speeds and uncertainty values `N`: the
//! band peak (Bruinsma–Steinbuch on the band) of the augmented system
//! `(Ã + ΔÃ, B̃ + ΔB̃, G)` must be `≤ γ*` and its poles inside the disk.

use faer::{c64, Mat};
use lpvev_lmi::{Certificate, Settings};

use super::left_divide;
use crate::analysis::finite_frequency::Band;
use crate::error::LpvError;
use crate::lti::StateSpace;
use crate::polytope::SchedulingMap;

mod lmis;
mod outputs;
mod peak;
mod tight;

pub use peak::{WorstFrozen, TRUE_PEAK_GRID};
pub use tight::{TIGHT_ITERATIONS, TIGHT_REL_IMPROVEMENT};

use crate::model::MeasurementSet;
use outputs::{augmented, output_data, OutputData};

const RECIPE: &str = "finite-frequency H∞ observer (Thm 3.2, Cor 3.1)";
const RECIPE_TIGHT: &str =
    "finite-frequency H∞ observer, tight synthesis (docs/theory/ch3.md#tight)";

/// The lateral bicycle model with norm-bounded stiffness uncertainty (3.1)–(3.7).
#[derive(Clone, Debug, PartialEq)]
pub struct UncertainBicycle {
    /// Mass `m` `[kg]`.
    pub m: f64,
    /// CG to front axle `l_f` `[m]`.
    pub lf: f64,
    /// CG to rear axle `l_r` `[m]`.
    pub lr: f64,
    /// Yaw inertia `I_z` [kg·m²].
    pub iz: f64,
    /// Nominal front axle stiffness `c_f` [N/rad].
    pub cf: f64,
    /// Nominal rear axle stiffness `c_r` [N/rad].
    pub cr: f64,
    /// Front stiffness deviation `Δc_f ≥ 0` [N/rad].
    pub dcf: f64,
    /// Rear stiffness deviation `Δc_r ≥ 0` [N/rad].
    pub dcr: f64,
}

impl UncertainBicycle {
    /// Nominal and deviation from maximum stiffnesses with `c_min = κ c_max`
    /// (docs/theory/ch3.md#defaults): `c = (c_max + c_min)/2`, `Δc = (c_max − c_min)/2`.
    #[allow(clippy::too_many_arguments)]
    pub fn from_max_stiffness(
        m: f64,
        lf: f64,
        lr: f64,
        iz: f64,
        cf_max: f64,
        cr_max: f64,
        kappa: f64,
    ) -> Self {
        UncertainBicycle {
            m,
            lf,
            lr,
            iz,
            cf: 0.5 * (1.0 + kappa) * cf_max,
            cr: 0.5 * (1.0 + kappa) * cr_max,
            dcf: 0.5 * (1.0 - kappa) * cf_max,
            dcr: 0.5 * (1.0 - kappa) * cr_max,
        }
    }

    /// Errors unless every number is finite, `m, l_f, l_r, I_z, c_f, c_r > 0`
    /// and `Δc ≥ 0`.
    pub fn validate(&self) -> Result<(), LpvError> {
        for (field, value, positive) in [
            ("m", self.m, true),
            ("lf", self.lf, true),
            ("lr", self.lr, true),
            ("iz", self.iz, true),
            ("cf", self.cf, true),
            ("cr", self.cr, true),
            ("dcf", self.dcf, false),
            ("dcr", self.dcr, false),
        ] {
            let ok = value.is_finite() && if positive { value > 0.0 } else { value >= 0.0 };
            if !ok {
                return Err(LpvError::Parameter {
                    field,
                    value,
                    reason: if positive {
                        "must be finite and > 0"
                    } else {
                        "must be finite and ≥ 0"
                    },
                });
            }
        }
        Ok(())
    }

    /// `𝒜(c₁, c₂; ρ₁, ρ₂; μ)` of docs/theory/ch3.md#lateral-blocks.
    pub fn a_block(&self, c1: f64, c2: f64, rho1: f64, rho2: f64, mu: f64) -> Mat<f64> {
        let (m, lf, lr, iz) = (self.m, self.lf, self.lr, self.iz);
        let k = lr * c2 - lf * c1;
        Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) => -(c1 + c2) * rho1 / m,
            (0, 1) => k * rho2 / m - mu,
            (1, 0) => k / iz,
            _ => -(lf * lf * c1 + lr * lr * c2) * rho1 / iz,
        })
    }

    /// `𝔟(c₁; ρ₁)` of docs/theory/ch3.md#lateral-blocks.
    pub fn b_block(&self, c1: f64, rho1: f64) -> Mat<f64> {
        Mat::from_fn(2, 1, |i, _| {
            if i == 0 {
                c1 * rho1 / self.m
            } else {
                self.lf * c1 / self.iz
            }
        })
    }

    /// `(A(vx), B(vx))` of (3.2) with `c̄ = c + Δc·N`.
    pub fn matrices(&self, vx: f64, n: f64) -> (Mat<f64>, Mat<f64>) {
        let (cf, cr) = (self.cf + self.dcf * n, self.cr + self.dcr * n);
        (
            self.a_block(cf, cr, 1.0 / vx, 1.0 / (vx * vx), 1.0),
            self.b_block(cf, 1.0 / vx),
        )
    }
}

/// Which multiplier the GKYP part of Theorem 3.2 uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GkypCoupling {
    /// The Lyapunov matrix `Q = diag(Q₁, Q₂)` of (3.19) (the book's choice).
    /// With [`Band::Entire`]: the bounded-real, block-diagonal LMI (not a
    /// member of the family, which has no `ϖ → ∞` limit; docs/theory/ch3.md#entire-limit).
    AsPrinted,
    /// A separate `Q_f ⪰ 0` (docs/theory/ch3.md#bands option; never a larger `γ*`).
    /// With [`Band::Entire`]: the family's `ϖ → ∞` member (docs/theory/ch3.md#entire-limit).
    Decoupled,
}

/// Which synthesis [`finite_frequency_observer`] runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FfSynthesis {
    /// Corollary 3.1 as in the book (with the chosen [`GkypCoupling`]).
    #[default]
    Book,
    /// The book's design followed by the analysis/synthesis iteration on
    /// the exact data polytope with a free slack and vertex multipliers
    /// (docs/theory/ch3.md#tight; not in the book; the book's output
    /// `y = r` only).  The certified `γ` is that of the final analysis.
    Tight,
}

/// Settings of [`finite_frequency_observer`], with documented defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct FfObserverOptions {
    /// Performance band. Default `Low { omega: 0.8π }` (0.4 Hz, docs/theory/ch3.md#objectives O2).
    pub band: Band,
    /// Disk centre `−k` [1/s]. Default 500 (docs/theory/ch3.md#defaults).
    pub k: f64,
    /// Disk radius `r` [1/s]. Default 500.
    pub r: f64,
    /// GKYP multiplier. Default [`GkypCoupling::AsPrinted`].
    pub coupling: GkypCoupling,
    /// The synthesis. Default [`FfSynthesis::Book`].
    pub synthesis: FfSynthesis,
    /// Speeds of the frozen verification. Default 41.
    pub grid_speeds: usize,
    /// Uncertainty values `N` of the frozen verification, equally spaced in
    /// `[−1, 1]`. Default 5.
    pub grid_uncertainty: usize,
    /// LMI settings. Default: strict margin 1e-6 (docs/theory/ch3.md#defaults, SI units).
    pub settings: Settings,
}

impl Default for FfObserverOptions {
    fn default() -> Self {
        FfObserverOptions {
            band: Band::Low {
                omega: 0.8 * std::f64::consts::PI,
            },
            k: 500.0,
            r: 500.0,
            coupling: GkypCoupling::AsPrinted,
            synthesis: FfSynthesis::Book,
            grid_speeds: 41,
            grid_uncertainty: 5,
            settings: Settings {
                strict_margin: 1e-6,
                ..Settings::default()
            },
        }
    }
}

/// One frozen point of the verification.
#[derive(Clone, Debug, PartialEq)]
pub struct FrozenCheck {
    /// Speed [m/s].
    pub vx: f64,
    /// Uncertainty value `N`.
    pub n: f64,
    /// Band peak of `z/δ` (Bruinsma–Steinbuch on the band).
    pub band_gain: f64,
    /// Largest `|λ + k| − r` over the augmented poles (< 0: inside the disk).
    pub disk_excess: f64,
}

/// A certified finite-frequency observer design.
#[derive(Clone, Debug)]
pub struct FfObserverDesign {
    /// The model designed for.
    pub model: UncertainBicycle,
    /// Lower end `v̲` of the speed range [m/s].
    pub v_min: f64,
    /// Upper end `v̄` of the speed range [m/s].
    pub v_max: f64,
    /// Band, disk and multiplier used.
    pub options: FfObserverOptions,
    /// Certified `γ*`.
    pub gamma: f64,
    /// Vertex gains `L₁, L₂, L₃` (2 × 1; vertex 1 at `v̄`, 3 at `v̲`).
    pub gains: Vec<Mat<f64>>,
    /// `Q₁` at the optimum ([`FfSynthesis::Tight`]: the error block of
    /// the disk's Lyapunov matrix `W`).
    pub q1: Mat<f64>,
    /// LMI certificate at the solver's point.
    pub certificate: Certificate,
    /// Frozen verification points.
    pub frozen: Vec<FrozenCheck>,
    /// The measured outputs (`C = [0 1]` for the yaw rate alone).
    pub measurements: MeasurementSet,
    /// [`FfSynthesis::Tight`]: the certified `γ` after each analysis of
    /// the iteration, the first for the book's gains (empty for the book).
    pub tight_history: Vec<f64>,
}

impl FfObserverDesign {
    /// The scheduling map (vertex weights of `vx`).
    pub fn map(&self) -> SchedulingMap {
        SchedulingMap::InverseSpeedTriangle {
            v_min: self.v_min,
            v_max: self.v_max,
        }
    }

    /// `L(vx) = Σ αᵢ(vx) Lᵢ` with `vx` clamped to the range.
    pub fn gain(&self, vx: f64) -> Result<Mat<f64>, LpvError> {
        let vx = clamp_speed(vx, self.v_min, self.v_max)?;
        let w = self.map().weights(&[vx])?;
        Ok(crate::polytope::blend(&self.gains, &w))
    }

    /// The nominal observer matrices `(Ā(α), B̄(α)) = Σαᵢ(Āᵢ, B̄ᵢ)` at `vx`
    /// (clamped); the triangle polytope is exact, so these are `A`, `B` of
    /// (3.2) at the nominal stiffnesses.
    pub fn nominal(&self, vx: f64) -> Result<(Mat<f64>, Mat<f64>), LpvError> {
        let vx = clamp_speed(vx, self.v_min, self.v_max)?;
        Ok(self.model.matrices(vx, 0.0))
    }

    /// The frozen augmented system `(Ã + ΔÃ, B̃ + ΔB̃, G, 0)` at speed `vx`
    /// and uncertainty `N` (state `[e; x]`, input `δ`, output `β − β̂`).
    pub fn augmented_system(&self, vx: f64, n: f64) -> Result<StateSpace, LpvError> {
        augmented(&self.model, &self.measurements, &self.gain(vx)?, vx, n)
    }

    /// The nominal output map of [`Self::measurements`] at each vertex of
    /// the triangle (vertex order of [`Self::map`]): `C̄ᵢ` (`p × 2`) and the
    /// steering feedthrough `D̄ᵢ` (`p × 1`), for the online block's vertex
    /// data (`C(α) = Σ αᵢ C̄ᵢ` is exact: `C̄` is affine in `1/vx`).
    pub fn vertex_output_maps(&self) -> Vec<crate::model::OutputMap> {
        let (a, b) = (1.0 / self.v_max, 1.0 / self.v_min);
        [a, 0.5 * (a + b), b]
            .into_iter()
            .map(|rho1| {
                let out = output_data(&self.model, &self.measurements, rho1);
                crate::model::OutputMap {
                    d_mz: Mat::zeros(out.c.nrows(), 1),
                    c: out.c,
                    d_delta: out.d,
                }
            })
            .collect()
    }

    /// Worst frozen band gain of the verification.
    pub fn worst_band_gain(&self) -> f64 {
        self.frozen.iter().map(|f| f.band_gain).fold(0.0, f64::max)
    }

    /// Worst disk excess of the verification (< 0: all poles in the disk).
    pub fn worst_disk_excess(&self) -> f64 {
        self.frozen
            .iter()
            .map(|f| f.disk_excess)
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The frozen augmented system of [`FfObserverDesign::augmented_system`]
/// from a design's data alone: the model, the measured outputs, the
/// vertex gains `L₁, L₂, L₃` of the triangle on `[v_min, v_max]` (vertex 1
/// at `v̄`), at the speed `vx` (clamped) and the uncertainty value `n`
/// (state `[e; x]`, input `[δ; v]`, output `β − β̂`).
pub fn frozen_augmented(
    model: &UncertainBicycle,
    set: &MeasurementSet,
    gains: &[Mat<f64>],
    (v_min, v_max): (f64, f64),
    vx: f64,
    n: f64,
) -> Result<StateSpace, LpvError> {
    let vx = clamp_speed(vx, v_min, v_max)?;
    let w = SchedulingMap::InverseSpeedTriangle { v_min, v_max }.weights(&[vx])?;
    if gains.len() != w.len() {
        return Err(LpvError::Count {
            what: "vertex gains of the triangle",
            got: gains.len(),
            expected: w.len(),
        });
    }
    augmented(model, set, &crate::polytope::blend(gains, &w), vx, n)
}

fn clamp_speed(vx: f64, v_min: f64, v_max: f64) -> Result<f64, LpvError> {
    if !vx.is_finite() {
        return Err(LpvError::Parameter {
            field: "vx",
            value: vx,
            reason: "must be finite",
        });
    }
    Ok(vx.clamp(v_min, v_max))
}

/// Vertex data of (3.5)–(3.7): `(Āₗ, B̄ₗ, E₁ₗ, E₂ₗ)` and the output map.
struct VertexData {
    a: Mat<f64>,
    b: Mat<f64>,
    e1: Mat<f64>,
    e2: Mat<f64>,
    out: OutputData,
}

fn vertex_data(
    model: &UncertainBicycle,
    v_min: f64,
    v_max: f64,
    set: &MeasurementSet,
) -> Vec<VertexData> {
    let (a, b) = (1.0 / v_max, 1.0 / v_min);
    [(a, a * a), (0.5 * (a + b), a * b), (b, b * b)]
        .into_iter()
        .map(|(r1, r2)| {
            let db = model.b_block(model.dcf, r1);
            VertexData {
                a: model.a_block(model.cf, model.cr, r1, r2, 1.0),
                b: model.b_block(model.cf, r1),
                e1: model.a_block(model.dcf, model.dcr, r1, r2, 0.0),
                e2: Mat::from_fn(2, 2, |i, j| if j == 0 { db[(i, 0)] } else { 0.0 }),
                out: output_data(model, set, r1),
            }
        })
        .collect()
}

/// Solves Corollary 3.1 (minimal `γ` subject to (3.23), (3.24)) for the
/// speed range `[v_min, v_max]` and returns the certified design; the
/// book's measurement `y = r` ([`finite_frequency_observer_with`] with the
/// yaw rate alone, noise weight 0).
pub fn finite_frequency_observer(
    model: &UncertainBicycle,
    v_min: f64,
    v_max: f64,
    options: &FfObserverOptions,
) -> Result<FfObserverDesign, LpvError> {
    finite_frequency_observer_with(
        model,
        v_min,
        v_max,
        options,
        &MeasurementSet::yaw_rate(0.0)?,
    )
}

/// [`finite_frequency_observer`] for the measured outputs `set`
/// (docs/theory/ch3.md#measurements): `p` outputs with their stiffness
/// uncertainty, the steering feedthrough subtracted in the innovation and
/// the noise `diag(w) v` part of the performance input `[δ; v]`.
pub fn finite_frequency_observer_with(
    model: &UncertainBicycle,
    v_min: f64,
    v_max: f64,
    options: &FfObserverOptions,
    set: &MeasurementSet,
) -> Result<FfObserverDesign, LpvError> {
    model.validate()?;
    options.band.validate()?;
    SchedulingMap::InverseSpeedTriangle { v_min, v_max }.validate()?;
    for (field, value) in [("k", options.k), ("r", options.r)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(LpvError::Parameter {
                field,
                value,
                reason: "must be finite and > 0",
            });
        }
    }
    if options.r > options.k {
        return Err(LpvError::Parameter {
            field: "r",
            value: options.r,
            reason: "must not exceed k (the disk must lie in the left half plane)",
        });
    }
    if options.band.is_complex() {
        return Err(LpvError::Unsupported {
            what: RECIPE,
            reason: "Theorem 3.2 is implemented for the low and high bands and the entire range",
        });
    }
    let wrap = |e| LpvError::from_lmi(RECIPE, e);
    let verts = vertex_data(model, v_min, v_max, set);
    let (mut lmi, vars) = lmis::build(&verts, options).map_err(wrap)?;
    let (q1, mu, lhat) = (&vars.q1, &vars.mu, &vars.lhat);
    let (k, r) = (options.k, options.r);
    lmi.minimise(mu).map_err(wrap)?;
    let sol = lmi.solve(&options.settings).map_err(wrap)?;

    let mut q1v = sol.value(q1).map_err(wrap)?;
    let mut gains = lhat
        .iter()
        .map(|l| left_divide(RECIPE, &q1v, &sol.value(l).map_err(wrap)?))
        .collect::<Result<Vec<_>, _>>()?;
    let mut gamma = sol.scalar(mu).map_err(wrap)?.max(0.0).sqrt();
    let mut certificate = sol.certificate().clone();
    let mut tight_history = Vec::new();
    if options.synthesis == FfSynthesis::Tight {
        if !verts.iter().all(|v| v.out.is_book_output()) {
            return Err(LpvError::Unsupported {
                what: RECIPE,
                reason:
                    "the tight synthesis is implemented for the book's output y = r without noise",
            });
        }
        let wrap_tight = |e| LpvError::from_lmi(RECIPE_TIGHT, e);
        let it = tight::iterate(&verts, gains, &options.band, (k, r), &options.settings)
            .map_err(wrap_tight)?;
        gains = it.gains;
        gamma = it.last.gamma;
        q1v = Mat::from_fn(2, 2, |i, j| it.last.w[(i, j)]);
        certificate = it.last.certificate;
        tight_history = it.history;
    }
    let mut design = FfObserverDesign {
        model: model.clone(),
        v_min,
        v_max,
        options: options.clone(),
        gamma,
        gains,
        q1: q1v,
        certificate,
        frozen: Vec::new(),
        measurements: set.clone(),
        tight_history,
    };
    let what = match options.synthesis {
        FfSynthesis::Book => RECIPE,
        FfSynthesis::Tight => RECIPE_TIGHT,
    };
    design.frozen = verify(&design)?;
    if !design.certificate.holds() {
        return Err(LpvError::CertificateFailed {
            recipe: what,
            reason: format!(
                "LMI {:?}",
                design.certificate.first_failure().map(|e| &e.name)
            ),
        });
    }
    if let Some(bad) = design
        .frozen
        .iter()
        .find(|f| f.band_gain > gamma * (1.0 + 1e-6))
    {
        return Err(LpvError::CertificateFailed {
            recipe: what,
            reason: format!(
                "frozen band gain {} at vx = {}, N = {} above the certified γ* = {gamma}",
                bad.band_gain, bad.vx, bad.n
            ),
        });
    }
    if let Some(bad) = design.frozen.iter().find(|f| f.disk_excess >= 0.0) {
        return Err(LpvError::CertificateFailed {
            recipe: what,
            reason: format!(
                "augmented poles leave the disk D(−{k}, {r}) at vx = {}, N = {} (excess {})",
                bad.vx, bad.n, bad.disk_excess
            ),
        });
    }
    Ok(design)
}

/// The frozen verification of a design on its speed × uncertainty grid.
fn verify(d: &FfObserverDesign) -> Result<Vec<FrozenCheck>, LpvError> {
    let o = &d.options;
    let (lo, hi) = o.band.interval();
    let ns = o.grid_speeds.max(2);
    let nn = o.grid_uncertainty.max(1);
    let mut out = Vec::with_capacity(ns * nn);
    for s in 0..ns {
        let vx = d.v_min + (d.v_max - d.v_min) * s as f64 / (ns - 1) as f64;
        for t in 0..nn {
            let n = if nn == 1 {
                0.0
            } else {
                -1.0 + 2.0 * t as f64 / (nn - 1) as f64
            };
            let sys = d.augmented_system(vx, n)?;
            let band_gain = sys.hinf_norm_band(lo, hi)?;
            let disk_excess = sys
                .poles()?
                .into_iter()
                .map(|z: c64| (z + c64::new(o.k, 0.0)).norm() - o.r)
                .fold(f64::NEG_INFINITY, f64::max);
            out.push(FrozenCheck {
                vx,
                n,
                band_gain,
                disk_excess,
            });
        }
    }
    Ok(out)
}
