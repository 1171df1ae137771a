//! Interactions: does the effect of one axis depend on another? `compare --by B --contrast K` gives, in
//! each stratum of `--within`, the effect of each value of B against its baseline at each value of K, and
//! how that effect differs from its value at K's first value: the difference of the differences, and
//! the ratio of the ratios, each with its 95% interval, resampled as the effects are.
//!
//! - Maps fixed: each effect's bootstrap draws come from its own stream, and the two effects rest on
//!   disjoint runs (different values of K), so the i-th draws of both are a draw of the pair: the
//!   contrast's interval is the percentiles of the draws' contrasts.
//! - Maps as replicates, K not a map column: both effects are on the same layouts, so the contrast is
//!   taken per layout (its difference of differences; for the ratio, the difference of its log ratios),
//!   with Student's t on the layouts.
//! - Maps as replicates, K a map column (map sizes): the effects are on layouts of their own, so the
//!   contrast of the two is Welch's.
//!
//! Every contrast's estimate is the difference (or ratio) of the two effects that `compare --filter
//! K=VALUE` gives (to rounding: the runs are summed in another order).

use std::path::PathBuf;

use serde::Serialize;

use super::StudyError;
use super::compare::number;
use super::compare::{CompareOptions, Compared, Comparison, Estimate, compare_rows};
use super::compare_stats::{EffectBasis, Layout, percentile_interval};
use super::select::{distinct, numeric_order};
use super::select::{filtered_rows, read_joined, strata_of, stratum_text};
use crate::base::ConfigError;
use crate::export::ParamColumns;
use crate::export::sweep::MetricsRow;
use crate::stats::layouts::{Stratified, layout_difference};

/// One contrast: how the effect of a value (against the baseline) at one level of the contrast key
/// differs from the effect at the key's first level, in one stratum.
#[non_exhaustive]
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Contrast {
    /// The stratum: each `within` key and its value.
    pub within: Vec<(String, String)>,
    /// The axis whose effect is contrasted.
    pub by: String,
    /// Its value, and the baseline it is compared with.
    pub value: String,
    /// The baseline value of `by`.
    pub baseline: String,
    /// The contrast key, the level compared and the level it is compared with (its first value).
    pub key: String,
    /// The level of the contrast key whose effect is compared.
    pub level: String,
    /// The level it is compared with.
    pub level_baseline: String,
    /// The effect (difference of means) at `level` and at `level_baseline`.
    pub differences: (Estimate, Estimate),
    /// The effect (ratio of means) at `level` and at `level_baseline`.
    pub ratios: (Estimate, Estimate),
    /// The difference at `level` minus the difference at `level_baseline`, with its interval.
    pub difference_of_differences: Estimate,
    /// The ratio at `level` over the ratio at `level_baseline`, with its interval.
    pub ratio_of_ratios: Estimate,
    /// The metric compared.
    pub metric: String,
    /// The value's runs, at both levels.
    pub n_runs: usize,
    /// The baseline's runs, at both levels.
    pub n_baseline: usize,
    /// The maps the value's runs are on, at the level.
    pub n_maps: usize,
    /// The value's distinct seeds, at the level.
    pub n_seeds: usize,
    /// How the intervals were computed.
    pub method: String,
}

/// Every contrast of `opts.by`'s effect between the values of `key` among the runs of `dirs` that pass
/// `opts.filters`, in each stratum of `opts.within` (which may not hold `key` or `opts.by`).
pub fn contrasts(dirs: &[PathBuf], opts: &CompareOptions, key: &str) -> Result<Vec<Contrast>, StudyError> {
    if key == opts.by || opts.within.iter().any(|w| w == key) {
        return Err(ConfigError::option(
            "contrast",
            format!("{key} is the key compared (by) or a stratum (within): contrast another key"),
        )
        .into());
    }
    let rows = read_joined(dirs, opts.metric)?;
    let rows = filtered_rows(&rows, &opts.by, &opts.within, &opts.filters, &[key])?;
    let mut out = Vec::new();
    for (within, these) in strata_of(&rows, &opts.within) {
        let levels = numeric_order(distinct(these.iter().filter_map(|r| r.params.get(key))));
        if levels.len() < 2 {
            return Err(ConfigError::option(
                "contrast",
                format!(
                    "{key} takes one value{}: there is nothing to contrast",
                    stratum_words(&within)
                ),
            )
            .into());
        }
        let at = |level: &str| -> Result<Comparison, StudyError> {
            let rows: Vec<&MetricsRow> = these
                .iter()
                .copied()
                .filter(|r| r.params.get(key) == Some(level))
                .collect();
            compare_rows(&rows, opts).map_err(|e| match e {
                StudyError::Config(c) => ConfigError::new(
                    c.key,
                    format!("{key} = {level}{}: {}", stratum_words(&within), c.message),
                )
                .into(),
                other => other,
            })
        };
        let first = at(&levels[0])?;
        for level in &levels[1..] {
            let other = at(level)?;
            for v in other.values.iter().filter(|v| !v.is_baseline) {
                let Some(b) = first.values.iter().find(|x| x.value == v.value) else {
                    continue;
                };
                let bases = |c: &Comparison| c.values.iter().find(|x| x.is_baseline).map_or(0, |x| x.n);
                let mut c = contrast_of(&within, opts, key, (level, v), (&levels[0], b), &first)?;
                (c.n_runs, c.n_baseline) = (v.n + b.n, bases(&other) + bases(&first));
                out.push(c);
            }
        }
    }
    Ok(out)
}

