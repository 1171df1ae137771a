//! `rgoal sweep` and `rgoal merge` driven through the real binary: determinism across threads, shards
//! and interruptions, failures, refusals, and memory.

use std::path::Path;
use std::process::{Command as StdCommand, Stdio};
use std::time::Duration;

use crate::common::{
    assert_same_files, curve_rows, journaled, kill_config, map, rgoal, run_curve, shards_merged, small_config,
    spawn_sweep, sweep,
};

#[test]
fn outputs_have_the_documented_headers_and_rows() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let out = dir.path().join("out");
    let run = sweep(&config, &out, &["--threads", "2"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("18 of 18 in shard 0/1 now done, 0 failed"), "{stderr}");
    let params = "map,steps,bin,depth,think,pretrain,alpha,beta,call_cost,init_value,init_noise,near_distance,\
                  max_episode_steps,max_episode_virtual,stack,policy,epsilon,target,value,start,beta_schedule,beta_end";
    let read = |f: &str| std::fs::read_to_string(out.join(f)).unwrap();
    let runs = read("runs.csv");
    assert_eq!(
        runs.lines().next().unwrap(),
        format!("run_id,{params},seed,phase,step,episodes,episodes_per_step")
    );
    // 18 runs x 10 windows.
    assert_eq!(runs.lines().count(), 1 + 180);
    let summary = read("summary.csv");
    assert_eq!(
        summary.lines().next().unwrap(),
        format!("{params},phase,step,n,mean,ci_low,ci_high")
    );
    assert_eq!(summary.lines().count(), 1 + 60);
    let episodes = read("episodes.csv");
    assert_eq!(
        episodes.lines().next().unwrap(),
        format!("{params},phase,runs,episodes,p50,p90,p99,max")
    );
    assert_eq!(episodes.lines().count(), 1 + 6);
    let status = read("status.csv");
    assert_eq!(status.lines().count(), 1 + 18);
    assert_eq!(
        status.lines().next().unwrap(),
        format!(
            "run_id,{params},seed,status,error,steps_taken,episodes,pretrain_episodes,truncated_episodes,\
             virtual_capped_episodes,thought_episodes,truncated_thought_episodes,calls,virtual_transitions"
        )
    );
    // metrics.csv: a row per run; its final score is the run's last window (10 windows: the last 10%),
    // its best possible the map's, by the shortest-path search.
    let metrics = read("metrics.csv");
    assert_eq!(
        metrics.lines().next().unwrap(),
        format!(
            "run_id,{params},seed,final,auc,steps_to_half,best_possible,normalized_final,steps_to_half_main,\
             main_steps,near_pairs,greedy,greedy_main"
        )
    );
    assert_eq!(metrics.lines().count(), 1 + 18);
    let env = rgoal::world::Env::new(rgoal::world::Maze::load(Path::new(&map("four-rooms.txt"))).unwrap());
    let best = rgoal::world::routes::best_episodes_per_step(&env);
    let m: Vec<rgoal::export::sweep::MetricsRow> =
        rgoal::export::parse_rows(metrics.as_bytes(), "metrics.csv").unwrap();
    let r: Vec<rgoal::export::sweep::RunsRow> = rgoal::export::parse_rows(runs.as_bytes(), "runs.csv").unwrap();
    for run in &m {
        let last = r.iter().rfind(|w| w.run_id == run.run_id).unwrap();
        assert_eq!(run.metrics.final_, last.window.episodes_per_step());
        assert_eq!(run.metrics.best_possible, Some(best));
        assert_eq!(run.metrics.normalized_final, Some(run.metrics.final_ / best));
        // The near pairs of the map at the run's near distance; the main phase's clock starts where
        // its main phase began (steps minus its length).
        let near: f64 = run.params.get("near_distance").unwrap().parse().unwrap();
        assert_eq!(run.near_pairs, Some(env.maze().near_pairs(near).len() as u64));
        let steps: u64 = run.params.get("steps").unwrap().parse().unwrap();
        let main = run.metrics.main_steps.unwrap();
        assert!(main <= steps);
        assert_eq!(
            run.metrics.steps_to_half_main,
            run.metrics.steps_to_half.map(|s| s - (steps - main))
        );
    }
    assert!(status.lines().skip(1).all(|l| l.contains(",ok,")));
    // Every summary interval contains its mean.
    let mut rows = csv::Reader::from_reader(summary.as_bytes());
    for row in rows.records() {
        let row = row.unwrap();
        let n = row.len();
        let (mean, lo, hi): (f64, f64, f64) = (
            row[n - 3].parse().unwrap(),
            row[n - 2].parse().unwrap(),
            row[n - 1].parse().unwrap(),
        );
        assert!(lo <= mean + 1e-12 && mean <= hi + 1e-12, "{row:?}");
        assert_eq!(&row[n - 4], "3");
    }
    let manifest: toml::Table = read("manifest.toml").parse().unwrap();
    assert_eq!(manifest["complete"].as_bool(), Some(true));
    assert_eq!(manifest["runs_total"].as_integer(), Some(18));
    assert_eq!(
        manifest["config"]["depth"],
        toml::Value::Array(vec![0.into(), 2.into(), 100.into()])
    );
    assert!(manifest["command"].as_str().unwrap().contains("sweep --config"));
}

