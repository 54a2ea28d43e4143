//! The command-line options of `lpvev identify` turned into the
//! identification settings, and the identification and validation runs
//! (`lpvev_apps::ch3::output_error`); a log that cannot be identified is
//! an error of that log (exit 2).

use std::path::Path;

use lpvev_apps::ch3::output_error::{
    identify, predict, IdentError, Identification, Known, Offsets, Prediction, Record, Relaxation,
    Settings,
};

use super::{Args, OffsetKind};
use crate::error::CliError;
use crate::spec::quantity::{positive, Dim, Quantity};

/// A command-line quantity: a bare number (SI) or `"<number> <unit>"`.
fn quantity(option: &str, text: &str, dim: Dim) -> Result<f64, CliError> {
    let q = match text.trim().parse::<f64>() {
        Ok(x) => Quantity::Si(x),
        Err(_) => Quantity::Text(text.to_string()),
    };
    positive(&q, option, dim).map_err(|e| CliError::Usage(format!("--{}", e)))
}

/// The settings of the options `args` for a log with (`has_ay`) or
/// without a lateral acceleration.
pub fn settings(args: &Args, has_ay: bool) -> Result<Settings, CliError> {
    let relaxation = match args.relaxation_length.as_deref() {
        None => Relaxation::None,
        Some("fit") => Relaxation::Fit,
        Some(text) => Relaxation::Known(quantity("relaxation-length", text, Dim::Length)?),
    };
    let has = |k: OffsetKind| args.offsets.contains(&k);
    let offsets = Offsets {
        yaw_rate: has(OffsetKind::YawRate),
        lateral_acceleration: has(OffsetKind::LateralAcceleration),
        steering: has(OffsetKind::Steering),
    };
    if offsets.lateral_acceleration && !has_ay {
        return Err(CliError::Usage(
            "--offset lateral-acceleration: the column map has no [lateral_acceleration] table"
                .into(),
        ));
    }
    Ok(Settings {
        relaxation,
        offsets,
        v_min: quantity("min-speed", &args.min_speed, Dim::Speed)?,
        ..Settings::default()
    })
}

/// A log that cannot be identified, as an error of the log.
fn of_log(path: &Path) -> impl FnOnce(IdentError) -> CliError + '_ {
    move |e| CliError::Input {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// Identifies on `rec` (read from `log`) and predicts the validation log.
pub fn run(
    log: &Path,
    rec: &Record,
    known: &Known,
    set: &Settings,
    validation: Option<(&Path, &Record)>,
) -> Result<(Identification, Option<Prediction>), CliError> {
    let id = identify(rec, known, set).map_err(of_log(log))?;
    let val = match validation {
        Some((path, r)) => Some(predict(&id, r, set).map_err(of_log(path))?),
        None => None,
    };
    Ok((id, val))
}
