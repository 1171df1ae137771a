//! The statistics rliable made standard for comparing RL settings over few seeds (Agarwal et al.,
//! NeurIPS 2021): the interquartile mean, intervals by a stratified bootstrap, and the probability of
//! improvement. Their coverage is measured beside the mean's (`tests/it/coverage.rs`).

use rand_xoshiro::Xoshiro256PlusPlus;

use super::quantile;
use crate::base::rng::uniform_below;

/// The interquartile mean: the mean of the middle half of the values, after dropping floor(n / 4) from
/// each end (as rliable, through `scipy.stats.trim_mean(x, 0.25)`). Below 4 values it is the mean.
pub fn iqm(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let cut = sorted.len() / 4;
    let middle = &sorted[cut..sorted.len() - cut];
    middle.iter().sum::<f64>() / middle.len() as f64
}

/// The probability that a score of `x` beats a score of `y`: P(X > Y) + P(X = Y) / 2 over all pairs
/// (the Mann-Whitney U statistic over n m), by ranks: `y` sorted once, and each score of `x` placed in
/// it by two binary searches, so O((n + m) log m) rather than n m comparisons (2 x 2,500 runs: 6.25
/// million pairs). The count of wins and half-wins is a sum of halves, exact in f64, so it equals the
/// pairwise count bit for bit (tested).
pub fn probability_of_improvement(x: &[f64], y: &[f64]) -> f64 {
    let mut sorted = y.to_vec();
    sorted.sort_by(f64::total_cmp);
    let mut wins = 0.0;
    for &a in x {
        let below = sorted.partition_point(|&b| b < a);
        let up_to = sorted.partition_point(|&b| b <= a);
        wins += below as f64 + 0.5 * (up_to - below) as f64;
    }
    wins / (x.len() * y.len()) as f64
}

