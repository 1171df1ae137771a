//! `rgoal agree`: two runs of one sweep, paired run by run, on metrics files whose differences are known.

use std::path::Path;

use rgoal::export::sweep::MetricsRow;
use rgoal::export::{ParamColumns, ParamLayout, csv_bytes};
use rgoal::run::{RunConfig, RunId, RunMetrics};

const DEPTHS: [u32; 3] = [0, 4, 100];
const SEEDS: u64 = 5;

/// Writes `dir/metrics.csv`: depth in {0, 4, 100} x 5 seeds, run ids in that order, with the final score
/// `score(depth, seed)` and an auc of half of it.
fn metrics(dir: &Path, depths: [u32; 3], score: impl Fn(u32, u64) -> f64) {
    std::fs::create_dir_all(dir).unwrap();
    let mut rows = Vec::new();
    for depth in depths {
        let config = RunConfig {
            depth,
            ..RunConfig::default()
        };
        for seed in 0..SEEDS {
            let f = score(depth, seed);
            rows.push(MetricsRow {
                run_id: RunId(rows.len() as u64),
                params: ParamColumns::of("m.txt", &config),
                seed,
                near_pairs: None,
                metrics: RunMetrics {
                    final_: f,
                    auc: f / 2.0,
                    steps_to_half: None,
                    best_possible: Some(0.08),
                    normalized_final: Some(f / 0.08),
                    ..RunMetrics::default()
                },
            });
        }
    }
    std::fs::write(dir.join("metrics.csv"), csv_bytes(&rows, ParamLayout::PLAIN)).unwrap();
}

fn old_score(depth: u32, seed: u64) -> f64 {
    0.01 + 0.0005 * f64::from(depth.min(8)) + 0.002 * seed as f64
}

