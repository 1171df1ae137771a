//! `rgoal compare` on a metrics file whose IQM and probability of improvement are worked out by hand.

use rgoal::export::sweep::MetricsRow;
use rgoal::export::{ParamColumns, ParamLayout, csv_bytes};
use rgoal::run::{RunConfig, RunId, RunMetrics};

/// A sweep directory holding only `metrics.csv`: depth in {0, 4} x think in {0, 2}, with these finals.
fn metrics_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let cells: [(u32, u32, [f64; 4]); 4] = [
        (0, 0, [1.0, 2.0, 3.0, 4.0]),
        (0, 2, [1.0, 1.0, 1.0, 1.0]),
        (4, 0, [3.0, 4.0, 5.0, 6.0]),
        (4, 2, [2.0, 2.0, 2.0, 2.0]),
    ];
    let mut rows = Vec::new();
    for (depth, think, finals) in cells {
        let config = RunConfig {
            depth,
            think,
            ..RunConfig::default()
        };
        for (seed, f) in finals.into_iter().enumerate() {
            rows.push(MetricsRow {
                run_id: RunId(rows.len() as u64),
                params: ParamColumns::of("m.txt", &config),
                seed: seed as u64,
                near_pairs: None,
                metrics: RunMetrics {
                    final_: f,
                    auc: f / 2.0,
                    steps_to_half: None,
                    best_possible: Some(8.0),
                    normalized_final: Some(f / 8.0),
                    ..RunMetrics::default()
                },
            });
        }
    }
    std::fs::write(dir.path().join("metrics.csv"), csv_bytes(&rows, ParamLayout::PLAIN)).unwrap();
    dir
}

#[test]
fn compare_gives_the_hand_computed_iqm_and_probability_of_improvement() {
    let dir = metrics_dir();
    let out = crate::common::rgoal()
        .args(["compare", dir.path().to_str().unwrap(), "--by", "depth", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["baseline"], "0");
    assert_eq!(v["strata_axes"], serde_json::json!(["think"]));
    let (d0, d4) = (&v["values"][0], &v["values"][1]);
    // depth 0 pooled: 1 1 1 1 1 2 3 4: drop 2 from each end: mean of 1 1 1 2 = 1.25.
    assert_eq!(d0["iqm"], 1.25);
    assert_eq!(d0["mean"], 14.0 / 8.0);
    // depth 4 pooled: 2 2 2 2 3 4 5 6: the mean of 2 2 3 4 = 2.75.
    assert_eq!(d4["iqm"], 2.75);
    // P(depth 4 > depth 0): think 0: 14 of 16 pairs (ties half), think 2: all; the mean over strata.
    assert_eq!(d4["p_improvement"], (14.0 / 16.0 + 1.0) / 2.0);
    // The baseline is said to be one, and has no improvement, difference or ratio over itself.
    assert_eq!(d0["is_baseline"], true);
    assert!(d0["p_improvement"].is_null() && d0["difference"].is_null() && d0["ratio"].is_null());
    // The difference and the ratio of the means: 26 / 8 against 14 / 8.
    assert_eq!(d4["difference"]["estimate"], 26.0 / 8.0 - 14.0 / 8.0);
    assert_eq!(d4["ratio"]["estimate"], (26.0 / 8.0) / (14.0 / 8.0));
    for key in ["difference", "ratio"] {
        let e = &d4[key];
        let (lo, x, hi) = (
            e["low"].as_f64().unwrap(),
            e["estimate"].as_f64().unwrap(),
            e["high"].as_f64().unwrap(),
        );
        assert!(lo <= x && x <= hi, "{key}: {x} outside [{lo}, {hi}]");
    }
    let (lo, hi) = (d4["iqm_low"].as_f64().unwrap(), d4["iqm_high"].as_f64().unwrap());
    assert!(lo <= 2.75 && 2.75 <= hi && lo >= 2.0 && hi <= 6.0, "{lo} {hi}");
    // The constant stratum stays constant in every resample: P never falls below think 2's 1 / 2.
    assert!(d4["p_low"].as_f64().unwrap() >= 0.5);
    // Another baseline, another metric.
    let out = crate::common::rgoal()
        .args([
            "compare",
            dir.path().to_str().unwrap(),
            "--by",
            "depth",
            "--baseline",
            "4",
            "--metric",
            "normalized_final",
            "--json",
        ])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["values"][0]["p_improvement"], (2.0 / 16.0 + 0.0) / 2.0);
    assert_eq!(v["values"][1]["is_baseline"], true);
    assert_eq!(v["values"][1]["iqm"], 2.75 / 8.0);
    let refused = crate::common::refused;
    let d = dir.path().to_str().unwrap();
    refused(&["compare", d, "--by", "seedz"], "--by: unknown key");
    refused(&["compare", d, "--by", "alpha"], "--by: alpha takes one value");
    refused(
        &["compare", d, "--by", "depth", "--filter", "think=7"],
        "--filter: no run has think = 7",
    );
    refused(
        &["compare", d, "--by", "depth", "--within", "depth"],
        "--within: is the key compared",
    );
    refused(
        &["compare", d, "--by", "depth", "--baseline", "7"],
        "--baseline: depth has no value \"7\"",
    );
}

