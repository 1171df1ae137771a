//! The clap arguments of every command. The run parameters' flags are not written here: they come
//! from the parameters' declaration (see [`super::run_flags`]).

use std::path::PathBuf;

use clap::builder::PossibleValuesParser;
use clap::{Args, Parser, Subcommand};

use super::choices::{EffectFlag, KindFlag, MapsFlag, XScaleFlag};
use super::run_flags::RunFlags;
use rgoal::run::record::GreedyPairs;
use rgoal::run::{BATCH, DEFAULT_BASE_SEED};
use rgoal::stats::MeanInterval;
use rgoal::study::compare::{Metric, RESAMPLES};
use rgoal::study::reproduce::known_experiments;
use rgoal::sweep::Shard;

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

#[derive(Args)]
pub(crate) struct ManArgs {
    /// The command whose page to print (rgoal-COMMAND(1), every flag); rgoal's own page lists them all.
    pub command: Option<String>,
}

#[derive(Args)]
pub(crate) struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

#[derive(Args)]
pub(crate) struct ReportArgs {
    /// The sweep directories (a section each, with a table of contents for several).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the page (default DIR/report.html for one directory, unless only --markdown is
    /// asked for): an .html file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also (or only) write the report as GitHub-flavoured Markdown: an .md file, its figures as SVG
    /// files in FILE-figures/ beside it.
    #[arg(long)]
    pub markdown: Option<PathBuf>,
    /// The metrics of each verdict and comparison, the headline first (instead of the config's [report]
    /// metrics; by default final and steps_to_half_main, or spans every run has where main phases
    /// differ): final, auc, steps_to_half, steps_to_half_main, normalized_final, greedy, greedy_main or
    /// mean:A-B.
    #[arg(long, value_name = "METRIC[,METRIC...]", value_delimiter = ',', value_parser = metric)]
    pub metric: Vec<Metric>,
    /// The axes compared with their baselines, in order (instead of the config's [report] by; by
    /// default every axis of the design).
    #[arg(long, value_name = "KEY[,KEY...]", value_delimiter = ',')]
    pub by: Vec<String>,
    /// Compare within each combination of these keys' values, as compare --within.
    #[arg(long, value_name = "KEY[,KEY...]", value_delimiter = ',')]
    pub within: Vec<String>,
    /// Also contrast each axis's effect between this key's values, as compare --contrast.
    #[arg(long, value_name = "KEY")]
    pub contrast: Option<String>,
}

