//! 95% intervals for the mean over seeds, four ways. Which one rgoal reports was chosen by measuring
//! their coverage (`tests/it/coverage.rs` on simulated seeds, `scripts/measure-coverage.sh` on real
//! runs; the table is in `docs/statistics.md`): see [`MeanInterval::CHOSEN`].

use rand_xoshiro::Xoshiro256PlusPlus;

use super::dist::{normal_cdf, normal_quantile, student_t_quantile};
use super::{mean, quantile};
use crate::base::rng::uniform_below;

/// A way to put a 95% interval around the mean of a few seeds' scores.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum MeanInterval {
    /// mean ± t(0.975, n - 1) s / sqrt(n): exact for normal scores.
    StudentT,
    /// The 2.5% and 97.5% quantiles of the means of resamples with replacement.
    PercentileBootstrap,
    /// The percentile bootstrap corrected for bias and skew (Efron's BCa, jackknife acceleration).
    Bca,
    /// The bootstrap of the t statistic (mean - mean*) / se*: the "bootstrap-t".
    StudentizedBootstrap,
}

impl MeanInterval {
    /// Every interval method, in the order they are reported.
    pub const ALL: [MeanInterval; 4] = [
        MeanInterval::StudentT,
        MeanInterval::PercentileBootstrap,
        MeanInterval::Bca,
        MeanInterval::StudentizedBootstrap,
    ];

    /// The method rgoal reports (in `summary.csv` and on every figure): the one whose coverage held
    /// best at the seed counts people use. See `docs/statistics.md` for the measurement.
    pub const CHOSEN: MeanInterval = MeanInterval::StudentT;

    /// Its name in a config's `interval` key and in the files.
    pub fn name(self) -> &'static str {
        match self {
            MeanInterval::StudentT => "student-t",
            MeanInterval::PercentileBootstrap => "percentile-bootstrap",
            MeanInterval::Bca => "bca-bootstrap",
            MeanInterval::StudentizedBootstrap => "studentized-bootstrap",
        }
    }

    /// The fewest seeds at which this interval was measured to hold its 95% (within 2.5 points) on the
    /// normal, heavy-tailed and bimodal populations of `stats::coverage`: below it, rgoal's figures call
    /// their bands indicative. None holds on the skewed population below 30 seeds, nor any at n = 3 on
    /// the bimodal one (the coverage table of `docs/statistics.md`).
    pub fn holds_from(self) -> usize {
        match self {
            MeanInterval::StudentT => 10,
            MeanInterval::StudentizedBootstrap => 10,
            MeanInterval::PercentileBootstrap | MeanInterval::Bca => 30,
        }
    }

    /// How a figure or a column names it.
    pub fn label(self) -> &'static str {
        match self {
            MeanInterval::StudentT => "95% t-interval",
            MeanInterval::PercentileBootstrap => "95% percentile bootstrap",
            MeanInterval::Bca => "95% BCa bootstrap",
            MeanInterval::StudentizedBootstrap => "95% bootstrap-t",
        }
    }

    /// The 95% interval of the mean of `values`. The bootstrap methods draw `resamples` resamples from
    /// `rng`; the t-interval draws nothing. One value gives [value, value]: no interval can be had.
    pub fn interval(self, values: &[f64], resamples: usize, rng: &mut Xoshiro256PlusPlus) -> (f64, f64) {
        if values.len() <= 1 {
            let v = values.first().copied().unwrap_or(f64::NAN);
            return (v, v);
        }
        match self {
            MeanInterval::StudentT => student_t(values),
            MeanInterval::PercentileBootstrap => percentile_bootstrap(values, resamples, rng),
            MeanInterval::Bca => bca(values, resamples, rng),
            MeanInterval::StudentizedBootstrap => studentized(values, resamples, rng),
        }
    }
}

crate::base::display_by_name!(MeanInterval);

/// The sample standard deviation (n - 1 in the denominator).
pub fn std_dev(values: &[f64]) -> f64 {
    let m = mean(values);
    let ss: f64 = values.iter().map(|v| (v - m) * (v - m)).sum();
    (ss / (values.len() - 1) as f64).sqrt()
}

fn student_t(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let (m, se) = (mean(values), std_dev(values) / n.sqrt());
    let t = student_t_quantile(0.975, n - 1.0);
    (m - t * se, m + t * se)
}

/// The mean of one resample of `values` with replacement.
fn resample_mean(values: &[f64], rng: &mut Xoshiro256PlusPlus) -> f64 {
    let n = values.len();
    (0..n)
        .map(|_| values[uniform_below(rng, n as u32) as usize])
        .sum::<f64>()
        / n as f64
}

/// The 95% percentile-bootstrap interval of the mean: `resamples` means of `values.len()` draws with
/// replacement, and their 2.5% and 97.5% quantiles (linear interpolation between order statistics).
/// Deterministic for a given `rng` state.
pub fn percentile_bootstrap(values: &[f64], resamples: usize, rng: &mut Xoshiro256PlusPlus) -> (f64, f64) {
    let mut means: Vec<f64> = (0..resamples).map(|_| resample_mean(values, rng)).collect();
    means.sort_by(f64::total_cmp);
    (quantile(&means, 0.025), quantile(&means, 0.975))
}

