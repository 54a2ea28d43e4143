//! `lpvev campaign SPEC [--design design.json] [--shard i/N] -o OUT/`: a
//! robustness sweep of one scenario and one design (of any recipe
//! `simulate` runs, through [`crate::simulate::run_design`]; a fault
//! detector without a threshold) over speeds, road friction, mass scales,
//! channel delay bounds and seeds
//! ([`crate::spec::campaign`]), run in parallel with rayon.  A `[channel]`
//! of the campaign replaces the scenario's.
//!
//! Every case is a deterministic function of the spec and its index (its
//! seed sets the sensor noise and the random steering), so results do not
//! depend on the thread count or the sharding: `--shard i/N` runs the
//! cases `k` with `k mod N = i − 1`, and the union of the `N` shards' lines
//! is the full run's.
//!
//! `OUT/results.jsonl`: one JSON object per case, in case order:
//! `{"case": k, "speed_mps", "mu", "mass_scale", "delay_s", "seed", "metrics": {…}}`
//! (the keys of `simulate`'s metrics.json), or `"error": "…"` instead of
//! `metrics` when that case's simulation failed.  `OUT/summary.json`:
//! `metric`, `cases`, `total_cases`, `shard` (`"i/N"`, or null), `failed`,
//! `min`, `max`, `mean`, `worst_case` and `campaign_digest`, the SHA-256 of
//! the campaign spec, its scenario and the design ([`campaign_digest`]);
//! the figure `summary.svg`/`.png` plots the metric against the speed, one
//! series per (μ, mass scale, delay); `OUT/design.json` is the design used.
//!
//! `lpvev campaign merge SHARD_DIR… -o OUT/` ([`merge`]) joins the `N`
//! shard folders of one campaign into the folder the unsharded run writes.
//!
//! `--jsonl` streams the same lines to stdout as the cases finish (in
//! completion order, which depends on the threads; each line carries its
//! `case`), and prints nothing else there; the file keeps case order.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use lpvev_apps::plot::{Figure, Panel, Series};
use rayon::prelude::*;
use serde_json::{json, Value};

use crate::error::CliError;
use crate::output_dir::Guard;
use crate::recipe::design_file::AnyDesign;
use crate::recipe::RecipeOptions;
use crate::simulate::{figure_files, run_design};
use crate::spec::campaign::CampaignSpec;
use crate::spec::scenario::{Overrides, ScenarioSpec};
use crate::spec::{in_file, read_text, read_toml, SpecError};

pub mod merge;
pub mod shard_dir;

/// A shard `i/N` (1 ≤ i ≤ N).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Index, from 1.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// Whether case `k` (from 0) belongs to this shard.
    pub fn holds(self, k: usize) -> bool {
        k % self.count == self.index - 1
    }

    /// How many of `total` cases the shard holds.
    pub fn cases_of(self, total: usize) -> usize {
        total / self.count + usize::from(total % self.count >= self.index)
    }
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("`{s}`: expected i/N with 1 ≤ i ≤ N, e.g. 2/4");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || count == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

fn relative(base: &Path, p: &str) -> PathBuf {
    let p = Path::new(p);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.parent().unwrap_or(Path::new(".")).join(p)
    }
}

fn case_line(
    k: usize,
    o: &Overrides,
    outcome: Result<serde_json::Map<String, Value>, String>,
) -> Value {
    let mut v = json!({
        "case": k,
        "speed_mps": o.speed,
        "mu": o.mu,
        "mass_scale": o.mass_scale,
        "delay_s": o.delay,
        "seed": o.seed,
    });
    match outcome {
        Ok(m) => v["metrics"] = Value::Object(m),
        Err(e) => v["error"] = json!(e),
    }
    v
}

