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
//! The whole spec is [`crate::recipe::DesignSpec`]; its `[recipe]` table
//! is the selected recipe's own spec type ([`crate::recipe::RecipeSpec`]).
//! This module resolves the sections every recipe shares.

use lpvev_lpv::analysis::PoleRegion;
use lpvev_lpv::synthesis::{DesignOptions, Relaxation};
use lpvev_lpv::SchedulingMap;
use serde::{Deserialize, Serialize};

use super::quantity::{nonneg, positive, Dim, Quantity};
use super::SpecError;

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
    /// Margin `ε` of the strict LMIs (`F ≺ 0` imposed as `F ⪯ −εI`), in
    /// `[1e-12, 1e-2]`; default the recipe's own (1e-8; the fault detector
    /// 1e-6 after its time scaling).  Left out of a design file's spec echo
    /// when not given (files stay as an earlier lpvev wrote them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strict_margin: Option<f64>,
    /// Tolerance of the SDP solver on the relative duality gap, the
    /// absolute gap and the relative residuals, in `[1e-14, 1e-4]` and
    /// below the strict margin; default 1e-9 (gap) and 1e-10 (residuals).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solver_tolerance: Option<f64>,
}

/// The range of `options.strict_margin`.
pub const STRICT_MARGIN_RANGE: (f64, f64) = (1e-12, 1e-2);
/// The range of `options.solver_tolerance`.
pub const SOLVER_TOLERANCE_RANGE: (f64, f64) = (1e-14, 1e-4);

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
        self.apply_lmi(&mut o.settings)?;
        Ok(o)
    }

    /// Applies `strict_margin` and `solver_tolerance` to the LMI settings
    /// `settings` (a recipe's own defaults, which the keys override).  The
    /// tolerance must stay below the margin in force: a strict LMI is only
    /// certified when the solver's residual is smaller than its margin.
    pub fn apply_lmi(&self, settings: &mut lpvev_lmi::Settings) -> Result<(), SpecError> {
        let in_range = |v: f64, field: &str, (lo, hi): (f64, f64)| {
            if v.is_finite() && (lo..=hi).contains(&v) {
                Ok(v)
            } else {
                Err(SpecError::field(
                    field,
                    format!("{v}"),
                    format!("must be a number in [{lo:e}, {hi:e}]"),
                ))
            }
        };
        if let Some(m) = self.strict_margin {
            settings.strict_margin = in_range(m, "options.strict_margin", STRICT_MARGIN_RANGE)?;
        }
        if let Some(t) = self.solver_tolerance {
            let t = in_range(t, "options.solver_tolerance", SOLVER_TOLERANCE_RANGE)?;
            settings.solver.tol_feas = t;
            settings.solver.tol_gap_rel = t;
            settings.solver.tol_gap_abs = t;
        }
        let (tol, margin) = (settings.solver.tol_feas, settings.strict_margin);
        if tol >= margin {
            let (field, value) = match (self.solver_tolerance, self.strict_margin) {
                (Some(t), _) => ("options.solver_tolerance", t),
                (None, Some(m)) => ("options.strict_margin", m),
                // Neither key given: the recipe's own defaults are consistent.
                (None, None) => return Ok(()),
            };
            return Err(SpecError::field(
                field,
                format!("{value}"),
                format!(
                    "the solver tolerance {tol:e} must be below the strict margin {margin:e}, or the strict LMIs cannot be certified (lower options.solver_tolerance or raise options.strict_margin)"
                ),
            ));
        }
        Ok(())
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
