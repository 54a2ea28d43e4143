//! The design spec of `lpvev design SPEC -o design.json`: vehicle,
//! scheduling range and polytope, uncertainty, design recipe and options.
//!
//! ```toml
//! [vehicle]
//! preset = "egv_ch2"
//!
//! [scheduling]
//! v_min = "1 m/s"
//! v_max = "10 m/s"
//! polytope = "chord"
//!
//! [recipe]
//! kind = "observer"
//! ```
//!
//! [`RecipeSpec`] has one variant per design recipe of `lpvev_lpv::synthesis`;
//! a recipe of a later chapter is one more variant here and one more arm in
//! `crate::design`.

use lpvev_lpv::analysis::PoleRegion;
use lpvev_lpv::synthesis::{DesignOptions, Relaxation};
use lpvev_lpv::SchedulingMap;
use serde::{Deserialize, Serialize};

use super::quantity::{nonneg, positive, Dim, Quantity};
use super::vehicle::VehicleSpec;
use super::SpecError;

/// A whole design spec.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// The vehicle whose bicycle model is designed for.
    pub vehicle: VehicleSpec,
    /// The scheduling parameter's range and the polytope around it.
    pub scheduling: SchedulingSpec,
    /// Parameter uncertainty the design is checked against (optional).
    #[serde(default)]
    pub uncertainty: UncertaintySpec,
    /// The design recipe and its own settings.
    pub recipe: RecipeSpec,
    /// Settings shared by the recipes (optional).
    #[serde(default)]
    pub options: OptionsSpec,
}

/// The polytopes a design can use (vertex order as `lpvev_lpv::SchedulingMap`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Polytope {
    /// The 3-vertex chord polytope of chapter 3 (exact), the default.
    Chord,
    /// The 4-vertex rectangle in `(1/vx, 1/vx²)` (exact).
    Rectangle,
    /// Two vertices, `1/vx²` approximated by a shifted chord (approximate).
    TwoVertex,
    /// The first-order Taylor model (1.56)–(1.57) (approximate).
    Taylor,
}

impl Polytope {
    /// The scheduling map for `vx ∈ [v_min, v_max]`.
    pub fn map(self, v_min: f64, v_max: f64) -> SchedulingMap {
        match self {
            Polytope::Chord => SchedulingMap::InverseSpeedTriangle { v_min, v_max },
            Polytope::Rectangle => SchedulingMap::InverseSpeedRectangle { v_min, v_max },
            Polytope::TwoVertex => SchedulingMap::InverseSpeedTwoVertex { v_min, v_max },
            Polytope::Taylor => SchedulingMap::Taylor { v_min, v_max },
        }
    }
}

/// `[scheduling]`: the design is scheduled on the measured speed `vx`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SchedulingSpec {
    /// Lowest speed of the range [m/s], > 0.
    pub v_min: Quantity,
    /// Highest speed of the range [m/s], > `v_min`.
    pub v_max: Quantity,
    /// Polytope around the premises `(1/vx, 1/vx²)`: `chord` (default),
    /// `rectangle`, `two_vertex`, `taylor`.
    #[serde(default = "default_polytope")]
    pub polytope: Polytope,
    /// Bound on `|v̇x|` [m/s²] used by the poly-quadratic recipe (Thm 1.4);
    /// default 3 m/s².
    pub rate_max: Option<Quantity>,
}

fn default_polytope() -> Polytope {
    Polytope::Chord
}

/// The resolved scheduling: map (validated) and `|v̇x|` bound.
#[derive(Clone, Debug, PartialEq)]
pub struct Scheduling {
    /// The scheduling map.
    pub map: SchedulingMap,
    /// `|v̇x| ≤ rate_max` [m/s²].
    pub rate_max: f64,
}

