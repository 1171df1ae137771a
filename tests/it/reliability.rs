//! The rules of "Reliability II", each through the real binary with several instances: nothing is
//! clobbered, a sweep directory has one writer, the journal is verifiable, sizes are bounded before
//! allocation, inputs are bounded regular files, output errors are errors, `rgoal plot` validates, a
//! merge with runs missing writes nothing. The signal rule is in `cli_sweep.rs`.

use std::path::{Path, PathBuf};
use std::process::{Command as StdCommand, Stdio};
use std::time::{Duration, Instant};

use crate::common::{FILES, assert_same_files, kill_config, map, refused, rgoal, small_config, spawn_sweep, sweep};

fn mkfifo(path: &Path) -> bool {
    StdCommand::new("mkfifo").arg(path).status().is_ok_and(|s| s.success())
}

/// Runs rgoal with `args`, and fails the test if it has not ended within `secs` (a hang).
fn run_within(args: &[&str], secs: u64) -> std::process::Output {
    let mut child = StdCommand::new(assert_cmd::cargo::cargo_bin("rgoal"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > Duration::from_secs(secs) {
            let _ = child.kill();
            panic!("rgoal {args:?} hung for {secs} s");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    child.wait_with_output().unwrap()
}

const FAST: [&str; 4] = ["--steps", "2000", "--bin", "1000"];

#[test]
fn outputs_that_are_not_regular_files_are_refused_before_any_work_and_left_alone() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("a-directory");
    std::fs::create_dir(&sub).unwrap();
    let fifo = dir.path().join("a-fifo");
    let has_fifo = mkfifo(&fifo);
    let four = map("four-rooms.txt");
    let mut targets: Vec<(PathBuf, &str)> = vec![(sub.clone(), "a directory"), ("/dev/full".into(), "a device")];
    match has_fifo {
        true => targets.push((fifo.clone(), "a FIFO")),
        false => crate::common::skip("mkfifo could not make a FIFO: the FIFO case is left out"),
    }
    for (target, what) in &targets {
        let t = target.to_str().unwrap();
        let run: Vec<&str> = [&["run", "--map", &four, "--out", t][..], &FAST].concat();
        refused(&run, what);
        refused(&["maze", "--map", &four, "--out", t], what);
        let route: Vec<&str> = [
            &["route", "--map", &four, "--from", "0", "--to", "1", "--out", t][..],
            &FAST,
        ]
        .concat();
        refused(&route, what);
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
                t,
            ],
            what,
        );
    }
    assert!(sub.is_dir());
    if has_fifo {
        use std::os::unix::fs::FileTypeExt;
        assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    }
    // A directory output of a sweep must be a directory.
    let file = dir.path().join("plain-file");
    std::fs::write(&file, "keep").unwrap();
    let config = small_config(dir.path());
    let f = file.to_str().unwrap();
    refused(
        &["sweep", "--config", config.to_str().unwrap(), "--out", f],
        "this is a file, not a directory",
    );
    refused(&["reproduce", "--quick", "--out", f], "this is a file, not a directory");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep");
}

