//! The rules of "Reliability III", each pinned by the case a hostile user found, through the real binary:
//! a merge never drops a finished run, nothing is written outside the named output, every input of the
//! analysis commands is validated, and with no run in flight the first signal ends the command. Each
//! test is named after what it pins; the ones that need a feature of the system (a FIFO, `/proc`) say
//! SKIPPED where it is missing.

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command as StdCommand, Stdio};
use std::time::{Duration, Instant};

use crate::common::{assert_same_files, journaled, map, refused, rgoal, small_config, sweep};

/// The three shards of `small_config` (18 runs) and the unsharded sweep, in `dir`.
fn shards(dir: &Path) -> (PathBuf, Vec<PathBuf>, PathBuf) {
    let config = small_config(dir);
    let whole = dir.join("whole");
    sweep(&config, &whole, &["--quiet"]);
    let parts: Vec<PathBuf> = (0..3)
        .map(|k| {
            let d = dir.join(format!("sh{k}"));
            sweep(&config, &d, &["--quiet", "--shard", &format!("{k}/3")]);
            d
        })
        .collect();
    (config, parts, whole)
}

fn merge(dirs: &[&Path], out: &Path, extra: &[&str]) -> std::process::Output {
    rgoal()
        .arg("merge")
        .args(dirs)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

fn ok(out: &std::process::Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{err}");
    err
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A sweep config of `text` (a map line is prepended) in `dir`.
fn config(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, format!("map = {:?}\n{text}", map("four-rooms.txt"))).unwrap();
    path
}

/// A new directory `to` holding a copy of every file of `from` (a sweep directory to damage).
fn copy_files(from: &Path, to: &Path) {
    std::fs::create_dir(to).unwrap();
    for f in std::fs::read_dir(from).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, to.join(f.file_name().unwrap())).unwrap();
    }
}

/// Every file under `dir` with its bytes, to show that a refused command changed nothing.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p);
            } else {
                files.push((p.clone(), std::fs::read(&p).unwrap()));
            }
        }
    }
    files.sort();
    files
}

// ---- A merge never drops a finished run ----

/// `merge sh0 --out M --allow-partial` over a complete merge M left 5 of its 15 runs; merging the
/// missing shards into a partial merge dropped the runs it had.
#[test]
fn merging_into_an_earlier_merge_keeps_every_run_it_had() {
    let dir = tempfile::tempdir().unwrap();
    let (_, parts, whole) = shards(dir.path());
    let all = dir.path().join("all");
    ok(&merge(&[&parts[0], &parts[1], &parts[2]], &all, &[]));
    ok(&merge(&[&parts[0]], &all, &["--allow-partial"]));
    assert_eq!(journaled(&all), 18);
    assert_same_files(&all, &whole);

    let partial = dir.path().join("partial");
    ok(&merge(&[&parts[0]], &partial, &["--allow-partial"]));
    assert_eq!(journaled(&partial), 6);
    ok(&merge(&[&parts[1], &parts[2]], &partial, &[]));
    assert_same_files(&partial, &whole);
}

/// A merge stopped by a full disk left files without a manifest, and its own advice ("run the same
/// command again") then exited 2 forever. Its first write is now a manifest that marks the directory an
/// incomplete merge of the sweep, so the same command finishes it.
#[test]
fn a_merge_stopped_by_a_full_disk_is_finished_by_the_same_command() {
    let dir = tempfile::tempdir().unwrap();
    let (_, parts, whole) = shards(dir.path());
    let out = dir.path().join("merged");
    // 20 KiB: the manifest and the journal fit, runs.csv (about 29 KB) does not.
    let full = StdCommand::new("sh")
        .arg("-c")
        .arg("ulimit -f 20 && trap '' XFSZ && exec \"$0\" \"$@\"")
        .arg(assert_cmd::cargo::cargo_bin("rgoal"))
        .arg("merge")
        .args(&parts)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&full.stderr);
    assert_eq!(full.status.code(), Some(1), "{err}");
    assert!(err.contains("run the same command again"), "{err}");
    let manifest = std::fs::read_to_string(out.join("manifest.toml")).unwrap();
    assert!(manifest.contains("complete = false"), "{manifest}");
    // What a kill -9 between a write and its rename leaves: a temporary file of a process that is gone.
    std::fs::write(out.join(".summary.csv.4294967.tmp"), "half").unwrap();
    ok(&merge(&[&parts[0], &parts[1], &parts[2]], &out, &[]));
    assert_same_files(&out, &whole);
    assert!(!out.join(".summary.csv.4294967.tmp").exists());
}

/// A small tmpfs mounted for one test, unmounted when dropped; `None` where mounting is not allowed
/// (not root, no `mount`, a container without the right).
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(at: &Path, size: &str) -> Option<Tmpfs> {
        std::fs::create_dir_all(at).ok()?;
        let ok = StdCommand::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(at)
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        ok.then(|| Tmpfs(at.to_path_buf()))
    }

    fn resize(&self, size: &str) {
        let ok = StdCommand::new("mount")
            .args(["-o", &format!("remount,size={size}")])
            .arg(&self.0)
            .status()
            .unwrap();
        assert!(ok.success());
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = StdCommand::new("umount").arg(&self.0).status();
    }
}

