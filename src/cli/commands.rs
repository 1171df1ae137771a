//! Every command of `rgoal`: each turns its arguments into the library's config structs, calls the
//! library, and writes or prints what it returns.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::args::*;
use super::error::Error;
use super::output::{print_note, print_result, print_stdout};
use super::sweep_dirs::{sweep_dir, sweep_inputs};
use rgoal::base::ConfigError;
use rgoal::base::available_memory_bytes;
use rgoal::base::{check_output, write_file};
use rgoal::export::run::{RunSummary, windows_csv};
use rgoal::plot::Format;
use rgoal::plot::render_curves_as;
use rgoal::plot::render_maze;
use rgoal::run::record::run_record;
use rgoal::run::{RunConfig, RunSeed, agent_bytes, check_memory};
use rgoal::study::agree::agree;
use rgoal::study::compare::{CompareOptions, compare_dirs, compare_within};
use rgoal::study::coverage::{self, CoverageOptions};
use rgoal::study::drawn;
use rgoal::study::figure::{PlotOptions, plot_sweep_dirs};
use rgoal::study::reproduce::{ReproduceOptions, reproduce};
use rgoal::study::route::{greedy_route, train};
use rgoal::study::throughput::{Engine, throughput};
use rgoal::sweep::{MergeOptions, Shard, SweepOptions, SweepSpec, merge, sweep};
use rgoal::world::mapgen::{MapSpec, generate};
use rgoal::world::{Env, Landmark, Maze};

/// Runs one command.
pub(crate) fn dispatch(command: Command) -> Result<(), Error> {
    match command {
        Command::Run(args) => cmd_run(args),
        Command::Sweep(args) => cmd_sweep(args),
        Command::Merge(args) => cmd_merge(args),
        Command::Reproduce(args) => cmd_reproduce(args),
        Command::Plot(args) => cmd_plot(args),
        Command::Report(args) => super::report::cmd_report(args),
        Command::Maze(args) => cmd_maze(args),
        Command::Route(args) => cmd_route(args),
        Command::Throughput(args) => cmd_throughput(args),
        Command::Genmap(args) => cmd_genmap(args),
        Command::Coverage(args) => cmd_coverage(args),
        Command::Compare(args) => cmd_compare(args),
        Command::Agree(args) => cmd_agree(args),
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
        check_memory(&maze, &self.map, agents, available_memory_bytes())?;
        Ok((config, maze))
    }

    fn seed(&self) -> RunSeed {
        RunSeed {
            base: self.base_seed,
            index: self.seed,
        }
    }
}

fn cmd_run(args: RunArgs) -> Result<(), Error> {
    let (config, maze) = args.params.load(1)?;
    if let Some(out) = &args.out {
        check_output(out, &[&args.params.map])?;
    }

    let q_bytes = agent_bytes(&maze) as usize;
    let env = Env::new(maze);
    let seed = args.params.seed();
    let t0 = Instant::now();
    let record = run_record(&env, &config, seed)?;
    let wall = t0.elapsed().as_secs_f64();
    let result = record.result;

    if let Some(out) = &args.out {
        write_file(out, &windows_csv(&result))?;
    }
    let summary = RunSummary::new(
        args.params.map.display().to_string(),
        config,
        seed,
        &result,
        q_bytes,
        wall,
    );
    if args.json {
        print_stdout(&format!("{}\n", summary.to_json()))
    } else {
        print_stdout(&summary.to_human())
    }
}

