//! The clap arguments of every command, a file per group of commands as in `commands/`: `runs` (run,
//! route, throughput, maze, genmap), `sweeps` (sweep, merge, reproduce, report), `analysis` (plot,
//! compare, agree, coverage), `shell` (completions, man), and `values`, the parsers and limits of the
//! flags' values. The run parameters' flags are not written here: they come from the parameters'
//! declaration (see [`super::run_flags`]).

mod analysis;
mod runs;
mod shell;
mod sweeps;
mod values;

use clap::{Parser, Subcommand};

use values::*;

pub(crate) use analysis::*;
pub(crate) use runs::*;
pub(crate) use shell::*;
pub(crate) use sweeps::*;

#[derive(Parser)]
#[command(
    name = "rgoal",
    version,
    about = "RGoal: hierarchical RL with recursive subroutine calls (ICANN 2019)"
)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub(crate) enum Command {
    /// Train one agent on a maze and print its score.
    Run(RunArgs),
    /// Run every (grid point, seed) of a TOML config in parallel; resumes when run again on the same DIR.
    Sweep(SweepArgs),
    /// Join the directories of a sharded sweep into one, byte-identical to an unsharded sweep.
    Merge(MergeArgs),
    /// Run the registered experiments (by default the paper's Figs. 5-7 and the comparisons beside them;
    /// with --all every study) in one work queue, and draw their figures, the report and the probes.
    Reproduce(ReproduceArgs),
    /// Draw a figure of sweep directories from their files, without running anything: learning curves,
    /// final scores, heat maps, effects.
    Plot(PlotArgs),
    /// Draw a map with its numbered landmarks.
    Maze(MazeArgs),
    /// Train an agent, then draw its greedy route from one landmark to another with its calls.
    Route(RouteArgs),
    /// Time N independent agents of M real steps each and print real steps per second.
    Throughput(ThroughputArgs),
    /// Generate a seeded random maze (for scaling experiments) and write it as a map file.
    Genmap(GenmapArgs),
    /// Measure how often each "95%" interval holds the truth: on simulated seeds, or a large sweep's.
    Coverage(CoverageArgs),
    /// Compare the values of one axis of a sweep: mean, IQM and probability of improvement.
    Compare(CompareArgs),
    /// Whether two runs of the same sweep agree within their intervals (after a change of arithmetic).
    Agree(AgreeArgs),
    /// Write one self-contained HTML page of sweep directories: grid, runs, curves, metrics, comparisons.
    Report(ReportArgs),
    /// Print a shell completion script: `source <(rgoal completions bash)`, or save it where the shell
    /// loads completions from.
    Completions(CompletionsArgs),
    /// Print rgoal's manual page, or one command's (roff): `rgoal man > rgoal.1`, `rgoal man sweep | man -l -`.
    Man(ManArgs),
}

/// Refuses an environment that would make rgoal misbehave before any work: a `RAYON_NUM_THREADS` above
/// the cap of `--threads` (rayon would spawn that many threads for the pools that take its default),
/// or one rayon cannot read (it would silently use every core instead).
pub(crate) fn check_environment() -> Result<(), rgoal::base::ConfigError> {
    rgoal::policy::isa::LaneWidth::from_env().map_err(|m| rgoal::base::ConfigError::new("RGOAL_LANES", m))?;
    let bad = |m: String| rgoal::base::ConfigError::new("RAYON_NUM_THREADS", m);
    let Some(value) = std::env::var_os("RAYON_NUM_THREADS") else {
        return Ok(());
    };
    let text = value.to_string_lossy();
    match text.trim().parse::<usize>() {
        Ok(n) if n <= MAX_THREADS => Ok(()),
        Ok(n) => Err(bad(format!(
            "must be at most {MAX_THREADS}, as --threads, got {n}; unset it or give --threads"
        ))),
        Err(_) => Err(bad(format!(
            "expected a whole number of threads (0 for every core), got {text:?}; unset it or give --threads"
        ))),
    }
}
