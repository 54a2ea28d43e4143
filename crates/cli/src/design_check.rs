//! The recipe data of a chapter 2, 4–7 design file, checked when the file
//! is read ([`crate::design_file::AnyDesign::read`]), so that a file with a
//! malformed gain or model entry is refused with an error naming the file
//! and the field before any command uses it (`crates/cli/SPECS.md`, "Bad
//! input").  The checks are the readers the online blocks and the export
//! use, run once up front.

use crate::design_file::BookDesignFile;
use crate::error::CliError;

/// `Err` with the message (naming the field) when the recipe data of `d`
/// cannot build the recipe's online block.
pub fn book(d: &BookDesignFile) -> Result<(), String> {
    let text = |e: CliError| match e {
        CliError::Usage(m) | CliError::Runtime(m) => m,
        other => other.to_string(),
    };
    match d.recipe.as_str() {
        "sliding_mode_observer" => crate::online_smo::smo_data(d).map(|_| ()),
        "fault_detector" => {
            crate::online_detector::actuator_of(d).map_err(text)?;
            crate::online_detector::detector_data(d).map(|_| ())
        }
        "output_feedback" => crate::simulate_output_feedback::controller_of(d)
            .map(|_| ())
            .map_err(text),
        "delayed_feedback" => crate::simulate_delayed::gain_of(d)
            .map(|_| ())
            .map_err(text),
        "input_constrained" => crate::simulate_constrained::gains_of(d)
            .map(|_| ())
            .map_err(text),
        _ => Ok(()),
    }
}
