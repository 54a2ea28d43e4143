//! `lpvev identify LOG.csv --map MAP.toml --vehicle KNOWN.toml -o OUT/
//! [--validate LOG2.csv]`: identifies the cornering stiffnesses (and
//! `I_z` when not known, optionally a tyre relaxation length and sensor
//! offsets) of the single-track model (3.2) on a recorded log, by the
//! output-error method of `lpvev_apps::ch3::output_error`
//! (docs/theory/ch3.md#output-error).  The outputs fitted are the yaw
//! rate, the lateral acceleration when the map names it, and with
//! `--fit-sideslip` the map's `[reference] sideslip` column (a navigation
//! system's sideslip, the book's Step 2; an error, exit 2, when the map has
//! none).  Whenever the map names that column, the identified model's
//! sideslip is compared with it on both logs, fitted or not.
//!
//! Writes `OUT/vehicle.toml` (the `[vehicle]` table `m, iz, lf, lr, cf,
//! cr` in SI, usable as it is in a design spec), `OUT/identification.json`
//! (values, 95 % intervals, fit metrics, the validation-log prediction
//! error, `fitted_outputs`) and `OUT/identification.svg`/`.png` (and
//! `validation.*`): measured against predicted yaw rate, lateral
//! acceleration and sideslip.  A log
//! that cannot be identified (too little excitation, too slow, a missing
//! column, a non-numeric value) is an error naming the file and the cause;
//! exit 2 and nothing written.

mod fit;
mod outputs;
mod plots;
pub mod read;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::error::CliError;
use crate::output_dir::Guard;

/// A sensor offset to identify.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum OffsetKind {
    /// A constant yaw-rate offset (gyro bias).
    YawRate,
    /// A constant lateral-acceleration offset.
    LateralAcceleration,
    /// A constant road-wheel-angle offset.
    Steering,
}

/// The options of `lpvev identify`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// The log to identify on (CSV).
    pub log: PathBuf,
    /// The column map (time, yaw rate, speed, steering, optional lateral acceleration).
    #[arg(long)]
    pub map: PathBuf,
    /// What is known of the vehicle: a `[vehicle]` table with m, lf, lr and optionally iz.
    #[arg(long)]
    pub vehicle: PathBuf,
    /// The output folder (an lpvev output folder is replaced as a whole; any other non-empty folder is refused).
    #[arg(short, long)]
    pub out: PathBuf,
    /// A second log (same column map) the identified model is validated on.
    #[arg(long)]
    pub validate: Option<PathBuf>,
    /// Tyre relaxation length: `fit` (a parameter) or a known length
    /// (`0.3`, `"30 cm"`); default none, the book's model (3.2).
    #[arg(long, value_name = "fit|LENGTH")]
    pub relaxation_length: Option<String>,
    /// A sensor offset to identify as a parameter (repeat for several).
    #[arg(long = "offset", value_enum, value_name = "SIGNAL")]
    pub offsets: Vec<OffsetKind>,
    /// Rows slower than this are not used (`3`, `"10 km/h"`).
    #[arg(long, value_name = "SPEED", default_value = "3 m/s")]
    pub min_speed: String,
    /// Fit the map's `[reference] sideslip` column (a navigation system's
    /// sideslip) as a further output with its own noise weight, as the
    /// book's Step 2; without it that column is only compared with the
    /// model's sideslip.
    #[arg(long)]
    pub fit_sideslip: bool,
    /// With `--fit-sideslip`: the sideslip's noise standard deviation
    /// behind its weight, fixed (the navigation system's stated accuracy,
    /// `0.0017`, `"0.1 deg"`); default: estimated from the data like the
    /// other outputs (a nearly noise-free sideslip then dominates the fit).
    #[arg(long, value_name = "ANGLE")]
    pub sideslip_noise: Option<String>,
    /// Print the estimates as one JSON object.
    #[arg(long)]
    pub json: bool,
}

