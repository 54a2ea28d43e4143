//! The benchmark's markdown tables (docs/theory/sideslip_benchmark.md#metrics):
//! per car the identified model and the designs, then one row per log ×
//! recipe × measurement set with the sideslip RMS and peak errors (mrad)
//! and their ratios to the open-loop model, and a summary with the
//! medians of the ratios and whether the acceptance thresholds hold.

use std::fmt::Write;

use super::designs::{Outputs, Recipe};
use super::evaluate::{CarResult, Row};

/// The acceptance thresholds: RMS ratio ≤ 0.7, peak ratio ≤ 1.
pub const RMS_RATIO_MAX: f64 = 0.7;
/// See [`RMS_RATIO_MAX`].
pub const PEAK_RATIO_MAX: f64 = 1.0;

/// Whether a row meets both thresholds.
pub fn passes(row: &Row) -> bool {
    row.rms_ratio() <= RMS_RATIO_MAX && row.peak_ratio() <= PEAK_RATIO_MAX
}

/// The median of `v` (NaN for none).
pub fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The rows of `res` for one recipe and measurement set.
pub fn rows_of(res: &CarResult, recipe: Recipe, outputs: Outputs) -> Vec<&Row> {
    res.rows
        .iter()
        .filter(|r| r.recipe == recipe && r.outputs == outputs)
        .collect()
}

/// The markdown report of one car.
pub fn markdown(res: &CarResult) -> String {
    let mut s = String::new();
    let m = &res.model;
    let p = &m.params;
    let roll = m.roll.map_or_else(
        || "no roll fit".to_owned(),
        |f| {
            format!(
                "roll {:.5} rad per m/s² of the reading, roll-rate offset {:.2e} rad/s",
                f.gradient, f.rate_offset
            )
        },
    );
    let _ = writeln!(
        s,
        "#### {}\n\nIdentified on `{}`{}: c_f = {:.0} N/rad, c_r = {:.0} N/rad, I_z = {:.0} kg·m² \
         (m = {:.1} kg, l_f = {:.3} m, l_r = {:.3} m known); offsets b_r = {:.2e} rad/s, \
         b_a = {:.3} m/s²; fit r {:.3}, a_y {:.3}; kinematic scale of a_y {:.4}, kinematic \
         offset {:.3} m/s²; {roll}.\n",
        res.car,
        m.log,
        m.sideslip_fit.map_or(String::new(), |f| format!(
            " with the navigation system's sideslip (fit β {f:.3})"
        )),
        p.cf,
        p.cr,
        p.iz,
        p.m,
        p.lf,
        p.lr,
        m.yaw_rate_offset,
        m.lateral_acceleration_offset,
        m.fit.0,
        m.fit.1,
        m.kinematic_scale,
        m.kinematic_offset
    );
    let _ = writeln!(
        s,
        "| recipe | outputs | γ* | max gain |\n|---|---|---:|---:|"
    );
    for d in &res.designs {
        let _ = writeln!(
            s,
            "| {} | {} | {:.4e} | {:.3e} |",
            d.recipe.name(),
            d.outputs.label(),
            d.gamma,
            d.max_gain
        );
    }
    let _ = writeln!(
        s,
        "\n| log | max \\|a_y\\| (m/s²) | recipe | outputs | β RMS (mrad) | open loop | ratio | β peak (mrad) | open loop | ratio | pass |\n\
         |---|---:|---|---|---:|---:|---:|---:|---:|---:|---|"
    );
    for r in &res.rows {
        let _ = writeln!(
            s,
            "| {} | {:.2} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {} |",
            r.log,
            r.peak_ay,
            r.recipe.name(),
            r.outputs.label(),
            1e3 * r.observer.rms,
            1e3 * r.open_loop.rms,
            r.rms_ratio(),
            1e3 * r.observer.peak,
            1e3 * r.open_loop.peak,
            r.peak_ratio(),
            if passes(r) { "yes" } else { "no" }
        );
    }
    s.push('\n');
    s.push_str(&summary(res));
    s
}

/// Medians of the ratios and the pass count per recipe and set.
pub fn summary(res: &CarResult) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| {} | outputs | median RMS ratio | median peak ratio | worst RMS ratio | worst peak ratio | logs passing |\n|---|---|---:|---:|---:|---:|---:|",
        res.car
    );
    for recipe in Recipe::ALL.into_iter().chain(Recipe::TRIALS) {
        for outputs in Outputs::ALL.into_iter().chain(Outputs::TRIALS) {
            let rows = rows_of(res, recipe, outputs);
            if rows.is_empty() {
                continue;
            }
            let mut rr: Vec<f64> = rows.iter().map(|r| r.rms_ratio()).collect();
            let mut pr: Vec<f64> = rows.iter().map(|r| r.peak_ratio()).collect();
            let worst = |v: &[f64]| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let (wr, wp) = (worst(&rr), worst(&pr));
            let pass = rows.iter().filter(|r| passes(r)).count();
            let _ = writeln!(
                s,
                "| {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {}/{} |",
                recipe.name(),
                outputs.label(),
                median(&mut rr),
                median(&mut pr),
                wr,
                wp,
                pass,
                rows.len()
            );
        }
    }
    s
}
