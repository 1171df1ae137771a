//! No number from a file that disagrees with the journal (Reliability IV), through the real binary. A
//! sweep's manifest lists every file made from the journal with its checksum, written after them; every
//! reader (`compare`, `plot`, `report`, `agree`, `coverage`) refuses a directory a sweep is writing, one
//! whose last invocation (or growth) stopped before it made its files, and a file that is not the one
//! listed; and `sweep`, opening a complete directory, makes again every file that is missing or changed.
//! Each test is named after the case a hostile user found.

use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};
use std::time::{Duration, Instant};

use crate::common::{forge_checksums, kill_config, refused, rgoal, small_config, spawn_sweep, sweep};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A complete sweep of `common::small_config` (6 points x 3 seeds) in `dir/name`.
fn complete(dir: &Path, name: &str) -> PathBuf {
    let out = dir.join(name);
    sweep(&small_config(dir), &out, &["--quiet"]);
    out
}

/// A copy of every file of `from` (a sweep directory) in the new directory `to`.
fn copy(from: &Path, to: &Path) -> PathBuf {
    std::fs::create_dir_all(to).unwrap();
    for f in std::fs::read_dir(from).unwrap() {
        let f = f.unwrap();
        std::fs::copy(f.path(), to.join(f.file_name())).unwrap();
    }
    to.to_path_buf()
}

/// The analysis commands over `dir` (and `good`, a sound sweep of the same config, for `agree`), each
/// with what it reads: every one must be refused naming `culprit`.
fn every_reader_refuses(dir: &Path, good: &Path, culprit: &str) {
    let png = dir.parent().unwrap().join("never.png");
    let html = dir.parent().unwrap().join("never.html");
    let cases: Vec<Vec<&str>> = vec![
        vec!["compare", s(dir), "--by", "depth"],
        vec!["compare", s(dir), "--by", "depth", "--metric", "mean:0-10k"],
        vec!["plot", s(dir), "--out", s(&png)],
        vec!["plot", s(dir), "--interval", "percentile-bootstrap", "--out", s(&png)],
        vec!["plot", s(dir), "--kind", "final", "--x", "depth", "--out", s(&png)],
        vec!["report", s(dir), "--out", s(&html)],
        vec!["agree", s(good), s(dir)],
        vec![
            "coverage",
            s(dir),
            "--steps",
            "20000",
            "--sizes",
            "2",
            "--replications",
            "10",
        ],
    ];
    for args in cases {
        refused(&args, culprit);
    }
    assert!(!png.exists() && !html.exists());
}

/// The readers that read the file `name`, over `dir`: each refused naming `culprit`.
fn readers_of(name: &str, dir: &Path, culprit: &str) {
    let png = dir.parent().unwrap().join("never.png");
    let html = dir.parent().unwrap().join("r.html");
    let args: Vec<Vec<&str>> = match name {
        "runs.csv" | "runs.parquet" => vec![
            vec!["compare", s(dir), "--by", "depth", "--metric", "mean:0-10k"],
            vec!["plot", s(dir), "--interval", "percentile-bootstrap", "--out", s(&png)],
            vec![
                "coverage",
                s(dir),
                "--steps",
                "20000",
                "--sizes",
                "2",
                "--replications",
                "10",
            ],
        ],
        "metrics.csv" => vec![
            vec!["compare", s(dir), "--by", "depth"],
            vec!["plot", s(dir), "--kind", "final", "--x", "depth", "--out", s(&png)],
        ],
        "summary.csv" => vec![vec!["plot", s(dir), "--out", s(&png)]],
        "status.csv" => vec![vec!["report", s(dir), "--out", s(&html)]],
        other => panic!("no reader of {other}"),
    };
    for a in args {
        refused(&a, culprit);
    }
}

fn ok(out: Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{err}");
    err
}

