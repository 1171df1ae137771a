//! `rgoal compare`: the settings of one axis of a sweep compared as rliable recommends (Agarwal et al.,
//! NeurIPS 2021), from each run's metric in `metrics.csv`. Per value of the axis: the number of runs,
//! the mean, the interquartile mean with a 95% stratified-bootstrap interval, and the probability of
//! improvement over a baseline value with its interval. The strata are the combinations of the sweep's
//! other axes (maps included): a resample draws runs within each, so that every setting keeps its mix.
//! Measured coverage of these intervals: `docs/statistics.md` (they hold from 10 seeds).
//! The figure and the table of a comparison are drawn in `compare_view.rs`.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::StudyError;
use super::compare_stats::{
    Cell, CellKey, Layouts, describe, difference_and_ratio, improvement, layout_effect, unpaired,
};
pub use super::compare_stats::{Compared, Estimate, Stratum};
pub use super::metric::Metric;
use super::metric::{missing_column, no_value};
use super::select::{
    CLASS_COLUMNS, distinct, filtered_rows, numeric_order, read_joined, steps_follow_pretrain, strata_of, stratum_text,
};
use crate::base::ConfigError;
use crate::base::hash::Fnv1a;
use crate::base::rng::seeded_stream;
use crate::export::ParamColumns;
use crate::export::sweep::MetricsRow;
use crate::world::source::GENERATED_COLUMNS;
use std::collections::BTreeSet;

/// Bootstrap resamples per interval unless told otherwise (`compare --resamples`; the effect figure's).
pub const RESAMPLES: usize = 2000;

/// How to compare.
#[derive(Clone, Debug, Default)]
pub struct CompareOptions {
    /// The axis whose values are compared.
    pub by: String,
    /// The per-run metric compared.
    pub metric: Metric,
    /// The value the others are compared with (by default the first in the sweep's order).
    pub baseline: Option<String>,
    /// Bootstrap resamples per interval.
    pub resamples: usize,
    /// Only the runs whose column KEY holds VALUE (as written in the CSV), for every (KEY, VALUE).
    pub filters: Vec<(String, String)>,
    /// One comparison per combination of values of these keys (see [`compare_within`]).
    pub within: Vec<String>,
    /// Whether the maps are fixed or replicates (what the intervals resample).
    pub maps: MapsAs,
}

/// The comparison.
#[non_exhaustive]
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// The axis compared.
    pub by: String,
    /// The metric compared.
    pub metric: Metric,
    /// Whether a lower value of the metric is better.
    pub lower_is_better: bool,
    /// The baseline value.
    pub baseline: String,
    /// The other axes, whose combinations are the strata.
    pub strata_axes: Vec<String>,
    /// The maps the compared runs are on.
    pub maps: usize,
    /// Whether the maps are replicates and every value ran on the same layouts: the difference and ratio
    /// are over layouts (Student's t on the layouts' differences), IQM and P(improvement) resample the
    /// maps, then the runs within them; rather than the runs within fixed maps.
    pub maps_resampled: bool,
    /// How the intervals were computed, and what they rest on ("M layouts x n seeds"), in words.
    pub method: String,
    /// The filters the runs were chosen by, as `KEY=VALUE`.
    pub filters: Vec<String>,
    /// The shortest and the longest main phase among the runs, in real steps (what `final`, `auc` and
    /// `mean:A-B` average over; `None` in a file of an older rgoal).
    pub main_steps: Option<(u64, u64)>,
    /// The longest window among the runs (`bin`): main phases that differ by less are one design (a
    /// main phase begins at the end of the episode that crosses pre-training's budget).
    pub bin: u64,
    /// Per value of the axis, in numeric order where the values are numbers.
    pub values: Vec<Compared>,
    /// What a reader must know of these numbers' grain: a time to half the best score reached within a
    /// few windows (its resolution is one window), or censored runs in the middle half.
    pub warnings: Vec<String>,
}

/// One comparison of [`compare_within`]: the values of the `within` keys, and the comparison of its runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Group {
    /// The values of the `within` keys, as `KEY = VALUE, ...` (empty when there are none).
    pub value: String,
    /// Each `within` key and its value here.
    pub within: Vec<(String, String)>,
    /// The comparison among its runs.
    pub comparison: Comparison,
}

impl Group {
    /// The comparison of all the runs, as the one group of no stratum.
    pub fn of(comparison: Comparison) -> Group {
        Group {
            value: String::new(),
            within: Vec::new(),
            comparison,
        }
    }
}

/// Compares the values of `opts.by` in the sweep directory `dir` (the runs that pass `opts.filters`).
pub fn compare(dir: &Path, opts: &CompareOptions) -> Result<Comparison, StudyError> {
    compare_dirs(&[dir.to_path_buf()], opts)
}

