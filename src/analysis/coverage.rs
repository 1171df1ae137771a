//! `rgoal coverage`: the measured coverage of every "95%" interval rgoal can report, as a table. On
//! simulated seeds from known populations (`--simulated`), or on a large sweep of real runs: the mean of
//! all its seeds at a window stands for the truth, and subsets of n seeds are drawn from them.

use std::collections::HashMap;
use std::path::Path;

use rayon::prelude::*;

use super::StudyError;
use crate::base::ConfigError;
use crate::base::rng::seeded_stream;
use crate::export::ParamColumns;
use crate::stats::MeanInterval;
use crate::stats::coverage::{
    LayoutMethod, Population, SEED_SD, coverage, coverage_from_pool, improvement_coverage, iqm_coverage,
    layout_coverage, layout_ratio_coverage,
};
use crate::sweep::fold_runs;

/// The layouts of the simulated study over generated maps, unless `--maps` says otherwise.
pub const LAYOUT_MAPS: usize = 5;

/// The layout SDs of the simulated study over generated maps, in seed SDs: the effect of the setting
/// varies from layout to layout by a quarter of a seed's spread, as much, or four times as much.
pub const LAYOUT_RATIOS: [f64; 3] = [0.25, 1.0, 4.0];

/// How to measure.
#[derive(Clone, Debug)]
pub struct CoverageOptions {
    /// The seed counts to measure at.
    pub sizes: Vec<usize>,
    /// The layout counts of the simulated study over generated maps.
    pub maps: Vec<usize>,
    /// Samples (or subsets) per cell of the table.
    pub replications: usize,
    /// Bootstrap resamples per interval.
    pub resamples: usize,
    /// The base seed of the measurement's own random stream.
    pub seed: u64,
}

impl Default for CoverageOptions {
    fn default() -> Self {
        CoverageOptions {
            sizes: vec![3, 5, 10, 30],
            maps: vec![LAYOUT_MAPS],
            replications: 2000,
            resamples: 1000,
            seed: 16,
        }
    }
}

/// The most work one measurement takes: the intervals it computes (cells x replications), each from its
/// resamples of its seeds. 1e11 draws take about half an hour on 2 cores; the defaults take about 5e9.
pub const MAX_WORK: f64 = 1e11;

impl CoverageOptions {
    /// Refuses a seed or layout count given twice (it would be measured twice, and shown once), and a
    /// measurement whose work (`draws` per replication, summed over its cells) passes [`MAX_WORK`]: better
    /// refused with its size than run for hours without a word.
    fn check(&self, draws: f64, cells: usize) -> Result<(), ConfigError> {
        for (name, list) in [("sizes", &self.sizes), ("maps", &self.maps)] {
            if let Some(n) = list
                .iter()
                .enumerate()
                .find_map(|(i, n)| list[..i].contains(n).then_some(n))
            {
                return Err(ConfigError::option(
                    name,
                    format!("{n} is given twice: each count is measured once"),
                ));
            }
        }
        let work = draws * self.replications as f64;
        if work > MAX_WORK {
            return Err(ConfigError::option(
                "replications",
                format!(
                    "{cells} cells x {} replications, each of its resamples of its seeds, make {work:.1e} draws, more \
                     than the {MAX_WORK:.0e} one measurement takes (about half an hour on 2 cores): give fewer \
                     replications (2,000 measure a coverage within a point), resamples, sizes or maps",
                    self.replications
                ),
            ));
        }
        Ok(())
    }
}

/// One cell of a coverage table.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Cell {
    /// `mean`, `IQM`, `P(improvement)`, `difference` or `ratio`.
    pub statistic: &'static str,
    /// The interval's method.
    pub method: &'static str,
    /// The population, or the window of a real sweep.
    pub data: String,
    /// Seeds per subset.
    pub n: usize,
    /// The fraction of intervals that held the truth.
    pub coverage: f64,
}

/// A cell to measure of the simulated table.
#[derive(Copy, Clone)]
enum Job {
    Mean(MeanInterval, Population, usize),
    Iqm(Population, usize),
    Improvement(Population, usize),
    /// A difference over `maps` layouts of layout SD `ratio` seed SDs.
    Layouts(LayoutMethod, usize, f64, usize),
    /// The ratio over layouts (the geometric mean of the layouts' ratios, t on their logs).
    LayoutRatio(usize, f64, usize),
}