/// The 95% percentile interval of `stat` over `strata` by the stratified bootstrap: each resample draws,
/// within every stratum (a task, a map, a setting), as many values as it has, with replacement, and
/// `stat` sees the resampled strata together.
pub fn stratified_bootstrap(
    strata: &[&[f64]],
    stat: impl Fn(&[Vec<f64>]) -> f64,
    resamples: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> (f64, f64) {
    let mut stats: Vec<f64> = (0..resamples)
        .map(|_| {
            let drawn: Vec<Vec<f64>> = strata
                .iter()
                .map(|s| {
                    (0..s.len())
                        .map(|_| s[uniform_below(rng, s.len() as u32) as usize])
                        .collect()
                })
                .collect();
            stat(&drawn)
        })
        .collect();
    stats.sort_by(f64::total_cmp);
    (quantile(&stats, 0.025), quantile(&stats, 0.975))
}

/// A cluster of a [`nested_bootstrap`]: its cells, each cell its samples (say a map's strata, each with
/// the runs of two settings).
pub(crate) type Cluster<'a> = Vec<Vec<&'a [f64]>>;

/// The 95% percentile interval of `stat` by a two-level (nested) bootstrap, for data whose units of
/// replication are clusters (generated maps, which are draws of a layout generator) of cells of runs:
/// each resample draws, within every class (maps of one size, say), as many clusters as the class has,
/// with replacement; then, within every cell of every drawn cluster, each sample's values with
/// replacement. `stat` sees the drawn cells, a cluster drawn twice giving its cells twice. Resampling
/// the clusters first carries the between-cluster variance into the interval, which a resample of runs
/// alone treats as fixed (Davison and Hinkley 1997, section 3.8; Field and Welsh 2007).
///
/// A class of one cluster draws no cluster, so classes of one cluster each are the stratified bootstrap.
pub fn nested_bootstrap(
    classes: &[Vec<Cluster<'_>>],
    stat: impl Fn(&[Vec<Vec<f64>>]) -> f64,
    resamples: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> (f64, f64) {
    let mut stats = nested_bootstrap_draws(classes, stat, resamples, rng);
    stats.sort_by(f64::total_cmp);
    (quantile(&stats, 0.025), quantile(&stats, 0.975))
}

/// The resampled values of `stat` that [`nested_bootstrap`] takes its percentiles of, in the order they
/// were drawn: for a statistic of two independent estimates (a difference of two effects on disjoint
/// runs), the i-th draws of their own streams are a draw of both.
pub fn nested_bootstrap_draws(
    classes: &[Vec<Cluster<'_>>],
    stat: impl Fn(&[Vec<Vec<f64>>]) -> f64,
    resamples: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> Vec<f64> {
    (0..resamples)
        .map(|_| {
            let mut drawn: Vec<Vec<Vec<f64>>> = Vec::new();
            for class in classes {
                for _ in 0..class.len() {
                    let cluster = match class.len() {
                        1 => &class[0],
                        n => &class[uniform_below(rng, n as u32) as usize],
                    };
                    for cell in cluster {
                        drawn.push(
                            cell.iter()
                                .map(|s| {
                                    (0..s.len())
                                        .map(|_| s[uniform_below(rng, s.len() as u32) as usize])
                                        .collect()
                                })
                                .collect(),
                        );
                    }
                }
            }
            stat(&drawn)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::base::rng::seeded_stream;

    /// The definition, pair by pair.
    fn pairwise(x: &[f64], y: &[f64]) -> f64 {
        let mut wins = 0.0;
        for a in x {
            for b in y {
                wins += if a > b {
                    1.0
                } else if a == b {
                    0.5
                } else {
                    0.0
                };
            }
        }
        wins / (x.len() * y.len()) as f64
    }

    /// By ranks, bit for bit the pairwise count, on random data with many ties (scores on a coarse
    /// grid, as episode counts are), signed zeros among them, and on continuous data.
    #[test]
    fn probability_of_improvement_by_ranks_equals_the_pairwise_count() {
        let mut rng = seeded_stream(7, 7, 7);
        for trial in 0..300u64 {
            let (n, m) = (
                1 + uniform_below(&mut rng, 60) as usize,
                1 + uniform_below(&mut rng, 60) as usize,
            );
            let draw = |rng: &mut Xoshiro256PlusPlus| match trial % 3 {
                0 => uniform_below(rng, 7) as f64 * 0.25,
                1 => [-0.0, 0.0, 1.0][uniform_below(rng, 3) as usize],
                _ => uniform_below(rng, 1 << 30) as f64 / 7.0,
            };
            let x: Vec<f64> = (0..n).map(|_| draw(&mut rng)).collect();
            let y: Vec<f64> = (0..m).map(|_| draw(&mut rng)).collect();
            assert_eq!(
                probability_of_improvement(&x, &y).to_bits(),
                pairwise(&x, &y).to_bits(),
                "{x:?} {y:?}"
            );
        }
    }

    #[test]
    fn iqm_and_probability_of_improvement_by_hand() {
        assert_eq!(iqm(&[1.0, 2.0, 3.0]), 2.0);
        // 8 values: drop 2 from each end (-50, 1 and 6, 100), the mean of 2, 3, 4, 5.
        assert_eq!(iqm(&[100.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, -50.0]), 3.5);
        assert_eq!(
            probability_of_improvement(&[2.0, 3.0], &[1.0, 2.0]),
            (1.0 + 0.5 + 1.0 + 1.0) / 4.0
        );
        assert_eq!(probability_of_improvement(&[1.0], &[1.0]), 0.5);
    }

    #[test]
    fn the_stratified_bootstrap_resamples_within_strata() {
        // Two strata of constants: every resample keeps each stratum's value, so the pooled mean is fixed.
        let (a, b) = ([1.0; 3], [3.0; 5]);
        let pooled = |s: &[Vec<f64>]| s.iter().flatten().sum::<f64>() / 8.0;
        let (lo, hi) = stratified_bootstrap(&[&a, &b], pooled, 500, &mut seeded_stream(1, 1, 1));
        assert_eq!((lo, hi), (18.0 / 8.0, 18.0 / 8.0));
        let x = [0.1, 0.4, 0.2, 0.3, 0.5];
        let (lo, hi) = stratified_bootstrap(&[&x], |s| iqm(&s[0]), 2000, &mut seeded_stream(2, 2, 2));
        assert!(lo < iqm(&x) && iqm(&x) < hi, "{lo} {hi}");
    }
    #[test]
    fn nested_bootstrap_of_single_clusters_is_the_stratified_bootstrap() {
        let mut rng = seeded_stream(5, 0, 0);
        let strata: Vec<Vec<f64>> = (0..4)
            .map(|k| {
                (0..7 + k)
                    .map(|_| f64::from(crate::base::rng::uniform_f32(&mut rng)))
                    .collect()
            })
            .collect();
        let slices: Vec<&[f64]> = strata.iter().map(|s| s.as_slice()).collect();
        let classes: Vec<Vec<Cluster>> = slices.iter().map(|s| vec![vec![vec![*s]]]).collect();
        let flat = |cells: &[Vec<f64>]| iqm(&cells.iter().flatten().copied().collect::<Vec<_>>());
        let a = stratified_bootstrap(&slices, flat, 500, &mut seeded_stream(1, 1, 1));
        let b = nested_bootstrap(
            &classes,
            |c| flat(&c.iter().map(|cell| cell[0].clone()).collect::<Vec<_>>()),
            500,
            &mut seeded_stream(1, 1, 1),
        );
        assert_eq!(a, b);
    }

    #[test]
    fn nested_bootstrap_widens_with_the_spread_between_clusters() {
        // Three clusters of 20 runs: the runs agree within a cluster, the clusters differ. Resampling runs
        // alone sees no spread; resampling clusters sees it.
        let clusters: Vec<Vec<f64>> = [1.0, 2.0, 3.0].iter().map(|&c| vec![c; 20]).collect();
        let within: Vec<Vec<Cluster>> = clusters.iter().map(|c| vec![vec![vec![c.as_slice()]]]).collect();
        let across: Vec<Vec<Cluster>> = vec![clusters.iter().map(|c| vec![vec![c.as_slice()]]).collect()];
        let mean_of = |c: &[Vec<Vec<f64>>]| {
            let all: Vec<f64> = c.iter().flat_map(|cell| cell[0].iter().copied()).collect();
            all.iter().sum::<f64>() / all.len() as f64
        };
        assert_eq!(
            nested_bootstrap(&within, mean_of, 400, &mut seeded_stream(2, 0, 0)),
            (2.0, 2.0)
        );
        let (lo, hi) = nested_bootstrap(&across, mean_of, 400, &mut seeded_stream(2, 0, 0));
        assert!(lo < 1.7 && hi > 2.3, "{lo} {hi}");
    }
}
