//! `rgoal compare` on a metrics file whose IQM and probability of improvement are worked out by hand.

use rgoal::export::sweep::MetricsRow;
use rgoal::export::{MapColumns, ParamColumns, csv_bytes};
use rgoal::run::{RunConfig, RunMetrics};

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
                run_id: rows.len() as u64,
                params: ParamColumns::of("m.txt", &config),
                seed: seed as u64,
                metrics: RunMetrics {
                    final_: f,
                    auc: f / 2.0,
                    steps_to_half: None,
                    best_possible: Some(8.0),
                    normalized_final: Some(f / 8.0),
                },
            });
        }
    }
    std::fs::write(dir.path().join("metrics.csv"), csv_bytes(&rows, Some(MapColumns::Name))).unwrap();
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
    assert_eq!(d0["p_improvement"], 0.5);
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
    assert_eq!(v["values"][1]["iqm"], 2.75 / 8.0);
    let refused = crate::common::refused;
    let d = dir.path().to_str().unwrap();
    refused(&["compare", d, "--by", "seedz"], "--by: unknown key");
    refused(&["compare", d, "--by", "alpha"], "--by: alpha takes one value");
    refused(
        &["compare", d, "--by", "depth", "--baseline", "7"],
        "--baseline: depth has no value \"7\"",
    );
}

#[test]
fn performance_profiles_are_the_fractions_of_runs_above_each_threshold() {
    use rgoal::study::compare::{CompareOptions, Metric, compare};
    let dir = metrics_dir();
    let opts = CompareOptions {
        by: "depth".into(),
        metric: Metric::Final,
        baseline: None,
        resamples: 200,
    };
    let fig = compare(dir.path(), &opts).unwrap().profile_figure(200);
    assert_eq!(fig.series.len(), 2);
    // The thresholds run from 0 to the largest score, 6, in 100 steps: tau = 3 is point 50.
    let at = |s: usize, k: usize| fig.series[s].points[k];
    assert_eq!((at(0, 0).0, at(0, 0).1), (0.0, 1.0));
    assert_eq!((at(0, 50).0, at(0, 50).1), (3.0, 1.0 / 8.0)); // depth 0: 1 1 1 1 1 2 3 4
    assert_eq!((at(1, 50).0, at(1, 50).1), (3.0, 3.0 / 8.0)); // depth 4: 2 2 2 2 3 4 5 6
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
