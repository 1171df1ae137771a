//! `rgoal compare`: the settings of one axis of a sweep compared as rliable recommends (Agarwal et al.,
//! NeurIPS 2021), from each run's metric in `metrics.csv`. Per value of the axis: the number of runs,
//! the mean, the interquartile mean with a 95% stratified-bootstrap interval, and the probability of
//! improvement over a baseline value with its interval. The strata are the combinations of the sweep's
//! other axes (maps included): a resample draws runs within each, so that every setting keeps its mix.
//! Measured coverage of these intervals: the README's statistics section (they hold from 10 seeds).

use std::path::Path;

use serde::Serialize;

use super::StudyError;
use super::inputs::read_metrics;
pub use super::metric::Metric;
use crate::base::ConfigError;
use crate::base::rng::run_rng;
use crate::export::ParamColumns;
use crate::export::sweep::MetricsRow;
use crate::plot::{CurveFigure, Series};
use crate::stats::{iqm, mean, probability_of_improvement, stratified_bootstrap};
use crate::world::source::GENERATED_COLUMNS;

/// How to compare.
#[derive(Clone, Debug)]
pub struct CompareOptions {
    pub by: String,
    pub metric: Metric,
    /// The value the others are compared with (by default the first in the sweep's order).
    pub baseline: Option<String>,
    pub resamples: usize,
}

/// One value of the axis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Compared {
    pub value: String,
    pub n: usize,
    pub mean: f64,
    pub iqm: f64,
    pub iqm_low: f64,
    pub iqm_high: f64,
    /// P(a run of this value beats a run of the baseline), averaged over the strata both have.
    pub p_improvement: f64,
    pub p_low: f64,
    pub p_high: f64,
    /// The scores of the value's runs, by stratum (for its performance profile).
    #[serde(skip)]
    pub strata: Vec<Stratum>,
}

/// The comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    pub by: String,
    pub metric: Metric,
    pub baseline: String,
    /// The other axes, whose combinations are the strata.
    pub strata_axes: Vec<String>,
    pub values: Vec<Compared>,
}

/// One stratum of a value: the other axes' values, and its runs' scores.
pub type Stratum = (Vec<String>, Vec<f64>);

