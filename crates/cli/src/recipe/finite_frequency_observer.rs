//! `finite_frequency_observer`: the chapter-3 recipe of `lpvev design`,
//! Theorem 3.2 / Corollary 3.1 (`lpvev_lpv::synthesis::finite_frequency_observer`)
//! for the `[vehicle]` bicycle model, written as an observer design file
//! (the same online block `x̂̇ = Ā(η)x̂ + B̄(η)δ + L(η)(r − C x̂)` as the
//! chapter-1 observer, so `simulate`, `replay`, `export` and `campaign`
//! run it unchanged).
//!
//! * Model: `m, I_z, l_f, l_r` and the nominal axle stiffnesses `c_f, c_r`
//!   of `[vehicle]`, deviations `Δc = stiffness_deviation · c` (default
//!   20 %, the book's `c_min = ⅔ c_max`), speed range of `[scheduling]` on
//!   the chord (triangle) polytope in `(1/vx, 1/vx²)`.
//! * The written vertices are `Āⱼ = 𝒜(c_f, c_r; ρⱼ)` and
//!   `B = [0, 𝔟(c_f; ρ₁ⱼ)]` (columns `[M_z, δ]`; the chapter-3 model has
//!   no yaw-moment input) at the premises `ρⱼ` of the triangle's vertices,
//!   `C = [0 1]`: the triangle is exact, so the blend is the model (3.2)
//!   at the measured speed.
//! * Synthesis: `book` (Corollary 3.1, default) or `tight` (the book's
//!   design followed by the analysis/synthesis iteration with a free slack
//!   on the exact data polytope, docs/theory/ch3.md#tight; yaw rate only).
//! * Certificate: the LMI margins of the solver's point, the library's
//!   frozen verification (band peak ≤ γ*, augmented poles in the disk,
//!   on the `(vx, N)` grid), recomputed here the spectral abscissa of
//!   every frozen augmented system, and the tightness `γ* / true peak`
//!   against a dense sweep (docs/theory/ch3.md#tightness).

use lpvev_lpv::analysis::finite_frequency::Band;
use lpvev_lpv::model::MeasurementSet;
use lpvev_lpv::synthesis::finite_frequency_observer::{
    finite_frequency_observer, finite_frequency_observer_with, frozen_augmented, FfObserverDesign,
    FfObserverOptions, FfSynthesis, GkypCoupling, UncertainBicycle, TRUE_PEAK_GRID,
};
use lpvev_lpv::SchedulingMap;

use lpvev_lpv::synthesis::DesignOptions;
use serde::{Deserialize, Serialize};

use super::bicycle::bicycle_methods;
use super::design_file::{
    rows_of, AnyDesign, BicycleData, BicycleDesign, CertificateJson, OnlineKind, SchedulingJson,
    VehicleJson, VertexJson, FORMAT,
};
use super::{DesignSpec, Recipe, RecipeSpec};
use crate::error::CliError;
use crate::recipe::measurements::{measurement_set, outputs_of};
use crate::recipe::Settings;
use crate::spec::design::Polytope;
use crate::spec::quantity::{nonneg, Dim, Quantity};
use crate::spec::vehicle::bicycle_of;
use crate::spec::SpecError;

/// Default band edge `ω̄` [rad/s] (0.4 Hz, docs/theory/ch3.md#objectives).
pub const BAND: f64 = 0.8 * std::f64::consts::PI;
/// Default disk `𝒟(−500, 500)` [1/s].
pub const DISK: (f64, f64) = (-500.0, 500.0);
/// Default relative stiffness deviation.
pub const DEVIATION: f64 = 0.2;

use super::detailed::failed;

/// The GKYP multiplier of the finite-frequency observer (Thm 3.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Coupling {
    /// The Lyapunov matrix `Q` (the book's choice).
    AsPrinted,
    /// A separate multiplier `Q_f ⪰ 0`.
    Decoupled,
}

/// The synthesis of the finite-frequency observer (`"book"` or
/// `"tight"`; any other value is an error naming `recipe.synthesis`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Synthesis {
    /// Corollary 3.1 as in the book.
    Book,
    /// The book's design, then analysis and synthesis alternated with a
    /// free slack on the exact data polytope (docs/theory/ch3.md#tight).
    Tight,
}

impl<'de> Deserialize<'de> for Synthesis {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        match text.as_str() {
            "book" => Ok(Synthesis::Book),
            "tight" => Ok(Synthesis::Tight),
            _ => Err(serde::de::Error::custom(format!(
                "recipe.synthesis = {text:?}: must be \"book\" or \"tight\""
            ))),
        }
    }
}