/// [`compare`] over the runs of several directories of one study taken as one (sweeps run apart, say
/// T = 0 and T = 10): their grids joined. Their columns must be the same, and no run (its settings and
/// seed) may be in two of them.
pub fn compare_dirs(dirs: &[PathBuf], opts: &CompareOptions) -> Result<Comparison, StudyError> {
    let rows = read_joined(dirs, opts.metric)?;
    let rows = filtered_rows(&rows, &opts.by, &[], &opts.filters, &[])?;
    compare_rows(&rows, opts)
}

/// One comparison of the values of `opts.by` per combination of values of `opts.within` (each key's
/// values in numeric order where they are numbers, the first key slowest), each over the runs with them.
pub fn compare_within(dirs: &[PathBuf], opts: &CompareOptions) -> Result<Vec<Group>, StudyError> {
    let rows = read_joined(dirs, opts.metric)?;
    let rows = filtered_rows(&rows, &opts.by, &opts.within, &opts.filters, &[])?;
    strata_of(&rows, &opts.within)
        .into_iter()
        .map(|(within, these)| {
            let comparison = compare_rows(&these, opts).map_err(|e| match e {
                StudyError::Config(c) if !within.is_empty() => {
                    ConfigError::new(c.key, format!("{}: {}", stratum_text(&within), c.message)).into()
                }
                other => other,
            })?;
            Ok(Group {
                value: stratum_text(&within),
                within,
                comparison,
            })
        })
        .collect()
}

/// A run's score for ranking and its score for means: for a time to half the best score, a run that
/// never reached half ranks after every run that did (infinity), and counts at its step budget in a mean.
fn scores(metric: Metric, r: &MetricsRow) -> Result<(f64, f64), ConfigError> {
    match metric.of(r) {
        Some(v) => Ok((v, v)),
        None if metric.censored() => {
            missing_column(metric, r)?;
            Ok((f64::INFINITY, metric.budget(r)))
        }
        None => Err(no_value(metric, r)),
    }
}

/// Where a comparison's maps come from, which decides what its intervals resample.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MapsAs {
    /// Generated maps are replicates (draws of a generator, whose layouts vary), map files are fixed.
    #[default]
    Auto,
    /// The maps are the maps of interest: the intervals resample runs within each map (a stratum).
    Fixed,
    /// The maps are a sample of layouts: the intervals resample maps (within each generator setting,
    /// its size and landmark count), then runs within the drawn maps.
    Replicates,
}

impl MapsAs {
    /// Whether runs on several maps are pooled as replicates, for runs whose maps are `generated`.
    pub fn pools(self, generated: bool) -> bool {
        match self {
            MapsAs::Auto => generated,
            MapsAs::Fixed => false,
            MapsAs::Replicates => true,
        }
    }
}

/// How a comparison's runs are laid out: the maps they are on, whether the maps are replicates paired
/// across values (`replicates`), what the intervals resample (`layouts`), and the other axes whose
/// combinations are its strata.
struct Design {
    maps: usize,
    replicates: bool,
    layouts: Layouts,
    strata_axes: Vec<String>,
}

/// The [`Design`] of comparing `opts.by` among `rows`, whose varying columns are `axes`.
fn design(rows: &[&MetricsRow], opts: &CompareOptions, axes: &[&str]) -> Design {
    let is_map_key = ParamColumns::is_map_key;
    let generated = rows.first().is_some_and(|r| r.params.layout().generator);
    let maps = distinct(rows.iter().filter_map(|r| r.params.get("map"))).len();
    // Maps as replicates: the intervals are over layouts. A comparison of map settings (map_width, say)
    // compares two samples of layouts; any other pairs each layout with itself.
    let pooled = maps > 1 && opts.maps.pools(generated);
    let replicates = !is_map_key(&opts.by) && pooled;
    let layouts = match (pooled, replicates) {
        (false, _) => Layouts::Fixed,
        (true, true) => Layouts::Paired,
        (true, false) => Layouts::Unpaired,
    };
    // A generated map's parameters vary with the map, so they never split a stratum further; and a
    // comparison of maps (or of map sizes) pools the maps of each value instead of pairing them. Maps
    // that are replicates are clusters, not strata.
    let derived = steps_follow_pretrain(rows);
    let strata_axes: Vec<String> = axes
        .iter()
        .filter(|a| {
            let left_out = **a == opts.by
                || (derived && **a == "steps")
                || GENERATED_COLUMNS.contains(*a)
                || (is_map_key(&opts.by) && is_map_key(a))
                || (replicates && **a == "map");
            !left_out
        })
        .map(|a| a.to_string())
        .collect();
    Design {
        maps,
        replicates,
        layouts,
        strata_axes,
    }
}