/// The same on a real full disk: a 48 KiB tmpfs, where the merge's runs.csv finds no space (ENOSPC), then
/// room made and the same command run again.
#[test]
fn a_merge_on_a_full_tmpfs_is_finished_once_there_is_space() {
    let dir = tempfile::tempdir().unwrap();
    let (_, parts, whole) = shards(dir.path());
    let Some(disk) = Tmpfs::mount(&dir.path().join("disk"), "48k") else {
        return crate::common::skip("cannot mount a tmpfs here (needs root)");
    };
    let out = disk.0.join("merged");
    let full = merge(&[&parts[0], &parts[1], &parts[2]], &out, &[]);
    let err = String::from_utf8_lossy(&full.stderr);
    assert_eq!(full.status.code(), Some(1), "{err}");
    assert!(
        err.contains("the disk is full") && err.contains("run the same command again"),
        "{err}"
    );
    disk.resize("4m");
    ok(&merge(&[&parts[0], &parts[1], &parts[2]], &out, &[]));
    assert_same_files(&out, &whole);
    let left: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

/// A merge killed (SIGKILL, by strace's fault injection) at each of its renames, then run again, ends
/// with the files of an uninterrupted merge: there is no moment at which a kill strands it.
#[test]
fn a_merge_killed_at_any_rename_is_finished_by_the_same_command() {
    let has_strace = StdCommand::new("strace")
        .arg("-V")
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !has_strace {
        return crate::common::skip("strace is not installed (.ci/run installs it)");
    }
    let dir = tempfile::tempdir().unwrap();
    let (_, parts, whole) = shards(dir.path());
    let bin = assert_cmd::cargo::cargo_bin("rgoal");
    // The provisional manifest, the six CSV files and the journal, and the final manifest.
    for n in 1..=8 {
        let out = dir.path().join(format!("killed-{n}"));
        let killed = StdCommand::new("strace")
            .args(["-f", "-qq", "-o", "/dev/null", "-e", "trace=rename,renameat,renameat2"])
            .arg("-e")
            .arg(format!("inject=rename,renameat,renameat2:signal=SIGKILL:when={n}"))
            .arg(&bin)
            .arg("merge")
            .args(&parts)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(!killed.status.success(), "rename {n}: the merge was not killed");
        ok(&merge(&[&parts[0], &parts[1], &parts[2]], &out, &[]));
        assert_same_files(&out, &whole);
    }
}

/// A shard directory that held another shard's journal lines was accepted, and its summary averaged
/// both shards' runs.
#[test]
fn a_journal_line_of_another_shard_is_refused_like_a_run_that_does_not_exist() {
    let dir = tempfile::tempdir().unwrap();
    let (config, parts, _) = shards(dir.path());
    let foreign = std::fs::read_to_string(parts[1].join("journal.jsonl")).unwrap();
    let first = foreign.lines().next().unwrap();
    let journal = parts[0].join("journal.jsonl");
    let mut text = std::fs::read_to_string(&journal).unwrap();
    let line = text.lines().count() + 1;
    text.push_str(first);
    text.push('\n');
    std::fs::write(&journal, text).unwrap();
    let err = refused(
        &["sweep", "--config", s(&config), "--out", s(&parts[0]), "--shard", "0/3"],
        &format!("journal.jsonl:{line}: "),
    );
    assert!(err.contains("is not a run of this directory's shard 0/3"), "{err}");
    let out = dir.path().join("m");
    let m = merge(&[&parts[0], &parts[1], &parts[2]], &out, &[]);
    assert_eq!(m.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&m.stderr).contains("another shard's"));
    assert!(!out.exists());
}

/// `merge` of a directory whose growth had committed (the new manifest in place) but not finished (the
/// grown journal not yet renamed over the old) called the good lines of the old journal bad.
#[test]
fn merge_reads_a_committed_growth_that_was_not_finished() {
    let dir = tempfile::tempdir().unwrap();
    let small = config(
        dir.path(),
        "a.toml",
        "steps = 4000\nbin = 2000\nseeds = 2\ndepth = [0, 2]\n",
    );
    let grown = config(
        dir.path(),
        "b.toml",
        "steps = 4000\nbin = 2000\nseeds = 3\ndepth = [0, 2]\n",
    );
    let (old, new) = (dir.path().join("old"), dir.path().join("new"));
    sweep(&small, &old, &["--quiet"]);
    sweep(&small, &new, &["--quiet"]);
    sweep(&grown, &new, &["--quiet", "--limit", "0"]);
    // The state after the commit point: the new manifest, the grown journal beside the old one.
    std::fs::rename(new.join("journal.jsonl"), new.join("journal.jsonl.grown")).unwrap();
    std::fs::copy(old.join("journal.jsonl"), new.join("journal.jsonl")).unwrap();
    let out = dir.path().join("merged");
    let err = ok(&merge(&[&new], &out, &["--allow-partial"]));
    assert!(err.contains("merge: 4 of 6 runs"), "{err}");
    // The input was read, not changed.
    assert!(new.join("journal.jsonl.grown").exists());
}

// ---- Nothing is written outside the named output ----