/// Contrasts for a person at a terminal: a line per contrast, its numbers rounded as compare's
/// table rounds them (a step count whole, a score to 5 decimals).
pub fn to_human(found: &[Contrast]) -> String {
    let mut s = String::new();
    let mut last_header = String::new();
    for c in found {
        let stratum = c
            .within
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect::<Vec<_>>()
            .join(", ");
        let header = format!(
            "{} of {} = V against {} = {}, at {} = L against {} = {}{}{}\n  ({})\n",
            c.metric,
            c.by,
            c.by,
            c.baseline,
            c.key,
            c.key,
            c.level_baseline,
            if stratum.is_empty() { "" } else { "; within " },
            stratum,
            c.method
        );
        if header != last_header {
            s.push_str(&header);
            s.push_str(&format!(
                "{:>10} {:>10} {:>36} {:>36} {:>36}\n",
                "V", "L", "difference at L", "difference of differences", "ratio of ratios"
            ));
            last_header = header;
        }
        let e = |e: &Estimate| format!("{} [{}, {}]", number(e.estimate), number(e.low), number(e.high));
        s.push_str(&format!(
            "{:>10} {:>10} {:>36} {:>36} {:>36}\n",
            c.value,
            c.level,
            e(&c.differences.0),
            e(&c.difference_of_differences),
            e(&c.ratio_of_ratios)
        ));
    }
    s
}

/// ", within A = a, B = b" for a stratum's messages (nothing for none).
fn stratum_words(within: &[(String, String)]) -> String {
    match within {
        [] => String::new(),
        w => format!(" within {}", stratum_text(w)),
    }
}

/// The contrast of `v` (the effect at `level`) with `b` (the same value's effect at `level_baseline`).
fn contrast_of(
    within: &[(String, String)],
    opts: &CompareOptions,
    key: &str,
    (level, v): (&str, &Compared),
    (level_baseline, b): (&str, &Compared),
    first: &Comparison,
) -> Result<Contrast, StudyError> {
    let (Some(dv), Some(db), Some(rv), Some(rb)) = (v.difference, b.difference, v.ratio, b.ratio) else {
        return Err(ConfigError::option(
            "contrast",
            format!(
                "{} = {} has no stratum in common with its baseline at {key} = {level} or {level_baseline}",
                opts.by, v.value
            ),
        )
        .into());
    };
    let (dd, rr, method) = match (&v.basis, &b.basis) {
        (Some(EffectBasis::Draws(d1, r1)), Some(EffectBasis::Draws(d0, r0))) => {
            let dds: Vec<f64> = d1.iter().zip(d0).map(|(a, b)| a - b).collect();
            let rrs: Vec<f64> = r1.iter().zip(r0).map(|(a, b)| a / b).collect();
            (
                percentile_interval(&dds),
                percentile_interval(&rrs),
                "95% bootstrap intervals: each effect's draws from its own stream, on disjoint runs".to_string(),
            )
        }
        (
            Some(EffectBasis::Layouts {
                paired: true,
                value: x1,
                baseline: y1,
            }),
            Some(EffectBasis::Layouts {
                paired: true,
                value: x0,
                baseline: y0,
            }),
        ) => layout_contrast(
            Sides {
                value: x1,
                baseline: y1,
            },
            Sides {
                value: x0,
                baseline: y0,
            },
            (rv.estimate, rb.estimate),
            ParamColumns::is_map_key(key),
        )?,
        _ => {
            return Err(ConfigError::option(
                "contrast",
                format!(
                    "{} compares map settings, each on layouts of its own, and a contrast of such effects over \
                     layouts is not implemented: give maps = fixed",
                    opts.by
                ),
            )
            .into());
        }
    };
    Ok(Contrast {
        within: within.to_vec(),
        by: opts.by.clone(),
        value: v.value.clone(),
        baseline: first.baseline.clone(),
        key: key.to_string(),
        level: level.to_string(),
        level_baseline: level_baseline.to_string(),
        differences: (dv, db),
        ratios: (rv, rb),
        difference_of_differences: Estimate {
            estimate: dv.estimate - db.estimate,
            low: dd.0,
            high: dd.1,
        },
        ratio_of_ratios: Estimate {
            estimate: rv.estimate / rb.estimate,
            low: rr.0,
            high: rr.1,
        },
        metric: opts.metric.to_string(),
        n_runs: v.n + b.n,
        n_baseline: 0,
        n_maps: v.maps,
        n_seeds: v.seeds,
        method,
    })
}