#[test]
fn one_and_two_threads_give_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    sweep(&config, &one, &["--threads", "1", "--quiet"]);
    sweep(&config, &two, &["--threads", "2", "--quiet"]);
    assert_same_files(&one, &two);
}

#[test]
fn two_shards_merged_equal_the_unsharded_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let whole = dir.path().join("whole");
    sweep(&config, &whole, &["--quiet"]);
    let (shards, merged) = shards_merged(&config, dir.path(), 2);
    let s0_runs = std::fs::read_to_string(shards[0].join("status.csv")).unwrap();
    assert_eq!(s0_runs.lines().count(), 1 + 9);
    assert_same_files(&whole, &merged);
}

#[test]
fn resume_after_an_interruption_gives_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let (whole, resumed) = (dir.path().join("whole"), dir.path().join("resumed"));
    sweep(&config, &whole, &["--quiet"]);
    let first = sweep(&config, &resumed, &["--limit", "5", "--threads", "2"]);
    assert!(String::from_utf8_lossy(&first.stderr).contains("incomplete: run the same command again to resume"));
    let manifest = std::fs::read_to_string(resumed.join("manifest.toml")).unwrap();
    assert!(manifest.contains("complete = false"));
    assert_eq!(
        std::fs::read_to_string(resumed.join("status.csv"))
            .unwrap()
            .lines()
            .count(),
        1 + 5
    );
    sweep(&config, &resumed, &["--limit", "7", "--quiet"]);
    let last = sweep(&config, &resumed, &["--threads", "1"]);
    assert!(String::from_utf8_lossy(&last.stderr).contains("(12 already done, 18 of 18"));
    assert_same_files(&whole, &resumed);
    // Once complete, the same command runs nothing and writes nothing: not even the manifest, which
    // keeps the command and the commit that made the runs.
    let manifest = std::fs::read(resumed.join("manifest.toml")).unwrap();
    let again = sweep(&config, &resumed, &[]);
    let said = String::from_utf8_lossy(&again.stderr);
    assert!(said.contains("all 18 runs of shard 0/1 are already complete"), "{said}");
    assert!(said.contains("nothing to run, no file written"), "{said}");
    assert_same_files(&whole, &resumed);
    assert_eq!(std::fs::read(resumed.join("manifest.toml")).unwrap(), manifest);
}