/// Compares the values of `opts.by` in the sweep directory `dir`.
pub fn compare(dir: &Path, opts: &CompareOptions) -> Result<Comparison, StudyError> {
    let rows = read_metrics(dir)?;
    let keys = rows.first().map_or_else(
        || ParamColumns::header(crate::export::MapColumns::Name),
        |r| r.params.keys(),
    );
    if !keys.contains(&opts.by.as_str()) {
        return Err(ConfigError::new(
            "--by",
            format!("unknown key {:?}; the keys are {}", opts.by, keys.join(", ")),
        )
        .into());
    }
    let axes = ParamColumns::varying(rows.iter().map(|r| &r.params));
    if !axes.contains(&opts.by.as_str()) {
        return Err(ConfigError::new(
            "--by",
            format!("{} takes one value in this sweep: nothing to compare", opts.by),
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
    // value -> stratum -> scores, in the sweep's order.
    let mut groups: Vec<(String, Vec<Stratum>)> = Vec::new();
    if opts.metric == Metric::StepsToHalf {
        return Err(ConfigError::new(
            "--metric",
            "steps_to_half is lower-is-better and missing for runs that never reach half the best score; \
             compare final, auc or normalized_final (or draw it: rgoal plot DIR --kind final --metric steps_to_half)",
        )
        .into());
    }
    for r in &rows {
        let Some(score) = opts.metric.of(r) else {
            return Err(ConfigError::new(
                "--metric",
                "normalized_final needs each map's best possible score, which this sweep's metrics lack",
            )
            .into());
        };
        let value = r.params.get(&opts.by).unwrap_or("").to_string();
        let g = match groups.iter().position(|(v, _)| *v == value) {
            Some(i) => &mut groups[i].1,
            None => {
                groups.push((value, Vec::new()));
                &mut groups.last_mut().expect("pushed").1
            }
        };
        let s = stratum_of(r);
        match g.iter_mut().find(|(k, _)| *k == s) {
            Some((_, scores)) => scores.push(score),
            None => g.push((s, vec![score])),
        }
    }
    let baseline = opts.baseline.clone().unwrap_or_else(|| groups[0].0.clone());
    let base = groups
        .iter()
        .find(|(v, _)| *v == baseline)
        .map(|(_, g)| g.clone())
        .ok_or_else(|| {
            let values: Vec<&str> = groups.iter().map(|(v, _)| v.as_str()).collect();
            ConfigError::new(
                "--baseline",
                format!(
                    "{} has no value {baseline:?}; its values are {}",
                    opts.by,
                    values.join(", ")
                ),
            )
        })?;
    let values = groups
        .iter()
        .enumerate()
        .map(|(i, (value, strata))| {
            let pooled: Vec<f64> = strata.iter().flat_map(|(_, s)| s.iter().copied()).collect();
            let slices: Vec<&[f64]> = strata.iter().map(|(_, s)| s.as_slice()).collect();
            let mut rng = run_rng(0xC0_4BA2E, i as u64, 0);
            let (iqm_low, iqm_high) = stratified_bootstrap(
                &slices,
                |s| iqm(&s.iter().flatten().copied().collect::<Vec<_>>()),
                opts.resamples,
                &mut rng,
            );
            // The strata both this value and the baseline have: X's and Y's runs in each, side by side.
            let paired: Vec<(&[f64], &[f64])> = strata
                .iter()
                .filter_map(|(k, x)| {
                    base.iter()
                        .find(|(b, _)| b == k)
                        .map(|(_, y)| (x.as_slice(), y.as_slice()))
                })
                .collect();
            let p_of = |pairs: &[(Vec<f64>, Vec<f64>)]| {
                pairs.iter().map(|(x, y)| probability_of_improvement(x, y)).sum::<f64>() / pairs.len() as f64
            };
            let whole: Vec<(Vec<f64>, Vec<f64>)> = paired.iter().map(|(x, y)| (x.to_vec(), y.to_vec())).collect();
            let flat: Vec<&[f64]> = paired.iter().flat_map(|(x, y)| [*x, *y]).collect();
            let (p_low, p_high) = stratified_bootstrap(
                &flat,
                |s| p_of(&s.chunks(2).map(|c| (c[0].clone(), c[1].clone())).collect::<Vec<_>>()),
                opts.resamples,
                &mut rng,
            );
            Compared {
                value: value.clone(),
                n: pooled.len(),
                mean: mean(&pooled),
                iqm: iqm(&pooled),
                iqm_low,
                iqm_high,
                p_improvement: p_of(&whole),
                p_low,
                p_high,
                strata: strata.clone(),
            }
        })
        .collect();
    Ok(Comparison {
        by: opts.by.clone(),
        metric: opts.metric,
        baseline,
        strata_axes,
        values,
    })
}

/// The number of thresholds at which a performance profile is evaluated.
const PROFILE_POINTS: usize = 101;

impl Comparison {
    /// The performance profile of each value (rliable's run-score distribution): the fraction of its
    /// runs whose score exceeds a threshold tau, for tau from 0 to the largest score, with a 95%
    /// stratified-bootstrap band. Each threshold is evaluated on the same resamples (one seed per
    /// value), so a band is as monotone as its curve.
    pub fn profile_figure(&self, resamples: usize) -> CurveFigure {
        let top = self
            .values
            .iter()
            .flat_map(|v| v.strata.iter().flat_map(|(_, s)| s.iter().copied()))
            .fold(0.0f64, f64::max);
        let taus: Vec<f64> = (0..PROFILE_POINTS)
            .map(|k| top * k as f64 / (PROFILE_POINTS - 1) as f64)
            .collect();
        let above = |scores: &[f64], tau: f64| scores.iter().filter(|&&x| x > tau).count() as f64 / scores.len() as f64;
        let series = self
            .values
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let slices: Vec<&[f64]> = v.strata.iter().map(|(_, s)| s.as_slice()).collect();
                let pooled: Vec<f64> = slices.iter().flat_map(|s| s.iter().copied()).collect();
                let points = taus
                    .iter()
                    .map(|&tau| {
                        let mut rng = run_rng(0x9E4F_0F11E, i as u64, 0);
                        let (lo, hi) = stratified_bootstrap(
                            &slices,
                            |s| above(&s.iter().flatten().copied().collect::<Vec<_>>(), tau),
                            resamples,
                            &mut rng,
                        );
                        (tau, above(&pooled, tau), lo, hi)
                    })
                    .collect();
                Series {
                    label: format!("{} = {} ({} runs)", self.by, v.value, v.n),
                    points,
                    colour: None,
                }
            })
            .collect();
        let mut fig = CurveFigure::new(
            format!("Performance profiles of {} by {}", self.metric.column(), self.by),
            series,
        );
        fig.x_is_steps = false;
        fig.markers = false;
        fig.x_label = format!("threshold tau on {}", self.metric.column());
        fig.y_label = "fraction of runs with a score > tau (95% stratified bootstrap)".into();
        fig.legend_lower_right = false;
        fig
    }

    /// A table for a person at a terminal.
    pub fn to_human(&self) -> String {
        let strata = if self.strata_axes.is_empty() {
            "none".to_string()
        } else {
            self.strata_axes.join(", ")
        };
        let mut s = format!(
            "{} by {} (strata: {strata}; 95% stratified-bootstrap intervals)\n",
            self.metric.column(),
            self.by
        );
        s.push_str(&format!(
            "{:>12} {:>5} {:>10} {:>10} {:>23} {:>9} {:>17}\n",
            self.by,
            "n",
            "mean",
            "IQM",
            "IQM interval",
            format!("P(>{})", self.baseline),
            "P interval"
        ));
        for v in &self.values {
            s.push_str(&format!(
                "{:>12} {:>5} {:>10.5} {:>10.5} [{:>9.5}, {:>9.5}] {:>9.3} [{:>6.3}, {:>6.3}]\n",
                v.value, v.n, v.mean, v.iqm, v.iqm_low, v.iqm_high, v.p_improvement, v.p_low, v.p_high
            ));
        }
        s
    }
}