/// Compares the values of `opts.by` among `rows`.
pub(crate) fn compare_rows(rows: &[&MetricsRow], opts: &CompareOptions) -> Result<Comparison, StudyError> {
    let axes = ParamColumns::varying(rows.iter().map(|r| &r.params));
    if !axes.contains(&opts.by.as_str()) {
        return Err(ConfigError::option(
            "by",
            format!("{} takes one value in these runs: nothing to compare", opts.by),
        )
        .into());
    }
    let Design {
        maps,
        replicates,
        layouts,
        strata_axes,
    } = design(rows, opts, &axes);
    let key_of = |r: &MetricsRow| -> CellKey {
        let get = |a: &str| r.params.get(a).unwrap_or("").to_string();
        let stratum = strata_axes.iter().map(|a| get(a)).collect();
        if replicates {
            (CLASS_COLUMNS.iter().map(|a| get(a)).collect(), get("map"), stratum)
        } else {
            (Vec::new(), String::new(), stratum)
        }
    };
    // value -> cells, values in numeric order where they are numbers.
    let order = numeric_order(distinct(rows.iter().filter_map(|r| r.params.get(&opts.by))));
    let (groups, seeds) = cells_by_value(rows, opts, &order, &key_of)?;
    let baseline = opts.baseline.clone().unwrap_or_else(|| groups[0].0.clone());
    let Some(b) = groups.iter().position(|(v, _)| *v == baseline) else {
        return Err(ConfigError::option(
            "baseline",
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
        .map(|(i, (value, cells))| {
            let base = (i != b).then(|| groups[b].1.as_slice());
            let mut c = compared(value, cells, base, lower, opts.resamples, layouts)
                .map_err(|m| ConfigError::option("maps", format!("{} = {value}: {m}", opts.by)))?;
            if let Some(base) = base {
                c.paired_strata = Some(cells.iter().filter(|x| base.iter().any(|y| y.key == x.key)).count());
                c.unpaired = unpaired(cells, base, &strata_axes);
            }
            c.seeds = seeds[i].len();
            Ok(c)
        })
        .collect::<Result<Vec<Compared>, ConfigError>>()?;
    let seeds_per_layout = values.iter().map(|v| v.seeds).max().unwrap_or(0);
    let method = interval_method(layouts, maps, seeds_per_layout);
    Ok(Comparison {
        by: opts.by.clone(),
        metric: opts.metric,
        lower_is_better: lower,
        baseline,
        strata_axes,
        maps,
        maps_resampled: replicates,
        method,
        filters: opts.filters.iter().map(|(k, v)| format!("{k}={v}")).collect(),
        main_steps: rows
            .iter()
            .map(|r| r.metrics.main_steps)
            .collect::<Option<Vec<u64>>>()
            .and_then(|m| Some((*m.iter().min()?, *m.iter().max()?))),
        bin: rows.iter().filter_map(|r| r.params.parsed("bin")).max().unwrap_or(0),
        warnings: coarse(opts, rows, &values),
        values,
    })
}

/// The warnings of a comparison whose numbers are coarse (see [`Comparison::warnings`]): a time to half
/// the best score is a window's end, so one reached within 3 windows tells apart no more than 3 values;
/// and where more than a quarter of a value's runs never reached it, its IQM is only a bound.
fn coarse(opts: &CompareOptions, rows: &[&MetricsRow], values: &[Compared]) -> Vec<String> {
    if !opts.metric.censored() {
        return Vec::new();
    }
    let mut out = Vec::new();
    let bin = rows
        .iter()
        .filter_map(|r| r.params.parsed::<f64>("bin"))
        .fold(0.0, f64::max);
    for v in values {
        let these: Vec<f64> = rows
            .iter()
            .filter(|r| r.params.get(&opts.by) == Some(v.value.as_str()))
            .filter_map(|r| opts.metric.of(r))
            .collect();
        let mut sorted = these.clone();
        sorted.sort_by(f64::total_cmp);
        if let Some(median) = sorted.get(sorted.len() / 2)
            && bin > 0.0
            && *median <= 3.0 * bin
        {
            let windows = (median / bin).ceil();
            out.push(format!(
                "{} = {}: half of its runs reach half the best score within {windows} window{} of {} steps: {} is \
                 a window's end, so it tells apart only a few values here (give the sweep a smaller bin)",
                opts.by,
                v.value,
                if windows == 1.0 { "" } else { "s" },
                bin,
                opts.metric
            ));
        }
        if v.censored * 4 > v.n {
            out.push(format!(
                "{} = {}: {} of its {} runs never reached half the best score, into the middle half: its IQM is \
                 only a bound (above the budget), and its mean a restricted one",
                opts.by, v.value, v.censored, v.n
            ));
        }
    }
    out
}

/// A value of the compared axis and its cells.
type ValueCells = (String, Vec<Cell>);

/// The runs' cells per value of `opts.by`, in the order of `order`, and the seeds of each value: a cell
/// holds the runs of one value with one key (`key_of`), their ranked and mean scores.
fn cells_by_value(
    rows: &[&MetricsRow],
    opts: &CompareOptions,
    order: &[String],
    key_of: &dyn Fn(&MetricsRow) -> CellKey,
) -> Result<(Vec<ValueCells>, Vec<BTreeSet<u64>>), StudyError> {
    let mut groups: Vec<ValueCells> = order.iter().map(|v| (v.clone(), Vec::new())).collect();
    let mut seeds: Vec<BTreeSet<u64>> = vec![Default::default(); order.len()];
    // Values and cells found through indexes, in order of first appearance: linear in the runs.
    let value_at: std::collections::HashMap<&str, usize> =
        order.iter().enumerate().map(|(i, v)| (v.as_str(), i)).collect();
    let mut cell_at: std::collections::HashMap<(usize, CellKey), usize> = std::collections::HashMap::new();
    for r in rows {
        let (rank, mean_score) = scores(opts.metric, r)?;
        let value = r.params.get(&opts.by).unwrap_or("");
        let g = *value_at.get(value).expect("a value of the rows");
        seeds[g].insert(r.seed);
        let key = key_of(r);
        let layout = (
            CLASS_COLUMNS
                .iter()
                .map(|a| r.params.get(a).unwrap_or("").to_string())
                .collect(),
            r.params.get("map").unwrap_or("").to_string(),
        );
        let cells = &mut groups[g].1;
        let i = match cell_at.get(&(g, key.clone())) {
            Some(&i) => i,
            None => {
                cell_at.insert((g, key.clone()), cells.len());
                cells.push(Cell {
                    key,
                    ranked: Vec::new(),
                    means: Vec::new(),
                    layouts: Vec::new(),
                });
                cells.len() - 1
            }
        };
        cells[i].ranked.push(rank);
        cells[i].means.push(mean_score);
        cells[i].layouts.push(layout);
    }
    Ok((groups, seeds))
}

/// How a comparison's intervals are computed, in words for its header and its rows: over layouts where
/// the maps are replicates (`maps` of them, `seeds` per layout), else over runs within fixed strata.
fn interval_method(layouts: Layouts, maps: usize, seeds: usize) -> String {
    let over = format!("{maps} layouts x {seeds} seeds");
    match layouts {
        Layouts::Fixed => "95% stratified-bootstrap intervals (runs resampled within each stratum)".to_string(),
        Layouts::Paired => format!(
            "maps as replicates, {over}: difference by Student's t on the layouts' differences, ratio the geometric \
             mean of the layouts' ratios by t on their logs, IQM and P(improvement) by the two-level bootstrap \
             (maps, then seeds)"
        ),
        Layouts::Unpaired => format!(
            "maps as replicates, {over}, each value on layouts of its own: difference by Welch's t on the layout \
             means, ratio of the geometric means by Welch's t on their logs, IQM and P(improvement) over the runs \
             within each stratum"
        ),
    }
}

/// One value's statistics from its cells, and, unless it is the baseline (`base` is `None`), its
/// improvement on the baseline's cells, difference and ratio: over layouts where `layouts` pools them
/// (refused, with the reason, where they are too few), else by the stratified bootstrap.
fn compared(
    value: &str,
    cells: &[Cell],
    base: Option<&[Cell]>,
    lower: bool,
    resamples: usize,
    layouts: Layouts,
) -> Result<Compared, String> {
    // Each value's stream is named by the value, so that the same runs give the same intervals whichever
    // other values are compared beside them (an effect figure's point is the compare of two values).
    let mut name = Fnv1a::new();
    name.write(value.as_bytes());
    let mut rng = seeded_stream(0xC0_4BA2E, name.finish(), 0);
    let mut c = describe(value, cells, resamples, &mut rng);
    c.is_baseline = base.is_none();
    if let Some(base) = base {
        improvement(&mut c, cells, base, lower, resamples, &mut rng);
        // With no stratum in common there is nothing to compare: no number rather than a pooled one.
        if cells.iter().any(|x| base.iter().any(|y| y.key == x.key)) {
            let (d, r, basis) = match layouts {
                Layouts::Fixed => difference_and_ratio(cells, base, resamples, &mut rng),
                mode => {
                    let (d, r, m, df, basis) = layout_effect(cells, base, mode)?;
                    (c.layouts, c.df) = (Some(m), Some(df));
                    (d, r, basis)
                }
            };
            (c.difference, c.ratio, c.basis) = (Some(d), Some(r), Some(basis));
        }
    }
    Ok(c)
}

/// A number for the text tables: a step count as a whole number, a score with 5 decimals.
pub(crate) fn number(x: f64) -> String {
    if x.abs() >= 1000.0 {
        format!("{x:.0}")
    } else {
        format!("{x:.5}")
    }
}
