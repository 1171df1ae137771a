//! `rgoal agree`: two runs of one sweep, paired run by run, on metrics files whose differences are known.

use std::path::Path;

use rgoal::export::sweep::MetricsRow;
use rgoal::export::{MapColumns, ParamColumns, csv_bytes};
use rgoal::run::{RunConfig, RunMetrics};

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
                run_id: rows.len() as u64,
                params: ParamColumns::of("m.txt", &config),
                seed,
                metrics: RunMetrics {
                    final_: f,
                    auc: f / 2.0,
                    steps_to_half: None,
                    best_possible: Some(0.08),
                    normalized_final: Some(f / 0.08),
                },
            });
        }
    }
    std::fs::write(dir.join("metrics.csv"), csv_bytes(&rows, Some(MapColumns::Name))).unwrap();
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

#[test]
fn sweeps_of_another_grid_are_refused_by_the_run_that_differs() {
    let dir = tempfile::tempdir().unwrap();
    let (old, other) = (dir.path().join("old"), dir.path().join("other"));
    metrics(&old, DEPTHS, old_score);
    metrics(&other, [0, 2, 100], old_score);
    let err = crate::common::refused(
        &["agree", old.to_str().unwrap(), other.to_str().unwrap()],
        "run 5 is not the run of the same id",
    );
    assert!(err.contains("other/metrics.csv"), "{err}");
    crate::common::refused(
        &[
            "agree",
            old.to_str().unwrap(),
            dir.path().join("missing").to_str().unwrap(),
        ],
        "missing",
    );
}
