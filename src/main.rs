//! The `rgoal` command line.
//!
//! Design: this file only turns arguments into the library's config structs, calls the library, and
//! writes what it returns. Every flag of `rgoal run` is a field of [`rgoal::run::RunConfig`] under the
//! same name with dashes (`--call-cost` is `call_cost`), and its default is read from
//! `RunConfig::default()`, so the paper's values live in one place. Errors go to stderr as one line that
//! names the culprit; the exit status is 2 for bad input (flags, map, paths) and 1 for any other failure.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Args, Parser, Subcommand};

use rgoal::env::Env;
use rgoal::error::{ConfigError, Error};
use rgoal::mapgen::{MapSpec, generate};
use rgoal::maze::{Landmark, Maze};
use rgoal::record::run_record;
use rgoal::report::{RunSummary, windows_csv};
use rgoal::reproduce::{ReproduceOptions, render_sweep_dir, reproduce};
use rgoal::run::{RunConfig, RunError, RunSeed};
use rgoal::seed::DEFAULT_BASE_SEED;
use rgoal::sweep::config::SweepSpec;
use rgoal::sweep::{Shard, SweepOptions, merge, sweep};
use rgoal::sys::write_file;
use rgoal::throughput::{Engine, throughput};
use rgoal::variant::{BetaSchedule, Policy, Start, Target, Value};

#[derive(Parser)]
#[command(
    name = "rgoal",
    version,
    about = "RGoal: hierarchical RL with recursive subroutine calls (ICANN 2019)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Train one agent on a maze and print its score.
    Run(RunArgs),
    /// Run every (grid point, seed) of a TOML config in parallel; resumes when run again on the same DIR.
    Sweep(SweepArgs),
    /// Join the directories of a sharded sweep into one, byte-identical to an unsharded sweep.
    Merge(MergeArgs),
    /// Run the paper's three experiments and draw their figures, the maze and a route.
    Reproduce(ReproduceArgs),
    /// Redraw the learning curves of a sweep directory from its CSV files, without running anything.
    Plot(PlotArgs),
    /// Draw a map with its numbered landmarks.
    Maze(MazeArgs),
    /// Train an agent, then draw its greedy route from one landmark to another with its calls.
    Route(RouteArgs),
    /// Time N independent agents of M real steps each and print real steps per second.
    Throughput(ThroughputArgs),
    /// Generate a seeded random maze (for scaling experiments) and write it as a map file.
    Genmap(GenmapArgs),
}

#[derive(Args)]
struct SweepArgs {
    /// The sweep config (TOML): every `rgoal run` parameter is a key; a list makes it a grid axis.
    #[arg(long)]
    config: PathBuf,
    /// The output directory (created if needed; an existing sweep there is resumed).
    #[arg(long)]
    out: PathBuf,
    /// Worker threads (default: RAYON_NUM_THREADS, else every core).
    #[arg(long)]
    threads: Option<usize>,
    /// Run only shard K of N: the runs with run_id % N == K (K = a Slurm array task id).
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// No progress bar and no summary on stderr.
    #[arg(long)]
    quiet: bool,
    /// Stop at the first failed run (exit status 1).
    #[arg(long)]
    fail_fast: bool,
    /// Run at most this many of the remaining runs, then stop; running the command again resumes.
    #[arg(long)]
    limit: Option<u64>,
}

#[derive(Args)]
struct MergeArgs {
    /// The shard directories.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// The merged output directory.
    #[arg(long)]
    out: PathBuf,
}

