//! The paper's experiments end to end: their sweeps (configs in `scripts/sweeps/`) in one work queue,
//! their figures as each sweep ends, then the landmark-use heat map, the maze and a route. (Which
//! experiments there are is `experiments.rs`; the figure of any sweep directory, for `rgoal plot`, is
//! `figure.rs`'s.)

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::baselines::{self, BASELINES};
use super::registry::{LANDMARK_USE, PAPER_MAP, VARIANTS, config_path, studies};
pub use super::registry::{experiments, known_experiments};
use super::studies::Study;
use super::variants;
use crate::analysis::StudyError;
use crate::base::fs::{DirLock, remove_stale_temps, write_file};
use crate::base::{ConfigError, FileError};
use crate::figures::figure::{PlotOptions, render_sweep_dir};
use crate::plot::{Format, render_maze};
use crate::probes::landmark_use::landmark_use_figure;
use crate::probes::route::route_figure;
use crate::sweep::{Progress, QueueReport, Shard, SweepOptions, SweepReport, SweepSpec, create_out_dir, sweep_queue};
use crate::world::{Env, Maze};

/// How to reproduce.
#[derive(Clone, Debug)]
pub struct ReproduceOptions {
    /// The output directory: a sweep directory per experiment, and the figures.
    pub out: PathBuf,
    /// Use the `-quick` configs: fewer steps and seeds.
    pub quick: bool,
    /// Worker threads; `None` for rayon's default.
    pub threads: Option<usize>,
    /// Where the sweep configs are.
    pub configs: PathBuf,
    /// The command line, for the manifests.
    pub command: String,
    /// Run only these experiments (names of [`experiments`], `LANDMARK_USE`, `VARIANTS` and the
    /// `STUDIES`); `None` for all of the paper's and the variants' (and the studies' with `all`).
    pub only: Option<Vec<String>>,
    /// Also run the studies beyond the paper (`STUDIES`).
    pub all: bool,
}

impl ReproduceOptions {
    /// Whether the experiment `name` (of the paper's, the variants' or the landmark-use heat map) is
    /// run: every one, unless `only` names others.
    fn runs(&self, name: &str) -> bool {
        self.only.as_ref().is_none_or(|o| o.iter().any(|n| n == name))
    }

    /// Whether the study `name` is run: when `only` names it, or with `all`.
    fn runs_study(&self, name: &str) -> bool {
        match &self.only {
            Some(o) => o.iter().any(|n| n == name),
            None => self.all,
        }
    }
}

/// What one experiment did.
#[non_exhaustive]
#[derive(Clone, Debug, serde::Serialize)]
pub struct ExperimentReport {
    /// The experiment's name.
    pub name: String,
    /// What its sweep did.
    pub sweep: SweepReport,
    /// Its figure.
    pub figure: PathBuf,
}

/// Runs every experiment into `out/<name>/` (resuming what is there) and draws `out/<name>.png`, then
/// `out/maze.png` and `out/route.png`. The queue's progress goes to `progress` (`()` shows nothing).
pub fn reproduce(opts: &ReproduceOptions, progress: &impl Progress) -> Result<ReproduceReport, StudyError> {
    let plan = Plan::load(opts)?;
    let env = load_drawn_maps(plan.landmark_use.as_ref())?;
    // One reproduce per output directory at a time; each experiment's sweep locks its own as well.
    create_out_dir(&opts.out)?;
    let _lock = DirLock::acquire(&opts.out)?;
    remove_stale_temps(&opts.out);
    let items = plan.queue_items();
    let ran = run_queue(opts, &plan, &items, progress)?;
    if ran.reports.iter().any(|r| r.interrupted) {
        let done: u64 = ran.reports.iter().map(|r| r.done_before + r.ran).sum();
        let total: u64 = ran.reports.iter().map(|r| r.runs_in_shard).sum();
        return Err(StudyError::Interrupted(format!(
            "{done} of {total} runs are complete in {}; run the same command again to resume",
            opts.out.display()
        )));
    }
    let experiments = items
        .iter()
        .zip(&ran.reports)
        .map(|(item, report)| ExperimentReport {
            name: item.name.clone(),
            sweep: report.clone(),
            figure: match item.figure {
                Figure::Variants => opts.out.join(format!("{VARIANTS}-s*.png")),
                Figure::Baselines => opts.out.join(format!("{BASELINES}.png")),
                _ => opts.out.join(format!("{}.png", item.name)),
            },
        })
        .collect();
    draw_the_rest(opts, plan.landmark_use.as_ref(), &env)?;
    Ok(ReproduceReport {
        experiments,
        threads: ran.threads,
        wall_seconds: ran.wall_seconds,
        efficiency: ran.efficiency(),
    })
}