impl SchedulingSpec {
    /// Validates the range (`0 < v_min < v_max`) and builds the map.
    pub fn resolve(&self) -> Result<Scheduling, SpecError> {
        let v_min = positive(&self.v_min, "scheduling.v_min", Dim::Speed)?;
        let v_max = positive(&self.v_max, "scheduling.v_max", Dim::Speed)?;
        if v_max <= v_min {
            return Err(SpecError::field(
                "scheduling.v_max",
                self.v_max.as_written(),
                format!("must be > scheduling.v_min = {v_min} m/s"),
            ));
        }
        let rate_max = match &self.rate_max {
            Some(q) => positive(q, "scheduling.rate_max", Dim::Acceleration)?,
            None => 3.0,
        };
        Ok(Scheduling {
            map: self.polytope.map(v_min, v_max),
            rate_max,
        })
    }
}

/// `[uncertainty]`: relative parameter deviations the design is verified
/// against — the frozen closed loops (state feedback) or the frozen
/// plant-plus-nominal-observer systems (observer) at every corner of the
/// deviation box and every grid speed must be stable; the worst H∞ norm is
/// reported.  A frozen-parameter check, not an LMI guarantee.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct UncertaintySpec {
    /// Relative deviation of both axle cornering stiffnesses, e.g. `0.2` or
    /// `"20 %"` for ±20 % (0 ≤ value < 1); default none.
    pub cornering_stiffness: Option<Quantity>,
    /// Relative deviation of mass and yaw inertia (scaled together),
    /// 0 ≤ value < 1; default none.
    pub mass: Option<Quantity>,
}

/// Resolved uncertainty: relative deviations.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Uncertainty {
    /// ± relative deviation of `C_f`, `C_r`.
    pub cornering_stiffness: f64,
    /// ± relative deviation of `m`, `I_z`.
    pub mass: f64,
}

impl Uncertainty {
    /// Whether any deviation is set.
    pub fn is_some(&self) -> bool {
        self.cornering_stiffness > 0.0 || self.mass > 0.0
    }
}

impl UncertaintySpec {
    /// Validates `0 ≤ deviation < 1`.
    pub fn resolve(&self) -> Result<Uncertainty, SpecError> {
        let rel = |q: &Option<Quantity>, name: &str| -> Result<f64, SpecError> {
            let Some(q) = q else { return Ok(0.0) };
            let field = format!("uncertainty.{name}");
            let v = nonneg(q, &field, Dim::Ratio)?;
            if v >= 1.0 {
                return Err(SpecError::field(
                    &field,
                    q.as_written(),
                    "must be < 1 (relative deviation)",
                ));
            }
            Ok(v)
        };
        Ok(Uncertainty {
            cornering_stiffness: rel(&self.cornering_stiffness, "cornering_stiffness")?,
            mass: rel(&self.mass, "mass")?,
        })
    }
}

/// What the observer's performance output weighs (`z = H_z e`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ObserverOutput {
    /// `H_z = I`: both the sideslip and the yaw-rate error (the book's choice).
    FullState,
    /// `H_z = [1 0]`: the sideslip error only.
    Sideslip,
}

/// Whether the observer runs with the measured steering angle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SteeringInput {
    /// The measured road-wheel angle enters the observer as a known input;
    /// the design's disturbance `w` is then its measurement error.
    Known,
    /// The observer does not use the steering angle (it is the unknown `w`).
    Unknown,
}