impl Job {
    /// The draws one replication takes, for the bound on work.
    fn draws(self, resamples: usize) -> f64 {
        let b = resamples.max(1) as f64;
        match self {
            Job::Mean(_, _, n) | Job::Iqm(_, n) => b * n as f64,
            Job::Improvement(_, n) => 2.0 * b * n as f64,
            Job::Layouts(LayoutMethod::LayoutT, m, _, n) | Job::LayoutRatio(m, _, n) => 2.0 * (m * n) as f64,
            Job::Layouts(_, m, _, n) => 2.0 * b * (m * n) as f64,
        }
    }
}

/// The coverage of every method of the mean, and of the IQM and the probability of improvement
/// (stratified bootstrap, as rliable), on each simulated population and seed count; then of every
/// interval of a difference (and the ratio) over layouts, at each layout count of `opts.maps` and each
/// layout SD of [`LAYOUT_RATIOS`]. The cells are independent streams, computed in parallel. A count
/// given twice, or a measurement past [`MAX_WORK`], is refused before any is made.
pub fn simulated(opts: &CoverageOptions) -> Result<Vec<Cell>, ConfigError> {
    let mut jobs = Vec::new();
    for population in Population::ALL {
        for &n in &opts.sizes {
            for method in MeanInterval::ALL {
                jobs.push(Job::Mean(method, population, n));
            }
            jobs.push(Job::Iqm(population, n));
            jobs.push(Job::Improvement(population, n));
        }
    }
    // The intervals over layouts after the rest, so that the cells above keep their streams.
    for &m in &opts.maps {
        for ratio in LAYOUT_RATIOS {
            for &n in &opts.sizes {
                for method in LayoutMethod::ALL {
                    jobs.push(Job::Layouts(method, m, ratio, n));
                }
                jobs.push(Job::LayoutRatio(m, ratio, n));
            }
        }
    }
    opts.check(jobs.iter().map(|j| j.draws(opts.resamples)).sum(), jobs.len())?;
    Ok(jobs
        .into_par_iter()
        .enumerate()
        .map(|(i, job)| {
            let mut rng = seeded_stream(opts.seed, 0xC0FE, i as u64);
            let (r, b) = (opts.replications, opts.resamples);
            let layouts = |m: usize, ratio: f64| format!("{m} layouts, layout SD {ratio} x seed SD");
            let (statistic, method, data, n, coverage) = match job {
                Job::Mean(m, p, n) => (
                    "mean",
                    m.name(),
                    p.name().to_string(),
                    n,
                    coverage(m, p, n, r, b, &mut rng),
                ),
                Job::Iqm(p, n) => (
                    "IQM",
                    "stratified-bootstrap",
                    p.name().to_string(),
                    n,
                    iqm_coverage(p, n, r, b, &mut rng),
                ),
                Job::Improvement(p, n) => (
                    "P(improvement)",
                    "stratified-bootstrap",
                    p.name().to_string(),
                    n,
                    improvement_coverage(p, 1.0, n, r, b, &mut rng),
                ),
                Job::Layouts(method, m, ratio, n) => (
                    "difference",
                    method.name(),
                    layouts(m, ratio),
                    n,
                    layout_coverage(method, m, n, ratio * SEED_SD, r, b, &mut rng),
                ),
                Job::LayoutRatio(m, ratio, n) => (
                    "ratio",
                    "t on the layouts' log ratios (df = M - 1)",
                    layouts(m, ratio),
                    n,
                    layout_ratio_coverage(m, n, ratio * SEED_SD, r, &mut rng),
                ),
            };
            Cell {
                statistic,
                method,
                data,
                n,
                coverage,
            }
        })
        .collect())
}