#[test]
fn a_symlink_output_is_written_through_and_stays_a_link() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("target.png");
    std::fs::write(&target, "old").unwrap();
    let link = dir.path().join("link.png");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let out = rgoal()
        .args(["maze", "--map", &map("four-rooms.txt"), "--out", link.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert!(std::fs::read(&target).unwrap().starts_with(b"\x89PNG"));
}

#[test]
fn an_output_that_is_one_of_the_inputs_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("victim.txt");
    std::fs::copy(map("four-rooms.txt"), &victim).unwrap();
    let before = std::fs::read(&victim).unwrap();
    let alias = dir.path().join("alias.txt");
    std::os::unix::fs::symlink(&victim, &alias).unwrap();
    let hard = dir.path().join("hard.txt");
    std::fs::hard_link(&victim, &hard).unwrap();
    let v = victim.to_str().unwrap();
    for out in [&victim, &alias, &hard] {
        let o = out.to_str().unwrap();
        refused(&[&["run", "--map", v, "--out", o][..], &FAST].concat(), "also an input");
        refused(&["maze", "--map", v, "--out", o], "also an input");
    }
    assert_eq!(std::fs::read(&victim).unwrap(), before);
    // `rgoal plot DIR --out DIR/journal.jsonl` would replace the sweep's record with a picture.
    let config = small_config(dir.path());
    let swept = dir.path().join("swept");
    sweep(&config, &swept, &["--quiet"]);
    let d = swept.to_str().unwrap();
    for f in [
        "journal.jsonl",
        "summary.csv",
        "manifest.toml",
        "runs.csv",
        "metrics.csv",
    ] {
        let before = std::fs::read(swept.join(f)).unwrap();
        // Named directly, it is refused by its extension; through a link named .png, as an input.
        refused(&["plot", d, "--out", swept.join(f).to_str().unwrap()], "--out");
        let alias = dir.path().join(format!("alias-{f}.png"));
        std::os::unix::fs::symlink(swept.join(f), &alias).unwrap();
        refused(&["plot", d, "--out", alias.to_str().unwrap()], "also an input");
        assert_eq!(std::fs::read(swept.join(f)).unwrap(), before, "{f}");
    }
}

/// Two sweeps on one directory, started together and 0.3 s apart (the timing that lost runs): the
/// second is refused at once with the holder's pid, the first finishes, and its files are whole.
#[test]
fn a_second_writer_of_a_sweep_directory_is_refused_with_the_holders_pid() {
    let dir = tempfile::tempdir().unwrap();
    let config = kill_config(dir.path());
    let whole = dir.path().join("whole");
    sweep(&config, &whole, &["--quiet"]);
    for delay in [0, 300] {
        let out = dir.path().join(format!("shared-{delay}"));
        let first = spawn_sweep(&config, &out, &["--threads", "1"], Stdio::piped());
        let pid = first.id();
        // The lock is taken as the directory is opened; wait for it before the second starts.
        let t0 = Instant::now();
        while !std::fs::read_to_string(out.join(".lock")).is_ok_and(|p| p.trim() == pid.to_string()) {
            assert!(t0.elapsed() < Duration::from_secs(20), "the first sweep never locked");
            std::thread::sleep(Duration::from_millis(2));
        }
        std::thread::sleep(Duration::from_millis(delay));
        let second = refused(
            &[
                "sweep",
                "--config",
                config.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--quiet",
            ],
            &format!("rgoal process {pid} is writing to this directory"),
        );
        assert!(!second.contains("done"), "{second}");
        let first = first.wait_with_output().unwrap();
        assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
        assert_same_files(&whole, &out);
    }
}

/// A sweep of `small_config` in `dir/name`, and the lines of its journal.
fn swept(dir: &Path, name: &str) -> (PathBuf, PathBuf, Vec<String>) {
    let config = small_config(dir);
    let out = dir.join(name);
    sweep(&config, &out, &["--quiet"]);
    let lines = std::fs::read_to_string(out.join("journal.jsonl"))
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect();
    (config, out, lines)
}

/// Writes `lines` as the journal of `out`.
fn write_journal(out: &Path, lines: &[String]) {
    std::fs::write(
        out.join("journal.jsonl"),
        lines.iter().map(|l| format!("{l}\n")).collect::<String>(),
    )
    .unwrap();
}