/// `"../../../victim" = {...}` in a variants config wrote that sweep outside `reproduce --out` and
/// overwrote `victim/runs.csv`; `""` wrote into `OUT/variants/` itself; `"a/b"` nested.
#[test]
fn a_switch_name_that_is_not_one_plain_path_component_is_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let victim = dir.path().join("victim");
    std::fs::create_dir(&victim).unwrap();
    std::fs::write(victim.join("runs.csv"), "mine\n").unwrap();
    let configs = dir.path().join("configs");
    std::fs::create_dir(&configs).unwrap();
    let out = dir.path().join("out");
    for name in ["../../victim", "", "a/b", ".", ".."] {
        let text = format!(
            "map = {:?}\nsteps = 2000\nbin = 1000\nseeds = 1\n[switches]\npaper = {{}}\n{name:?} = {{ depth = 0 }}\n",
            map("four-rooms.txt")
        );
        std::fs::write(configs.join("variants-quick.toml"), text).unwrap();
        let err = refused(
            &[
                "reproduce",
                "--quick",
                "--only",
                "variants",
                "--configs",
                s(&configs),
                "--out",
                s(&out),
            ],
            "switches.",
        );
        assert!(err.contains("becomes a directory name"), "{name:?}: {err}");
        assert!(!out.exists(), "{name:?}");
    }
    assert_eq!(std::fs::read_to_string(victim.join("runs.csv")).unwrap(), "mine\n");
}

/// `sweep --out DIR` over a directory holding the user's own `runs.csv` and `summary.csv`, and no
/// manifest, overwrote both and exited 0 (`merge` refused the same directory).
#[test]
fn a_sweep_into_a_directory_of_someone_elses_csv_files_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let out = dir.path().join("theirs");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("runs.csv"), "their,own\n1,2\n").unwrap();
    std::fs::write(out.join("summary.csv"), "their,summary\n").unwrap();
    let before = snapshot(&out);
    let err = refused(&["sweep", "--config", s(&config), "--out", s(&out)], "runs.csv");
    assert!(
        err.contains("no manifest.toml") && err.contains("another --out"),
        "{err}"
    );
    assert_eq!(
        snapshot(&out)
            .into_iter()
            .filter(|(p, _)| !p.ends_with(".lock"))
            .collect::<Vec<_>>(),
        before
    );
}

/// `run --out f.csv` over a 0600 file left a 0644 one.
#[test]
fn a_replaced_output_keeps_its_permissions() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("private.csv");
    std::fs::write(&out, "old").unwrap();
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o600)).unwrap();
    let four = map("four-rooms.txt");
    let run = rgoal()
        .args([
            "run",
            "--map",
            &four,
            "--steps",
            "2000",
            "--bin",
            "1000",
            "--out",
            s(&out),
        ])
        .output()
        .unwrap();
    ok(&run);
    assert!(std::fs::read_to_string(&out).unwrap().starts_with("phase,step"));
    assert_eq!(std::fs::metadata(&out).unwrap().permissions().mode() & 0o777, 0o600);
}

/// The stale `.NAME.PID.tmp` files of a killed rewrite were never removed. They are removed when the
/// directory is next opened, and only rgoal's own of processes that are gone.
#[test]
fn stale_temporary_files_of_a_killed_rgoal_are_removed_when_the_directory_is_opened() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let out = dir.path().join("out");
    sweep(&config, &out, &["--quiet", "--limit", "3"]);
    let stale = out.join(".runs.csv.4294967.tmp");
    let live = out.join(format!(".runs.csv.{}.tmp", std::process::id()));
    let other = out.join("notes.4294967.tmp");
    for f in [&stale, &live, &other] {
        std::fs::write(f, "x").unwrap();
    }
    sweep(&config, &out, &["--quiet"]);
    assert!(!stale.exists(), "the stale temporary file is left");
    assert!(
        live.exists() && other.exists(),
        "a file that is not a dead rgoal's was removed"
    );
}

/// A 250-character `--out` name that the file system accepts was refused: the temporary name did not fit.
#[test]
fn an_output_name_as_long_as_the_file_system_allows_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let name = format!("{}.csv", "x".repeat(251));
    assert_eq!(name.len(), 255);
    let out = dir.path().join(&name);
    let four = map("four-rooms.txt");
    ok(&rgoal()
        .args([
            "run",
            "--map",
            &four,
            "--steps",
            "2000",
            "--bin",
            "1000",
            "--out",
            s(&out),
        ])
        .output()
        .unwrap());
    assert!(out.is_file());
    // Nothing else is left beside it.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

/// `run --out /dev/stdout` renamed a new file over the shell's target instead of writing to it.
#[test]
fn an_output_that_names_a_file_descriptor_is_refused_and_the_shells_file_is_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("shell-target.txt");
    std::fs::write(&target, "").unwrap();
    let four = map("four-rooms.txt");
    for out in ["/dev/stdout", "/proc/self/fd/1", "/dev/fd/1"] {
        let file = std::fs::OpenOptions::new().append(true).open(&target).unwrap();
        let before = std::fs::metadata(&target).unwrap();
        let run = StdCommand::new(assert_cmd::cargo::cargo_bin("rgoal"))
            .args(["run", "--map", &four, "--steps", "2000", "--bin", "1000", "--out", out])
            .stdout(Stdio::from(file))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{out}: {err}");
        assert!(err.contains("names an open file descriptor"), "{out}: {err}");
        use std::os::unix::fs::MetadataExt;
        assert_eq!(
            std::fs::metadata(&target).unwrap().ino(),
            before.ino(),
            "{out} was renamed over"
        );
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "", "{out}");
    }
}

