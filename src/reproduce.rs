//! The paper's experiments end to end: their sweeps (configs in `scripts/sweeps/`), their figures, the
//! maze and a route. Also the figure of any sweep directory, for `rgoal plot`.

use std::path::{Path, PathBuf};

use crate::env::Env;
use crate::error::{ConfigError, Error};
use crate::figures::{Best, parse_summary, point_label, sweep_figure};
use crate::landmark_use::{landmark_use, landmark_use_csv};
use crate::maze::{Landmark, Maze};
use crate::plot::{HeatPanel, HeatmapFigure, render_curves, render_heatmap, render_maze};
use crate::route::{greedy_route, train};
use crate::run::{RunConfig, RunSeed};
use crate::sweep::config::SweepSpec;
use crate::sweep::manifest::Manifest;
use crate::sweep::{SUMMARY_FILE, Shard, SweepOptions, SweepReport, sweep};
use crate::sys::write_file;

/// The paper's experiments, by the stem of their config in `scripts/sweeps/` and of their outputs.
pub const PAPER_EXPERIMENTS: [&str; 3] = ["fig5", "fig6", "fig7"];

/// The comparisons of the variants (see [`crate::variant`]), drawn beside the paper's.
pub const VARIANT_EXPERIMENTS: [&str; 3] = ["stackless", "think-no-pretrain", "beta-annealing"];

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
    /// Run only these experiments (names of [`experiments`] and [`LANDMARK_USE`]); `None` for all.
    pub only: Option<Vec<String>>,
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
pub fn reproduce(opts: &ReproduceOptions) -> Result<Vec<ExperimentReport>, Error> {
    let wanted = |name: &str| opts.only.as_ref().is_none_or(|o| o.iter().any(|n| n == name));
    if let Some(only) = &opts.only {
        let known: Vec<&str> = experiments().chain([LANDMARK_USE]).collect();
        if let Some(bad) = only.iter().find(|n| !known.contains(&n.as_str())) {
            return Err(Error::Config(ConfigError::new(
                "--only",
                format!("no experiment {bad:?}; the experiments are {}", known.join(", ")),
            )));
        }
    }
    let load = |name: &str| {
        let path = config_path(&opts.configs, name, opts.quick);
        if !path.exists() {
            return Err(Error::Path {
                path: path.clone(),
                message: "no such sweep config: run rgoal reproduce in the rgoal repository, or give --configs DIR"
                    .into(),
            });
        }
        Ok(SweepSpec::load(&path)?)
    };
    // Every config is read and checked before the first run starts.
    let specs = experiments()
        .filter(|n| wanted(n))
        .map(|name| Ok((name, load(name)?)))
        .collect::<Result<Vec<_>, Error>>()?;
    let landmark_spec = wanted(LANDMARK_USE).then(|| load(LANDMARK_USE)).transpose()?;
    std::fs::create_dir_all(&opts.out).map_err(|e| Error::Path {
        path: opts.out.clone(),
        message: format!("cannot create the output directory: {e}"),
    })?;
    let mut reports = Vec::new();
    for (name, spec) in specs {
        let dir = opts.out.join(name);
        let report = sweep(
            &spec,
            &SweepOptions {
                out: dir.clone(),
                threads: opts.threads,
                shard: Shard::ALL,
                quiet: opts.quiet,
                fail_fast: false,
                limit: None,
                command: opts.command.clone(),
            },
        )?;
        if report.interrupted {
            return Err(Error::Interrupted(format!(
                "{} of {} runs of {name} are complete in {}; run the same command again to resume",
                report.done_before + report.ran,
                report.runs_in_shard,
                dir.display()
            )));
        }
        let figure = opts.out.join(format!("{name}.png"));
        write_file(&figure, &render_sweep_dir(&dir)?)?;
        reports.push(ExperimentReport {
            name: name.to_string(),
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

/// The landmark-use heat map of a config's grid points (one panel each, on its first map): the CSV of
/// the mean calls and the PNG.
pub fn landmark_use_figure(spec: &SweepSpec, threads: Option<usize>) -> Result<(Vec<u8>, Vec<u8>), Error> {
    let env = Env::new(Maze::load(&spec.map_paths[0])?);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| Error::Config(ConfigError::new("--threads", e.to_string())))?;
    let uses = pool.install(|| {
        spec.points()
            .map(|p| landmark_use(&env, &p.config, spec.seeds, spec.base_seed))
            .collect::<Result<Vec<_>, _>>()
    });
    let uses = uses.map_err(|e| match e {
        crate::run::RunError::Interrupted { .. } => {
            Error::Interrupted("the landmark-use runs are not kept; run the same command again".into())
        }
        other => Error::Run(other),
    })?;
    let panels = uses
        .iter()
        .zip(spec.points())
        .map(|(u, point)| {
            let shares = u.shares();
            let mut top: Vec<usize> = (0..u.n_landmarks).collect();
            top.sort_by(|&a, &b| shares[b].total_cmp(&shares[a]));
            let most: Vec<String> = top
                .iter()
                .take(3)
                .map(|&m| format!("{m} ({:.0}%)", shares[m]))
                .collect();
            HeatPanel {
                label: format!(
                    "{}: {:.0} calls per run; most called landmarks {}",
                    point_label(spec, &point),
                    u.mean.iter().sum::<f64>(),
                    most.join(", ")
                ),
                rows: u.n_landmarks,
                bin: u.config.bin,
                values: u.mean.clone(),
            }
        })
        .collect();
    let title = spec
        .plot
        .as_ref()
        .and_then(|p| p.title.clone())
        .unwrap_or("Landmark use".into());
    let fig = HeatmapFigure {
        title: format!("{title} ({} seeds)", spec.seeds),
        row_label: "landmark called".into(),
        value_label: "calls per window (mean over seeds)".into(),
        panels,
        width: 1600,
        height: 1100,
    };
    Ok((landmark_use_csv(&uses), render_heatmap(&fig)?))
}

/// The route picture of `reproduce`: an agent trained with S = 4 for `steps` real steps, seed 0, and its
/// greedy route between the two landmarks whose optimal route is longest.
pub fn route_figure(env: &Env, steps: u64) -> Result<Vec<u8>, Error> {
    let config = RunConfig {
        steps,
        depth: 4,
        ..RunConfig::default()
    };
    let seed = RunSeed {
        base: crate::seed::DEFAULT_BASE_SEED,
        index: 0,
    };
    let q = train(env, &config, seed).map_err(Error::Run)?;
    let routes = crate::paths::landmark_routes(env);
    let (mut from, mut to, mut longest) = (0, 1, 0.0);
    for (a, row) in routes.iter().enumerate() {
        for (b, r) in row.iter().enumerate() {
            if r.cost() > longest {
                (from, to, longest) = (a, b, r.cost());
            }
        }
    }
    let trace = greedy_route(
        env,
        q,
        config.depth,
        true,
        Landmark(from as u32),
        Landmark(to as u32),
        10_000,
    );
    let title = format!(
        "Greedy route after {:.0}M steps of training (S = 4): landmark {from} to {to} (optimal cost {:.1})",
        steps as f64 / 1e6,
        longest
    );
    Ok(render_maze(env.maze(), &title, Some(&trace))?)
}

/// The learning-curve figure of a sweep directory, from its manifest and `summary.csv`, with the best
/// score possible when the sweep has one map and it can be loaded.
pub fn render_sweep_dir(dir: &Path) -> Result<Vec<u8>, Error> {
    let manifest = Manifest::read(dir)?.ok_or_else(|| Error::Path {
        path: dir.to_path_buf(),
        message: "no manifest.toml here: not a sweep directory".into(),
    })?;
    let text = toml::to_string(&manifest.config).expect("a table serialises");
    let spec = SweepSpec::parse(&text, Path::new(""))
        .map_err(|e| ConfigError::new(format!("{}: {}", dir.join("manifest.toml").display(), e.key), e.message))?;
    let summary_path = dir.join(SUMMARY_FILE);
    let bytes = std::fs::read(&summary_path).map_err(|e| Error::Path {
        path: summary_path.clone(),
        message: format!("cannot read: {e}"),
    })?;
    let rows = parse_summary(&bytes, &summary_path.display().to_string())?;
    // The best scores need the map; a sweep over several maps, or whose map is gone, is drawn without.
    let best = match spec.map_paths.as_slice() {
        [one] => Maze::load(one).ok().map(|m| {
            let env = Env::new(m);
            let near = env
                .maze()
                .near_pairs(spec.points().next().map_or(8.0, |p| p.config.near_distance));
            Best {
                main: crate::paths::best_episodes_per_step(&env),
                pretrain: (!near.is_empty()).then(|| crate::paths::best_pretrain_episodes_per_step(&env, &near)),
            }
        }),
        _ => None,
    };
    Ok(render_curves(&sweep_figure(&spec, &rows, best))?)
}