/// `[recipe]`: which theorem designs the gains, with its own settings.
/// `kind` selects the variant.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum RecipeSpec {
    /// Gain-scheduled H∞ Luenberger observer of `[β, r]` from the yaw rate
    /// (Thm 1.5 / Cor 1.1), disturbance `w = δ`.
    Observer {
        /// `full_state` (default) or `sideslip`.
        #[serde(default = "default_output")]
        output: ObserverOutput,
        /// `known` (default) or `unknown`.
        #[serde(default = "default_steering")]
        steering: SteeringInput,
    },
    /// Quadratic gain-scheduled yaw-moment state feedback `M_z = K(vx) [β, r]ᵀ`
    /// (Thm 1.3), performance `[β, r, ρ_u M_z]` against `w = δ`.
    StateFeedbackQuadratic {
        /// Weight `ρ_u` of `M_z` in the performance output [1/(N·m)]; default 1e-3.
        input_weight: Option<f64>,
    },
    /// Poly-quadratic gain-scheduled yaw-moment state feedback (Thm 1.4) for
    /// `|v̇x| ≤ scheduling.rate_max`.
    StateFeedbackPolyQuadratic {
        /// Weight `ρ_u` of `M_z` [1/(N·m)]; default 1e-3.
        input_weight: Option<f64>,
        /// Values of the scalar `τ` tried in turn; default 1e-4 … 10 (one per decade).
        taus: Option<Vec<f64>>,
    },
    /// Chapter 2: the two sliding-mode observers of sideslip (Thm 2.1 with
    /// the λ search), Observer 1 robust to the tyre-weight errors
    /// `kᵢ ∈ [k_min, k_max]`; design model from `[vehicle]`, speed range
    /// from `[scheduling]`.
    SlidingModeObserver {
        /// Lower end of the weight-error range `kᵢ` (0 < k_min ≤ 1); default 0.9.
        k_min: Option<f64>,
        /// Upper end of the weight-error range `kᵢ` (≥ 1); default 1.1.
        k_max: Option<f64>,
        /// Form of the discontinuous terms (2.16) online (Remark 2.3):
        /// `dead_zone` (the book, default) or `boundary_layer`.
        switching: Option<SwitchingForm>,
        /// Width `ε_y` of the dead zone / boundary layer on the yaw-rate
        /// residual (> 0), e.g. `"0.01 rad/s"` or `"0.5 deg/s"`; default
        /// 0.01 rad/s (as the chapter-2 study).
        eps_y: Option<Quantity>,
    },
    /// Chapter 3: the finite-frequency H∞ sideslip observer (Thm 3.2 /
    /// Cor 3.1) of the `[vehicle]` bicycle model with the norm-bounded
    /// stiffness uncertainty `c ± stiffness_deviation · c`, on the chord
    /// (triangle) polytope of `[scheduling]`'s speed range, performance
    /// `β − β̂` over the band `[0, ω̄]`, augmented poles in the disk
    /// `|s − disk_center| < disk_radius`.  Written as an observer design
    /// (same file format and online block as `observer`).
    FiniteFrequencyObserver {
        /// Upper edge `ω̄` of the band `[0, ω̄]`, `"0.4 Hz"` or `"2.5 rad/s"`
        /// (> 0), or `"entire"` for every frequency (bounded-real lemma);
        /// default 0.4 Hz (= 0.8π rad/s, §3.7).
        band: Option<Quantity>,
        /// Centre of the pole disk on the real axis [1/s] (< 0); default −500.
        disk_center: Option<f64>,
        /// Radius of the pole disk [1/s] (> 0, ≤ −disk_center); default 500.
        disk_radius: Option<f64>,
        /// Relative deviation `Δc/c` of both axle stiffnesses (0 ≤ value < 1,
        /// e.g. `"20 %"`); default 20 % (the book's `c_min = ⅔ c_max`).
        stiffness_deviation: Option<Quantity>,
        /// GKYP multiplier: `as_printed` (the Lyapunov matrix, default) or
        /// `decoupled` (a separate multiplier, never a larger γ*).
        coupling: Option<Coupling>,
    },
    /// Chapter 4: the finite-frequency H−/H∞ fault detector (Cor 4.1) of the
    /// `egv_ch4` design model over `[scheduling]`'s speed range.
    FaultDetector {
        /// Half-width `f` of the design band `[−f, f]` `[Hz]` (> 0); default 0.5 Hz (Table 4.1).
        band_hz: Option<f64>,
    },
    /// Chapter 5: robust H∞ gain-scheduled dynamic output feedback of the
    /// yaw rate with differential steering (Thms 5.1/5.2, `ε₁` line
    /// search), the chapter-5 model of `[vehicle]` on the 2-vertex polytope
    /// in `1/vx` over `[scheduling]`'s speed range.
    OutputFeedback {
        /// Effort weight `w_u` per kN·m (≥ 0); default 0.05 (chapter 5).
        effort_weight: Option<f64>,
        /// Radius of the pole disk of the nominal frozen loops [rad/s] (> 0);
        /// default 200.
        pole_disk: Option<f64>,
        /// Values of `ε₁` tried (one SDP each, every value > 0); default
        /// `1, √10, 10, √1000`.
        epsilons: Option<Vec<f64>>,
    },
    /// Chapter 6: the delay-robust path-following state feedback (Thm 6.1)
    /// of the `[vehicle]` designed at the middle speed of `[scheduling]`
    /// (20–30 m/s: the book's 25 m/s) for input delays `τ ≤ tau_max`,
    /// verified at frozen speeds over the whole range (delay margin and
    /// closed-loop stability at every `λ`; a failure names the speed).
    DelayedFeedback {
        /// Largest input delay `τ_max` `[s]` (e.g. `"40 ms"`, > 0); default 40 ms.
        tau_max: Option<Quantity>,
        /// `book` (6.26 as printed, default) or `jensen` (sound Jensen-bound LMI).
        variant: Option<DelayVariant>,
    },
    /// Chapter 7: the input-constrained gain-scheduled yaw controller
    /// (Thm 7.2) of the Table 7.1 vehicle on the rectangle polytope of
    /// `[scheduling]`'s speed range: `γ₁ = gamma1_factor · γ₁*`.
    InputConstrained {
        /// Input bound `u_max` (> 0, in the design's input units); default Table 7.1's.
        u_max: Option<f64>,
        /// `γ₁` relative to the smallest feasible `γ₁*` (≥ 1); default 1.5.
        gamma1_factor: Option<f64>,
    },
}

