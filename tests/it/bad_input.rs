//! Every bad input of the reliability issue, each through the real binary: exit status 2, a message
//! that names the culprit (file:line:column, key, flag or path), no panic, and nothing written in the
//! output directory.

use std::path::{Path, PathBuf};

use crate::common::refused;
use assert_cmd::Command;

fn rgoal() -> Command {
    Command::cargo_bin("rgoal").unwrap()
}

fn map(name: &str) -> String {
    format!("{}/maps/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// A scratch directory with helpers to write maps and configs into it.
struct Scratch {
    dir: tempfile::TempDir,
}

impl Scratch {
    fn new() -> Scratch {
        Scratch {
            dir: tempfile::tempdir().unwrap(),
        }
    }

    fn file(&self, name: &str, bytes: impl AsRef<[u8]>) -> String {
        let path = self.dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        path.to_str().unwrap().to_string()
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }
}

/// Refuses `rgoal run --map <map text>` and `rgoal sweep` over the same map, naming `culprit`, which
/// may contain `{file}` for the map's path.
fn map_refused(s: &Scratch, name: &str, text: impl AsRef<[u8]>, culprit: &str) {
    let file = s.file(name, text);
    let culprit = culprit.replace("{file}", &file);
    refused(&["run", "--map", &file], &culprit);
    let config = s.file(&format!("{name}.toml"), format!("map = {file:?}\n"));
    let out = s.path(&format!("{name}.out"));
    refused(
        &["sweep", "--config", &config, "--out", out.to_str().unwrap()],
        &culprit,
    );
    assert!(!out.exists(), "a refused sweep created {}", out.display());
}

#[test]
fn every_bad_map_of_the_spec_is_refused_with_file_line_and_column() {
    let s = Scratch::new();
    map_refused(
        &s,
        "char.txt",
        "#####\n#m.m#\n#.?.#\n#####\n",
        "{file}:3:3: unknown character '?'",
    );
    map_refused(
        &s,
        "ragged.txt",
        "#####\n#m.m#\n#..#\n#####\n",
        "{file}:3:5: ragged row",
    );
    map_refused(&s, "blank.txt", "#####\n#m.m#\n\n#...#\n", "{file}:3:1: ragged row");
    map_refused(&s, "empty.txt", "", "{file}:1:1: the map is empty");
    map_refused(&s, "blank-only.txt", "\n\n\r\n", "{file}:1:1: the map is empty");
    map_refused(
        &s,
        "one.txt",
        "#####\n#m..#\n#####\n",
        "{file}:2:2: the map has 1 landmark(s)",
    );
    map_refused(&s, "none.txt", "#####\n#...#\n#####\n", "the map has 0 landmark(s)");
    map_refused(
        &s,
        "cut.txt",
        "#######\n#m.#.m#\n#######\n",
        "{file}:2:6: landmark 1 cannot be reached from landmark 0",
    );
}

#[test]
fn files_that_are_not_maps_are_refused_by_name() {
    let s = Scratch::new();
    map_refused(
        &s,
        "latin1.txt",
        b"#####\n#m.m#\n#\xe9..#\n#####\n",
        "{file}:3:2: the map is not valid UTF-8",
    );
    map_refused(
        &s,
        "binary.txt",
        b"#####\n#m\x00m#\n#####\n",
        "{file}:2:3: this looks like a binary file",
    );
    let png = map("../results/fig5.png");
    if Path::new(&png).exists() {
        refused(&["run", "--map", &png], "binary file");
    }
    refused(&["run", "--map", &map("")], "this is a directory");
    refused(
        &["run", "--map", "no/such/map.txt"],
        "no/such/map.txt: cannot read the map",
    );
    // A path through a regular file cannot be read either (as root, permissions cannot be tested).
    let plain = s.file("plain", "x");
    refused(&["run", "--map", &format!("{plain}/map.txt")], "cannot read the map");
}

/// A map whose Q table would need tens of GiB is refused at once, before anything that size is
/// allocated, with the size it would need.
#[test]
fn a_map_too_large_for_memory_is_refused_before_allocating() {
    let s = Scratch::new();
    // 1,600 x 1,600 open floor with 625 landmarks: about 49 GiB of Q table per agent.
    let mut text = String::with_capacity(1601 * 1600);
    for r in 0..1600 {
        for c in 0..1600 {
            text.push(if r % 64 == 0 && c % 64 == 0 { 'm' } else { '.' });
        }
        text.push('\n');
    }
    let file = s.file("huge.txt", &text);
    let t0 = std::time::Instant::now();
    let err = refused(&["run", "--map", &file], "the agents' tables would need");
    assert!(
        err.contains("2560000 free cells x 625 landmarks, 1 agent(s) at once"),
        "{err}"
    );
    assert!(err.contains("49.5 GiB per agent"), "{err}");
    assert!(err.contains("available"), "{err}");
    let config = s.file("huge.toml", format!("map = {file:?}\nseeds = 10\n"));
    let out = s.path("huge.out");
    refused(
        &[
            "sweep",
            "--config",
            &config,
            "--out",
            out.to_str().unwrap(),
            "--threads",
            "2",
        ],
        "6 agent(s) at once",
    );
    assert!(!out.exists());
    refused(&["throughput", "--map", &file], "the agents' tables would need");
    // Allocating and filling 49 GiB would take far longer than parsing the map.
    assert!(t0.elapsed().as_secs() < 60);
}

/// Each bad config value through `rgoal sweep`, named by its key (and list position), with the output
/// directory never created.
#[test]
fn every_bad_config_value_is_refused_by_key() {
    let s = Scratch::new();
    let out = s.path("out");
    let four = map("four-rooms.txt");
    let cases: &[(&str, &str)] = &[
        ("alpah = 0.1", "alpah: unknown key; the known keys are map"),
        ("[plot]\ncolour = 1", "plot: unknown field `colour`"),
        ("alpha = \"x\"", "alpha: expected a number, got the string \"x\""),
        ("depth = 1.5", "depth: expected a non-negative integer"),
        ("steps = \"many\"", "steps: expected a non-negative integer"),
        ("alpha = nan", "alpha: must be in (0, 1], got NaN"),
        ("beta = inf", "beta: must be a finite number >= 0, got inf"),
        ("call_cost = -inf", "call_cost: must be a finite number <= 0"),
        ("init_value = nan", "init_value: must be finite"),
        ("alpha = 0", "alpha: must be in (0, 1], got 0"),
        ("alpha = [0.1, 1.5]", "alpha[1]: must be in (0, 1], got 1.5"),
        ("beta = -0.5", "beta: must be a finite number >= 0, got -0.5"),
        ("steps = -5", "steps: expected a non-negative integer, got -5"),
        ("steps = 0", "steps: must be at least 1"),
        ("bin = 0", "bin: the window must be between 1 and steps"),
        (
            "steps = 1000\nbin = 2000",
            "bin: the window must be between 1 and steps (1000), got 2000",
        ),
        ("seeds = 0", "seeds: expected a single integer of at least 1, got 0"),
        ("depth = 100001", "depth: must be at most 100000, got 100001"),
        ("think = []", "think: an empty list: an axis needs at least one value"),
        ("alpha = [0.1, [1]]", "alpha[1]: expected a single value"),
        ("alpha = = 1", "TOML"),
        ("stack = 1", "stack: expected true or false, got the integer 1"),
        (
            "policy = \"greedy\"",
            "policy: expected one of \"softmax\", \"epsilon-greedy\", got \"greedy\"",
        ),
        ("policy = [\"softmax\", 3]", "policy[1]: expected one of"),
        ("epsilon = 1.5", "epsilon: must be in [0, 1], got 1.5"),
        (
            "target = \"td\"",
            "target: expected one of \"sarsa\", \"q-learning\", \"q-learning-available\"",
        ),
        ("value = \"mean\"", "value: expected one of \"expectation\", \"max\""),
        (
            "start = \"corner\"",
            "start: expected one of \"landmark\", \"anywhere\"",
        ),
        (
            "beta_schedule = \"cosine\"",
            "beta_schedule: expected one of \"constant\", \"linear\", \"geometric\"",
        ),
        ("beta_end = -1", "beta_end: must be a finite number >= 0"),
        (
            "beta = 0\nbeta_schedule = \"geometric\"",
            "beta_schedule: a geometric schedule needs beta > 0",
        ),
    ];
    for (i, (body, culprit)) in cases.iter().enumerate() {
        let config = s.file(&format!("c{i}.toml"), format!("map = {four:?}\n{body}\n"));
        refused(&["sweep", "--config", &config, "--out", out.to_str().unwrap()], culprit);
        assert!(!out.exists(), "{body}: a refused sweep created its output directory");
    }
}

/// The same values as flags of `rgoal run`, named by flag.
#[test]
fn every_bad_flag_is_refused_by_name() {
    let four = map("four-rooms.txt");
    let run = |extra: &[&str], culprit: &str| {
        let args: Vec<&str> = ["run", "--map", four.as_str()].iter().chain(extra).copied().collect();
        refused(&args, culprit);
    };
    run(&["--alpha", "NaN"], "--alpha");
    run(&["--alpha", "1.01"], "--alpha");
    run(&["--beta", "-1"], "--beta");
    run(&["--beta", "inf"], "--beta");
    run(&["--steps", "0"], "--steps");
    run(&["--steps", "-3"], "--steps");
    run(&["--bin", "0"], "--bin");
    run(&["--steps", "100", "--bin", "101"], "--bin");
    run(&["--depth", "100001"], "--depth");
    run(&["--call-cost", "0.5"], "--call-cost");
    run(&["--seed", "x"], "--seed");
    run(&["--frobnicate"], "--frobnicate");
    run(&["--stack", "maybe"], "--stack");
    run(&["--policy", "greedy"], "--policy");
    run(&["--epsilon", "-0.1"], "--epsilon");
    run(&["--target", "td"], "--target");
    run(&["--value", "mean"], "--value");
    run(&["--start", "corner"], "--start");
    run(&["--beta-schedule", "cosine"], "--beta-schedule");
    run(&["--beta-end", "nan"], "--beta-end");
    let cfg = {
        let s = Scratch::new();
        let c = s.file("c.toml", format!("map = {four:?}\n"));
        (s, c)
    };
    let out = cfg.0.path("out");
    let sweep = |extra: &[&str], culprit: &str| {
        let args: Vec<&str> = ["sweep", "--config", cfg.1.as_str(), "--out", out.to_str().unwrap()]
            .iter()
            .chain(extra)
            .copied()
            .collect();
        refused(&args, culprit);
        assert!(!out.exists());
    };
    // clap refuses them by the flag: "invalid value '3/3' for '--shard <K/N>': K must be below N ...".
    sweep(&["--shard", "3/3"], "for '--shard <K/N>': K must be below N");
    sweep(&["--shard", "4/3"], "--shard");
    sweep(&["--shard", "0/0"], "for '--shard <K/N>': N in K/N must be at least 1");
    sweep(&["--shard", "1"], "for '--shard <K/N>': expected K/N");
    sweep(&["--threads", "0"], "--threads");
    refused(&["throughput", "--map", &four, "--agents", "0"], "--agents");
    refused(&["throughput", "--map", &four, "--batch", "0"], "--batch");
}

#[test]
fn unusable_paths_are_refused_before_any_run() {
    let s = Scratch::new();
    let four = map("four-rooms.txt");
    refused(&["sweep", "--config", "no-such.toml", "--out", "x"], "no-such.toml");
    refused(&["sweep", "--config", &map(""), "--out", "x"], "maps");
    let config = s.file("c.toml", "map = \"no-such-map.txt\"\n");
    refused(&["sweep", "--config", &config, "--out", "x"], "no-such-map.txt");
    // An output directory that cannot be created: its parent is a regular file.
    let blocker = s.file("blocker", "");
    let config = s.file("ok.toml", format!("map = {four:?}\n"));
    refused(
        &["sweep", "--config", &config, "--out", &format!("{blocker}/out")],
        "cannot create the output directory",
    );
    // Output files that cannot be written, refused before the work; an existing file is not touched.
    refused(
        &["run", "--map", &four, "--out", &format!("{blocker}/curve.csv")],
        "cannot create the output file",
    );
    refused(
        &["maze", "--map", &four, "--out", &format!("{blocker}/maze.png")],
        "cannot create the output file",
    );
    refused(
        &[
            "genmap",
            "--width",
            "30",
            "--height",
            "30",
            "--landmarks",
            "4",
            "--out",
            &format!("{blocker}/g.txt"),
        ],
        "cannot create the output file",
    );
    let kept = s.file("kept.csv", "old contents\n");
    let out = rgoal()
        .args([
            "run", "--map", &four, "--steps", "100", "--bin", "10", "--alpha", "2", "--out", &kept,
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&kept).unwrap(), "old contents\n");
    refused(
        &["merge", s.dir.path().to_str().unwrap(), "--out", "x"],
        "not a sweep directory",
    );
    refused(
        &["plot", s.dir.path().to_str().unwrap()],
        s.dir.path().to_str().unwrap(),
    );
}
