//! The chapter-7 experiment as named steps: design and verify the higher
//! level, verify the allocation and the lower level, simulate the
//! scenarios and the sensitivity amplitudes, then tabulate and plot.

mod allocation;
mod checks;
mod design;
mod figures;
mod files;
mod runs;
mod sensitivity;
mod tabulate;
mod tightness;
mod wheel_level;

use lpvev_rt::allocation::Allocator;
use lpvev_vehicle::presets;

use super::controller::LowerLevel;
use super::model::DesignData;
use crate::{AppError, ChapterOutput, RunOptions};

/// Colour of the controlled car's traces.
const CTL: usize = 0;
/// Colour of the uncontrolled car's traces.
const UNC: usize = 1;
/// Colour of the references.
const REF: usize = 2;
/// The boundary layer of A7-20 (docs/theory/ch7.md#a7-20) \[N\].
const SPEC_PHI: f64 = 100.0;

/// Runs the chapter (see [`super::run`]).
pub(super) fn run(opts: &RunOptions) -> Result<ChapterOutput, AppError> {
    let mut out = ChapterOutput::new(
        "ch7",
        "LPV lateral control of a four-wheel-independently-actuated EV with input constraint and control allocation",
    );
    let data = DesignData::default();
    let ds = design::design(&mut out, &data, opts.quick)?;
    let al = allocation::allocation(&mut out, &data, opts.quick)?;
    let p_veh = presets::fwia_ch7().with_mass_scaled(1.2);
    let lower = LowerLevel::default();
    let wl = wheel_level::wheel_level(&mut out, &data, &p_veh, &lower)?;
    let closed = runs::Closed {
        data: &data,
        p_veh: &p_veh,
        gains: &ds.gains,
        lower,
    };
    let mut sc = runs::scenarios(&mut out, closed)?;
    checks::check(&mut out, &sc);
    let sens = sensitivity::sensitivity(&mut out, closed)?;
    sc.summary_scen.insert("sensitivity".into(), sens);
    let mut summary = tabulate::summary(&data, &ds, &al, &wl);
    if let Some(obj) = summary.as_object_mut() {
        obj.extend(sc.summary_scen);
    }
    out.summary = summary;
    figures::wheel_figure(&mut out, &wl.hold, &wl.viol)?;
    let _ = Allocator::new(al.ap).map_err(|e| AppError::Other(e.to_string()))?;
    out.markdown = tabulate::markdown(
        ds.g1_star,
        &ds.des,
        &sc.scen_metrics,
        &sc.variant_metrics,
        &lower,
    ) + &tightness::markdown(&ds.tight)
        + &out.markdown;
    Ok(out)
}

fn eta_text(lower: &LowerLevel) -> String {
    lower
        .force_bounds
        .map_or_else(|| "none".to_string(), |e| format!("{e}"))
}

/// `"2.610 s"`, or `"never"` for an event that did not happen.
fn seconds_or_never(t: Option<f64>) -> String {
    t.map_or_else(|| "never".to_owned(), |t| format!("{t:.3} s"))
}
