//! [`sweep`]: open the directory (refusing another sweep's), read what the journal already holds, run
//! the rest in parallel, each finished run appended at once, and at the end make every file from the
//! journal.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use super::error::SweepError;
use super::files::{runs_csv, runs_rows, write_outputs};
use super::journal::{self, Entry, Status};
use super::journal::{bad_journal, fits};
use super::manifest;
use super::open::{already_complete, open_dir, unusable};
use super::spec::{GridPoint, SweepSpec};
use super::{SweepOptions, SweepReport};
use crate::base::fs::{RecordAppender, write_atomic};
use crate::base::{ConfigError, FileError};
use crate::export::csv_bytes;
use crate::export::sweep::RUNS_FILE;
use crate::run::{BATCH, RunError, RunSeed, check_memory};
use crate::world::Env;

/// Runs (or resumes) a sweep into `opts.out`: every (grid point, seed) of `spec`, in parallel, each
/// finished run journaled at once; then `runs.csv`, `summary.csv`, `status.csv`, `episodes.csv` and
/// `manifest.toml` made from the journal. Running it again on the same directory resumes.
///
/// ```
/// use rgoal::sweep::{SweepOptions, SweepSpec, sweep};
///
/// let maps = concat!(env!("CARGO_MANIFEST_DIR"), "/maps");
/// let config = "map = \"four-rooms.txt\"\nsteps = 20000\nbin = 10000\nseeds = 2\ndepth = [0, 4]\n";
/// let spec = SweepSpec::parse(config, maps.as_ref())?;
/// let out = std::env::temp_dir().join(format!("rgoal-sweep-example-{}", std::process::id()));
/// let report = sweep(&spec, &SweepOptions { threads: Some(1), ..SweepOptions::new(&out) })?;
/// assert!(report.complete);
/// assert_eq!(report.ran, 4); // 2 grid points x 2 seeds
/// // summary.csv: a header, then one row per grid point and score window.
/// let summary = std::fs::read_to_string(out.join("summary.csv"))?;
/// assert_eq!(summary.lines().count(), 1 + 2 * 2);
/// // Run again: everything is in the journal, so nothing runs.
/// assert_eq!(sweep(&spec, &SweepOptions::new(&out))?.ran, 0);
/// std::fs::remove_dir_all(&out)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn sweep(spec: &SweepSpec, opts: &SweepOptions) -> Result<SweepReport, SweepError> {
    let t0 = Instant::now();
    let points: Vec<GridPoint> = spec.points().collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
        .map_err(|e| ConfigError::new("--threads", e.to_string()))?;
    let threads = pool.current_num_threads();
    // At most a batch of runs per thread holds a Q table at once.
    let in_flight = ((threads * BATCH) as u64).min(spec.n_runs());
    let envs = load_maps(spec, &points, in_flight)?;
    let dir = &opts.out;
    let super::open::Opened {
        lock: _lock,
        mut manifest,
        was_complete,
        grown,
    } = open_dir(dir, spec, opts, &envs)?;
    let sweep_id = manifest.fingerprint();
    // A directory whose runs are all there is left as it is: nothing to run, nothing to rewrite (its
    // manifest keeps the command and commit that made its runs).
    if was_complete && let Some(done) = already_complete(dir, spec, &points, opts, &sweep_id)? {
        return Ok(SweepReport {
            runs_in_shard: manifest.runs_in_shard,
            done_before: done,
            ran: 0,
            failed: 0,
            first_failure: None,
            repaired: Vec::new(),
            complete: true,
            already_complete: true,
            grown,
            interrupted: false,
            threads,
            steps: 0,
            wall_seconds: t0.elapsed().as_secs_f64(),
            peak_rss_bytes: crate::base::os::peak_rss_bytes(),
        });
    }
    let manifest_path = dir.join(manifest::FILE);
    write_atomic(&manifest_path, manifest.to_toml().as_bytes())
        .map_err(|e| unusable(&manifest_path, "cannot write to the output directory", e))?;
    let Resumed {
        sinks,
        done_before,
        todo,
        repaired,
    } = resume(dir, spec, &points, opts, &sweep_id)?;

    let ran = pool.install(|| run_all(spec, &points, &envs, &todo, sinks, opts, &sweep_id))?;

    // Every output file from the journal, in run order.
    let journal_path = dir.join(journal::FILE);
    let all = journal::read(&journal_path, |e| fits(spec, &points, &sweep_id, e))?;
    if let Some(bad) = all.bad.first() {
        // Only this process writes the journal (it holds the lock), so this is a bug or a failing disk.
        return Err(bad_journal(&journal_path, &all.bad, bad, "after this sweep wrote it").into());
    }
    let mut entries = all.entries;
    entries.sort_by_key(|e| e.run_id);
    entries.dedup_by_key(|e| e.run_id);
    let failed: Vec<&Entry> = entries.iter().filter(|e| e.status == Status::Failed).collect();
    let first_failure = failed
        .first()
        .map(|e| format!("run {}: {}", e.run_id, e.error.clone().unwrap_or_default()));
    manifest.runs_done = entries.len() as u64;
    manifest.runs_failed = failed.len() as u64;
    manifest.complete = manifest.runs_done == manifest.runs_in_shard;
    manifest.finished = Some(manifest::now());
    write_outputs(dir, spec, &points, &entries, &manifest)?;

    Ok(SweepReport {
        runs_in_shard: manifest.runs_in_shard,
        done_before,
        ran: ran.runs,
        failed: manifest.runs_failed,
        first_failure,
        repaired,
        grown,
        complete: manifest.complete,
        already_complete: false,
        interrupted: crate::base::interrupt::requested(),
        threads,
        steps: ran.steps,
        wall_seconds: t0.elapsed().as_secs_f64(),
        peak_rss_bytes: crate::base::os::peak_rss_bytes(),
    })
}

