//! TOML spec files of the `lpvev` commands: what each field means, its unit
//! and its default are the doc comments of the structs below (the reference
//! section "Spec files" of the README repeats them).
//!
//! | file | struct | read by |
//! |---|---|---|
//! | design spec | [`design::DesignSpec`] | `lpvev design` |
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
    let text = std::fs::read_to_string(path).map_err(|source| CliError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse_toml(path, &text)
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
