//! `rgoal agree OLD NEW`: whether two runs of the same sweep tell the same story. A change that alters
//! results at the bit level on purpose (a new arithmetic, a new compiler) changes every trajectory
//! after its first differing draw, so the files differ; the question is whether the curves moved
//! beyond what the seeds' noise allows.
//!
//! Runs are paired by their settings and seed (so a grown sweep, whose runs are renumbered, is paired
//! with the sweep it grew from; runs without a counterpart are counted and left out). Per
//! grid point and per metric (`final`, `auc` of `metrics.csv`): the mean in each, and the 95%
//! t-interval of the paired differences new - old. Per grid point also the share of its curve's
//! windows (`summary.csv`) whose two 95% intervals overlap, which for two estimates of the same mean
//! fails in about 0.6% of windows. The verdict, per metric: if the change moved nothing, each grid
//! point's interval excludes 0 with probability 5%, so the count that do is Binomial(points, 0.05);
//! the sweeps disagree when that count is improbable (P < 1%).

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use rand_xoshiro::Xoshiro256PlusPlus;
use serde::Serialize;

use super::StudyError;
use super::metric::Metric;
use crate::base::ConfigError;
use crate::base::rng::seeded_stream;
use crate::export::ParamColumns;
use crate::export::sweep::{MetricsRow, SUMMARY_FILE, SummaryRow};
use crate::stats::dist::binomial_upper_tail;
use crate::stats::{MeanInterval, mean};
use crate::sweep::dir::manifest::Manifest;
use crate::sweep::{read_metrics, read_summary};

/// A window's 95% interval (low, high).
type Interval = (f64, f64);

/// The metrics compared run by run.
pub(crate) const AGREE_METRICS: [Metric; 2] = [Metric::Final, Metric::Auc];

/// Below this probability of the count of differing grid points (under "nothing moved"), the sweeps
/// disagree.
pub(crate) const DISAGREE_BELOW: f64 = 0.01;

/// The comparison of two sweep directories.
#[non_exhaustive]
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Agreement {
    /// The keys that take more than one value: they name the grid points.
    pub axes: Vec<String>,
    /// Runs of each with no run of the same settings and seed in the other (a grown sweep's new runs,
    /// say): they are not compared.
    pub unpaired_old: usize,
    /// Runs of new with no run of the same settings and seed in old.
    pub unpaired_new: usize,
    /// Per grid point, in the sweep's order.
    pub points: Vec<PointAgreement>,
    /// Per metric of `AGREE_METRICS`, in that order.
    pub verdicts: Vec<Verdict>,
    /// Whether no metric differs beyond chance.
    pub agree: bool,
}

/// One grid point.
#[non_exhaustive]
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PointAgreement {
    /// `key=value` of each axis (or "the one grid point").
    pub point: String,
    /// Runs finished in both.
    pub runs: usize,
    /// Per metric of `AGREE_METRICS`, in that order.
    pub metrics: Vec<Paired>,
    /// Windows of the curve in both, and those whose two 95% intervals overlap.
    pub windows: usize,
    /// Windows whose two 95% intervals overlap.
    pub overlapping: usize,
}

/// A metric at one grid point: its means, and the paired differences' mean with their 95% t-interval
/// (none below 2 runs).
#[non_exhaustive]
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Paired {
    /// The metric.
    pub metric: Metric,
    /// Its mean in old.
    pub old: f64,
    /// Its mean in new.
    pub new: f64,
    /// The mean of the paired differences, new - old.
    pub difference: f64,
    /// The low end of the difference's 95% t-interval.
    pub low: Option<f64>,
    /// The high end of the difference's 95% t-interval.
    pub high: Option<f64>,
}

impl Paired {
    /// Whether the interval of the difference leaves 0 out.
    pub fn excludes_zero(&self) -> bool {
        matches!((self.low, self.high), (Some(l), Some(h)) if l > 0.0 || h < 0.0)
    }
}

/// The verdict for one metric over all grid points.
#[non_exhaustive]
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Verdict {
    /// The metric.
    pub metric: Metric,
    /// Grid points with an interval (2 runs or more).
    pub tested: usize,
    /// Of those, the ones whose interval leaves 0 out.
    pub differing: usize,
    /// How many would by chance alone: 5% of `tested`.
    pub expected: f64,
    /// P(at least `differing` of `tested`) if nothing moved.
    pub p_value: f64,
}

