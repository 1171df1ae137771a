//! Every command of `rgoal`: each turns its arguments into the library's config structs, calls the
//! library, and writes or prints what it returns.
//!
//! The commands are grouped by what they work on: `runs.rs` (one agent or map), `sweeps.rs`,
//! `figures.rs` and `analysis.rs`, and `shell.rs` (the completion scripts and the manual page); this file
//! dispatches and holds what several of them share.

mod analysis;
mod figures;
mod runs;
mod shell;
mod sweeps;

use crate::cli::args::*;
use crate::cli::error::Error;
use rgoal::base::ConfigError;
use rgoal::base::available_memory_bytes;
use rgoal::run::{RunConfig, RunSeed, check_memory};
use rgoal::world::Maze;

use analysis::{cmd_agree, cmd_compare, cmd_coverage};
use figures::{cmd_maze, cmd_plot, cmd_route};
use runs::{cmd_genmap, cmd_run, cmd_throughput};
use sweeps::{cmd_merge, cmd_reproduce, cmd_sweep};

/// Runs one command.
pub(crate) fn dispatch(command: Command) -> Result<(), Error> {
    match command {
        Command::Run(args) => cmd_run(args),
        Command::Sweep(args) => cmd_sweep(args),
        Command::Merge(args) => cmd_merge(args),
        Command::Reproduce(args) => cmd_reproduce(args),
        Command::Plot(args) => cmd_plot(args),
        Command::Report(args) => crate::cli::report::cmd_report(args),
        Command::Maze(args) => cmd_maze(args),
        Command::Route(args) => cmd_route(args),
        Command::Throughput(args) => cmd_throughput(args),
        Command::Genmap(args) => cmd_genmap(args),
        Command::Coverage(args) => cmd_coverage(args),
        Command::Compare(args) => cmd_compare(args),
        Command::Agree(args) => cmd_agree(args),
        Command::Completions(args) => shell::cmd_completions(args),
        Command::Man(args) => shell::cmd_man(args),
    }
}

impl ParamArgs {
    /// The run config of these flags, checked, with the map it is checked against, refused if `agents`
    /// Q tables of it would not fit in memory.
    fn load(&self, agents: u64) -> Result<(RunConfig, Maze), Error> {
        let config = self.params.0.clone();
        config.validate().map_err(ConfigError::as_flag)?;
        let maze = Maze::load(&self.map)?;
        config.validate_for(&maze).map_err(ConfigError::as_flag)?;
        check_memory(&maze, &self.map, agents, available_memory_bytes(), config.method)?;
        Ok((config, maze))
    }

    fn seed(&self) -> RunSeed {
        RunSeed {
            base: self.base_seed,
            index: self.seed,
        }
    }
}

/// The command line as typed, for manifests.
fn command_line() -> String {
    // The arguments as the OS gives them: a name that is not UTF-8 (`out\xFF`) is a valid path, and it is
    // written here with its bad bytes replaced, for the manifest's record (never parsed back).
    std::env::args_os()
        .map(|a| {
            let text = a.to_string_lossy().into_owned();
            if text.contains(char::is_whitespace) || a.to_str().is_none() {
                format!("{text:?}")
            } else {
                text
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}
