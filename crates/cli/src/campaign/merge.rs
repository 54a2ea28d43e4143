//! `lpvev campaign merge SHARD_DIR… -o OUT/`: joins the folders of the
//! `N` shards of one campaign (`lpvev campaign --shard i/N`, run on any
//! machines) into the folder the unsharded run writes: the same
//! `results.jsonl` byte for byte, the same `summary.json` (its `shard`
//! null) and the same figure, through the same code ([`super::output_files`]).
//! `run.json` records the merge: `"command": "campaign merge"`,
//! `merged_from` (the shard folders, in shard order) and the first shard's
//! record of the campaign, scenario, design and its integrity.
//!
//! Refused with exit 2, naming the folder, the file and the value, before
//! anything is written: a folder that is not a campaign shard or whose
//! files do not read ([`super::shard_dir`]), shards of different campaigns
//! (their `campaign_digest` differs), mixed shard counts `N`, a shard given
//! twice, and missing shards (named by index).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use serde_json::{json, Value};

use super::shard_dir::{self, ShardDir};
use super::{output_files, print_summary, software, summarise};
use crate::error::CliError;
use crate::output_dir::Guard;

fn input(path: &Path, message: impl Into<String>) -> CliError {
    CliError::Input {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Runs `lpvev campaign merge`.
pub fn run(dirs: &[PathBuf], out: &Path, json: bool, quiet: bool) -> Result<ExitCode, CliError> {
    let inputs: Vec<&Path> = dirs.iter().map(PathBuf::as_path).collect();
    let guard = Guard::new(out, &inputs)?;
    guard.check_folder()?;
    let shards = dirs
        .iter()
        .map(|d| shard_dir::read(d))
        .collect::<Result<Vec<_>, _>>()?;
    let shards = in_shard_order(shards)?;
    let first = &shards[0];
    let total = first.total_cases;
    let mut lines = Vec::with_capacity(total);
    for k in 0..total {
        let s = &shards[k % first.shard.count];
        lines.push(s.lines[k / first.shard.count].clone());
    }
    let summary =
        summarise(&first.metric, &lines, total, None, &first.digest).ok_or_else(|| {
            input(
                &first.dir.join("summary.json"),
                format!("no case reports the metric `{}`", first.metric),
            )
        })?;
    let mut run = match &first.run {
        Value::Object(m) => m.clone(),
        _ => Default::default(),
    };
    run.insert("command".into(), json!("campaign merge"));
    run.insert(
        "merged_from".into(),
        json!(shards
            .iter()
            .map(|s| s.dir.display().to_string())
            .collect::<Vec<_>>()),
    );
    run.insert("software".into(), json!(software()));
    let files = output_files(&lines, &summary, first.design.clone(), &Value::Object(run))?;
    guard.write_folder("campaign", &files)?;
    print_summary(&summary, out, json, quiet);
    Ok(ExitCode::SUCCESS)
}

/// The shards sorted by index, after checking that they are the `N`
/// shards of one campaign, each once.
fn in_shard_order(mut shards: Vec<ShardDir>) -> Result<Vec<ShardDir>, CliError> {
    let Some(first) = shards.first() else {
        return Err(CliError::Usage(
            "campaign merge: no shard folder given".into(),
        ));
    };
    let summary_of = |s: &ShardDir| s.dir.join("summary.json");
    for s in &shards[1..] {
        let differs = |what: &str, this: String, that: String| {
            input(
                &summary_of(s),
                format!(
                    "{what} = {this}, but {} has {that}: {}",
                    summary_of(first).display(),
                    if what == "shard" {
                        "mixed shard counts; merge the N shards of one run of the campaign"
                    } else {
                        "the shards belong to different campaigns (spec, scenario or design differ)"
                    }
                ),
            )
        };
        if s.digest != first.digest {
            return Err(differs(
                "campaign_digest",
                s.digest.clone(),
                first.digest.clone(),
            ));
        }
        if s.shard.count != first.shard.count {
            return Err(differs(
                "shard",
                format!("\"{}\"", s.shard),
                format!("\"{}\"", first.shard),
            ));
        }
        for (what, this, that) in [
            (
                "total_cases",
                s.total_cases.to_string(),
                first.total_cases.to_string(),
            ),
            (
                "metric",
                format!("\"{}\"", s.metric),
                format!("\"{}\"", first.metric),
            ),
        ] {
            if this != that {
                return Err(differs(what, this, that));
            }
        }
        if s.design_digest != first.design_digest {
            return Err(input(
                &s.dir.join("design.json"),
                format!(
                    "its contents differ from {} (digest {} against {}): the shards ran different designs",
                    first.dir.join("design.json").display(),
                    s.design_digest,
                    first.design_digest
                ),
            ));
        }
    }
    let count = first.shard.count;
    shards.sort_by_key(|s| s.shard.index);
    if let Some(w) = shards.windows(2).find(|w| w[0].shard == w[1].shard) {
        return Err(input(
            &w[1].dir,
            format!(
                "shard {} is given twice: {} and {}",
                w[1].shard,
                w[0].dir.display(),
                w[1].dir.display()
            ),
        ));
    }
    if shards.len() < count {
        // The gaps between the indices given (N may be large: no walk over 1..=N).
        let mut bounds: Vec<usize> = vec![0];
        bounds.extend(shards.iter().map(|s| s.shard.index));
        bounds.push(count + 1);
        let mut missing: Vec<String> = bounds
            .windows(2)
            .flat_map(|w| (w[0] + 1..w[1]).take(11))
            .take(11)
            .map(|i| i.to_string())
            .collect();
        if missing.len() > 10 {
            missing.truncate(10);
            missing.push(format!("… ({} in all)", count - shards.len()));
        }
        let given: Vec<String> = shards
            .iter()
            .map(|s| format!("{} ({})", s.dir.display(), s.shard))
            .collect();
        return Err(CliError::Usage(format!(
            "campaign merge: missing shard{} {} of {count} (given: {}); merge needs all {count}",
            if count - shards.len() == 1 { "" } else { "s" },
            missing.join(", "),
            given.join(", ")
        )));
    }
    Ok(shards)
}
