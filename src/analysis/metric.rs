//! The per-run metrics that figures and comparisons are made of: the columns of `metrics.csv`, and the
//! mean score over a span of the main phase (`mean:A-B`), computed from `runs.csv`.

use serde::Serialize;

use crate::base::ConfigError;
use crate::run::RunId;
use std::collections::HashMap;
use std::path::Path;

use super::StudyError;
use crate::export::sweep::{METRICS_FILE, MetricsRow};
use crate::sweep::{fold_runs, read_metrics};

/// A per-run metric.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub enum Metric {
    /// Episodes per step over the last 10% of the main phase.
    #[default]
    Final,
    /// Episodes per step over the whole main phase.
    Auc,
    /// The first step at which a window reaches half the map's best possible score, counted from the
    /// run's start, pre-training included (lower is better; a run that never does has none).
    StepsToHalf,
    /// [`Metric::StepsToHalf`] on the main phase's clock: real steps after pre-training ended.
    StepsToHalfMain,
    /// `final` over the map's best possible score (comparable across maps).
    NormalizedFinal,
    /// The learned policy's greedy score at the run's end: episodes per step with no exploration and no
    /// learning (the sweep's `greedy` key asks for it).
    Greedy,
    /// The greedy score when the main phase began, after pre-training.
    GreedyMain,
    /// Episodes per step over main-phase steps [from, to), counted from the main phase's start: whole
    /// windows of `runs.csv`.
    Mean {
        /// The first main-phase step of the span.
        from: u64,
        /// The main-phase step the span ends before.
        to: u64,
    },
}

/// The names `--metric` takes, for its help and its errors.
pub(crate) const METRIC_NAMES: &str =
    "final, auc, steps_to_half, steps_to_half_main, normalized_final, greedy, greedy_main or mean:A-B";

impl std::str::FromStr for Metric {
    type Err = String;

    /// `final`, `auc`, `steps_to_half`, `steps_to_half_main`, `normalized_final`, or `mean:A-B` with A
    /// and B real steps of the main phase (`mean:0-500000`, `mean:0-500k`, `mean:2.5M-3M`).
    fn from_str(text: &str) -> Result<Metric, String> {
        Ok(match text {
            "final" => Metric::Final,
            "auc" => Metric::Auc,
            "steps_to_half" => Metric::StepsToHalf,
            "steps_to_half_main" => Metric::StepsToHalfMain,
            "normalized_final" => Metric::NormalizedFinal,
            "greedy" => Metric::Greedy,
            "greedy_main" => Metric::GreedyMain,
            _ => {
                let span = text
                    .strip_prefix("mean:")
                    .ok_or_else(|| format!("{text:?} is not a metric; the metrics are {METRIC_NAMES}"))?;
                let (a, b) = span
                    .split_once('-')
                    .ok_or_else(|| format!("{text:?}: give the span as mean:A-B, e.g. mean:0-500000"))?;
                let (from, to) = (steps(a)?, steps(b)?);
                if from >= to {
                    return Err(format!("{text:?}: the span's start {from} is not before its end {to}"));
                }
                Metric::Mean { from, to }
            }
        })
    }
}

/// A step count as written: digits with `_` allowed, or a number with the suffix k or M (`500k`, `2.5M`).
fn steps(text: &str) -> Result<u64, String> {
    let t = text.trim().replace('_', "");
    let (number, scale) = match t.strip_suffix(['k', 'K']) {
        Some(n) => (n, 1e3),
        None => match t.strip_suffix('M') {
            Some(n) => (n, 1e6),
            None => (t.as_str(), 1.0),
        },
    };
    let v: f64 = number
        .parse()
        .map_err(|_| format!("{text:?} is not a step count (write 500000, 500k or 0.5M)"))?;
    let v = v * scale;
    if !(0.0..=1e15).contains(&v) || v.fract() != 0.0 {
        return Err(format!("{text:?} is not a whole, non-negative step count"));
    }
    Ok(v as u64)
}

impl std::fmt::Display for Metric {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Metric::Mean { from, to } => write!(f, "mean:{from}-{to}"),
            m => f.write_str(m.column()),
        }
    }
}

impl Serialize for Metric {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl Metric {
    /// The metric's column in `metrics.csv` (`mean` for a span's mean, which has none).
    pub fn column(self) -> &'static str {
        match self {
            Metric::Final => "final",
            Metric::Auc => "auc",
            Metric::StepsToHalf => "steps_to_half",
            Metric::StepsToHalfMain => "steps_to_half_main",
            Metric::NormalizedFinal => "normalized_final",
            Metric::Greedy => "greedy",
            Metric::GreedyMain => "greedy_main",
            Metric::Mean { .. } => "mean",
        }
    }

