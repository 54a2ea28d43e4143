//! `lpvev`: the command line of the lpvev workspace.
//!
//! ```text
//! lpvev sdp FILE.dat-s [--json] [--backend builtin|clarabel] [--verbose]
//! lpvev reproduce all|list|NAME [--out DIR]
//! lpvev norm SYSTEM.json [--json]
//! ```
//!
//! Exit codes: 0 on success (a solved SDP file whatever its status), 1 when
//! a reproduced experiment fails its acceptance check, 2 on bad input.

mod backend;
mod error;
mod norm;
mod reproduce;
mod sdp;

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
        /// Folder the reports are written to (replaced as a whole).
        #[arg(long, default_value = "report")]
        out: PathBuf,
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Sdp {
            file,
            json,
            backend,
            verbose,
        } => sdp::run(&file, json, backend, verbose),
        Command::Reproduce { what, out } => reproduce::run(&what, &out),
        Command::Norm { file, json } => Ok(norm::run(&file, json)),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