/// Runs `rgoal agree OLD NEW --json`: the exit status and the JSON.
fn agree(old: &Path, new: &Path) -> (Option<i32>, serde_json::Value, String) {
    let out = crate::common::rgoal()
        .args(["agree", old.to_str().unwrap(), new.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    let v = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (out.status.code(), v, err)
}

#[test]
fn a_sweep_agrees_with_itself_and_with_noise_that_moves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (old, same, noisy) = (
        dir.path().join("old"),
        dir.path().join("same"),
        dir.path().join("noisy"),
    );
    metrics(&old, DEPTHS, old_score);
    metrics(&same, DEPTHS, old_score);
    // Differences -0.002, -0.001, 0, 0.001, 0.002 at every grid point: mean 0.
    metrics(&noisy, DEPTHS, |d, s| old_score(d, s) + 0.001 * (s as f64 - 2.0));
    let (code, v, err) = agree(&old, &same);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(v["axes"], serde_json::json!(["depth"]));
    assert_eq!(v["points"][1]["point"], "depth=4");
    assert_eq!(v["points"][1]["runs"], 5);
    assert_eq!(v["points"][1]["metrics"][0]["difference"], 0.0);
    let (code, v, err) = agree(&old, &noisy);
    assert_eq!(code, Some(0), "{err}");
    for p in v["points"].as_array().unwrap() {
        let m = &p["metrics"][0];
        assert!(m["difference"].as_f64().unwrap().abs() < 1e-12, "{p}");
        assert!(
            m["low"].as_f64().unwrap() < 0.0 && m["high"].as_f64().unwrap() > 0.0,
            "{p}"
        );
    }
    assert_eq!(v["verdicts"][0]["differing"], 0);
    assert_eq!(v["verdicts"][0]["p_value"], 1.0);
    assert_eq!(v["agree"], true);
}

#[test]
fn a_shift_at_every_grid_point_is_a_disagreement() {
    let dir = tempfile::tempdir().unwrap();
    let (old, new) = (dir.path().join("old"), dir.path().join("new"));
    metrics(&old, DEPTHS, old_score);
    // +0.01 with a spread of 0.001 per seed: each interval is 0.01 +- 2.776 x 0.000707, clear of 0.
    metrics(&new, DEPTHS, |d, s| old_score(d, s) + 0.01 + 0.001 * (s as f64 - 2.0));
    let (code, v, err) = agree(&old, &new);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("disagree beyond chance"), "{err}");
    let verdict = &v["verdicts"][0];
    assert_eq!(verdict["tested"], 3);
    assert_eq!(verdict["differing"], 3);
    // All three of three at 5% each: P = 0.05^3.
    assert!(
        (verdict["p_value"].as_f64().unwrap() - 0.05f64.powi(3)).abs() < 1e-12,
        "{verdict}"
    );
    assert!((v["points"][0]["metrics"][0]["difference"].as_f64().unwrap() - 0.01).abs() < 1e-12);
    assert_eq!(v["agree"], false);
    // The table for people says it too, and flags every grid point.
    let out = crate::common::rgoal()
        .args(["agree", old.to_str().unwrap(), new.to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("the sweeps DISAGREE"), "{text}");
    assert!(text.contains("final: 3 of 3 grid point(s) differ at 95%"), "{text}");
}

/// Runs are paired by settings and seed, not by id: sweeps of two grids are compared on the grid points
/// they share, and the runs without a counterpart are counted.
#[test]
fn sweeps_of_another_grid_are_compared_on_the_runs_they_share() {
    let dir = tempfile::tempdir().unwrap();
    let (old, other) = (dir.path().join("old"), dir.path().join("other"));
    metrics(&old, DEPTHS, old_score);
    metrics(&other, [0, 2, 100], old_score);
    let out = crate::common::rgoal()
        .args(["agree", old.to_str().unwrap(), other.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let shared = DEPTHS.iter().filter(|d| [0, 2, 100].contains(d)).count();
    assert_eq!(v["points"].as_array().unwrap().len(), shared, "{v}");
    assert!(
        v["unpaired_old"].as_u64().unwrap() > 0 && v["unpaired_new"].as_u64().unwrap() > 0,
        "{v}"
    );
    let (none, nothing) = (dir.path().join("none"), [7u32, 9, 11]);
    metrics(&none, nothing, old_score);
    crate::common::refused(
        &["agree", old.to_str().unwrap(), none.to_str().unwrap()],
        "nothing to compare",
    );
    crate::common::refused(
        &[
            "agree",
            old.to_str().unwrap(),
            dir.path().join("missing").to_str().unwrap(),
        ],
        "missing",
    );
}

/// `agree` could not check a growth: its runs are renumbered. Paired by settings and seed, a grown sweep
/// agrees with the sweep it grew from, and its new runs are counted as without a counterpart.
#[test]
fn a_grown_sweep_agrees_with_the_sweep_it_grew_from() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, format!("map = {:?}\n{text}", crate::common::map("four-rooms.txt"))).unwrap();
        p
    };
    let small = write("a.toml", "steps = 4000\nbin = 2000\nseeds = 2\ndepth = [0, 2]\n");
    let grown = write("b.toml", "steps = 4000\nbin = 2000\nseeds = 3\ndepth = [0, 2, 4]\n");
    let (before, after) = (dir.path().join("before"), dir.path().join("after"));
    crate::common::sweep(&small, &before, &["--quiet"]);
    crate::common::sweep(&small, &after, &["--quiet"]);
    crate::common::sweep(&grown, &after, &["--quiet"]);
    let out = crate::common::rgoal()
        .args(["agree", before.to_str().unwrap(), after.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["agree"], true);
    assert_eq!(
        (v["unpaired_old"].clone(), v["unpaired_new"].clone()),
        (0.into(), 5.into())
    );
    // The kept runs are the same runs: every difference is 0.
    for p in v["points"].as_array().unwrap() {
        assert_eq!(p["runs"], 2);
        for m in p["metrics"].as_array().unwrap() {
            assert_eq!(m["difference"], 0.0, "{p}");
        }
    }
}
