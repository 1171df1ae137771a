//! The paper's experiments end to end: their sweeps (configs in `scripts/sweeps/`), their figures, the
//! maze and a route. Also the figure of any sweep directory, for `rgoal plot`.

use std::path::{Path, PathBuf};

use super::StudyError;
use super::figure::{render_sweep_dir, render_sweep_dir_with};
use super::landmark_use::landmark_use_figure;
use super::route::route_figure;
use super::studies::STUDIES;
use super::variants;
use crate::base::fs::{DirLock, write_file};
use crate::base::{ConfigError, FileError};
use crate::plot::{Format, render_maze};
use crate::sweep::{Shard, SweepOptions, SweepReport, SweepSpec, create_out_dir, sweep};
use crate::world::{Env, Maze};

/// The paper's experiments, by the stem of their config in `scripts/sweeps/` and of their outputs.
pub const PAPER_EXPERIMENTS: [&str; 3] = ["fig5", "fig6", "fig7"];

/// The comparisons of the variants (see [`crate::agent::variant`]), drawn beside the paper's.
pub const VARIANT_EXPERIMENTS: [&str; 3] = ["stackless", "think-no-pretrain", "beta-annealing"];

/// The comparison of every switch of the authors' code with the paper's agent (see [`variants`]).
pub const VARIANTS: &str = "variants";

/// The heat map of landmark use: its config in `scripts/sweeps/` and its outputs' stem.
pub const LANDMARK_USE: &str = "landmark-use";

/// Every learning-curve experiment `reproduce` runs, in order.
pub fn experiments() -> impl Iterator<Item = &'static str> {
    PAPER_EXPERIMENTS.into_iter().chain(VARIANT_EXPERIMENTS)
}

/// The map of the paper's experiments.
pub const PAPER_MAP: &str = "maps/paper-fig4.txt";

/// How to reproduce.
#[derive(Clone, Debug)]
pub struct ReproduceOptions {
    pub out: PathBuf,
    /// Use the `-quick` configs: fewer steps and seeds.
    pub quick: bool,
    pub threads: Option<usize>,
    /// Where the sweep configs are.
    pub configs: PathBuf,
    pub quiet: bool,
    pub command: String,
    /// Run only these experiments (names of [`experiments`], [`LANDMARK_USE`], [`VARIANTS`] and the
    /// [`STUDIES`]); `None` for all of the paper's and the variants' (and the studies' with `all`).
    pub only: Option<Vec<String>>,
    /// Also run the studies beyond the paper ([`STUDIES`]).
    pub all: bool,
}

/// What one experiment did.
#[derive(Clone, Debug)]
pub struct ExperimentReport {
    pub name: String,
    pub sweep: SweepReport,
    pub figure: PathBuf,
}

/// The config file of an experiment.
pub fn config_path(configs: &Path, name: &str, quick: bool) -> PathBuf {
    configs.join(if quick {
        format!("{name}-quick.toml")
    } else {
        format!("{name}.toml")
    })
}

