//! `lpvev`: the command line of the lpvev workspace, as a library: the
//! `lpvev` binary is [`run_command_line`], and [`api`] gives the same
//! commands to programs (the Python package in `python/` is built on it).
//!
//! ```text
//! lpvev sdp FILE.dat-s [--json] [--backend builtin|clarabel] [--verbose]
//! lpvev reproduce all|list|NAME [--out DIR]
//! lpvev norm SYSTEM.json [--json]
//! lpvev design SPEC.toml -o design.json
//! lpvev simulate SCENARIO.toml --design design.json [--observer obs.json] [--threshold J] [--warmup T] [--outside-range include|exclude] [--allow-uncertified] -o RUN/
//! lpvev replay LOG.csv --design design.json --map columns.toml [--threshold J] [--warmup T] [--outside-range include|exclude] [--allow-uncertified] -o RUN/
//! lpvev report RUN/
//! lpvev export design.json --c design.h | --rust design.rs
//! lpvev identify LOG.csv --map columns.toml --vehicle known.toml -o OUT/ [--validate LOG2.csv] [--relaxation-length fit|L] [--offset yaw-rate|lateral-acceleration|steering]
//! lpvev campaign CAMPAIGN.toml [--design design.json] [--shard i/N] [--jsonl] [--allow-uncertified] -o OUT/
//! lpvev campaign merge SHARD_DIR… -o OUT/ [--json]
//! ```
//!
//! `simulate`, `replay`, `campaign` and `export` verify the SHA-256 digest
//! and the certificate of every design file they read (`integrity`); an
//! edited, unsealed or failed design is refused (exit 2), and only the
//! study commands run it with `--allow-uncertified`.
//!
//! Exit codes: 0 on success (a solved SDP file whatever its status), 1 when
//! a reproduced experiment fails its acceptance check, a design's
//! certificate fails or a simulation stops, 2 on bad input (the message
//! names the file, the field and the value; no output is left behind).
//! `--quiet` hides progress bars and text; `--json` prints one JSON object
//! on stdout; progress goes to stderr only, and only to a terminal.

pub mod api;
mod backend;
mod campaign;
mod csv_log;
mod design;
mod error;
mod export;
mod fmu;
#[cfg(test)]
mod fuzz;
mod identify;
mod integrity;
mod lateral_acceleration;
mod matrix;
mod norm;
mod output_dir;
mod progress;
mod recipe;
mod replay;
mod report;
mod reproduce;
mod sdp;
mod simulate;
mod spec;
#[cfg(test)]
mod spec_tests;

// The design-file types and the sample-rate rule, at the paths the
// report reads them from.
use recipe::{design_file, sample_rate};

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::backend::Backend;

