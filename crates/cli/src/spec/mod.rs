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

pub use crate::error::SpecError;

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
mod options_tests;