/// `[recipe]` of a `finite_frequency_observer` spec: the
/// finite-frequency H∞ sideslip observer (Thm 3.2 / Cor 3.1) of the
/// `[vehicle]` bicycle model with the norm-bounded stiffness uncertainty
/// `c ± stiffness_deviation · c`, on the chord (triangle) polytope of
/// `[scheduling]`'s speed range, performance `β − β̂` over the band
/// `[0, ω̄]`, augmented poles in the disk `|s − disk_center| < disk_radius`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Upper edge `ω̄` of the band `[0, ω̄]`, `"0.4 Hz"` or `"2.5 rad/s"`
    /// (> 0), or `"entire"` for every frequency (bounded-real lemma);
    /// default 0.4 Hz (= 0.8π rad/s, docs/theory/ch3.md#objectives).
    pub band: Option<Quantity>,
    /// Centre of the pole disk on the real axis [1/s] (< 0); default −500.
    pub disk_center: Option<f64>,
    /// Radius of the pole disk [1/s] (> 0, ≤ −disk_center); default 500.
    pub disk_radius: Option<f64>,
    /// Relative deviation `Δc/c` of both axle stiffnesses (0 ≤ value < 1,
    /// e.g. `"20 %"`); default 20 % (the book's `c_min = ⅔ c_max`).
    pub stiffness_deviation: Option<Quantity>,
    /// GKYP multiplier: `as_printed` (the Lyapunov matrix, default) or
    /// `decoupled` (a separate multiplier, never a larger γ*).
    pub coupling: Option<Coupling>,
    /// `book` (Corollary 3.1, default) or `tight` (not in the book: a
    /// certified γ close to the true worst case, docs/theory/ch3.md#tight;
    /// the yaw rate alone, without noise weight).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub synthesis: Option<Synthesis>,
    /// The measured outputs, in order ([`crate::recipe::measurements`]):
    /// `["yaw_rate"]` (default) or `["yaw_rate", "lateral_acceleration"]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measurements: Option<Vec<String>>,
    /// One noise weight per measurement, in its unit (default: 0 for the
    /// yaw rate as the book, [`crate::recipe::measurements::DEFAULT_AY_NOISE`]
    /// for the lateral acceleration).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_weights: Option<Vec<f64>>,
    /// The crossover `k` [rad/s] of the kinematic blend with the measured
    /// lateral acceleration ([`crate::recipe::kinematic`]); absent: no blend.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinematic_crossover: Option<f64>,
    /// The accelerometer's kinematic scale of the blend
    /// ([`crate::recipe::kinematic`]); absent: 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinematic_scale: Option<f64>,
    /// The crossover `ω` [1/s] of the online roll-gravity correction of
    /// the accelerometer from a roll-rate gyro
    /// ([`crate::recipe::kinematic`]); absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_crossover: Option<f64>,
    /// The roll gradient `K` [rad per m/s² of the reading] of that
    /// correction ([`crate::recipe::kinematic`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roll_gradient: Option<f64>,
    /// The crossover `ω` [1/s] of the GNSS anchor of the blend
    /// ([`crate::recipe::gnss`]); absent: no receiver.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gnss_crossover: Option<f64>,
    /// The receiver's timeout [s] ([`crate::recipe::gnss`]); absent: 1 s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gnss_timeout: Option<f64>,
}

impl Spec {
    /// The measurement set of `measurements` and `noise_weights`.
    pub fn measurement_set(&self) -> Result<MeasurementSet, SpecError> {
        measurement_set(
            self.measurements.as_deref(),
            self.noise_weights.as_deref(),
            crate::recipe::observer::YAW_RATE_NOISE,
        )
    }

    /// The kinematic blend (`None`: no blend), checked against the
    /// measurement set ([`crate::recipe::kinematic::settings`]).
    pub fn kinematic_blend(
        &self,
    ) -> Result<Option<crate::recipe::kinematic::BlendSettings>, SpecError> {
        crate::recipe::kinematic::settings(
            crate::recipe::kinematic::BlendKeys {
                crossover: self.kinematic_crossover,
                scale: self.kinematic_scale,
                roll_crossover: self.roll_crossover,
                roll_gradient: self.roll_gradient,
                gnss_crossover: self.gnss_crossover,
                gnss_timeout: self.gnss_timeout,
            },
            &self.measurement_set()?,
        )
    }
}

