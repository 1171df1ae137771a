//! The coverage of rgoal's "95%" intervals, measured on simulated seeds from known populations with a
//! fixed seed (so the numbers are the same on every run): the chosen interval holds its level where the
//! README says it does, and the test also sees the failures it must see (the percentile bootstrap too
//! narrow at small n, nothing holding at n = 3 on bimodal seeds), so it cannot pass by accident.
//! About 15 s in release; in a debug build it is skipped. Run it with:
//!     cargo test --release --test it coverage::

use rgoal::base::rng::seeded_stream;
use rgoal::stats::MeanInterval;
use rgoal::stats::coverage::{Population, coverage, improvement_coverage, iqm_coverage};

const REPLICATIONS: usize = 1500;
const RESAMPLES: usize = 500;

fn mean_cov(method: MeanInterval, population: Population, n: usize) -> f64 {
    let mut rng = seeded_stream(16, n as u64, population as u64 * 8 + method as u64);
    coverage(method, population, n, REPLICATIONS, RESAMPLES, &mut rng)
}

/// Within 2.5 points of 95% (the standard error of 1,500 replications is 0.56 points).
fn holds(c: f64) -> bool {
    (0.925..=0.975).contains(&c)
}

#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release --test it coverage::")]
fn the_chosen_interval_holds_where_the_readme_says_and_the_failures_are_seen() {
    let t = MeanInterval::StudentT;
    assert_eq!(MeanInterval::CHOSEN, t);
    for n in [3, 5, 10, 30] {
        for p in [Population::Normal, Population::HeavyTailed] {
            let c = mean_cov(t, p, n);
            assert!(holds(c), "t-interval, {}, n = {n}: {c}", p.name());
        }
    }
    // Bimodal seeds (a learning curve's transition window): from n = 10 on, which is where the figures
    // stop calling the bands indicative.
    assert_eq!(t.holds_from(), 10);
    for n in [10, 30] {
        let c = mean_cov(t, Population::Bimodal, n);
        assert!(holds(c), "t-interval, bimodal, n = {n}: {c}");
    }
    let c = mean_cov(t, Population::Bimodal, 3);
    assert!(
        c < 0.80,
        "nothing holds at n = 3 on bimodal seeds, but the t-interval covered {c}"
    );
    // Skewed seeds: no method of the mean holds below 30; the t-interval stays within 15 points.
    for n in [3, 30] {
        let c = mean_cov(t, Population::Skewed, n);
        assert!((0.78..0.92).contains(&c), "t-interval, skewed, n = {n}: {c}");
    }
}

#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release --test it coverage::")]
fn the_percentile_bootstrap_is_too_narrow_at_small_n_as_rgoal_0_1_reported_it() {
    let b = MeanInterval::PercentileBootstrap;
    for (n, below) in [(3, 0.80), (5, 0.88), (10, 0.925)] {
        let c = mean_cov(b, Population::Normal, n);
        assert!(
            c < below,
            "percentile bootstrap, normal, n = {n}: {c} (expected below {below})"
        );
    }
    assert!(mean_cov(b, Population::Normal, 30) > 0.91);
    // BCa does not rescue it at small n; the bootstrap-t holds from 5 seeds on normal data.
    assert!(mean_cov(MeanInterval::Bca, Population::Normal, 3) < 0.80);
    for n in [5, 10, 30] {
        let c = mean_cov(MeanInterval::StudentizedBootstrap, Population::Normal, n);
        assert!(holds(c), "bootstrap-t, normal, n = {n}: {c}");
    }
}

#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release --test it coverage::")]
fn iqm_and_probability_of_improvement_hold_from_ten_seeds_and_not_at_three() {
    for p in [Population::Normal, Population::HeavyTailed, Population::Skewed] {
        let seed = |n: usize| seeded_stream(17, n as u64, p as u64);
        for n in [10, 30] {
            let c = iqm_coverage(p, n, REPLICATIONS, RESAMPLES, &mut seed(n));
            assert!((0.915..=0.975).contains(&c), "IQM, {}, n = {n}: {c}", p.name());
            let c = improvement_coverage(p, 1.0, n, REPLICATIONS, RESAMPLES, &mut seed(n));
            assert!(
                (0.90..=0.975).contains(&c),
                "P(improvement), {}, n = {n}: {c}",
                p.name()
            );
        }
        let c = iqm_coverage(p, 3, REPLICATIONS, RESAMPLES, &mut seed(3));
        assert!(c < 0.85, "IQM at n = 3 covered {c}: the README says it does not hold");
    }
}

/// Over generated layouts whose effect differs from layout to layout, the two-level bootstrap (maps as
/// replicates) holds its level at the seed counts people use; resampling seeds within fixed maps does
/// not, and gets worse with more seeds (it measures "on these five layouts" ever more precisely).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release --test it coverage::")]
fn maps_as_replicates_cover_the_mean_effect_over_layouts_and_fixed_maps_do_not() {
    use rgoal::stats::coverage::layout_coverage;
    let cov = |n, nested| {
        layout_coverage(
            n,
            5,
            nested,
            REPLICATIONS,
            RESAMPLES,
            &mut rgoal::base::rng::seeded_stream(16, n as u64, 9),
        )
    };
    for n in [3, 10] {
        let (two_level, fixed) = (cov(n, true), cov(n, false));
        assert!(two_level >= 0.92, "n {n}: two-level {two_level}");
        assert!(fixed <= 0.85, "n {n}: fixed {fixed}");
    }
    assert!(cov(30, false) < cov(3, false), "fixed maps get worse with more seeds");
}
