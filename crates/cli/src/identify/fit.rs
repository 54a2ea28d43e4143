//! The command-line options of `lpvev identify` turned into the
//! identification settings, and the identification and validation runs
//! (`lpvev_apps::ch3::output_error`); a log that cannot be identified is
//! an error of that log (exit 2).  A measured sideslip is an output of the
//! fit only with `--fit-sideslip`; otherwise the identified model's
//! sideslip is compared with it on the identification log as a check.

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
    let sideslip_noise = match args.sideslip_noise.as_deref() {
        None => None,
        Some(_) if !args.fit_sideslip => {
            return Err(CliError::Usage(
                "--sideslip-noise: the sideslip's weight needs --fit-sideslip (the sideslip is not fitted without it)"
                    .into(),
            ))
        }
        Some(text) => Some(quantity("sideslip-noise", text, Dim::Angle)?),
    };
    Ok(Settings {
        relaxation,
        offsets,
        v_min: quantity("min-speed", &args.min_speed, Dim::Speed)?,
        sideslip_noise,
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

/// Identifies on `rec` (read from `log`) and predicts the validation log
/// (with its sideslip when that record has one).  The sideslip of `rec`,
/// if any, is an output of the fit with `fit_sideslip`; without, the fit
/// ignores it and the prediction of the identification log compares the
/// model's sideslip with it (the initial states fitted on the other
/// outputs, the sideslip weighing 1/rad², nothing against theirs).
pub fn run(
    log: &Path,
    rec: &Record,
    known: &Known,
    set: &Settings,
    fit_sideslip: bool,
    validation: Option<(&Path, &Record)>,
) -> Result<(Identification, Option<Prediction>), CliError> {
    let check = !fit_sideslip && rec.beta.is_some();
    let mut id = if check {
        let without = Record {
            beta: None,
            ..rec.clone()
        };
        identify(&without, known, set)
    } else {
        identify(rec, known, set)
    }
    .map_err(of_log(log))?;
    if check {
        let p = predict(&id, rec, set).map_err(of_log(log))?;
        let q = &mut id.prediction;
        (q.beta_meas, q.beta_pred) = (p.beta_meas, p.beta_pred);
        (q.beta_rms, q.beta_fit) = (p.beta_rms, p.beta_fit);
    }
    let val = match validation {
        Some((path, r)) => Some(predict(&id, r, set).map_err(of_log(path))?),
        None => None,
    };
    Ok((id, val))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        /// Any finite log with increasing time, its sideslip fitted or
        /// not: an estimate or an error, never a panic; an estimate has
        /// the sideslip's prediction error.
        #[test]
        fn wild_logs_give_an_estimate_or_an_error(
            steps in proptest::collection::vec(
                (1e-3f64..0.6, -5f64..40.0, -1f64..1.0, -1e3f64..1e3, -1e3f64..1e3), 2..80),
            iz in proptest::option::of(1f64..1e4),
            fit_sideslip: bool,
        ) {
            let mut rec = Record { ay: Some(Vec::new()), beta: Some(Vec::new()), ..Record::default() };
            let mut t = 0.0;
            for (i, (dt, v, d, r, a)) in steps.iter().enumerate() {
                rec.t.push(t);
                rec.vx.push(*v);
                rec.delta.push(*d);
                rec.r.push(*r);
                if let Some(ay) = rec.ay.as_mut() { ay.push(*a) }
                if let Some(b) = rec.beta.as_mut() { b.push(0.1 * (d + a * 1e-3) * (i % 3) as f64) }
                t += dt;
            }
            let known = Known { m: 880.0, lf: 1.1, lr: 0.8, iz };
            let set = Settings {
                relaxation: Relaxation::Fit,
                offsets: Offsets { yaw_rate: true, lateral_acceleration: true, steering: true },
                ..Settings::default()
            };
            if let Ok((id, val)) = run(Path::new("log.csv"), &rec, &known, &set, fit_sideslip, Some((Path::new("v.csv"), &rec))) {
                prop_assert!(id.physical.cf.is_finite() && id.physical.cr.is_finite());
                prop_assert_eq!(id.beta_noise_std.is_some(), fit_sideslip);
                prop_assert!(id.prediction.beta_rms.is_some());
                prop_assert!(val.is_some_and(|v| v.beta_rms.is_some()));
            }
        }
    }
}
