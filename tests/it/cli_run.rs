//! `rgoal run` driven as a user would: the real binary, its stdout, stderr, exit status and files.

use assert_cmd::Command;

fn rgoal() -> Command {
    Command::cargo_bin("rgoal").unwrap()
}

fn stderr_of(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn json_is_exactly_one_object_with_the_documented_keys() {
    let out = rgoal()
        .args([
            "run",
            "--map",
            "maps/paper-fig4.txt",
            "--depth",
            "4",
            "--steps",
            "50000",
            "--bin",
            "5000",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr_of(&out));
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.trim_end().lines().count(), 1);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for key in [
        "steps",
        "episodes",
        "truncated_episodes",
        "wall_seconds",
        "steps_per_second",
        "final_episodes_per_step",
    ] {
        assert!(v.get(key).is_some(), "missing {key} in {text}");
    }
    assert_eq!(v["steps"], 50_000);
    assert_eq!(v["config"]["depth"], 4);
    assert_eq!(v["seed"], 0);
    assert_eq!(v["base_seed"], rgoal::run::DEFAULT_BASE_SEED);
    assert!(v["steps_per_second"].as_f64().unwrap() > 0.0);
}

#[test]
fn out_writes_one_row_per_window_and_matches_the_library() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("curve.csv");
    let args = [
        "run",
        "--map",
        "maps/paper-fig4.txt",
        "--steps",
        "30000",
        "--bin",
        "10000",
        "--seed",
        "3",
    ];
    rgoal().args(args).arg("--out").arg(&path).assert().success();
    let csv = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "phase,step,episodes,episodes_per_step");
    assert_eq!(lines.len(), 4);
    assert!(lines[3].starts_with("main,30000,"));

    // The CLI's run is the library's run with the same seed.
    let env = rgoal::world::Env::new(rgoal::world::Maze::load(std::path::Path::new("maps/paper-fig4.txt")).unwrap());
    let config = rgoal::run::RunConfig {
        steps: 30_000,
        bin: 10_000,
        ..Default::default()
    };
    let seed = rgoal::run::RunSeed {
        base: rgoal::run::DEFAULT_BASE_SEED,
        index: 3,
    };
    let result = rgoal::run::run(&env, &config, seed).unwrap();
    assert_eq!(csv.as_bytes(), rgoal::export::run::windows_csv(&result));
}

#[test]
fn human_summary_reports_steps_score_and_speed() {
    let out = rgoal()
        .args([
            "run",
            "--map",
            "maps/four-rooms.txt",
            "--steps",
            "20000",
            "--bin",
            "2000",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("20000 real steps"), "{text}");
    assert!(text.contains("episodes/step"), "{text}");
    assert!(text.contains("M steps/s"), "{text}");
}

/// Runs `rgoal run` with `args` and checks it is refused (see [`crate::common::refused`]).
fn refused(args: &[&str], culprit: &str) {
    crate::common::refused(&[&["run"], args].concat(), culprit);
}

#[test]
fn bad_flags_are_refused_by_name() {
    let map = ["--map", "maps/paper-fig4.txt"];
    let with = |extra: &[&'static str]| [&map[..], extra].concat();
    refused(&with(&["--alpha", "0"]), "--alpha");
    refused(&with(&["--alpha", "1.5"]), "--alpha");
    refused(&with(&["--alpha", "NaN"]), "--alpha");
    refused(&with(&["--beta", "-1"]), "--beta");
    refused(&with(&["--beta", "inf"]), "--beta");
    refused(&with(&["--steps", "0"]), "--steps");
    refused(&with(&["--steps", "-5"]), "--steps");
    refused(&with(&["--bin", "0"]), "--bin");
    refused(&with(&["--steps", "1000", "--bin", "2000"]), "--bin");
    refused(&with(&["--depth", "1000000"]), "--depth");
    refused(&with(&["--call-cost", "1"]), "--call-cost");
    refused(&with(&["--depth", "four"]), "--depth");
    refused(&with(&["--no-such-flag"]), "--no-such-flag");
    refused(&[], "--map");
}

#[test]
fn bad_maps_are_refused_with_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.txt");
    std::fs::write(&bad, "#####\n#m.m#\n#.?.#\n#####\n").unwrap();
    let bad = bad.to_str().unwrap();
    refused(&["--map", bad], &format!("{bad}:3:3: unknown character '?'"));
    refused(&["--map", "maps/missing.txt"], "maps/missing.txt");
    refused(&["--map", "maps"], "directory");
    let near = dir.path().join("far.txt");
    // Two landmarks 10 apart: no near pair for pre-training.
    std::fs::write(&near, "#############\n#m.........m#\n#############\n").unwrap();
    refused(&["--map", near.to_str().unwrap(), "--pretrain", "1"], "--pretrain");
}

#[test]
fn an_unwritable_output_is_refused_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("no-such-dir").join("curve.csv");
    refused(
        &["--map", "maps/paper-fig4.txt", "--out", out.to_str().unwrap()],
        "cannot create the output file",
    );
}

#[test]
fn help_and_version_exit_zero() {
    rgoal().arg("--help").assert().success();
    rgoal().arg("--version").assert().success();
    rgoal().args(["run", "--help"]).assert().success();
}

#[test]
fn genmap_writes_a_loadable_map() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g.txt");
    rgoal()
        .args([
            "genmap",
            "--width",
            "40",
            "--height",
            "30",
            "--landmarks",
            "12",
            "--seed",
            "9",
            "--out",
        ])
        .arg(&path)
        .assert()
        .success();
    let maze = rgoal::world::Maze::load(&path).unwrap();
    assert_eq!((maze.width(), maze.height(), maze.n_landmarks()), (40, 30, 12));
    let out = rgoal()
        .args(["genmap", "--width", "3", "--height", "30", "--landmarks", "2"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr_of(&out).contains("--width"));
}

/// The spec's safety caps are never silent: a run whose episodes hit them says how many did.
#[test]
fn truncated_episodes_are_reported_in_the_run_output() {
    // The same capped run, as text and as JSON.
    let capped = |extra: &[&str]| {
        rgoal()
            .args([
                "run",
                "--map",
                "maps/paper-fig4.txt",
                "--steps",
                "20000",
                "--bin",
                "2000",
            ])
            .args(["--max-episode-steps", "30"])
            .args(extra)
            .output()
            .unwrap()
    };
    let out = capped(&[]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let line = text
        .lines()
        .find(|l| l.contains("truncated:"))
        .unwrap_or_else(|| panic!("{text}"));
    let n: u64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
    assert!(n > 100, "{line}");
    let v: serde_json::Value = serde_json::from_slice(&capped(&["--json"]).stdout).unwrap();
    assert_eq!(v["truncated_episodes"].as_u64(), Some(n), "{v}");
}
