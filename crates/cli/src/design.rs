//! `lpvev design SPEC -o design.json`: reads and validates the spec, runs
//! its recipe ([`crate::recipe::RecipeSpec::recipe`], which builds the
//! model, solves the LMIs and checks the certificate), and writes the
//! design file.
//!
//! A recipe error or a failing certificate is exit code 1 and no file.
//! The file written is sealed with its SHA-256 digest
//! ([`crate::integrity::sealed_text`]).
//!
//! `--json` reports `sdp`: the number of SDPs the design solved and the
//! time spent inside the solver (`lpvev_lmi::record::tally`), the rest of
//! `seconds` being modelling, certificates and the tightness sweeps.
//! `--dump-sdp DIR` writes those SDPs as the solver received them
//! (`NNNN.dat-s`, SDPA sparse format) with `solves.json` (per file: the
//! solver's wall time, status, cᵀx, iterations), an lpvev output folder.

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
pub fn run(
    spec_path: &Path,
    out: &Path,
    dump_sdp: Option<&Path>,
    json: bool,
    quiet: bool,
) -> Result<ExitCode, CliError> {
    let guard = Guard::new(out, &[spec_path])?;
    guard.check_file(FileKind::Design)?;
    let dump = match dump_sdp {
        Some(dir) => {
            let g = Guard::new(dir, &[spec_path])?;
            g.distinct_from(&guard)?;
            g.check_folder()?;
            Some(g)
        }
        None => None,
    };
    let spec: DesignSpec = read_toml(spec_path)?;
    check_spec(&spec, spec_path)?;
    let progress = crate::progress::spinner(quiet, "designing (LMIs + certificate)");
    if dump.is_some() {
        lpvev_lmi::record::start_recording();
    }
    let start = std::time::Instant::now();
    let (solves0, solver0) = lpvev_lmi::record::tally();
    let designed = spec.recipe.recipe().design(&spec);
    let (solves1, solver1) = lpvev_lmi::record::tally();
    let seconds = start.elapsed().as_secs_f64();
    let recorded = lpvev_lmi::record::take_recording();
    let (any, text) = sealed(designed?)?;
    let (mut summary, line, rate) = summary(&any);
    if let Some(p) = &rate {
        summary["fastest_pole_1ps"] = p.fastest_pole_1ps.into();
        summary["max_sample_period_s"] = p.max_sample_period_s.into();
    }
    summary["seconds"] = seconds.into();
    summary["sdp"] = serde_json::json!({
        "solves": solves1 - solves0,
        "solver_seconds": solver1.saturating_sub(solver0).as_secs_f64(),
    });
    progress.finish_and_clear();
    if let Some(g) = &dump {
        g.write_folder("design --dump-sdp", &dump_files(&recorded))?;
    }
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

/// The checks of a read spec before its design (errors name `path`).
pub fn check_spec(spec: &DesignSpec, path: &Path) -> Result<(), CliError> {
    spec.validate().map_err(in_file(path))?;
    bicycle_table_fits(spec).map_err(in_file(path))
}

/// The design with its digest, and the text of the design file.
pub fn sealed(mut any: AnyDesign) -> Result<(AnyDesign, String), CliError> {
    let text = match &mut any {
        AnyDesign::Bicycle(f) => crate::integrity::sealed_text(&mut **f)?,
        AnyDesign::Detailed(f) => crate::integrity::sealed_text(&mut **f)?,
    };
    Ok((any, text))
}

/// The files of `--dump-sdp`: one SDPA file per solve and the index.
fn dump_files(recorded: &[lpvev_lmi::record::Solve]) -> Vec<(String, Vec<u8>)> {
    let mut files = Vec::with_capacity(recorded.len() + 1);
    let mut index = Vec::with_capacity(recorded.len());
    for (k, s) in recorded.iter().enumerate() {
        let name = format!("{:04}.dat-s", k + 1);
        files.push((
            name.clone(),
            lpvev_sdp::sdpa::write_sdpa(&s.problem).into_bytes(),
        ));
        index.push(serde_json::json!({
            "file": name,
            "solver_seconds": s.seconds,
            "status": s.status.as_str(),
            "primal_objective": finite_or_null(s.primal_objective),
            "iterations": s.iterations,
            "variables": s.problem.num_vars(),
        }));
    }
    let text = serde_json::to_string_pretty(&Value::Array(index)).unwrap_or_default();
    files.push(("solves.json".to_string(), text.into_bytes()));
    files
}

fn finite_or_null(x: f64) -> Value {
    if x.is_finite() {
        x.into()
    } else {
        Value::Null
    }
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
pub fn summary(any: &AnyDesign) -> (Value, String, Option<PoleRate>) {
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
