//! The rows of a sweep directory's five CSV files: `runs.csv` (or `runs.parquet`), `status.csv`,
//! `metrics.csv`, `summary.csv` and `episodes.csv`. Rows are in run order (grid point, then seed), so the
//! bytes depend only on the config.

use super::columns::{ColumnKind, CsvRow, ParamColumns, TypedRow, field};
use crate::run::{Counters, Phase, RunMetrics, Window};

/// The sweep's CSV files by name.
pub const RUNS_FILE: &str = "runs.csv";
/// `runs.csv`'s rows as Parquet, in a sweep of `format = "parquet"`.
pub const RUNS_PARQUET_FILE: &str = "runs.parquet";
/// The learning curves of a sweep: per grid point and window, the mean over seeds and its interval.
pub const SUMMARY_FILE: &str = "summary.csv";
/// The episode lengths of a sweep: per grid point and phase, their distribution over all its seeds.
pub const EPISODES_FILE: &str = "episodes.csv";
/// How each run of a sweep ended: done or failed, with the failure.
pub const STATUS_FILE: &str = "status.csv";
/// The per-run metrics of a sweep: final score, area under the curve, steps to half the best.
pub const METRICS_FILE: &str = "metrics.csv";

fn phase(text: &str) -> Result<Phase, String> {
    match text {
        "main" => Ok(Phase::Main),
        "pretrain" => Ok(Phase::Pretrain),
        other => Err(format!("column phase holds {other:?}; expected main or pretrain")),
    }
}

/// `runs.csv`: one row per finished run and score window.
#[derive(Clone, Debug, PartialEq)]
pub struct RunsRow {
    /// The run's id: `point * seeds + seed`.
    pub run_id: u64,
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
            .chain(super::run::window_fields(&self.window))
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
    pub run_id: u64,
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

/// `metrics.csv`: one row per finished run with its scalar metrics (see [`RunMetrics`]): the main-phase
/// score over its last 10% of windows, over all of it, the first step at half the best possible score,
/// the best possible score, the final score over it, the steps to half on the main phase's clock, the
/// main phase's length, and the map's near pairs at the run's near distance. Empty cells where a metric
/// has no value (and the last three in a file of an older rgoal, which is read all the same).
#[derive(Clone, Debug, PartialEq)]
pub struct MetricsRow {
    /// The run's id: `point * seeds + seed`.
    pub run_id: u64,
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

/// `summary.csv`: one row per grid point and window: the mean score over the seeds that finished and
/// its 95% interval (the method is the manifest's `interval`: Student's t by default, chosen by measured
/// coverage). A window is `main` if it is main for any seed.
#[derive(Clone, Debug, PartialEq)]
pub struct SummaryRow {
    /// The grid point's parameters, a column each.
    pub params: ParamColumns,
    /// The window's phase.
    pub phase: Phase,
    /// The real step count at the window's end.
    pub step: u64,
    /// Seeds that finished.
    pub n: u64,
    /// The mean over seeds of the window's score (episodes per real step).
    pub mean: f64,
    /// The low end of the mean's 95% interval.
    pub ci_low: f64,
    /// The high end of the mean's 95% interval.
    pub ci_high: f64,
}

impl CsvRow for SummaryRow {
    const LEADING: &'static [&'static str] = &[];
    const TRAILING: &'static [&'static str] = &["phase", "step", "n", "mean", "ci_low", "ci_high"];

    fn params(&self) -> &ParamColumns {
        &self.params
    }
    fn leading(&self) -> Vec<String> {
        Vec::new()
    }
    fn trailing(&self) -> Vec<String> {
        vec![
            self.phase.name().to_string(),
            self.step.to_string(),
            self.n.to_string(),
            self.mean.to_string(),
            self.ci_low.to_string(),
            self.ci_high.to_string(),
        ]
    }
    fn from_columns(_: &[&str], params: ParamColumns, t: &[&str]) -> Result<Self, String> {
        Ok(SummaryRow {
            params,
            phase: phase(t[0])?,
            step: field(t[1], "step")?,
            n: field(t[2], "n")?,
            mean: field(t[3], "mean")?,
            ci_low: field(t[4], "ci_low")?,
            ci_high: field(t[5], "ci_high")?,
        })
    }
}

