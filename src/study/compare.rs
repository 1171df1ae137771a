//! `rgoal compare`: the settings of one axis of a sweep compared as rliable recommends (Agarwal et al.,
//! NeurIPS 2021), from each run's metric in `metrics.csv`. Per value of the axis: the number of runs,
//! the mean, the interquartile mean with a 95% stratified-bootstrap interval, and the probability of
//! improvement over a baseline value with its interval. The strata are the combinations of the sweep's
//! other axes (maps included): a resample draws runs within each, so that every setting keeps its mix.
//! Measured coverage of these intervals: the README's statistics section (they hold from 10 seeds).
//! The figure and the table of a comparison are drawn in `compare_view.rs`.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::StudyError;
use super::inputs::read_metrics;
pub use super::metric::Metric;
use crate::base::ConfigError;
use crate::base::rng::run_rng;
use crate::export::ParamColumns;
use crate::export::sweep::MetricsRow;
use crate::stats::{iqm, mean, probability_of_improvement, stratified_bootstrap};
use crate::world::source::GENERATED_COLUMNS;

/// How to compare.
#[derive(Clone, Debug, Default)]
pub struct CompareOptions {
    pub by: String,
    pub metric: Metric,
    /// The value the others are compared with (by default the first in the sweep's order).
    pub baseline: Option<String>,
    pub resamples: usize,
    /// Only the runs whose column KEY holds VALUE (as written in the CSV), for every (KEY, VALUE).
    pub filters: Vec<(String, String)>,
    /// One comparison per value of this key (see [`compare_within`]).
    pub within: Option<String>,
}

/// An estimate with its 95% stratified-bootstrap interval.
#[derive(Copy, Clone, Debug, PartialEq, Serialize)]
pub struct Estimate {
    pub estimate: f64,
    pub low: f64,
    pub high: f64,
}

/// One value of the axis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Compared {
    pub value: String,
    /// Whether this is the baseline value (which has no improvement, difference or ratio).
    pub is_baseline: bool,
    pub n: usize,
    /// Runs whose metric is censored: for `steps_to_half`, runs that never reached half the best score
    /// within their steps (counted as taking longer than every run that did).
    pub censored: usize,
    /// The mean; for a censored metric the restricted mean, each censored run counted at its step budget
    /// (survival analysis's restricted mean).
    pub mean: f64,
    /// The interquartile mean, `None` when censored runs reach into the middle half (more than a quarter
    /// censored): it is then only known to be above the budget.
    pub iqm: Option<f64>,
    pub iqm_low: Option<f64>,
    pub iqm_high: Option<f64>,
    /// P(a run of this value is better than a run of the baseline), averaged over the strata both have;
    /// "better" is higher, or lower for a lower-is-better metric. `None` for the baseline.
    pub p_improvement: Option<f64>,
    pub p_low: Option<f64>,
    pub p_high: Option<f64>,
    /// This value's mean minus the baseline's, and their ratio (`None` for the baseline).
    pub difference: Option<Estimate>,
    pub ratio: Option<Estimate>,
    /// The scores of the value's runs, by stratum (for its performance profile).
    #[serde(skip)]
    pub strata: Vec<Stratum>,
}

/// The comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    pub by: String,
    pub metric: Metric,
    /// Whether a lower value of the metric is better.
    pub lower_is_better: bool,
    pub baseline: String,
    /// The other axes, whose combinations are the strata.
    pub strata_axes: Vec<String>,
    /// The filters the runs were chosen by, as `KEY=VALUE`.
    pub filters: Vec<String>,
    pub values: Vec<Compared>,
}

/// One comparison of [`compare_within`]: the value of the `within` key, and the comparison of its runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Group {
    pub value: String,
    pub comparison: Comparison,
}

/// One stratum of a value: the other axes' values, and its runs' scores.
pub type Stratum = (Vec<String>, Vec<f64>);

/// Compares the values of `opts.by` in the sweep directory `dir` (the runs that pass `opts.filters`).
pub fn compare(dir: &Path, opts: &CompareOptions) -> Result<Comparison, StudyError> {
    compare_dirs(&[dir.to_path_buf()], opts)
}

/// [`compare`] over the runs of several directories of one study taken as one (sweeps run apart, say
/// T = 0 and T = 10): their grids joined. Their columns must be the same, and no run (its settings and
/// seed) may be in two of them.
pub fn compare_dirs(dirs: &[PathBuf], opts: &CompareOptions) -> Result<Comparison, StudyError> {
    let rows = read_joined(dirs)?;
    let keys = keys_of(&rows);
    known(&keys, "--by", &opts.by)?;
    let rows = filtered(&rows, &keys, &opts.filters)?;
    compare_rows(&rows, opts)
}

