//! Statistics over seeds: the mean with its 95% intervals (`interval`), the robust statistics of
//! rliable (`robust`), intervals over layouts where maps are replicates (`layouts`), the statistic of
//! `summary.csv` (`window`), and the
//! distribution functions they need (`dist`). Pure functions of their
//! inputs and a seeded stream, so that every interval is reproducible.

pub mod coverage;
pub(crate) mod dist;
pub(crate) mod interval;
pub mod layouts;
pub(crate) mod robust;
pub mod window;

pub use interval::{MeanInterval, percentile_bootstrap, std_dev};
pub use robust::{iqm, nested_bootstrap, nested_bootstrap_draws, probability_of_improvement, stratified_bootstrap};

/// The mean of `values` (NaN for none).
pub fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

/// The `q` quantile of sorted `xs` by linear interpolation (Hyndman and Fan's type 7, as R and numpy).
pub(crate) fn quantile(xs: &[f64], q: f64) -> f64 {
    let h = (xs.len() - 1) as f64 * q;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    // Equal neighbours are the quantile (also infinite ones, where interpolating would give NaN).
    if xs[lo] == xs[hi] {
        return xs[lo];
    }
    xs[lo] + (h - lo as f64) * (xs[hi] - xs[lo])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::rng::{seeded_stream, uniform_f32};
    use crate::stats::interval::percentile_bootstrap;

    fn sample(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = seeded_stream(seed, 0, 0);
        (0..n).map(|_| f64::from(uniform_f32(&mut rng))).collect()
    }

    #[test]
    fn interval_contains_the_mean() {
        for n in [2, 5, 10, 50] {
            let xs = sample(n, n as u64);
            let (lo, hi) = percentile_bootstrap(&xs, 1000, &mut seeded_stream(1, 2, 3));
            let m = mean(&xs);
            assert!(lo <= m && m <= hi, "n {n}: {lo} <= {m} <= {hi}");
        }
    }

    #[test]
    fn interval_narrows_with_n() {
        let width = |n| {
            let (lo, hi) = percentile_bootstrap(&sample(n, 9), 2000, &mut seeded_stream(1, 2, 3));
            hi - lo
        };
        let (w10, w100, w1000) = (width(10), width(100), width(1000));
        assert!(w10 > w100 && w100 > w1000, "{w10} {w100} {w1000}");
        // About 1/sqrt(n): 10x the data, about a third of the width.
        assert!(w100 / w1000 > 2.0 && w100 / w1000 < 4.5);
    }

    #[test]
    fn fixed_seed_gives_a_fixed_result() {
        let xs = [0.01, 0.02, 0.015, 0.03, 0.011];
        let a = percentile_bootstrap(&xs, 1000, &mut seeded_stream(7, 7, 7));
        let b = percentile_bootstrap(&xs, 1000, &mut seeded_stream(7, 7, 7));
        assert_eq!(a, b);
        let (lo, hi) = a;
        assert!(lo >= 0.01 && hi <= 0.03 && lo < hi);
    }

    #[test]
    fn constant_data_and_single_values() {
        assert_eq!(
            percentile_bootstrap(&[0.5; 8], 100, &mut seeded_stream(0, 0, 0)),
            (0.5, 0.5)
        );
        assert_eq!(
            percentile_bootstrap(&[0.25], 100, &mut seeded_stream(0, 0, 0)),
            (0.25, 0.25)
        );
        assert_eq!(quantile(&[0.0, 1.0, 2.0, 3.0], 0.5), 1.5);
        let inf = f64::INFINITY;
        assert_eq!(quantile(&[-inf, -inf, 0.0, inf, inf], 0.1), -inf);
        assert_eq!(quantile(&[-inf, -inf, 0.0, inf, inf], 0.9), inf);
    }
}