/// The sweeps a reproduce runs, each config read and checked before the first run starts.
struct Plan {
    /// The learning-curve experiments.
    curves: Vec<(&'static str, SweepSpec)>,
    /// The landmark-use heat map's sweep.
    landmark_use: Option<SweepSpec>,
    /// The studies beyond the paper.
    studies: Vec<(&'static Study, SweepSpec)>,
    /// The sweeps of the variants' comparison, by name.
    variants: Vec<(String, SweepSpec)>,
    /// The sweeps of the baselines' study, a method each, by name.
    baselines: Vec<(String, SweepSpec)>,
}

impl Plan {
    /// Reads the configs of the experiments `opts` asks for, after checking that `--only` names known ones.
    fn load(opts: &ReproduceOptions) -> Result<Plan, StudyError> {
        if let Some(only) = &opts.only {
            let known = known_experiments();
            if let Some(bad) = only.iter().find(|n| !known.contains(&n.as_str())) {
                return Err(ConfigError::option(
                    "only",
                    format!("no experiment {bad:?}; the experiments are {}", known.join(", ")),
                )
                .into());
            }
        }
        // An experiment's config file, which must be there.
        let config = |name: &str| {
            let path = config_path(&opts.configs, name, opts.quick);
            if !path.exists() {
                let message =
                    "no such sweep config: run rgoal reproduce in the rgoal repository, or give --configs DIR";
                return Err(StudyError::from(FileError::unusable(&path, message)));
            }
            Ok(path)
        };
        let load = |name: &str| Ok::<_, StudyError>(SweepSpec::load(&config(name)?)?);
        let curves = experiments()
            .filter(|n| opts.runs(n))
            .map(|name| Ok((name, load(name)?)))
            .collect::<Result<Vec<_>, StudyError>>()?;
        let landmark_use = opts.runs(LANDMARK_USE).then(|| load(LANDMARK_USE)).transpose()?;
        let studies = studies()
            .iter()
            .filter(|s| opts.runs_study(&s.name))
            .map(|s| Ok((s, load(&s.name)?)))
            .collect::<Result<Vec<_>, StudyError>>()?;
        let variants = if opts.runs(VARIANTS) {
            variants::load(&config(VARIANTS)?)?
        } else {
            Vec::new()
        };
        let baselines = if opts.runs_study(BASELINES) {
            baselines::load(&config(BASELINES)?)?
        } else {
            Vec::new()
        };
        Ok(Plan {
            curves,
            landmark_use,
            studies,
            variants,
            baselines,
        })
    }

    /// Every sweep in one work queue's order, with where it goes and what it draws.
    fn queue_items(&self) -> Vec<QueueItem<'_>> {
        let mut items = Vec::new();
        for (name, spec) in &self.curves {
            items.push(QueueItem {
                name: name.to_string(),
                spec,
                figure: Figure::Sweep(Box::default()),
            });
        }
        for (name, spec) in &self.variants {
            items.push(QueueItem {
                name: format!("{VARIANTS}/{name}"),
                spec,
                figure: Figure::Variants,
            });
        }
        for (study, spec) in &self.studies {
            items.push(QueueItem {
                name: study.name.clone(),
                spec,
                figure: Figure::Sweep(Box::new(study.plot_options())),
            });
        }
        for (name, spec) in &self.baselines {
            items.push(QueueItem {
                name: format!("{BASELINES}/{name}"),
                spec,
                figure: Figure::Baselines,
            });
        }
        items
    }
}

/// A sweep of the work queue: its directory's name under `--out`, its config and its figure.
struct QueueItem<'a> {
    name: String,
    spec: &'a SweepSpec,
    figure: Figure,
}