/// The GKYP multiplier of the finite-frequency observer (Thm 3.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Coupling {
    /// The Lyapunov matrix `Q` (the book's choice).
    AsPrinted,
    /// A separate multiplier `Q_f ⪰ 0`.
    Decoupled,
}

/// How the sliding-mode observer's discontinuous terms treat small
/// residuals online (Remark 2.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SwitchingForm {
    /// `φ₁ = φ₂ = 0` while `‖e_y‖ ≤ ε_y` (the book).
    DeadZone,
    /// `e_yᵀe_y → max(e_yᵀe_y, ε_y²)` (continuous).
    BoundaryLayer,
}

/// Default `ε_y` of the sliding-mode observer [rad/s].
pub const DEFAULT_EPS_Y: f64 = 0.01;

/// Which Theorem 6.1 LMI the delayed-feedback recipe solves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DelayVariant {
    /// (6.26) as printed.
    Book,
    /// The Jensen-bound form (a sound synthesis LMI).
    Jensen,
}

fn default_output() -> ObserverOutput {
    ObserverOutput::FullState
}
fn default_steering() -> SteeringInput {
    SteeringInput::Known
}

impl RecipeSpec {
    /// The recipe's name in the design file.
    pub fn name(&self) -> &'static str {
        match self {
            RecipeSpec::Observer { .. } => "observer",
            RecipeSpec::StateFeedbackQuadratic { .. } => "state_feedback_quadratic",
            RecipeSpec::StateFeedbackPolyQuadratic { .. } => "state_feedback_poly_quadratic",
            RecipeSpec::SlidingModeObserver { .. } => "sliding_mode_observer",
            RecipeSpec::FaultDetector { .. } => "fault_detector",
            RecipeSpec::FiniteFrequencyObserver { .. } => "finite_frequency_observer",
            RecipeSpec::OutputFeedback { .. } => "output_feedback",
            RecipeSpec::DelayedFeedback { .. } => "delayed_feedback",
            RecipeSpec::InputConstrained { .. } => "input_constrained",
        }
    }

    /// Whether the recipe is one of chapters 2, 4–7 (written as a
    /// [`crate::design_file::BookDesignFile`]; the chapter-3 observer is
    /// written as an observer [`crate::design_file::DesignFile`]).
    pub fn is_book(&self) -> bool {
        !matches!(
            self,
            RecipeSpec::Observer { .. }
                | RecipeSpec::StateFeedbackQuadratic { .. }
                | RecipeSpec::StateFeedbackPolyQuadratic { .. }
                | RecipeSpec::FiniteFrequencyObserver { .. }
        )
    }

    /// Validates the recipe's own numbers.
    pub fn validate(&self) -> Result<(), SpecError> {
        let weight = |w: &Option<f64>| match w {
            Some(w) if !(w.is_finite() && *w > 0.0) => Err(SpecError::field(
                "recipe.input_weight",
                format!("{w}"),
                "must be finite and > 0",
            )),
            _ => Ok(()),
        };
        let number = |v: &Option<f64>, field: &str, ok: fn(f64) -> bool, why: &str| match v {
            Some(x) if !(x.is_finite() && ok(*x)) => Err(SpecError::field(
                &format!("recipe.{field}"),
                format!("{x}"),
                why.to_string(),
            )),
            _ => Ok(()),
        };
        match self {
            RecipeSpec::Observer { .. } => Ok(()),
            RecipeSpec::SlidingModeObserver {
                k_min,
                k_max,
                eps_y,
                ..
            } => {
                if let Some(q) = eps_y {
                    positive(q, "recipe.eps_y", Dim::AngularRate)?;
                }
                number(
                    k_min,
                    "k_min",
                    |x| x > 0.0 && x <= 1.0,
                    "must lie in (0, 1]",
                )?;
                number(
                    k_max,
                    "k_max",
                    |x| (1.0..10.0).contains(&x),
                    "must lie in [1, 10)",
                )
            }
            RecipeSpec::FaultDetector { band_hz } => number(
                band_hz,
                "band_hz",
                |x| x > 0.0 && x <= 1e3,
                "must lie in (0, 1000] Hz",
            ),
            RecipeSpec::FiniteFrequencyObserver {
                band,
                disk_center,
                disk_radius,
                stiffness_deviation,
                ..
            } => {
                if let Some(q) = band {
                    band_omega(q)?;
                }
                number(
                    disk_center,
                    "disk_center",
                    |x| x < 0.0,
                    "must be finite and < 0",
                )?;
                number(
                    disk_radius,
                    "disk_radius",
                    |x| x > 0.0,
                    "must be finite and > 0",
                )?;
                let (c, r) = (disk_center.unwrap_or(-500.0), disk_radius.unwrap_or(500.0));
                if r > -c {
                    return Err(SpecError::field(
                        "recipe.disk_radius",
                        format!("{r}"),
                        format!("must be ≤ −disk_center = {} (the disk must lie in the left half plane)", -c),
                    ));
                }
                if let Some(q) = stiffness_deviation {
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
            RecipeSpec::OutputFeedback {
                effort_weight,
                pole_disk,
                epsilons,
            } => {
                number(
                    effort_weight,
                    "effort_weight",
                    |x| x >= 0.0,
                    "must be finite and ≥ 0",
                )?;
                number(
                    pole_disk,
                    "pole_disk",
                    |x| x > 0.0,
                    "must be finite and > 0",
                )?;
                if let Some(e) = epsilons {
                    if e.is_empty() {
                        return Err(SpecError::field(
                            "recipe.epsilons",
                            "[]",
                            "needs at least one value",
                        ));
                    }
                    if let Some(x) = e.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
                        return Err(SpecError::field(
                            "recipe.epsilons",
                            format!("{x}"),
                            "every ε₁ must be finite and > 0",
                        ));
                    }
                }
                Ok(())
            }
            RecipeSpec::DelayedFeedback { tau_max, .. } => {
                if let Some(q) = tau_max {
                    let t = positive(q, "recipe.tau_max", Dim::Time)?;
                    if t > 1.0 {
                        return Err(SpecError::field(
                            "recipe.tau_max",
                            q.as_written(),
                            "must be ≤ 1 s",
                        ));
                    }
                }
                Ok(())
            }
            RecipeSpec::InputConstrained {
                u_max,
                gamma1_factor,
            } => {
                number(u_max, "u_max", |x| x > 0.0, "must be finite and > 0")?;
                number(
                    gamma1_factor,
                    "gamma1_factor",
                    |x| x >= 1.0,
                    "must be finite and ≥ 1",
                )
            }
            RecipeSpec::StateFeedbackQuadratic { input_weight } => weight(input_weight),
            RecipeSpec::StateFeedbackPolyQuadratic { input_weight, taus } => {
                weight(input_weight)?;
                if let Some(taus) = taus {
                    if taus.is_empty() {
                        return Err(SpecError::field(
                            "recipe.taus",
                            "[]",
                            "needs at least one value",
                        ));
                    }
                    if let Some(t) = taus.iter().find(|t| !(t.is_finite() && **t > 0.0)) {
                        return Err(SpecError::field(
                            "recipe.taus",
                            format!("{t}"),
                            "every τ must be finite and > 0",
                        ));
                    }
                }
                Ok(())
            }
        }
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

/// The double-sum relaxation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RelaxationSpec {
    /// The book's (1.37) (default).
    Standard,
    /// Tuan et al. (2001).
    Tuan,
    /// Pólya coefficients of degree `options.polya_degree`.
    Polya,
}

/// `[options]`: settings shared by the recipes.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OptionsSpec {
    /// `standard` (default), `tuan` or `polya`.
    pub relaxation: Option<RelaxationSpec>,
    /// Degree of the Pólya relaxation (1–4); default 1.
    pub polya_degree: Option<usize>,
    /// Grid points of the verification over the speed range (2–10000);
    /// default 101.
    pub grid_points: Option<usize>,
    /// Pole region of the closed loop / error dynamics (Thms 1.3 and 1.5).
    pub pole_region: Option<PoleRegionSpec>,
}