#[test]
fn sigkill_at_several_moments_then_resume_gives_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    // 40 runs of a few tens of milliseconds each: kills land mid-run and mid-write.
    let path = kill_config(dir.path());
    let (whole, killed) = (dir.path().join("whole"), dir.path().join("killed"));
    sweep(&path, &whole, &["--quiet"]);
    for delay_ms in [150, 300, 60, 500, 250] {
        let mut child = spawn_sweep(&path, &killed, &[], Stdio::null());
        std::thread::sleep(Duration::from_millis(delay_ms));
        let _ = child.kill(); // SIGKILL on Unix.
        child.wait().unwrap();
        // What a reader sees after a kill: runs.csv, if any, holds only whole rows of whole runs once a
        // resume has rebuilt it; the journal holds whole lines except perhaps a torn last one.
    }
    sweep(&path, &killed, &["--quiet"]);
    assert_same_files(&whole, &killed);
}

#[test]
fn a_failed_run_is_recorded_and_the_sweep_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fail.toml");
    // An initial value near -f32::MAX overflows to -inf at the first update.
    let text = format!(
        "map = {:?}\nsteps = 5_000\nbin = 1_000\nseeds = 2\ninit_value = [-50, -3.4e38]\n",
        map("four-rooms.txt")
    );
    std::fs::write(&path, text).unwrap();
    let out = dir.path().join("out");
    let run = sweep(&path, &out, &["--quiet"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("2 run(s) failed"), "{stderr}");
    let status = std::fs::read_to_string(out.join("status.csv")).unwrap();
    let failed: Vec<&str> = status.lines().filter(|l| l.contains(",failed,")).collect();
    assert_eq!(failed.len(), 2);
    assert!(failed[0].contains("became -inf"), "{}", failed[0]);
    assert!(failed[0].starts_with("2,"));
    // The failed runs have no rows in runs.csv, and the summary has only the point that worked.
    let runs = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 1 + 2 * 5);
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 1 + 5);

    let ff = rgoal()
        .args(["sweep", "--fail-fast", "--threads", "1", "--quiet", "--config"])
        .arg(&path)
        .arg("--out")
        .arg(dir.path().join("ff"))
        .output()
        .unwrap();
    assert_eq!(ff.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&ff.stderr).contains("--fail-fast"));
}

#[test]
fn a_different_config_on_the_same_directory_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let out = dir.path().join("out");
    sweep(&config, &out, &["--quiet", "--limit", "2"]);
    let before = std::fs::read(out.join("journal.jsonl")).unwrap();
    let other = dir.path().join("other.toml");
    std::fs::write(
        &other,
        std::fs::read_to_string(&config)
            .unwrap()
            .replace("[0, 2, 100]", "[0, 2]"),
    )
    .unwrap();
    let refused = rgoal()
        .arg("sweep")
        .arg("--config")
        .arg(&other)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(refused.status.code(), Some(2));
    let err = String::from_utf8_lossy(&refused.stderr);
    // The directory's value is called the directory's (the message once had them the wrong way round).
    assert!(
        err.contains("`depth` is [0, 2, 100] in the directory but [0, 2] in this config")
            && err.contains("another sweep"),
        "{err}"
    );
    assert_eq!(std::fs::read(out.join("journal.jsonl")).unwrap(), before);
    let shard = rgoal()
        .arg("sweep")
        .arg("--config")
        .arg(&config)
        .arg("--out")
        .arg(&out)
        .args(["--shard", "1/2"])
        .output()
        .unwrap();
    assert_eq!(shard.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&shard.stderr).contains("shard 0/1"));
}

