//! Reading one shard folder of `lpvev campaign --shard i/N -o DIR` for
//! [`super::merge`]: the folder must carry lpvev's manifest of a campaign,
//! its `summary.json` the shard `i/N`, the case count and the campaign's
//! digest, and its `results.jsonl` exactly the cases `k < total` with
//! `k mod N = i − 1`, in order, each line a case as the run writes it.
//! Every problem is an error (exit 2) naming the folder or the file, the
//! line and the value; nothing here panics on any input.

use std::path::{Path, PathBuf};

use serde_json::{Map, Value};

use super::Shard;
use crate::error::CliError;
use crate::output_dir::{written_by, MANIFEST};
use crate::spec::{read_text, SpecError};

/// A shard folder, read and checked.
#[derive(Debug)]
pub struct ShardDir {
    /// The folder as given.
    pub dir: PathBuf,
    /// Which shard it holds.
    pub shard: Shard,
    /// `summary.json` `campaign_digest`.
    pub digest: String,
    /// `summary.json` `metric`.
    pub metric: String,
    /// `summary.json` `total_cases`: the campaign's case count.
    pub total_cases: usize,
    /// The case lines of `results.jsonl`, in case order.
    pub lines: Vec<Value>,
    /// `design.json` as written.
    pub design: Vec<u8>,
    /// The digest of the contents of `design.json`.
    pub design_digest: String,
    /// `run.json`.
    pub run: Value,
}

/// The keys a case line may carry besides `metrics` or `error`, each a
/// number or null (`seed` an unsigned integer or null).
const CASE_KEYS: [&str; 5] = ["speed_mps", "mu", "mass_scale", "delay_s", "seed"];