/// Loads the maps of a sweep and checks every grid point against its map, and that `agents` Q tables of
/// each map fit in memory, before any is allocated.
fn load_maps(spec: &SweepSpec, points: &[GridPoint], agents: u64) -> Result<Vec<Env>, SweepError> {
    let available = crate::base::os::available_memory_bytes();
    let mut envs = Vec::with_capacity(spec.map_sources.len());
    for (source, name) in spec.map_sources.iter().zip(&spec.maps) {
        let maze = source.load()?;
        check_memory(&maze, Path::new(name), agents, available)?;
        envs.push(Env::new(maze));
    }
    for point in points {
        point.config.validate_for(envs[point.map].maze())?;
    }
    Ok(envs)
}

/// The journal and `runs.csv` open for appending, both cut back to whole records.
struct Sinks {
    journal: journal::Appender,
    journal_path: PathBuf,
    runs: RecordAppender,
    runs_path: PathBuf,
}

/// Where a sweep resumes: its open files, the runs done before, the runs to do, and the bad journal
/// lines that `--repair` dropped.
struct Resumed {
    sinks: Sinks,
    done_before: u64,
    todo: Vec<u64>,
    repaired: Vec<(usize, String)>,
}

/// Reads what the journal already holds (dropping a torn last line), rebuilds `runs.csv` from it so
/// that it matches whatever state a kill left it in, and lists the runs of this shard still to run.
/// A bad line (damaged, from another sweep, a run that does not fit) refuses the resume unless
/// `opts.repair`, which rewrites the journal with its good lines and returns the bad ones.
fn resume(
    dir: &Path,
    spec: &SweepSpec,
    points: &[GridPoint],
    opts: &SweepOptions,
    sweep_id: &str,
) -> Result<Resumed, SweepError> {
    let journal_path = dir.join(journal::FILE);
    let mut found = journal::read(&journal_path, |e| fits(spec, points, sweep_id, e))?;
    if let Some(first) = found.bad.first() {
        if !opts.repair {
            return Err(bad_journal(&journal_path, &found.bad, first, "in the journal").into());
        }
        let good: String = found.entries.iter().map(Entry::line).collect();
        write_atomic(&journal_path, good.as_bytes()).map_err(FileError::write(&journal_path))?;
        found.valid_len = good.len() as u64;
    }
    let mut done = vec![false; spec.n_runs() as usize];
    for e in &found.entries {
        done[e.run_id as usize] = true;
    }
    let done_before = done.iter().filter(|&&d| d).count() as u64;
    let journal = journal::Appender::open(&journal_path, found.valid_len)
        .map_err(|e| unusable(&journal_path, "cannot write the journal", e))?;
    let runs_path = dir.join(RUNS_FILE);
    let mut sorted = found.entries;
    sorted.sort_by_key(|e| e.run_id);
    write_atomic(&runs_path, &runs_csv(spec, points, &sorted)).map_err(FileError::write(&runs_path))?;
    drop(sorted);
    let runs_len = std::fs::metadata(&runs_path)
        .map_err(|e| unusable(&runs_path, "cannot read", e))?
        .len();
    let runs = RecordAppender::open(&runs_path, runs_len).map_err(|e| unusable(&runs_path, "cannot write", e))?;
    let mut todo: Vec<u64> = (0..spec.n_runs())
        .filter(|&r| opts.shard.owns(r) && !done[r as usize])
        .collect();
    if let Some(limit) = opts.limit {
        todo.truncate(limit as usize);
    }
    let sinks = Sinks {
        journal,
        journal_path,
        runs,
        runs_path,
    };
    let repaired = found.bad.into_iter().map(|b| (b.line, b.why)).collect();
    Ok(Resumed {
        sinks,
        done_before,
        todo,
        repaired,
    })
}

