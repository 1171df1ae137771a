//! The rows of a sweep's runs, one per run: `runs.csv` (a row per run and window, also as
//! `runs.parquet`) and `status.csv` (how each run ended).

use super::phase;
use crate::export::columns::{ColumnKind, CsvRow, ParamColumns, TypedRow, field};
use crate::run::{Counters, RunId, Window};

/// `runs.csv`: one row per finished run and score window.
#[derive(Clone, Debug, PartialEq)]
pub struct RunsRow {
    /// The run's id (`point * seeds + seed`, see [`RunId`]).
    pub run_id: RunId,
    /// The run's parameters, a column each.
    pub params: ParamColumns,
    /// The seed index.
    pub seed: u64,
    /// The window: its end step, phase and counts.
    pub window: Window,
}

impl CsvRow for RunsRow {
    const LEADING: &'static [&'static str] = &["run_id"];
    const TRAILING: &'static [&'static str] = &["seed", "phase", "step", "episodes", "episodes_per_step"];

    fn params(&self) -> &ParamColumns {
        &self.params
    }
    fn leading(&self) -> Vec<String> {
        vec![self.run_id.to_string()]
    }
    fn trailing(&self) -> Vec<String> {
        std::iter::once(self.seed.to_string())
            .chain(crate::export::run::window_fields(&self.window))
            .collect()
    }
    fn from_columns(leading: &[&str], params: ParamColumns, t: &[&str]) -> Result<Self, String> {
        let (step, episodes): (u64, u64) = (field(t[2], "step")?, field(t[3], "episodes")?);
        let per_step: f64 = field(t[4], "episodes_per_step")?;
        // The window's length is not a column; it is what makes episodes / len the written score.
        let len = if per_step > 0.0 {
            (episodes as f64 / per_step).round() as u64
        } else {
            0
        };
        Ok(RunsRow {
            run_id: field(leading[0], "run_id")?,
            params,
            seed: field(t[0], "seed")?,
            window: Window {
                phase: phase(t[1])?,
                step,
                len,
                episodes,
            },
        })
    }
}

impl TypedRow for RunsRow {
    const LEADING_KINDS: &'static [ColumnKind] = &[ColumnKind::Integer];
    const TRAILING_KINDS: &'static [ColumnKind] = &[
        ColumnKind::Integer,
        ColumnKind::Text,
        ColumnKind::Integer,
        ColumnKind::Integer,
        ColumnKind::Float,
    ];
}

/// `status.csv`: one row per finished run with its status, its totals and, for a failed run, the error.
/// Truncated episodes are counted here, never silent.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct StatusRow {
    pub run_id: RunId,
    pub params: ParamColumns,
    pub seed: u64,
    pub ok: bool,
    /// Why a failed run failed (empty for a run that finished).
    pub error: String,
    pub counters: Counters,
}

impl CsvRow for StatusRow {
    const LEADING: &'static [&'static str] = &["run_id"];
    const TRAILING: &'static [&'static str] = &[
        "seed",
        "status",
        "error",
        "steps_taken",
        "episodes",
        "pretrain_episodes",
        "truncated_episodes",
        "virtual_capped_episodes",
        "thought_episodes",
        "truncated_thought_episodes",
        "calls",
        "virtual_transitions",
    ];

    fn params(&self) -> &ParamColumns {
        &self.params
    }
    fn leading(&self) -> Vec<String> {
        vec![self.run_id.to_string()]
    }
    fn trailing(&self) -> Vec<String> {
        let c = &self.counters;
        let mut row = vec![
            self.seed.to_string(),
            if self.ok { "ok" } else { "failed" }.to_string(),
            self.error.clone(),
        ];
        row.extend(
            [
                c.steps,
                c.episodes,
                c.pretrain_episodes,
                c.truncated_episodes,
                c.virtual_capped_episodes,
                c.thought_episodes,
                c.truncated_thought_episodes,
                c.calls,
                c.virtual_transitions,
            ]
            .map(|v| v.to_string()),
        );
        row
    }
    fn from_columns(leading: &[&str], params: ParamColumns, t: &[&str]) -> Result<Self, String> {
        let n = |k: usize| field::<u64>(t[k], Self::TRAILING[k]);
        Ok(StatusRow {
            run_id: field(leading[0], "run_id")?,
            params,
            seed: n(0)?,
            ok: match t[1] {
                "ok" => true,
                "failed" => false,
                other => return Err(format!("column status holds {other:?}; expected ok or failed")),
            },
            error: t[2].to_string(),
            counters: Counters {
                steps: n(3)?,
                episodes: n(4)?,
                pretrain_episodes: n(5)?,
                truncated_episodes: n(6)?,
                virtual_capped_episodes: n(7)?,
                thought_episodes: n(8)?,
                truncated_thought_episodes: n(9)?,
                calls: n(10)?,
                virtual_transitions: n(11)?,
            },
        })
    }
}
