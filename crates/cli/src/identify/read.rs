//! Reading the inputs of `lpvev identify`: the known-vehicle file
//! (`[vehicle]` with `m`, `lf`, `lr` and optionally `iz`), the column map
//! and the log, converted to SI; the lateral acceleration corrected for
//! the gravity of a rolled body (docs/theory/ch3.md#output-error); the
//! map's `[reference] sideslip` column (a navigation system's sideslip),
//! when it names one, read into [`Record::beta`].

use std::path::Path;

use lpvev_apps::ch3::output_error::{Known, Record};
use serde::{Deserialize, Serialize};

use crate::csv_log::{check_time, line_of_row, read_columns};
use crate::error::CliError;
use crate::lateral_acceleration::{remove_roll_gravity, roll_angle};
use crate::recipe::log_replay::MAX_GAP;
use crate::spec::columns::{ColumnMap, Columns, Roll};
use crate::spec::quantity::{positive, Dim, Quantity};
use crate::spec::{in_file, read_text, read_toml, SpecError};

/// The known-vehicle file.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct KnownFile {
    /// What the user knows of the vehicle.
    pub vehicle: KnownVehicle,
}

/// `[vehicle]` of the known-vehicle file (numbers in SI or with a unit).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct KnownVehicle {
    /// Mass `m` `[kg]`.
    pub m: Quantity,
    /// CG to front axle `l_f` `[m]`.
    pub lf: Quantity,
    /// CG to rear axle `l_r` `[m]`.
    pub lr: Quantity,
    /// Yaw inertia `I_z` [kg·m²]; identified when absent.
    pub iz: Option<Quantity>,
}

impl KnownFile {
    /// The known constants (positive, SI).
    pub fn resolve(&self) -> Result<Known, SpecError> {
        let v = &self.vehicle;
        Ok(Known {
            m: positive(&v.m, "vehicle.m", Dim::Mass)?,
            lf: positive(&v.lf, "vehicle.lf", Dim::Length)?,
            lr: positive(&v.lr, "vehicle.lr", Dim::Length)?,
            iz: v
                .iz
                .as_ref()
                .map(|q| positive(q, "vehicle.iz", Dim::Inertia))
                .transpose()?,
        })
    }
}

/// Reads and resolves the known-vehicle file.
pub fn known(path: &Path) -> Result<Known, CliError> {
    let f: KnownFile = read_toml(path)?;
    f.resolve().map_err(in_file(path))
}

/// Reads and resolves the column map; the steering column is required,
/// and the `[reference] sideslip` column with `fit_sideslip`
/// (`--fit-sideslip`).
pub fn map(path: &Path, fit_sideslip: bool) -> Result<Columns, CliError> {
    let spec: ColumnMap = read_toml(path)?;
    let cols = spec.resolve().map_err(in_file(path))?;
    if cols.steering.is_none() {
        return Err(CliError::Spec {
            path: path.to_path_buf(),
            source: SpecError::field(
                "steering",
                "(missing)",
                "identification needs the steering angle: add a [steering] table naming its column",
            ),
        });
    }
    if fit_sideslip && cols.ref_sideslip.is_none() {
        return Err(CliError::Spec {
            path: path.to_path_buf(),
            source: SpecError::field(
                "reference.sideslip",
                "(missing)",
                "--fit-sideslip fits the measured sideslip: name its column in the [reference] table, \
                 e.g. sideslip = { column = \"beta_rad\", unit = \"rad\" }",
            ),
        });
    }
    Ok(cols)
}

/// The roll of a log with a roll column, as the online roll-gravity
/// correction takes it (docs/theory/kinematic_blend.md#roll-online).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RollReport {
    /// The map's roll column: `"roll_rate"` or `"roll_angle"`.
    pub source: &'static str,
    /// The roll gradient `K` [rad per m/s² of the accelerometer's reading]:
    /// the least squares `∫p = K a_m + c t + d` of a roll rate
    /// (`lpvev_apps::ch3::output_error::kinematic::roll_fit`), or
    /// `φ = K a_m + d` of a roll angle.
    pub gradient: f64,
    /// The roll-rate gyro's offset `c` [rad/s] (a roll rate only).
    pub rate_offset: Option<f64>,
}