/// Runs the subcommand.
#[allow(clippy::too_many_arguments)] // one per command-line option
pub fn run(
    spec_path: &Path,
    design: Option<&Path>,
    shard: Option<Shard>,
    out: &Path,
    json: bool,
    jsonl: bool,
    quiet: bool,
    allow_uncertified: bool,
) -> Result<ExitCode, CliError> {
    let spec: CampaignSpec = read_toml(spec_path)?;
    let cases = spec.sweep.cases().map_err(in_file(spec_path))?;
    let scenario_path = relative(spec_path, &spec.scenario);
    let mut scenario: ScenarioSpec = read_toml(&scenario_path)?;
    if let Some(c) = &spec.channel {
        // Checked here so that its errors name the campaign file.
        c.resolve(None).map_err(in_file(spec_path))?;
        scenario.channel = Some(c.clone());
    }
    let design_path = design_path(spec_path, design, &spec)?;
    let guard = Guard::new(out, &[spec_path, &scenario_path, &design_path])?;
    guard.check_folder()?;
    let d = AnyDesign::read(&design_path)?;
    let integrity = crate::integrity::verify(&design_path, &d, allow_uncertified)?;
    let digest = campaign_digest(spec_path, &scenario_path, &design_path)?;
    let metric = match &spec.metric {
        Some(m) => m.clone(),
        None => d.recipe().campaign_metric(&d).into(),
    };
    let kind = d.recipe().campaign_kind(&d);
    // Every case must resolve before anything runs (bad input is exit 2).
    let selected: Vec<(usize, Overrides)> = cases
        .iter()
        .copied()
        .enumerate()
        .filter(|(k, _)| shard.is_none_or(|s| s.holds(*k)))
        .collect();
    let resolved = selected
        .iter()
        .map(|(k, o)| {
            scenario.resolve_with(o).map_err(|e| CliError::Spec {
                path: scenario_path.clone(),
                source: SpecError {
                    reason: format!("{} (campaign case {k})", e.reason),
                    ..e
                },
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let progress = crate::progress::bar(quiet, selected.len() as u64, "campaign");
    let lines: Vec<Value> = selected
        .par_iter()
        .zip(resolved.par_iter())
        .map(|((k, o), s)| {
            let outcome = run_design(s, &d, None, &RecipeOptions::default(), &design_path)
                .map(|c| c.metrics)
                .map_err(|e| e.to_string());
            progress.inc(1);
            let line = case_line(*k, o, outcome);
            if jsonl {
                use std::io::Write;
                let mut stdout = std::io::stdout().lock();
                let _ = writeln!(stdout, "{line}");
                let _ = stdout.flush();
            }
            line
        })
        .collect();
    progress.finish_and_clear();

    let summary =
        summarise(&metric, &lines, cases.len(), shard, &digest).ok_or_else(|| CliError::Spec {
            path: spec_path.to_path_buf(),
            source: SpecError::field(
                "metric",
                format!("\"{metric}\""),
                format!("not among the run metrics of a {kind} design"),
            ),
        })?;
    let run = json!({
        "command": "campaign",
        "campaign": spec_path.display().to_string(),
        "scenario": scenario_path.display().to_string(),
        "design": design_path.display().to_string(),
        "design_integrity": integrity.record(allow_uncertified),
        "software": software(),
    });
    let files = output_files(&lines, &summary, d.to_json_vec()?, &run)?;
    guard.write_folder("campaign", &files)?;
    print_summary(&summary, out, json, quiet || jsonl);
    Ok(ExitCode::SUCCESS)
}

/// The version that runs, as `run.json` records it.
fn software() -> String {
    format!("lpvev {}", env!("CARGO_PKG_VERSION"))
}

/// The files of a campaign folder, from its case lines (in case order) and
/// its summary: the same for a run and for a merge of shards.
fn output_files(
    lines: &[Value],
    summary: &Value,
    design: Vec<u8>,
    run: &Value,
) -> Result<Vec<(String, Vec<u8>)>, CliError> {
    let mut results = String::new();
    for l in lines {
        results.push_str(&serde_json::to_string(l)?);
        results.push('\n');
    }
    let metric = summary["metric"].as_str().unwrap_or_default();
    let mut files: Vec<(String, Vec<u8>)> = vec![
        ("results.jsonl".into(), results.into_bytes()),
        ("summary.json".into(), serde_json::to_vec_pretty(summary)?),
        ("design.json".into(), design),
        ("run.json".into(), serde_json::to_vec_pretty(run)?),
    ];
    files.extend(figure_files("summary", &summary_figure(metric, lines))?);
    Ok(files)
}

/// The summary on stdout: one JSON object with `--json`, else one line of
/// text unless `quiet`.
fn print_summary(summary: &Value, out: &Path, json: bool, quiet: bool) {
    if json {
        println!("{summary}");
    } else if !quiet {
        println!(
            "{} cases ({} failed); {}: min {}, max {}, mean {}; written to {}",
            summary["cases"],
            summary["failed"],
            summary["metric"].as_str().unwrap_or_default(),
            summary["min"],
            summary["max"],
            summary["mean"],
            out.display()
        );
    }
}

/// The identity of a campaign, which the shards of one campaign share:
/// the SHA-256 ([`crate::integrity::digest`]) of the canonical JSON of
/// `{"campaign": SPEC, "scenario": SCENARIO, "design": D}`, with the two
/// TOML files as parsed (so layout and comments do not count) and `D` the
/// digest of the design file's contents.
pub fn campaign_digest(
    spec_path: &Path,
    scenario_path: &Path,
    design_path: &Path,
) -> Result<String, CliError> {
    let toml_json = |p: &Path| -> Result<Value, CliError> {
        let v: toml::Value = crate::spec::parse_toml(p, &read_text(p)?)?;
        Ok(serde_json::to_value(v)?)
    };
    let design: Value =
        serde_json::from_str(&read_text(design_path)?).map_err(|e| CliError::Parse {
            path: design_path.to_path_buf(),
            message: e.to_string(),
        })?;
    Ok(crate::integrity::digest(&json!({
        "campaign": toml_json(spec_path)?,
        "scenario": toml_json(scenario_path)?,
        "design": crate::integrity::digest(&design),
    })))
}

/// The design file of a campaign: `--design`, or the spec's `design`
/// relative to the spec.
fn design_path(
    spec_path: &Path,
    design: Option<&Path>,
    spec: &CampaignSpec,
) -> Result<PathBuf, CliError> {
    Ok(match (design, &spec.design) {
        (Some(p), _) => p.to_path_buf(),
        (None, Some(p)) => relative(spec_path, p),
        (None, None) => {
            return Err(CliError::Spec {
                path: spec_path.to_path_buf(),
                source: SpecError::field(
                    "design",
                    "(missing)",
                    "give `design = \"design.json\"` or --design",
                ),
            })
        }
    })
}

/// `summary.json`: the metric's range and mean over the cases and the
/// worst case; `None` when no case reports the metric and not every case
/// failed (the metric is not one of the design's).
fn summarise(
    metric: &str,
    lines: &[Value],
    total_cases: usize,
    shard: Option<Shard>,
    digest: &str,
) -> Option<Value> {
    let values: Vec<(usize, f64)> = lines
        .iter()
        .filter_map(|l| {
            Some((
                l["case"].as_u64()? as usize,
                l["metrics"][&metric].as_f64()?,
            ))
        })
        .collect();
    let failed = lines.iter().filter(|l| l.get("error").is_some()).count();
    if values.is_empty() && failed < lines.len() {
        return None;
    }
    let worst = values
        .iter()
        .copied()
        .fold(None, |w: Option<(usize, f64)>, (k, v)| match w {
            Some((_, wv)) if wv >= v => w,
            _ => Some((k, v)),
        });
    let n = values.len().max(1) as f64;
    Some(json!({
        "metric": metric,
        "cases": lines.len(),
        "total_cases": total_cases,
        "shard": shard.map(|s| s.to_string()),
        "failed": failed,
        "min": values.iter().map(|v| v.1).fold(f64::INFINITY, f64::min),
        "max": values.iter().map(|v| v.1).fold(f64::NEG_INFINITY, f64::max),
        "mean": values.iter().map(|v| v.1).sum::<f64>() / n,
        "worst_case": worst.map(|w| w.0),
        "campaign_digest": digest,
    }))
}

/// The axis label of a metric: its name and the unit its suffix names
/// (`beta_error_rms_rad` → `[rad]`), `[-]` for a count or a ratio.
fn metric_axis_label(metric: &str) -> String {
    const SUFFIXES: [(&str, &str); 10] = [
        ("_radps", "rad/s"),
        ("_rad", "rad"),
        ("_mps2", "m/s²"),
        ("_mps", "m/s"),
        ("_nm", "N·m"),
        ("_1ps", "1/s"),
        ("_deg", "deg"),
        ("_m", "m"),
        ("_s", "s"),
        ("_n", "N"),
    ];
    let unit = SUFFIXES
        .iter()
        .find(|(suffix, _)| metric.ends_with(suffix))
        .map_or("-", |s| s.1);
    format!("{metric} [{unit}]")
}

/// The metric against the speed, one series per (μ, mass scale, delay),
/// from the case lines alone (so a merge of shards draws the same figure).
fn summary_figure(metric: &str, lines: &[Value]) -> Figure {
    let mut groups: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for l in lines {
        let (Some(k), Some(v)) = (l["case"].as_u64(), l["metrics"][metric].as_f64()) else {
            continue;
        };
        let mut label = format!(
            "μ = {}, mass × {}",
            l["mu"].as_f64().map_or("spec".into(), |m| m.to_string()),
            l["mass_scale"]
                .as_f64()
                .map_or("1".into(), |m| m.to_string())
        );
        if let Some(d) = l["delay_s"].as_f64() {
            label.push_str(&format!(", τ ≤ {} ms", d * 1e3));
        }
        let x = l["speed_mps"].as_f64().map_or(k as f64, |v| v * 3.6);
        match groups.iter_mut().find(|g| g.0 == label) {
            Some(g) => g.1.push((x, v)),
            None => groups.push((label, vec![(x, v)])),
        }
    }
    let mut panel = Panel::new(
        "speed [km/h] (case index without a speed axis)",
        metric_axis_label(metric),
    )
    .title(format!("{metric} over the sweep (every seed)"));
    for (label, pts) in groups {
        panel = panel.series(Series::points(label, pts));
    }
    Figure::new("campaign summary").panel(panel)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_summary_axis_names_the_metric_unit() {
        assert_eq!(
            metric_axis_label("beta_error_rms_rad"),
            "beta_error_rms_rad [rad]"
        );
        assert_eq!(
            metric_axis_label("r_error_rms_radps"),
            "r_error_rms_radps [rad/s]"
        );
        assert_eq!(metric_axis_label("rt_errors"), "rt_errors [-]");
        let fig = summary_figure("max_abs_ay_mps2", &[]);
        assert!(fig.axes_without_unit().is_empty());
        assert!(fig.panels[0].y_label.ends_with("[m/s²]"));
    }
}