#[test]
fn a_bad_journal_line_anywhere_is_reported_by_number_and_repair_reruns_only_its_run() {
    let dir = tempfile::tempdir().unwrap();
    let (config, whole, lines) = swept(dir.path(), "whole");
    let c = config.to_str().unwrap();
    assert_eq!(lines.len(), 18);
    let damaged = |i: usize, line: &str| {
        let mut l = lines.clone();
        l[i] = line.to_string();
        l
    };
    let flipped = lines[9].replacen("\"steps\":", "\"steps\":1", 1);
    let cases: Vec<(&str, Vec<String>, usize, &str)> = vec![
        ("start", damaged(0, "garbage"), 1, "no checksum"),
        ("middle", damaged(9, &flipped), 10, "checksum does not match"),
        ("end", damaged(17, "{\"run_id\":17}"), 18, "no checksum"),
        ("empty line", damaged(5, ""), 6, "no checksum"),
        (
            "BOM",
            damaged(0, &format!("\u{feff}{}", lines[0])),
            1,
            "checksum does not match",
        ),
    ];
    for (name, journal, line, why) in cases {
        let out = dir.path().join(name.replace(' ', "-"));
        std::fs::create_dir(&out).unwrap();
        for f in std::fs::read_dir(&whole).unwrap() {
            let f = f.unwrap().path();
            std::fs::copy(&f, out.join(f.file_name().unwrap())).unwrap();
        }
        write_journal(&out, &journal);
        let o = out.to_str().unwrap();
        let err = refused(
            &["sweep", "--config", c, "--out", o],
            &format!("journal.jsonl:{line}: "),
        );
        assert!(err.contains(why) && err.contains("--repair"), "{name}: {err}");
        let repaired = sweep(&config, &out, &["--repair"]);
        let note = String::from_utf8_lossy(&repaired.stderr);
        assert!(
            note.contains(&format!("dropped 1 bad line(s) (line {line}: ")),
            "{name}: {note}"
        );
        assert!(note.contains("18 of 18 in shard 0/1 now done"), "{name}: {note}");
        assert!(note.contains("1 runs in this invocation"), "{name}: {note}");
        assert_same_files(&whole, &out);
    }
}

#[test]
fn a_torn_last_line_is_dropped_silently_and_its_run_reruns() {
    let dir = tempfile::tempdir().unwrap();
    let (config, whole, lines) = swept(dir.path(), "whole");
    let out = dir.path().join("torn");
    sweep(&config, &out, &["--quiet"]);
    let mut text: String = lines[..17].iter().map(|l| format!("{l}\n")).collect();
    text.push_str(&lines[17][..40]);
    std::fs::write(out.join("journal.jsonl"), text).unwrap();
    sweep(&config, &out, &["--quiet"]);
    assert_same_files(&whole, &out);
}

#[test]
fn lines_of_another_sweep_and_a_journal_without_its_manifest_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (config, whole, lines) = swept(dir.path(), "whole");
    // Another sweep: the same grid with another beta.
    let other_config = dir.path().join("other.toml");
    std::fs::write(
        &other_config,
        std::fs::read_to_string(&config).unwrap() + "beta = 3.0\n",
    )
    .unwrap();
    let other = dir.path().join("other");
    sweep(&other_config, &other, &["--quiet"]);
    let foreign: Vec<String> = std::fs::read_to_string(other.join("journal.jsonl"))
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect();
    // One line spliced in from the other sweep.
    let mut spliced = lines.clone();
    spliced[4] = foreign[4].clone();
    write_journal(&whole, &spliced);
    let w = whole.to_str().unwrap();
    refused(
        &["sweep", "--config", config.to_str().unwrap(), "--out", w],
        "journal.jsonl:5: run 4 is of another sweep",
    );
    // The other sweep's journal, without its manifest, under this config.
    let adopted = dir.path().join("adopted");
    std::fs::create_dir(&adopted).unwrap();
    std::fs::copy(other.join("journal.jsonl"), adopted.join("journal.jsonl")).unwrap();
    let a = adopted.to_str().unwrap();
    refused(
        &["sweep", "--config", config.to_str().unwrap(), "--out", a],
        "a journal without its manifest.toml",
    );
    // Nothing but the lock (taken before the directory is read, so that no other writer can interfere).
    let names: Vec<String> = std::fs::read_dir(&adopted)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "a refused sweep wrote into the directory: {names:?}");
    assert!(names.contains(&".lock".to_string()));
}

