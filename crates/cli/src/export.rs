//! `lpvev export design.json --c header.h | --rust module.rs | --fmu
//! block.fmu`: the vertex matrices, gains and scheduling constants of a
//! design for an embedded target, or its online block for a simulation
//! tool.
//!
//! * `--c`: a self-contained C99 header (`<math.h>` only, no allocation)
//!   with the constants and `static` functions `lpvev_weights` (η from the
//!   measured speed, out-of-range speeds clipped) and
//!   `lpvev_observer_step` (observer designs) or `lpvev_feedback_step`
//!   (state-feedback designs).  They perform the same floating-point
//!   operations in the same order as `lpvev-rt` (`weights`,
//!   `observer::Observer::step` with `Form::Euler`, `controller::Feedback::step`),
//!   so a C build without FMA contraction reproduces the Rust step.
//! * `--rust`: a module with the same constants as Rust arrays and
//!   constructors of the `lpvev-rt` blocks (`eta`, `observer` or `feedback`).
//! * `--fmu`: an FMI 2.0 co-simulation FMU of the online block, built from
//!   the `--c` header with the system `cc` ([`crate::fmu`]; `crates/cli/SPECS.md`,
//!   "FMU export").
//! * `--sample-period T` (observer designs): the observer step at the
//!   ECU's period instead of explicit Euler, the exact ZOH of every vertex
//!   observer blended online, certified for any weights by a common
//!   Lyapunov matrix and checked for accuracy; refused (exit 2) when that
//!   fails ([`crate::recipe::bicycle::period`], `crates/cli/SPECS.md`, "ECU sample
//!   period").  Without it the header states the design's largest stable
//!   Euler step and export warns when 1 ms is not.
//! * An observer of the yaw rate and the lateral acceleration (two
//!   outputs, `NY` = 2): the step takes both measurements and removes the
//!   known-input feedthrough `D(η)u` first (`LPVEV_D`, Rust `D` and
//!   `measurement`, the operations of `lpvev_rt::feedthrough`); the
//!   explicit-Euler form only, since its `Cⱼ` differ per vertex
//!   (docs/theory/ch1.md#measurements-export).
//! * An observer with the kinematic blend (`kinematic_blend` in its design
//!   file): the header adds `lpvev_blend_init`, `lpvev_blend_step` and
//!   `lpvev_blend_sideslip`, the module `blend` (the operations of
//!   `lpvev_rt::kinematic::KinematicBlend`, `crate::recipe::kinematic`);
//!   with a GNSS anchor (`kinematic_blend.gnss`) also `lpvev_gnss_init`,
//!   `lpvev_gnss_step`, `lpvev_gnss_fuse` and `lpvev_gnss_sideslip`, the
//!   module `gnss` (the operations of `lpvev_rt::gnss::GnssFusion`).
//!
//! A `fault_detector` design exports its vertex data, gains and scheduling
//! constants ([`crate::recipe::fault_detector::export`]), an `output_feedback` design its
//! controller matrices ([`crate::recipe::output_feedback::export`]), a
//! `delayed_feedback` design its gain, steering limit and step
//! `δ_f = sat(K x)` ([`crate::recipe::delayed_feedback::export`]), an `input_constrained`
//! design its vertex gains, weights and yaw-moment law
//! `M_z = sat(Σᵢ ηᵢ(ρ) Kᵢ ξ)` ([`crate::recipe::input_constrained::export`]), a
//! `sliding_mode_observer` design its vertex data, switching constants
//! and the whole observer step ([`crate::recipe::sliding_mode_observer::export`]).
//!
//! Numbers are written in the shortest form that reads back to the same
//! f64 (`{:?}` of Rust, which C's `strtod` parses exactly).

use std::path::Path;
use std::process::ExitCode;

use crate::error::CliError;
use crate::output_dir::{FileKind, Guard};
use crate::recipe::design_file::AnyDesign;
use crate::recipe::Exported;

/// The files `export` writes (at least one).
#[derive(Clone, Copy, Debug)]
pub struct Outputs<'a> {
    /// `--c`.
    pub c: Option<&'a Path>,
    /// `--rust`.
    pub rust: Option<&'a Path>,
    /// `--fmu`.
    pub fmu: Option<&'a Path>,
}

/// Runs the subcommand; `sample_period`: `--sample-period` as written
/// (see `crate::recipe::bicycle::period` and `crates/cli/SPECS.md`, "ECU sample
/// period").
pub fn run(
    design: &Path,
    outputs: Outputs,
    sample_period: Option<&str>,
    max_blend_error: Option<f64>,
    json: bool,
    quiet: bool,
) -> Result<ExitCode, CliError> {
    let Outputs { c, rust, fmu } = outputs;
    if c.is_none() && rust.is_none() && fmu.is_none() {
        return Err(CliError::Usage(
            "export needs --c FILE, --rust FILE and/or --fmu FILE".into(),
        ));
    }
    let guards = [c, rust, fmu].map(|p| p.map(|p| Guard::new(p, &[design])).transpose());
    let [gc, gr, gf] = guards;
    let (gc, gr, gf) = (gc?, gr?, gf?);
    let all: Vec<&Guard> = [&gc, &gr, &gf].into_iter().flatten().collect();
    for (i, a) in all.iter().enumerate() {
        for b in &all[i + 1..] {
            a.distinct_from(b)?;
        }
    }
    for g in [&gc, &gr].into_iter().flatten() {
        g.check_file(FileKind::Code)?;
    }
    if let Some(g) = &gf {
        g.check_file(FileKind::Fmu)?;
    }
    let period = sample_period
        .map(crate::recipe::bicycle::period::parse_sample_period)
        .transpose()?;
    let max_blend_error = match max_blend_error {
        Some(e) if !(e.is_finite() && e > 0.0) => {
            return Err(CliError::Usage(format!(
                "--max-blend-error {e}: must be finite and > 0"
            )))
        }
        Some(_) if period.is_none() => {
            return Err(CliError::Usage(
                "--max-blend-error applies only with --sample-period".into(),
            ))
        }
        Some(e) => e,
        None => crate::recipe::bicycle::period::DEFAULT_MAX_BLEND_ERROR,
    };
    let any = AnyDesign::read(design)?;
    let integrity = crate::integrity::check(design, &any)?;
    let Exported {
        header,
        module,
        step,
    } = any.recipe().export(&any, design, period, max_blend_error)?;
    // After the export data: a corrupted field is named first.
    crate::integrity::verify_for_export(design, &integrity)?;
    // Built before anything is written: a design without an FMU block, a
    // missing compiler or a failed build leave every output untouched.
    let fmu_bytes = gf
        .as_ref()
        .map(|g| crate::fmu::build(&any, design, &header, g.path()))
        .transpose()?;
    for w in &step.warnings {
        eprintln!("warning: {}: {w}", design.display());
    }
    let mut written = Vec::new();
    for (g, text) in [(gc, header), (gr, module)] {
        if let Some(g) = g {
            g.write_file(FileKind::Code, text.as_bytes())?;
            written.push(g.path().display().to_string());
        }
    }
    if let (Some(g), Some(bytes)) = (gf, fmu_bytes) {
        g.write_file(FileKind::Fmu, &bytes)?;
        written.push(g.path().display().to_string());
    }
    if json {
        println!(
            "{}",
            serde_json::json!({
                "written": written,
                "step": step.json,
                "warnings": step.warnings,
            })
        );
    } else if !quiet {
        println!("written {}", written.join(", "));
        println!("{}", step.summary);
    }
    Ok(ExitCode::SUCCESS)
}