/// `route --out r.txt` and `maze --out m.csv` wrote PNGs under those names.
#[test]
fn a_picture_output_that_is_not_png_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let four = map("four-rooms.txt");
    let (r, m) = (dir.path().join("r.txt"), dir.path().join("m.csv"));
    refused(
        &[
            "route",
            "--map",
            &four,
            "--from",
            "0",
            "--to",
            "1",
            "--steps",
            "2000",
            "--bin",
            "1000",
            "--out",
            s(&r),
        ],
        "ending in .png",
    );
    refused(&["maze", "--map", &four, "--out", s(&m)], "ending in .png");
    assert!(!r.exists() && !m.exists());
}

// ---- Every file rgoal writes, it can read back; sizes and numbers bounded ----

/// A config with a 40,000-value axis wrote a manifest that resume, `plot` and `merge` then refused: the
/// finished runs were stranded. A sweep whose manifest rgoal could not read back is refused before any
/// map is made or any run starts.
#[test]
fn a_sweep_whose_manifest_rgoal_could_not_read_back_is_refused_before_any_run() {
    let dir = tempfile::tempdir().unwrap();
    // Nine generate tables of 10,000 layouts each: 90,000 maps, each a table of its own in the manifest.
    let seeds: Vec<String> = (0..10_000).map(|i| i.to_string()).collect();
    let tables: Vec<String> = (16..25)
        .map(|size| {
            format!(
                "{{ generate = {{ size = {size}, landmarks = 2, seed = [{}] }} }}",
                seeds.join(",")
            )
        })
        .collect();
    let path = dir.path().join("huge.toml");
    std::fs::write(
        &path,
        format!("map = [{}]\nsteps = 2000\nbin = 1000\nseeds = 1\n", tables.join(",\n")),
    )
    .unwrap();
    assert!(std::fs::metadata(&path).unwrap().len() < 1 << 20);
    let out = dir.path().join("out");
    let t0 = Instant::now();
    let err = refused(
        &["sweep", "--config", s(&path), "--out", s(&out)],
        "grid: the sweep's manifest",
    );
    assert!(err.contains("split the sweep"), "{err}");
    assert!(!out.exists());
    assert!(t0.elapsed() < Duration::from_secs(60), "no map may be made first");

    // A manifest over the old limit of 1 MiB is read back: its sweep resumes.
    let values: Vec<String> = (0..40_000).map(|i| format!("{}", 1_000_000 + 17 * i)).collect();
    let long = config(
        dir.path(),
        "long.toml",
        &format!(
            "steps = 2000\nbin = 1000\nseeds = 1\nmax_episode_virtual = [{}]\n",
            values.join(", ")
        ),
    );
    let out = dir.path().join("long");
    sweep(&long, &out, &["--quiet", "--limit", "1"]);
    let manifest = std::fs::metadata(out.join("manifest.toml")).unwrap().len();
    sweep(&long, &out, &["--quiet", "--limit", "1"]);
    assert_eq!(journaled(&out), 2, "the resume read its {manifest}-byte manifest");
}

/// `--resamples`, `--sizes`, `--replications`, `--agents` at u64::MAX panicked ("capacity overflow") or
/// aborted; `route --max-route-steps` huge grew memory by 65 MB/s on a route that never ends.
#[test]
fn every_numeric_flag_is_bounded() {
    let max = u64::MAX.to_string();
    let dir = tempfile::tempdir().unwrap();
    let four = map("four-rooms.txt");
    let d = s(dir.path());
    for (args, flag) in [
        (vec!["compare", d, "--by", "depth", "--resamples", &max], "--resamples"),
        (vec!["coverage", "--simulated", "--resamples", &max], "--resamples"),
        (
            vec!["coverage", "--simulated", "--replications", &max],
            "--replications",
        ),
        (vec!["coverage", "--simulated", "--sizes", &max], "--sizes"),
        (vec!["throughput", "--map", &four, "--agents", &max], "--agents"),
        (
            vec![
                "route",
                "--map",
                &four,
                "--from",
                "0",
                "--to",
                "1",
                "--max-route-steps",
                &max,
            ],
            "--max-route-steps",
        ),
        (vec!["run", "--map", &four, "--steps", &max], "--steps"),
        (
            vec!["run", "--map", &four, "--max-episode-steps", &max],
            "--max-episode-steps",
        ),
    ] {
        let err = refused(&args, flag);
        assert!(err.contains("must be at most"), "{args:?}: {err}");
    }
}