/// One comparison of the values of `opts.by` per value of `opts.within` (in numeric order where the
/// values are numbers), each over the runs with that value.
pub fn compare_within(dirs: &[PathBuf], opts: &CompareOptions) -> Result<Vec<Group>, StudyError> {
    let rows = read_joined(dirs)?;
    let keys = keys_of(&rows);
    known(&keys, "--by", &opts.by)?;
    let Some(within) = opts.within.as_deref() else {
        return Ok(vec![Group {
            value: String::new(),
            comparison: compare_rows(&filtered(&rows, &keys, &opts.filters)?, opts)?,
        }]);
    };
    known(&keys, "--within", within)?;
    if within == opts.by {
        return Err(ConfigError::new("--within", "is the key compared (--by): give another key").into());
    }
    let rows = filtered(&rows, &keys, &opts.filters)?;
    let values = super::final_score::distinct(rows.iter().filter_map(|r| r.params.get(within)));
    values
        .into_iter()
        .map(|v| {
            let these: Vec<&MetricsRow> = rows
                .iter()
                .copied()
                .filter(|r| r.params.get(within) == Some(&v))
                .collect();
            let comparison = compare_rows(&these, opts).map_err(|e| match e {
                StudyError::Config(c) => ConfigError::new(c.key, format!("{within} = {v}: {}", c.message)).into(),
                other => other,
            })?;
            Ok(Group { value: v, comparison })
        })
        .collect()
}

/// The runs of every directory's `metrics.csv`, in the order given. A directory whose columns differ
/// from the first's (a generated map's columns in one only), or a run of the same settings and seed in
/// two directories, is refused: the join would compare unlike runs or count one twice.
fn read_joined(dirs: &[PathBuf]) -> Result<Vec<MetricsRow>, StudyError> {
    let mut rows: Vec<MetricsRow> = Vec::new();
    let mut seen: std::collections::HashMap<(ParamColumns, u64), usize> = std::collections::HashMap::new();
    for (k, dir) in dirs.iter().enumerate() {
        let these = read_metrics(dir)?;
        if let (Some(first), Some(this)) = (rows.first(), these.first())
            && first.params.map_columns() != this.params.map_columns()
        {
            return Err(ConfigError::new(
                dir.display().to_string(),
                format!(
                    "its metrics.csv has other columns than {}'s (a generated map's in one only): these are not \
                     one study",
                    dirs[0].display()
                ),
            )
            .into());
        }
        for r in these {
            if let Some(j) = seen.insert((r.params.clone(), r.seed), k)
                && j != k
            {
                return Err(ConfigError::new(
                    dir.display().to_string(),
                    format!(
                        "run {} (seed {}) has the settings and seed of a run in {}: a run may be in one \
                         directory only",
                        r.run_id,
                        r.seed,
                        dirs[j].display()
                    ),
                )
                .into());
            }
            rows.push(r);
        }
    }
    Ok(rows)
}

fn keys_of(rows: &[MetricsRow]) -> Vec<&'static str> {
    rows.first().map_or_else(
        || ParamColumns::header(crate::export::MapColumns::Name),
        |r| r.params.keys(),
    )
}

fn known(keys: &[&str], flag: &str, key: &str) -> Result<(), ConfigError> {
    if keys.contains(&key) {
        return Ok(());
    }
    Err(ConfigError::new(
        flag,
        format!("unknown key {key:?}; the keys are {}", keys.join(", ")),
    ))
}

/// The rows that pass every filter; a filter no row passes is refused with the values there are.
fn filtered<'a>(
    rows: &'a [MetricsRow],
    keys: &[&str],
    filters: &[(String, String)],
) -> Result<Vec<&'a MetricsRow>, ConfigError> {
    let mut kept: Vec<&MetricsRow> = rows.iter().collect();
    for (key, value) in filters {
        known(keys, "--filter", key)?;
        let values = super::final_score::distinct(kept.iter().filter_map(|r| r.params.get(key)));
        kept.retain(|r| r.params.get(key) == Some(value.as_str()));
        if kept.is_empty() {
            return Err(ConfigError::new(
                "--filter",
                format!("no run has {key} = {value}; its values are {}", values.join(", ")),
            ));
        }
    }
    Ok(kept)
}