/// `φ = K a_m + d` by least squares (`None` without cornering).
fn angle_gradient(phi: &[f64], ay: &[f64]) -> Option<f64> {
    let n = phi.len().min(ay.len()) as f64;
    let (ma, mp) = (ay.iter().sum::<f64>() / n, phi.iter().sum::<f64>() / n);
    let saa: f64 = ay.iter().map(|a| (a - ma).powi(2)).sum();
    let sap: f64 = ay.iter().zip(phi).map(|(a, p)| (a - ma) * (p - mp)).sum();
    let k = sap / saa;
    (saa > 0.0 && k.is_finite()).then_some(k)
}

/// The roll report of a log's reading `ay` and roll column `values` at
/// the times `t` (`None` when the fit has no cornering to work with).
fn roll_report(roll: &Roll, t: &[f64], values: &[f64], ay: &[f64]) -> Option<RollReport> {
    match roll {
        Roll::Rate(_) => {
            lpvev_apps::ch3::output_error::kinematic::roll_fit(t, values, ay).map(|f| RollReport {
                source: "roll_rate",
                gradient: f.gradient,
                rate_offset: Some(f.rate_offset),
            })
        }
        Roll::Angle(_) => angle_gradient(values, ay).map(|gradient| RollReport {
            source: "roll_angle",
            gradient,
            rate_offset: None,
        }),
    }
}

/// Reads the log at `path` with the map `cols` (errors name the log, the
/// column, the row and the line), with its roll report when the map has a
/// roll column and a lateral acceleration; the record's `beta` is the
/// `[reference] sideslip` column when the map names one.
pub fn log(path: &Path, cols: &Columns) -> Result<(Record, Option<RollReport>), CliError> {
    let text = read_text(path)?;
    parse_log(path, &text, cols)
}