#[test]
fn every_size_that_becomes_memory_is_bounded_before_it_is_allocated() {
    let four = map("four-rooms.txt");
    // A run: windows (steps / bin), thought episodes, the step count itself.
    refused(
        &["run", "--map", &four, "--steps", "100000000000", "--bin", "1"],
        "--bin: steps / bin = 100000000000",
    );
    refused(
        &[
            "run",
            "--map",
            &four,
            "--steps",
            "18446744073709551615",
            "--bin",
            "1000",
        ],
        "--steps",
    );
    refused(
        &["run", "--map", &four, "--think", "1000000000"],
        "--think: must be at most 100000",
    );
    refused(&["run", "--map", &four, "--threads", "3"], "--threads");
    refused(&["throughput", "--map", &four, "--threads", "100000"], "--threads");
    refused(&["throughput", "--map", &four, "--batch", "1000"], "--batch");
    // A sweep: the same in a config, the bootstrap, the grid, the seeds; nothing is left behind.
    let dir = tempfile::tempdir().unwrap();
    let big_axis: String = (0..10_001).map(|i| i.to_string()).collect::<Vec<_>>().join(", ");
    let cases = [
        ("steps = 100000000000\nbin = 1\n", "bin: steps / bin"),
        ("bootstrap = 100000000000\n", "bootstrap: 100000000000 resamples"),
        ("seeds = 1000000000000\n", "seeds: 1 grid points x 1000000000000 seeds"),
        (
            "seeds = 1000\nsteps = 10000000\nbin = 1\n",
            "seeds: 1000 runs of up to 10000000 score windows",
        ),
        (
            &*format!("depth = [{big_axis}]\nthink = [{big_axis}]\n"),
            "grid: the axes (depth x think)",
        ),
        ("think = 1000000000\n", "think: must be at most"),
    ];
    for (i, (keys, culprit)) in cases.iter().enumerate() {
        let config = dir.path().join(format!("c{i}.toml"));
        std::fs::write(&config, format!("map = {four:?}\n{keys}")).unwrap();
        let out = dir.path().join(format!("out{i}"));
        let t0 = Instant::now();
        refused(
            &[
                "sweep",
                "--config",
                config.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            culprit,
        );
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "{keys}: refused only after {:?}",
            t0.elapsed()
        );
        assert!(!out.exists(), "{keys}: a refused sweep created its directory");
    }
}

#[test]
fn inputs_that_are_devices_fifos_or_too_large_are_refused_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo");
    let mut inputs: Vec<(String, &str)> = vec![("/dev/zero".into(), "a device")];
    match mkfifo(&fifo) {
        true => inputs.push((fifo.to_str().unwrap().into(), "a FIFO")),
        false => crate::common::skip("mkfifo could not make a FIFO: the FIFO case is left out"),
    }
    for (input, what) in &inputs {
        let run = run_within(&["run", "--map", input], 10);
        assert_eq!(run.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&run.stderr).contains(what));
        let out = dir.path().join("out");
        let sweep = run_within(&["sweep", "--config", input, "--out", out.to_str().unwrap()], 10);
        assert_eq!(sweep.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&sweep.stderr).contains(what));
    }
    let big = dir.path().join("big.toml");
    std::fs::write(&big, "#".repeat(2 << 20)).unwrap();
    refused(
        &["sweep", "--config", big.to_str().unwrap(), "--out", "unused"],
        "more than the limit",
    );
}