    /// The metric in a few words, for a title: its column, or the span of a mean.
    pub fn short(self) -> String {
        match self {
            Metric::Final => "final score".into(),
            Metric::Mean { from, to } => format!(
                "score over main-phase steps {}-{}",
                crate::plot::human(from as f64),
                crate::plot::human(to as f64)
            ),
            Metric::Auc => "area under the curve".into(),
            Metric::StepsToHalf => "steps to half the best score".into(),
            Metric::StepsToHalfMain => "steps after pre-training to half the best score".into(),
            Metric::NormalizedFinal => "final score / best possible".into(),
            Metric::Greedy => "greedy score".into(),
            Metric::GreedyMain => "greedy score after pre-training".into(),
        }
    }

    /// What the metric is, for an axis.
    pub fn label(self) -> String {
        match self {
            Metric::Final => "final score, episodes per step".into(),
            Metric::Auc => "area under the curve, episodes per step".into(),
            Metric::StepsToHalf => "real steps to half the best possible score".into(),
            Metric::StepsToHalfMain => "real steps after pre-training to half the best possible score".into(),
            Metric::NormalizedFinal => "final score / best possible".into(),
            Metric::Greedy => "greedy score: the learned policy's episodes per step, no exploration".into(),
            Metric::GreedyMain => "greedy score when the main phase began, episodes per step".into(),
            Metric::Mean { from, to } => format!(
                "episodes per step over main-phase steps {}-{}",
                crate::plot::human(from as f64),
                crate::plot::human(to as f64)
            ),
        }
    }

    /// Whether a lower value is better (fewer steps to half the best score).
    pub fn lower_is_better(self) -> bool {
        matches!(self, Metric::StepsToHalf | Metric::StepsToHalfMain)
    }

    /// Whether the metric is a time to an event that some runs never reach (censored at their budget).
    pub fn censored(self) -> bool {
        self.lower_is_better()
    }

    /// The metric of a run, if it has one (a span's mean once `read_metrics_for` has read it).
    pub fn of(self, r: &MetricsRow) -> Option<f64> {
        match self {
            Metric::Final => Some(r.metrics.final_),
            Metric::Auc => Some(r.metrics.auc),
            Metric::StepsToHalf => r.metrics.steps_to_half.map(|s| s as f64),
            Metric::StepsToHalfMain => r.metrics.steps_to_half_main.map(|s| s as f64),
            Metric::NormalizedFinal => r.metrics.normalized_final,
            Metric::Greedy => r.metrics.greedy,
            Metric::GreedyMain => r.metrics.greedy_main,
            Metric::Mean { .. } => r.metrics.window_mean,
        }
    }

    /// The budget at which a run that never reached half the best score is censored: its total steps,
    /// or its main phase's for the main phase's clock.
    pub fn budget(self, r: &MetricsRow) -> f64 {
        let total = r.params.parsed::<f64>("steps");
        let main = r.metrics.main_steps.map(|s| s as f64).or_else(|| {
            let p = r.params.parsed::<f64>("pretrain")?;
            Some(total? - p * 1000.0)
        });
        match self {
            Metric::StepsToHalfMain => main,
            _ => total,
        }
        .unwrap_or(f64::INFINITY)
    }
}

/// Refuses a metric a file of an older rgoal lacks (its runs would all look censored).
pub(crate) fn missing_column(metric: Metric, r: &MetricsRow) -> Result<(), ConfigError> {
    if metric == Metric::StepsToHalfMain && r.metrics.main_steps.is_none() {
        return Err(ConfigError::option(
            "metric",
            "steps_to_half_main: this metrics.csv was written by an older rgoal and lacks it; run the sweep's \
             command again to write it anew (no run runs), or use steps_to_half",
        ));
    }
    Ok(())
}

/// Why a run has no value of `metric`.
pub(crate) fn no_value(metric: Metric, r: &MetricsRow) -> ConfigError {
    let why = match metric {
        Metric::Mean { .. } => "its runs.csv holds no main-phase window inside the span",
        Metric::Greedy => {
            "its sweep did not measure it: give the config greedy = \"all\" (or a number of pairs) and run it in a new directory"
        }
        Metric::GreedyMain => {
            "it had no pre-training (or its sweep did not measure greedy: give the config greedy = \"all\")"
        }
        _ => "its map's best possible score is unknown",
    };
    ConfigError::option("metric", format!("run {} has no {metric}: {why}", r.run_id))
}

