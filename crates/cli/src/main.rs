//! The `lpvev` binary: the command line of [`lpvev_cli`].

use std::process::ExitCode;

fn main() -> ExitCode {
    lpvev_cli::run_command_line()
}
