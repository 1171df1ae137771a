//! The `rgoal` command line.
//!
//! Design: these are the binary's modules, not the library's: `src/main.rs` only calls [`main`], and
//! everything here reaches the library through its public API, as any user of it would. This module
//! turns arguments into the library's config structs, calls the library, and writes what it returns;
//! the logic lives in the library's layers. The flags of the run parameters are not written here: `run_flags` makes one per
//! entry of the parameters' declaration (`run/params.rs`), under the parameter's name with dashes
//! (`--call-cost` is `call_cost`) and with its default, so a parameter is declared in one place.
//! Errors go to stderr as one line that names the culprit (file:line:column, flag, key or path) and
//! says how to fix it; [`error`] maps each to its exit status: 2 for bad input, 1 for any other
//! failure, 130 after Ctrl-C. clap prints help and its own refusals, also with status 2.
//! The library draws nothing: a sweep's progress comes to `progress`, which draws indicatif's bar.

mod args;
mod choices;
mod commands;
#[cfg(test)]
mod doc_commands;
mod error;
mod output;
mod progress;
mod report;
mod run_flags;
mod sweep_dirs;

use std::process::ExitCode;

use clap::Parser;

use error::{EXIT_OK, Error};

/// Parses the command line, runs the command, reports an error on stderr, and returns the exit status.
pub(crate) fn main() -> ExitCode {
    let cli = args::Cli::parse();
    rgoal::base::interrupt::install_handler();
    let done = args::check_environment()
        .map_err(Error::from)
        .and_then(|()| commands::dispatch(cli.command));
    match done {
        Ok(()) => ExitCode::from(EXIT_OK),
        Err(e) => {
            // If stderr is gone too, the exit status is all that is left to tell.
            let _ = output::print_note(&format!("error: {e}"));
            ExitCode::from(e.exit_code())
        }
    }
}