fn compare_json(dir: &Path) -> String {
    let out = rgoal()
        .args(["compare", s(dir), "--by", "depth", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// A complete directory without its `runs.csv` (as `results/` is committed, the file left to be made on
/// demand): the same `sweep` makes it again from the journal, byte-identical, and leaves the manifest
/// byte-identical too (no invocation is added, since the directory is now the one it described), so
/// restoring the files of a clone changes nothing that is committed. A file that was changed, not
/// missing, is a remake that the manifest's history records.
#[test]
fn a_missing_runs_csv_is_restored_and_the_manifest_is_left_as_it_was() {
    let dir = tempfile::tempdir().unwrap();
    let good = complete(dir.path(), "good");
    let bare = copy(&good, &dir.path().join("bare"));
    std::fs::remove_file(bare.join("runs.csv")).unwrap();
    let manifest = std::fs::read(bare.join("manifest.toml")).unwrap();
    let err = ok(rgoal()
        .args(["sweep", "--config", s(&small_config(dir.path())), "--out", s(&bare)])
        .output()
        .unwrap());
    assert!(
        err.contains("runs.csv is missing, so its files were made again"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(bare.join("runs.csv")).unwrap(),
        std::fs::read(good.join("runs.csv")).unwrap()
    );
    assert_eq!(
        std::fs::read(bare.join("manifest.toml")).unwrap(),
        manifest,
        "the manifest changed"
    );
    // A changed file is not a restore: the remake is an invocation of the history.
    std::fs::write(bare.join("status.csv"), "changed\n").unwrap();
    ok(rgoal()
        .args(["sweep", "--config", s(&small_config(dir.path())), "--out", s(&bare)])
        .output()
        .unwrap());
    let after = std::fs::read_to_string(bare.join("manifest.toml")).unwrap();
    let before = String::from_utf8(manifest).unwrap();
    assert_eq!(
        after.matches("[[invocations]]").count(),
        before.matches("[[invocations]]").count() + 1,
        "{after}"
    );
}

/// `runs.csv` cut short by 3 lines: `compare --metric mean:A-B` and `plot --interval` used the shifted
/// rows and exited 0. Every reader of it refuses it by its checksum, and the same `sweep` makes it
/// again, byte-identical.
#[test]
fn runs_csv_cut_short_is_refused_by_every_reader_and_made_again_by_the_same_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let good = complete(dir.path(), "good");
    let cut = copy(&good, &dir.path().join("cut"));
    let text = std::fs::read_to_string(good.join("runs.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    std::fs::write(cut.join("runs.csv"), lines[..lines.len() - 3].join("\n") + "\n").unwrap();
    readers_of("runs.csv", &cut, "runs.csv: not the file rgoal made from the journal");
    // The advice names this directory, also when it is a copy (or was moved) since its sweep ran.
    refused(
        &["compare", s(&cut), "--by", "depth", "--metric", "mean:0-10k"],
        &format!("--out {} --quiet` to make it again from the journal", s(&cut)),
    );
    let err = ok(rgoal()
        .args(["sweep", "--config", s(&small_config(dir.path())), "--out", s(&cut)])
        .output()
        .unwrap());
    assert!(
        err.contains("runs.csv is not the file rgoal made (changed, cut or replaced), so its files were made again"),
        "{err}"
    );
    assert_eq!(std::fs::read(cut.join("runs.csv")).unwrap(), text.as_bytes());
    ok(rgoal()
        .args(["compare", s(&cut), "--by", "depth", "--metric", "mean:0-10k"])
        .output()
        .unwrap());
}

/// A row's `depth` changed to 77 drew a `depth=77` series. With the checksum forged too, the row is
/// still refused: it is not a run of the manifest's grid.
#[test]
fn a_runs_row_with_a_changed_parameter_is_refused_even_with_a_forged_checksum() {
    let dir = tempfile::tempdir().unwrap();
    let good = complete(dir.path(), "good");
    let text = std::fs::read_to_string(good.join("runs.csv")).unwrap();
    let k = text
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "depth")
        .unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut cells: Vec<String> = lines[1].split(',').map(str::to_string).collect();
    cells[k] = "77".into();
    lines[1] = cells.join(",");
    std::fs::write(good.join("runs.csv"), lines.join("\n") + "\n").unwrap();
    readers_of("runs.csv", &good, "runs.csv: not the file rgoal made");
    forge_checksums(&good);
    readers_of(
        "runs.csv",
        &good,
        "runs.csv:2: the parameters or the seed of this row are not those of run 0 in the sweep's manifest",
    );
}

/// The grid check is one for both files of runs: a `metrics.csv` row with a changed parameter, and a row
/// of either file naming a run the grid does not have, are refused by row (and column) even with the
/// checksums forged.
#[test]
fn a_row_that_is_no_run_of_the_grid_is_refused_in_metrics_and_runs_alike() {
    let dir = tempfile::tempdir().unwrap();
    let good = complete(dir.path(), "good");
    // Row 1 of `name` with column `column` set to `value`, checksums forged.
    let changed = |name: &str, column: &str, value: &str| {
        let copy = copy(&good, &dir.path().join(format!("{name}-{column}")));
        let text = std::fs::read_to_string(copy.join(name)).unwrap();
        let k = text
            .lines()
            .next()
            .unwrap()
            .split(',')
            .position(|c| c == column)
            .unwrap();
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let mut cells: Vec<String> = lines[1].split(',').map(str::to_string).collect();
        cells[k] = value.into();
        lines[1] = cells.join(",");
        std::fs::write(copy.join(name), lines.join("\n") + "\n").unwrap();
        forge_checksums(&copy);
        copy
    };
    readers_of(
        "metrics.csv",
        &changed("metrics.csv", "depth", "77"),
        "metrics.csv:2: the parameters or the seed of this row are not those of run 0 in the sweep's manifest",
    );
    for name in ["metrics.csv", "runs.csv"] {
        readers_of(
            name,
            &changed(name, "run_id", "999"),
            &format!("{name}:2:1: run 999 does not exist: the sweep of the manifest has 18 runs"),
        );
    }
}

/// With `plot --interval`, a run whose rows were missing from `runs.csv` was drawn with n = 3, without a
/// word. With the checksum forged, the file is refused by its run count; with a window cut off, by that
/// run's window count.
#[test]
fn a_run_missing_from_runs_csv_is_refused_even_with_a_forged_checksum() {
    let dir = tempfile::tempdir().unwrap();
    let good = complete(dir.path(), "good");
    let text = std::fs::read_to_string(good.join("runs.csv")).unwrap();
    let without_run_4: Vec<&str> = text.lines().filter(|l| !l.starts_with("4,")).collect();
    let missing = copy(&good, &dir.path().join("missing"));
    std::fs::write(missing.join("runs.csv"), without_run_4.join("\n") + "\n").unwrap();
    forge_checksums(&missing);
    readers_of("runs.csv", &missing, "holds 17 runs, but the manifest says 18 finished");
    let last_window_cut: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with("4,") || !l.contains(",main,20000,"))
        .collect();
    let short = copy(&good, &dir.path().join("short"));
    std::fs::write(short.join("runs.csv"), last_window_cut.join("\n") + "\n").unwrap();
    forge_checksums(&short);
    readers_of("runs.csv", &short, "run 4 has 9 windows, but its steps and bin make 10");
}

/// `runs.parquet`, `runs.csv` or `metrics.csv` damaged or deleted in a complete sweep could not be made
/// again: the same `sweep` said "nothing to run, no file written". It now checks every file made from
/// the journal when it opens a complete directory, and makes again what is missing or changed.
#[test]
fn damaged_or_deleted_files_of_a_complete_sweep_are_made_again_by_the_same_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let good = complete(dir.path(), "good");
    for (file, damage, why) in [
        ("metrics.csv", "delete", "metrics.csv is missing"),
        ("runs.csv", "delete", "runs.csv is missing"),
        ("summary.csv", "truncate", "summary.csv is not the file rgoal made"),
        ("status.csv", "append", "status.csv is not the file rgoal made"),
        ("episodes.csv", "delete", "episodes.csv is missing"),
    ] {
        let d = copy(&good, &dir.path().join(format!("{file}-{damage}")));
        let path = d.join(file);
        match damage {
            "delete" => std::fs::remove_file(&path).unwrap(),
            "truncate" => std::fs::write(&path, &std::fs::read(&path).unwrap()[..100]).unwrap(),
            _ => std::fs::write(&path, [std::fs::read(&path).unwrap(), b"0,x\n".to_vec()].concat()).unwrap(),
        }
        if file != "episodes.csv" {
            let culprit = match damage {
                "delete" => format!("{file}: missing: run `"),
                _ => format!("{file}: not the file rgoal made from the journal"),
            };
            readers_of(file, &d, &culprit);
        }
        let err = ok(rgoal()
            .args(["sweep", "--config", s(&config), "--out", s(&d)])
            .output()
            .unwrap());
        assert!(err.contains(why), "{file}: {err}");
        assert!(
            err.contains("so its files were made again from the journal (no run ran)"),
            "{err}"
        );
        assert_eq!(
            std::fs::read(&path).unwrap(),
            std::fs::read(good.join(file)).unwrap(),
            "{file}"
        );
        // Opened again, the sweep is whole: nothing is made again.
        let again = ok(rgoal()
            .args(["sweep", "--config", s(&config), "--out", s(&d)])
            .output()
            .unwrap());
        assert!(again.contains("nothing to run, no file written"), "{again}");
    }
}

/// A sweep killed (-9) while it ran left files of an earlier invocation beside a journal with more runs.
/// Every reader refuses it, with the command that finishes it; that command makes the files.
#[test]
fn a_sweep_killed_before_it_made_its_files_is_refused_until_the_same_command_finishes_it() {
    let dir = tempfile::tempdir().unwrap();
    let good = complete(dir.path(), "good");
    let config = small_config(dir.path());
    let killed = copy(&good, &dir.path().join("killed"));
    // What a kill -9 leaves: the manifest an invocation writes first (its files not yet made).
    let manifest = std::fs::read_to_string(killed.join("manifest.toml")).unwrap();
    assert!(manifest.contains("files_made = true\n"));
    std::fs::write(
        killed.join("manifest.toml"),
        manifest
            .replace("files_made = true\n", "files_made = false\n")
            .replace("complete = true\n", "complete = false\n"),
    )
    .unwrap();
    every_reader_refuses(
        &killed,
        &good,
        "the last invocation on this directory stopped before it made its files",
    );
    let err = refused(&["compare", s(&killed), "--by", "depth"], "run it again (`");
    assert!(err.contains("sweep --config"), "{err}");
    ok(rgoal()
        .args(["sweep", "--config", s(&config), "--out", s(&killed), "--quiet"])
        .output()
        .unwrap());
    assert_eq!(compare_json(&killed), compare_json(&good));
}

/// The same with a real kill -9 in the middle of a sweep.
#[test]
fn a_real_kill_mid_sweep_is_refused_by_a_reader_until_resumed() {
    let dir = tempfile::tempdir().unwrap();
    let config = kill_config(dir.path());
    let out = dir.path().join("out");
    let mut child = spawn_sweep(&config, &out, &[], Stdio::null());
    let deadline = Instant::now() + Duration::from_secs(60);
    while crate::common::journaled(&out) < 2 && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    refused(
        &["compare", s(&out), "--by", "depth"],
        "stopped before it made its files",
    );
    ok(rgoal()
        .args(["sweep", "--config", s(&config), "--out", s(&out), "--quiet"])
        .output()
        .unwrap());
    ok(rgoal().args(["compare", s(&out), "--by", "depth"]).output().unwrap());
}

/// `compare`, `plot`, `report` and `agree` on a directory a sweep was writing said "cannot read the
/// metrics: No such file"; `plot --interval` and `coverage` read the partial `runs.csv` without a word.
/// Each says that a sweep, by its process id, is writing the directory.
#[test]
fn a_directory_a_sweep_is_writing_is_refused_naming_the_sweeps_pid() {
    let dir = tempfile::tempdir().unwrap();
    let good = complete(dir.path(), "good");
    let config = kill_config(dir.path());
    let out = dir.path().join("live");
    let mut child = spawn_sweep(&config, &out, &[], Stdio::null());
    let deadline = Instant::now() + Duration::from_secs(60);
    while crate::common::journaled(&out) < 1 && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    let culprit = format!("a sweep (rgoal process {}) is writing this directory", child.id());
    let still_running = child.try_wait().unwrap().is_none();
    if still_running {
        every_reader_refuses(&out, &good, &culprit);
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        still_running,
        "the sweep ended before the readers were tried: make kill_config longer"
    );
}

/// A kill -9 of a growth after its commit left the new manifest with the old journal: `report`, `plot`,
/// `agree` and `compare` said a row's parameters were not the manifest's. They say the growth is
/// unfinished and that the same `sweep` finishes it, which it does.
#[test]
fn a_growth_killed_after_its_commit_is_named_as_unfinished_by_every_reader() {
    let dir = tempfile::tempdir().unwrap();
    let good = complete(dir.path(), "good");
    let grown_config = dir.path().join("grown.toml");
    let small = std::fs::read_to_string(small_config(dir.path())).unwrap();
    std::fs::write(&grown_config, small.replace("seeds = 3", "seeds = 4")).unwrap();
    let fresh = dir.path().join("fresh");
    sweep(&grown_config, &fresh, &["--quiet"]);
    // After the commit: the new manifest (its files not made), the old journal, the grown one beside it.
    let after = copy(&good, &dir.path().join("after"));
    let manifest = std::fs::read_to_string(fresh.join("manifest.toml")).unwrap();
    std::fs::write(
        after.join("manifest.toml"),
        manifest
            .replace("files_made = true\n", "files_made = false\n")
            .replace("complete = true\n", "complete = false\n"),
    )
    .unwrap();
    std::fs::copy(fresh.join("journal.jsonl"), after.join("journal.jsonl.grown")).unwrap();
    every_reader_refuses(&after, &good, "the growth of this sweep was stopped after its commit");
    ok(rgoal()
        .args(["sweep", "--config", s(&grown_config), "--out", s(&after), "--quiet"])
        .output()
        .unwrap());
    assert_eq!(compare_json(&after), compare_json(&fresh));
}

/// A manifest of an rgoal before the checksums: every reader refuses it with the command that records
/// them, and that command (no run runs) makes the files again and records them.
#[test]
fn a_sweep_of_an_older_rgoal_is_read_once_its_command_records_its_checksums() {
    let dir = tempfile::tempdir().unwrap();
    let good = complete(dir.path(), "good");
    let old = copy(&good, &dir.path().join("old"));
    let mut m: toml::Table = std::fs::read_to_string(old.join("manifest.toml"))
        .unwrap()
        .parse()
        .unwrap();
    m.remove("files_made");
    m.remove("files");
    std::fs::write(old.join("manifest.toml"), toml::to_string(&m).unwrap()).unwrap();
    every_reader_refuses(&old, &good, "an older rgoal made this sweep, without the checksums");
    let err = ok(rgoal()
        .args(["sweep", "--config", s(&small_config(dir.path())), "--out", s(&old)])
        .output()
        .unwrap());
    assert!(
        err.contains("an older rgoal made its files, without checksums, so its files were made again"),
        "{err}"
    );
    assert_eq!(compare_json(&old), compare_json(&good));
}

/// A Parquet sweep's `runs.parquet` with one byte changed is refused by every reader of it, by the
/// checksum of the bytes it then parses (they are read once, checked, then decoded).
#[cfg(feature = "parquet")]
#[test]
fn a_changed_runs_parquet_is_refused_by_its_checksum() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("parquet.toml");
    let text = std::fs::read_to_string(small_config(dir.path())).unwrap();
    std::fs::write(&config, format!("{text}format = \"parquet\"\n")).unwrap();
    let parquet = dir.path().join("parquet");
    sweep(&config, &parquet, &["--quiet"]);
    let path = parquet.join("runs.parquet");
    let mut bytes = std::fs::read(&path).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x01;
    std::fs::write(&path, bytes).unwrap();
    readers_of(
        "runs.parquet",
        &parquet,
        "runs.parquet: not the file rgoal made from the journal",
    );
}

/// A Parquet sweep with a stale or foreign `runs.csv` beside its `runs.parquet`: the CSV was read
/// silently. The file the manifest names is read, and a second file that disagrees with it is refused.
#[cfg(feature = "parquet")]
#[test]
fn a_stale_runs_csv_beside_runs_parquet_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let csv = complete(dir.path(), "csv");
    let config = dir.path().join("parquet.toml");
    let text = std::fs::read_to_string(small_config(dir.path())).unwrap();
    std::fs::write(&config, format!("{text}format = \"parquet\"\n")).unwrap();
    let parquet = dir.path().join("parquet");
    sweep(&config, &parquet, &["--quiet"]);
    // The same rows beside it: read as they are (a user's export of the same runs).
    std::fs::copy(csv.join("runs.csv"), parquet.join("runs.csv")).unwrap();
    ok(rgoal()
        .args(["compare", s(&parquet), "--by", "depth", "--metric", "mean:0-10k"])
        .output()
        .unwrap());
    // Another sweep's rows beside it: refused.
    let other = dir.path().join("other.toml");
    std::fs::write(&other, text.replace("steps = 20_000", "steps = 18_000")).unwrap();
    let stale = dir.path().join("stale");
    sweep(&other, &stale, &["--quiet"]);
    std::fs::copy(stale.join("runs.csv"), parquet.join("runs.csv")).unwrap();
    readers_of(
        "runs.parquet",
        &parquet,
        "runs.csv: beside runs.parquet, the per-window rows this sweep's manifest names",
    );
    std::fs::remove_file(parquet.join("runs.csv")).unwrap();
    ok(rgoal()
        .args(["compare", s(&parquet), "--by", "depth", "--metric", "mean:0-10k"])
        .output()
        .unwrap());
}
