//! What the recipes of the detailed layout share
//! ([`crate::recipe::Layout::Detailed`]): the certified numbers a recipe's
//! synthesis hands over ([`Certified`]) and the design file assembled
//! from them ([`assemble`]).

use lpvev_lmi::Certificate;

use super::design_file::{
    CertificateJson, DetailedData, DetailedDesign, RecipeData, SchedulingJson, FORMAT,
};
use super::erased::Typed;
use super::{DesignSpec, Recipe};
use crate::error::CliError;

/// The error of a failed synthesis or model step.
pub fn failed<E: std::fmt::Display>(e: E) -> CliError {
    CliError::DesignFailed(e.to_string())
}

/// The error of a spec value the design cannot use.
pub fn bad_spec<E: std::fmt::Display>(e: E) -> CliError {
    CliError::DesignFailed(format!("spec: {e}"))
}

/// What a detailed recipe's synthesis produced and verified.
pub struct Certified {
    /// The theorem, as the design file names it.
    pub theorem: String,
    /// The scheduling map, as text.
    pub map: String,
    /// The speed range [m/s].
    pub range: (f64, f64),
    /// What `gains` holds.
    pub gains_meaning: &'static str,
    /// Gains per vertex (rows).
    pub gains: Vec<Vec<Vec<f64>>>,
    /// `γ*`.
    pub gamma: f64,
    /// `β*`, if the recipe has one.
    pub beta: Option<f64>,
    /// The recipe's own data (its module's `Data`), written beside the
    /// envelope.
    pub details: Box<dyn Typed>,
    /// An observer's pole rate ([`crate::recipe::sample_rate`]).
    pub sample_rate: Option<crate::recipe::sample_rate::PoleRate>,
    /// The LMI certificate.
    pub lmi: Certificate,
    /// The tightest strict-LMI margin of `lmi` (the synthesis result's
    /// `lmi_margin`).
    pub lmi_margin: f64,
    /// Whether the frozen-parameter verification holds.
    pub grid_holds: bool,
    /// Frozen systems of the verification.
    pub grid_points: usize,
    /// What the verification checked, with its worst numbers.
    pub grid_summary: String,
    /// `γ*` against the true worst case of the systems it covers
    /// (docs/theory/tightness.md#rule), for `lpvev design --json`.
    pub tightness: Option<lpvev_lpv::analysis::Tightness>,
}

/// Checks the certificate of `p` and writes the design file of `recipe`
/// (`spec` echoed).
pub fn assemble(
    recipe: &dyn Recipe,
    spec: &DesignSpec,
    p: Certified,
) -> Result<DetailedDesign, CliError> {
    let lmi_margin = p.lmi_margin;
    let holds = lmi_margin > 0.0 && p.lmi.holds() && p.grid_holds && p.gamma.is_finite();
    if !holds {
        return Err(CliError::DesignFailed(format!(
            "{}: certificate does not hold (LMI margin {lmi_margin:e}; {})",
            p.theorem, p.grid_summary
        )));
    }
    Ok(DetailedDesign {
        format: FORMAT.into(),
        software: format!("lpvev {}", env!("CARGO_PKG_VERSION")),
        recipe: recipe.name().into(),
        theorem: p.theorem,
        spec: spec.clone(),
        scheduling: SchedulingJson {
            map: p.map,
            v_min_mps: p.range.0,
            v_max_mps: p.range.1,
            polytope: None,
            rate_max_mps2: None,
        },
        gamma: p.gamma,
        beta: p.beta,
        certificate: CertificateJson {
            holds,
            lmi_margin,
            lmi_constraints: p.lmi.entries.len(),
            solver_status: p.lmi.status.as_str().to_string(),
            solver_iterations: None,
            grid_points: p.grid_points,
            grid_summary: p.grid_summary,
            grid_worst_hinf: None,
            grid_worst_spectral_abscissa: None,
            tau: None,
            relaxation: None,
            robustness: None,
            band_radps: None,
            disk: None,
            worst_disk_excess: None,
            sample_rate: p.sample_rate,
            tightness: p.tightness,
        },
        data: DetailedData {
            gains_meaning: p.gains_meaning.into(),
            gains: p.gains,
            own: RecipeData(p.details),
        },
        integrity: None,
        source: None,
    })
}

/// The speed range of a validated spec's `[scheduling]`.
pub fn speed_range(spec: &DesignSpec) -> Result<(f64, f64), CliError> {
    let sched = spec.scheduling.resolve().map_err(bad_spec)?;
    Ok(sched.map.speed_range().unwrap_or((0.0, 0.0)))
}