fn bca(values: &[f64], resamples: usize, rng: &mut Xoshiro256PlusPlus) -> (f64, f64) {
    let n = values.len();
    let m = mean(values);
    let mut means: Vec<f64> = (0..resamples).map(|_| resample_mean(values, rng)).collect();
    means.sort_by(f64::total_cmp);
    // Bias: how far the bootstrap distribution's median is from the estimate (ties count half).
    let below =
        means.iter().filter(|&&x| x < m).count() as f64 + 0.5 * means.iter().filter(|&&x| x == m).count() as f64;
    let b = means.len() as f64;
    let z0 = normal_quantile((below / b).clamp(0.5 / b, 1.0 - 0.5 / b));
    // Acceleration from the jackknife means.
    let total: f64 = values.iter().sum();
    let jack: Vec<f64> = values.iter().map(|v| (total - v) / (n - 1) as f64).collect();
    let jm = mean(&jack);
    let (num, den) = jack.iter().fold((0.0, 0.0), |(a, b), j| {
        let d = jm - j;
        (a + d * d * d, b + d * d)
    });
    let a = if den > 0.0 { num / (6.0 * den.powf(1.5)) } else { 0.0 };
    let adjusted = |z: f64| normal_cdf(z0 + (z0 + z) / (1.0 - a * (z0 + z)));
    let (lo, hi) = (adjusted(normal_quantile(0.025)), adjusted(normal_quantile(0.975)));
    (
        quantile(&means, lo.clamp(0.0, 1.0)),
        quantile(&means, hi.clamp(0.0, 1.0)),
    )
}

fn studentized(values: &[f64], resamples: usize, rng: &mut Xoshiro256PlusPlus) -> (f64, f64) {
    let n = values.len();
    let (m, se) = (mean(values), std_dev(values) / (n as f64).sqrt());
    let mut ts: Vec<f64> = (0..resamples)
        .map(|_| {
            let r: Vec<f64> = (0..n).map(|_| values[uniform_below(rng, n as u32) as usize]).collect();
            let (mr, ser) = (mean(&r), std_dev(&r) / (n as f64).sqrt());
            // A resample of equal values has no spread: its t is 0 at the estimate, else infinite.
            if ser > 0.0 {
                (mr - m) / ser
            } else if mr == m {
                0.0
            } else {
                (mr - m).signum() * f64::INFINITY
            }
        })
        .collect();
    ts.sort_by(f64::total_cmp);
    let (q_lo, q_hi) = (quantile(&ts, 0.025), quantile(&ts, 0.975));
    (m - q_hi * se, m - q_lo * se)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::rng::{seeded_stream, uniform_f32};

    #[test]
    fn the_t_interval_by_hand() {
        // n = 4, mean 2.5, s = sqrt(5/3), t(0.975, 3) = 3.182446305.
        let (lo, hi) = MeanInterval::StudentT.interval(&[1.0, 2.0, 3.0, 4.0], 0, &mut seeded_stream(0, 0, 0));
        let half = 3.182446305 * (5.0f64 / 3.0).sqrt() / 2.0;
        assert!(
            (lo - (2.5 - half)).abs() < 1e-8 && (hi - (2.5 + half)).abs() < 1e-8,
            "{lo} {hi}"
        );
    }

    #[test]
    fn every_method_brackets_the_mean_of_ordinary_data_and_is_reproducible() {
        let mut rng = seeded_stream(3, 4, 5);
        let xs: Vec<f64> = (0..10).map(|_| f64::from(uniform_f32(&mut rng))).collect();
        let m = mean(&xs);
        for method in MeanInterval::ALL {
            let a = method.interval(&xs, 2000, &mut seeded_stream(1, 2, 3));
            assert_eq!(a, method.interval(&xs, 2000, &mut seeded_stream(1, 2, 3)), "{method:?}");
            assert!(a.0 < m && m < a.1, "{method:?}: {a:?} around {m}");
        }
        // Constant data: a zero-width interval, never NaN.
        for method in MeanInterval::ALL {
            assert_eq!(
                method.interval(&[0.5; 6], 500, &mut seeded_stream(0, 0, 0)),
                (0.5, 0.5),
                "{method:?}"
            );
        }
    }

    #[test]
    fn the_percentile_bootstrap_is_rgoal_0_1s_interval_bit_for_bit() {
        let xs = [0.01, 0.02, 0.015, 0.03, 0.011];
        let (lo, hi) = percentile_bootstrap(&xs, 1000, &mut seeded_stream(7, 7, 7));
        assert_eq!((lo.to_bits(), hi.to_bits()), {
            let mut rng = seeded_stream(7, 7, 7);
            let mut means: Vec<f64> = (0..1000).map(|_| resample_mean(&xs, &mut rng)).collect();
            means.sort_by(f64::total_cmp);
            (quantile(&means, 0.025).to_bits(), quantile(&means, 0.975).to_bits())
        });
    }
}
