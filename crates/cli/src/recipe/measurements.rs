//! The measured outputs of the three observer recipes (`observer`,
//! `sliding_mode_observer`, `finite_frequency_observer`): the
//! `measurements` and `noise_weights` keys of their `[recipe]` table, the
//! output names of their design files, and the sensed values the online
//! blocks take (docs/theory/ch1.md#measurements).
//!
//! | `[recipe]` key | meaning |
//! |---|---|
//! | `measurements` | the ordered outputs: `["yaw_rate"]` (default), `["yaw_rate", "lateral_acceleration"]`, … |
//! | `noise_weights` | one weight `wₖ ≥ 0` per measurement, in its unit (rad/s, m/s²): `yₖ = Cₖx + Dₖu + wₖvₖ` |
//!
//! The yaw rate comes first.
//!
//! A design file names its outputs in `outputs` ([`output_name`]):
//! `r_meas_radps` for the yaw rate, `ay_meas_mps2` for the lateral
//! acceleration, in the order of the rows of `C`.

use lpvev_lpv::model::{MeasuredOutput, Measurement, MeasurementSet};

use crate::spec::SpecError;

/// The most outputs an online block of this version runs.
pub const MAX_OUTPUTS: usize = 2;

/// The default noise weight of the lateral acceleration [m/s²] in the
/// three observer recipes (docs/theory/ch1.md#measurements).
pub const DEFAULT_AY_NOISE: f64 = 0.1;

/// The output name of `m` in a design file.
pub fn output_name(m: Measurement) -> &'static str {
    match m {
        Measurement::YawRate => "r_meas_radps",
        Measurement::LateralAcceleration => "ay_meas_mps2",
    }
}

/// The measurement of a design file's output name.
pub fn of_output_name(name: &str) -> Option<Measurement> {
    Measurement::ALL
        .into_iter()
        .find(|&m| output_name(m) == name)
}

/// The measurements of a design file's `outputs` (an error names the
/// field and the value).
pub fn of_outputs(outputs: &[String]) -> Result<Vec<Measurement>, String> {
    if outputs.is_empty() || outputs.len() > MAX_OUTPUTS {
        return Err(format!(
            "field `outputs`: {} outputs; expected 1 to {MAX_OUTPUTS}",
            outputs.len()
        ));
    }
    let mut out: Vec<Measurement> = Vec::with_capacity(outputs.len());
    for (k, name) in outputs.iter().enumerate() {
        let m = of_output_name(name).ok_or_else(|| {
            format!(
                "field `outputs[{k}]` = \"{name}\": expected one of {}",
                names_of_outputs()
            )
        })?;
        if out.contains(&m) {
            return Err(format!("field `outputs[{k}]` = \"{name}\": listed twice"));
        }
        out.push(m);
    }
    Ok(out)
}

