//! TOML spec files of the `lpvev` commands: what each field means, its unit
//! and its default are the doc comments of the structs below (the reference
//! section "Spec files" of the README repeats them).
//!
//! | file | struct | read by |
//! |---|---|---|
//! | design spec | [`crate::recipe::DesignSpec`] | `lpvev design` |
//! | scenario | [`scenario::ScenarioSpec`] | `lpvev simulate`, `lpvev campaign` |
//! | replay column map | [`columns::ColumnMap`] | `lpvev replay` |
//! | campaign | [`campaign::CampaignSpec`] | `lpvev campaign` |
//!
//! Every struct rejects unknown fields (`deny_unknown_fields`, so a typo is
//! an error, not a silently ignored setting), and every file is validated
//! after parsing: an error names the file, the dotted field and the value.

pub mod campaign;
pub mod columns;
pub mod design;
pub mod quantity;
pub mod scenario;
pub mod vehicle;

use std::path::Path;

use serde::de::DeserializeOwned;

use crate::error::CliError;

pub use quantity::Quantity;

/// A field of a spec with a bad value.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("field `{field}` = {value}: {reason}")]
pub struct SpecError {
    /// Dotted path of the field, e.g. `scheduling.v_max`.
    pub field: String,
    /// The value as written.
    pub value: String,
    /// What the value must satisfy.
    pub reason: String,
}

impl SpecError {
    /// A bad value of `field`.
    pub fn field(field: &str, value: impl Into<String>, reason: impl Into<String>) -> Self {
        SpecError {
            field: field.to_string(),
            value: value.into(),
            reason: reason.into(),
        }
    }
}

/// Reads and parses a TOML file (unknown fields and wrong types are errors
/// naming the file, the line and the key).
pub fn read_toml<T: DeserializeOwned>(path: &Path) -> Result<T, CliError> {
    let text = read_text(path)?;
    parse_toml(path, &text)
}

/// Reads a text file.  A file that is not UTF-8 is an error naming the
/// file, the line and the column of the first invalid byte and the byte
/// (`crates/cli/SPECS.md`, "Bad input").
pub fn read_text(path: &Path) -> Result<String, CliError> {
    let bytes = std::fs::read(path).map_err(|source| CliError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    String::from_utf8(bytes).map_err(|e| {
        let bytes = e.as_bytes();
        let at = e.utf8_error().valid_up_to();
        let valid = bytes.get(..at).unwrap_or_default();
        let line = 1 + valid.iter().filter(|&&b| b == b'\n').count();
        let line_start = valid.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let column = 1 + String::from_utf8_lossy(&valid[line_start..]).chars().count();
        CliError::Parse {
            path: path.to_path_buf(),
            message: format!(
                "line {line}, column {column}: not UTF-8 text (byte 0x{:02X}); save the file as UTF-8",
                bytes.get(at).copied().unwrap_or(0)
            ),
        }
    })
}

/// Parses TOML text read from `path` (named in the error).
pub fn parse_toml<T: DeserializeOwned>(path: &Path, text: &str) -> Result<T, CliError> {
    toml::from_str(text).map_err(|e| CliError::Parse {
        path: path.to_path_buf(),
        message: e.to_string().trim_end().to_string(),
    })
}

/// Attaches the file name to a validation error.
pub fn in_file(path: &Path) -> impl FnOnce(SpecError) -> CliError + '_ {
    move |source| CliError::Spec {
        path: path.to_path_buf(),
        source,
    }
}

#[cfg(test)]
mod tests {
    use super::campaign::CampaignSpec;
    use super::columns::ColumnMap;
    use super::scenario::{Overrides, ScenarioSpec};
    use super::*;
    use crate::recipe::DesignSpec;
    use proptest::prelude::*;

    const EXAMPLES: &[(&str, &str)] = &[
        (
            "design",
            include_str!("../../../../examples/ch1_observer.toml"),
        ),
        (
            "design",
            include_str!("../../../../examples/ch1_state_feedback.toml"),
        ),
        (
            "scenario",
            include_str!("../../../../examples/scenario_sine.toml"),
        ),
        (
            "scenario",
            include_str!("../../../../examples/scenario_channel.toml"),
        ),
        (
            "scenario",
            include_str!("../../../../examples/scenario_path.toml"),
        ),
        (
            "columns",
            include_str!("../../../../examples/replay_columns.toml"),
        ),
        (
            "campaign",
            include_str!("../../../../examples/campaign.toml"),
        ),
        (
            "campaign",
            include_str!("../../../../examples/campaign_delay.toml"),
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
}
