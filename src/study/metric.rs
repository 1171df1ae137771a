//! The per-run metrics of `metrics.csv` that figures and comparisons are made of.

use serde::Serialize;

use crate::export::sweep::MetricsRow;

/// A per-run metric.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, clap::ValueEnum, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// Episodes per step over the last 10% of the main phase.
    #[default]
    Final,
    /// Episodes per step over the whole main phase.
    Auc,
    /// The first step at which a window reaches half the map's best possible score (lower is better;
    /// a run that never does has none).
    #[value(name = "steps_to_half")]
    StepsToHalf,
    /// `final` over the map's best possible score (comparable across maps).
    #[value(name = "normalized_final")]
    NormalizedFinal,
}

impl Metric {
    /// The metric's column in `metrics.csv`.
    pub fn column(self) -> &'static str {
        match self {
            Metric::Final => "final",
            Metric::Auc => "auc",
            Metric::StepsToHalf => "steps_to_half",
            Metric::NormalizedFinal => "normalized_final",
        }
    }

    /// What the metric is, for an axis.
    pub fn label(self) -> &'static str {
        match self {
            Metric::Final => "final score, episodes per step",
            Metric::Auc => "area under the curve, episodes per step",
            Metric::StepsToHalf => "real steps to half the best possible score",
            Metric::NormalizedFinal => "final score / best possible",
        }
    }

    /// Whether a lower value is better (fewer steps to half the best score).
    pub fn lower_is_better(self) -> bool {
        self == Metric::StepsToHalf
    }

    /// The metric of a run, if it has one.
    pub fn of(self, r: &MetricsRow) -> Option<f64> {
        match self {
            Metric::Final => Some(r.metrics.final_),
            Metric::Auc => Some(r.metrics.auc),
            Metric::StepsToHalf => r.metrics.steps_to_half.map(|s| s as f64),
            Metric::NormalizedFinal => r.metrics.normalized_final,
        }
    }
}
