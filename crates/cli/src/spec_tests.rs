//! The spec readers on the shipped examples and on arbitrary text: every
//! example parses and validates, and no text makes a reader panic (a
//! sibling of `spec` and `recipe`, which it both reads).

use crate::spec::campaign::CampaignSpec;
use crate::spec::columns::ColumnMap;
use crate::spec::scenario::{Overrides, ScenarioSpec};
use std::path::Path;

use crate::error::CliError;
use crate::recipe::DesignSpec;
use crate::spec::*;
use proptest::prelude::*;

const EXAMPLES: &[(&str, &str)] = &[
    (
        "design",
        include_str!("../../../examples/ch1_observer.toml"),
    ),
    (
        "design",
        include_str!("../../../examples/ch1_state_feedback.toml"),
    ),
    (
        "scenario",
        include_str!("../../../examples/scenario_sine.toml"),
    ),
    (
        "scenario",
        include_str!("../../../examples/scenario_channel.toml"),
    ),
    (
        "scenario",
        include_str!("../../../examples/scenario_path.toml"),
    ),
    (
        "columns",
        include_str!("../../../examples/replay_columns.toml"),
    ),
    ("campaign", include_str!("../../../examples/campaign.toml")),
    (
        "campaign",
        include_str!("../../../examples/campaign_delay.toml"),
    ),
];

/// Parses and validates text as a spec of `kind`; `Ok` or `Err`, never a panic.
fn check(kind: &str, text: &str) -> Result<(), CliError> {
    let p = Path::new("spec.toml");
    match kind {
        "design" => parse_toml::<DesignSpec>(p, text)?
            .validate()
            .map_err(in_file(p)),
        "scenario" => parse_toml::<ScenarioSpec>(p, text)?
            .resolve_with(&Overrides::default())
            .map(|_| ())
            .map_err(in_file(p)),
        "columns" => parse_toml::<ColumnMap>(p, text)?
            .resolve()
            .map(|_| ())
            .map_err(in_file(p)),
        _ => {
            let c = parse_toml::<CampaignSpec>(p, text)?;
            if let Some(ch) = &c.channel {
                ch.resolve(None).map_err(in_file(p))?;
            }
            c.sweep.cases().map(|_| ()).map_err(in_file(p))
        }
    }
}

#[test]
fn the_examples_parse_and_validate() {
    for (kind, text) in EXAMPLES {
        check(kind, text).unwrap_or_else(|e| panic!("{kind}: {e}"));
    }
}

/// Replaces the value of the `n`-th `key = value` line by `value`.
fn mutate(text: &str, n: usize, value: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let assignments: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].contains(" = ") && !lines[i].trim_start().starts_with('#'))
        .collect();
    let target = assignments[n % assignments.len()];
    lines
        .iter()
        .enumerate()
        .map(|(i, l)| {
            if i == target {
                let key = l.split(" = ").next().unwrap_or("");
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|x| format!("{x:?}")
            .replace("inf", "1e999")
            .replace("NaN", "nan")),
        any::<i64>().prop_map(|x| x.to_string()),
        (any::<f64>(), "[a-zA-Z/%*^ ]{0,6}").prop_map(|(x, u)| format!("\"{x} {u}\"")),
        "\\PC{0,12}".prop_map(|s| format!("\"{}\"", s.replace(['"', '\\'], ""))),
        Just("[]".to_string()),
        Just("[1, -2, 0]".to_string()),
        Just("true".to_string()),
        Just("{ column = \"x\" }".to_string()),
    ]
}

proptest! {
    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,400}", k in 0usize..8) {
        let _ = check(EXAMPLES[k].0, &text);
    }

    #[test]
    fn arbitrary_field_values_never_panic(k in 0usize..8, n in 0usize..40, v in value()) {
        let (kind, text) = EXAMPLES[k];
        let _ = check(kind, &mutate(text, n, &v));
    }
}