/// Compares the sweep directories `old` and `new` (the same config, run twice).
pub fn agree(old: &Path, new: &Path) -> Result<Agreement, StudyError> {
    // A directory without summary.csv (a kept record of the metrics alone) has no curves to compare.
    let read_summary = |dir: &Path| -> Result<Vec<SummaryRow>, StudyError> {
        if !dir.join(SUMMARY_FILE).exists() {
            return Ok(Vec::new());
        }
        let spec = Manifest::read(dir)?.map(|m| m.spec(dir)).transpose()?;
        Ok(read_summary(dir, spec.as_ref())?)
    };
    let (old_runs, new_runs) = (read_metrics(old)?, read_metrics(new)?);
    let (old_curves, new_curves) = (read_summary(old)?, read_summary(new)?);

    // Pair the runs by their settings and seed, not their ids: a grown sweep renumbers its old runs,
    // and a run's random stream is a function of its settings and seed alone.
    let pairs = pair_runs(&old_runs, &new_runs);
    let (unpaired_old, unpaired_new) = (old_runs.len() - pairs.len(), new_runs.len() - pairs.len());
    if pairs.is_empty() {
        return Err(ConfigError::new(
            new.display().to_string(),
            format!("no run of it is also in {}: nothing to compare", old.display()),
        )
        .into());
    }

    let axes: Vec<String> = ParamColumns::varying(pairs.iter().map(|(o, _)| &o.params))
        .into_iter()
        .map(str::to_string)
        .collect();
    let label = |p: &ParamColumns| -> String {
        if axes.is_empty() {
            "the one grid point".to_string()
        } else {
            axes.iter()
                .map(|a| format!("{a}={}", p.get(a).unwrap_or("")))
                .collect::<Vec<_>>()
                .join(", ")
        }
    };
    // Grid points in the sweep's order (run ids run grid point by grid point).
    let mut groups: Vec<(ParamColumns, Vec<(&MetricsRow, &MetricsRow)>)> = Vec::new();
    for &(o, n) in &pairs {
        match groups.last_mut() {
            Some((p, g)) if *p == o.params => g.push((o, n)),
            _ => groups.push((o.params.clone(), vec![(o, n)])),
        }
    }
    let curve = |rows: &[SummaryRow]| -> BTreeMap<(String, u64), Interval> {
        rows.iter()
            .map(|r| ((r.params.0.join(","), r.step), (r.ci_low, r.ci_high)))
            .collect()
    };
    let (old_curve, new_curve) = (curve(&old_curves), curve(&new_curves));
    let mut rng = seeded_stream(0, 0, 0);
    let points: Vec<PointAgreement> = groups
        .iter()
        .map(|(params, runs)| {
            let metrics = AGREE_METRICS.iter().map(|&m| Paired::of(m, runs, &mut rng)).collect();
            let key = params.0.join(",");
            let windows: Vec<[Interval; 2]> = old_curve
                .range((key.clone(), 0)..=(key, u64::MAX))
                .filter_map(|(k, o)| Some([*o, *new_curve.get(k)?]))
                .collect();
            PointAgreement {
                point: label(params),
                runs: runs.len(),
                metrics,
                windows: windows.len(),
                overlapping: windows.iter().filter(|[o, n]| o.0 <= n.1 && n.0 <= o.1).count(),
            }
        })
        .collect();
    let verdicts: Vec<Verdict> = AGREE_METRICS
        .iter()
        .enumerate()
        .map(|(i, &metric)| Verdict::of(metric, i, &points))
        .collect();
    let agree = verdicts.iter().all(|v| v.p_value >= DISAGREE_BELOW);
    Ok(Agreement {
        axes,
        unpaired_old,
        unpaired_new,
        points,
        verdicts,
        agree,
    })
}

