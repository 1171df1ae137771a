//! Fixtures shared by the test modules: corridor maps, a flat table, a row with hand-chosen values and a
//! tolerance for the hand-worked updates (`update.rs`, `variants.rs`), the check of a refused command
//! line, and the sweep configs and helpers of the sweep tests (`cli_sweep.rs`, `reliability.rs`).
#![allow(dead_code)] // Each test file uses its own share of these.

use std::path::{Path, PathBuf};
use std::process::{Command as StdCommand, Stdio};

use assert_cmd::Command;

use rgoal::agent::EpisodeLimits;
use rgoal::agent::{QInit, QTable};
use rgoal::base::rng::seeded_stream;
use rgoal::world::Env;
use rgoal::world::{Landmark, Maze};

pub(crate) const L0: Landmark = Landmark(0);
pub(crate) const L1: Landmark = Landmark(1);
pub(crate) const L2: Landmark = Landmark(2);
pub(crate) const L3: Landmark = Landmark(3);

/// `#m..m#`: c0 (L0), c1, c2, c3 (L1).
pub(crate) const CORRIDOR: &str = "######\n#m..m#\n######\n";
/// `#m.m.m#`: c0 (L0), c1, c2 (L1), c3, c4 (L2).
pub(crate) const THREE: &str = "#######\n#m.m.m#\n#######\n";
/// `#m.m.m.m#`: c0 (L0), c1, c2 (L1), c3, c4 (L2), c5, c6 (L3).
pub(crate) const FOUR: &str = "#########\n#m.m.m.m#\n#########\n";

/// Row (c0, L1) of the corridor: E = -2, the other 7 moves -4, C_0 = -3, C_1 = -4.
pub(crate) const HAND_ROW: [f32; 10] = [-2.0, -4.0, -4.0, -4.0, -4.0, -4.0, -4.0, -4.0, -3.0, -4.0];

/// Limits that no hand-worked episode reaches.
pub(crate) const LIMITS: EpisodeLimits = EpisodeLimits {
    calls: true,
    budget: u64::MAX,
    max_steps: 1000,
    max_virtual: 1000,
};

/// A test that cannot run here (a tool or a feature of the system is missing) says so, as
/// `SKIPPED: why`, and passes; unless `RGOAL_REQUIRE_ALL=1` is set (as `.ci/run` sets it, where every
/// tool is installed), when it fails naming what is missing: a green run then proves that every test ran.
/// Call it as `return skip("...")`.
pub(crate) fn skip(why: &str) {
    if std::env::var_os("RGOAL_REQUIRE_ALL").is_some_and(|v| v == "1") {
        panic!("SKIPPED is a failure with RGOAL_REQUIRE_ALL=1: {why}");
    }
    eprintln!("SKIPPED: {why}");
}

pub(crate) fn env(text: &str) -> Env {
    Env::new(Maze::parse(text, Path::new("corridor.txt")).unwrap())
}

/// A table of -50 everywhere (no noise), 0 on the rows where s == g.
pub(crate) fn flat_table(env: &Env) -> QTable {
    QTable::new(
        env,
        QInit {
            value: -50.0,
            noise: 0.0,
        },
        &mut seeded_stream(0, 0, 0),
    )
}

pub(crate) fn close(got: f32, want: f64) {
    assert!((f64::from(got) - want).abs() < 1e-5, "got {got}, want {want}");
}

/// Runs rgoal with `args` and checks the refusal: status 2, `culprit` in the message, no panic and no
/// backtrace, nothing on stdout. Returns stderr.
pub(crate) fn refused(args: &[&str], culprit: &str) -> String {
    let out = assert_cmd::Command::cargo_bin("rgoal")
        .unwrap()
        .args(args)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(err.contains(culprit), "{args:?}: {err:?} does not name {culprit:?}");
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "{args:?}: {err}"
    );
    assert!(out.stdout.is_empty(), "{args:?} printed a result");
    err
}

/// The files that must be byte-identical between sweeps of the same config (the manifest holds times
/// and the command line, so it is compared by its `config` table instead).
pub(crate) const FILES: [&str; 6] = [
    "journal.jsonl",
    "runs.csv",
    "summary.csv",
    "episodes.csv",
    "status.csv",
    "metrics.csv",
];

pub(crate) fn rgoal() -> Command {
    Command::cargo_bin("rgoal").unwrap()
}