/// Design and certify gain-scheduled LPV observers and controllers for
/// electric vehicles; solve semidefinite programs.
#[derive(Parser, Debug)]
#[command(name = "lpvev", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// No progress bars and no text on stdout (errors still go to stderr).
    #[arg(long, short, global = true)]
    quiet: bool,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Solve a semidefinite program given in SDPA sparse format (.dat-s).
    Sdp {
        /// The problem file.
        file: PathBuf,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
        /// Which solver to use.
        #[arg(long, value_enum, default_value_t = Backend::Builtin)]
        backend: Backend,
        /// Print one line per solver iteration to stderr.
        #[arg(long)]
        verbose: bool,
    },
    /// Re-run experiments and write their reports: `all`, `list`, or one name.
    Reproduce {
        /// `all`, `list`, or the name of one experiment (see `list`).
        what: String,
        /// Folder the reports are written to (an lpvev output folder is replaced as a whole; any other non-empty folder is refused).
        #[arg(short, long, default_value = "report")]
        out: PathBuf,
        /// Fewer seeds and shorter sweeps (same checks and claims).
        #[arg(long)]
        quick: bool,
        /// Exit 1 also when a claim of the book is not reproduced (by
        /// default only a failed check of the software exits 1).
        #[arg(long)]
        strict: bool,
    },
    /// Design a certified gain-scheduled observer or state feedback from a
    /// TOML spec and write the design file.
    Design {
        /// The design spec (see examples/ch1_observer.toml).
        spec: PathBuf,
        /// The design file to write.
        #[arg(short, long)]
        out: PathBuf,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
        /// Also write every SDP the design solves, as the solver received
        /// it, to this folder (SDPA files and `solves.json` with each
        /// solve's time, status and objective), for timing other solvers
        /// on the same problems (bench/design_peers.py).
        #[arg(long, value_name = "DIR")]
        dump_sdp: Option<PathBuf>,
    },
    /// Run a design in closed loop with the nonlinear vehicle simulator.
    Simulate {
        /// The scenario (see examples/scenario_sine.toml).
        scenario: PathBuf,
        /// The design file.
        #[arg(long)]
        design: PathBuf,
        /// An observer design making a state feedback observer-based (M_z = K x̂).
        #[arg(long)]
        observer: Option<PathBuf>,
        /// The options of one recipe (see the recipe's module).
        #[command(flatten)]
        recipe: recipe::RecipeOptions,
        /// Run a design whose digest does not verify, that has no digest
        /// (an earlier lpvev) or whose certificate failed, for study: a
        /// warning on stderr, and run.json records it (export has no such
        /// option).
        #[arg(long)]
        allow_uncertified: bool,
        /// Whether the error metrics include the rows (steps) whose speed is
        /// outside the design's scheduling range, or ≤ 0; they are counted
        /// either way (crates/cli/SPECS.md).
        #[arg(long, value_enum, default_value_t = sample_rate::RangeMode::Include)]
        outside_range: sample_rate::RangeMode,
        /// The run folder to write (an lpvev output folder is replaced as a whole; any other non-empty folder is refused).
        #[arg(short, long)]
        out: PathBuf,
        /// Print the metrics as one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Run a design's observer on a recorded CSV log.
    Replay {
        /// The log.
        log: PathBuf,
        /// The design file (an observer or a fault_detector).
        #[arg(long)]
        design: PathBuf,
        /// The column map (see examples/replay_columns.toml).
        #[arg(long)]
        map: PathBuf,
        /// The options of one recipe (see the recipe's module).
        #[command(flatten)]
        recipe: recipe::RecipeOptions,
        /// Run a design whose digest does not verify, that has no digest
        /// (an earlier lpvev) or whose certificate failed, for study: a
        /// warning on stderr, and run.json records it (export has no such
        /// option).
        #[arg(long)]
        allow_uncertified: bool,
        /// Whether the error metrics include the rows (steps) whose speed is
        /// outside the design's scheduling range, or ≤ 0; they are counted
        /// either way (crates/cli/SPECS.md).
        #[arg(long, value_enum, default_value_t = sample_rate::RangeMode::Include)]
        outside_range: sample_rate::RangeMode,
        /// The run folder to write (an lpvev output folder is replaced as a whole; any other non-empty folder is refused).
        #[arg(short, long)]
        out: PathBuf,
        /// Print the metrics as one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Identify the cornering stiffnesses (and yaw inertia) of the
    /// single-track model on a recorded CSV log; writes a `[vehicle]` table.
    Identify(identify::Args),
    /// Write RUN/report.html (self-contained) for a run folder.
    Report {
        /// A folder written by simulate, replay or campaign.
        run: PathBuf,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Export gains and scheduling constants for an embedded target.
    Export {
        /// The design file.
        design: PathBuf,
        /// Write a C99 header with the constants and step functions.
        #[arg(long)]
        c: Option<PathBuf>,
        /// Write a Rust module using the lpvev-rt crate.
        #[arg(long)]
        rust: Option<PathBuf>,
        /// Write an FMI 2.0 co-simulation FMU (linux64 binary built with cc).
        #[arg(long)]
        fmu: Option<PathBuf>,
        /// The ECU task's sample period (`10ms`, `0.01 s`, `0.01`): the
        /// observer is discretised exactly per vertex at it and certified.
        #[arg(long, value_name = "PERIOD")]
        sample_period: Option<String>,
        /// With --sample-period: the largest accepted error of the blended
        /// vertex step against the exact step of the frozen observer
        /// (spectral norm over the speed range; default 0.1).
        #[arg(long, value_name = "E")]
        max_blend_error: Option<f64>,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Robustness sweep of a scenario (speed, μ, mass, delay, seeds) in
    /// parallel; `campaign merge` joins the folders of its shards.
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Campaign {
        /// `merge SHARD_DIR… -o OUT/`.
        #[command(subcommand)]
        action: Option<CampaignAction>,
        /// The campaign spec (see examples/campaign.toml).
        #[arg(required = true)]
        spec: Option<PathBuf>,
        /// The design file (overrides the spec's `design`).
        #[arg(long)]
        design: Option<PathBuf>,
        /// Run only shard i of N (cases k with k mod N = i − 1).
        #[arg(long)]
        shard: Option<campaign::Shard>,
        /// Run a design whose digest does not verify, that has no digest
        /// (an earlier lpvev) or whose certificate failed, for study: a
        /// warning on stderr, and run.json records it (export has no such
        /// option).
        #[arg(long)]
        allow_uncertified: bool,
        /// The output folder (an lpvev output folder is replaced as a whole; any other non-empty folder is refused).
        #[arg(short, long, required = true)]
        out: Option<PathBuf>,
        /// Print the summary as one JSON object.
        #[arg(long, conflicts_with = "jsonl")]
        json: bool,
        /// Stream one JSON line per case to stdout as it finishes.
        #[arg(long)]
        jsonl: bool,
    },
    /// Poles, H∞ and H2 norms of a continuous-time system given as JSON
    /// `{"a": [[..]], "b": [[..]], "c": [[..]], "d": [[..]]}`.
    Norm {
        /// The system file.
        file: PathBuf,
        /// Print one JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand, Debug)]
enum CampaignAction {
    /// Join the folders of the N shards of one campaign (`--shard i/N`)
    /// into the folder the unsharded run writes.
    Merge {
        /// The shard folders, in any order (every i of 1..=N once).
        #[arg(required = true, value_name = "SHARD_DIR")]
        shards: Vec<PathBuf>,
        /// The output folder (an lpvev output folder is replaced as a whole; any other non-empty folder is refused).
        #[arg(short, long)]
        out: PathBuf,
        /// Print the summary as one JSON object.
        #[arg(long)]
        json: bool,
    },
}

/// The `lpvev` command line: parses the process's arguments, runs the
/// command and returns its exit code (the errors printed to stderr).
pub fn run_command_line() -> ExitCode {
    let cli = Cli::parse();
    output_dir::install_signal_cleanup();
    let result = match cli.command {
        Command::Sdp {
            file,
            json,
            backend,
            verbose,
        } => sdp::run(&file, json, backend, verbose),
        Command::Reproduce {
            what,
            out,
            quick,
            strict,
        } => reproduce::run(
            &what,
            &out,
            &lpvev_apps::RunOptions { quick },
            cli.quiet,
            strict,
        ),
        Command::Norm { file, json } => Ok(norm::run(&file, json)),
        Command::Design {
            spec,
            out,
            json,
            dump_sdp,
        } => design::run(&spec, &out, dump_sdp.as_deref(), json, cli.quiet),
        Command::Simulate {
            scenario,
            design,
            observer,
            recipe,
            allow_uncertified,
            outside_range,
            out,
            json,
        } => simulate::run(
            &scenario,
            &design,
            observer.as_deref(),
            &out,
            simulate::RunArgs {
                recipe,
                outside_range,
            },
            json,
            cli.quiet,
            allow_uncertified,
        ),
        Command::Replay {
            log,
            design,
            map,
            recipe,
            allow_uncertified,
            outside_range,
            out,
            json,
        } => replay::run(
            &log,
            &design,
            &map,
            &out,
            simulate::RunArgs {
                recipe,
                outside_range,
            },
            json,
            cli.quiet,
            allow_uncertified,
        ),
        Command::Identify(args) => identify::run(&args, cli.quiet),
        Command::Report { run, json } => report::run(&run, json, cli.quiet),
        Command::Export {
            design,
            c,
            rust,
            fmu,
            sample_period,
            max_blend_error,
            json,
        } => export::run(
            &design,
            export::Outputs {
                c: c.as_deref(),
                rust: rust.as_deref(),
                fmu: fmu.as_deref(),
            },
            sample_period.as_deref(),
            max_blend_error,
            json,
            cli.quiet,
        ),
        Command::Campaign {
            action: Some(CampaignAction::Merge { shards, out, json }),
            ..
        } => campaign::merge::run(&shards, &out, json, cli.quiet),
        Command::Campaign {
            action: None,
            spec: Some(spec),
            design,
            shard,
            allow_uncertified,
            out: Some(out),
            json,
            jsonl,
        } => campaign::run(
            &spec,
            design.as_deref(),
            shard,
            &out,
            json,
            jsonl,
            cli.quiet,
            allow_uncertified,
        ),
        Command::Campaign { .. } => Err(error::CliError::Usage(
            "campaign: give CAMPAIGN.toml and -o OUT/, or `campaign merge SHARD_DIR… -o OUT/`"
                .into(),
        )),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
