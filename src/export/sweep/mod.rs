//! The rows of a sweep directory's five CSV files: `runs.csv` (or `runs.parquet`), `status.csv`,
//! `metrics.csv`, `summary.csv` and `episodes.csv`. Rows are in run order (grid point, then seed), so the
//! bytes depend only on the config.

mod metrics;
mod runs;
mod summary;

pub use metrics::MetricsRow;
pub use runs::RunsRow;
pub(crate) use runs::StatusRow;
pub(crate) use summary::EpisodesRow;
pub use summary::SummaryRow;

use crate::run::Phase;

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
/// Every file a sweep makes from its journal, of either format.
pub const MADE_FILES: [&str; 6] = [
    RUNS_FILE,
    RUNS_PARQUET_FILE,
    SUMMARY_FILE,
    STATUS_FILE,
    EPISODES_FILE,
    METRICS_FILE,
];

/// A `phase` cell read back.
fn phase(text: &str) -> Result<Phase, String> {
    match text {
        "main" => Ok(Phase::Main),
        "pretrain" => Ok(Phase::Pretrain),
        other => Err(format!("column phase holds {other:?}; expected main or pretrain")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::{CsvRow, ParamColumns, ParamLayout, csv_bytes, csv_header, parse_rows};
    use crate::run::{Counters, RunConfig, RunId, RunMetrics, Window};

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
            run_id: RunId(7),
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
            run_id: RunId(1),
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
        let metrics = vec![
            metric(RunId(4), Some(2_650_000), Some(0.0797)),
            metric(RunId(5), None, None),
        ];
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
            run_id: RunId(3),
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