/// Runs every run of every sweep in one work queue, the longest first; each figure is drawn as soon as
/// its sweep is over (the variants' and the baselines' figures when the last sweep of theirs is). A figure that fails stops
/// nothing but is the error returned.
fn run_queue(
    opts: &ReproduceOptions,
    plan: &Plan,
    items: &[QueueItem],
    progress: &impl Progress,
) -> Result<QueueReport, StudyError> {
    let sweep_opts: Vec<SweepOptions> = items
        .iter()
        .map(|item| SweepOptions {
            out: opts.out.join(&item.name),
            shard: Shard::ALL,
            fail_fast: false,
            limit: None,
            repair: false,
            command: opts.command.clone(),
        })
        .collect();
    let queue: Vec<(&SweepSpec, &SweepOptions)> =
        items.iter().zip(&sweep_opts).map(|(item, o)| (item.spec, o)).collect();
    let variants_left = AtomicUsize::new(plan.variants.len());
    let baselines_left = AtomicUsize::new(plan.baselines.len());
    let draw_failure: Mutex<Option<StudyError>> = Mutex::new(None);
    let draw = |i: usize, report: &SweepReport| {
        if report.interrupted {
            return;
        }
        let item = &items[i];
        let figures = match &item.figure {
            Figure::Sweep(plot) => render_sweep_dir(&sweep_opts[i].out, Format::Png, plot)
                .map(|png| vec![(PathBuf::from(format!("{}.png", item.name)), png)]),
            Figure::Variants if variants_left.fetch_sub(1, Ordering::AcqRel) == 1 => {
                variants::figures(&opts.out.join(VARIANTS), &plan.variants)
            }
            Figure::Variants => Ok(Vec::new()),
            Figure::Baselines if baselines_left.fetch_sub(1, Ordering::AcqRel) == 1 => {
                baselines::figures(&opts.out.join(BASELINES), &plan.baselines)
            }
            Figure::Baselines => Ok(Vec::new()),
        };
        let drawn = figures.and_then(|figures| {
            figures
                .into_iter()
                .try_for_each(|(file, png)| Ok(write_file(&opts.out.join(file), &png)?))
        });
        if let Err(e) = drawn {
            draw_failure.lock().expect("not poisoned").get_or_insert(e);
        }
    };
    let ran = sweep_queue(&queue, opts.threads, progress, draw)?;
    if let Some(e) = draw_failure.into_inner().expect("not poisoned") {
        return Err(e);
    }
    Ok(ran)
}

/// The figures drawn after the sweeps: the landmark-use heat map (and its CSV), the maze and a route.
fn draw_the_rest(opts: &ReproduceOptions, landmark_use: Option<&SweepSpec>, env: &Env) -> Result<(), StudyError> {
    if let Some(spec) = landmark_use {
        let (csv, png) = landmark_use_figure(spec, opts.threads)?;
        write_file(&opts.out.join(format!("{LANDMARK_USE}.csv")), &csv)?;
        write_file(&opts.out.join(format!("{LANDMARK_USE}.png")), &png)?;
    }
    write_file(
        &opts.out.join("maze.png"),
        &render_maze(env.maze(), "The maze of the paper's Fig. 4: 20 landmarks", None)?,
    )?;
    // Training one agent takes about a second, so the quick version draws the same route.
    write_file(&opts.out.join("route.png"), &route_figure(env, 3_000_000)?)?;
    Ok(())
}