#[derive(Args)]
struct ParamArgs {
    /// The map file (see the README for the format).
    #[arg(long)]
    map: PathBuf,
    /// S, the stack depth limit (0 = flat Sarsa; the paper's "unlimited" is 100).
    #[arg(long, default_value_t = RunConfig::default().depth, allow_negative_numbers = true)]
    depth: u32,
    /// T, thought episodes before each real episode of the main phase.
    #[arg(long, default_value_t = RunConfig::default().think, allow_negative_numbers = true)]
    think: u32,
    /// P, pre-training length in thousands of real steps.
    #[arg(long, default_value_t = RunConfig::default().pretrain, allow_negative_numbers = true)]
    pretrain: u64,
    /// Real steps in the run.
    #[arg(long, default_value_t = RunConfig::default().steps, allow_negative_numbers = true)]
    steps: u64,
    /// The seed index: run K of a sweep with the same parameters and base seed.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true)]
    seed: u64,
    /// The base seed (the sweep's default unless changed).
    #[arg(long, default_value_t = DEFAULT_BASE_SEED, allow_negative_numbers = true)]
    base_seed: u64,
    /// Softmax inverse temperature.
    #[arg(long, default_value_t = RunConfig::default().beta, allow_negative_numbers = true)]
    beta: f32,
    /// Learning rate, in (0, 1].
    #[arg(long, default_value_t = RunConfig::default().alpha, allow_negative_numbers = true)]
    alpha: f32,
    /// Rc, the reward of a subroutine call.
    #[arg(long, default_value_t = RunConfig::default().call_cost, allow_negative_numbers = true)]
    call_cost: f32,
    /// The width of the uniform noise in the initial Q values.
    #[arg(long, default_value_t = RunConfig::default().init_noise, allow_negative_numbers = true)]
    init_noise: f32,
    /// The initial Q value where s != g.
    #[arg(long, default_value_t = RunConfig::default().init_value, allow_negative_numbers = true)]
    init_value: f32,
    /// W, the score window in real steps.
    #[arg(long, default_value_t = RunConfig::default().bin, allow_negative_numbers = true)]
    bin: u64,
    /// Pre-training draws landmark pairs within this Euclidean distance.
    #[arg(long, default_value_t = RunConfig::default().near_distance, allow_negative_numbers = true)]
    near_distance: f64,
    /// Step cap per episode.
    #[arg(long, default_value_t = RunConfig::default().max_episode_steps, allow_negative_numbers = true)]
    max_episode_steps: u64,
    /// Virtual-transition (calls, returns, teleports) cap per episode.
    #[arg(long, default_value_t = RunConfig::default().max_episode_virtual, allow_negative_numbers = true)]
    max_episode_virtual: u64,
    /// Keep a stack of subgoals (the paper's RGoal); false is the stackless RGoal of its Sec. 2.1.
    #[arg(long, default_value_t = RunConfig::default().stack, action = clap::ArgAction::Set)]
    stack: bool,
    /// The policy: softmax or epsilon-greedy.
    #[arg(long, default_value_t = RunConfig::default().policy)]
    policy: Policy,
    /// The exploration rate of the epsilon-greedy policy, in [0, 1].
    #[arg(long, default_value_t = RunConfig::default().epsilon, allow_negative_numbers = true)]
    epsilon: f32,
    /// The update's target: sarsa, or q-learning (the largest Q of the next state).
    #[arg(long, default_value_t = RunConfig::default().target)]
    target: Target,
    /// The V term: the row's expectation under the policy, or its max.
    #[arg(long, default_value_t = RunConfig::default().value)]
    value: Value,
    /// Where main-phase episodes start: on a landmark, or anywhere on the floor.
    #[arg(long, default_value_t = RunConfig::default().start)]
    start: Start,
    /// How beta changes over the run: constant, linear or geometric from --beta to --beta-end.
    #[arg(long, default_value_t = RunConfig::default().beta_schedule)]
    beta_schedule: BetaSchedule,
    /// Beta at the end of the run under a linear or geometric schedule.
    #[arg(long, default_value_t = RunConfig::default().beta_end, allow_negative_numbers = true)]
    beta_end: f32,
}

#[derive(Args)]
struct RunArgs {
    #[command(flatten)]
    params: ParamArgs,
    /// Write the score windows here as CSV: phase,step,episodes,episodes_per_step.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print exactly one JSON object on stdout instead of the human summary.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct RouteArgs {
    #[command(flatten)]
    params: ParamArgs,
    /// The start landmark (numbered in reading order from 0).
    #[arg(long)]
    from: u32,
    /// The goal landmark.
    #[arg(long)]
    to: u32,
    /// The greedy route's step cap.
    #[arg(long, default_value_t = 10_000)]
    max_route_steps: u64,
    /// Where to write the picture.
    #[arg(long, default_value = "route.png")]
    out: PathBuf,
}

#[derive(Args)]
struct ThroughputArgs {
    #[command(flatten)]
    params: ParamArgs,
    /// Independent agents (seed indices 0..N); default: 2 per thread.
    #[arg(long)]
    agents: Option<u64>,
    /// Worker threads (default: RAYON_NUM_THREADS, else every core).
    #[arg(long)]
    threads: Option<usize>,
    /// Time the plain reference implementation instead of the fast kernel.
    #[arg(long)]
    reference: bool,
    /// Agents interleaved on each thread (1: one at a time).
    #[arg(long, default_value_t = rgoal::run::BATCH)]
    batch: usize,
    /// Print exactly one JSON object on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct MazeArgs {
    #[arg(long)]
    map: PathBuf,
    /// Where to write the picture.
    #[arg(long, default_value = "maze.png")]
    out: PathBuf,
}

