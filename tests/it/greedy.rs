//! The greedy score: the learned policy with no exploration and no learning, at a run's end and when its
//! main phase begins. It is exact where the route is known, it changes nothing of the run, and a sweep
//! asks for it with one key that does not change which runs it holds.

use crate::common::{map, rgoal, sweep};

fn run_json(args: &[&str]) -> serde_json::Value {
    let out = rgoal().arg("run").args(args).arg("--json").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// On a corridor of two landmarks 3 steps apart, a trained agent's greedy policy walks straight to each:
/// 2 episodes in 6 steps, 1 / 3 exactly.
#[test]
fn the_greedy_score_on_a_corridor_is_one_over_the_route_length() {
    let dir = tempfile::tempdir().unwrap();
    let corridor = dir.path().join("corridor.txt");
    std::fs::write(&corridor, "######\n#m..m#\n######\n").unwrap();
    let v = run_json(&[
        "--map",
        corridor.to_str().unwrap(),
        "--steps",
        "20000",
        "--bin",
        "2000",
        "--greedy",
        "all",
    ]);
    assert_eq!(v["greedy"]["pairs"], 2);
    assert_eq!(v["greedy"]["end"], 1.0 / 3.0, "{v}");
    assert_eq!(v["greedy"]["end_capped"], 0);
}

/// Scoring greedily draws nothing from the run's stream: the same curve with and without it.
#[test]
fn the_greedy_score_changes_nothing_of_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let curve = |name: &str, extra: &[&str]| -> Vec<u8> {
        let out = dir.path().join(name);
        let m = map("four-rooms.txt");
        let mut args = vec![
            "run",
            "--map",
            m.as_str(),
            "--steps",
            "30000",
            "--bin",
            "3000",
            "--pretrain",
            "5",
        ];
        args.extend_from_slice(extra);
        args.extend(["--out", out.to_str().unwrap()]);
        assert!(rgoal().args(&args).output().unwrap().status.success());
        std::fs::read(out).unwrap()
    };
    assert_eq!(curve("a.csv", &[]), curve("b.csv", &["--greedy", "all"]));
    let v = run_json(&[
        "--map",
        &map("four-rooms.txt"),
        "--steps",
        "30000",
        "--pretrain",
        "5",
        "--greedy",
        "20",
    ]);
    assert_eq!(v["greedy"]["pairs"], 20);
    assert!(
        v["greedy"]["main"].as_f64().is_some(),
        "pre-training ran: a score when the main phase began"
    );
}

/// A sweep with `greedy` writes the scores to metrics.csv, as compare reads them; a sweep without it is
/// the sweep it was (its journal has no greedy field), and adding the key to a sweep's config resumes it
/// rather than refusing it as another sweep.
#[test]
fn a_sweep_measures_greedy_scores_with_one_key_that_changes_no_run() {
    let dir = tempfile::tempdir().unwrap();
    let text = crate::common::small_config_text();
    let plain = dir.path().join("plain.toml");
    std::fs::write(&plain, &text).unwrap();
    let out = dir.path().join("s");
    sweep(&plain, &out, &["--quiet", "--limit", "6"]);
    assert!(
        !std::fs::read_to_string(out.join("journal.jsonl"))
            .unwrap()
            .contains("greedy")
    );
    let greedy = dir.path().join("greedy.toml");
    std::fs::write(&greedy, format!("{text}greedy = \"all\"\n")).unwrap();
    sweep(&greedy, &out, &["--quiet"]);
    let metrics = rgoal::sweep::read_metrics(&out).unwrap();
    let (with, without): (Vec<_>, Vec<_>) = metrics.iter().partition(|r| r.metrics.greedy.is_some());
    assert_eq!(
        (with.len(), without.len()),
        (12, 6),
        "the runs done before keep no greedy score"
    );
    // compare reads the new column, and says which runs lack it.
    let o = out.to_str().unwrap();
    crate::common::refused(
        &["compare", o, "--by", "depth", "--metric", "greedy"],
        "its sweep did not measure it",
    );
    let fresh = dir.path().join("fresh");
    sweep(&greedy, &fresh, &["--quiet"]);
    let out = rgoal()
        .args([
            "compare",
            fresh.to_str().unwrap(),
            "--by",
            "depth",
            "--metric",
            "greedy",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}
