//! Every command of `rgoal`: each turns its arguments into the library's config structs, calls the
//! library, and writes or prints what it returns.

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::args::*;
use super::error::Error;
use super::output::{note, out, out_result};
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

fn cmd_run(a: RunArgs) -> Result<(), Error> {
    let (config, maze) = a.params.load(1)?;
    if let Some(out) = &a.out {
        check_output(out, &[&a.params.map])?;
    }

    let q_bytes = agent_bytes(&maze) as usize;
    let env = Env::new(maze);
    let seed = a.params.seed();
    let t0 = Instant::now();
    let record = run_record(&env, &config, seed)?;
    let wall = t0.elapsed().as_secs_f64();
    let result = record.result;

    if let Some(out) = &a.out {
        write_file(out, &windows_csv(&result))?;
    }
    let summary = RunSummary::new(a.params.map.display().to_string(), config, seed, &result, q_bytes, wall);
    if a.json {
        out(&format!("{}\n", summary.to_json()))
    } else {
        out(&summary.to_human())
    }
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
    let text = generate(&spec).map_err(ConfigError::as_flag)?;
    match a.out {
        Some(path) => {
            check_output(&path, &[])?;
            write_file(&path, text.as_bytes())?;
            Ok(())
        }
        None => out(&text),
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

fn cmd_sweep(a: SweepArgs) -> Result<(), Error> {
    let shard = a
        .shard
        .as_deref()
        .map(str::parse::<Shard>)
        .transpose()
        .map_err(ConfigError::as_flag)?
        .unwrap_or(Shard::ALL);
    let spec = SweepSpec::load(&a.config)?;
    if !a.quiet {
        note(&format!(
            "sweep: {} runs ({} grid points x {} seeds), shard {}",
            spec.n_runs(),
            spec.n_points(),
            spec.seeds,
            shard
        ))?;
    }
    let opts = SweepOptions {
        out: a.out.clone(),
        threads: a.threads,
        shard,
        quiet: a.quiet,
        fail_fast: a.fail_fast,
        limit: a.limit,
        repair: a.repair,
        command: command_line(),
    };
    let report = sweep(&spec, &opts)?;
    if report.already_complete {
        if !a.quiet {
            note(&format!(
                "sweep: all {} runs of shard {} are already complete in {}; nothing to run, no file written \
                 (give another --out to run them again)",
                report.runs_in_shard,
                shard,
                a.out.display()
            ))?;
        }
        return Ok(());
    }
    if let (Some(kept), false) = (report.grown, a.quiet) {
        note(&format!(
            "grew the sweep in {}: kept its {kept} finished runs (renumbered for the new grid) and ran only the new ones",
            a.out.display()
        ))?;
    }
    note_repair_and_resummary(&report, a.quiet, &a.out)?;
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
        note(&format!(
            "sweep: {} runs in this invocation ({} already done, {} of {} in shard {} now done, {} failed) in {:.2} s",
            report.ran,
            report.done_before,
            report.done_before + report.ran,
            report.runs_in_shard,
            shard,
            report.failed,
            report.wall_seconds
        ))?;
        note(&format!(
            "  {:.2} M real steps/s on {} threads, peak memory {rss}; files in {}",
            report.steps as f64 / report.wall_seconds.max(1e-9) / 1e6,
            report.threads,
            a.out.display()
        ))?;
        if !report.complete {
            note("  incomplete: run the same command again to resume")?;
        }
    }
    if let Some(failure) = &report.first_failure {
        note(&format!(
            "warning: {} run(s) failed; the first: {failure}",
            report.failed
        ))?;
        if a.fail_fast {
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
        note(&format!(
            "repaired the journal: dropped {} bad line(s) (line {line}: {why}{more}); a run they held is run \
             again like any run not done, and this invocation ran {} run(s)",
            report.repaired.len(),
            report.ran
        ))?;
    }
    if report.resummarised && !quiet {
        note(&format!(
            "sweep: all {} runs were already complete in {}; the config summarises or draws them otherwise \
             (interval, bootstrap or [plot]), so its files were made again from the journal (no run ran)",
            report.runs_in_shard,
            out_dir.display()
        ))?;
    }
    Ok(())
}

fn cmd_merge(a: MergeArgs) -> Result<(), Error> {
    let opts = MergeOptions {
        out: a.out.clone(),
        allow_partial: a.allow_partial,
        command: command_line(),
    };
    let report = merge(&a.dirs, &opts)?;
    if !report.written {
        return Err(Error::Incomplete(format!(
            "{} of {} runs are in no directory (among them {:?}); nothing was written: merge again when the \
             missing shards are there, or give --allow-partial to write what there is",
            report.missing, report.runs_total, report.missing_ids
        )));
    }
    note(&format!(
        "merge: {} of {} runs ({} failed) into {}",
        report.runs_done,
        report.runs_total,
        report.runs_failed,
        a.out.display()
    ))?;
    if report.missing > 0 {
        note(&format!(
            "warning: a partial merge: {} runs are in no directory, among them {:?}; merge this directory \
             again with the missing shards to complete it",
            report.missing, report.missing_ids
        ))?;
    }
    Ok(())
}

fn cmd_reproduce(a: ReproduceArgs) -> Result<(), Error> {
    let opts = ReproduceOptions {
        out: a.out.clone(),
        quick: a.quick,
        threads: a.threads,
        configs: a.configs,
        quiet: a.quiet,
        command: command_line(),
        only: a.only,
        all: a.all,
    };
    let t0 = Instant::now();
    let report = reproduce(&opts)?;
    // The page of everything the directory holds, beside its figures.
    let page = opts.out.join("report.html");
    write_file(
        &page,
        rgoal::report::html(&rgoal::report::reproduction(&opts.out, &opts.configs)?).as_bytes(),
    )?;
    if !a.quiet {
        for line in report.summary(&opts, t0.elapsed().as_secs_f64()) {
            note(&line)?;
        }
        note(&format!("report: {}", page.display()))?;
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

fn cmd_plot(a: PlotArgs) -> Result<(), Error> {
    let inputs = sweep_inputs(&a.dirs)?;
    let png_path = match (&a.out, a.dirs.as_slice()) {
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
    let data_format = match &a.data {
        Some(path) => {
            let mut taken = inputs.clone();
            taken.push(&png_path);
            check_output(path, &taken)?;
            Some(data_format(path)?)
        }
        None => None,
    };
    let opts = PlotOptions {
        filters: a.filter.clone(),
        facet: a.facet.clone(),
        kind: a.kind,
        x: a.x.clone(),
        y: a.y.clone(),
        metric: a.metric,
        title: a.title.clone(),
        legend: a.legend.clone(),
        by: a.by.clone(),
        baseline: a.baseline.clone(),
        effect: a.effect,
        maps: a.maps,
        log_x: a.log_x,
        log_y: a.log_y,
        interval: a.interval,
    };
    let plotted = plot_sweep_dirs(&a.dirs, &opts)?;
    let bytes = plotted.figure.render(format)?;
    write_file(&png_path, &bytes)?;
    note(&format!("wrote {}", png_path.display()))?;
    if let (Some(path), Some(json)) = (&a.data, data_format) {
        let bytes = if json {
            drawn::to_json(&plotted.data)
        } else {
            drawn::to_csv(&plotted.data)
        };
        write_file(path, &bytes)?;
        note(&format!("wrote {} ({} points)", path.display(), plotted.data.len()))?;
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

fn cmd_maze(a: MazeArgs) -> Result<(), Error> {
    let maze = Maze::load(&a.map)?;
    check_output(&a.out, &[&a.map])?;
    png_path(&a.out, "--out")?;
    let title = format!(
        "{}: {} x {}, {} landmarks",
        a.map.display(),
        maze.width(),
        maze.height(),
        maze.n_landmarks()
    );
    write_file(&a.out, &render_maze(&maze, &title, None)?)?;
    note(&format!("wrote {}", a.out.display()))?;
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
    check_output(&a.out, &[&a.params.map])?;
    png_path(&a.out, "--out")?;
    let env = Env::new(maze);
    let q = train(&env, &config, a.params.seed())?;
    let trace = greedy_route(
        &env,
        q,
        config.depth,
        config.stack,
        Landmark(a.from),
        Landmark(a.to),
        a.max_route_steps,
    );
    let variant = config.describe_variant().map_or(String::new(), |v| format!(", {v}"));
    let title = format!(
        "Greedy route after {:.1}M steps (S = {}, T = {}, P = {}{variant}): landmark {} to {}",
        config.steps as f64 / 1e6,
        config.depth,
        config.think,
        config.pretrain,
        a.from,
        a.to
    );
    write_file(&a.out, &render_maze(env.maze(), &title, Some(&trace))?)?;
    note(&format!(
        "route: {} in {} real steps with {} calls; wrote {}",
        if trace.reached {
            "reached the goal"
        } else {
            "did not reach the goal"
        },
        trace.steps,
        trace.calls.len(),
        a.out.display()
    ))?;
    Ok(())
}

fn cmd_throughput(a: ThroughputArgs) -> Result<(), Error> {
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
    )?;
    out_result(a.json, &report, || report.to_human())
}

fn cmd_compare(a: CompareArgs) -> Result<(), Error> {
    let inputs = sweep_inputs(&a.dirs)?;
    let opts = CompareOptions {
        by: a.by.clone(),
        metric: a.metric,
        baseline: a.baseline.clone(),
        resamples: a.resamples,
        filters: a.filter.clone(),
        within: a.within.clone(),
        maps: a.maps,
    };
    let plot = match &a.plot {
        Some(_) if a.within.is_some() => {
            return Err(ConfigError::new(
                "--plot",
                "draws the profiles of one comparison: give --filter KEY=VALUE instead of --within",
            )
            .into());
        }
        Some(_) if a.metric.lower_is_better() => {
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
    if let Some(within) = &a.within {
        let groups = compare_within(&a.dirs, &opts)?;
        let json = serde_json::json!({ "within": within, "groups": groups });
        return out_result(a.json, &json, || {
            groups
                .iter()
                .map(|g| format!("{within} = {}:\n{}", g.value, g.comparison.to_human()))
                .collect::<Vec<_>>()
                .join("\n")
        });
    }
    let c = compare_dirs(&a.dirs, &opts)?;
    if let Some((path, format)) = plot {
        write_file(path, &render_curves_as(&c.profile_figure(a.resamples), format)?)?;
        note(&format!("wrote {}", path.display()))?;
    }
    out_result(a.json, &c, || c.to_human())
}

fn cmd_agree(a: AgreeArgs) -> Result<(), Error> {
    sweep_dir(&a.old)?;
    sweep_dir(&a.new)?;
    let agreement = agree(&a.old, &a.new)?;
    out_result(a.json, &agreement, || agreement.text(&a.old, &a.new))?;
    if agreement.agree {
        Ok(())
    } else {
        Err(Error::Disagree(format!(
            "{} and {} disagree beyond chance (see the table)",
            a.old.display(),
            a.new.display()
        )))
    }
}

fn cmd_coverage(a: CoverageArgs) -> Result<(), Error> {
    let opts = CoverageOptions {
        sizes: a.sizes.clone(),
        replications: a.replications,
        resamples: a.resamples,
        ..CoverageOptions::default()
    };
    let t0 = Instant::now();
    let cells = match &a.dir {
        Some(dir) => {
            sweep_dir(dir)?;
            coverage::real(dir, &a.steps, &opts)?
        }
        None => coverage::simulated(&opts),
    };
    out(&coverage::markdown(&cells, &a.sizes))?;
    note(&format!(
        "coverage: {} cells of {} replications in {:.1} s",
        cells.len(),
        a.replications,
        t0.elapsed().as_secs_f64()
    ))
}