#[test]
fn a_sweep_of_one_point_gives_the_curve_of_rgoal_run() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("one.toml");
    std::fs::write(
        &path,
        format!(
            "map = {:?}\nsteps = 30_000\nbin = 3_000\nseeds = 3\ndepth = 4\nthink = 1\n",
            map("paper-fig4.txt")
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    sweep(&path, &out, &["--quiet"]);
    let curve = dir.path().join("run.csv");
    rgoal()
        .args([
            "run",
            "--map",
            &map("paper-fig4.txt"),
            "--steps",
            "30000",
            "--bin",
            "3000",
        ])
        .args(["--depth", "4", "--think", "1", "--seed", "2", "--out"])
        .arg(&curve)
        .assert()
        .success();
    let from_run = curve_rows(&curve);
    assert_eq!(from_run.len(), 10);
    assert_eq!(from_run, run_curve(&out, 2));
}

#[test]
fn bad_sweep_input_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let check = |args: &[&str], culprit: &str| {
        crate::common::refused(&[&["sweep"], args].concat(), culprit);
    };
    let cfg = dir.path().join("bad.toml");
    std::fs::write(
        &cfg,
        format!("map = {:?}\ndepth = [0, 1]\nalpha = [0.1, 7]\n", map("four-rooms.txt")),
    )
    .unwrap();
    let out = dir.path().join("out");
    let (cfg_s, out_s) = (cfg.to_str().unwrap(), out.to_str().unwrap());
    check(&["--config", cfg_s, "--out", out_s], "alpha[1]");
    assert!(!out.exists(), "a refused sweep wrote its output directory");
    check(&["--config", "no-such.toml", "--out", out_s], "no-such.toml");
    std::fs::write(&cfg, format!("map = {:?}\n", map("four-rooms.txt"))).unwrap();
    check(&["--config", cfg_s, "--out", out_s, "--shard", "2/2"], "--shard");
    check(&["--config", cfg_s, "--out", out_s, "--shard", "0/0"], "--shard");
    check(&["--config", cfg_s, "--out", out_s, "--threads", "0"], "--threads");
    std::fs::write(&cfg, "map = \"missing-map.txt\"\n").unwrap();
    check(&["--config", cfg_s, "--out", out_s], "missing-map.txt");
    let blocker = dir.path().join("file");
    std::fs::write(&blocker, "").unwrap();
    std::fs::write(&cfg, format!("map = {:?}\n", map("four-rooms.txt"))).unwrap();
    check(
        &["--config", cfg_s, "--out", blocker.join("sub").to_str().unwrap()],
        "cannot create the output directory",
    );
}

