//! The rows of `metrics.csv`: a run's scalar metrics, one row per finished run.

use crate::export::columns::{CsvRow, ParamColumns, field};
use crate::run::{RunId, RunMetrics};

/// `metrics.csv`: one row per finished run with its scalar metrics (see [`RunMetrics`]): the main-phase
/// score over its last 10% of windows, over all of it, the first step at half the best possible score,
/// the best possible score, the final score over it, the steps to half on the main phase's clock, the
/// main phase's length, and the map's near pairs at the run's near distance. Empty cells where a metric
/// has no value (and the last three in a file of an older rgoal, which is read all the same).
#[derive(Clone, Debug, PartialEq)]
pub struct MetricsRow {
    /// The run's id (`point * seeds + seed`, see [`RunId`]).
    pub run_id: RunId,
    /// The run's parameters, a column each.
    pub params: ParamColumns,
    /// The seed index.
    pub seed: u64,
    /// The run's metrics.
    pub metrics: RunMetrics,
    /// The ordered landmark pairs within the run's near distance on its map: pre-training's tasks
    /// (`None` in a file of an older rgoal).
    pub near_pairs: Option<u64>,
}

fn optional<T: ToString>(v: Option<T>) -> String {
    v.map_or(String::new(), |v| v.to_string())
}

fn read_optional<T: std::str::FromStr>(text: &str, name: &str) -> Result<Option<T>, String> {
    if text.is_empty() {
        Ok(None)
    } else {
        field(text, name).map(Some)
    }
}

impl CsvRow for MetricsRow {
    const LEADING: &'static [&'static str] = &["run_id"];
    const TRAILING: &'static [&'static str] = &[
        "seed",
        "final",
        "auc",
        "steps_to_half",
        "best_possible",
        "normalized_final",
        "steps_to_half_main",
        "main_steps",
        "near_pairs",
        "greedy",
        "greedy_main",
    ];
    const ADDED: usize = 5;

    fn params(&self) -> &ParamColumns {
        &self.params
    }
    fn leading(&self) -> Vec<String> {
        vec![self.run_id.to_string()]
    }
    fn trailing(&self) -> Vec<String> {
        let m = &self.metrics;
        vec![
            self.seed.to_string(),
            m.final_.to_string(),
            m.auc.to_string(),
            optional(m.steps_to_half),
            optional(m.best_possible),
            optional(m.normalized_final),
            optional(m.steps_to_half_main),
            optional(m.main_steps),
            optional(self.near_pairs),
            optional(m.greedy),
            optional(m.greedy_main),
        ]
    }
    fn from_columns(leading: &[&str], params: ParamColumns, t: &[&str]) -> Result<Self, String> {
        Ok(MetricsRow {
            run_id: field(leading[0], "run_id")?,
            params,
            seed: field(t[0], "seed")?,
            metrics: RunMetrics {
                final_: field(t[1], "final")?,
                auc: field(t[2], "auc")?,
                steps_to_half: read_optional(t[3], "steps_to_half")?,
                best_possible: read_optional(t[4], "best_possible")?,
                normalized_final: read_optional(t[5], "normalized_final")?,
                steps_to_half_main: read_optional(t[6], "steps_to_half_main")?,
                main_steps: read_optional(t[7], "main_steps")?,
                greedy: read_optional(t[9], "greedy")?,
                greedy_main: read_optional(t[10], "greedy_main")?,
                window_mean: None,
            },
            near_pairs: read_optional(t[8], "near_pairs")?,
        })
    }
}