impl Settings for Spec {
    /// Validates the band, the disk, the deviation, the measurements and
    /// the kinematic crossover.
    fn validate(&self) -> Result<(), SpecError> {
        self.kinematic_blend()?;
        if self.synthesis == Some(Synthesis::Tight) {
            let set = self.measurement_set()?;
            if !set.is_yaw_rate_only() || set.has_noise() {
                return Err(SpecError::field(
                    "recipe.synthesis",
                    "tight",
                    "the tight synthesis is implemented for measurements = [\"yaw_rate\"] with noise weight 0: use \"book\"",
                ));
            }
        }
        let number = |v: Option<f64>, field: &str, ok: fn(f64) -> bool, why: &str| match v {
            Some(x) if !(x.is_finite() && ok(x)) => Err(SpecError::field(
                &format!("recipe.{field}"),
                format!("{x}"),
                why.to_string(),
            )),
            _ => Ok(()),
        };
        if let Some(q) = &self.band {
            band_omega(q)?;
        }
        number(
            self.disk_center,
            "disk_center",
            |x| x < 0.0,
            "must be finite and < 0",
        )?;
        number(
            self.disk_radius,
            "disk_radius",
            |x| x > 0.0,
            "must be finite and > 0",
        )?;
        let (c, r) = (
            self.disk_center.unwrap_or(-500.0),
            self.disk_radius.unwrap_or(500.0),
        );
        if r > -c {
            return Err(SpecError::field(
                "recipe.disk_radius",
                format!("{r}"),
                format!(
                    "must be ≤ −disk_center = {} (the disk must lie in the left half plane)",
                    -c
                ),
            ));
        }
        if let Some(q) = &self.stiffness_deviation {
            let v = nonneg(q, "recipe.stiffness_deviation", Dim::Ratio)?;
            if v >= 1.0 {
                return Err(SpecError::field(
                    "recipe.stiffness_deviation",
                    q.as_written(),
                    "must be < 1 (relative deviation)",
                ));
            }
        }
        Ok(())
    }
}

/// `recipe.band` of the finite-frequency observer: `Some(ω̄)` [rad/s] of
/// the band `[0, ω̄]` (`"… Hz"` is multiplied by 2π, a bare number or
/// `"… rad/s"` is taken as is), `None` for `"entire"`.
pub fn band_omega(q: &Quantity) -> Result<Option<f64>, SpecError> {
    let field = "recipe.band";
    let w = match q {
        Quantity::Text(t) if t.trim() == "entire" => return Ok(None),
        Quantity::Text(t) if t.trim_end().ends_with("Hz") => {
            2.0 * std::f64::consts::PI * q.si(field, Dim::Frequency)?
        }
        _ => q.si(field, Dim::AngularRate)?,
    };
    if !(w > 0.0 && w <= 1e5) {
        return Err(SpecError::field(
            field,
            q.as_written(),
            "must lie in (0, 1e5] rad/s, or be \"entire\"",
        ));
    }
    Ok(Some(w))
}

/// The recipe.
pub struct FiniteFrequencyObserver;

/// The registry's instance.
pub static RECIPE: FiniteFrequencyObserver = FiniteFrequencyObserver;

impl Recipe for FiniteFrequencyObserver {
    fn name(&self) -> &'static str {
        "finite_frequency_observer"
    }

    fn validate(&self, spec: &DesignSpec, options: &DesignOptions) -> Result<(), SpecError> {
        if spec.scheduling.polytope != Polytope::Chord {
            return Err(SpecError::field(
                "scheduling.polytope",
                format!("{:?}", spec.scheduling.polytope).to_lowercase(),
                "the finite-frequency observer (Thm 3.2) is designed on the chord (triangle) polytope: use \"chord\"",
            ));
        }
        if options.pole_region.is_some() {
            return Err(SpecError::field(
                "options.pole_region",
                "(set)",
                "not used by finite_frequency_observer: set recipe.disk_center and recipe.disk_radius",
            ));
        }
        if spec.uncertainty.resolve()?.is_some() {
            return Err(SpecError::field(
                "uncertainty",
                "(set)",
                "finite_frequency_observer designs for the stiffness deviation recipe.stiffness_deviation; remove [uncertainty]",
            ));
        }
        Ok(())
    }

    fn design(&self, spec: &DesignSpec) -> Result<AnyDesign, CliError> {
        design(spec).map(|f| AnyDesign::Bicycle(Box::new(f)))
    }

    fn has_frozen_loop(&self) -> bool {
        true
    }

    fn frozen_loop(
        &self,
        any: &AnyDesign,
        design: &std::path::Path,
        vx: f64,
    ) -> Result<super::FrozenLoop, CliError> {
        frozen_loop(super::bicycle::frozen::bicycle(any, design)?, design, vx)
    }

    fn observes(&self) -> bool {
        true
    }

    fn replay_needs_steering(&self, _spec: &RecipeSpec) -> bool {
        true
    }

    bicycle_methods!();
}