/// The coverage of every method of the mean on the runs of a sweep directory, at the windows ending at
/// `steps`: per grid point and window, the pool of its seeds' scores is the truth's stand-in. Each grid
/// point is measured on its own (its seeds are one population; two grid points are two).
pub fn real(dir: &Path, steps: &[u64], opts: &CoverageOptions) -> Result<Vec<Cell>, StudyError> {
    if let Some(s) = steps
        .iter()
        .enumerate()
        .find_map(|(i, s)| steps[..i].contains(s).then_some(s))
    {
        return Err(ConfigError::option("steps", format!("{s} is given twice: each window is measured once")).into());
    }
    opts.check(0.0, 0)?;
    let path = dir.join(crate::export::sweep::RUNS_FILE);
    // The rows are read one at a time: each grid point's columns are kept once, in order of first
    // appearance, and each (point, window)'s scores.
    let mut points: Vec<ParamColumns> = Vec::new();
    let mut index: HashMap<ParamColumns, usize> = HashMap::new();
    let mut scores: HashMap<(usize, u64), Vec<f64>> = HashMap::new();
    fold_runs(dir, |r| {
        let next = points.len();
        let p = *index.entry(r.params).or_insert_with_key(|params| {
            points.push(params.clone());
            next
        });
        scores
            .entry((p, r.window.step))
            .or_default()
            .push(r.window.episodes_per_step());
    })?;
    let axes = ParamColumns::varying(points.iter());
    let need = 2 * opts.sizes.iter().copied().max().unwrap_or(1);
    let mut pools: Vec<(String, Vec<f64>)> = Vec::new();
    for &step in steps {
        for (p, point) in points.iter().enumerate() {
            let pool = scores.remove(&(p, step)).unwrap_or_default();
            let name = if axes.is_empty() {
                "real runs".to_string()
            } else {
                let values: Vec<String> = axes
                    .iter()
                    .map(|a| format!("{a}={}", point.get(a).unwrap_or("")))
                    .collect();
                format!("real runs of {}", values.join(", "))
            };
            if pool.len() < need {
                return Err(ConfigError::option(
                    "steps",
                    format!(
                        "{name}: the window ending at step {step} has {} seeds in {}, too few to draw subsets of \
                         {} from (at least {need})",
                        pool.len(),
                        path.display(),
                        need / 2
                    ),
                )
                .into());
            }
            // Millions with two decimals, as the paper's axes; a short run's window by its step count.
            let at = match step {
                s if s >= 100_000 => format!("{:.2}M", s as f64 / 1e6),
                s => s.to_string(),
            };
            pools.push((format!("{name}, window at {at} steps ({} seeds)", pool.len()), pool));
        }
    }
    let seeds: usize = opts.sizes.iter().sum();
    let cells = pools.len() * MeanInterval::ALL.len() * opts.sizes.len();
    let draws = (pools.len() * MeanInterval::ALL.len()) as f64 * (opts.resamples.max(1) * seeds) as f64;
    opts.check(draws, cells)?;
    let mut jobs = Vec::new();
    for (p, _) in pools.iter().enumerate() {
        for &n in &opts.sizes {
            for method in MeanInterval::ALL {
                jobs.push((p, n, method));
            }
        }
    }
    Ok(jobs
        .into_par_iter()
        .enumerate()
        .map(|(i, (p, n, method))| {
            let mut rng = seeded_stream(opts.seed, 0xBEEF, i as u64);
            Cell {
                statistic: "mean",
                method: method.name(),
                data: pools[p].0.clone(),
                n,
                coverage: coverage_from_pool(method, &pools[p].1, n, opts.replications, opts.resamples, &mut rng),
            }
        })
        .collect())
}

/// The cells as a Markdown table: one row per (statistic, method, data), one column per seed count.
pub fn markdown(cells: &[Cell], sizes: &[usize]) -> String {
    let mut out = String::from("| statistic | interval | data |");
    for n in sizes {
        out.push_str(&format!(" n = {n} |"));
    }
    out.push_str("\n|---|---|---|");
    out.push_str(&"---:|".repeat(sizes.len()));
    out.push('\n');
    let mut keys: Vec<(&str, &str, &str)> = Vec::new();
    for c in cells {
        let key = (c.statistic, c.method, c.data.as_str());
        if !keys.contains(&key) {
            keys.push(key);
        }
    }
    for (statistic, method, data) in keys {
        out.push_str(&format!("| {statistic} | {method} | {data} |"));
        for &n in sizes {
            match cells
                .iter()
                .find(|c| (c.statistic, c.method, c.data.as_str(), c.n) == (statistic, method, data, n))
            {
                Some(c) => out.push_str(&format!(" {:.1}% |", 100.0 * c.coverage)),
                None => out.push_str(" |"),
            }
        }
        out.push('\n');
    }
    out
}