/// Reads the maps that `reproduce` draws after its sweeps (the paper's maze, and the landmark-use
/// study's), so that a missing one stops it before any run, not after all of them.
fn load_drawn_maps(landmark_spec: Option<&SweepSpec>) -> Result<Env, StudyError> {
    if !Path::new(PAPER_MAP).is_file() {
        let message = "the paper's maze (for maze.png and route.png) is not here: run rgoal reproduce in the rgoal \
                       repository, where maps/ is";
        return Err(FileError::unusable(Path::new(PAPER_MAP), message).into());
    }
    let env = Env::new(Maze::load(Path::new(PAPER_MAP))?);
    for source in landmark_spec.iter().flat_map(|s| &s.map_sources) {
        source.load()?;
    }
    Ok(env)
}

/// What each sweep of a reproduce draws, once it is over.
enum Figure {
    /// Its figure as `rgoal plot` draws it with these options (the learning curves by default).
    Sweep(Box<PlotOptions>),
    /// The variants' figures, once every variant sweep is over.
    Variants,
    /// The baselines' figures and their numbers, once every method's sweep is over.
    Baselines,
}

/// What `reproduce` did: each sweep's report, and the work queue's threads, wall time and parallel
/// efficiency (the CPU time of the runs over the wall time times the threads).
#[non_exhaustive]
#[derive(Clone, Debug, serde::Serialize)]
pub struct ReproduceReport {
    /// What each experiment did, in the queue's order.
    pub experiments: Vec<ExperimentReport>,
    /// The work queue's threads.
    pub threads: usize,
    /// The queue's wall time.
    pub wall_seconds: f64,
    /// The CPU time of the runs over the wall time times the threads.
    pub efficiency: f64,
}

impl ReproduceReport {
    /// The lines `rgoal reproduce` prints at the end: what each sweep ran, the queue's speed and
    /// efficiency, and where the other figures are; `seconds` is the whole command's time.
    pub fn summary(&self, opts: &ReproduceOptions, seconds: f64) -> Vec<String> {
        let mut lines = Vec::new();
        let reports = &self.experiments;
        let complete = reports.iter().filter(|r| r.sweep.already_complete);
        let total: u64 = complete.clone().map(|r| r.sweep.runs_in_shard).sum();
        if !reports.is_empty() && complete.count() == reports.len() {
            lines.push(format!(
                "reproduce: all {total} runs already complete in {}; nothing to run (the figures were drawn \
                 again from their files; use --out DIR to run everything again)",
                opts.out.display()
            ));
        }
        for r in reports.iter().filter(|r| !r.sweep.already_complete) {
            let s = &r.sweep;
            lines.push(format!(
                "{}: {} runs ({} run now, {} failed); figure {}",
                r.name,
                s.runs_in_shard,
                s.ran,
                s.failed,
                r.figure.display()
            ));
        }
        let (runs, steps) = reports
            .iter()
            .fold((0, 0), |(n, t), r| (n + r.sweep.ran, t + r.sweep.steps));
        if runs > 0 {
            lines.push(format!(
                "reproduce: {runs} runs in one work queue, {:.2} M real steps/s on {} threads, parallel efficiency \
                 {:.1}% (CPU time of the runs / (wall time x threads))",
                steps as f64 / self.wall_seconds.max(1e-9) / 1e6,
                self.threads,
                100.0 * self.efficiency
            ));
        }
        let heat_map = if opts.runs(LANDMARK_USE) {
            format!("{}, ", opts.out.join(format!("{LANDMARK_USE}.png")).display())
        } else {
            String::new()
        };
        lines.push(format!(
            "reproduce: done in {seconds:.1} s; also {heat_map}{} and {}",
            opts.out.join("maze.png").display(),
            opts.out.join("route.png").display()
        ));
        lines
    }
}