/// `[options.pole_region]`: the intersection of the regions given.
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PoleRegionSpec {
    /// Minimum decay rate `α`: poles with `Re z < −α` [1/s].
    pub decay_rate: Option<f64>,
    /// Disk `|z − c| < radius`: its radius [1/s] (centre `disk_center`, default 0).
    pub disk_radius: Option<f64>,
    /// Centre of the disk on the real axis [1/s].
    pub disk_center: Option<f64>,
    /// Sector half-angle around the negative real axis (damping ≥ cos angle),
    /// in (0, 90) deg.
    pub sector_half_angle: Option<Quantity>,
}

impl OptionsSpec {
    /// The recipe options.
    pub fn resolve(&self) -> Result<DesignOptions, SpecError> {
        let mut o = DesignOptions::default();
        let degree = self.polya_degree.unwrap_or(1);
        if !(1..=4).contains(&degree) {
            return Err(SpecError::field(
                "options.polya_degree",
                format!("{degree}"),
                "must be 1–4",
            ));
        }
        o.relaxation = match self.relaxation.unwrap_or(RelaxationSpec::Standard) {
            RelaxationSpec::Standard => Relaxation::Standard,
            RelaxationSpec::Tuan => Relaxation::Tuan,
            RelaxationSpec::Polya => Relaxation::Polya { degree },
        };
        if let Some(n) = self.grid_points {
            if !(2..=10_000).contains(&n) {
                return Err(SpecError::field(
                    "options.grid_points",
                    format!("{n}"),
                    "must be 2–10000",
                ));
            }
            o.grid_points = n;
        }
        if let Some(r) = &self.pole_region {
            o.pole_region = Some(r.resolve()?);
        }
        Ok(o)
    }
}