/// A run's score for ranking and its score for means: for `steps_to_half`, a run that never reached half
/// the best score ranks after every run that did (infinity), and counts at its step budget in a mean.
fn scores(metric: Metric, r: &MetricsRow) -> Result<(f64, f64), ConfigError> {
    match (metric, metric.of(r)) {
        (_, Some(v)) => Ok((v, v)),
        (Metric::StepsToHalf, None) => {
            let budget = r
                .params
                .get("steps")
                .and_then(|s| s.parse::<f64>().ok())
                .unwrap_or(f64::INFINITY);
            Ok((f64::INFINITY, budget))
        }
        (_, None) => Err(ConfigError::new(
            "--metric",
            "normalized_final needs each map's best possible score, which this sweep's metrics lack",
        )),
    }
}

/// Compares the values of `opts.by` among `rows`.
fn compare_rows(rows: &[&MetricsRow], opts: &CompareOptions) -> Result<Comparison, StudyError> {
    let axes = ParamColumns::varying(rows.iter().map(|r| &r.params));
    if !axes.contains(&opts.by.as_str()) {
        return Err(ConfigError::new(
            "--by",
            format!("{} takes one value in these runs: nothing to compare", opts.by),
        )
        .into());
    }
    // A generated map's parameters vary with the map, so they never split a stratum further; and a
    // comparison of maps (or of map sizes) pools the maps of each value instead of pairing them.
    let is_map_key = ParamColumns::is_map_key;
    let strata_axes: Vec<String> = axes
        .iter()
        .filter(|a| **a != opts.by && !GENERATED_COLUMNS.contains(*a) && !(is_map_key(&opts.by) && is_map_key(a)))
        .map(|a| a.to_string())
        .collect();
    let stratum_of = |r: &MetricsRow| -> Vec<String> {
        strata_axes
            .iter()
            .map(|a| r.params.get(a).unwrap_or("").to_string())
            .collect()
    };
    // value -> stratum -> (rank scores, mean scores), values in numeric order where they are numbers.
    let order = super::final_score::distinct(rows.iter().filter_map(|r| r.params.get(&opts.by)));
    let mut groups: Vec<(String, Vec<Stratum>, Vec<Stratum>)> =
        order.iter().map(|v| (v.clone(), Vec::new(), Vec::new())).collect();
    for r in rows {
        let (rank, mean_score) = scores(opts.metric, r)?;
        let value = r.params.get(&opts.by).unwrap_or("");
        let (_, ranked, means) = groups
            .iter_mut()
            .find(|(v, _, _)| v == value)
            .expect("a value of the rows");
        let s = stratum_of(r);
        match ranked.iter().position(|(k, _)| *k == s) {
            Some(i) => {
                ranked[i].1.push(rank);
                means[i].1.push(mean_score);
            }
            None => {
                ranked.push((s.clone(), vec![rank]));
                means.push((s, vec![mean_score]));
            }
        }
    }
    let baseline = opts.baseline.clone().unwrap_or_else(|| groups[0].0.clone());
    let Some(b) = groups.iter().position(|(v, _, _)| *v == baseline) else {
        return Err(ConfigError::new(
            "--baseline",
            format!(
                "{} has no value {baseline:?}; its values are {}",
                opts.by,
                order.join(", ")
            ),
        )
        .into());
    };
    let lower = opts.metric.lower_is_better();
    let values = groups
        .iter()
        .enumerate()
        .map(|(i, (value, ranked, means))| {
            let mut rng = run_rng(0xC0_4BA2E, i as u64, 0);
            let mut c = describe(value, ranked, means, opts.resamples, &mut rng);
            c.is_baseline = i == b;
            if i != b {
                let (base_ranked, base_means) = (&groups[b].1, &groups[b].2);
                improvement(&mut c, ranked, base_ranked, lower, opts.resamples, &mut rng);
                let (d, r) = difference_and_ratio(means, base_means, opts.resamples, &mut rng);
                (c.difference, c.ratio) = (Some(d), Some(r));
            }
            c
        })
        .collect();
    Ok(Comparison {
        by: opts.by.clone(),
        metric: opts.metric,
        lower_is_better: lower,
        baseline,
        strata_axes,
        filters: opts.filters.iter().map(|(k, v)| format!("{k}={v}")).collect(),
        values,
    })
}