/// The peak resident memory the sweep reported for itself, in MiB.
fn peak_mib(stderr: &str) -> f64 {
    let at = stderr.find("peak memory ").expect("the sweep reports its peak memory") + "peak memory ".len();
    stderr[at..].split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn memory_does_not_grow_with_the_run_count() {
    let dir = tempfile::tempdir().unwrap();
    let peak = |seeds: u64| {
        let path = dir.path().join(format!("mem{seeds}.toml"));
        std::fs::write(
            &path,
            format!(
                "map = {:?}\nsteps = 100\nbin = 100\nseeds = {seeds}\nbootstrap = 10\n",
                map("four-rooms.txt")
            ),
        )
        .unwrap();
        let run = sweep(&path, &dir.path().join(format!("mem{seeds}")), &["--threads", "2"]);
        peak_mib(&String::from_utf8_lossy(&run.stderr))
    };
    let (small, large) = (peak(1_000), peak(10_000));
    // One Q table of four-rooms is 28 KiB: 10,000 of them alive at once would be 280 MiB.
    assert!(
        large < small + 40.0,
        "1,000 runs: {small} MiB, 10,000 runs: {large} MiB"
    );
    assert!(large < 100.0, "10,000 runs: {large} MiB");
}

/// Checks what a reader may see at any moment: a journal of whole lines, and, if the sweep got as far as
/// making its files (they are made from the journal at the end or at a stop, each renamed into place
/// whole), runs.csv rows that are whole (every line ends in a newline and has the header's column
/// count).
fn assert_whole_records(dir: &Path) {
    let journal = std::fs::read_to_string(dir.join("journal.jsonl")).unwrap_or_default();
    assert!(journal.is_empty() || journal.ends_with('\n'), "torn journal line");
    for line in journal.lines() {
        serde_json::from_str::<serde_json::Value>(line).unwrap_or_else(|e| panic!("{line}: {e}"));
    }
    let Ok(runs) = std::fs::read_to_string(dir.join("runs.csv")) else {
        return;
    };
    assert!(runs.ends_with('\n'), "runs.csv ends in a torn row");
    let columns = runs.lines().next().unwrap().split(',').count();
    for row in runs.lines() {
        assert_eq!(row.split(',').count(), columns, "torn row {row:?}");
    }
}

/// `runs.csv` was written three times per invocation: rebuilt from the journal when a sweep resumed,
/// appended as runs finished, and rewritten at the end. While runs run, the journal is now the only file
/// written (a fresh sweep's directory holds it, the manifest and the lock), a resume after a kill
/// leaves the killed sweep's files as they were until it ends, and the end makes them once.
#[test]
fn the_journal_is_the_only_file_written_while_runs_run() {
    let dir = tempfile::tempdir().unwrap();
    let path = kill_config(dir.path());
    let (whole, killed) = (dir.path().join("whole"), dir.path().join("killed"));
    sweep(&path, &whole, &["--quiet"]);
    let wait_for = |n: usize| {
        let waited = std::time::Instant::now();
        while journaled(&killed) < n {
            assert!(waited.elapsed() < Duration::from_secs(60), "no run finished");
            std::thread::sleep(Duration::from_millis(2));
        }
    };
    let names = |d: &Path| -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        names
    };
    let mut child = spawn_sweep(&path, &killed, &["--threads", "1"], Stdio::null());
    wait_for(3);
    assert_eq!(
        names(&killed),
        [rgoal::base::LOCK_FILE, "journal.jsonl", "manifest.toml"]
    );
    let _ = child.kill(); // SIGKILL: no file is made.
    child.wait().unwrap();
    assert_eq!(
        names(&killed),
        [rgoal::base::LOCK_FILE, "journal.jsonl", "manifest.toml"]
    );
    // A file of the killed sweep's name stays as it is while the resumed one runs.
    std::fs::write(killed.join("runs.csv"), "left by the user\n").unwrap();
    let before = journaled(&killed);
    let mut child = spawn_sweep(&path, &killed, &["--threads", "1"], Stdio::null());
    wait_for(before + 3);
    assert_eq!(
        std::fs::read_to_string(killed.join("runs.csv")).unwrap(),
        "left by the user\n"
    );
    let _ = child.kill();
    child.wait().unwrap();
    sweep(&path, &killed, &["--quiet"]);
    assert_same_files(&whole, &killed);
}

/// Ctrl-C, SIGTERM (Slurm's `scancel` and time limit) and SIGHUP each stop a sweep the same way: the
/// finished runs are kept, the message says how to resume, the exit status is 128 + the signal, and the
/// resume gives the files of an uninterrupted sweep.
#[test]
fn each_stop_signal_keeps_what_is_complete_says_how_to_resume_and_the_resume_is_identical() {
    let dir = tempfile::tempdir().unwrap();
    let path = kill_config(dir.path());
    let whole = dir.path().join("whole");
    sweep(&path, &whole, &["--quiet"]);
    for (signal, status, name) in [("INT", 130, "Ctrl-C"), ("TERM", 143, "SIGTERM"), ("HUP", 129, "SIGHUP")] {
        let stopped = dir.path().join(format!("stopped-{signal}"));
        let child = spawn_sweep(&path, &stopped, &["--threads", "2"], Stdio::piped());
        // The signal once the first runs are journaled (the handler is installed long before).
        let waited = std::time::Instant::now();
        while journaled(&stopped) < 3 {
            assert!(waited.elapsed() < Duration::from_secs(30), "no run finished");
            std::thread::sleep(Duration::from_millis(5));
        }
        let signalled = StdCommand::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(signalled.success());
        let t0 = std::time::Instant::now();
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(status), "{signal}: {err}");
        assert!(err.contains(&format!("rgoal: {name}: stopping")), "{err}");
        assert!(err.contains("runs are complete in"), "{err}");
        assert!(err.contains("resume with:"), "{err}");
        assert!(!err.contains("panicked"), "{err}");
        // Runs in flight are abandoned, not finished: the stop is quick.
        assert!(t0.elapsed() < Duration::from_secs(5));
        assert_whole_records(&stopped);
        assert!(stopped.join("runs.csv").is_file(), "{signal}: a stop makes the files");
        let done = journaled(&stopped);
        assert!(
            done < 40,
            "the sweep ended before the signal ({done} runs): lengthen the config"
        );
        let manifest = std::fs::read_to_string(stopped.join("manifest.toml")).unwrap();
        assert!(manifest.contains("complete = false"), "{manifest}");
        sweep(&path, &stopped, &["--quiet"]);
        assert_same_files(&whole, &stopped);
    }
}