#[test]
fn stdout_and_stderr_failures_are_exit_statuses_and_a_broken_pipe_is_not_a_failure() {
    let four = map("four-rooms.txt");
    let run = |redirect: &str| {
        StdCommand::new("sh")
            .arg("-c")
            .arg(format!(
                "{} run --map {four} --steps 2000 --bin 1000 --json {redirect}",
                assert_cmd::cargo::cargo_bin("rgoal").display()
            ))
            .output()
            .unwrap()
    };
    let full = run(">/dev/full");
    assert_eq!(full.status.code(), Some(1));
    let err = String::from_utf8_lossy(&full.stderr);
    assert!(
        err.contains("cannot write the output") && !err.contains("panicked"),
        "{err}"
    );
    // A closed stdout is reopened on /dev/null by the Rust runtime before main (see cli/output.rs): the
    // text is discarded as there, and nothing panics.
    let closed = run(">&-");
    assert_eq!(
        closed.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&closed.stderr)
    );
    // An error message that cannot be written still gives the error's status, not a panic's 101.
    let missing = StdCommand::new("sh")
        .arg("-c")
        .arg(format!(
            "{} run --map nonexistent.txt 2>/dev/full",
            assert_cmd::cargo::cargo_bin("rgoal").display()
        ))
        .status()
        .unwrap();
    assert_eq!(missing.code(), Some(2));
    // A reader that leaves early: the command still ends well.
    let piped = run("| head -c 1 >/dev/null; exit ${PIPESTATUS:-0}");
    assert!(piped.status.success());
    let mut child = StdCommand::new(assert_cmd::cargo::cargo_bin("rgoal"))
        .args(["run", "--map", &four, "--steps", "2000", "--bin", "1000", "--json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    assert_eq!(
        child.wait().unwrap().code(),
        Some(0),
        "a closed pipe failed the command"
    );
}

#[test]
fn plot_refuses_a_summary_it_cannot_trust_by_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let (_, out, _) = swept(dir.path(), "swept");
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let header = summary.lines().next().unwrap().to_string();
    let columns: Vec<&str> = header.split(',').collect();
    let col = |name: &str| columns.iter().position(|c| *c == name).unwrap();
    let edit = |row: usize, name: &str, value: &str| {
        let mut lines: Vec<String> = summary.lines().map(str::to_string).collect();
        let mut fields: Vec<String> = lines[row].split(',').map(str::to_string).collect();
        fields[col(name)] = value.into();
        lines[row] = fields.join(",");
        lines.join("\n") + "\n"
    };
    let (mean, step) = (col("mean") + 1, col("step") + 1);
    let cases = vec![
        (edit(3, "mean", "inf"), format!("summary.csv:4:{mean}: mean is inf")),
        (edit(2, "step", "-10"), "summary.csv:3".to_string()),
        (edit(2, "ci_low", "0.9"), format!("summary.csv:3:{mean}: the interval")),
        (
            edit(3, "step", "2000"),
            format!("summary.csv:4:{step}: step 2000 does not follow step 4000"),
        ),
        (String::new(), "summary.csv:1".to_string()),
        (format!("{header}\n"), "summary.csv:2: no rows".to_string()),
        (summary.replacen("ci_high", "ci_top", 1), "column".to_string()),
        (
            summary.lines().take(5).collect::<Vec<_>>().join("\n") + "\n",
            "rows but its runs have 10 windows".to_string(),
        ),
    ];
    let o = out.to_str().unwrap();
    let png = dir.path().join("fig.png");
    for (text, culprit) in cases {
        std::fs::write(out.join("summary.csv"), &text).unwrap();
        // The checksum would refuse the edit first; the checks behind it are what this test pins.
        crate::common::forge_checksums(&out);
        let got = run_within(&["plot", o, "--out", png.to_str().unwrap()], 20);
        let err = String::from_utf8_lossy(&got.stderr);
        assert_eq!(got.status.code(), Some(2), "{culprit}: {err}");
        assert!(err.contains(&culprit), "{err:?} does not name {culprit:?}");
        assert!(!png.exists());
    }
}

