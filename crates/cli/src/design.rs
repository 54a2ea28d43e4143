//! `lpvev design SPEC -o design.json`: reads and validates the spec, runs
//! its recipe ([`crate::recipe::RecipeSpec::recipe`], which builds the
//! model, solves the LMIs and checks the certificate), and writes the
//! design file.
//!
//! A recipe error or a failing certificate is exit code 1 and no file.
//! The file written is sealed with its SHA-256 digest
//! ([`crate::integrity::sealed_text`]).

use std::path::Path;
use std::process::ExitCode;

use serde_json::Value;

use crate::error::CliError;
use crate::output_dir::{FileKind, Guard};
use crate::recipe::design_file::{AnyDesign, CertificateJson};
use crate::recipe::sample_rate::PoleRate;
use crate::recipe::DesignSpec;
use crate::spec::{in_file, read_toml};

/// Runs the subcommand.
pub fn run(spec_path: &Path, out: &Path, json: bool, quiet: bool) -> Result<ExitCode, CliError> {
    let guard = Guard::new(out, &[spec_path])?;
    guard.check_file(FileKind::Design)?;
    let spec: DesignSpec = read_toml(spec_path)?;
    spec.validate().map_err(in_file(spec_path))?;
    bicycle_table_fits(&spec).map_err(in_file(spec_path))?;
    let progress = crate::progress::spinner(quiet, "designing (LMIs + certificate)");
    let mut any = spec.recipe.recipe().design(&spec)?;
    let text = match &mut any {
        AnyDesign::Bicycle(f) => crate::integrity::sealed_text(&mut **f)?,
        AnyDesign::Detailed(f) => crate::integrity::sealed_text(&mut **f)?,
    };
    let (mut summary, line, rate) = summary(&any);
    if let Some(p) = &rate {
        summary["fastest_pole_1ps"] = p.fastest_pole_1ps.into();
        summary["max_sample_period_s"] = p.max_sample_period_s.into();
    }
    progress.finish_and_clear();
    guard.write_file(FileKind::Design, text.as_bytes())?;
    if json {
        summary["design"] = out.display().to_string().into();
        println!("{summary}");
    } else if !quiet {
        println!("{line} — certified; written to {}", out.display());
        if let Some(p) = &rate {
            println!("{}", crate::recipe::sample_rate::design_line(p));
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// A `[vehicle]` bicycle table (no preset, only `m, iz, lf, lr, cf, cr`)
/// is the whole design model of the recipes of the bicycle layout; the
/// others design on more of the vehicle and need a preset.
pub fn bicycle_table_fits(spec: &DesignSpec) -> Result<(), crate::spec::SpecError> {
    let recipe = spec.recipe.recipe();
    if spec.vehicle.is_bicycle_table() && recipe.layout() != crate::recipe::Layout::Bicycle {
        return Err(crate::spec::SpecError::field(
            "vehicle.preset",
            "(missing)",
            format!(
                "recipe {} designs on more of the vehicle than the bicycle parameters m, iz, lf, lr, cf, cr: \
                 add preset = \"…\" (the table's values then override it)",
                recipe.name()
            ),
        ));
    }
    Ok(())
}

/// The `--json` fields, the text line before "— certified" and the pole
/// rate of a design.
fn summary(any: &AnyDesign) -> (Value, String, Option<PoleRate>) {
    match any {
        AnyDesign::Detailed(f) => {
            let c = &f.certificate;
            let mut json = serde_json::json!({
                "recipe": f.recipe,
                "gamma": f.gamma,
                "beta": f.beta,
                "lmi_margin": c.lmi_margin,
                "certified": c.holds,
            });
            add_tightness(&mut json, c);
            (
                json,
                format!(
                    "{}: γ* = {:.6}{}, LMI margin {:.3e}, {}{}",
                    f.theorem,
                    f.gamma,
                    f.beta.map(|b| format!(", β* = {b:.6}")).unwrap_or_default(),
                    c.lmi_margin,
                    c.grid_summary,
                    tightness_text(c)
                ),
                c.sample_rate,
            )
        }
        AnyDesign::Bicycle(f) => {
            let c = &f.certificate;
            let what = if c.band_radps.is_some() {
                "band peak"
            } else {
                "H∞"
            };
            let mut json = serde_json::json!({
                "recipe": f.recipe,
                "gamma": f.gamma,
                "lmi_margin": c.lmi_margin,
                "grid_worst_hinf": c.grid_worst_hinf,
                "certified": c.holds,
            });
            add_tightness(&mut json, c);
            (
                json,
                format!(
                    "{}: γ* = {:.6}, LMI margin {:.3e}, worst frozen {what} {:.6} on {} loops{}",
                    f.theorem,
                    f.gamma,
                    c.lmi_margin,
                    c.grid_worst_hinf.unwrap_or(f64::NAN),
                    c.grid_points,
                    tightness_text(c)
                ),
                c.sample_rate,
            )
        }
    }
}

/// `gamma_over_true_peak` and `tightness` in the `--json` fields, when the
/// design measured them (docs/theory/tightness.md#rule).
fn add_tightness(json: &mut Value, c: &CertificateJson) {
    if let Some(t) = &c.tightness {
        json["gamma_over_true_peak"] = t.ratio.into();
        json["tightness"] = serde_json::to_value(t).unwrap_or_default();
    }
}

/// The tightness in the text line (empty when not measured).
fn tightness_text(c: &CertificateJson) -> String {
    c.tightness.as_ref().map_or(String::new(), |t| {
        format!(
            ", γ* / true peak {:.4} (true peak {:.6})",
            t.ratio, t.true_peak
        )
    })
}

/// The design files of the two layouts, for the tests.
#[cfg(test)]
pub use crate::recipe::{bicycle_design as design, detailed_design as detailed};