/// [`log`] on the text of the file.
pub fn parse_log(
    path: &Path,
    text: &str,
    cols: &Columns,
) -> Result<(Record, Option<RollReport>), CliError> {
    let input = |message: String| CliError::Input {
        path: path.to_path_buf(),
        message,
    };
    let Some(steer) = &cols.steering else {
        return Err(CliError::Usage(
            "the column map has no [steering] table".into(),
        ));
    };
    let mut wanted = vec![
        (cols.time.name.as_str(), "time", cols.time.factor),
        (cols.speed.name.as_str(), "speed", cols.speed.factor),
        (
            cols.yaw_rate.name.as_str(),
            "yaw_rate",
            cols.yaw_rate.factor,
        ),
        (steer.name.as_str(), "steering", steer.factor),
    ];
    if let Some(c) = &cols.lateral_acceleration {
        wanted.push((c.name.as_str(), "lateral_acceleration", c.factor));
    }
    match &cols.roll {
        Some(Roll::Angle(c)) => wanted.push((c.name.as_str(), "roll_angle", c.factor)),
        Some(Roll::Rate(c)) => wanted.push((c.name.as_str(), "roll_rate", c.factor)),
        None => {}
    }
    if let Some(c) = &cols.ref_sideslip {
        wanted.push((c.name.as_str(), "reference.sideslip", c.factor));
    }
    let mut v = read_columns(text, &wanted).map_err(|e| input(e.to_string()))?;
    check_time(&v[0], |row| line_of_row(text, row)).map_err(|e| input(e.to_string()))?;
    for i in 0..v[0].len() - 1 {
        let dt = v[0][i + 1] - v[0][i];
        if dt > MAX_GAP {
            return Err(input(format!(
                "row {} (line {}): gap of {dt} s to the next row exceeds {MAX_GAP} s",
                i + 1,
                line_of_row(text, i + 1)
            )));
        }
    }
    let beta = cols.ref_sideslip.as_ref().and_then(|_| v.pop());
    let roll_values = cols.roll.as_ref().and_then(|_| v.pop());
    let mut ay = cols.lateral_acceleration.as_ref().and_then(|_| v.pop());
    let (roll, report) = match (&cols.roll, roll_values, &ay) {
        (Some(r), Some(x), Some(a)) => {
            let report = roll_report(r, &v[0], &x, a);
            (Some(roll_angle(r, &v[0], x, a)), report)
        }
        _ => (None, None),
    };
    if let (Some(a), Some(phi)) = (ay.as_mut(), &roll) {
        remove_roll_gravity(a, phi);
    }
    let mut it = v.into_iter();
    let mut next = || it.next().unwrap_or_default();
    Ok((
        Record {
            t: next(),
            vx: next(),
            r: next(),
            delta: next(),
            ay,
            beta,
        },
        report,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rolled_accelerometer_is_corrected_by_the_gravity_it_senses() {
        let map: ColumnMap = toml::from_str(
            "[time]\ncolumn = \"t\"\n[yaw_rate]\ncolumn = \"r\"\n[speed]\ncolumn = \"v\"\n\
             [steering]\ncolumn = \"d\"\n[lateral_acceleration]\ncolumn = \"ay\"\nunit = \"g\"\n\
             [roll_angle]\ncolumn = \"phi\"\nunit = \"deg\"\n",
        )
        .unwrap();
        let cols = map.resolve().unwrap();
        // a_y = 2 m/s², φ = 3°: the sensor reads a_y + g sin φ (in g).
        let g = crate::lateral_acceleration::G;
        let reading = (2.0 + g * 3f64.to_radians().sin()) / g;
        let text = format!("t,r,v,d,ay,phi\n0,0,5,0,{reading},3\n0.01,0,5,0,{reading},3\n");
        let (rec, roll) = parse_log(Path::new("log.csv"), &text, &cols).unwrap();
        // A constant reading: no cornering to fit a roll gradient to.
        assert_eq!(roll, None);
        for a in rec.ay.unwrap() {
            assert!((a - 2.0).abs() < 1e-12, "{a}");
        }
    }

    #[test]
    fn the_reference_sideslip_is_read_in_si_and_bad_values_are_named() {
        let map: ColumnMap = toml::from_str(
            "[time]\ncolumn = \"t\"\n[yaw_rate]\ncolumn = \"r\"\n[speed]\ncolumn = \"v\"\n\
             [steering]\ncolumn = \"d\"\n[reference]\nsideslip = { column = \"nav_beta\", unit = \"deg\" }\n",
        )
        .unwrap();
        let cols = map.resolve().unwrap();
        let text = "t,r,v,d,nav_beta\n0,0,5,0,2\n0.01,0,5,0,-1.5\n";
        let (rec, _) = parse_log(Path::new("log.csv"), text, &cols).unwrap();
        let beta = rec.beta.unwrap();
        assert_eq!(beta.len(), 2);
        assert!((beta[0] - 2f64.to_radians()).abs() < 1e-15, "{beta:?}");
        assert!((beta[1] + 1.5f64.to_radians()).abs() < 1e-15, "{beta:?}");
        let bad = "t,r,v,d,nav_beta\n0,0,5,0,2\n0.01,0,5,0,n/a\n";
        let e = parse_log(Path::new("log.csv"), bad, &cols)
            .unwrap_err()
            .to_string();
        for piece in ["log.csv", "row 2", "line 3", "nav_beta", "n/a"] {
            assert!(e.contains(piece), "`{piece}` not in {e}");
        }
        let missing = "t,r,v,d\n0,0,5,0\n";
        let e = parse_log(Path::new("log.csv"), missing, &cols)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("nav_beta") && e.contains("reference.sideslip"),
            "{e}"
        );
    }
}
