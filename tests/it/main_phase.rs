//! The main phase's clock: `main_steps` (every grid point the same main phase whatever its
//! pre-training), `steps_to_half_main`, `--metric mean:A-B` and `plot --x main`, each checked against
//! the sweep's own files here.

use std::path::Path;

use rgoal::sweep::{read_metrics, read_runs};

/// A sweep of four-rooms with pre-training P in {0, 4, 10} (thousand steps) and a main phase of 20,000
/// steps at every point; 2 seeds.
fn pretrain_sweep() -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("sweep.toml");
    let text = format!(
        "map = {:?}\nmain_steps = 20_000\nbin = 2_000\nseeds = 2\npretrain = [0, 4, 10]\nnear_distance = 20\n",
        crate::common::map("four-rooms.txt")
    );
    std::fs::write(&config, text).unwrap();
    let out = dir.path().join("sweep");
    crate::common::sweep(&config, &out, &["--quiet"]);
    (dir, out)
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = crate::common::rgoal().args(args).arg("--json").output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn main_steps_gives_every_point_the_same_main_phase() {
    let (_dir, sweep) = pretrain_sweep();
    for r in read_metrics(&sweep).unwrap() {
        let p: u64 = r.params.get("pretrain").unwrap().parse().unwrap();
        assert_eq!(r.params.get("steps").unwrap(), (p * 1000 + 20_000).to_string());
        // The main phase begins at the first episode's end after the budget: at most 20,000 steps, less
        // the last pre-training episode's overrun (under a window here).
        let main = r.metrics.main_steps.unwrap();
        assert!(main <= 20_000 && main > 18_000, "{main}");
        if let (Some(total), Some(after)) = (r.metrics.steps_to_half, r.metrics.steps_to_half_main) {
            assert_eq!(total - after, p * 1000 + 20_000 - main);
        }
    }
    // steps follows pretrain, so it splits no stratum: every value of pretrain is compared with 0.
    let s = sweep.to_str().unwrap();
    let v = json(&["compare", s, "--by", "pretrain", "--metric", "auc"]);
    assert_eq!(v["strata_axes"], serde_json::json!([]));
    assert!(v["values"][2]["p_improvement"].is_number(), "{v}");
    let text = crate::common::rgoal()
        .args(["compare", s, "--by", "pretrain"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&text.stdout).contains("over a main phase of 20k steps"));
}

#[test]
fn main_steps_with_steps_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("bad.toml");
    std::fs::write(
        &config,
        format!(
            "map = {:?}\nsteps = 10_000\nmain_steps = 5_000\n",
            crate::common::map("four-rooms.txt")
        ),
    )
    .unwrap();
    let out = crate::common::rgoal()
        .args(["sweep", "--config", config.to_str().unwrap(), "--out"])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("main_steps: give steps"));
    assert!(!dir.path().join("out").exists());
}

/// Episodes per step over main-phase steps [A, B) of each run, from runs.csv by hand.
fn span_means(sweep: &Path, from: u64, to: u64) -> Vec<(rgoal::run::RunId, f64)> {
    let metrics = read_metrics(sweep).unwrap();
    let runs = read_runs(sweep).unwrap();
    metrics
        .iter()
        .map(|m| {
            let steps: u64 = m.params.get("steps").unwrap().parse().unwrap();
            let start = steps - m.metrics.main_steps.unwrap();
            let (mut episodes, mut len) = (0, 0);
            for w in runs.iter().filter(|w| w.run_id == m.run_id) {
                let end = w.window.step.saturating_sub(start);
                let begin = end.saturating_sub(w.window.len);
                if w.window.phase == rgoal::run::Phase::Main && begin >= from && end <= to {
                    episodes += w.window.episodes;
                    len += w.window.len;
                }
            }
            (m.run_id, episodes as f64 / len as f64)
        })
        .collect()
}