/// The runs of `new` paired with those of `old` by their settings and seed, not their ids: a grown sweep
/// renumbers its old runs, and a run's random stream is a function of its settings and seed alone.
fn pair_runs<'a>(old_runs: &'a [MetricsRow], new_runs: &'a [MetricsRow]) -> Vec<(&'a MetricsRow, &'a MetricsRow)> {
    let by_run: HashMap<(&ParamColumns, u64), &MetricsRow> =
        old_runs.iter().map(|r| ((&r.params, r.seed), r)).collect();
    new_runs
        .iter()
        .filter_map(|n| by_run.get(&(&n.params, n.seed)).map(|o| (*o, n)))
        .collect()
}

impl Paired {
    /// `metric` over a grid point's paired runs (old, new).
    fn of(metric: Metric, runs: &[(&MetricsRow, &MetricsRow)], rng: &mut Xoshiro256PlusPlus) -> Paired {
        let m = metric;
        let o: Vec<f64> = runs.iter().filter_map(|(o, _)| m.of(o)).collect();
        let n: Vec<f64> = runs.iter().filter_map(|(_, n)| m.of(n)).collect();
        let d: Vec<f64> = runs.iter().filter_map(|(o, n)| Some(m.of(n)? - m.of(o)?)).collect();
        let (low, high) = if d.len() >= 2 {
            let (l, h) = MeanInterval::StudentT.interval(&d, 0, rng);
            (Some(l), Some(h))
        } else {
            (None, None)
        };
        Paired {
            metric: m,
            old: mean(&o),
            new: mean(&n),
            difference: mean(&d),
            low,
            high,
        }
    }
}

impl Verdict {
    /// The verdict for `metric`, the `i`th of [`AGREE_METRICS`], over the grid points.
    fn of(metric: Metric, i: usize, points: &[PointAgreement]) -> Verdict {
        let tested = points.iter().filter(|p| p.metrics[i].low.is_some()).count();
        let differing = points.iter().filter(|p| p.metrics[i].excludes_zero()).count();
        Verdict {
            metric,
            tested,
            differing,
            expected: 0.05 * tested as f64,
            p_value: binomial_upper_tail(tested as u64, differing as u64, 0.05),
        }
    }
}

impl Agreement {
    /// The comparison as a table for people, with the verdict last.
    pub fn text(&self, old: &Path, new: &Path) -> String {
        let mut out = format!("agree: {} (old) against {} (new)\n", old.display(), new.display());
        let paired: usize = self.points.iter().map(|p| p.runs).sum();
        out += &format!(
            "runs paired by settings and seed: {paired}; without a counterpart: {} in old, {} in new\n",
            self.unpaired_old, self.unpaired_new
        );
        let width = self.points.iter().map(|p| p.point.len()).max().unwrap_or(0).max(10);
        out += &format!("{:width$}  runs", "grid point");
        for m in AGREE_METRICS {
            out += &format!(
                "  {:>8} old  {:>8} new  new - old [95% paired]      ",
                m.column(),
                m.column()
            );
        }
        out += "  windows overlapping\n";
        for p in &self.points {
            out += &format!("{:width$}  {:>4}", p.point, p.runs);
            for m in &p.metrics {
                let interval = match (m.low, m.high) {
                    (Some(l), Some(h)) => format!("[{l:+.5}, {h:+.5}]"),
                    _ => "(one run: no interval)".to_string(),
                };
                let flag = if m.excludes_zero() { " *" } else { "  " };
                out += &format!(
                    "  {:>12.6}  {:>12.6}  {:+.6} {interval:<24}{flag}",
                    m.old, m.new, m.difference
                );
            }
            if p.windows == 0 {
                out += "  (no summary.csv)\n";
            } else {
                out += &format!("  {}/{}\n", p.overlapping, p.windows);
            }
        }
        for v in &self.verdicts {
            out += &format!(
                "{}: {} of {} grid point(s) differ at 95% (*), {:.2} expected by chance alone; P = {:.3}\n",
                v.metric.column(),
                v.differing,
                v.tested,
                v.expected,
                v.p_value
            );
        }
        out += if self.agree {
            "the sweeps agree: no metric differs more often than chance allows\n"
        } else {
            "the sweeps DISAGREE: a metric differs at more grid points than chance allows (P < 0.01)\n"
        };
        out
    }
}