impl PoleRegionSpec {
    fn resolve(&self) -> Result<PoleRegion, SpecError> {
        let finite = |v: f64, field: &str| {
            if v.is_finite() {
                Ok(v)
            } else {
                Err(SpecError::field(field, format!("{v}"), "must be finite"))
            }
        };
        let mut parts = Vec::new();
        if let Some(a) = self.decay_rate {
            parts.push(PoleRegion::HalfPlane {
                alpha: finite(a, "options.pole_region.decay_rate")?,
            });
        }
        if let Some(r) = self.disk_radius {
            let r = finite(r, "options.pole_region.disk_radius")?;
            if r <= 0.0 {
                return Err(SpecError::field(
                    "options.pole_region.disk_radius",
                    format!("{r}"),
                    "must be > 0",
                ));
            }
            let center = finite(
                self.disk_center.unwrap_or(0.0),
                "options.pole_region.disk_center",
            )?;
            parts.push(PoleRegion::Disk { center, radius: r });
        } else if let Some(c) = self.disk_center {
            return Err(SpecError::field(
                "options.pole_region.disk_center",
                format!("{c}"),
                "needs options.pole_region.disk_radius",
            ));
        }
        if let Some(q) = &self.sector_half_angle {
            let field = "options.pole_region.sector_half_angle";
            let a = q.si(field, Dim::Angle)?;
            if !(a > 0.0 && a < std::f64::consts::FRAC_PI_2) {
                return Err(SpecError::field(
                    field,
                    q.as_written(),
                    "must lie in (0, 90) deg",
                ));
            }
            parts.push(PoleRegion::Sector { half_angle: a });
        }
        match parts.len() {
            0 => Err(SpecError::field(
                "options.pole_region",
                "{}",
                "give at least one of decay_rate, disk_radius, sector_half_angle",
            )),
            1 => Ok(parts.remove(0)),
            _ => Ok(PoleRegion::Intersection(parts)),
        }
    }
}

