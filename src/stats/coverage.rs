//! Measuring what a "95%" interval covers. A method is run on many samples of n seeds whose truth is
//! known, and its coverage is the share of intervals that hold the truth. The samples come from known
//! populations ([`Population`]: normal, skewed, heavy-tailed, and a bimodal one like a learning curve's
//! transition window, where some seeds have converged and some have not), or from a large pool of real
//! runs whose mean stands for the truth (`coverage_from_pool`).

use rand_core::Rng;
use rand_xoshiro::Xoshiro256PlusPlus;

use super::interval::MeanInterval;
use super::mean;
use super::robust::{Cluster, iqm, nested_bootstrap, probability_of_improvement, stratified_bootstrap};
use crate::base::rng::uniform_below;

/// A population of per-seed scores with a known mean.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Population {
    /// N(0.05, 0.01^2).
    Normal,
    /// Log-normal, exp(N(0, 1)): skewed to the right.
    Skewed,
    /// Student's t with 3 degrees of freedom: heavy tails (finite variance).
    HeavyTailed,
    /// 70% N(0.06, 0.003^2) (seeds that converged) and 30% N(0.01, 0.003^2) (seeds that did not).
    Bimodal,
}

impl Population {
    /// Every population the coverage harness draws from.
    pub const ALL: [Population; 4] = [
        Population::Normal,
        Population::Skewed,
        Population::HeavyTailed,
        Population::Bimodal,
    ];

    /// Its name in the coverage tables.
    pub fn name(self) -> &'static str {
        match self {
            Population::Normal => "normal",
            Population::Skewed => "skewed (log-normal)",
            Population::HeavyTailed => "heavy-tailed (t, 3 df)",
            Population::Bimodal => "bimodal (70/30)",
        }
    }

    /// The population mean.
    pub fn mean(self) -> f64 {
        match self {
            Population::Normal => 0.05,
            Population::Skewed => 0.5f64.exp(),
            Population::HeavyTailed => 0.0,
            Population::Bimodal => 0.7 * 0.06 + 0.3 * 0.01,
        }
    }

    /// One score.
    pub fn draw(self, rng: &mut Xoshiro256PlusPlus) -> f64 {
        match self {
            Population::Normal => 0.05 + 0.01 * normal(rng),
            Population::Skewed => normal(rng).exp(),
            Population::HeavyTailed => {
                let chi2: f64 = (0..3).map(|_| normal(rng).powi(2)).sum();
                normal(rng) / (chi2 / 3.0).sqrt()
            }
            Population::Bimodal => {
                if uniform(rng) < 0.7 {
                    0.06 + 0.003 * normal(rng)
                } else {
                    0.01 + 0.003 * normal(rng)
                }
            }
        }
    }
}

