//! The statistics of `compare` for one value of the axis: its runs described (mean, IQM and its
//! interval) and, against the baseline, the probability of improvement, the difference and the ratio,
//! each with its interval, all resampled by one design (maps, then the runs of each cell).

use serde::Serialize;

use super::select::distinct;
use crate::stats::layouts::{MIN_LAYOUTS, layout_difference, layout_log_ratio, too_few_layouts};
use crate::stats::robust::Cluster;
use crate::stats::{iqm, mean, nested_bootstrap, nested_bootstrap_draws, probability_of_improvement, quantile};

/// An estimate with its 95% stratified-bootstrap interval.
#[non_exhaustive]
#[derive(Copy, Clone, Debug, PartialEq, Serialize)]
pub struct Estimate {
    /// The estimate.
    pub estimate: f64,
    /// The low end of its 95% interval.
    pub low: f64,
    /// The high end of its 95% interval.
    pub high: f64,
}

/// One value of the axis.
#[non_exhaustive]
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Compared {
    /// The value of the axis.
    pub value: String,
    /// Whether this is the baseline value (which has no improvement, difference or ratio).
    pub is_baseline: bool,
    /// Its runs.
    pub n: usize,
    /// The distinct seeds among its runs.
    pub seeds: usize,
    /// The maps its runs pool, where maps are replicates (else 1 per map the strata name, counted 1).
    pub maps: usize,
    /// Runs whose metric is censored: for `steps_to_half`, runs that never reached half the best score
    /// within their steps (counted as taking longer than every run that did).
    pub censored: usize,
    /// The mean; for a censored metric the restricted mean, each censored run counted at its step budget
    /// (survival analysis's restricted mean).
    pub mean: f64,
    /// The interquartile mean, `None` when censored runs reach into the middle half (more than a quarter
    /// censored): it is then only known to be above the budget.
    pub iqm: Option<f64>,
    /// The low end of the IQM's 95% interval.
    pub iqm_low: Option<f64>,
    /// The high end of the IQM's 95% interval.
    pub iqm_high: Option<f64>,
    /// P(a run of this value is better than a run of the baseline), averaged over the strata both have;
    /// "better" is higher, or lower for a lower-is-better metric. `None` for the baseline.
    pub p_improvement: Option<f64>,
    /// The low end of the probability of improvement's 95% interval.
    pub p_low: Option<f64>,
    /// The high end of the probability of improvement's 95% interval.
    pub p_high: Option<f64>,
    /// The strata (cells) of this value that the baseline has too: its probability of improvement,
    /// difference and ratio are computed on these alone, so that every number of its row compares like
    /// with like (`None` for the baseline).
    pub paired_strata: Option<usize>,
    /// The strata left out of this value's comparison with the baseline, each as `key=value, ...`: the
    /// value's strata without a baseline run, then the baseline's without a run of this value.
    pub unpaired: Vec<String>,
    /// The layouts its difference and ratio rest on, where the maps are replicates: the layouts both
    /// it and the baseline ran on (paired), or the fewer of the two's (unpaired); `None` otherwise.
    pub layouts: Option<usize>,
    /// The degrees of freedom of the t interval over layouts (Welch and Satterthwaite's), where there is one.
    pub df: Option<f64>,
    /// This value's mean minus the baseline's, over the strata both have (`None` for the baseline).
    pub difference: Option<Estimate>,
    /// This value's mean over the baseline's (`None` for the baseline).
    pub ratio: Option<Estimate>,
    /// The scores of the value's runs, by stratum (for its performance profile).
    #[serde(skip)]
    pub strata: Vec<Stratum>,
    /// What its difference and ratio intervals were made from (for a contrast of two effects).
    #[serde(skip)]
    pub(crate) basis: Option<EffectBasis>,
}

/// One stratum of a value: the other axes' values, and its runs' scores.
pub type Stratum = (Vec<String>, Vec<f64>);

/// The runs of one value of the axis in one cell: a stratum of the other axes within a map. `class` and
/// `cluster` are the map's generator setting and its name when maps are replicates; else both are empty
/// and the map, if it varies, is part of the stratum.
#[derive(Clone, Debug)]
pub(super) struct Cell {
    pub(super) key: CellKey,
    pub(super) ranked: Vec<f64>,
    pub(super) means: Vec<f64>,
    /// Each run's layout (beside `means`): its generator setting and its map.
    pub(super) layouts: Vec<Layout>,
}

/// A run's layout: its map's generator setting (the values of the generator's columns) and its map.
pub(crate) type Layout = (Vec<String>, String);