fn names_of_outputs() -> String {
    Measurement::ALL
        .iter()
        .map(|&m| format!("\"{}\"", output_name(m)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The measurement set of a recipe's `measurements` and `noise_weights`
/// (`None`: the yaw rate alone); without `noise_weights` the yaw rate has
/// the recipe's `yaw_rate_weight` and the lateral acceleration
/// [`DEFAULT_AY_NOISE`].  Errors name the key, the entry and the value.
pub fn measurement_set(
    names: Option<&[String]>,
    weights: Option<&[f64]>,
    yaw_rate_weight: f64,
) -> Result<MeasurementSet, SpecError> {
    let default_weight = |m: Measurement| match m {
        Measurement::YawRate => yaw_rate_weight,
        Measurement::LateralAcceleration => DEFAULT_AY_NOISE,
    };
    let default = ["yaw_rate".to_string()];
    let names = names.unwrap_or(&default);
    if names.is_empty() || names.len() > MAX_OUTPUTS {
        return Err(SpecError::field(
            "recipe.measurements",
            format!("{names:?}"),
            format!("list 1 to {MAX_OUTPUTS} of \"yaw_rate\", \"lateral_acceleration\""),
        ));
    }
    if let Some(w) = weights {
        if w.len() != names.len() {
            return Err(SpecError::field(
                "recipe.noise_weights",
                format!("{w:?}"),
                format!("needs one weight per measurement ({})", names.len()),
            ));
        }
    }
    let mut outputs: Vec<MeasuredOutput> = Vec::with_capacity(names.len());
    for (k, name) in names.iter().enumerate() {
        let quantity: Measurement =
            name.parse()
                .map_err(|e: lpvev_lpv::model::UnknownMeasurement| {
                    SpecError::field(
                        &format!("recipe.measurements[{k}]"),
                        format!("\"{name}\""),
                        e.to_string(),
                    )
                })?;
        if k == 0 && quantity != Measurement::YawRate {
            return Err(SpecError::field(
                "recipe.measurements[0]",
                format!("\"{name}\""),
                "the first measurement must be \"yaw_rate\" (the observers of this version correct with the yaw rate first)",
            ));
        }
        if outputs.iter().any(|o| o.quantity == quantity) {
            return Err(SpecError::field(
                &format!("recipe.measurements[{k}]"),
                format!("\"{name}\""),
                "is listed twice",
            ));
        }
        let w = weights.map_or_else(|| default_weight(quantity), |w| w[k]);
        if !(w.is_finite() && w >= 0.0) {
            return Err(SpecError::field(
                &format!("recipe.noise_weights[{k}]"),
                format!("{w}"),
                format!("must be finite and ≥ 0 (in {})", quantity.unit()),
            ));
        }
        outputs.push(MeasuredOutput {
            quantity,
            noise_weight: w,
        });
    }
    MeasurementSet::new(outputs)
        .map_err(|e| SpecError::field("recipe.measurements", format!("{names:?}"), e.to_string()))
}

/// The output names of a set, in its order.
pub fn outputs_of(set: &MeasurementSet) -> Vec<String> {
    set.outputs()
        .iter()
        .map(|o| output_name(o.quantity).to_string())
        .collect()
}

/// The sensed values an online observer may use (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensed {
    /// The measured yaw rate [rad/s].
    pub r: f64,
    /// The measured lateral acceleration [m/s²], if the log or the
    /// simulator has one.
    pub ay: Option<f64>,
    /// The measured roll rate [rad/s], if the log or the simulator has one
    /// (the online roll-gravity correction of [`crate::recipe::kinematic`]).
    pub p: Option<f64>,
    /// The GNSS receiver's sample that arrives with this row, if one does
    /// (the GNSS anchor of [`crate::recipe::gnss`]).
    pub gnss: Option<crate::recipe::gnss::GnssSample>,
}

impl Sensed {
    /// The measurement `m`, `None` when it was not sensed.
    pub fn get(&self, m: Measurement) -> Option<f64> {
        match m {
            Measurement::YawRate => Some(self.r),
            Measurement::LateralAcceleration => self.ay,
        }
    }

    /// The outputs `ms` in their order (`ms.len() ≤ N`); `None` when one
    /// was not sensed.
    pub fn pick<const N: usize>(&self, ms: &[Measurement]) -> Option<[f64; N]> {
        let mut y = [0.0; N];
        for (yk, &m) in y.iter_mut().zip(ms) {
            *yk = self.get(m)?;
        }
        Some(y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const ZERO: f64 = 0.0;

    #[test]
    fn the_default_is_the_yaw_rate_alone() {
        let s = measurement_set(None, None, ZERO).unwrap();
        assert!(s.is_yaw_rate_only());
        assert_eq!(outputs_of(&s), ["r_meas_radps"]);
    }

    #[test]
    fn bad_entries_are_named_with_their_value() {
        let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let e = measurement_set(Some(&names(&["yaw_rate", "gps"])), None, ZERO)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("recipe.measurements[1]") && e.contains("\"gps\""),
            "{e}"
        );
        let e = measurement_set(Some(&names(&["yaw_rate", "yaw_rate"])), None, ZERO)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("recipe.measurements[1]") && e.contains("twice"),
            "{e}"
        );
        let e = measurement_set(Some(&names(&["yaw_rate"])), Some(&[0.0, 1.0]), ZERO)
            .unwrap_err()
            .to_string();
        assert!(e.contains("recipe.noise_weights"), "{e}");
        let two = names(&["yaw_rate", "lateral_acceleration"]);
        let e = measurement_set(Some(&two), Some(&[0.0, -1.0]), ZERO)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("recipe.noise_weights[1]") && e.contains("-1"),
            "{e}"
        );
        let e = measurement_set(Some(&[]), None, ZERO)
            .unwrap_err()
            .to_string();
        assert!(e.contains("recipe.measurements"), "{e}");
    }

    #[test]
    fn output_names_round_trip() {
        for m in Measurement::ALL {
            assert_eq!(of_output_name(output_name(m)), Some(m));
        }
        let e = of_outputs(&["r_meas_radps".into(), "x".into()]).unwrap_err();
        assert!(e.contains("outputs[1]") && e.contains("\"x\""), "{e}");
    }

    proptest! {
        #[test]
        fn any_names_and_weights_never_panic(
            names in proptest::collection::vec(".{0,24}", 0..4),
            weights in proptest::option::of(proptest::collection::vec(proptest::num::f64::ANY, 0..4)),
        ) {
            let _ = measurement_set(Some(&names), weights.as_deref(), ZERO);
            let _ = of_outputs(&names);
        }
    }
}