/// [`read_metrics`], with the value of `metric` for each run where it is not a column: for
/// `mean:A-B`, the run's episodes per step over the whole main-phase windows of `runs.csv` that lie in
/// main-phase steps [A, B) (the main phase's clock starts at its first step; the first main window,
/// which may begin in pre-training, counts from 0).
pub(crate) fn read_metrics_for(dir: &Path, metric: Metric) -> Result<Vec<MetricsRow>, StudyError> {
    let mut rows = read_metrics(dir)?;
    let Metric::Mean { from, to } = metric else {
        return Ok(rows);
    };
    let mut spans: HashMap<RunId, (u64, u64)> = HashMap::new();
    let main_start: HashMap<RunId, Option<u64>> = rows
        .iter()
        .map(|r| {
            let total = r.params.parsed::<u64>("steps");
            (r.run_id, total.zip(r.metrics.main_steps).map(|(t, m)| t - m))
        })
        .collect();
    if main_start.values().any(Option::is_none) {
        return Err(ConfigError::option(
            "metric",
            format!(
                "{metric}: {} was written by an older rgoal and lacks main_steps; run the sweep's command again \
                 to write it anew (no run runs)",
                dir.join(METRICS_FILE).display()
            ),
        )
        .into());
    }
    check_span_within_main(&rows, metric, &main_start)?;
    fold_runs(dir, |w| {
        let Some(Some(start)) = main_start.get(&w.run_id) else {
            return;
        };
        let end = w.window.step.saturating_sub(*start);
        let begin = end.saturating_sub(w.window.len);
        if w.window.phase == crate::run::Phase::Main && begin >= from && end <= to {
            let e = spans.entry(w.run_id).or_default();
            (e.0, e.1) = (e.0 + w.window.episodes, e.1 + w.window.len);
        }
    })?;
    for r in &mut rows {
        r.metrics.window_mean = spans
            .get(&r.run_id)
            .filter(|(_, len)| *len > 0)
            .map(|(episodes, len)| *episodes as f64 / *len as f64);
        if r.metrics.window_mean.is_none() {
            let (bin, main) = (bin_of(r), r.metrics.main_steps.unwrap_or(0));
            return Err(ConfigError::option(
                "metric",
                format!(
                    "run {} has no {metric}: no whole main-phase window lies in main-phase steps [{from}, {to}) (the \
                     windows are {bin} steps, the main phase {main} steps long): give a span of whole windows, e.g. \
                     mean:{}-{}",
                    r.run_id,
                    main.saturating_sub(bin),
                    main
                ),
            )
            .into());
        }
    }
    Ok(rows)
}

/// A run's window, `bin` (0 if its row lacks it).
fn bin_of(r: &MetricsRow) -> u64 {
    r.params.parsed("bin").unwrap_or(0)
}

/// Refuses a span `mean:A-B` that ends past the main phase of a run, by more than the windows' rounding:
/// that run's mean would be over a shorter span than asked, and cut without a word. The main phase ends
/// where its last window does; a span may end at that end rounded up to the window.
fn check_span_within_main(
    rows: &[MetricsRow],
    metric: Metric,
    main_start: &HashMap<RunId, Option<u64>>,
) -> Result<(), ConfigError> {
    let Metric::Mean { to, .. } = metric else {
        return Ok(());
    };
    let shortest = rows
        .iter()
        .filter(|r| main_start.get(&r.run_id).is_some_and(Option::is_some))
        .filter_map(|r| Some((r, r.metrics.main_steps?)))
        .min_by_key(|(_, main)| *main);
    let Some((r, main)) = shortest else {
        return Ok(());
    };
    let bin = bin_of(r).max(1);
    let limit = main.div_ceil(bin) * bin;
    if to <= limit {
        return Ok(());
    }
    Err(ConfigError::option(
        "metric",
        format!(
            "{metric}: the span ends past the main phase, which is {main} steps long in run {} (the shortest here; \
             its windows are {bin} steps): its mean would be cut to the main phase without a word; end the span at \
             {limit} at most, e.g. mean:{}-{main}, or compare auc, the whole main phase",
            r.run_id,
            main.saturating_sub(bin)
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_parse_by_name_and_spans_with_units() {
        assert_eq!("final".parse::<Metric>(), Ok(Metric::Final));
        assert_eq!("steps_to_half_main".parse::<Metric>(), Ok(Metric::StepsToHalfMain));
        assert_eq!(
            "mean:0-500k".parse::<Metric>(),
            Ok(Metric::Mean { from: 0, to: 500_000 })
        );
        assert_eq!(
            "mean:2.5M-3_000_000".parse::<Metric>(),
            Ok(Metric::Mean {
                from: 2_500_000,
                to: 3_000_000
            })
        );
        assert_eq!(Metric::Mean { from: 0, to: 500_000 }.to_string(), "mean:0-500000");
        for bad in ["fast", "mean:", "mean:5-1", "mean:a-b", "mean:0.5-1", "mean:-1-5"] {
            assert!(bad.parse::<Metric>().is_err(), "{bad}");
        }
    }
}