/// How a comparison's difference and ratio pool layouts, where its maps are replicates.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(super) enum Layouts {
    /// The maps are fixed (or one): no interval over layouts.
    Fixed,
    /// Every value ran on the same layouts: a difference per layout (Student's t on them), and the
    /// geometric mean of each layout's ratio (t on their logs).
    Paired,
    /// Each value ran on its own layouts (the values are map sizes): Welch's t on the layout means, and
    /// on their logs for the ratio of the geometric means.
    Unpaired,
}

/// (class, cluster, stratum).
pub(super) type CellKey = (Vec<String>, String, Vec<String>);

/// Cells of two samples each: a value's and the baseline's.
type Paired<T> = Vec<(CellKey, (T, T))>;

/// A class of clusters being grouped: its key, and each cluster's name and cells.
type Grouping<'a> = (&'a Vec<String>, Vec<(&'a String, Cluster<'a>)>);

/// The resampling design of some cells: grouped by class, then by cluster, in order of first appearance,
/// each cell with the samples `samples` gives it.
fn design<'a, T>(cells: &'a [(CellKey, T)], samples: impl Fn(&'a T) -> Vec<&'a [f64]>) -> Vec<Vec<Cluster<'a>>> {
    let mut classes: Vec<Grouping<'a>> = Vec::new();
    for ((class, cluster, _), t) in cells {
        let at = match classes.iter().position(|(c, _)| *c == class) {
            Some(i) => i,
            None => {
                classes.push((class, Vec::new()));
                classes.len() - 1
            }
        };
        let clusters = &mut classes[at].1;
        // Where maps are fixed, every cell is a cluster of its own (the stratified bootstrap).
        match clusters.iter().position(|(c, _)| *c == cluster && !cluster.is_empty()) {
            Some(i) => clusters[i].1.push(samples(t)),
            None => clusters.push((cluster, vec![samples(t)])),
        }
    }
    classes
        .into_iter()
        .flat_map(|(class, clusters)| {
            let clusters: Vec<Cluster<'a>> = clusters.into_iter().map(|(_, c)| c).collect();
            // Fixed maps: each cell its own class, so that no cell is drawn in another's place.
            if class.is_empty() && cells.iter().all(|((_, c, _), _)| c.is_empty()) {
                clusters.into_iter().map(|c| vec![c]).collect::<Vec<_>>()
            } else {
                vec![clusters]
            }
        })
        .collect()
}

/// A value's runs described: its count, censored runs, mean and IQM with its interval.
pub(super) fn describe(
    value: &str,
    cells: &[Cell],
    resamples: usize,
    rng: &mut rand_xoshiro::Xoshiro256PlusPlus,
) -> Compared {
    let pooled: Vec<f64> = cells.iter().flat_map(|c| c.ranked.iter().copied()).collect();
    let pooled_means: Vec<f64> = cells.iter().flat_map(|c| c.means.iter().copied()).collect();
    let keyed: Vec<(CellKey, &Cell)> = cells.iter().map(|c| (c.key.clone(), c)).collect();
    let classes = design(&keyed, |c| vec![c.ranked.as_slice()]);
    let finite = |x: f64| x.is_finite().then_some(x);
    let (iqm_low, iqm_high) = nested_bootstrap(
        &classes,
        |s| iqm(&s.iter().flat_map(|c| c[0].iter().copied()).collect::<Vec<_>>()),
        resamples,
        rng,
    );
    Compared {
        value: value.to_string(),
        is_baseline: false,
        n: pooled.len(),
        seeds: 0,
        maps: distinct(cells.iter().map(|c| c.key.1.as_str())).len(),
        censored: pooled.iter().filter(|x| x.is_infinite()).count(),
        mean: mean(&pooled_means),
        iqm: finite(iqm(&pooled)),
        iqm_low: finite(iqm_low),
        iqm_high: finite(iqm_high),
        p_improvement: None,
        p_low: None,
        p_high: None,
        paired_strata: None,
        unpaired: Vec::new(),
        layouts: None,
        df: None,
        basis: None,
        difference: None,
        ratio: None,
        strata: cells
            .iter()
            .map(|c| {
                let mut k = c.key.2.clone();
                if !c.key.1.is_empty() {
                    k.insert(0, c.key.1.clone());
                }
                (k, c.ranked.clone())
            })
            .collect(),
    }
}