fn cmd_genmap(args: GenmapArgs) -> Result<(), Error> {
    let spec = MapSpec {
        width: args.width,
        height: args.height,
        landmarks: args.landmarks,
        room: args.room,
        wall_density: args.wall_density,
        seed: args.seed,
    };
    let text = generate(&spec).map_err(ConfigError::as_flag)?;
    match args.out {
        Some(path) => {
            check_output(&path, &[])?;
            write_file(&path, text.as_bytes())?;
            Ok(())
        }
        None => print_stdout(&text),
    }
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

fn cmd_sweep(args: SweepArgs) -> Result<(), Error> {
    let shard = args
        .shard
        .as_deref()
        .map(str::parse::<Shard>)
        .transpose()
        .map_err(ConfigError::as_flag)?
        .unwrap_or(Shard::ALL);
    let spec = SweepSpec::load(&args.config)?;
    if !args.quiet {
        print_note(&format!(
            "sweep: {} runs ({} grid points x {} seeds), shard {}",
            spec.n_runs(),
            spec.n_points(),
            spec.seeds,
            shard
        ))?;
    }
    let opts = SweepOptions {
        out: args.out.clone(),
        threads: args.threads,
        shard,
        quiet: args.quiet,
        fail_fast: args.fail_fast,
        limit: args.limit,
        repair: args.repair,
        command: command_line(),
    };
    let report = sweep(&spec, &opts)?;
    if report.already_complete {
        if !args.quiet {
            print_note(&format!(
                "sweep: all {} runs of shard {} are already complete in {}; nothing to run, no file written \
                 (give another --out to run them again)",
                report.runs_in_shard,
                shard,
                args.out.display()
            ))?;
        }
        return Ok(());
    }
    if let (Some(kept), false) = (report.grown, args.quiet) {
        print_note(&format!(
            "grew the sweep in {}: kept its {kept} finished runs (renumbered for the new grid) and ran only the new ones",
            args.out.display()
        ))?;
    }
    note_repair_and_resummary(&report, args.quiet, &args.out)?;
    if report.interrupted {
        return Err(Error::Interrupted(format!(
            "{} of {} runs are complete in {} ({} failed); resume with: {}",
            report.done_before + report.ran,
            report.runs_in_shard,
            args.out.display(),
            report.failed,
            opts.command
        )));
    }
    if !args.quiet {
        let rss = report
            .peak_rss_bytes
            .map_or("unknown".into(), |b| format!("{:.1} MiB", b as f64 / 1048576.0));
        print_note(&format!(
            "sweep: {} runs in this invocation ({} already done, {} of {} in shard {} now done, {} failed) in {:.2} s",
            report.ran,
            report.done_before,
            report.done_before + report.ran,
            report.runs_in_shard,
            shard,
            report.failed,
            report.wall_seconds
        ))?;
        print_note(&format!(
            "  {:.2} M real steps/s on {} threads, peak memory {rss}; files in {}",
            report.steps as f64 / report.wall_seconds.max(1e-9) / 1e6,
            report.threads,
            args.out.display()
        ))?;
        if !report.complete {
            print_note("  incomplete: run the same command again to resume")?;
        }
    }
    if let Some(failure) = &report.first_failure {
        print_note(&format!(
            "warning: {} run(s) failed; the first: {failure}",
            report.failed
        ))?;
        if args.fail_fast {
            return Err(Error::FailFast(failure.clone()));
        }
    }
    Ok(())
}

/// The notes of a sweep whose journal `--repair` mended, or whose files were made again for a changed
/// summary.
fn note_repair_and_resummary(report: &rgoal::sweep::SweepReport, quiet: bool, out_dir: &Path) -> Result<(), Error> {
    if let Some((line, why)) = report.repaired.first() {
        let more = match report.repaired.len() {
            1 => String::new(),
            n => format!(" and {} more", n - 1),
        };
        print_note(&format!(
            "repaired the journal: dropped {} bad line(s) (line {line}: {why}{more}); a run they held is run \
             again like any run not done, and this invocation ran {} run(s)",
            report.repaired.len(),
            report.ran
        ))?;
    }
    if report.resummarised && !quiet {
        print_note(&format!(
            "sweep: all {} runs were already complete in {}; the config summarises or draws them otherwise \
             (interval, bootstrap or [plot]), so its files were made again from the journal (no run ran)",
            report.runs_in_shard,
            out_dir.display()
        ))?;
    }
    Ok(())
}

fn cmd_merge(args: MergeArgs) -> Result<(), Error> {
    let opts = MergeOptions {
        out: args.out.clone(),
        allow_partial: args.allow_partial,
        command: command_line(),
    };
    let report = merge(&args.dirs, &opts)?;
    if !report.written {
        return Err(Error::Incomplete(format!(
            "{} of {} runs are in no directory (among them {:?}); nothing was written: merge again when the \
             missing shards are there, or give --allow-partial to write what there is",
            report.missing, report.runs_total, report.missing_ids
        )));
    }
    print_note(&format!(
        "merge: {} of {} runs ({} failed) into {}",
        report.runs_done,
        report.runs_total,
        report.runs_failed,
        args.out.display()
    ))?;
    if report.missing > 0 {
        print_note(&format!(
            "warning: a partial merge: {} runs are in no directory, among them {:?}; merge this directory \
             again with the missing shards to complete it",
            report.missing, report.missing_ids
        ))?;
    }
    Ok(())
}

fn cmd_reproduce(args: ReproduceArgs) -> Result<(), Error> {
    let opts = ReproduceOptions {
        out: args.out.clone(),
        quick: args.quick,
        threads: args.threads,
        configs: args.configs,
        quiet: args.quiet,
        command: command_line(),
        only: args.only,
        all: args.all,
    };
    let t0 = Instant::now();
    let report = reproduce(&opts)?;
    // The page of everything the directory holds, beside its figures.
    let page = opts.out.join("report.html");
    write_file(
        &page,
        rgoal::report::html(&rgoal::report::reproduction(&opts.out, &opts.configs)?).as_bytes(),
    )?;
    if !args.quiet {
        for line in report.summary(&opts, t0.elapsed().as_secs_f64()) {
            print_note(&line)?;
        }
        print_note(&format!("report: {}", page.display()))?;
    }
    Ok(())
}

/// The format of a figure to write to `path`, given as `flag`: its extension's, or an error. Anything
/// else is refused before any work, rather than written as a PNG under another name.
fn figure_format(path: &Path, flag: &str) -> Result<Format, ConfigError> {
    Format::of(path).ok_or_else(|| {
        ConfigError::new(
            flag,
            format!(
                "{}: rgoal writes .png and .svg figures; give a file name ending in one of them",
                path.display()
            ),
        )
    })
}

/// Refuses a picture's path that does not end in `.png` before any work (the maze and route pictures
/// are PNG only), rather than writing a PNG under another name.
fn png_path(path: &Path, flag: &str) -> Result<(), ConfigError> {
    match Format::of(path) {
        Some(Format::Png) => Ok(()),
        _ => Err(ConfigError::new(
            flag,
            format!(
                "{}: this picture is written as PNG; give a file name ending in .png",
                path.display()
            ),
        )),
    }
}

fn cmd_plot(args: PlotArgs) -> Result<(), Error> {
    let inputs = sweep_inputs(&args.dirs)?;
    let png_path = match (&args.out, args.dirs.as_slice()) {
        (Some(out), _) => out.clone(),
        (None, [dir]) => dir.join("curves.png"),
        (None, _) => {
            return Err(ConfigError::new(
                "--out",
                "a figure of several directories needs --out FILE (it belongs to none of them)",
            )
            .into());
        }
    };
    let format = figure_format(&png_path, "--out")?;
    // The sweep directories' own files are this command's inputs and the record of the sweeps.
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    check_output(&png_path, &inputs)?;
    let data_format = match &args.data {
        Some(path) => {
            let mut taken = inputs.clone();
            taken.push(&png_path);
            check_output(path, &taken)?;
            Some(data_format(path)?)
        }
        None => None,
    };
    let opts = PlotOptions {
        filters: args.filter.clone(),
        facet: args.facet.clone(),
        kind: args.kind.into(),
        x: args.x.clone(),
        y: args.y.clone(),
        metric: args.metric,
        title: args.title.clone(),
        legend: args.legend.clone(),
        by: args.by.clone(),
        baseline: args.baseline.clone(),
        effect: args.effect.into(),
        maps: args.maps.into(),
        log_x: args.log_x,
        log_y: args.log_y,
        interval: args.interval,
    };
    let plotted = plot_sweep_dirs(&args.dirs, &opts)?;
    let bytes = plotted.figure.render(format)?;
    write_file(&png_path, &bytes)?;
    print_note(&format!("wrote {}", png_path.display()))?;
    if let (Some(path), Some(json)) = (&args.data, data_format) {
        let bytes = if json {
            drawn::to_json(&plotted.data)
        } else {
            drawn::to_csv(&plotted.data)
        };
        write_file(path, &bytes)?;
        print_note(&format!("wrote {} ({} points)", path.display(), plotted.data.len()))?;
    }
    Ok(())
}

/// Whether `--data FILE` is JSON (else CSV), by its extension.
fn data_format(path: &Path) -> Result<bool, ConfigError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("json") => Ok(true),
        Some("csv") => Ok(false),
        _ => Err(ConfigError::new(
            "--data",
            format!(
                "{} must end in .csv or .json (the format is chosen by the extension)",
                path.display()
            ),
        )),
    }
}