/// `coverage --steps` takes commas while `--help` showed its default with spaces: every list flag shows
/// its default in the form it takes.
#[test]
fn list_flags_show_their_defaults_in_the_form_they_take() {
    let help = rgoal().args(["coverage", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&help.stdout);
    assert!(
        help.contains("[default: 300000,2500000,3000000]") && help.contains("[default: 3,5,10,30]"),
        "{help}"
    );
    // The form is the one parsed: the second value of "3,1" is read, and refused.
    refused(
        &["coverage", "--simulated", "--sizes", "3,1"],
        "an interval needs at least 2 seeds",
    );
    refused(
        &["coverage", "/no/such/sweep", "--steps", "1000,2000", "--sizes", "3,5"],
        "sweep directory",
    );
}

/// `RAYON_NUM_THREADS=100000` spawned thousands of threads, wrote nothing and ignored SIGTERM.
#[test]
fn rayon_num_threads_has_the_cap_of_threads() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let out = dir.path().join("out");
    for value in ["100000", "many"] {
        let run = rgoal()
            .env("RAYON_NUM_THREADS", value)
            .args(["sweep", "--config", s(&config), "--out", s(&out)])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{err}");
        assert!(err.contains("RAYON_NUM_THREADS: "), "{err}");
        assert!(!out.exists());
    }
    ok(&rgoal()
        .env("RAYON_NUM_THREADS", "2")
        .args(["sweep", "--config", s(&config), "--out", s(&out), "--quiet"])
        .output()
        .unwrap());
}

/// `RGOAL_LANES` names a lane width the processor has, or the command refuses it before any run; the
/// widths it has all give a sweep the same files, and `throughput` says which one ran.
#[test]
fn rgoal_lanes_is_a_width_this_processor_has() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let out = dir.path().join("out");
    let run = rgoal()
        .env("RGOAL_LANES", "avx1024")
        .args(["sweep", "--config", s(&config), "--out", s(&out)])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{err}");
    assert!(
        err.contains("RGOAL_LANES") && err.contains("portable, avx2 or avx512"),
        "{err}"
    );
    assert!(!out.exists());
    let mut first: Option<Vec<u8>> = None;
    for width in rgoal::policy::isa::LaneWidth::available() {
        let out = dir.path().join(width.name());
        ok(&rgoal()
            .env("RGOAL_LANES", width.name())
            .args(["sweep", "--config", s(&config), "--out", s(&out), "--quiet"])
            .output()
            .unwrap());
        let runs = std::fs::read(out.join("runs.csv")).unwrap();
        match &first {
            None => first = Some(runs),
            Some(f) => assert!(f == &runs, "runs.csv differs on {width:?}"),
        }
        let t = rgoal()
            .env("RGOAL_LANES", width.name())
            .args([
                "throughput",
                "--map",
                "maps/paper-fig4.txt",
                "--steps",
                "2000",
                "--bin",
                "1000",
                "--agents",
                "1",
                "--json",
            ])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&t.stdout);
        assert!(
            text.contains(&format!("\"lanes\":\"{}\"", width.name())),
            "{text} {}",
            String::from_utf8_lossy(&t.stderr)
        );
    }
}