/// `episodes.csv`: per grid point and phase, the distribution of real steps per episode over all its
/// seeds (an HdrHistogram with 3 significant digits). Episodes cut by the end of the run are not in it;
/// truncated ones are, at the cap.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct EpisodesRow {
    pub params: ParamColumns,
    pub phase: Phase,
    /// Runs whose episodes are counted.
    pub runs: u64,
    pub episodes: u64,
    pub p50: u64,
    pub p90: u64,
    pub p99: u64,
    pub max: u64,
}

impl CsvRow for EpisodesRow {
    const LEADING: &'static [&'static str] = &[];
    const TRAILING: &'static [&'static str] = &["phase", "runs", "episodes", "p50", "p90", "p99", "max"];

    fn params(&self) -> &ParamColumns {
        &self.params
    }
    fn leading(&self) -> Vec<String> {
        Vec::new()
    }
    fn trailing(&self) -> Vec<String> {
        let mut row = vec![self.phase.name().to_string()];
        row.extend([self.runs, self.episodes, self.p50, self.p90, self.p99, self.max].map(|v| v.to_string()));
        row
    }
    fn from_columns(_: &[&str], params: ParamColumns, t: &[&str]) -> Result<Self, String> {
        let n = |k: usize| field::<u64>(t[k], Self::TRAILING[k]);
        Ok(EpisodesRow {
            params,
            phase: phase(t[0])?,
            runs: n(1)?,
            episodes: n(2)?,
            p50: n(3)?,
            p90: n(4)?,
            p99: n(5)?,
            max: n(6)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::{ParamLayout, csv_bytes, csv_header, parse_rows};
    use crate::run::RunConfig;

    #[test]
    fn golden_headers() {
        assert_eq!(
            ParamColumns::header(ParamLayout::PLAIN).join(","),
            "map,steps,bin,depth,think,pretrain,alpha,beta,call_cost,init_value,init_noise,near_distance,\
             max_episode_steps,max_episode_virtual,stack,policy,epsilon,target,value,start,beta_schedule,beta_end"
        );
        let params = ParamColumns::header(ParamLayout::PLAIN).join(",");
        assert_eq!(
            csv_header::<SummaryRow>(ParamLayout::PLAIN).join(","),
            format!("{params},phase,step,n,mean,ci_low,ci_high")
        );
        assert_eq!(RunsRow::TRAILING[1..], super::super::run::WINDOWS_HEADER);
        // Every file's column names are unique (pandas would rename a second `steps` to `steps.1`).
        for header in [
            csv_header::<RunsRow>(ParamLayout::PLAIN),
            csv_header::<StatusRow>(ParamLayout::PLAIN),
            csv_header::<SummaryRow>(ParamLayout::PLAIN),
            csv_header::<EpisodesRow>(ParamLayout::PLAIN),
            csv_header::<MetricsRow>(ParamLayout::PLAIN),
        ] {
            let mut names = header.clone();
            names.sort();
            names.dedup();
            assert_eq!(names.len(), header.len(), "{header:?}");
        }
        assert_eq!(
            csv_header::<RunsRow>(ParamLayout::PLAIN).join(","),
            format!("run_id,{params},seed,phase,step,episodes,episodes_per_step")
        );
    }

    #[test]
    fn every_row_type_reads_back_what_it_writes() {
        let params = ParamColumns::of("maps/m.txt", &RunConfig::default());
        let summary = vec![
            SummaryRow {
                params: params.clone(),
                phase: Phase::Pretrain,
                step: 10_000,
                n: 3,
                mean: 0.0123,
                ci_low: 0.01,
                ci_high: 0.015,
            },
            SummaryRow {
                params: params.clone(),
                phase: Phase::Main,
                step: 20_000,
                n: 3,
                mean: 1.0 / 3.0,
                ci_low: 0.25,
                ci_high: 0.5,
            },
        ];
        let bytes = csv_bytes(&summary, ParamLayout::PLAIN);
        assert_eq!(parse_rows::<SummaryRow>(&bytes, "s.csv").unwrap(), summary);
        let runs = vec![RunsRow {
            run_id: 7,
            params: params.clone(),
            seed: 2,
            window: Window {
                phase: Phase::Main,
                step: 30_000,
                len: 10_000,
                episodes: 123,
            },
        }];
        assert_eq!(
            parse_rows::<RunsRow>(&csv_bytes(&runs, ParamLayout::PLAIN), "r.csv").unwrap(),
            runs
        );
        let status = vec![StatusRow {
            run_id: 1,
            params: params.clone(),
            seed: 1,
            ok: false,
            error: "Q(1:2, ...) became NaN, with a comma".into(),
            counters: Counters {
                steps: 5,
                calls: 9,
                ..Counters::default()
            },
        }];
        assert_eq!(
            parse_rows::<StatusRow>(&csv_bytes(&status, ParamLayout::PLAIN), "t.csv").unwrap(),
            status
        );
        let episodes = vec![EpisodesRow {
            params,
            phase: Phase::Main,
            runs: 3,
            episodes: 100,
            p50: 40,
            p90: 80,
            p99: 120,
            max: 200,
        }];
        assert_eq!(
            parse_rows::<EpisodesRow>(&csv_bytes(&episodes, ParamLayout::PLAIN), "e.csv").unwrap(),
            episodes
        );
        let metric = |run_id, steps_to_half, best_possible: Option<f64>| MetricsRow {
            run_id,
            params: ParamColumns::of("m.txt", &RunConfig::default()),
            seed: 1,
            metrics: RunMetrics {
                final_: 0.061,
                auc: 0.02,
                steps_to_half,
                best_possible,
                normalized_final: best_possible.map(|b| 0.061 / b),
                steps_to_half_main: steps_to_half.map(|s| s - 500_000),
                main_steps: Some(2_500_000),
                greedy: Some(0.0625),
                greedy_main: None,
                window_mean: None,
            },
            near_pairs: Some(58),
        };
        let metrics = vec![metric(4, Some(2_650_000), Some(0.0797)), metric(5, None, None)];
        assert_eq!(
            parse_rows::<MetricsRow>(&csv_bytes(&metrics, ParamLayout::PLAIN), "m.csv").unwrap(),
            metrics
        );
    }

    /// A `metrics.csv` of an older rgoal, without the columns added since (steps_to_half_main,
    /// main_steps, near_pairs, greedy, greedy_main), is read with those empty; a file missing more is
    /// refused.
    #[test]
    fn an_older_metrics_csv_is_read_without_its_later_columns() {
        let row = MetricsRow {
            run_id: 3,
            params: ParamColumns::of("m.txt", &RunConfig::default()),
            seed: 1,
            metrics: RunMetrics {
                final_: 0.05,
                auc: 0.02,
                steps_to_half: Some(1_000),
                best_possible: Some(0.1),
                normalized_final: Some(0.5),
                steps_to_half_main: Some(500),
                main_steps: Some(2_000),
                greedy: Some(0.04),
                greedy_main: Some(0.01),
                window_mean: None,
            },
            near_pairs: Some(60),
        };
        let text = String::from_utf8(csv_bytes(std::slice::from_ref(&row), ParamLayout::PLAIN)).unwrap();
        let cut = |n: usize| -> String {
            text.lines()
                .map(|l| l.rsplitn(n + 1, ',').last().unwrap().to_string() + "\n")
                .collect()
        };
        let old = parse_rows::<MetricsRow>(cut(5).as_bytes(), "m.csv").unwrap();
        let want = MetricsRow {
            metrics: RunMetrics {
                steps_to_half_main: None,
                main_steps: None,
                greedy: None,
                greedy_main: None,
                ..row.metrics
            },
            near_pairs: None,
            ..row
        };
        assert_eq!(old, vec![want]);
        assert!(parse_rows::<MetricsRow>(cut(6).as_bytes(), "m.csv").is_err());
    }

    #[test]
    fn a_file_of_another_kind_is_refused_by_its_column() {
        let runs = csv_bytes::<RunsRow>(&[], ParamLayout::PLAIN);
        let e = parse_rows::<SummaryRow>(&runs, "x.csv").unwrap_err();
        assert_eq!(e.key, "x.csv:1");
        assert!(
            e.message.contains("column 1 is \"run_id\" but should be \"map\""),
            "{}",
            e.message
        );
        let mut bad = csv_bytes::<SummaryRow>(&[], ParamLayout::PLAIN);
        bad.extend_from_slice(format!("{}main,10,3,zero,0,0\n", "x,".repeat(22)).as_bytes());
        let e = parse_rows::<SummaryRow>(&bad, "x.csv").unwrap_err();
        assert_eq!(e.key, "x.csv:2");
        assert!(e.message.contains("column mean holds \"zero\""), "{}", e.message);
    }
}