/// Per layout of `side`, `value` of it (where it gives one), grouped by generator setting in order.
fn by_class(side: &[(Layout, f64)], value: impl Fn(&Layout) -> Option<f64>) -> Vec<Vec<f64>> {
    let mut classes: Vec<(&Vec<String>, Vec<f64>)> = Vec::new();
    for (l, _) in side {
        let Some(v) = value(l) else { continue };
        match classes.iter_mut().find(|(c, _)| **c == l.0) {
            Some(e) => e.1.push(v),
            None => classes.push((&l.0, vec![v])),
        }
    }
    classes.into_iter().map(|(_, v)| v).collect()
}

/// One effect over layouts: each layout's mean of the value and of the baseline.
struct Sides<'a> {
    value: &'a [(Layout, f64)],
    baseline: &'a [(Layout, f64)],
}

impl Sides<'_> {
    fn get(side: &[(Layout, f64)], l: &Layout) -> Option<f64> {
        side.iter().find(|(k, _)| k == l).map(|(_, v)| *v)
    }

    /// The layout's difference of the value's mean from the baseline's.
    fn difference(&self, l: &Layout) -> Option<f64> {
        Some(Self::get(self.value, l)? - Self::get(self.baseline, l)?)
    }

    /// The layout's log ratio of the value's mean to the baseline's (none where either is not positive).
    fn log_ratio(&self, l: &Layout) -> Option<f64> {
        let (a, b) = (Self::get(self.value, l)?, Self::get(self.baseline, l)?);
        (a > 0.0 && b > 0.0).then(|| (a / b).ln())
    }
}

/// A contrast's intervals: of the difference of differences, of the ratio of ratios, and their method.
type ContrastIntervals = ((f64, f64), (f64, f64), String);

/// The contrast over layouts of two paired effects, at the level (`one`) and at the first level
/// (`zero`), and the two ratios. On the same layouts (`separate` false) the contrast is taken per layout;
/// on layouts of their own (`separate`: the key is a map column), Welch's. The ratio of ratios is the
/// exponential of the contrast of the layouts' log ratios, as each ratio over layouts is the geometric
/// mean of its layouts' ratios.
fn layout_contrast(
    one: Sides,
    zero: Sides,
    (r1, r0): (f64, f64),
    separate: bool,
) -> Result<ContrastIntervals, StudyError> {
    let t = |s: Stratified| crate::stats::dist::student_t_quantile(0.975, s.df);
    let rr = r1 / r0;
    if separate {
        let (_, dd) = layout_difference(
            &by_class(one.value, |l| one.difference(l)),
            &by_class(zero.value, |l| zero.difference(l)),
            false,
        );
        let (l, _) = layout_difference(
            &by_class(one.value, |l| one.log_ratio(l)),
            &by_class(zero.value, |l| zero.log_ratio(l)),
            false,
        );
        let half = t(l) * l.variance.sqrt();
        return Ok((
            dd,
            (rr * (-half).exp(), rr * half.exp()),
            "maps as replicates, each level of the key on layouts of its own: Welch's t on the two effects' layouts \
             (the ratio of ratios on the layouts' log ratios)"
                .to_string(),
        ));
    }
    // The same layouts at both levels: the contrast of each layout.
    let d = Stratified::of(&by_class(one.value, |l| Some(one.difference(l)? - zero.difference(l)?)));
    let l = Stratified::of(&by_class(one.value, |l| Some(one.log_ratio(l)? - zero.log_ratio(l)?)));
    if d.layouts < crate::stats::layouts::MIN_LAYOUTS {
        return Err(ConfigError::option(
            "maps",
            crate::stats::layouts::too_few_layouts(&format!("the {} layouts at both levels", d.layouts)),
        )
        .into());
    }
    let half = t(l) * l.variance.sqrt();
    Ok((
        d.interval(),
        (rr * (-half).exp(), rr * half.exp()),
        format!(
            "maps as replicates, {} layouts at both levels: Student's t on each layout's difference of differences \
             (the ratio of ratios on the layouts' log ratios)",
            d.layouts
        ),
    ))
}