/// This value's difference from the baseline and their ratio over layouts, each with its 95% interval,
/// from the layouts' means (`crate::stats::layouts`): per layout, the mean of the value's runs in the
/// strata it shares with the baseline, and the baseline's; the layouts grouped by generator setting.
/// Refused (the reason returned) where the layouts are too few for an interval: fewer than
/// [`MIN_LAYOUTS`] in all, or a generator setting with one layout, whose spread cannot be measured.
pub(super) fn layout_effect(
    cells: &[Cell],
    base: &[Cell],
    mode: Layouts,
) -> Result<(Estimate, Estimate, usize, f64, EffectBasis), String> {
    let shared = |side: &[Cell], other: &[Cell]| -> Vec<Cell> {
        side.iter()
            .filter(|x| other.iter().any(|y| y.key == x.key))
            .cloned()
            .collect()
    };
    let (mine, theirs) = (shared(cells, base), shared(base, cells));
    let per_layout = |side: &[Cell]| -> Vec<(Layout, f64)> {
        let mut sums: Vec<(Layout, f64, usize)> = Vec::new();
        for c in side {
            for (l, v) in c.layouts.iter().zip(&c.means) {
                match sums.iter_mut().find(|(k, _, _)| k == l) {
                    Some(e) => (e.1, e.2) = (e.1 + v, e.2 + 1),
                    None => sums.push((l.clone(), *v, 1)),
                }
            }
        }
        sums.into_iter().map(|(l, s, n)| (l, s / n as f64)).collect()
    };
    let (x, y) = (per_layout(&mine), per_layout(&theirs));
    let by_class = |side: &[(Layout, f64)]| -> Vec<Vec<f64>> {
        let mut classes: Vec<(Vec<String>, Vec<f64>)> = Vec::new();
        for ((class, _), v) in side {
            match classes.iter_mut().find(|(c, _)| c == class) {
                Some(e) => e.1.push(*v),
                None => classes.push((class.clone(), vec![*v])),
            }
        }
        classes.into_iter().map(|(_, v)| v).collect()
    };
    let paired = mode == Layouts::Paired;
    let (xs, ys) = if paired {
        // The layouts both ran on, in the value's order.
        let both: Vec<((Layout, f64), f64)> = x
            .iter()
            .filter_map(|(l, a)| y.iter().find(|(k, _)| k == l).map(|(_, b)| ((l.clone(), *a), *b)))
            .collect();
        let xs: Vec<(Layout, f64)> = both.iter().map(|(a, _)| a.clone()).collect();
        let ys: Vec<(Layout, f64)> = both.iter().map(|((l, _), b)| (l.clone(), *b)).collect();
        (by_class(&xs), by_class(&ys))
    } else {
        (by_class(&x), by_class(&y))
    };
    let count = |c: &[Vec<f64>]| c.iter().map(Vec::len).sum::<usize>();
    let layouts = count(&xs).min(count(&ys));
    let too_few = if layouts < MIN_LAYOUTS {
        Some(format!("{layouts} layouts"))
    } else if xs.iter().chain(&ys).any(|c| c.len() < 2) {
        Some("a generator setting with one layout and its others".to_string())
    } else {
        None
    };
    if let Some(what) = too_few {
        return Err(too_few_layouts(&what));
    }
    let basis = EffectBasis::Layouts {
        paired,
        value: if paired { pairs_kept(&x, &y) } else { x.clone() },
        baseline: if paired { pairs_kept(&y, &x) } else { y.clone() },
    };
    let (d, (d_lo, d_hi)) = layout_difference(&xs, &ys, paired);
    let (r, (r_lo, r_hi)) = layout_log_ratio(&xs, &ys, paired);
    Ok((
        Estimate {
            estimate: d.estimate,
            low: d_lo,
            high: d_hi,
        },
        Estimate {
            estimate: r,
            low: r_lo,
            high: r_hi,
        },
        layouts,
        d.df,
        basis,
    ))
}

/// The layouts of `side` that `other` has too, in `side`'s order.
fn pairs_kept(side: &[(Layout, f64)], other: &[(Layout, f64)]) -> Vec<(Layout, f64)> {
    side.iter()
        .filter(|(l, _)| other.iter().any(|(k, _)| k == l))
        .cloned()
        .collect()
}

/// What an effect's interval was made from, for a contrast of two effects: the bootstrap's draws of the
/// difference and the ratio (in the order drawn), or each layout's mean of the value and of the baseline.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum EffectBasis {
    /// The draws of the difference and of the ratio.
    Draws(Vec<f64>, Vec<f64>),
    /// Each layout's mean of the value's runs and of the baseline's: on the same layouts (`paired`,
    /// in the same order), or on layouts of their own.
    Layouts {
        /// Whether the value and the baseline ran on the same layouts.
        paired: bool,
        /// The value's layouts and their means.
        value: Vec<(Layout, f64)>,
        /// The baseline's layouts and their means.
        baseline: Vec<(Layout, f64)>,
    },
}