#[derive(Args)]
struct PlotArgs {
    /// The sweep directory (its manifest.toml and summary.csv are read).
    dir: PathBuf,
    /// Where to write the figure (default DIR/curves.png).
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Args)]
struct ReproduceArgs {
    /// The output directory.
    #[arg(long, default_value = "results")]
    out: PathBuf,
    /// The same figures with fewer steps and seeds (the scripts/sweeps/*-quick.toml configs).
    #[arg(long)]
    quick: bool,
    /// Worker threads (default: RAYON_NUM_THREADS, else every core).
    #[arg(long)]
    threads: Option<usize>,
    /// Where the experiments' sweep configs are.
    #[arg(long, default_value = "scripts/sweeps")]
    configs: PathBuf,
    /// No progress bars and no summaries on stderr.
    #[arg(long)]
    quiet: bool,
    /// Run only these experiments, comma-separated (fig5, fig6, fig7, stackless, think-no-pretrain,
    /// beta-annealing, landmark-use).
    #[arg(long, value_delimiter = ',')]
    only: Option<Vec<String>>,
}

#[derive(Args)]
struct GenmapArgs {
    #[arg(long)]
    width: u32,
    #[arg(long)]
    height: u32,
    #[arg(long)]
    landmarks: u32,
    /// The side of a room in cells, walls included.
    #[arg(long, default_value_t = 10, allow_negative_numbers = true)]
    room: u32,
    /// The fraction of the room interiors turned into short wall stubs.
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    wall_density: f64,
    #[arg(long, default_value_t = 0, allow_negative_numbers = true)]
    seed: u64,
    /// Where to write the map (stdout if absent).
    #[arg(long)]
    out: Option<PathBuf>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    rgoal::interrupt::install_handler();
    let result = match cli.command {
        Command::Run(args) => cmd_run(args),
        Command::Sweep(args) => cmd_sweep(args),
        Command::Merge(args) => cmd_merge(args),
        Command::Reproduce(args) => cmd_reproduce(args),
        Command::Plot(args) => cmd_plot(args),
        Command::Maze(args) => cmd_maze(args),
        Command::Route(args) => cmd_route(args),
        Command::Throughput(args) => cmd_throughput(args),
        Command::Genmap(args) => cmd_genmap(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

/// Renames a config key to the flag the user typed: `call_cost` -> `--call-cost`.
fn as_flag(e: ConfigError) -> Error {
    Error::Config(ConfigError {
        key: format!("--{}", e.key.replace('_', "-")),
        message: e.message,
    })
}

/// Checks that an output file can be written before any work starts, so that an unwritable path is
/// refused at once; an existing file is left as it is until its replacement is complete.
fn check_output(path: &Path) -> Result<(), Error> {
    rgoal::sys::check_writable(path).map_err(|e| Error::Path {
        path: path.to_path_buf(),
        message: format!("cannot create the output file: {e}"),
    })
}

impl ParamArgs {
    /// The run config of these flags, checked, with the map it is checked against, refused if `agents`
    /// Q tables of it would not fit in memory.
    fn load(&self, agents: u64) -> Result<(RunConfig, Maze), Error> {
        let config = RunConfig {
            steps: self.steps,
            bin: self.bin,
            depth: self.depth,
            think: self.think,
            pretrain: self.pretrain,
            alpha: self.alpha,
            beta: self.beta,
            call_cost: self.call_cost,
            init_value: self.init_value,
            init_noise: self.init_noise,
            near_distance: self.near_distance,
            max_episode_steps: self.max_episode_steps,
            max_episode_virtual: self.max_episode_virtual,
            stack: self.stack,
            policy: self.policy,
            epsilon: self.epsilon,
            target: self.target,
            value: self.value,
            start: self.start,
            beta_schedule: self.beta_schedule,
            beta_end: self.beta_end,
        };
        config.validate().map_err(as_flag)?;
        let maze = Maze::load(&self.map)?;
        config.validate_for(&maze).map_err(as_flag)?;
        rgoal::run::check_memory(&maze, &self.map, agents, rgoal::sys::available_memory_bytes())?;
        Ok((config, maze))
    }

    fn seed(&self) -> RunSeed {
        RunSeed {
            base: self.base_seed,
            index: self.seed,
        }
    }
}

fn run_error(e: RunError) -> Error {
    match e {
        RunError::Config(e) => as_flag(e),
        RunError::Interrupted { step } => Error::Interrupted(format!("the run stopped after {step} real steps")),
        other => Error::Run(other),
    }
}

fn cmd_run(a: RunArgs) -> Result<(), Error> {
    let (config, maze) = a.params.load(1)?;
    if let Some(out) = &a.out {
        check_output(out)?;
    }

    let q_bytes = rgoal::kernel::Kernel::bytes_for(&maze) as usize;
    let env = Env::new(maze);
    let seed = a.params.seed();
    let t0 = Instant::now();
    let record = run_record(&env, &config, seed).map_err(run_error)?;
    let wall = t0.elapsed().as_secs_f64();
    let result = record.result;

    if let Some(out) = &a.out {
        write_file(out, &windows_csv(&result))?;
    }
    let summary = RunSummary::new(a.params.map.display().to_string(), config, seed, &result, q_bytes, wall);
    if a.json {
        println!("{}", summary.to_json());
    } else {
        print!("{}", summary.to_human());
    }
    Ok(())
}

fn cmd_genmap(a: GenmapArgs) -> Result<(), Error> {
    let spec = MapSpec {
        width: a.width,
        height: a.height,
        landmarks: a.landmarks,
        room: a.room,
        wall_density: a.wall_density,
        seed: a.seed,
    };
    let text = generate(&spec).map_err(as_flag)?;
    match a.out {
        Some(path) => {
            check_output(&path)?;
            write_file(&path, text.as_bytes())?;
        }
        None => print!("{text}"),
    }
    Ok(())
}

/// The command line as typed, for manifests.
fn command_line() -> String {
    std::env::args()
        .map(|a| {
            if a.contains(char::is_whitespace) {
                format!("{a:?}")
            } else {
                a
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn cmd_sweep(a: SweepArgs) -> Result<(), Error> {
    let shard = a.shard.as_deref().map(Shard::parse).transpose()?.unwrap_or(Shard::ALL);
    if a.threads == Some(0) {
        return Err(Error::Config(ConfigError::new("--threads", "must be at least 1")));
    }
    let spec = SweepSpec::load(&a.config)?;
    let opts = SweepOptions {
        out: a.out.clone(),
        threads: a.threads,
        shard,
        quiet: a.quiet,
        fail_fast: a.fail_fast,
        limit: a.limit,
        command: command_line(),
    };
    let report = sweep(&spec, &opts)?;
    if report.interrupted {
        return Err(Error::Interrupted(format!(
            "{} of {} runs are complete in {} ({} failed); resume with: {}",
            report.done_before + report.ran,
            report.runs_in_shard,
            a.out.display(),
            report.failed,
            opts.command
        )));
    }
    if !a.quiet {
        let rss = report
            .peak_rss_bytes
            .map_or("unknown".into(), |b| format!("{:.1} MiB", b as f64 / 1048576.0));
        eprintln!(
            "sweep: {} runs in this invocation ({} already done, {} of {} in shard {} now done, {} failed) in {:.2} s",
            report.ran,
            report.done_before,
            report.done_before + report.ran,
            report.runs_in_shard,
            shard.name(),
            report.failed,
            report.wall_seconds
        );
        eprintln!(
            "  {:.2} M real steps/s on {} threads, peak memory {rss}; files in {}",
            report.steps as f64 / report.wall_seconds.max(1e-9) / 1e6,
            report.threads,
            a.out.display()
        );
        if !report.complete {
            eprintln!("  incomplete: run the same command again to resume");
        }
    }
    if let Some(failure) = &report.first_failure {
        eprintln!("warning: {} run(s) failed; the first: {failure}", report.failed);
        if a.fail_fast {
            return Err(Error::Run(RunError::Failed(failure.clone())));
        }
    }
    Ok(())
}

fn cmd_merge(a: MergeArgs) -> Result<(), Error> {
    let report = merge(&a.dirs, &a.out, &command_line())?;
    eprintln!(
        "merge: {} of {} runs ({} failed) into {}",
        report.runs_done,
        report.runs_total,
        report.runs_failed,
        a.out.display()
    );
    if !report.missing.is_empty() {
        eprintln!(
            "warning: runs missing from every directory, among them: {:?}",
            report.missing
        );
    }
    Ok(())
}

fn cmd_reproduce(a: ReproduceArgs) -> Result<(), Error> {
    if a.threads == Some(0) {
        return Err(Error::Config(ConfigError::new("--threads", "must be at least 1")));
    }
    let opts = ReproduceOptions {
        out: a.out.clone(),
        quick: a.quick,
        threads: a.threads,
        configs: a.configs,
        quiet: a.quiet,
        command: command_line(),
        only: a.only,
    };
    let t0 = Instant::now();
    let reports = reproduce(&opts)?;
    if !a.quiet {
        for r in &reports {
            let s = &r.sweep;
            eprintln!(
                "{}: {} runs ({} run now, {} failed), {:.2} M real steps/s on {} threads; figure {}",
                r.name,
                s.runs_in_shard,
                s.ran,
                s.failed,
                s.steps as f64 / s.wall_seconds.max(1e-9) / 1e6,
                s.threads,
                r.figure.display()
            );
        }
        let heat_map = if opts.only.as_ref().is_none_or(|o| o.iter().any(|n| n == "landmark-use")) {
            format!("{}, ", a.out.join("landmark-use.png").display())
        } else {
            String::new()
        };
        eprintln!(
            "reproduce: done in {:.1} s; also {heat_map}{} and {}",
            t0.elapsed().as_secs_f64(),
            a.out.join("maze.png").display(),
            a.out.join("route.png").display()
        );
    }
    Ok(())
}

fn cmd_plot(a: PlotArgs) -> Result<(), Error> {
    let png = render_sweep_dir(&a.dir)?;
    let out = a.out.unwrap_or_else(|| a.dir.join("curves.png"));
    check_output(&out)?;
    write_file(&out, &png)?;
    eprintln!("wrote {}", out.display());
    Ok(())
}

fn cmd_maze(a: MazeArgs) -> Result<(), Error> {
    let maze = Maze::load(&a.map)?;
    check_output(&a.out)?;
    let title = format!(
        "{}: {} x {}, {} landmarks",
        a.map.display(),
        maze.width(),
        maze.height(),
        maze.n_landmarks()
    );
    write_file(&a.out, &rgoal::plot::render_maze(&maze, &title, None)?)?;
    eprintln!("wrote {}", a.out.display());
    Ok(())
}

fn cmd_route(a: RouteArgs) -> Result<(), Error> {
    let (config, maze) = a.params.load(1)?;
    for (flag, l) in [("--from", a.from), ("--to", a.to)] {
        if l as usize >= maze.n_landmarks() {
            return Err(Error::Config(ConfigError::new(
                flag,
                format!("the map has landmarks 0 to {}, got {l}", maze.n_landmarks() - 1),
            )));
        }
    }
    check_output(&a.out)?;
    let env = Env::new(maze);
    let q = rgoal::route::train(&env, &config, a.params.seed()).map_err(run_error)?;
    let trace = rgoal::route::greedy_route(
        &env,
        q,
        config.depth,
        config.stack,
        Landmark(a.from),
        Landmark(a.to),
        a.max_route_steps,
    );
    let variant = rgoal::report::describe_variant(&config).map_or(String::new(), |v| format!(", {v}"));
    let title = format!(
        "Greedy route after {:.1}M steps (S = {}, T = {}, P = {}{variant}): landmark {} to {}",
        config.steps as f64 / 1e6,
        config.depth,
        config.think,
        config.pretrain,
        a.from,
        a.to
    );
    write_file(&a.out, &rgoal::plot::render_maze(env.maze(), &title, Some(&trace))?)?;
    eprintln!(
        "route: {} in {} real steps with {} calls; wrote {}",
        if trace.reached {
            "reached the goal"
        } else {
            "did not reach the goal"
        },
        trace.steps,
        trace.calls.len(),
        a.out.display()
    );
    Ok(())
}

fn cmd_throughput(a: ThroughputArgs) -> Result<(), Error> {
    if a.threads == Some(0) {
        return Err(Error::Config(ConfigError::new("--threads", "must be at least 1")));
    }
    if a.agents == Some(0) {
        return Err(Error::Config(ConfigError::new("--agents", "must be at least 1")));
    }
    if a.batch == 0 {
        return Err(Error::Config(ConfigError::new("--batch", "must be at least 1")));
    }
    let threads = a.threads.unwrap_or_else(rayon::current_num_threads);
    let agents = a.agents.unwrap_or((2 * threads * a.batch) as u64);
    let (config, maze) = a.params.load(agents.min((threads * a.batch) as u64))?;
    let env = Env::new(maze);
    let engine = if a.reference { Engine::Reference } else { Engine::Kernel };
    let report = throughput(
        &env,
        &config,
        agents,
        Some(threads),
        engine,
        a.batch,
        a.params.base_seed,
    )
    .map_err(run_error)?;
    if a.json {
        println!("{}", serde_json::to_string(&report).expect("a report serialises"));
    } else {
        print!("{}", report.to_human());
    }
    Ok(())
}
