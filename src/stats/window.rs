//! The statistic of `summary.csv`: a window's mean score over the seeds that finished, and its 95%
//! interval, each window's from its own random stream so that a summary is the same however it is made
//! (by the sweep's writer, or again by `plot` from `runs.csv`).

use super::MeanInterval;
use crate::base::rng::seeded_stream;

/// The seed of the bootstrap resampling; each (grid point, window) gets its own stream from it.
const BOOTSTRAP_SEED: u64 = 0xB007_5743;

/// A window's score over seeds: how many, their mean and its 95% interval.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct WindowScore {
    /// The seeds whose window it is.
    pub n: u64,
    /// The mean score (episodes per real step).
    pub mean: f64,
    /// The low end of the mean's 95% interval, never below 0.
    pub low: f64,
    /// The high end of the mean's 95% interval.
    pub high: f64,
}

/// The score of window `window` of grid point `point` over the seeds whose episode counts in it are
/// `episodes`, each window `len` real steps long: the mean from the integer counts and its interval by
/// `method` (`resamples` resamples for a bootstrap).
pub fn window_score(
    episodes: &[u64],
    len: u64,
    method: MeanInterval,
    resamples: usize,
    point: u64,
    window: u64,
) -> WindowScore {
    let scores: Vec<f64> = episodes.iter().map(|&e| e as f64 / len as f64).collect();
    // The mean from the integer counts, one division: 56 / 100,000 prints as 0.00056, where a mean of
    // the rates would print 0.0005600000000000001.
    let total: u64 = episodes.iter().sum();
    let mean = total as f64 / (len as f64 * scores.len() as f64);
    let mut rng = seeded_stream(BOOTSTRAP_SEED, point, window);
    let (low, high) = method.interval(&scores, resamples, &mut rng);
    // A score is never negative, so an interval cut at 0 holds the truth exactly when the uncut one
    // does: the cut changes no coverage, and no band dips below the axis.
    let low = if low < 0.0 { 0.0 } else { low };
    WindowScore {
        n: scores.len() as u64,
        mean,
        low,
        high,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mean_is_from_the_counts_and_the_interval_is_cut_at_zero() {
        let s = window_score(&[56, 56, 56], 100_000, MeanInterval::StudentT, 0, 0, 0);
        assert_eq!((s.n, s.mean.to_string().as_str()), (3, "0.00056"));
        assert_eq!((s.low, s.high), (0.00056, 0.00056));
        let s = window_score(&[0, 0, 9], 1_000, MeanInterval::StudentT, 0, 0, 0);
        assert_eq!(s.low, 0.0, "the t interval of [0, 0, 0.009] dips below 0");
        assert!(s.high > s.mean);
    }
}
