//! The rows of a grid point's files: `summary.csv` (its mean score per window over its seeds, with the
//! interval) and `episodes.csv` (its episode lengths per phase).

use super::phase;
use crate::export::columns::{CsvRow, ParamColumns, field};
use crate::run::{Phase, Window};
use crate::stats::MeanInterval;
use crate::stats::window::window_score;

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

impl SummaryRow {
    /// The row of window `k` of grid point `point` over its seeds' `windows` (one window each, of one
    /// step and length): [`window_score`]'s mean and interval by `interval` with `resamples`.
    pub(crate) fn of(
        params: &ParamColumns,
        windows: &[&Window],
        interval: MeanInterval,
        resamples: u64,
        point: usize,
        k: usize,
    ) -> SummaryRow {
        let episodes: Vec<u64> = windows.iter().map(|w| w.episodes).collect();
        let score = window_score(
            &episodes,
            windows[0].len,
            interval,
            resamples as usize,
            point as u64,
            k as u64,
        );
        let main = windows.iter().any(|w| w.phase == Phase::Main);
        SummaryRow {
            params: params.clone(),
            phase: if main { Phase::Main } else { Phase::Pretrain },
            step: windows[0].step,
            n: score.n,
            mean: score.mean,
            ci_low: score.low,
            ci_high: score.high,
        }
    }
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
