//! The `summary.json` value of the chapter, under the keys of the module
//! documentation.

use serde_json::{json, Value};

use lpvev_lpv::analysis::Tightness;
use lpvev_lpv::model::BicycleParams;
use lpvev_lpv::synthesis::sliding_mode_observer::SlidingModeDesign;

use super::estimate::ErrorNorms;
use super::observers::Observers;
use super::trials::TestTrials;
use super::{Ch2Config, BOOK_TABLES};
use crate::metrics::improvement_percent;

fn norms_json(n: &ErrorNorms) -> Value {
    serde_json::to_value(n).unwrap_or(Value::Null)
}

/// Both observers' norms and the relative improvement of Observer 1.
pub(super) fn table_json(n: &[ErrorNorms; 2]) -> Value {
    json!({
        "observer1": norms_json(&n[0]),
        "observer2": norms_json(&n[1]),
        "improvement_percent": {
            "norm2": improvement_percent(n[1].norm2, n[0].norm2),
            "norm_inf": improvement_percent(n[1].norm_inf, n[0].norm_inf),
        }
    })
}

fn design_json(d: &SlidingModeDesign, t: &Tightness) -> Value {
    let map = d.problem.sys.map();
    let gain = map
        .weights(&[5.0])
        .ok()
        .and_then(|a| d.gain(&a).ok())
        .map(|l| vec![l[(0, 0)], l[(1, 0)]]);
    json!({
        "gamma": d.gamma,
        "lambda": d.lambda,
        "lmi_margin": d.lmi_margin(),
        "grid_worst_hinf": d.grid.worst_hinf,
        "grid_worst_abscissa": d.grid.worst_abscissa,
        "k_corners": d.k_corners,
        "gamma_over_true_peak": t.ratio,
        "tightness": serde_json::to_value(t).unwrap_or(Value::Null),
        "psi": d.psi,
        "psi5": d.psi5,
        "gain_at_5mps": gain,
        "lambda_trials": d.lambda_trials,
    })
}

fn model_json(m: &BicycleParams) -> Value {
    json!({
        "m": m.m, "iz": m.iz, "lf": m.lf, "lr": m.lr, "cf": m.cf, "cr": m.cr,
        "a21": (m.lr * m.cr - m.lf * m.cf) / m.iz,
    })
}

/// The design model and the simulator's linear-regime model, with the
/// design model's relative errors.
pub(super) fn design_model_json(design: &BicycleParams, sim: &BicycleParams) -> Value {
    let pct = |a: f64, b: f64| 100.0 * (a - b) / b;
    json!({
        "design": model_json(design),
        "simulator": model_json(sim),
        "error_pct": {
            "cf": pct(design.cf, sim.cf),
            "cr": pct(design.cr, sim.cr),
            "iz": pct(design.iz, sim.iz),
        },
    })
}

/// `seeds[k]`: per seed (in the order of `cfg.seeds`) the table of each
/// test.
pub(super) fn seeds_json(cfg: &Ch2Config, trials: &[TestTrials]) -> Vec<Value> {
    let mut seeds_json: Vec<Value> = Vec::new();
    for trial in trials {
        for (seed, norms) in &trial.seeds {
            let (seed, t) = (*seed, table_json(norms));
            if seeds_json.len() <= cfg.seeds.iter().position(|&s| s == seed).unwrap_or(0) {
                seeds_json.push(json!({ "seed": seed }));
            }
            if let Some(entry) = seeds_json.iter_mut().find(|e| e["seed"] == json!(seed)) {
                entry[trial.test.key()] = t;
            }
        }
    }
    seeds_json
}

/// The whole summary.
pub(super) fn summary(
    cfg: &Ch2Config,
    observers: &Observers,
    trials: &[TestTrials],
    seeds_json: Vec<Value>,
    model_summary: Value,
) -> Value {
    let primary = cfg.seeds[0];
    let designs = &observers.designs;
    let nseeds = cfg.seeds.len();
    let mut tables = serde_json::Map::new();
    for trial in trials {
        let mut t = table_json(&trial.primary.norms);
        t["reference_noise_norm2"] = json!(trial.ref_noise);
        tables.insert(trial.test.key().into(), t);
    }
    let book: serde_json::Map<String, Value> = BOOK_TABLES
        .iter()
        .map(|(t, o2, o1)| {
            (
                t.key().to_string(),
                json!({
                    "observer1": {"norm2": o1.0, "norm_inf": o1.1},
                    "observer2": {"norm2": o2.0, "norm_inf": o2.1},
                }),
            )
        })
        .collect();
    let wins = [trials[0].wins, trials[1].wins];
    json!({
        "primary_seed": primary,
        "design": {
            "observer1": design_json(&designs[0], &observers.tightness[0]),
            "observer2": design_json(&designs[1], &observers.tightness[1]),
        },
        "tables": Value::Object(tables),
        "seeds": seeds_json,
        "seeds_summary": {
            "test1": {"observer1_wins_norm2": wins[0][0], "observer1_wins_norm_inf": wins[0][1], "observer1_wins_norm_inf_true": wins[0][2], "seeds": nseeds},
            "test2": {"observer1_wins_norm2": wins[1][0], "observer1_wins_norm_inf": wins[1][1], "observer1_wins_norm_inf_true": wins[1][2], "seeds": nseeds},
        },
        "book": Value::Object(book),
        "design_model": model_summary,
    })
}