/// A 5000 x 5000 map passed the memory check at 1.1 GiB and then used 5.4 GB: the check counted the Q
/// table and not the table each agent is built from, its step table or its landmark index. The peak
/// memory of a run on a large generated map must lie within the check's count (and what the maze
/// itself takes, which is in memory before the check).
#[test]
fn the_memory_check_counts_every_table_a_run_allocates() {
    if !Path::new("/proc/self/status").exists() {
        return crate::common::skip("no /proc to read peak memory from");
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("big.txt");
    ok(&rgoal()
        .args([
            "genmap",
            "--width",
            "600",
            "--height",
            "600",
            "--landmarks",
            "6",
            "--out",
            s(&path),
        ])
        .output()
        .unwrap());
    let maze = rgoal::world::Maze::load(&path).unwrap();
    let need = rgoal::run::memory_need(&maze, 1, rgoal::agent::Method::Rgoal);
    // The maze's own tables (a byte per tile, a cell index per tile, a position and a landmark per cell,
    // the text it was read from) and the process's own memory.
    let tiles = u64::from(maze.width()) * u64::from(maze.height());
    let slack = 17 * tiles + 16 * maze.n_cells() as u64 + (48 << 20);
    let mut child = StdCommand::new(assert_cmd::cargo::cargo_bin("rgoal"))
        .args(["run", "--map", s(&path), "--steps", "40000", "--bin", "20000"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut peak = 0u64;
    while child.try_wait().unwrap().is_none() {
        if let Ok(status) = std::fs::read_to_string(format!("/proc/{}/status", child.id()))
            && let Some(line) = status.lines().find(|l| l.starts_with("VmHWM:"))
        {
            let kb: u64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
            peak = peak.max(kb * 1024);
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    assert!(peak > 0, "no peak read");
    assert!(
        peak <= need + slack,
        "peak {peak} bytes, but the check counted {need} (+ {slack} for the maze)"
    );
    // And it is not a loose bound: the count is within a third of what the run really took (a count of
    // the Q table and the environment alone once took half the peak; one that still counted the
    // reference-layout table the kernel no longer builds took twice the kernel's tables).
    assert!(
        need <= peak + peak / 3,
        "peak {peak} bytes, but the check counted {need}"
    );
}

// ---- Every input of the analysis commands validated ----

/// Replaces field `column` (by name) of data line `line` (1 = the first row after the header) of a CSV,
/// and, in a sweep directory, forges the manifest's checksum of it (`common::forge_checksums`): the
/// checksum refuses any edit first (`journal_truth.rs`); these tests pin the checks behind it.
fn edit_csv(path: &Path, line: usize, column: &str, value: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let k = lines[0].split(',').position(|c| c == column).unwrap();
    let mut fields: Vec<String> = lines[line].split(',').map(str::to_string).collect();
    fields[k] = value.to_string();
    lines[line] = fields.join(",");
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
    let dir = path.parent().unwrap();
    if dir.join("manifest.toml").exists() {
        crate::common::forge_checksums(dir);
    }
}

/// The 1-based column of `name` in a CSV's header.
fn column_of(path: &Path, name: &str) -> usize {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines().next().unwrap().split(',').position(|c| c == name).unwrap() + 1
}

/// `plot --kind final` with one `final` of 1e200 in `metrics.csv` spun in plotters' tick code for ten
/// minutes and more.
#[test]
fn a_metric_out_of_range_is_refused_by_plot_by_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let out = dir.path().join("out");
    sweep(&config, &out, &["--quiet"]);
    let metrics = out.join("metrics.csv");
    edit_csv(&metrics, 3, "final", "1e200");
    let col = column_of(&metrics, "final");
    let t0 = Instant::now();
    let err = refused(
        &[
            "plot",
            s(&out),
            "--kind",
            "final",
            "--x",
            "depth",
            "--out",
            s(&dir.path().join("f.png")),
        ],
        &format!("metrics.csv:4:{col}: final is 1e200"),
    );
    assert!(err.contains("a score is a finite number"), "{err}");
    assert!(t0.elapsed() < Duration::from_secs(30));
}

/// `agree` and `compare` on NaN, inf, negative, 1e300 or duplicated rows printed NaN intervals, or n = 10
/// from 5 runs, and "the sweeps agree" with exit 0.
#[test]
fn bad_metric_rows_are_refused_by_agree_and_compare_naming_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let good = dir.path().join("good");
    sweep(&config, &good, &["--quiet"]);
    let col = |name: &str| column_of(&good.join("metrics.csv"), name);
    for (field, value, want) in [
        ("final", "NaN", format!("metrics.csv:3:{}: final is NaN", col("final"))),
        ("auc", "inf", format!("metrics.csv:3:{}: auc is inf", col("auc"))),
        (
            "final",
            "-0.5",
            format!("metrics.csv:3:{}: final is -0.5", col("final")),
        ),
        ("auc", "1e300", format!("metrics.csv:3:{}: auc is 1e300", col("auc"))),
        (
            "run_id",
            "0",
            format!("metrics.csv:3:{}: run 0 is also on line 2", col("run_id")),
        ),
        (
            "best_possible",
            "7",
            format!("metrics.csv:3:{}: normalized_final is", col("normalized_final")),
        ),
    ] {
        let bad = dir.path().join(format!("bad-{field}-{value}"));
        copy_files(&good, &bad);
        edit_csv(&bad.join("metrics.csv"), 2, field, value);
        refused(&["agree", s(&good), s(&bad)], &want);
        refused(&["agree", s(&bad), s(&good)], &want);
        refused(&["compare", s(&bad), "--by", "depth"], &want);
    }
    // A best score consistent with its row but not the manifest's for the map.
    let odd = dir.path().join("odd-best");
    copy_files(&good, &odd);
    for (field, value) in [("final", "0.7"), ("best_possible", "7"), ("normalized_final", "0.1")] {
        edit_csv(&odd.join("metrics.csv"), 1, field, value);
    }
    refused(
        &["compare", s(&odd), "--by", "depth"],
        &format!(
            "metrics.csv:2:{}: best_possible is 7, but the manifest gives",
            col("best_possible")
        ),
    );
    // Without a manifest (a kept record of the metrics alone) the rows are still checked.
    let kept = dir.path().join("kept");
    std::fs::create_dir(&kept).unwrap();
    std::fs::copy(good.join("metrics.csv"), kept.join("metrics.csv")).unwrap();
    edit_csv(&kept.join("metrics.csv"), 1, "final", "NaN");
    refused(&["compare", s(&kept), "--by", "depth"], "metrics.csv:2:");
}

/// `rgoal coverage DIR` pooled every grid point's runs into one population ("12 seeds" from 2 points x
/// 6 seeds).
#[test]
fn coverage_of_a_sweep_measures_each_grid_point_on_its_own() {
    let dir = tempfile::tempdir().unwrap();
    let config = config(
        dir.path(),
        "c.toml",
        "steps = 4000\nbin = 2000\nseeds = 6\ndepth = [0, 4]\n",
    );
    let out = dir.path().join("out");
    sweep(&config, &out, &["--quiet"]);
    let run = rgoal()
        .args([
            "coverage",
            s(&out),
            "--steps",
            "4000",
            "--sizes",
            "3",
            "--replications",
            "20",
            "--resamples",
            "20",
        ])
        .output()
        .unwrap();
    ok(&run);
    let table = String::from_utf8_lossy(&run.stdout);
    for point in [
        "real runs of depth=0, window at 4000 steps (6 seeds)",
        "real runs of depth=4",
    ] {
        assert!(table.contains(point), "{table}");
    }
    assert!(!table.contains("12 seeds"), "{table}");
}

/// A 2 GiB sparse `runs.csv` was read whole by `coverage`.
#[test]
fn coverage_reads_runs_csv_under_the_bound_of_the_other_csvs() {
    let dir = tempfile::tempdir().unwrap();
    let runs = std::fs::File::create(dir.path().join("runs.csv")).unwrap();
    runs.set_len(2 << 30).unwrap();
    let t0 = Instant::now();
    refused(&["coverage", s(dir.path())], "more than the limit of 1073741824");
    assert!(t0.elapsed() < Duration::from_secs(10));
}

// ---- Configs: refused at config time, or applied ----

/// `depth = [4, 4]`, `alpha = [1, 1.0]` and `beta = [0.0, -0.0]` were accepted and ran the same seeds
/// twice; then `plot` refused the sweep's own summary. A duplicate appended when growing too.
#[test]
fn a_value_twice_in_an_axis_is_refused_naming_key_and_index() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    for (axis, key) in [
        ("depth = [4, 4]", "depth[1]"),
        ("alpha = [1, 1.0]", "alpha[1]"),
        ("beta = [0.0, -0.0]", "beta[1]"),
    ] {
        let c = config(
            dir.path(),
            "d.toml",
            &format!("steps = 2000\nbin = 1000\nseeds = 1\n{axis}\n"),
        );
        refused(&["sweep", "--config", s(&c), "--out", s(&out)], &format!("{key}: "));
        assert!(!out.exists());
    }
    let c = config(
        dir.path(),
        "g.toml",
        "steps = 2000\nbin = 1000\nseeds = 1\ndepth = [0, 2]\n",
    );
    sweep(&c, &out, &["--quiet"]);
    let g = config(
        dir.path(),
        "g2.toml",
        "steps = 2000\nbin = 1000\nseeds = 1\ndepth = [0, 2, 2]\n",
    );
    refused(&["sweep", "--config", s(&g), "--out", s(&out)], "depth[2]: ");
}

/// A changed `interval` or `[plot]` table on a finished sweep was silently ignored ("nothing to run").
/// The sweep is summarised again, and its files equal a fresh sweep's with the new settings.
#[test]
fn a_changed_interval_or_plot_table_on_a_finished_sweep_is_applied() {
    let dir = tempfile::tempdir().unwrap();
    let base = "steps = 4000\nbin = 2000\nseeds = 3\ndepth = [0, 2]\n";
    let before = config(dir.path(), "a.toml", base);
    let after = config(
        dir.path(),
        "b.toml",
        &format!("{base}interval = \"percentile-bootstrap\"\n[plot]\ntitle = \"Changed\"\n"),
    );
    let (out, fresh) = (dir.path().join("out"), dir.path().join("fresh"));
    sweep(&before, &out, &["--quiet"]);
    let old_summary = std::fs::read(out.join("summary.csv")).unwrap();
    let again = sweep(&after, &out, &[]);
    let note = String::from_utf8_lossy(&again.stderr);
    assert!(note.contains("made again from the journal (no run ran)"), "{note}");
    assert_ne!(std::fs::read(out.join("summary.csv")).unwrap(), old_summary);
    sweep(&after, &fresh, &["--quiet"]);
    assert_same_files(&out, &fresh);
    let manifest = std::fs::read_to_string(out.join("manifest.toml")).unwrap();
    assert!(manifest.contains("Changed"), "{manifest}");
    // The same config again: nothing to run, nothing written.
    let third = sweep(&after, &out, &[]);
    assert!(String::from_utf8_lossy(&third.stderr).contains("nothing to run"));
}

/// A `[plot] title` with control characters gave an SVG that was not XML. The config is refused, and a
/// control character that reaches a figure some other way (a map's file name) is replaced.
#[test]
fn control_characters_never_make_an_svg_that_is_not_xml() {
    let dir = tempfile::tempdir().unwrap();
    let c = config(
        dir.path(),
        "t.toml",
        "steps = 2000\nbin = 1000\nseeds = 1\n[plot]\ntitle = \"a\\u0001b\"\n",
    );
    refused(
        &["sweep", "--config", s(&c), "--out", s(&dir.path().join("o"))],
        "plot.title: ",
    );
    let odd = dir.path().join("four\u{1}rooms.txt");
    std::fs::copy(map("four-rooms.txt"), &odd).unwrap();
    let path = dir.path().join("odd.toml");
    let quoted = s(&odd).replace('\u{1}', "\\u0001");
    std::fs::write(
        &path,
        format!("map = \"{quoted}\"\nsteps = 2000\nbin = 1000\nseeds = 2\n"),
    )
    .unwrap();
    let out = dir.path().join("odd");
    sweep(&path, &out, &["--quiet"]);
    let svg = dir.path().join("odd.svg");
    ok(&rgoal().args(["plot", s(&out), "--out", s(&svg)]).output().unwrap());
    let text = std::fs::read_to_string(&svg).unwrap();
    roxmltree::Document::parse(&text).expect("the SVG is XML");
}

// ---- Messages that say what is wrong ----

/// `init_value = -3.5e38` was reported as "-inf"; `map = ""` said "error: :".
#[test]
fn a_refusal_shows_the_value_as_written() {
    let dir = tempfile::tempdir().unwrap();
    let c = config(dir.path(), "i.toml", "steps = 2000\nbin = 1000\ninit_value = -3.5e38\n");
    let out = dir.path().join("o");
    let err = refused(&["sweep", "--config", s(&c), "--out", s(&out)], "init_value: ");
    assert!(err.contains("got -3.5e38") && !err.contains("inf"), "{err}");
    let four = map("four-rooms.txt");
    let err = refused(&["run", "--map", &four, "--init-value", "-3.5e38"], "--init-value");
    assert!(err.contains("got -3.5e38"), "{err}");
    let empty = dir.path().join("e.toml");
    std::fs::write(&empty, "map = \"\"\nsteps = 2000\nbin = 1000\n").unwrap();
    refused(
        &["sweep", "--config", s(&empty), "--out", s(&out)],
        "map: an empty path",
    );
    assert!(!out.exists());
}

/// `plot FILE` or a missing directory blamed "curves.png".
#[test]
fn an_analysis_of_a_path_that_is_not_a_directory_names_that_path() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("file.csv");
    std::fs::write(&file, "x").unwrap();
    let missing = dir.path().join("missing");
    for p in [&file, &missing] {
        let err = refused(&["plot", s(p)], s(p));
        assert!(!err.contains("curves.png") && err.contains("sweep directory"), "{err}");
        refused(&["compare", s(p), "--by", "depth"], "sweep directory");
        refused(&["coverage", s(p)], "sweep directory");
    }
    assert!(!missing.exists());
}

/// `reproduce --configs DIR` from another directory failed only after running every sweep, when it came
/// to draw the maze.
#[test]
fn reproduce_from_another_directory_is_refused_before_any_run() {
    let dir = tempfile::tempdir().unwrap();
    let configs = format!("{}/scripts/sweeps", env!("CARGO_MANIFEST_DIR"));
    let out = dir.path().join("out");
    let t0 = Instant::now();
    let run = rgoal()
        .current_dir(dir.path())
        .args([
            "reproduce",
            "--quick",
            "--only",
            "fig5",
            "--configs",
            &configs,
            "--out",
            s(&out),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{err}");
    assert!(
        err.contains("maps/paper-fig4.txt") && err.contains("rgoal repository"),
        "{err}"
    );
    assert!(!out.exists());
    assert!(t0.elapsed() < Duration::from_secs(10));
}

/// `--repair` said "its run ran again" for every bad line, also when none ran, with no total.
#[test]
fn repair_reports_the_total_of_bad_lines_and_what_ran() {
    let dir = tempfile::tempdir().unwrap();
    let config = small_config(dir.path());
    let out = dir.path().join("out");
    sweep(&config, &out, &["--quiet"]);
    let journal = out.join("journal.jsonl");
    let text = std::fs::read_to_string(&journal).unwrap();
    let damaged: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i < 2 {
                l.replacen("\"ok\"", "\"okk\"", 1)
            } else {
                l.to_string()
            }
        })
        .collect();
    std::fs::write(&journal, damaged.join("\n") + "\n").unwrap();
    let repaired = sweep(&config, &out, &["--repair", "--limit", "0"]);
    let note = String::from_utf8_lossy(&repaired.stderr);
    assert!(note.contains("dropped 2 bad line(s) (line 1: "), "{note}");
    assert!(note.contains("and 1 more") && note.contains("ran 0 run(s)"), "{note}");
}

// ---- The first signal ends any work that has no run in flight ----

/// Sends SIGTERM to a command once it has run for `after`, and returns its exit status and how long it
/// took to end after the signal.
fn terminate(args: &[&str], after: Duration) -> (Option<i32>, Duration) {
    let mut child = StdCommand::new(assert_cmd::cargo::cargo_bin("rgoal"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(after);
    assert!(child.try_wait().unwrap().is_none(), "{args:?} ended before the signal");
    StdCommand::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    let t0 = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return (status.code(), t0.elapsed());
        }
        if t0.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            panic!("{args:?} went on for 20 s after SIGTERM");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// SIGTERM or Ctrl-C outside a sweep's runs (coverage, map generation, ...) printed "stopping; finished
/// runs are kept" and the work went on; only a second signal ended it (39 s on an 8000 x 8000 map).
#[test]
fn with_no_run_in_flight_the_first_signal_ends_the_command_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.txt");
    for args in [
        // Long (about half an hour here), but within coverage's bound on work.
        vec![
            "coverage",
            "--simulated",
            "--sizes",
            "10",
            "--replications",
            "50000",
            "--resamples",
            "2000",
        ],
        vec![
            "genmap",
            "--width",
            "4000",
            "--height",
            "4000",
            "--landmarks",
            "8",
            "--out",
            s(&big),
        ],
    ] {
        let (code, took) = terminate(&args, Duration::from_millis(700));
        assert_eq!(code, Some(143), "{args:?}");
        assert!(took < Duration::from_secs(2), "{args:?} took {took:?} to stop");
    }
    assert!(!big.exists(), "a map was written after the signal");
}