/// The library names a bad option by its name, not by the flag the command line gives it: the flag is
/// the command line's business (it prints `--by: unknown key`, above).
#[test]
fn a_study_names_a_bad_option_by_its_name_and_the_cli_by_its_flag() {
    use rgoal::analysis::StudyError;
    use rgoal::analysis::compare::{CompareOptions, compare};
    let dir = metrics_dir();
    let opts = CompareOptions {
        by: "seedz".into(),
        ..CompareOptions::default()
    };
    let Err(StudyError::Config(e)) = compare(dir.path(), &opts) else {
        panic!("an unknown key is refused")
    };
    assert_eq!((e.key.as_str(), e.option), ("by", true), "{e}");
    assert!(e.message.starts_with("unknown key \"seedz\""), "{e}");
    assert_eq!(e.options_as_flags().to_string().split(':').next(), Some("--by"));
}

#[test]
fn performance_profiles_are_the_fractions_of_runs_above_each_threshold() {
    use rgoal::analysis::compare::{CompareOptions, Metric, compare};
    let dir = metrics_dir();
    let opts = CompareOptions {
        by: "depth".into(),
        metric: Metric::Final,
        resamples: 200,
        ..CompareOptions::default()
    };
    let fig = compare(dir.path(), &opts).unwrap().profile_figure(200);
    assert_eq!(fig.series.len(), 2);
    // The thresholds run over the scores' range, from 1 to 6, in 100 steps: tau = 3.5 is point 50 (a
    // range from 0 left the curves at 1 over a sixth of the axis here, three quarters in a real study).
    let at = |s: usize, k: usize| fig.series[s].points[k];
    assert_eq!((at(0, 0).0, at(0, 0).1), (1.0, 3.0 / 8.0));
    assert_eq!((at(1, 0).0, at(1, 0).1), (1.0, 1.0));
    assert_eq!((at(0, 50).0, at(0, 50).1), (3.5, 1.0 / 8.0)); // depth 0: 1 1 1 1 1 2 3 4
    assert_eq!((at(1, 50).0, at(1, 50).1), (3.5, 3.0 / 8.0)); // depth 4: 2 2 2 2 3 4 5 6
    assert_eq!(at(1, 100).1, 0.0);
    for s in &fig.series {
        for &(_, p, lo, hi) in &s.points {
            assert!(lo <= p && p <= hi, "{p} outside [{lo}, {hi}]");
        }
    }
    // Through the binary: a PNG, an SVG that parses, and any other extension refused.
    let png = dir.path().join("profile.png");
    let svg = dir.path().join("profile.svg");
    for path in [&png, &svg] {
        crate::common::rgoal()
            .args(["compare", dir.path().to_str().unwrap(), "--by", "depth", "--plot"])
            .arg(path)
            .assert()
            .success();
    }
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    roxmltree::Document::parse(&std::fs::read_to_string(&svg).unwrap()).expect("the SVG parses as XML");
    let pdf = dir.path().join("profile.pdf");
    crate::common::refused(
        &[
            "compare",
            dir.path().to_str().unwrap(),
            "--by",
            "depth",
            "--plot",
            pdf.to_str().unwrap(),
        ],
        "--plot",
    );
    assert!(!pdf.exists());
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = crate::common::rgoal().args(args).arg("--json").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// `--within think` is one comparison per value of think, each equal to `--filter think=VALUE`.
#[test]
fn compare_within_a_key_is_the_comparison_of_each_of_its_values_filtered() {
    let dir = metrics_dir();
    let d = dir.path().to_str().unwrap();
    let within = json(&["compare", d, "--by", "depth", "--within", "think"]);
    assert_eq!(within["within"], serde_json::json!(["think"]));
    let groups = within["groups"].as_array().unwrap();
    assert_eq!(groups.len(), 2);
    for (g, think) in groups.iter().zip(["0", "2"]) {
        assert_eq!(g["value"], format!("think = {think}"));
        assert_eq!(g["within"], serde_json::json!([["think", think]]));
        let filtered = json(&["compare", d, "--by", "depth", "--filter", &format!("think={think}")]);
        assert_eq!(g["comparison"]["values"], filtered["values"]);
        assert_eq!(filtered["filters"], serde_json::json!([format!("think={think}")]));
    }
    // think = 0: depth 0 has 1 2 3 4, depth 4 has 3 4 5 6: 14 of 16 pairs (ties half).
    assert_eq!(groups[0]["comparison"]["values"][1]["p_improvement"], 14.0 / 16.0);
    // think = 2: 1 1 1 1 against 2 2 2 2, difference 1, ratio 2.
    let d4 = &groups[1]["comparison"]["values"][1];
    assert_eq!(
        (d4["difference"]["estimate"].clone(), d4["ratio"]["estimate"].clone()),
        (1.0.into(), 2.0.into())
    );
    // Constant runs give a constant resample: the intervals are points.
    assert_eq!(
        (d4["ratio"]["low"].clone(), d4["ratio"]["high"].clone()),
        (2.0.into(), 2.0.into())
    );
}

/// `steps_to_half` was refused ("lower-is-better and missing"). Runs that never reach half the best
/// score are censored at their budget: counted, ranked after every run that did (ties among themselves),
/// at the budget in the restricted mean, and the IQM is known only while they stay out of its middle half.
#[test]
fn compare_steps_to_half_treats_runs_that_never_reach_half_as_censored() {
    let dir = tempfile::tempdir().unwrap();
    // steps 1000; depth 0: 400 600 800 and one censored; depth 4: 200 300 and two censored.
    let cells: [(u32, [Option<u64>; 4]); 2] = [
        (0, [Some(400), Some(600), Some(800), None]),
        (4, [Some(200), Some(300), None, None]),
    ];
    let mut rows = Vec::new();
    for (depth, halves) in cells {
        let config = RunConfig {
            depth,
            steps: 1000,
            bin: 100,
            ..RunConfig::default()
        };
        for (seed, h) in halves.into_iter().enumerate() {
            rows.push(MetricsRow {
                run_id: RunId(rows.len() as u64),
                params: ParamColumns::of("m.txt", &config),
                seed: seed as u64,
                near_pairs: None,
                metrics: RunMetrics {
                    final_: 0.01,
                    auc: 0.01,
                    steps_to_half: h,
                    best_possible: None,
                    normalized_final: None,
                    ..RunMetrics::default()
                },
            });
        }
    }
    std::fs::write(dir.path().join("metrics.csv"), csv_bytes(&rows, ParamLayout::PLAIN)).unwrap();
    let v = json(&[
        "compare",
        dir.path().to_str().unwrap(),
        "--by",
        "depth",
        "--metric",
        "steps_to_half",
    ]);
    assert_eq!(v["lower_is_better"], true);
    let (d0, d4) = (&v["values"][0], &v["values"][1]);
    assert_eq!((d0["censored"].clone(), d4["censored"].clone()), (1.into(), 2.into()));
    // Restricted means: (400 + 600 + 800 + 1000) / 4 and (200 + 300 + 1000 + 1000) / 4.
    assert_eq!(d0["mean"], 700.0);
    assert_eq!(d4["mean"], 625.0);
    // IQM of 4 runs drops one from each end: depth 0 keeps 600 800; depth 4 keeps 300 and a censored run.
    assert_eq!(d0["iqm"], 700.0);
    assert!(d4["iqm"].is_null());
    // P(depth 4 lower than depth 0), pair by pair: 200 and 300 beat all 4 (8); each censored run beats
    // none of the 3 finished and ties the censored one (2 x 0.5): 9 of 16.
    assert_eq!(d4["p_improvement"], 9.0 / 16.0);
    assert_eq!(d4["difference"]["estimate"], -75.0);
    let dir_s = dir.path().to_str().unwrap();
    let text = crate::common::rgoal()
        .args(["compare", dir_s, "--by", "depth", "--metric", "steps_to_half"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(
        text.contains("lower is better") && text.contains("censored") && text.contains("above the budget"),
        "{text}"
    );
    let png = dir.path().join("p.png");
    crate::common::refused(
        &[
            "compare",
            dir_s,
            "--by",
            "depth",
            "--metric",
            "steps_to_half",
            "--plot",
            png.to_str().unwrap(),
        ],
        "--plot",
    );
}

/// Two directories of one study (T = 0 and T = 2, run apart) could not be compared. Taken as one, they
/// give the comparison of the one sweep that holds both: a run is the same run whatever its sweep.
#[test]
fn compare_takes_several_directories_of_one_study_as_one() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, think: &str| {
        let p = dir.path().join(name);
        let text = format!(
            "map = {:?}\nsteps = 4000\nbin = 2000\nseeds = 3\ndepth = [0, 2]\nthink = {think}\n",
            crate::common::map("four-rooms.txt")
        );
        std::fs::write(&p, text).unwrap();
        p
    };
    let (t0, t2, both) = (dir.path().join("t0"), dir.path().join("t2"), dir.path().join("both"));
    crate::common::sweep(&write("t0.toml", "0"), &t0, &["--quiet"]);
    crate::common::sweep(&write("t2.toml", "2"), &t2, &["--quiet"]);
    crate::common::sweep(&write("both.toml", "[0, 2]"), &both, &["--quiet"]);
    let s = |p: &std::path::Path| p.to_str().unwrap().to_string();
    for by in ["think", "depth"] {
        let joined = json(&["compare", &s(&t0), &s(&t2), "--by", by]);
        let one = json(&["compare", &s(&both), "--by", by]);
        assert_eq!(joined, one, "--by {by}");
    }
    crate::common::refused(
        &["compare", &s(&t0), &s(&t0), "--by", "depth"],
        "a run may be in one directory only",
    );
}

/// A sweep directory holding only `metrics.csv` over four generated layouts of one size, depth in
/// {0, 4}, 3 seeds each. Within a map every run of a depth scores the same; depth 4's gain over depth 0
/// is 0, 1, 2 and 3 on the four maps.
fn layouts_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let mut rows = Vec::new();
    for layout in 1..=4u32 {
        for depth in [0, 4] {
            let config = RunConfig {
                depth,
                ..RunConfig::default()
            };
            let generator = ["20", "20", "8", "10", "0.1", &layout.to_string()].map(String::from);
            let score = 10.0 + f64::from(layout) + if depth == 4 { f64::from(layout - 1) } else { 0.0 };
            for seed in 0..3u64 {
                rows.push(MetricsRow {
                    run_id: RunId(rows.len() as u64),
                    params: ParamColumns::with_generator(&format!("gen-s20-l8-r{layout}"), generator.clone(), &config),
                    seed,
                    near_pairs: None,
                    metrics: RunMetrics {
                        final_: score,
                        auc: score,
                        steps_to_half: None,
                        best_possible: None,
                        normalized_final: None,
                        ..RunMetrics::default()
                    },
                });
            }
        }
    }
    let bytes = csv_bytes(&rows, ParamLayout::GENERATED);
    std::fs::write(dir.path().join("metrics.csv"), bytes).unwrap();
    dir
}

/// Generated maps are draws of a layout generator: the interval of a comparison that pools them must
/// carry the spread between layouts (Student's t on the layouts' differences), which resampling seeds
/// within fixed maps misses; every table and JSON says how many seeds and maps it has.
#[test]
fn compare_resamples_generated_maps_as_replicates() {
    let dir = layouts_dir();
    let d = dir.path().to_str().unwrap();
    let v = json(&["compare", d, "--by", "depth"]);
    assert_eq!(
        (v["maps"].clone(), v["maps_resampled"].clone()),
        (4.into(), true.into())
    );
    let d4 = &v["values"][1];
    assert_eq!(
        (d4["n"].clone(), d4["seeds"].clone(), d4["maps"].clone()),
        (12.into(), 3.into(), 4.into())
    );
    let diff = &d4["difference"];
    assert_eq!(diff["estimate"], 1.5);
    let (lo, hi) = (diff["low"].as_f64().unwrap(), diff["high"].as_f64().unwrap());
    assert!(
        lo < 1.0 && hi > 2.0,
        "the layouts' gains 0..3 give a wide interval: [{lo}, {hi}]"
    );
    // Student's t on the 4 layouts' gains 0, 1, 2, 3: 1.5 +- t(0.975, 3) x sd / 2, by hand.
    let half = 3.182_446_305_284_263 * (5.0f64 / 3.0).sqrt() / 2.0;
    assert!(
        (lo - (1.5 - half)).abs() < 1e-9 && (hi - (1.5 + half)).abs() < 1e-9,
        "[{lo}, {hi}]"
    );
    assert_eq!((d4["layouts"].clone(), d4["df"].clone()), (4.into(), 3.0.into()));
    // The same runs with the maps fixed: constant within each map, so the interval is a point.
    let fixed = json(&["compare", d, "--by", "depth", "--maps", "fixed"]);
    assert_eq!(fixed["maps_resampled"], false);
    let diff = &fixed["values"][1]["difference"];
    assert_eq!((diff["low"].clone(), diff["high"].clone()), (1.5.into(), 1.5.into()));
    let out = crate::common::rgoal()
        .args(["compare", d, "--by", "depth"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains(
            "maps as replicates, 4 layouts x 3 seeds: difference by Student's t on the layouts' \
                       differences, ratio the geometric mean of the layouts' ratios by t on their logs"
        ) && text.contains("12 (3 x 4)"),
        "{text}"
    );
}