#[test]
fn a_merge_with_a_shard_missing_writes_nothing_and_can_be_completed_later() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let whole = dir.path().join("whole");
    sweep(&config, &whole, &["--quiet"]);
    let shard = |k: usize| {
        let d = dir.path().join(format!("shard{k}"));
        sweep(&config, &d, &["--quiet", "--shard", &format!("{k}/2")]);
        d
    };
    let (s0, s1) = (shard(0), shard(1));
    let merged = dir.path().join("merged");
    let m = merged.to_str().unwrap();
    let out = rgoal()
        .args(["merge", s0.to_str().unwrap(), "--out", m])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("9 of 18 runs are in no directory") && err.contains("--allow-partial"),
        "{err}"
    );
    assert!(!merged.exists(), "a refused merge wrote its directory");
    // A partial merge on purpose, completed by merging it again with the shard that was missing.
    let out = rgoal()
        .args(["merge", s0.to_str().unwrap(), "--out", m, "--allow-partial"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let manifest = std::fs::read_to_string(merged.join("manifest.toml")).unwrap();
    assert!(manifest.contains("complete = false"), "{manifest}");
    let out = rgoal()
        .args(["merge", m, s1.to_str().unwrap(), "--out", m])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_same_files(&whole, &merged);
    // A partial merge can also be completed by resuming it as the whole sweep.
    let resumed = dir.path().join("resumed");
    rgoal()
        .args([
            "merge",
            s1.to_str().unwrap(),
            "--out",
            resumed.to_str().unwrap(),
            "--allow-partial",
        ])
        .assert()
        .success();
    sweep(&config, &resumed, &["--quiet"]);
    assert_same_files(&whole, &resumed);
}

#[test]
fn a_merge_never_overwrites_another_sweep_or_other_files() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let shards: Vec<PathBuf> = (0..2)
        .map(|k| {
            let d = dir.path().join(format!("shard{k}"));
            sweep(&config, &d, &["--quiet", "--shard", &format!("{k}/2")]);
            d
        })
        .collect();
    let args = |out: &Path| {
        let mut a: Vec<String> = vec!["merge".into()];
        a.extend(shards.iter().map(|s| s.to_str().unwrap().to_string()));
        a.extend(["--out".into(), out.to_str().unwrap().to_string()]);
        a
    };
    // A directory of other files, and another sweep's directory (a shard of this one, even).
    let other = dir.path().join("papers");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("notes.txt"), "mine").unwrap();
    for (out, why) in [
        (&other, "holds files but no manifest"),
        (&shards[0], "holds shard 0/2 of a sweep"),
    ] {
        let before: Vec<Vec<u8>> = FILES
            .iter()
            .map(|f| std::fs::read(out.join(f)).unwrap_or_default())
            .collect();
        let a = args(out);
        refused(&a.iter().map(String::as_str).collect::<Vec<_>>(), why);
        let after: Vec<Vec<u8>> = FILES
            .iter()
            .map(|f| std::fs::read(out.join(f)).unwrap_or_default())
            .collect();
        assert_eq!(before, after);
    }
    assert_eq!(std::fs::read_to_string(other.join("notes.txt")).unwrap(), "mine");
    // An earlier merge of the same sweep is fine to write again.
    let merged = dir.path().join("merged");
    for _ in 0..2 {
        let a = args(&merged);
        rgoal().args(&a).assert().success();
    }
}

/// A map with blank lines before its rows said "the map is empty".
#[test]
fn map_with_leading_blank_lines_says_so_not_empty() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("late.txt");
    std::fs::write(&file, "\n\n#####\n#m.m#\n#####\n").unwrap();
    let err = refused(
        &["run", "--map", file.to_str().unwrap()],
        ":1:1: the map starts with 2 blank line(s)",
    );
    assert!(!err.contains("empty"), "{err}");
}

/// `rgoal route --max-route-steps 0` was accepted ("did not reach the goal in 1 real steps").
#[test]
fn route_max_route_steps_zero_is_refused() {
    refused(
        &[
            "route",
            "--map",
            &map("four-rooms.txt"),
            "--from",
            "0",
            "--to",
            "1",
            "--max-route-steps",
            "0",
        ],
        "--max-route-steps",
    );
}

/// `--out` naming a plain file said "cannot create the output directory: File exists".
#[test]
fn sweep_out_naming_a_plain_file_says_it_is_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("results.txt");
    std::fs::write(&file, "").unwrap();
    let config = small_config(dir.path());
    let err = refused(
        &[
            "sweep",
            "--config",
            config.to_str().unwrap(),
            "--out",
            file.to_str().unwrap(),
        ],
        "this is a file, not a directory",
    );
    assert!(!err.contains("File exists"), "{err}");
}