fn input(path: &Path, message: impl Into<String>) -> CliError {
    CliError::Input {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

fn field(path: &Path, field: &str, value: &Value, reason: impl Into<String>) -> CliError {
    CliError::Spec {
        path: path.to_path_buf(),
        source: SpecError::field(field, value.to_string(), reason),
    }
}

/// A JSON file as a value (a syntax error names its line and column).
fn read_json(path: &Path) -> Result<Value, CliError> {
    serde_json::from_str(&read_text(path)?).map_err(|e| CliError::Parse {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Reads and checks the shard folder `dir`.
pub fn read(dir: &Path) -> Result<ShardDir, CliError> {
    if !dir.is_dir() {
        return Err(input(
            dir,
            "not a folder (expected a shard folder written by `lpvev campaign --shard i/N -o DIR`)",
        ));
    }
    match written_by(dir).as_deref() {
        Some("campaign") => {}
        Some(other) => {
            return Err(input(
                dir,
                format!("written by `lpvev {other}`, not by `lpvev campaign`: not a campaign shard"),
            ))
        }
        None => {
            return Err(input(
                dir,
                format!("not a campaign output folder (no lpvev manifest {MANIFEST}); expected a folder written by `lpvev campaign --shard i/N -o DIR`"),
            ))
        }
    }
    let summary_path = dir.join("summary.json");
    let summary = read_json(&summary_path)?;
    let (shard, digest, metric, total_cases, cases) = read_summary(&summary_path, &summary)?;
    let results_path = dir.join("results.jsonl");
    let lines = read_results(&results_path, shard, total_cases, &metric)?;
    if lines.len() != cases {
        return Err(field(
            &summary_path,
            "cases",
            &summary["cases"],
            format!(
                "results.jsonl holds {} case lines (shard {shard} of {total_cases} cases)",
                lines.len()
            ),
        ));
    }
    let design_path = dir.join("design.json");
    let design = std::fs::read(&design_path).map_err(|source| CliError::Read {
        path: design_path.clone(),
        source,
    })?;
    let design_digest = crate::integrity::digest(&read_json(&design_path)?);
    let run = read_json(&dir.join("run.json"))?;
    Ok(ShardDir {
        dir: dir.to_path_buf(),
        shard,
        digest,
        metric,
        total_cases,
        lines,
        design,
        design_digest,
        run,
    })
}

/// The fields of `summary.json` a merge needs: shard, digest, metric,
/// total and shard case counts.
fn read_summary(
    path: &Path,
    summary: &Value,
) -> Result<(Shard, String, String, usize, usize), CliError> {
    if !summary.is_object() {
        return Err(input(
            path,
            "not a JSON object (expected a campaign summary)",
        ));
    }
    let shard = match &summary["shard"] {
        Value::String(s) => s
            .parse::<Shard>()
            .map_err(|why| field(path, "shard", &summary["shard"], why))?,
        Value::Null => {
            return Err(field(
                path,
                "shard",
                &Value::Null,
                "an unsharded run; merge takes the folders of `lpvev campaign --shard i/N`",
            ))
        }
        other => return Err(field(path, "shard", other, "expected \"i/N\"")),
    };
    let digest = match &summary["campaign_digest"] {
        Value::String(d) if d.len() == 64 && d.bytes().all(|b| b.is_ascii_hexdigit()) => d.clone(),
        Value::Null => {
            return Err(field(
                path,
                "campaign_digest",
                &Value::Null,
                "missing: the shard was written by an lpvev that does not record the campaign's digest; run it again",
            ))
        }
        other => return Err(field(path, "campaign_digest", other, "expected 64 hexadecimal digits")),
    };
    let metric = summary["metric"]
        .as_str()
        .ok_or_else(|| {
            field(
                path,
                "metric",
                &summary["metric"],
                "expected the metric's name",
            )
        })?
        .to_string();
    let count = |key: &str| -> Result<usize, CliError> {
        summary[key]
            .as_u64()
            .and_then(|n| usize::try_from(n).ok())
            .ok_or_else(|| field(path, key, &summary[key], "expected a case count"))
    };
    let total = count("total_cases")?;
    let cases = count("cases")?;
    Ok((shard, digest, metric, total, cases))
}

/// The case lines of `results.jsonl` (`path`) of `shard`, checked: the
/// cases `k < total` with `k mod N = i − 1` in order, each an object with
/// the keys the run writes and `metrics` (its `metric` a number or null)
/// or `error`.
fn read_results(
    path: &Path,
    shard: Shard,
    total: usize,
    metric: &str,
) -> Result<Vec<Value>, CliError> {
    let text = read_text(path)?;
    let expected = shard.cases_of(total);
    let mut lines = Vec::with_capacity(expected.min(100_000));
    for (row, text) in text.lines().enumerate() {
        let at = |message: String| input(path, format!("line {}: {message}", row + 1));
        let value: Value = serde_json::from_str(text).map_err(|e| {
            let e = e.to_string();
            let what = e.split(" at line ").next().unwrap_or(&e).to_string();
            at(format!("not a JSON case line: {what}"))
        })?;
        let case = match value {
            Value::Object(case) => case,
            other => {
                return Err(at(format!(
                    "{}: not a JSON object (a case line)",
                    short(&other)
                )))
            }
        };
        let want = (shard.index - 1).saturating_add(lines.len().saturating_mul(shard.count));
        match case.get("case").and_then(Value::as_u64) {
            Some(k) if k as usize == want && want < total => {}
            _ if want >= total => {
                return Err(at(format!(
                    "a case line after the last: shard {shard} of {total} cases holds {expected}"
                )))
            }
            _ => {
                return Err(at(format!(
                    "`case` = {}: expected case {want} (shard {shard} holds the cases k with k mod {} = {}, in order)",
                    case.get("case").map_or("(missing)".into(), short),
                    shard.count,
                    shard.index - 1
                )))
            }
        }
        check_case(&case, metric).map_err(|m| at(format!("(case {want}) {m}")))?;
        lines.push(Value::Object(case));
    }
    if lines.len() < expected {
        return Err(input(
            path,
            format!(
                "holds {} case lines; shard {shard} of {total} cases holds {expected} (the file is cut short)",
                lines.len()
            ),
        ));
    }
    Ok(lines)
}

/// The keys and values of one case line.
fn check_case(case: &Map<String, Value>, metric: &str) -> Result<(), String> {
    for (key, value) in case {
        let ok = match key.as_str() {
            "case" => true,
            "seed" => value.is_null() || value.is_u64(),
            "metrics" => match value {
                Value::Object(m) => m.get(metric).is_none_or(|v| v.is_null() || v.is_number()),
                _ => false,
            },
            "error" => value.is_string(),
            k if CASE_KEYS.contains(&k) => value.is_null() || value.is_number(),
            _ => return Err(format!("unexpected key `{key}`")),
        };
        if !ok {
            let (key, value) = match (key.as_str(), value) {
                ("metrics", Value::Object(m)) => {
                    (format!("metrics.{metric}"), m.get(metric).unwrap_or(value))
                }
                _ => (key.clone(), value),
            };
            return Err(format!(
                "`{key}` = {}: not a value a campaign writes there",
                short(value)
            ));
        }
    }
    if let Some(missing) = CASE_KEYS.iter().find(|k| !case.contains_key(**k)) {
        return Err(format!("`{missing}` is missing"));
    }
    if case.contains_key("metrics") == case.contains_key("error") {
        return Err("expected either `metrics` or `error`".into());
    }
    Ok(())
}

/// A value as JSON text, cut to 60 characters.
fn short(v: &Value) -> String {
    let s = v.to_string();
    match s.char_indices().nth(60) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s,
    }
}