/// A uniform f64 in (0, 1) with 53 random bits.
fn uniform(rng: &mut Xoshiro256PlusPlus) -> f64 {
    ((rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

/// A standard normal draw (Box-Muller).
fn normal(rng: &mut Xoshiro256PlusPlus) -> f64 {
    let (u, v) = (uniform(rng), uniform(rng));
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

/// The share of `replications` intervals that hold `truth`, each made by `interval` from fresh draws.
fn share_holding(
    truth: f64,
    replications: usize,
    rng: &mut Xoshiro256PlusPlus,
    mut interval: impl FnMut(&mut Xoshiro256PlusPlus) -> (f64, f64),
) -> f64 {
    let held = (0..replications)
        .filter(|_| {
            let (lo, hi) = interval(rng);
            lo <= truth && truth <= hi
        })
        .count();
    held as f64 / replications as f64
}

/// The share of `replications` samples of `n` draws from `population` whose `method` interval holds the
/// population mean.
pub fn coverage(
    method: MeanInterval,
    population: Population,
    n: usize,
    replications: usize,
    resamples: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> f64 {
    share_holding(population.mean(), replications, rng, |rng| {
        let sample: Vec<f64> = (0..n).map(|_| population.draw(rng)).collect();
        method.interval(&sample, resamples, rng)
    })
}

/// `n` of the `pool`'s values drawn without replacement.
fn subset(pool: &[f64], n: usize, rng: &mut Xoshiro256PlusPlus) -> Vec<f64> {
    let mut idx: Vec<usize> = (0..pool.len()).collect();
    for i in 0..n {
        let j = i + uniform_below(rng, (pool.len() - i) as u32) as usize;
        idx.swap(i, j);
    }
    idx[..n].iter().map(|&i| pool[i]).collect()
}

/// The coverage of `method` on real runs: `pool` holds one score per seed of a large sweep, its mean
/// stands for the truth, and `replications` subsets of `n` seeds (without replacement) are drawn.
pub(crate) fn coverage_from_pool(
    method: MeanInterval,
    pool: &[f64],
    n: usize,
    replications: usize,
    resamples: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> f64 {
    share_holding(mean(pool), replications, rng, |rng| {
        method.interval(&subset(pool, n, rng), resamples, rng)
    })
}

/// The population's interquartile mean, from `draws` draws.
fn population_iqm(population: Population, draws: usize, rng: &mut Xoshiro256PlusPlus) -> f64 {
    iqm(&(0..draws).map(|_| population.draw(rng)).collect::<Vec<_>>())
}

/// The coverage of the IQM's stratified-bootstrap interval (rliable's) on samples of `n` draws; the
/// population IQM is estimated from a million draws.
pub fn iqm_coverage(
    population: Population,
    n: usize,
    replications: usize,
    resamples: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> f64 {
    let truth = population_iqm(population, 1_000_000, rng);
    share_holding(truth, replications, rng, |rng| {
        let sample: Vec<f64> = (0..n).map(|_| population.draw(rng)).collect();
        stratified_bootstrap(&[&sample], |s| iqm(&s[0]), resamples, rng)
    })
}

/// The coverage of the probability of improvement's stratified-bootstrap interval (rliable's): setting
/// X is the population shifted up by `shift` standard units of its spread, Y the population itself, n
/// seeds each; the true P(X > Y) is estimated from a million pairs.
pub fn improvement_coverage(
    population: Population,
    shift: f64,
    n: usize,
    replications: usize,
    resamples: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> f64 {
    let spread = match population {
        Population::Normal => 0.01,
        Population::Bimodal => 0.02,
        _ => 1.0,
    };
    let up = shift * spread;
    let pairs = 1_000_000;
    let truth = (0..pairs)
        .filter(|_| population.draw(rng) + up > population.draw(rng))
        .count() as f64
        / pairs as f64;
    share_holding(truth, replications, rng, |rng| {
        let x: Vec<f64> = (0..n).map(|_| population.draw(rng) + up).collect();
        let y: Vec<f64> = (0..n).map(|_| population.draw(rng)).collect();
        stratified_bootstrap(&[&x, &y], |s| probability_of_improvement(&s[0], &s[1]), resamples, rng)
    })
}

/// A study over generated layouts, as a population: each of `maps` layouts has its own level, N(0.05,
/// 0.01^2), and its own effect of the setting compared, N(0.01, sd^2) with `sd` the layout SD (the
/// benefit of calls differs from maze to maze); a seed scores its layout's level (plus its effect, for
/// the setting) plus N(0, 0.01^2), the seed SD. The truth is the mean effect over layouts, 0.01 (and the
/// ratio of the mean scores, 0.06 / 0.05).
pub const LAYOUT_EFFECT: f64 = 0.01;

/// The seed SD of the layout study.
pub const SEED_SD: f64 = 0.01;

/// What an interval over layouts is computed by, in the coverage tables.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum LayoutMethod {
    /// Student's t on the layout means (a difference: on the layouts' differences), df = M - 1.
    LayoutT,
    /// The two-level bootstrap: layouts, then seeds within them.
    TwoLevelBootstrap,
    /// The stratified bootstrap with the layouts fixed: seeds within each (it answers "on these layouts").
    Fixed,
}

impl LayoutMethod {
    /// Every method measured.
    pub const ALL: [LayoutMethod; 3] = [
        LayoutMethod::LayoutT,
        LayoutMethod::TwoLevelBootstrap,
        LayoutMethod::Fixed,
    ];

    /// Its name in the coverage tables.
    pub fn name(self) -> &'static str {
        match self {
            LayoutMethod::LayoutT => "t on the layout means (df = M - 1)",
            LayoutMethod::TwoLevelBootstrap => "two-level bootstrap (maps, then seeds)",
            LayoutMethod::Fixed => "stratified bootstrap (maps fixed)",
        }
    }
}

/// The coverage of the interval of a difference of means (a setting against a baseline, `n` seeds of
/// each on each of `maps` layouts whose effects have SD `layout_sd`) by `method`. Only the layout-level
/// methods answer the mean over layouts; the fixed one answers "on these layouts".
pub fn layout_coverage(
    method: LayoutMethod,
    maps: usize,
    n: usize,
    layout_sd: f64,
    replications: usize,
    resamples: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> f64 {
    share_holding(LAYOUT_EFFECT, replications, rng, |rng| {
        let samples = layout_samples(maps, n, layout_sd, rng);
        match method {
            LayoutMethod::LayoutT => {
                let (x, y) = layout_means(&samples);
                super::layouts::layout_difference(&[x], &[y], true).1
            }
            _ => {
                let clusters: Vec<Cluster> = samples
                    .iter()
                    .map(|(x, y)| vec![vec![x.as_slice(), y.as_slice()]])
                    .collect();
                let classes: Vec<Vec<Cluster>> = if method == LayoutMethod::TwoLevelBootstrap {
                    vec![clusters]
                } else {
                    clusters.into_iter().map(|c| vec![c]).collect()
                };
                let difference = |cells: &[Vec<Vec<f64>>]| {
                    let side = |k: usize| mean(&cells.iter().flat_map(|c| c[k].iter().copied()).collect::<Vec<_>>());
                    side(0) - side(1)
                };
                nested_bootstrap(&classes, difference, resamples, rng)
            }
        }
    })
}

/// The coverage of the interval of the ratio over layouts (the geometric mean of each layout's ratio of
/// the two settings' mean scores, t on the log ratios) on the population of [`layout_coverage`]: the
/// truth is the population's geometric mean of a layout's true ratio, exp(E[log((level + effect) /
/// level)]), from a million layouts.
pub fn layout_ratio_coverage(
    maps: usize,
    n: usize,
    layout_sd: f64,
    replications: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> f64 {
    let draws = 1_000_000;
    let log_mean = (0..draws)
        .map(|_| {
            let level = 0.05 + 0.01 * normal(rng);
            let effect = LAYOUT_EFFECT + layout_sd * normal(rng);
            ((level + effect) / level).ln()
        })
        .filter(|v| v.is_finite())
        .sum::<f64>()
        / draws as f64;
    share_holding(log_mean.exp(), replications, rng, |rng| {
        let (x, y) = layout_means(&layout_samples(maps, n, layout_sd, rng));
        super::layouts::layout_log_ratio(&[x], &[y], true).1
    })
}

/// `maps` layouts of the layout study: each one's `n` seeds with the setting and `n` without.
fn layout_samples(maps: usize, n: usize, layout_sd: f64, rng: &mut Xoshiro256PlusPlus) -> Vec<(Vec<f64>, Vec<f64>)> {
    (0..maps)
        .map(|_| {
            let level = 0.05 + 0.01 * normal(rng);
            let effect = LAYOUT_EFFECT + layout_sd * normal(rng);
            let x = (0..n).map(|_| level + effect + SEED_SD * normal(rng)).collect();
            let y = (0..n).map(|_| level + SEED_SD * normal(rng)).collect();
            (x, y)
        })
        .collect()
}

/// Each layout's mean of each side.
fn layout_means(samples: &[(Vec<f64>, Vec<f64>)]) -> (Vec<f64>, Vec<f64>) {
    samples.iter().map(|(x, y)| (mean(x), mean(y))).unzip()
}