pub(crate) fn map(name: &str) -> String {
    format!("{}/maps/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// A config file in `dir`: 6 grid points x 3 seeds of short runs on the four-rooms map.
pub(crate) fn small_config(dir: &Path) -> PathBuf {
    let path = dir.join("sweep.toml");
    std::fs::write(&path, small_config_text()).unwrap();
    path
}

/// The text of [`small_config`].
pub(crate) fn small_config_text() -> String {
    format!(
        "map = {:?}\nsteps = 20_000\nbin = 2_000\nseeds = 3\ndepth = [0, 2, 100]\nthink = [0, 2]\n",
        map("four-rooms.txt")
    )
}

/// Sweeps `config` as `n` shards into `dir/s0`, `dir/s1`, ... and merges them into `dir/merged`;
/// returns the shards' directories and the merge's.
pub(crate) fn shards_merged(config: &Path, dir: &Path, n: u64) -> (Vec<PathBuf>, PathBuf) {
    let shards: Vec<PathBuf> = (0..n).map(|k| dir.join(format!("s{k}"))).collect();
    for (k, shard) in shards.iter().enumerate() {
        sweep(config, shard, &["--shard", &format!("{k}/{n}"), "--quiet"]);
    }
    let merged = dir.join("merged");
    rgoal()
        .arg("merge")
        .args(&shards)
        .arg("--out")
        .arg(&merged)
        .assert()
        .success();
    (shards, merged)
}

pub(crate) fn sweep(config: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let out = rgoal()
        .arg("sweep")
        .arg("--config")
        .arg(config)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    out
}

pub(crate) fn assert_same_files(a: &Path, b: &Path) {
    for f in FILES {
        let x = std::fs::read(a.join(f)).unwrap_or_else(|e| panic!("{}: {e}", a.join(f).display()));
        let y = std::fs::read(b.join(f)).unwrap_or_else(|e| panic!("{}: {e}", b.join(f).display()));
        assert!(x == y, "{f} differs between {} and {}", a.display(), b.display());
    }
    let config = |d: &Path| {
        let m: toml::Table = std::fs::read_to_string(d.join("manifest.toml"))
            .unwrap()
            .parse()
            .unwrap();
        m["config"].clone()
    };
    assert_eq!(config(a), config(b));
}

/// Writes the checksums of `dir`'s files, as they are now, into its manifest, as if rgoal had made them:
/// a forgery, so that a test of a hand-edited file reaches the checks of what a file holds that stand
/// behind the checksum (which refuses any edit first). Files the manifest does not list are left out.
pub(crate) fn forge_checksums(dir: &Path) {
    use std::hash::Hasher;
    let path = dir.join("manifest.toml");
    let mut m: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
    let files = m
        .get_mut("files")
        .and_then(toml::Value::as_table_mut)
        .expect("a manifest with checksums");
    for (name, sum) in files.iter_mut() {
        let bytes = std::fs::read(dir.join(name)).unwrap();
        let mut h = twox_hash::XxHash3_64::default();
        h.write(&bytes);
        let sum = sum.as_table_mut().unwrap();
        sum.insert("bytes".into(), toml::Value::Integer(bytes.len() as i64));
        sum.insert("xxh3".into(), toml::Value::String(format!("{:016x}", h.finish())));
    }
    std::fs::write(&path, toml::to_string(&m).unwrap()).unwrap();
}

/// The rows of a `rgoal run --out` curve, header dropped.
pub(crate) fn curve_rows(curve: &Path) -> Vec<String> {
    std::fs::read_to_string(curve)
        .unwrap()
        .lines()
        .skip(1)
        .map(str::to_string)
        .collect()
}

/// Run `run_id`'s rows of a sweep's runs.csv, cut to the curve's columns (from `phase` on).
pub(crate) fn run_curve(dir: &Path, run_id: u64) -> Vec<String> {
    let runs = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
    let phase = runs
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "phase")
        .unwrap();
    let prefix = format!("{run_id},");
    runs.lines()
        .skip(1)
        .filter(|l| l.starts_with(&prefix))
        .map(|l| l.split(',').skip(phase).collect::<Vec<_>>().join(","))
        .collect()
}

/// The number of runs a sweep directory's journal holds (0 before it exists).
pub(crate) fn journaled(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("journal.jsonl")).map_or(0, |j| j.lines().count())
}

/// Starts `rgoal sweep --config CONFIG --out OUT --quiet EXTRA...` without waiting for it.
pub(crate) fn spawn_sweep(config: &Path, out: &Path, extra: &[&str], stderr: Stdio) -> std::process::Child {
    StdCommand::new(assert_cmd::cargo::cargo_bin("rgoal"))
        .arg("sweep")
        .arg("--config")
        .arg(config)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .args(extra)
        .stdout(Stdio::null())
        .stderr(stderr)
        .spawn()
        .unwrap()
}

/// A 40-run config on which a sweep takes about a second (runs 20 times longer in a release build).
pub(crate) fn kill_config(dir: &Path) -> PathBuf {
    let path = dir.join("kill.toml");
    let steps = if cfg!(debug_assertions) { 60_000 } else { 1_200_000 };
    let text = format!(
        "map = {:?}\nsteps = {steps}\nbin = 6_000\nseeds = 10\ndepth = [0, 4, 100]\nthink = [0, 1]\n",
        map("four-rooms.txt")
    );
    std::fs::write(&path, text).unwrap();
    path
}

/// A small sweep of `small_config` (depth in {0, 2, 100} x think in {0, 2}, 3 seeds), in a fresh
/// directory: the directory and the sweep's output.
pub(crate) fn small_sweep() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let out = dir.path().join("sweep");
    sweep(&config, &out, &["--quiet"]);
    (dir, out)
}