fn cmd_maze(args: MazeArgs) -> Result<(), Error> {
    let maze = Maze::load(&args.map)?;
    check_output(&args.out, &[&args.map])?;
    png_path(&args.out, "--out")?;
    let title = format!(
        "{}: {} x {}, {} landmarks",
        args.map.display(),
        maze.width(),
        maze.height(),
        maze.n_landmarks()
    );
    write_file(&args.out, &render_maze(&maze, &title, None)?)?;
    print_note(&format!("wrote {}", args.out.display()))?;
    Ok(())
}

fn cmd_route(args: RouteArgs) -> Result<(), Error> {
    let (config, maze) = args.params.load(1)?;
    for (flag, l) in [("--from", args.from), ("--to", args.to)] {
        if l as usize >= maze.n_landmarks() {
            return Err(Error::Config(ConfigError::new(
                flag,
                format!("the map has landmarks 0 to {}, got {l}", maze.n_landmarks() - 1),
            )));
        }
    }
    check_output(&args.out, &[&args.params.map])?;
    png_path(&args.out, "--out")?;
    let env = Env::new(maze);
    let q = train(&env, &config, args.params.seed())?;
    let trace = greedy_route(
        &env,
        q,
        config.depth,
        config.stack,
        Landmark(args.from),
        Landmark(args.to),
        args.max_route_steps,
    );
    let variant = config.describe_variant().map_or(String::new(), |v| format!(", {v}"));
    let title = format!(
        "Greedy route after {:.1}M steps (S = {}, T = {}, P = {}{variant}): landmark {} to {}",
        config.steps as f64 / 1e6,
        config.depth,
        config.think,
        config.pretrain,
        args.from,
        args.to
    );
    write_file(&args.out, &render_maze(env.maze(), &title, Some(&trace))?)?;
    print_note(&format!(
        "route: {} in {} real steps with {} calls; wrote {}",
        if trace.reached {
            "reached the goal"
        } else {
            "did not reach the goal"
        },
        trace.steps,
        trace.calls.len(),
        args.out.display()
    ))?;
    Ok(())
}

