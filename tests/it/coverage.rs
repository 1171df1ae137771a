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

/// Over generated layouts whose effect differs from layout to layout, Student's t on the layout means
/// holds its level from 3 layouts on, at every layout/seed spread; the two-level bootstrap of a handful
/// of layouts does not (its percentiles of M values are too narrow); and resampling seeds within fixed
/// maps is far below, worse with more seeds (it measures "on these layouts" ever more precisely).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release --test it coverage::")]
fn over_a_handful_of_layouts_t_on_the_layout_means_holds_and_the_bootstraps_do_not() {
    use rgoal::stats::coverage::{LayoutMethod, SEED_SD, layout_coverage};
    let cov = |method, maps, n: usize, ratio: f64| {
        layout_coverage(
            method,
            maps,
            n,
            ratio * SEED_SD,
            REPLICATIONS,
            RESAMPLES,
            &mut rgoal::base::rng::seeded_stream(16, (maps * 100 + n) as u64, (ratio * 4.0) as u64),
        )
    };
    for maps in [3, 4, 6] {
        for ratio in [0.25, 4.0] {
            let t = cov(LayoutMethod::LayoutT, maps, 5, ratio);
            assert!(holds(t), "t on {maps} layout means, layout SD {ratio} x seed SD: {t}");
        }
    }
    for maps in [3, 4] {
        let b = cov(LayoutMethod::TwoLevelBootstrap, maps, 5, 4.0);
        assert!(b < 0.90, "the two-level bootstrap of {maps} layouts covered {b}");
    }
    for n in [3, 10] {
        let fixed = cov(LayoutMethod::Fixed, 5, n, 1.0);
        assert!(fixed <= 0.85, "n {n}: fixed {fixed}");
    }
    assert!(
        cov(LayoutMethod::Fixed, 5, 30, 1.0) < cov(LayoutMethod::Fixed, 5, 3, 1.0),
        "fixed maps get worse with more seeds"
    );
}

/// The study the issue measured: a known effect over M = 4 layouts x 5 seeds whose effect varies by
/// layout with 4 times the seeds' spread. `rgoal compare --maps replicates --json` covers the true
/// effect 93-97% of the time (the two-level bootstrap it used before covered 81%). Each replication is a
/// `metrics.csv` written as a sweep writes it, read by the binary.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release --test it coverage::")]
fn compare_over_four_layouts_of_five_seeds_covers_the_true_effect() {
    use rgoal::base::rng::{seeded_stream, uniform_f32};
    let dir = tempfile::tempdir().unwrap();
    let (_template_dir, template) = crate::common::small_sweep();
    let text = std::fs::read_to_string(template.join("metrics.csv")).unwrap();
    let header = text.lines().next().unwrap().to_string();
    let columns: Vec<&str> = header.split(',').collect();
    let at = |name: &str| columns.iter().position(|c| *c == name).unwrap();
    let row: Vec<String> = text.lines().nth(1).unwrap().split(',').map(str::to_string).collect();
    let (maps, seeds, effect, seed_sd) = (4, 5, 0.01, 0.002);
    let layout_sd = 4.0 * seed_sd;
    let normal = |rng: &mut rand_xoshiro::Xoshiro256PlusPlus| {
        // Box-Muller from the stream's uniforms.
        let (u, v) = (f64::from(uniform_f32(rng)).max(1e-12), f64::from(uniform_f32(rng)));
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    };
    let replications = 1000;
    let mut held = 0;
    for k in 0..replications {
        let mut rng = seeded_stream(33, k, 0);
        let mut lines = vec![header.clone()];
        let mut id = 0;
        for m in 0..maps {
            let level = 0.05 + 0.01 * normal(&mut rng);
            let own = effect + layout_sd * normal(&mut rng);
            for depth in [0, 4] {
                for seed in 0..seeds {
                    let score = level + if depth == 4 { own } else { 0.0 } + seed_sd * normal(&mut rng);
                    let mut r = row.clone();
                    r[at("run_id")] = id.to_string();
                    r[at("map")] = format!("layout-{m}.txt");
                    r[at("depth")] = depth.to_string();
                    r[at("seed")] = seed.to_string();
                    r[at("final")] = format!("{:.6}", score.max(0.0));
                    r[at("normalized_final")] = String::new();
                    lines.push(r.join(","));
                    id += 1;
                }
            }
        }
        let d = dir.path().join(format!("r{k}"));
        std::fs::create_dir(&d).unwrap();
        std::fs::write(d.join("metrics.csv"), lines.join("\n") + "\n").unwrap();
        let out = crate::common::rgoal()
            .args([
                "compare",
                d.to_str().unwrap(),
                "--by",
                "depth",
                "--maps",
                "replicates",
                "--json",
            ])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let e = &v["values"][1]["difference"];
        let (lo, hi) = (e["low"].as_f64().unwrap(), e["high"].as_f64().unwrap());
        held += usize::from(lo <= effect && effect <= hi);
        if k == 0 {
            assert_eq!(v["values"][1]["layouts"], 4);
            assert!(v["method"].as_str().unwrap().contains("4 layouts x 5 seeds"), "{v}");
        }
        std::fs::remove_dir_all(&d).unwrap();
    }
    let c = held as f64 / replications as f64;
    eprintln!("compare --maps replicates covered the true effect {c} of the time (4 layouts x 5 seeds)");
    assert!(
        (0.93..=0.97).contains(&c),
        "compare covered the true effect {c} of the time"
    );
}