#[test]
fn a_span_mean_is_computed_from_runs_csv_on_the_main_phase_clock() {
    let (_dir, sweep) = pretrain_sweep();
    let s = sweep.to_str().unwrap();
    let means = span_means(&sweep, 0, 10_000);
    let metrics = read_metrics(&sweep).unwrap();
    let v = json(&["compare", s, "--by", "pretrain", "--metric", "mean:0-10k"]);
    assert_eq!(v["metric"], "mean:0-10000");
    for (k, p) in ["0", "4", "10"].iter().enumerate() {
        let these: Vec<f64> = means
            .iter()
            .filter(|(id, _)| {
                metrics
                    .iter()
                    .any(|m| m.run_id == *id && m.params.get("pretrain") == Some(p))
            })
            .map(|(_, x)| *x)
            .collect();
        let want = these.iter().sum::<f64>() / these.len() as f64;
        let got = v["values"][k]["mean"].as_f64().unwrap();
        assert!((got - want).abs() < 1e-12, "pretrain {p}: {got} against {want}");
    }
    crate::common::refused(&["compare", s, "--by", "pretrain", "--metric", "mean:10-5"], "--metric");
    crate::common::refused(
        &["compare", s, "--by", "pretrain", "--metric", "mean:0-1000"],
        "has no mean:0-1000",
    );
}

#[test]
fn curves_on_the_main_phase_clock_start_where_pre_training_ends() {
    let (dir, sweep) = pretrain_sweep();
    let data = dir.path().join("main.csv");
    let run = crate::common::rgoal()
        .arg("plot")
        .arg(&sweep)
        .args(["--x", "main", "--out"])
        .arg(dir.path().join("main.png"))
        .arg("--data")
        .arg(&data)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let mut r = csv::Reader::from_path(&data).unwrap();
    let mut firsts: std::collections::BTreeMap<String, u64> = Default::default();
    for rec in r.records() {
        let rec = rec.unwrap();
        let x: u64 = rec[2].parse().unwrap();
        firsts.entry(rec[1].to_string()).or_insert(x);
        assert!(x <= 20_000, "{rec:?}");
    }
    // Every P's curve begins with its first main-phase window, at most a window after the clock's 0.
    assert_eq!(firsts.len(), 3, "{firsts:?}");
    assert!(firsts.values().all(|&x| x <= 2_000), "{firsts:?}");
    crate::common::refused(
        &["plot", sweep.to_str().unwrap(), "--x", "depth"],
        "--x: learning curves",
    );
}

/// Rewrites the last two cells (episodes, episodes_per_step) of line `line` (0 is the header) of the
/// sweep's `runs.csv`, forging its checksum in the manifest (which would refuse the edit first: see
/// `common::forge_checksums`); returns the number of columns.
fn set_episodes(sweep: &Path, line: usize, episodes: &str, per_step: &str) -> usize {
    let path = sweep.join("runs.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut cells: Vec<&str> = lines[line].split(',').collect();
    let n = cells.len();
    (cells[n - 2], cells[n - 1]) = (episodes, per_step);
    lines[line] = cells.join(",");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    crate::common::forge_checksums(sweep);
    n
}

/// A window in which no episode ended was read back with a length of 0 (its score, 0, tells nothing of
/// it), so its score was 0 / 0 and every reader of `runs.csv` refused the file. The length is the steps
/// since the run's window before, whatever the score.
#[test]
fn a_window_in_which_no_episode_ended_is_read_with_its_length() {
    let (_dir, sweep) = pretrain_sweep();
    // The second window of the first run, emptied: 0 episodes, score 0.
    set_episodes(&sweep, 2, "0", "0");
    let rows = read_runs(&sweep).unwrap();
    assert_eq!((rows[1].window.episodes, rows[1].window.len), (0, 2_000));
    assert_eq!(rows[1].window.episodes_per_step(), 0.0);
    assert!(rows.iter().all(|r| r.window.len == 2_000), "every window here is whole");
}

/// A score that is not its window's episodes over its length is refused by line and column.
#[test]
fn a_score_that_does_not_match_its_window_is_refused_by_cell() {
    let (_dir, sweep) = pretrain_sweep();
    let n = set_episodes(&sweep, 3, "7", "0.5");
    let err = read_runs(&sweep).unwrap_err().to_string();
    assert!(
        err.contains(&format!(
            "runs.csv:4:{n}: episodes_per_step is 0.5, but 7 episodes in the 2000 steps"
        )),
        "{err}"
    );
}