/// A full disk, simulated with a file-size limit (`ulimit -f`, with SIGXFSZ ignored so that a write
/// past it fails with EFBIG as a write to a full disk fails with ENOSPC): the sweep stops with an error
/// that names the file, the files it leaves hold whole records, and once space is back a resume gives
/// the files of an uninterrupted sweep.
#[test]
fn a_full_disk_is_reported_and_the_files_already_written_stay_valid() {
    let dir = tempfile::tempdir().unwrap();
    let path = small_config(dir.path());
    let (whole, full) = (dir.path().join("whole"), dir.path().join("full"));
    sweep(&path, &whole, &["--quiet"]);
    let bin = assert_cmd::cargo::cargo_bin("rgoal");
    let out = StdCommand::new("sh")
        .arg("-c")
        .arg("ulimit -f 12 && trap '' XFSZ && exec \"$0\" \"$@\"")
        .arg(&bin)
        .arg("sweep")
        .arg("--config")
        .arg(&path)
        .arg("--out")
        .arg(&full)
        .args(["--quiet", "--threads", "1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("writing ") && err.contains(&full.display().to_string()),
        "{err}"
    );
    assert!(err.contains("the disk is full or a size limit is reached"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_whole_records(&full);
    let done = journaled(&full);
    assert!(
        (1..18).contains(&done),
        "{done} runs journaled: the limit did not bite mid-sweep"
    );
    assert!(!std::fs::read_dir(&full).unwrap().any(|e| {
        let name = e.unwrap().file_name();
        name.to_string_lossy().ends_with(".tmp")
    }));
    sweep(&path, &full, &["--quiet"]);
    assert_same_files(&whole, &full);
}

/// The variants are grid axes like any parameter, and a sweep's run is `rgoal run` with the same flags.
#[test]
fn variant_axes_sweep_and_match_rgoal_run() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("variants.toml");
    let text = format!(
        "map = {:?}\nsteps = 20_000\nbin = 5_000\nseeds = 2\ndepth = 4\nstack = [true, false]\n\
         policy = [\"softmax\", \"epsilon-greedy\"]\nepsilon = 0.2\n",
        map("four-rooms.txt")
    );
    std::fs::write(&path, text).unwrap();
    let out = dir.path().join("out");
    sweep(&path, &out, &["--quiet"]);
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let header: Vec<&str> = summary.lines().next().unwrap().split(',').collect();
    let (stack, policy) = (
        header.iter().position(|&c| c == "stack").unwrap(),
        header.iter().position(|&c| c == "policy").unwrap(),
    );
    let mut points: Vec<(String, String)> = summary
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[stack].to_string(), f[policy].to_string())
        })
        .collect();
    points.dedup();
    assert_eq!(
        points,
        [
            ("true", "softmax"),
            ("true", "epsilon-greedy"),
            ("false", "softmax"),
            ("false", "epsilon-greedy")
        ]
        .map(|(a, b)| (a.to_string(), b.to_string()))
    );
    // Run 7 is point 3 (stackless, epsilon-greedy), seed 1.
    let curve = dir.path().join("run.csv");
    rgoal()
        .args([
            "run",
            "--map",
            &map("four-rooms.txt"),
            "--steps",
            "20000",
            "--bin",
            "5000",
        ])
        .args([
            "--depth",
            "4",
            "--stack",
            "false",
            "--policy",
            "epsilon-greedy",
            "--epsilon",
            "0.2",
        ])
        .args(["--seed", "1", "--out"])
        .arg(&curve)
        .assert()
        .success();
    let from_run = curve_rows(&curve);
    assert_eq!(from_run.len(), 4);
    assert_eq!(from_run, run_curve(&out, 7));
}