/// The not-applicable error for `--sample-period` of a detailed design.
pub fn refuse_period(d: &DetailedDesign, path: &std::path::Path, why: String) -> CliError {
    CliError::Input {
        path: path.to_path_buf(),
        message: format!(
            "--sample-period does not apply to a {} design: {why}; nothing written",
            d.recipe
        ),
    }
}

/// The data of a detailed design as its recipe's type `T` (the message
/// names the recipe: a registry fault, since the recipe read the data).
pub fn own<'a, T: 'static>(d: &'a DetailedDesign, recipe: &str) -> Result<&'a T, CliError> {
    d.data.own.get::<T>().ok_or_else(|| {
        CliError::Usage(format!(
            "the design is a {} design, not a {recipe} design",
            d.recipe
        ))
    })
}

/// The export step of a detailed design (`form`: how it runs).
pub fn step(
    form: &str,
    period: Option<f64>,
    summary: String,
) -> crate::recipe::codegen::ExportStep {
    crate::recipe::codegen::ExportStep {
        json: serde_json::json!({ "form": form, "sample_period_s": period }),
        summary,
        warnings: Vec::new(),
    }
}

/// The methods of [`Recipe`] every detailed-layout recipe shares: its
/// layout, its settings read as the calling module's `Spec`, its design
/// data as the module's `Data`, and its frozen loop from the module's
/// `frozen_loop(d, design, vx)` (its `impl Recipe` adds the rest).
macro_rules! detailed_methods {
    () => {
        fn layout(&self) -> $crate::recipe::Layout {
            $crate::recipe::Layout::Detailed
        }

        fn read_spec(
            &self,
            table: serde_json::Value,
        ) -> Result<Box<dyn $crate::recipe::Settings>, String> {
            $crate::recipe::erased::read_settings::<Spec>(table)
        }

        fn read_data(
            &self,
            keys: serde_json::Value,
        ) -> Result<Box<dyn $crate::recipe::erased::Typed>, String> {
            $crate::recipe::erased::read_data::<Data>(keys)
        }

        fn has_frozen_loop(&self) -> bool {
            true
        }

        fn frozen_loop(
            &self,
            any: &$crate::recipe::AnyDesign,
            design: &std::path::Path,
            vx: f64,
        ) -> Result<$crate::recipe::FrozenLoop, $crate::error::CliError> {
            frozen_loop(detailed(self, any, design)?, design, vx)
        }
    };
}

pub(crate) use detailed_methods;

/// The value of a design's tightness sweep whose frozen loop has the
/// largest norm, with that loop (what `Recipe::frozen_loop` of a detailed
/// recipe returns): `frozen(v)` gives the norm and the loop of one value;
/// the first of equal norms is kept; `None` for an empty sweep.
pub fn worst_of<V, E>(
    values: impl IntoIterator<Item = V>,
    mut frozen: impl FnMut(&V) -> Result<(f64, lpvev_lpv::StateSpace), E>,
) -> Result<Option<(V, lpvev_lpv::StateSpace)>, E> {
    let mut worst: Option<(f64, V, lpvev_lpv::StateSpace)> = None;
    for v in values {
        let (norm, system) = frozen(&v)?;
        if worst.as_ref().is_none_or(|w| norm > w.0) {
            worst = Some((norm, v, system));
        }
    }
    Ok(worst.map(|(_, v, s)| (v, s)))
}

#[cfg(test)]
mod tests {
    use super::worst_of;
    use lpvev_lpv::StateSpace;

    /// The static gain `g` as a system (its H∞ norm is |g|).
    fn gain(g: f64) -> StateSpace {
        StateSpace::new(
            faer::Mat::from_fn(1, 1, |_, _| -1.0),
            faer::Mat::zeros(1, 1),
            faer::Mat::zeros(1, 1),
            faer::Mat::from_fn(1, 1, |_, _| g),
        )
        .unwrap()
    }

    #[test]
    fn the_worst_value_is_the_first_of_the_largest_norms() {
        let values = [0.5, -2.0, 2.0, 1.0];
        let (v, sys) = worst_of(values, |&g| {
            let s = gain(g);
            Ok::<_, lpvev_lpv::LpvError>((s.hinf_norm()?, s))
        })
        .unwrap()
        .unwrap();
        assert_eq!(v, -2.0);
        assert_eq!(sys.d()[(0, 0)], -2.0);
        let none = worst_of(Vec::<f64>::new(), |&g| Ok::<_, String>((g, gain(g)))).unwrap();
        assert!(none.is_none());
        let e = worst_of([1.0, 2.0], |&g| {
            if g > 1.5 {
                Err(format!("bad {g}"))
            } else {
                Ok((g, gain(g)))
            }
        });
        assert_eq!(e.unwrap_err(), "bad 2");
    }
}