#[derive(Args)]
pub(crate) struct SweepArgs {
    /// The sweep config (TOML): every `rgoal run` parameter is a key; a list makes it a grid axis.
    #[arg(long)]
    pub config: PathBuf,
    /// The output directory (created if needed; an existing sweep there is resumed).
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads (default: RAYON_NUM_THREADS, else every core).
    #[arg(long, value_parser = thread_count)]
    pub threads: Option<usize>,
    /// Run only shard K of N: the runs with run_id % N == K (K = a Slurm array task id).
    #[arg(long, value_name = "K/N", value_parser = shard)]
    pub shard: Option<Shard>,
    /// No progress bar and no summary on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Stop at the first failed run (exit status 1).
    #[arg(long)]
    pub fail_fast: bool,
    /// Run at most this many of the remaining runs, then stop; running the command again resumes.
    #[arg(long)]
    pub limit: Option<u64>,
    /// Resume past bad journal lines: keep every good line and rerun only the runs of the bad ones.
    #[arg(long)]
    pub repair: bool,
    /// Print exactly one JSON object on stdout when done (docs/runs-and-sweeps.md, "JSON output"); notes
    /// stay on stderr.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args)]
pub(crate) struct MergeArgs {
    /// The shard directories.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// The merged output directory: new, empty, or an earlier merge of the same sweep.
    #[arg(long)]
    pub out: PathBuf,
    /// Write the merge even if runs are missing from every directory (merging again with the missing
    /// shard completes it); without it, a merge with runs missing writes nothing and exits 1.
    #[arg(long)]
    pub allow_partial: bool,
    /// Print exactly one JSON object on stdout when done (docs/runs-and-sweeps.md, "JSON output"); notes
    /// stay on stderr.
    #[arg(long)]
    pub json: bool,
}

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
pub(crate) struct PlotArgs {
    /// The sweep directory (its manifest.toml and summary.csv are read); several directories of one
    /// study are drawn as one, their grids joined (then --out is needed).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Where to write the figure (default DIR/curves.png): a .png or an .svg file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Draw only the rows whose column KEY holds VALUE (as written in the CSV); repeatable.
    #[arg(long, value_name = "KEY=VALUE", value_parser = key_value)]
    pub filter: Vec<(String, String)>,
    /// A panel per value of this column, on shared axes.
    #[arg(long, value_name = "KEY")]
    pub facet: Option<String>,
    /// A row of panels per value of this column (with --col, a grid; --kind curves, final and effect).
    #[arg(long, value_name = "KEY", conflicts_with = "facet")]
    pub row: Option<String>,
    /// A column of panels per value of this column.
    #[arg(long, value_name = "KEY", conflicts_with = "facet")]
    pub col: Option<String>,
    /// The column whose value gives a line its colour, the same in every panel.
    #[arg(long, value_name = "KEY")]
    pub hue: Option<String>,
    /// The column whose value gives a line its dash pattern.
    #[arg(long, value_name = "KEY")]
    pub style: Option<String>,
    /// What to draw: learning curves, each run's final score against --x, a heat map over --x and --y,
    /// or the effect of --by against --x.
    #[arg(long, value_enum, default_value_t = KindFlag::Curves)]
    pub kind: KindFlag,
    /// The parameter along the x axis of --kind final, heatmap and effect.
    #[arg(long, value_name = "KEY")]
    pub x: Option<String>,
    /// The parameter along the y axis of --kind heatmap.
    #[arg(long, value_name = "KEY")]
    pub y: Option<String>,
    /// The per-run metric of --kind final, heatmap and effect: final, auc, steps_to_half,
    /// steps_to_half_main, normalized_final, or mean:A-B (episodes per step over main-phase steps
    /// [A, B), e.g. mean:0-500k).
    #[arg(long, default_value = "final", value_parser = metric)]
    pub metric: Metric,
    /// The figure's title, instead of the config's [plot] title (the seed count is added).
    #[arg(long)]
    pub title: Option<String>,
    /// The legend label of a series, instead of the config's [plot] legend: {key} becomes the series'
    /// value of key, e.g. "S = {depth}".
    #[arg(long, value_name = "TEMPLATE")]
    pub legend: Option<String>,
    /// The axis whose effect --kind effect draws (each value against --baseline).
    #[arg(long, value_name = "KEY")]
    pub by: Option<String>,
    /// The value of --by the others are compared with (default: the first in numeric order).
    #[arg(long)]
    pub baseline: Option<String>,
    /// The effect --kind effect draws: the ratio of the means or their difference.
    #[arg(long, value_enum, default_value_t = EffectFlag::Ratio)]
    pub effect: EffectFlag,
    /// What intervals over several maps resample: auto (generated maps are replicates, map files
    /// fixed), fixed or replicates.
    #[arg(long, value_enum, default_value_t = MapsFlag::Auto)]
    pub maps: MapsFlag,
    /// A logarithmic x axis (--kind final and effect; as --x-scale log).
    #[arg(long, conflicts_with = "x_scale")]
    pub log_x: bool,
    /// How the x axis of --kind final and effect places its values: categorical (each value that ran at
    /// its own tick, evenly apart: the default where they are not evenly spaced), linear (the default
    /// where they are) or log.
    #[arg(long, value_enum, value_name = "SCALE")]
    pub x_scale: Option<XScaleFlag>,
    /// A logarithmic y axis (--kind final and effect).
    #[arg(long)]
    pub log_y: bool,
    /// The 95% interval of the mean to draw (--kind curves and final), instead of the sweep's:
    /// student-t, percentile-bootstrap, bca-bootstrap or studentized-bootstrap (curves are recomputed
    /// from runs.csv).
    #[arg(long, value_name = "METHOD", value_parser = interval_method)]
    pub interval: Option<MeanInterval>,
    /// Under learning curves over layouts (maps as replicates), each layout's own curve as a thin line:
    /// the layout key, map_seed (or map).
    #[arg(long, value_name = "KEY")]
    pub units: Option<String>,
    /// Also write every number drawn to this .csv or .json file: panel, series, x, estimate, low, high, n.
    #[arg(long, value_name = "FILE")]
    pub data: Option<PathBuf>,
}

fn interval_method(text: &str) -> Result<MeanInterval, String> {
    MeanInterval::ALL.into_iter().find(|m| m.name() == text).ok_or_else(|| {
        let names: Vec<&str> = MeanInterval::ALL.iter().map(|m| m.name()).collect();
        format!("{text:?} is not an interval; the intervals are {}", names.join(", "))
    })
}

fn metric(text: &str) -> Result<Metric, String> {
    text.parse()
}

fn key_value(text: &str) -> Result<(String, String), String> {
    match text.split_once('=') {
        Some((k, v)) if !k.is_empty() => Ok((k.trim().to_string(), v.trim().to_string())),
        _ => Err(format!("expected KEY=VALUE such as depth=4, got {text:?}")),
    }
}

#[derive(Args)]
pub(crate) struct ReproduceArgs {
    /// The output directory.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// The same figures with fewer steps and seeds (the scripts/sweeps/*-quick.toml configs).
    #[arg(long)]
    pub quick: bool,
    /// Worker threads (default: RAYON_NUM_THREADS, else every core).
    #[arg(long, value_parser = thread_count)]
    pub threads: Option<usize>,
    /// Where the experiments' sweep configs are.
    #[arg(long, default_value = "scripts/sweeps")]
    pub configs: PathBuf,
    /// No progress bars and no summaries on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Run only these experiments, comma-separated.
    #[arg(long, value_delimiter = ',', value_parser = PossibleValuesParser::new(known_experiments()))]
    pub only: Option<Vec<String>>,
    /// Also run the studies beyond the paper (about 1.5 more minutes on 2 cores).
    #[arg(long, conflicts_with = "only")]
    pub all: bool,
    /// Print exactly one JSON object on stdout when done (docs/runs-and-sweeps.md, "JSON output"); notes
    /// stay on stderr.
    #[arg(long)]
    pub json: bool,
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

#[derive(Args)]
pub(crate) struct AgreeArgs {
    /// The sweep directory before the change (its metrics.csv, and summary.csv if it has one).
    pub old: PathBuf,
    /// The same sweep after the change.
    pub new: PathBuf,
    /// Print exactly one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args)]
pub(crate) struct CompareArgs {
    /// The sweep directory (its metrics.csv is read); several directories of one study are taken as
    /// one, their grids joined.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// The axis whose values are compared.
    #[arg(long, value_name = "KEY")]
    pub by: String,
    /// The per-run metric compared: final, auc, steps_to_half, steps_to_half_main, normalized_final, or
    /// mean:A-B (episodes per step over main-phase steps [A, B), e.g. mean:0-500k).
    #[arg(long, default_value = "final", value_parser = metric)]
    pub metric: Metric,
    /// The value the others are compared with (default: the first).
    #[arg(long)]
    pub baseline: Option<String>,
    /// Compare only the runs whose column KEY holds VALUE (as written in the CSV); repeatable.
    #[arg(long, value_name = "KEY=VALUE", value_parser = key_value)]
    pub filter: Vec<(String, String)>,
    /// One comparison per value of these columns (KEY or KEY,KEY...: one per combination of their
    /// values; one table, or one JSON group, each).
    #[arg(long, value_name = "KEY[,KEY...]", value_delimiter = ',')]
    pub within: Vec<String>,
    /// The interaction with this column: how the effect of each value (against the baseline) at each
    /// of its values differs from the effect at its first value (the difference of the differences, the
    /// ratio of the ratios), with intervals, in each stratum of --within.
    #[arg(long, value_name = "KEY")]
    pub contrast: Option<String>,
    /// Also write the numbers as a table a data frame takes: a row per stratum, value and statistic,
    /// each axis its own column, then baseline, metric, statistic, estimate, low, high, n_runs,
    /// n_baseline, n_maps, n_seeds, interval (a .csv file).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// What the intervals resample where runs pool several maps: auto (generated maps are replicates,
    /// map files fixed), fixed (runs within each map) or replicates (maps, then runs within them).
    #[arg(long, value_enum, default_value_t = MapsFlag::Auto)]
    pub maps: MapsFlag,
    /// Bootstrap resamples per interval (at most 100,000).
    #[arg(long, default_value_t = RESAMPLES, value_parser = resample_count)]
    pub resamples: usize,
    /// Print exactly one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Also draw the values' performance profiles (the fraction of runs above each score) to this
    /// .png or .svg file.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

#[derive(Args)]
pub(crate) struct CoverageArgs {
    /// A sweep directory with many seeds per grid point: its seeds' mean at a window is the truth.
    #[arg(required_unless_present = "simulated", conflicts_with = "simulated")]
    pub dir: Option<PathBuf>,
    /// Measure on simulated seeds from known populations instead.
    #[arg(long)]
    pub simulated: bool,
    /// The windows of the sweep to measure at, by the real step count at their end (not with --simulated).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "300000,2500000,3000000",
        conflicts_with = "simulated"
    )]
    pub steps: Vec<u64>,
    /// The seed counts to measure at (each 2 to 100,000).
    #[arg(long, value_delimiter = ',', default_value = "3,5,10,30", value_parser = seed_count)]
    pub sizes: Vec<usize>,
    /// The layout counts of the simulated study over generated maps (each 2 to 1,000; with --simulated),
    /// e.g. 2,3,4,6,10,20: every interval of a difference over layouts is measured at each.
    #[arg(long, value_delimiter = ',', default_value = "5", value_parser = layout_count, requires = "simulated")]
    pub maps: Vec<usize>,
    /// Samples (or subsets) per cell (at most 1,000,000).
    #[arg(long, default_value_t = 2000, value_parser = replication_count)]
    pub replications: usize,
    /// Bootstrap resamples per interval (at most 100,000).
    #[arg(long, default_value_t = 1000, value_parser = resample_count)]
    pub resamples: usize,
    /// Print exactly one JSON object on stdout when done (docs/runs-and-sweeps.md, "JSON output"); notes
    /// stay on stderr.
    #[arg(long)]
    pub json: bool,
}

/// A layout count of `coverage --maps`: 2 to 1,000.
fn layout_count(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(n) if (2..=1000).contains(&n) => Ok(n),
        _ => Err(format!("{text:?} is not a layout count from 2 to 1000")),
    }
}

/// The most seeds per sample of `coverage --sizes` (a sample is drawn from a pool twice its size).
const MAX_SIZE: usize = 100_000;
/// The most samples per cell of `coverage --replications`.
const MAX_REPLICATIONS: usize = 1_000_000;
/// The most steps of a greedy route (`route --max-route-steps`): the route's cells are kept for the
/// picture, 8 bytes a step.
const MAX_ROUTE_STEPS: u64 = 10_000_000;

fn seed_count(text: &str) -> Result<usize, String> {
    match text.trim().parse::<usize>() {
        Ok(n) if n < 2 => Err("an interval needs at least 2 seeds".into()),
        Ok(n) => at_most(n, MAX_SIZE),
        Err(_) => Err(format!("expected a whole number, got {text:?}")),
    }
}

fn replication_count(text: &str) -> Result<usize, String> {
    at_most(at_least_one(text)?, MAX_REPLICATIONS)
}

/// A bootstrap's resamples: at least 1 and at most a sweep's `bootstrap` limit.
fn resample_count(text: &str) -> Result<usize, String> {
    at_most(at_least_one(text)?, rgoal::sweep::MAX_BOOTSTRAP as usize)
}

/// Agents of `throughput`: at least 1 and at most a sweep's run limit.
fn agent_count(text: &str) -> Result<u64, String> {
    let n: u64 = at_least_one(text)?;
    if n > rgoal::sweep::MAX_RUNS {
        return Err(format!("must be at most {}, got {n}", rgoal::sweep::MAX_RUNS));
    }
    Ok(n)
}

fn route_steps(text: &str) -> Result<u64, String> {
    let n: u64 = at_least_one(text)?;
    if n > MAX_ROUTE_STEPS {
        return Err(format!("must be at most {MAX_ROUTE_STEPS}, got {n}"));
    }
    Ok(n)
}

/// Reads a count that must be at least 1 (threads, agents, a batch), so that 0 is refused by its flag.
fn at_least_one<T: std::str::FromStr + PartialEq + From<u8>>(text: &str) -> Result<T, String> {
    match text.trim().parse::<T>() {
        Ok(n) if n != T::from(0) => Ok(n),
        Ok(_) => Err("must be at least 1".into()),
        Err(_) => Err(format!("expected a whole number, got {text:?}")),
    }
}

/// The most worker threads accepted: far more than any machine's cores, far fewer than would exhaust it.
const MAX_THREADS: usize = 1024;
/// The most agents interleaved on a thread.
const MAX_BATCH: usize = 64;

/// `K/N`, read as a sweep's `shard` is.
fn shard(text: &str) -> Result<Shard, String> {
    text.parse::<Shard>().map_err(|e| e.message)
}

fn thread_count(text: &str) -> Result<usize, String> {
    at_most(at_least_one(text)?, MAX_THREADS)
}

fn batch_size(text: &str) -> Result<usize, String> {
    at_most(at_least_one(text)?, MAX_BATCH)
}

fn at_most(n: usize, max: usize) -> Result<usize, String> {
    if n > max {
        return Err(format!("must be at most {max}, got {n}"));
    }
    Ok(n)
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