/// The uncertain model of a spec (nominal `[vehicle]` stiffnesses).
pub fn model(spec: &DesignSpec) -> Result<UncertainBicycle, CliError> {
    let bad = |e| CliError::DesignFailed(format!("spec: {e}"));
    let Some(Spec {
        stiffness_deviation,
        ..
    }) = spec.recipe.settings::<Spec>()
    else {
        return Err(CliError::DesignFailed(format!(
            "{} is not finite_frequency_observer",
            spec.recipe.name()
        )));
    };
    let dev = match stiffness_deviation {
        Some(q) => q
            .si("recipe.stiffness_deviation", Dim::Ratio)
            .map_err(bad)?,
        None => DEVIATION,
    };
    let b = bicycle_of(&spec.vehicle.resolve().map_err(bad)?);
    Ok(UncertainBicycle {
        m: b.m,
        lf: b.lf,
        lr: b.lr,
        iz: b.iz,
        cf: b.cf,
        cr: b.cr,
        dcf: dev * b.cf,
        dcr: dev * b.cr,
    })
}

/// The frozen loop of a design at `vx` (docs/theory/ch3.md#tightness):
/// the augmented error system `[e; x]`, `[δ; v] → β − β̂` with the file's
/// gains at the worst of the tightness sweep's stiffness values `N` at
/// this speed (the nominal `N = 0` has no path from `δ` to the error:
/// with the book's noise-free yaw rate its transfer is zero).
fn frozen_loop(
    d: &BicycleDesign,
    design: &std::path::Path,
    vx: f64,
) -> Result<super::FrozenLoop, CliError> {
    use super::bicycle::frozen::{in_range, matrices, names};
    let input = |message: String| CliError::Input {
        path: design.to_path_buf(),
        message,
    };
    let range = (d.scheduling.v_min_mps, d.scheduling.v_max_mps);
    in_range(range, design, vx)?;
    let model = model(&d.spec)?;
    let Some(s) = d.spec.recipe.settings::<Spec>() else {
        return Err(crate::recipe::wrong_spec(&d.spec, &RECIPE));
    };
    let set = s.measurement_set().map_err(|e| input(e.to_string()))?;
    let omega = match &s.band {
        Some(q) => band_omega(q).map_err(|e| input(e.to_string()))?,
        None => Some(BAND),
    };
    let gains = matrices(&d.data.gains, design)?;
    let peak = |sys: &lpvev_lpv::StateSpace| match omega {
        Some(w) => sys.hinf_norm_band(0.0, w),
        None => sys.hinf_norm(),
    };
    let nn = TRUE_PEAK_GRID.1;
    let values = (0..nn).map(|t| -1.0 + 2.0 * t as f64 / (nn - 1) as f64);
    let (n, system) = crate::recipe::detailed::worst_of(values, |&n| {
        let sys = frozen_augmented(&model, &set, &gains, range, vx, n)
            .map_err(|e| input(e.to_string()))?;
        Ok::<_, CliError>((peak(&sys).map_err(|e| input(e.to_string()))?, sys))
    })?
    .ok_or_else(|| input("no stiffness value swept".into()))?;
    let bound = match omega {
        Some(w) => {
            format!("γ* bounds its peak over the band [0, ω̄] = [0, {w}] rad/s (not its H∞ norm)")
        }
        None => "γ* bounds its H∞ norm".into(),
    };
    let mut inputs = vec!["delta".to_string()];
    inputs.extend(names("v", system.b().ncols() - 1));
    Ok(super::FrozenLoop {
        what: format!(
            "augmented error system (state [e; x], input [δ; v], output β − β̂) at the stiffness \
             c + N Δc with N = {n:+.2}, the worst at this speed of the design's tightness sweep's \
             {nn} values of N in [−1, 1]; {bound}"
        ),
        states: ["e_beta", "e_r", "beta", "r"].map(String::from).to_vec(),
        inputs,
        outputs: vec!["e_beta".into()],
        system,
        vx,
        gamma: d.gamma,
    })
}