impl DesignSpec {
    /// Validates every section (errors name the field and value).
    pub fn validate(&self) -> Result<(), SpecError> {
        self.vehicle.resolve()?;
        self.scheduling.resolve()?;
        self.uncertainty.resolve()?;
        self.recipe.validate()?;
        let options = self.options.resolve()?;
        if options.pole_region.is_some()
            && matches!(self.recipe, RecipeSpec::StateFeedbackPolyQuadratic { .. })
        {
            return Err(SpecError::field(
                "options.pole_region",
                "(set)",
                "not supported by state_feedback_poly_quadratic (Thm 1.4); use state_feedback_quadratic",
            ));
        }
        if let RecipeSpec::FiniteFrequencyObserver { .. } = self.recipe {
            if self.scheduling.polytope != Polytope::Chord {
                return Err(SpecError::field(
                    "scheduling.polytope",
                    format!("{:?}", self.scheduling.polytope).to_lowercase(),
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
            if self.uncertainty.resolve()?.is_some() {
                return Err(SpecError::field(
                    "uncertainty",
                    "(set)",
                    "finite_frequency_observer designs for the stiffness deviation recipe.stiffness_deviation; remove [uncertainty]",
                ));
            }
        }
        if self.recipe.is_book() && self.uncertainty.resolve()?.is_some() {
            return Err(SpecError::field(
                "uncertainty",
                "(set)",
                format!(
                    "the robustness check of [uncertainty] runs for the chapter-1 recipes only, not {}",
                    self.recipe.name()
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn band_units() {
        let w = |t: &str| band_omega(&Quantity::Text(t.into()));
        let pi = std::f64::consts::PI;
        assert!((w("0.4 Hz").unwrap().unwrap() - 0.8 * pi).abs() < 1e-15);
        assert_eq!(w("2.5 rad/s").unwrap(), Some(2.5));
        assert_eq!(band_omega(&Quantity::Si(3.0)).unwrap(), Some(3.0));
        assert_eq!(w("entire").unwrap(), None);
        for bad in ["0 Hz", "-1 rad/s", "1 kHz", "fast", "1e9 rad/s"] {
            let e = w(bad).unwrap_err().to_string();
            assert!(e.contains("recipe.band"), "{bad}: {e}");
        }
    }

    proptest! {
        #[test]
        fn band_text_never_panics_and_hz_is_two_pi_rad_per_s(x in 1e-6f64..1e4, text in ".{0,20}") {
            let _ = band_omega(&Quantity::Text(text));
            let hz = band_omega(&Quantity::Text(format!("{x} Hz"))).unwrap().unwrap();
            let rad = band_omega(&Quantity::Text(format!("{} rad/s", 2.0 * std::f64::consts::PI * x)));
            if let Ok(Some(r)) = rad {
                prop_assert!((hz - r).abs() <= 1e-12 * r);
            }
        }
    }
}
