//! The arguments of the commands that train one agent or make a map: `run`, `route`, `throughput`,
//! `maze`, `genmap`.

use std::path::PathBuf;

use clap::Args;

use super::super::run_flags::RunFlags;
use super::values::*;
use rgoal::run::record::GreedyPairs;
use rgoal::run::{BATCH, DEFAULT_BASE_SEED};

/// The map, the seed and every run parameter: the flags of `rgoal run`, shared by the commands that
/// train an agent.
#[derive(Args)]
pub(crate) struct ParamArgs {
    /// The map file (its format: docs/architecture.md, "Maps").
    #[arg(long)]
    pub map: PathBuf,
    /// The seed index: run K of a sweep with the same parameters and base seed.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true)]
    pub seed: u64,
    /// The base seed (the sweep's default unless changed).
    #[arg(long, default_value_t = DEFAULT_BASE_SEED, allow_negative_numbers = true)]
    pub base_seed: u64,
    #[command(flatten)]
    pub params: RunFlags,
}

#[derive(Args)]
pub(crate) struct RunArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// Write the score windows here as CSV: phase,step,episodes,episodes_per_step.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also score the learned policy greedily (no exploration, no learning) at the end and when the main
    /// phase begins: over N (start, goal) pairs, or all of them.
    #[arg(long, value_name = "N|all", value_parser = greedy_pairs)]
    pub greedy: Option<GreedyPairs>,
    /// Print exactly one JSON object on stdout instead of the human summary.
    #[arg(long)]
    pub json: bool,
}

/// `--greedy`: a number of pairs (1 to 1,000,000) or `all`.
fn greedy_pairs(text: &str) -> Result<GreedyPairs, String> {
    match text {
        "all" => Ok(GreedyPairs::All),
        n => match n.parse::<u64>() {
            Ok(n @ 1..=1_000_000) => Ok(GreedyPairs::Sample(n)),
            _ => Err(format!(
                "{text:?} is neither a number of pairs from 1 to 1000000 nor all"
            )),
        },
    }
}

#[derive(Args)]
pub(crate) struct RouteArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// The start landmark (numbered in reading order from 0).
    #[arg(long)]
    pub from: u32,
    /// The goal landmark.
    #[arg(long)]
    pub to: u32,
    /// The greedy route's step cap (at most 10,000,000).
    #[arg(long, default_value_t = 10_000, value_parser = route_steps)]
    pub max_route_steps: u64,
    /// Where to write the picture.
    #[arg(long, default_value = "route.png")]
    pub out: PathBuf,
}

#[derive(Args)]
pub(crate) struct ThroughputArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// Independent agents (seed indices 0..N); default: 2 per thread.
    #[arg(long, value_parser = agent_count)]
    pub agents: Option<u64>,
    /// Worker threads (default: RAYON_NUM_THREADS, else every core).
    #[arg(long, value_parser = thread_count)]
    pub threads: Option<usize>,
    /// Time the plain reference implementation instead of the fast kernel.
    #[arg(long)]
    pub reference: bool,
    /// Agents interleaved on each thread (1: one at a time).
    #[arg(long, default_value_t = BATCH, value_parser = batch_size)]
    pub batch: usize,
    /// Print exactly one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args)]
pub(crate) struct MazeArgs {
    /// The map file to draw (`#` wall, `.` floor, `m` landmark).
    #[arg(long)]
    pub map: PathBuf,
    /// Where to write the picture.
    #[arg(long, default_value = "maze.png")]
    pub out: PathBuf,
}

#[derive(Args)]
pub(crate) struct GenmapArgs {
    /// The maze's width in cells, its outer wall included.
    #[arg(long)]
    pub width: u32,
    /// The maze's height in cells, its outer wall included.
    #[arg(long)]
    pub height: u32,
    /// How many landmarks to place (at least 2), each able to reach every other.
    #[arg(long)]
    pub landmarks: u32,
    /// The side of a room in cells, walls included.
    #[arg(long, default_value_t = 10, allow_negative_numbers = true)]
    pub room: u32,
    /// The fraction of the room interiors turned into short wall stubs.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub wall_density: f64,
    /// The generator's seed: the same seed and sizes give the same maze on every machine.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true)]
    pub seed: u64,
    /// Where to write the map (stdout if absent).
    #[arg(long)]
    pub out: Option<PathBuf>,
}