/// The online model at the triangle's vertices: `Āⱼ`, `B = [0, 𝔟]`,
/// `C̄ⱼ` and, with the lateral acceleration, the steering feedthrough
/// `D = [0, D̄ⱼ]` (module doc).
fn online_vertices(d: &FfObserverDesign, v_min: f64, v_max: f64) -> Vec<VertexJson> {
    let model = &d.model;
    let map = SchedulingMap::InverseSpeedTriangle { v_min, v_max };
    let outputs = d.vertex_output_maps();
    let feedthrough = !d.measurements.is_yaw_rate_only();
    map.vertex_premises()
        .iter()
        .zip(&outputs)
        .map(|(rho, out)| {
            let a = model.a_block(model.cf, model.cr, rho[0], rho[1], 1.0);
            let b = model.b_block(model.cf, rho[0]);
            VertexJson {
                a: rows_of(&a),
                b: vec![vec![0.0, b[(0, 0)]], vec![0.0, b[(1, 0)]]],
                c: rows_of(&out.c),
                d: feedthrough.then(|| {
                    (0..out.c.nrows())
                        .map(|i| vec![0.0, out.d_delta[(i, 0)]])
                        .collect()
                }),
            }
        })
        .collect()
}

/// The largest spectral abscissa of the frozen augmented systems of the
/// verification.
fn worst_abscissa(d: &FfObserverDesign) -> Result<f64, CliError> {
    let mut worst = f64::NEG_INFINITY;
    for f in &d.frozen {
        let a = d
            .augmented_system(f.vx, f.n)
            .and_then(|s| Ok(s.spectral_abscissa()?))
            .map_err(failed)?;
        worst = worst.max(a);
    }
    Ok(worst)
}

/// The certificate of a finite-frequency observer design: the LMI margin,
/// the frozen band peaks against `γ*`, the pole disk and the spectral
/// abscissa, refused unless every check holds.
fn certificate(
    d: &FfObserverDesign,
    omega: Option<f64>,
    (center, radius): (f64, f64),
) -> Result<CertificateJson, CliError> {
    let (ns, nn) = TRUE_PEAK_GRID;
    let tightness = d.tightness(ns, nn, &d.options.settings).map_err(failed)?;
    // Spectral abscissa of every frozen augmented system of the verification.
    let worst_abscissa = worst_abscissa(d)?;
    let lmi_margin = d.certificate.strict_margin();
    let worst_band = d.worst_band_gain();
    let worst_excess = d.worst_disk_excess();
    let holds = lmi_margin > 0.0
        && d.certificate.holds()
        && d.gamma.is_finite()
        && worst_band <= d.gamma * (1.0 + 1e-6)
        && worst_excess < 0.0
        && worst_abscissa < 0.0
        && tightness.true_peak <= d.gamma * (1.0 + 1e-6);
    if !holds {
        return Err(CliError::DesignFailed(format!(
            "Theorem 3.2: certificate does not hold (LMI margin {lmi_margin:e}, worst band peak {worst_band} vs γ* {}, disk excess {worst_excess:e}, spectral abscissa {worst_abscissa:e}, true band peak {})",
            d.gamma,
            tightness.true_peak
        )));
    }

    let band_summary = match omega {
        Some(w) => format!("band [0, {w}] rad/s peak"),
        None => "H∞".into(),
    };
    Ok(CertificateJson {
        holds,
        lmi_margin,
        lmi_constraints: d.certificate.entries.len(),
        solver_status: d.certificate.status.as_str().to_string(),
        solver_iterations: Some(d.certificate.info.iterations),
        grid_points: d.frozen.len(),
        grid_summary: format!(
            "{} frozen (vx, N) points: worst {band_summary} {worst_band} (≤ γ*), worst disk excess {worst_excess} 1/s (< 0), worst spectral abscissa {worst_abscissa} 1/s (< 0)",
            d.frozen.len()
        ),
        grid_worst_hinf: Some(worst_band),
        grid_worst_spectral_abscissa: Some(worst_abscissa),
        tau: None,
        relaxation: Some("vertex conditions Θᵢⱼ + Θⱼᵢ ≺ 0 (i ≤ j), (3.23)–(3.24)".into()),
        robustness: None,
        band_radps: omega,
        disk: Some([center, radius]),
        worst_disk_excess: Some(worst_excess),
        sample_rate: None,
        tightness: Some(tightness),
    })
}