/// What [`run_all`] did.
struct Ran {
    runs: u64,
    steps: u64,
}

/// Runs `todo` on the current rayon pool, [`BATCH`] runs interleaved per task, and appends each run's
/// journal line and rows as soon as it is over. Stops early on Ctrl-C, on a failed write, and with
/// `--fail-fast` on the first failed run.
fn run_all(
    spec: &SweepSpec,
    points: &[GridPoint],
    envs: &[Env],
    todo: &[u64],
    sinks: Sinks,
    opts: &SweepOptions,
    sweep_id: &str,
) -> Result<Ran, SweepError> {
    let bar = progress_bar(todo.len() as u64, opts.quiet);
    let (journal_path, runs_path) = (sinks.journal_path.clone(), sinks.runs_path.clone());
    let sinks = Mutex::new(sinks);
    let stop = AtomicBool::new(false);
    let write_failure: Mutex<Option<FileError>> = Mutex::new(None);
    let steps = AtomicU64::new(0);
    let ran = AtomicU64::new(0);
    let t_runs = Instant::now();
    // What happens to a run once it is over: its journal line and its rows, at once, as whole lines.
    let finish = |run_id: u64, outcome: Result<crate::run::record::RunRecord, String>| {
        let point = &points[(run_id / spec.seeds) as usize];
        let entry = match outcome {
            Ok(record) => {
                steps.fetch_add(record.result.counters.steps, Ordering::Relaxed);
                Entry::ok(sweep_id, run_id, &record)
            }
            Err(e) => Entry::failed(sweep_id, run_id, e),
        };
        if entry.status == Status::Failed && opts.fail_fast {
            stop.store(true, Ordering::Relaxed);
        }
        let rows = csv_bytes(&runs_rows(spec, point, &entry), None);
        let mut guard = sinks.lock().expect("no writer panics while holding the lock");
        let written = guard
            .journal
            .append(&entry)
            .map_err(FileError::write(&journal_path))
            .and_then(|()| guard.runs.append(&rows).map_err(FileError::write(&runs_path)));
        drop(guard);
        if let Err(e) = written {
            stop.store(true, Ordering::Relaxed);
            write_failure.lock().expect("not poisoned").get_or_insert(e);
            return;
        }
        ran.fetch_add(1, Ordering::Relaxed);
        bar.inc(1);
        let secs = t_runs.elapsed().as_secs_f64().max(1e-9);
        bar.set_message(format!(
            "{:.1} M steps/s",
            steps.load(Ordering::Relaxed) as f64 / secs / 1e6
        ));
    };
    // A task runs BATCH runs interleaved: a table each, freed when the run is over.
    todo.par_chunks(BATCH).for_each(|chunk| {
        if stop.load(Ordering::Relaxed) || crate::base::interrupt::requested() {
            return;
        }
        let jobs = chunk
            .iter()
            .map(|&run_id| {
                let point = &points[(run_id / spec.seeds) as usize];
                let seed = RunSeed {
                    base: spec.base_seed,
                    index: run_id % spec.seeds,
                };
                (&envs[point.map], &point.config, seed)
            })
            .collect();
        let mut reported = vec![false; chunk.len()];
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            crate::run::record::run_records(jobs, |i, r| {
                reported[i] = true;
                // A run cut short by Ctrl-C leaves no trace: a resume runs it again.
                if !matches!(r, Err(RunError::Interrupted { .. })) {
                    finish(chunk[i], r.map_err(|e| e.to_string()));
                }
            })
        }));
        if let Err(panic) = outcome {
            let why = format!("internal error (a bug in rgoal): {}", panic_text(&panic));
            for (&run_id, _) in chunk.iter().zip(&reported).filter(|(_, r)| !**r) {
                finish(run_id, Err(why.clone()));
            }
        }
    });
    bar.finish_and_clear();
    if let Some(e) = write_failure.into_inner().expect("not poisoned") {
        return Err(e.into());
    }
    let sinks = sinks.into_inner().expect("not poisoned");
    sinks.journal.sync().map_err(FileError::write(&journal_path))?;
    Ok(Ran {
        runs: ran.into_inner(),
        steps: steps.into_inner(),
    })
}

fn panic_text(panic: &Box<dyn std::any::Any + Send>) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic".into())
}

fn progress_bar(total: u64, quiet: bool) -> indicatif::ProgressBar {
    use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
    // The stderr target draws nothing when stderr is not a terminal.
    let target = if quiet {
        ProgressDrawTarget::hidden()
    } else {
        ProgressDrawTarget::stderr()
    };
    let bar = ProgressBar::with_draw_target(Some(total), target);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs  {msg}  ETA {eta}").expect("the template is valid"),
    );
    bar
}