/// The strata of `cells` and `base` that the other lacks, as `key=value, ...` (the stratum axes named by
/// `axes`, a map's name first where maps are replicates): the value's, then the baseline's.
pub(super) fn unpaired(cells: &[Cell], base: &[Cell], axes: &[String]) -> Vec<String> {
    let name = |c: &Cell| -> String {
        let mut parts: Vec<String> = Vec::new();
        if !c.key.1.is_empty() {
            parts.push(format!("map={}", c.key.1));
        }
        parts.extend(axes.iter().zip(&c.key.2).map(|(a, v)| format!("{a}={v}")));
        parts.join(", ")
    };
    let lacking = |of: &[Cell], other: &[Cell]| -> Vec<String> {
        of.iter()
            .filter(|x| !other.iter().any(|y| y.key == x.key))
            .map(name)
            .collect()
    };
    let mut out = lacking(cells, base);
    out.extend(lacking(base, cells));
    out
}

/// The probability of improvement of `c` over the baseline, in the cells both have, with its interval.
/// For a lower-is-better metric the scores are negated, so that "improvement" is "lower" (a censored
/// run, infinite, ties with another censored run).
pub(super) fn improvement(
    c: &mut Compared,
    cells: &[Cell],
    base: &[Cell],
    lower_is_better: bool,
    resamples: usize,
    rng: &mut rand_xoshiro::Xoshiro256PlusPlus,
) {
    let sign = if lower_is_better { -1.0 } else { 1.0 };
    let oriented = |s: &[f64]| -> Vec<f64> { s.iter().map(|x| sign * x).collect() };
    let paired: Paired<Vec<f64>> = cells
        .iter()
        .filter_map(|x| {
            base.iter()
                .find(|y| y.key == x.key)
                .map(|y| (x.key.clone(), (oriented(&x.ranked), oriented(&y.ranked))))
        })
        .collect();
    if paired.is_empty() {
        return;
    }
    let p_of = |cells: &[Vec<Vec<f64>>]| {
        cells
            .iter()
            .map(|c| probability_of_improvement(&c[0], &c[1]))
            .sum::<f64>()
            / cells.len() as f64
    };
    let whole: Vec<Vec<Vec<f64>>> = paired.iter().map(|(_, (x, y))| vec![x.clone(), y.clone()]).collect();
    let classes = design(&paired, |(x, y)| vec![x.as_slice(), y.as_slice()]);
    let (p_low, p_high) = nested_bootstrap(&classes, p_of, resamples, rng);
    (c.p_improvement, c.p_low, c.p_high) = (Some(p_of(&whole)), Some(p_low), Some(p_high));
}

/// This value's mean minus the baseline's, and their ratio, each with a 95% interval, over the cells both
/// have (a cell of one alone has nothing to be compared with, and pooling it would compare unlike runs: a
/// 100k-step run of the baseline against the value's 300k-step ones): a resample draws the maps where
/// they are replicates (the same maps for both), then the runs of each cell of either, with
/// replacement, independently.
pub(super) fn difference_and_ratio(
    cells: &[Cell],
    base: &[Cell],
    resamples: usize,
    rng: &mut rand_xoshiro::Xoshiro256PlusPlus,
) -> (Estimate, Estimate, EffectBasis) {
    let both: Paired<&Vec<f64>> = cells
        .iter()
        .filter_map(|x| {
            base.iter()
                .find(|y| y.key == x.key)
                .map(|y| (x.key.clone(), (&x.means, &y.means)))
        })
        .collect();
    let means_of = |s: &[Vec<Vec<f64>>]| {
        let m = |side: usize| mean(&s.iter().flat_map(|c| c[side].iter().copied()).collect::<Vec<_>>());
        (m(0), m(1))
    };
    let whole: Vec<Vec<Vec<f64>>> = both.iter().map(|(_, (x, y))| vec![x.to_vec(), y.to_vec()]).collect();
    let (x, y) = means_of(&whole);
    let classes = design(&both, |(x, y)| vec![x.as_slice(), y.as_slice()]);
    let differences = nested_bootstrap_draws(
        &classes,
        |s| {
            let (a, b) = means_of(s);
            a - b
        },
        resamples,
        rng,
    );
    let ratios = nested_bootstrap_draws(
        &classes,
        |s| {
            let (a, b) = means_of(s);
            a / b
        },
        resamples,
        rng,
    );
    let (d_low, d_high) = percentile_interval(&differences);
    let (r_low, r_high) = percentile_interval(&ratios);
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
        EffectBasis::Draws(differences, ratios),
    )
}

/// The 95% percentile interval of `draws`.
pub(super) fn percentile_interval(draws: &[f64]) -> (f64, f64) {
    let mut sorted = draws.to_vec();
    sorted.sort_by(f64::total_cmp);
    (quantile(&sorted, 0.025), quantile(&sorted, 0.975))
}