fn cmd_throughput(args: ThroughputArgs) -> Result<(), Error> {
    let threads = args.threads.unwrap_or_else(rayon::current_num_threads);
    let agents = args.agents.unwrap_or((2 * threads * args.batch) as u64);
    let (config, maze) = args.params.load(agents.min((threads * args.batch) as u64))?;
    let env = Env::new(maze);
    let engine = if args.reference {
        Engine::Reference
    } else {
        Engine::Kernel
    };
    let report = throughput(
        &env,
        &config,
        agents,
        Some(threads),
        engine,
        args.batch,
        args.params.base_seed,
    )?;
    print_result(args.json, &report, || report.to_human())
}

fn cmd_compare(args: CompareArgs) -> Result<(), Error> {
    let inputs = sweep_inputs(&args.dirs)?;
    let opts = CompareOptions {
        by: args.by.clone(),
        metric: args.metric,
        baseline: args.baseline.clone(),
        resamples: args.resamples,
        filters: args.filter.clone(),
        within: args.within.clone(),
        maps: args.maps.into(),
    };
    let plot = match &args.plot {
        Some(_) if args.within.is_some() => {
            return Err(ConfigError::new(
                "--plot",
                "draws the profiles of one comparison: give --filter KEY=VALUE instead of --within",
            )
            .into());
        }
        Some(_) if args.metric.lower_is_better() => {
            return Err(ConfigError::new(
                "--plot",
                "a performance profile is the fraction of runs above each score, for a higher-is-better metric: \
                 compare final, auc or normalized_final",
            )
            .into());
        }
        Some(path) => {
            let format = figure_format(path, "--plot")?;
            check_output(path, &inputs.iter().map(PathBuf::as_path).collect::<Vec<_>>())?;
            Some((path, format))
        }
        None => None,
    };
    if let Some(within) = &args.within {
        let groups = compare_within(&args.dirs, &opts)?;
        let json = serde_json::json!({ "within": within, "groups": groups });
        return print_result(args.json, &json, || {
            groups
                .iter()
                .map(|g| format!("{within} = {}:\n{}", g.value, g.comparison.to_human()))
                .collect::<Vec<_>>()
                .join("\n")
        });
    }
    let c = compare_dirs(&args.dirs, &opts)?;
    if let Some((path, format)) = plot {
        write_file(path, &render_curves_as(&c.profile_figure(args.resamples), format)?)?;
        print_note(&format!("wrote {}", path.display()))?;
    }
    print_result(args.json, &c, || c.to_human())
}

fn cmd_agree(args: AgreeArgs) -> Result<(), Error> {
    sweep_dir(&args.old)?;
    sweep_dir(&args.new)?;
    let agreement = agree(&args.old, &args.new)?;
    print_result(args.json, &agreement, || agreement.text(&args.old, &args.new))?;
    if agreement.agree {
        Ok(())
    } else {
        Err(Error::Disagree(format!(
            "{} and {} disagree beyond chance (see the table)",
            args.old.display(),
            args.new.display()
        )))
    }
}

fn cmd_coverage(args: CoverageArgs) -> Result<(), Error> {
    let opts = CoverageOptions {
        sizes: args.sizes.clone(),
        replications: args.replications,
        resamples: args.resamples,
        ..CoverageOptions::default()
    };
    let t0 = Instant::now();
    let cells = match &args.dir {
        Some(dir) => {
            sweep_dir(dir)?;
            coverage::real(dir, &args.steps, &opts)?
        }
        None => coverage::simulated(&opts),
    };
    print_stdout(&coverage::markdown(&cells, &args.sizes))?;
    print_note(&format!(
        "coverage: {} cells of {} replications in {:.1} s",
        cells.len(),
        args.replications,
        t0.elapsed().as_secs_f64()
    ))
}