fn name(p: &Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// Runs the subcommand.
pub fn run(args: &Args, quiet: bool) -> Result<ExitCode, CliError> {
    let mut inputs: Vec<&Path> = vec![&args.log, &args.map, &args.vehicle];
    if let Some(v) = &args.validate {
        inputs.push(v);
    }
    let guard = Guard::new(&args.out, &inputs)?;
    guard.check_folder()?;
    let known = read::known(&args.vehicle)?;
    let cols = read::map(&args.map, args.fit_sideslip)?;
    let (rec, roll) = read::log(&args.log, &cols)?;
    let val = match &args.validate {
        Some(p) => Some((p.as_path(), read::log(p, &cols)?.0)),
        None => None,
    };
    let set = fit::settings(args, rec.ay.is_some())?;
    let progress = crate::progress::spinner(quiet, "identifying");
    let (id, pred) = fit::run(
        &args.log,
        &rec,
        &known,
        &set,
        args.fit_sideslip,
        val.as_ref().map(|(p, r)| (*p, r)),
    )?;
    let echo = outputs::Echo {
        log: args.log.display().to_string(),
        validate: args.validate.as_ref().map(|p| p.display().to_string()),
        known: &known,
        settings: &set,
        t: &rec.t,
        t_val: val.as_ref().map(|(_, r)| r.t.as_slice()),
        roll: roll.as_ref(),
    };
    let summary = outputs::identification_json(&echo, &id, pred.as_ref());
    let mut files: Vec<(String, Vec<u8>)> = vec![
        (
            "vehicle.toml".into(),
            outputs::vehicle_toml(&name(&args.log), &id).into_bytes(),
        ),
        (
            "identification.json".into(),
            serde_json::to_vec_pretty(&summary)?,
        ),
    ];
    let fig = plots::figure(
        "identification",
        &name(&args.log),
        &id.prediction,
        Some(id.beta_noise_std.is_some()),
    );
    files.extend(crate::simulate::figure_files("identification", &fig)?);
    if let (Some(p), Some((path, _))) = (&pred, &val) {
        let fig = plots::figure("validation", &name(path), p, None);
        files.extend(crate::simulate::figure_files("validation", &fig)?);
    }
    guard.write_folder("identify", &files)?;
    progress.finish_and_clear();
    if args.json {
        println!("{summary}");
    } else if !quiet {
        for e in &id.estimates {
            println!(
                "{} = {:.6e} {} (95 %: [{:.6e}, {:.6e}])",
                e.name, e.value, e.unit, e.ci95.0, e.ci95.1
            );
        }
        let p = &id.prediction;
        let fitted = if id.beta_noise_std.is_some() {
            "fitted"
        } else {
            "not fitted"
        };
        println!(
            "fit on the log: yaw rate {:.4}{}{}",
            p.r_fit,
            p.ay_fit
                .map(|f| format!(", a_y {f:.4}"))
                .unwrap_or_default(),
            p.beta_fit
                .map(|f| format!(", sideslip {f:.4} ({fitted})"))
                .unwrap_or_default()
        );
        if let Some(v) = &pred {
            println!(
                "validation: yaw rate RMS error {:.4e} rad/s (fit {:.4}){}{}",
                v.r_rms,
                v.r_fit,
                v.ay_rms
                    .map(|r| format!(", a_y RMS error {r:.4e} m/s²"))
                    .unwrap_or_default(),
                v.beta_rms
                    .zip(v.beta_fit)
                    .map(|(r, f)| format!(", sideslip RMS error {r:.4e} rad (fit {f:.4})"))
                    .unwrap_or_default()
            );
        }
        if let Some(r) = &roll {
            println!(
                "roll gradient {:.6e} rad per m/s² of the reading (from the {}; [recipe] roll_gradient){}",
                r.gradient,
                r.source.replace('_', " "),
                r.rate_offset
                    .map(|c| format!(", roll-rate gyro offset {c:.3e} rad/s"))
                    .unwrap_or_default()
            );
        }
        println!("written to {}", args.out.display());
    }
    Ok(ExitCode::SUCCESS)
}