/// A value's runs described: its count, censored runs, mean and IQM with its interval.
fn describe(
    value: &str,
    ranked: &[Stratum],
    means: &[Stratum],
    resamples: usize,
    rng: &mut rand_xoshiro::Xoshiro256PlusPlus,
) -> Compared {
    let pooled: Vec<f64> = ranked.iter().flat_map(|(_, s)| s.iter().copied()).collect();
    let pooled_means: Vec<f64> = means.iter().flat_map(|(_, s)| s.iter().copied()).collect();
    let slices: Vec<&[f64]> = ranked.iter().map(|(_, s)| s.as_slice()).collect();
    let finite = |x: f64| x.is_finite().then_some(x);
    let (iqm_low, iqm_high) = stratified_bootstrap(
        &slices,
        |s| iqm(&s.iter().flatten().copied().collect::<Vec<_>>()),
        resamples,
        rng,
    );
    Compared {
        value: value.to_string(),
        is_baseline: false,
        n: pooled.len(),
        censored: pooled.iter().filter(|x| x.is_infinite()).count(),
        mean: mean(&pooled_means),
        iqm: finite(iqm(&pooled)),
        iqm_low: finite(iqm_low),
        iqm_high: finite(iqm_high),
        p_improvement: None,
        p_low: None,
        p_high: None,
        difference: None,
        ratio: None,
        strata: ranked.to_vec(),
    }
}

/// The probability of improvement of `c` over the baseline, in the strata both have, with its interval.
/// For a lower-is-better metric the scores are negated, so that "improvement" is "lower" (a censored
/// run, infinite, ties with another censored run).
fn improvement(
    c: &mut Compared,
    ranked: &[Stratum],
    base: &[Stratum],
    lower_is_better: bool,
    resamples: usize,
    rng: &mut rand_xoshiro::Xoshiro256PlusPlus,
) {
    let sign = if lower_is_better { -1.0 } else { 1.0 };
    let oriented = |s: &[f64]| -> Vec<f64> { s.iter().map(|x| sign * x).collect() };
    let paired: Vec<(Vec<f64>, Vec<f64>)> = ranked
        .iter()
        .filter_map(|(k, x)| {
            base.iter()
                .find(|(b, _)| b == k)
                .map(|(_, y)| (oriented(x), oriented(y)))
        })
        .collect();
    if paired.is_empty() {
        return;
    }
    let p_of = |pairs: &[(Vec<f64>, Vec<f64>)]| {
        pairs.iter().map(|(x, y)| probability_of_improvement(x, y)).sum::<f64>() / pairs.len() as f64
    };
    let flat: Vec<&[f64]> = paired.iter().flat_map(|(x, y)| [x.as_slice(), y.as_slice()]).collect();
    let (p_low, p_high) = stratified_bootstrap(
        &flat,
        |s| p_of(&s.chunks(2).map(|c| (c[0].clone(), c[1].clone())).collect::<Vec<_>>()),
        resamples,
        rng,
    );
    (c.p_improvement, c.p_low, c.p_high) = (Some(p_of(&paired)), Some(p_low), Some(p_high));
}

/// This value's mean minus the baseline's, and their ratio, each with a 95% stratified-bootstrap
/// interval: a resample draws the runs of each stratum of either, with replacement, independently.
fn difference_and_ratio(
    means: &[Stratum],
    base: &[Stratum],
    resamples: usize,
    rng: &mut rand_xoshiro::Xoshiro256PlusPlus,
) -> (Estimate, Estimate) {
    let mine: Vec<&[f64]> = means.iter().map(|(_, s)| s.as_slice()).collect();
    let theirs: Vec<&[f64]> = base.iter().map(|(_, s)| s.as_slice()).collect();
    let both: Vec<&[f64]> = mine.iter().chain(&theirs).copied().collect();
    let split = mine.len();
    let means_of = |s: &[Vec<f64>]| {
        let m = |part: &[Vec<f64>]| mean(&part.iter().flatten().copied().collect::<Vec<_>>());
        (m(&s[..split]), m(&s[split..]))
    };
    let whole: Vec<Vec<f64>> = both.iter().map(|s| s.to_vec()).collect();
    let (x, y) = means_of(&whole);
    let (d_low, d_high) = stratified_bootstrap(
        &both,
        |s| {
            let (a, b) = means_of(s);
            a - b
        },
        resamples,
        rng,
    );
    let (r_low, r_high) = stratified_bootstrap(
        &both,
        |s| {
            let (a, b) = means_of(s);
            a / b
        },
        resamples,
        rng,
    );
    (
        Estimate {
            estimate: x - y,
            low: d_low,
            high: d_high,
        },
        Estimate {
            estimate: x / y,
            low: r_low,
            high: r_high,
        },
    )
}