/// `sweep --json` and `merge --json` print exactly one JSON object with the documented keys, for a sweep
/// that runs, one already complete, and the merge of its shards; `coverage --json` the cells of its table.
#[test]
fn sweep_merge_and_coverage_json_is_one_object_with_the_documented_keys() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let object = |out: &std::process::Output| -> serde_json::Map<String, serde_json::Value> {
        let text = String::from_utf8(out.stdout.clone()).unwrap();
        assert_eq!(text.lines().count(), 1, "one line: {text}");
        match serde_json::from_str(&text).unwrap() {
            serde_json::Value::Object(m) => m,
            other => panic!("not an object: {other}"),
        }
    };
    let keys = |m: &serde_json::Map<String, serde_json::Value>| m.keys().cloned().collect::<Vec<_>>();
    let out = dir.path().join("out");
    let first = object(&sweep(&config, &out, &["--json", "--quiet"]));
    assert_eq!(
        keys(&first),
        [
            "already_complete",
            "complete",
            "done_before",
            "failed",
            "first_failure",
            "grown",
            "interrupted",
            "out",
            "peak_rss_bytes",
            "ran",
            "remade",
            "repaired",
            "runs_in_shard",
            "shard",
            "steps",
            "threads",
            "wall_seconds"
        ]
    );
    assert_eq!(first["ran"], 18);
    assert_eq!(first["runs_in_shard"], 18);
    assert_eq!(first["complete"], true);
    assert_eq!(first["shard"], "0/1");
    assert_eq!(first["steps"], 18 * 20_000);
    assert_eq!(first["out"], out.to_str().unwrap());
    let again = object(&sweep(&config, &out, &["--json", "--quiet"]));
    assert_eq!(again["already_complete"], true);
    assert_eq!(again["ran"], 0);

    let shards: Vec<_> = (0..2).map(|k| dir.path().join(format!("s{k}"))).collect();
    for (k, shard) in shards.iter().enumerate() {
        sweep(&config, shard, &["--shard", &format!("{k}/2"), "--quiet"]);
    }
    let merged = dir.path().join("merged");
    let run = rgoal()
        .arg("merge")
        .args(&shards)
        .arg("--out")
        .arg(&merged)
        .arg("--json")
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let m = object(&run);
    assert_eq!(
        keys(&m),
        [
            "missing",
            "missing_ids",
            "out",
            "runs_done",
            "runs_failed",
            "runs_total",
            "written"
        ]
    );
    assert_eq!((m["runs_done"].clone(), m["written"].clone()), (18.into(), true.into()));

    let run = rgoal()
        .args([
            "coverage",
            "--simulated",
            "--sizes",
            "3,5",
            "--replications",
            "20",
            "--resamples",
            "50",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let c = object(&run);
    assert_eq!(keys(&c), ["cells", "replications", "resamples", "seconds"]);
    let cells = c["cells"].as_array().unwrap();
    assert!(!cells.is_empty());
    for cell in cells {
        let coverage = cell["coverage"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&coverage), "{cell}");
        assert!(cell["n"] == 3 || cell["n"] == 5, "{cell}");
    }
}
