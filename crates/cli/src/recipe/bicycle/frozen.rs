//! The frozen loop of a bicycle-layout design at one speed
//! ([`crate::recipe::Recipe::frozen_loop`]): the system whose H∞ norm the
//! design's `γ*` bounds — the observer error system `(A − L C, E − L F,
//! H_z)` or the state feedback's closed loop `(A + B K, E, C + D K, F)` —
//! of the design model rebuilt from the spec the design file echoes and
//! the gains it holds, at the vertex weights of that speed
//! (docs/theory/ch1.md#tightness sweeps the same systems).

use std::path::Path;

use faer::Mat;
use lpvev_lpv::PolytopicSystem;

use super::tightness::{frozen, Loop};
use super::Context;
use crate::error::CliError;
use crate::recipe::design_file::{AnyDesign, BicycleDesign};
use crate::recipe::{wrong_spec, FrozenLoop, Recipe};

/// [`Recipe::frozen_loop`] of a bicycle recipe whose settings are `S`:
/// `model` rebuilds the design model from the echoed spec (no LMI
/// solved) and gives the observer's performance weight `H_z` (`None`: a
/// state feedback).
pub fn of<S: 'static>(
    recipe: &dyn Recipe,
    any: &AnyDesign,
    design: &Path,
    vx: f64,
    model: impl FnOnce(&mut Context, &S) -> Result<(PolytopicSystem, Option<Mat<f64>>), CliError>,
) -> Result<FrozenLoop, CliError> {
    let d = bicycle(any, design)?;
    let Some(s) = d.spec.recipe.settings::<S>() else {
        return Err(wrong_spec(&d.spec, recipe));
    };
    let mut ctx = Context::of(&d.spec)?;
    let (plant, hz) = model(&mut ctx, s)?;
    let lp = match &hz {
        Some(h) => Loop::Observer(h),
        None => Loop::StateFeedback,
    };
    at(d, &plant, lp, design, vx)
}

/// The bicycle design of `any` (an error naming `design` for another
/// layout).
pub fn bicycle<'a>(any: &'a AnyDesign, design: &Path) -> Result<&'a BicycleDesign, CliError> {
    match any {
        AnyDesign::Bicycle(d) => Ok(d),
        AnyDesign::Detailed(d) => Err(CliError::Input {
            path: design.to_path_buf(),
            message: format!("a {} design is not of the bicycle layout", d.recipe),
        }),
    }
}

/// An error naming `vx` unless it is a speed of the scheduling range
/// `[lo, hi]`.
pub fn in_range((lo, hi): (f64, f64), design: &Path, vx: f64) -> Result<(), CliError> {
    if vx.is_finite() && vx >= lo && vx <= hi {
        return Ok(());
    }
    Err(CliError::Input {
        path: design.to_path_buf(),
        message: format!(
            "speed {vx} m/s is outside the design's scheduling range [{lo}, {hi}] m/s"
        ),
    })
}

/// The vertex gains of a design file (rows) as matrices.
pub fn matrices(gains: &[Vec<Vec<f64>>], design: &Path) -> Result<Vec<Mat<f64>>, CliError> {
    gains
        .iter()
        .map(|rows| {
            let (r, c) = (rows.len(), rows.first().map_or(0, Vec::len));
            if rows.iter().any(|row| row.len() != c) {
                return Err(CliError::Input {
                    path: design.to_path_buf(),
                    message: "`gains`: rows of different lengths".into(),
                });
            }
            Ok(Mat::from_fn(r, c, |i, j| rows[i][j]))
        })
        .collect()
}

/// Names `prefix1, prefix2, …` of `n` signals.
pub fn names(prefix: &str, n: usize) -> Vec<String> {
    (1..=n).map(|k| format!("{prefix}{k}")).collect()
}

/// The frozen loop of `plant` (the design model) with the gains of `d` at
/// the speed `vx`, inside the design's scheduling range.
pub fn at(
    d: &BicycleDesign,
    plant: &PolytopicSystem,
    lp: Loop<'_>,
    design: &Path,
    vx: f64,
) -> Result<FrozenLoop, CliError> {
    let input = |message: String| CliError::Input {
        path: design.to_path_buf(),
        message,
    };
    in_range((d.scheduling.v_min_mps, d.scheduling.v_max_mps), design, vx)?;
    let gains = matrices(&d.data.gains, design)?;
    if gains.len() != plant.vertices().len() {
        return Err(input(format!(
            "`gains` has {} vertices, the design model {}",
            gains.len(),
            plant.vertices().len()
        )));
    }
    let system = frozen(plant, &gains, lp, &[vx]).map_err(|e| input(e.to_string()))?;
    let (what, states, z) = match lp {
        Loop::Observer(_) => (
            "observer error system (A − L C, E − L F, H_z): disturbance and noise to the weighted estimation error",
            vec!["e_beta".to_string(), "e_r".to_string()],
            "z",
        ),
        Loop::StateFeedback => (
            "closed loop (A + B K, E, C + D K, F): disturbance to the performance output",
            vec!["beta".to_string(), "r".to_string()],
            "z",
        ),
    };
    Ok(FrozenLoop {
        what: what.to_string(),
        states: if system.a().nrows() == states.len() {
            states
        } else {
            names("x", system.a().nrows())
        },
        inputs: names("w", system.b().ncols()),
        outputs: names(z, system.c().nrows()),
        system,
        vx,
        gamma: d.gamma,
    })
}