/// Runs every experiment into `out/<name>/` (resuming what is there) and draws `out/<name>.png`, then
/// `out/maze.png` and `out/route.png`.
pub fn reproduce(opts: &ReproduceOptions) -> Result<Vec<ExperimentReport>, StudyError> {
    let wanted = |name: &str| opts.only.as_ref().is_none_or(|o| o.iter().any(|n| n == name));
    let study_wanted = |name: &str| match &opts.only {
        Some(o) => o.iter().any(|n| n == name),
        None => opts.all,
    };
    if let Some(only) = &opts.only {
        let known: Vec<&str> = experiments()
            .chain([LANDMARK_USE, VARIANTS])
            .chain(STUDIES.iter().map(|s| s.name))
            .collect();
        if let Some(bad) = only.iter().find(|n| !known.contains(&n.as_str())) {
            return Err(ConfigError::new(
                "--only",
                format!("no experiment {bad:?}; the experiments are {}", known.join(", ")),
            )
            .into());
        }
    }
    // An experiment's config file, which must be there.
    let config = |name: &str| {
        let path = config_path(&opts.configs, name, opts.quick);
        if !path.exists() {
            let message = "no such sweep config: run rgoal reproduce in the rgoal repository, or give --configs DIR";
            return Err(StudyError::from(FileError::unusable(&path, message)));
        }
        Ok(path)
    };
    let load = |name: &str| Ok::<_, StudyError>(SweepSpec::load(&config(name)?)?);
    // Every config is read and checked before the first run starts.
    let specs = experiments()
        .filter(|n| wanted(n))
        .map(|name| Ok((name, load(name)?)))
        .collect::<Result<Vec<_>, StudyError>>()?;
    let landmark_spec = wanted(LANDMARK_USE).then(|| load(LANDMARK_USE)).transpose()?;
    let studies = STUDIES
        .iter()
        .filter(|s| study_wanted(s.name))
        .map(|s| Ok((*s, load(s.name)?)))
        .collect::<Result<Vec<_>, StudyError>>()?;
    let variant_sweeps = if wanted(VARIANTS) {
        variants::load(&config(VARIANTS)?)?
    } else {
        Vec::new()
    };
    // One reproduce per output directory at a time; each experiment's sweep locks its own as well.
    create_out_dir(&opts.out)?;
    let _lock = DirLock::acquire(&opts.out)?;
    let mut reports = Vec::new();
    for (name, spec) in specs {
        let dir = opts.out.join(name);
        let report = run_sweep(opts, name, &spec, &dir)?;
        let figure = opts.out.join(format!("{name}.png"));
        write_file(&figure, &render_sweep_dir(&dir)?)?;
        reports.push(ExperimentReport {
            name: name.to_string(),
            sweep: report,
            figure,
        });
    }
    if !variant_sweeps.is_empty() {
        let dir = opts.out.join(VARIANTS);
        for (name, spec) in &variant_sweeps {
            let report = run_sweep(opts, &format!("{VARIANTS}/{name}"), spec, &dir.join(name))?;
            reports.push(ExperimentReport {
                name: format!("{VARIANTS}/{name}"),
                sweep: report,
                figure: opts.out.join(format!("{VARIANTS}-s*.png")),
            });
        }
        for (file, png) in variants::figures(&dir, &variant_sweeps)? {
            write_file(&opts.out.join(file), &png)?;
        }
    }
    for (study, spec) in &studies {
        let dir = opts.out.join(study.name);
        let report = run_sweep(opts, study.name, spec, &dir)?;
        let figure = opts.out.join(format!("{}.png", study.name));
        write_file(
            &figure,
            &render_sweep_dir_with(&dir, Format::Png, &study.plot_options())?,
        )?;
        reports.push(ExperimentReport {
            name: study.name.to_string(),
            sweep: report,
            figure,
        });
    }
    if let Some(spec) = landmark_spec {
        let (csv, png) = landmark_use_figure(&spec, opts.threads)?;
        write_file(&opts.out.join(format!("{LANDMARK_USE}.csv")), &csv)?;
        write_file(&opts.out.join(format!("{LANDMARK_USE}.png")), &png)?;
    }
    let env = Env::new(Maze::load(Path::new(PAPER_MAP))?);
    write_file(
        &opts.out.join("maze.png"),
        &render_maze(env.maze(), "The maze of the paper's Fig. 4: 20 landmarks", None)?,
    )?;
    // Training one agent takes about a second, so the quick version draws the same route.
    write_file(&opts.out.join("route.png"), &route_figure(&env, 3_000_000)?)?;
    Ok(reports)
}

/// Runs one experiment's sweep into `dir` (resuming what is there); Ctrl-C and the stop signals end
/// the study with the resume hint.
fn run_sweep(opts: &ReproduceOptions, name: &str, spec: &SweepSpec, dir: &Path) -> Result<SweepReport, StudyError> {
    let report = sweep(
        spec,
        &SweepOptions {
            out: dir.to_path_buf(),
            threads: opts.threads,
            shard: Shard::ALL,
            quiet: opts.quiet,
            fail_fast: false,
            limit: None,
            repair: false,
            command: opts.command.clone(),
        },
    )?;
    if report.interrupted {
        return Err(StudyError::Interrupted(format!(
            "{} of {} runs of {name} are complete in {}; run the same command again to resume",
            report.done_before + report.ran,
            report.runs_in_shard,
            dir.display()
        )));
    }
    Ok(report)
}