/// Runs the recipe and assembles the observer design file.
pub fn design(spec: &DesignSpec) -> Result<BicycleDesign, CliError> {
    let bad = |e| CliError::DesignFailed(format!("spec: {e}"));
    let Some(Spec {
        band,
        disk_center,
        disk_radius,
        coupling,
        synthesis,
        ..
    }) = spec.recipe.settings::<Spec>()
    else {
        return Err(CliError::DesignFailed(format!(
            "{} is not finite_frequency_observer",
            spec.recipe.name()
        )));
    };
    let params = spec.vehicle.resolve().map_err(bad)?;
    let sched = spec.scheduling.resolve().map_err(bad)?;
    let options = spec.options.resolve().map_err(bad)?;
    let (v_min, v_max) = sched.map.speed_range().unwrap_or((0.0, 0.0));
    let model = model(spec)?;
    let omega = match band {
        Some(q) => band_omega(q).map_err(bad)?,
        None => Some(BAND),
    };
    let (center, radius) = (disk_center.unwrap_or(DISK.0), disk_radius.unwrap_or(DISK.1));
    let opts = FfObserverOptions {
        band: omega.map_or(Band::Entire, |omega| Band::Low { omega }),
        k: -center,
        r: radius,
        coupling: match coupling.unwrap_or(Coupling::AsPrinted) {
            Coupling::AsPrinted => GkypCoupling::AsPrinted,
            Coupling::Decoupled => GkypCoupling::Decoupled,
        },
        synthesis: match synthesis.unwrap_or(Synthesis::Book) {
            Synthesis::Book => FfSynthesis::Book,
            Synthesis::Tight => FfSynthesis::Tight,
        },
        grid_speeds: options.grid_points.clamp(2, 201),
        ..FfObserverOptions::default()
    };
    let crossover = spec
        .recipe
        .settings::<Spec>()
        .map(Spec::kinematic_blend)
        .transpose()
        .map_err(bad)?
        .flatten();
    let set = spec
        .recipe
        .settings::<Spec>()
        .map(Spec::measurement_set)
        .transpose()
        .map_err(bad)?
        .map_or_else(|| MeasurementSet::yaw_rate(0.0), Ok)
        .map_err(failed)?;
    let d = if set.is_yaw_rate_only() && !set.has_noise() {
        finite_frequency_observer(&model, v_min, v_max, &opts)
    } else {
        finite_frequency_observer_with(&model, v_min, v_max, &opts, &set)
    }
    .map_err(failed)?;

    let certificate = certificate(&d, omega, (center, radius))?;

    let vertices = online_vertices(&d, v_min, v_max);
    let band_text = match omega {
        Some(w) => format!("band [0, {w}] rad/s"),
        None => "entire frequency range".into(),
    };
    let mut f = BicycleDesign {
        format: FORMAT.into(),
        software: format!("lpvev {}", env!("CARGO_PKG_VERSION")),
        recipe: spec.recipe.name().into(),
        theorem: format!(
            "Theorem 3.2 / Corollary 3.1 (finite-frequency H∞ observer, {band_text}, pole disk 𝒟({center}, {radius}), {:?} multiplier{})",
            opts.coupling,
            match opts.synthesis {
                FfSynthesis::Book => "",
                FfSynthesis::Tight => ", tight synthesis",
            }
        ),
        spec: spec.clone(),
        scheduling: SchedulingJson {
            map: format!("{:?}", spec.scheduling.polytope.map(v_min, v_max)),
            v_min_mps: v_min,
            v_max_mps: v_max,
            polytope: Some(spec.scheduling.polytope),
            rate_max_mps2: Some(sched.rate_max),
        },
        gamma: d.gamma,
        beta: None,
        certificate,
        data: BicycleData {
            kind: OnlineKind::Observer,
            vehicle: VehicleJson {
                preset: params.name.clone(),
                m: model.m,
                iz: model.iz,
                lf: model.lf,
                lr: model.lr,
                cf: model.cf,
                cr: model.cr,
            },
            states: vec!["beta_hat_rad".into(), "r_hat_radps".into()],
            inputs: vec!["mz_nm".into(), "delta_rad".into()],
            outputs: outputs_of(&set),
            vertices,
            gains: d.gains.iter().map(rows_of).collect(),
            kinematic_blend: crate::recipe::kinematic::BlendJson::of(crossover, v_min),
        },
        integrity: None,
        source: None,
    };
    f.certificate.sample_rate = super::bicycle::pole_rate(&f);
    Ok(f)
}

#[cfg(test)]
#[path = "finite_frequency_observer_tests.rs"]
mod tests;
