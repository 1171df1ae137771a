//! One sweep in a work queue, from its opened directory to its files: the runs left to do (read from
//! the journal on resume), each run's journal line and rows as soon as it is over, and the files made
//! from the journal at the end.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Instant;

use super::error::SweepError;
use super::files::{Entries, runs_csv_rows, write_outputs, write_runs_csv};
use super::journal::{self, Entry, Status};
use super::journal::{bad_journal, fits};
use super::manifest::{self, Manifest};
use super::open::{already_complete, open_dir, unusable};
use super::spec::{GridPoint, RunsFormat, SweepSpec};
use super::{SweepOptions, SweepReport};
use crate::base::FileError;
use crate::base::fs::{DirLock, RecordAppender, write_atomic};
use crate::run::{BATCH, RunError, RunSeed, check_memory};
use crate::world::Env;

/// A sweep once its directory is open: complete already, or with runs to do.
pub(crate) enum Stage<'a> {
    Complete(SweepReport),
    Live(Box<Live<'a>>),
}

/// A sweep with runs to do: its grid, maps, directory (locked), open files and the runs left.
pub(crate) struct Live<'a> {
    spec: &'a SweepSpec,
    opts: &'a SweepOptions,
    points: Vec<GridPoint>,
    envs: Vec<Env>,
    _lock: DirLock,
    manifest: Manifest,
    sweep_id: String,
    sinks: Mutex<Sinks>,
    journal_path: PathBuf,
    runs_path: PathBuf,
    done_before: u64,
    pub(crate) todo: Vec<u64>,
    repaired: Vec<(usize, String)>,
    grown: Option<u64>,
    /// Every run was done and only the summary's settings changed.
    resummarise: bool,
    /// Set by a failed write, or by a failed run with `fail_fast`: the sweep's other batches are skipped.
    stop: AtomicBool,
    write_failure: Mutex<Option<FileError>>,
    pub(crate) steps: AtomicU64,
    /// The CPU time this invocation's threads spent in this sweep's runs, all threads together.
    pub(crate) busy_nanos: AtomicU64,
    /// When this invocation opened the sweep, for its entry in the manifest's history.
    started: String,
    ran: AtomicU64,
    pub(crate) batches_left: AtomicU64,
}

/// Opens a sweep's directory, and reads what its journal holds: see [`sweep`](super::sweep).
pub(crate) fn open_sweep<'a>(
    spec: &'a SweepSpec,
    opts: &'a SweepOptions,
    threads: usize,
    t0: Instant,
) -> Result<Stage<'a>, SweepError> {
    spec.format.check_built()?;
    let points: Vec<GridPoint> = spec.points().collect();
    // At most a batch of runs per thread holds a Q table at once.
    let in_flight = ((threads * BATCH) as u64).min(spec.n_runs());
    let envs = load_maps(spec, &points, in_flight)?;
    let dir = &opts.out;
    let super::open::Opened {
        lock,
        manifest,
        was_complete,
        outputs_changed,
        grown,
    } = open_dir(dir, spec, opts, &envs)?;
    let sweep_id = manifest.fingerprint();
    // A directory whose runs are all there is left as it is: nothing to run, nothing to rewrite (its
    // manifest keeps the command and commit that made its runs). Unless the config summarises or draws
    // them otherwise: then the files are made again from the journal, with no run.
    let complete = match was_complete {
        true => already_complete(dir, spec, &points, opts, &sweep_id)?,
        false => None,
    };
    if let (Some(done), false) = (complete, outputs_changed) {
        return Ok(Stage::Complete(SweepReport {
            runs_in_shard: manifest.runs_in_shard,
            done_before: done,
            ran: 0,
            failed: 0,
            first_failure: None,
            repaired: Vec::new(),
            resummarised: false,
            complete: true,
            already_complete: true,
            grown,
            interrupted: false,
            threads,
            steps: 0,
            wall_seconds: t0.elapsed().as_secs_f64(),
            peak_rss_bytes: crate::base::os::peak_rss_bytes(),
        }));
    }
    let manifest_path = dir.join(manifest::FILE);
    write_atomic(&manifest_path, manifest.encode()?.as_bytes())
        .map_err(|e| unusable(&manifest_path, "cannot write to the output directory", e))?;
    let Resumed {
        sinks,
        done_before,
        todo,
        repaired,
    } = resume(dir, spec, &points, opts, &sweep_id)?;
    Ok(Stage::Live(Box::new(Live {
        spec,
        opts,
        points,
        envs,
        _lock: lock,
        manifest,
        sweep_id,
        journal_path: sinks.journal_path.clone(),
        runs_path: sinks.runs_path.clone(),
        sinks: Mutex::new(sinks),
        done_before,
        todo,
        repaired,
        grown,
        resummarise: complete.is_some() && outputs_changed,
        stop: AtomicBool::new(false),
        write_failure: Mutex::new(None),
        steps: AtomicU64::new(0),
        busy_nanos: AtomicU64::new(0),
        started: manifest::now(),
        ran: AtomicU64::new(0),
        batches_left: AtomicU64::new(0),
    })))
}

impl Live<'_> {
    /// The expected work of the runs `chunk`: real steps times one plus the thought episodes per real
    /// one (thought-mode runs are the long ones).
    pub(crate) fn cost(&self, chunk: &[u64]) -> f64 {
        chunk
            .iter()
            .map(|&r| {
                let c = &self.points[(r / self.spec.seeds) as usize].config;
                c.steps as f64 * (1.0 + f64::from(c.think))
            })
            .sum()
    }

    /// Writes the journal line and the rows of a run that is over, at once, as whole lines.
    fn record_run(
        &self,
        run_id: u64,
        outcome: Result<crate::run::record::RunRecord, String>,
        bar: &indicatif::ProgressBar,
    ) {
        let point = &self.points[(run_id / self.spec.seeds) as usize];
        let entry = match outcome {
            Ok(record) => {
                self.steps.fetch_add(record.result.counters.steps, Ordering::Relaxed);
                Entry::ok(&self.sweep_id, run_id, &record)
            }
            Err(e) => Entry::failed(&self.sweep_id, run_id, e),
        };
        if entry.status == Status::Failed && self.opts.fail_fast {
            self.stop.store(true, Ordering::Relaxed);
        }
        // Rows are appended as they come to a CSV; a Parquet file is written whole from the journal when
        // the sweep ends or stops.
        let rows = match self.spec.format {
            RunsFormat::Csv => runs_csv_rows(self.spec, point, &entry),
            RunsFormat::Parquet => Vec::new(),
        };
        let mut guard = self.sinks.lock().expect("no writer panics while holding the lock");
        let Sinks { journal, runs, .. } = &mut *guard;
        let written = journal
            .append(&entry)
            .map_err(FileError::write(&self.journal_path))
            .and_then(|()| match runs {
                Some(runs) => runs.append(&rows).map_err(FileError::write(&self.runs_path)),
                None => Ok(()),
            });
        drop(guard);
        if let Err(e) = written {
            self.stop.store(true, Ordering::Relaxed);
            self.write_failure.lock().expect("not poisoned").get_or_insert(e);
            return;
        }
        self.ran.fetch_add(1, Ordering::Relaxed);
        bar.inc(1);
    }

    /// Runs one batch of runs interleaved (a table each, freed when its run is over), unless the sweep
    /// or the process was told to stop.
    pub(crate) fn run_batch(&self, chunk: &[u64], bar: &indicatif::ProgressBar) {
        if self.stop.load(Ordering::Relaxed) || crate::base::interrupt::requested() {
            return;
        }
        let jobs = chunk
            .iter()
            .map(|&run_id| {
                let point = &self.points[(run_id / self.spec.seeds) as usize];
                let seed = RunSeed {
                    base: self.spec.base_seed,
                    index: run_id % self.spec.seeds,
                };
                (&self.envs[point.map], &point.config, seed)
            })
            .collect();
        let mut reported = vec![false; chunk.len()];
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            crate::run::record::run_records(jobs, |i, r| {
                reported[i] = true;
                // A run cut short by Ctrl-C leaves no trace: a resume runs it again.
                if !matches!(r, Err(RunError::Interrupted { .. })) {
                    self.record_run(chunk[i], r.map_err(|e| e.to_string()), bar);
                }
            })
        }));
        if let Err(panic) = outcome {
            let why = format!("internal error (a bug in rgoal): {}", panic_text(&panic));
            for (&run_id, _) in chunk.iter().zip(&reported).filter(|(_, r)| !**r) {
                self.record_run(run_id, Err(why.clone()), bar);
            }
        }
    }

    /// Ends the sweep: every output file from the journal, in run order, and its report.
    pub(crate) fn write_outputs(&self, threads: usize, t0: Instant) -> Result<SweepReport, SweepError> {
        if let Some(e) = self.write_failure.lock().expect("not poisoned").take() {
            return Err(e.into());
        }
        self.sinks
            .lock()
            .expect("not poisoned")
            .journal
            .sync()
            .map_err(FileError::write(&self.journal_path))?;
        let (spec, points, dir) = (self.spec, &self.points, &self.opts.out);
        // The journal is indexed, not read whole: the files are made from it a slice of runs at a time.
        let all = journal::index(&self.journal_path, |e| {
            fits(spec, points, &self.sweep_id, self.opts.shard, e)
        })?;
        if let Some(bad) = all.bad.first() {
            // Only this process writes the journal (it holds the lock), so this is a bug or a failing disk.
            return Err(bad_journal(&self.journal_path, &all.bad, bad, "after this sweep wrote it").into());
        }
        let spans = all.spans;
        let failed: Vec<&journal::Span> = spans.iter().filter(|s| s.failed).collect();
        let first_failure = match failed.first() {
            Some(span) => journal::read_spans(&self.journal_path, std::slice::from_ref(span))?
                .pop()
                .map(|e| format!("run {}: {}", e.run_id, e.error.unwrap_or_default())),
            None => None,
        };
        let mut manifest = self.manifest.clone();
        manifest.runs_done = spans.len() as u64;
        manifest.runs_failed = failed.len() as u64;
        manifest.complete = manifest.runs_done == manifest.runs_in_shard;
        let cpu_seconds = self.busy_nanos.load(Ordering::Relaxed) as f64 / 1e9;
        let invocation = manifest::Invocation::ended_now(
            &self.opts.command,
            &manifest.shard,
            self.started.clone(),
            self.ran.load(Ordering::Relaxed),
            threads,
            (t0.elapsed().as_secs_f64(), cpu_seconds),
        );
        manifest.finished = Some(invocation.finished.clone());
        manifest.invocations.push(invocation);
        let entries = Entries::Journal {
            path: &self.journal_path,
            spans: &spans,
        };
        write_outputs(dir, spec, points, entries, &manifest)?;
        Ok(SweepReport {
            runs_in_shard: manifest.runs_in_shard,
            done_before: self.done_before,
            ran: self.ran.load(Ordering::Relaxed),
            failed: manifest.runs_failed,
            first_failure,
            repaired: self.repaired.clone(),
            resummarised: self.resummarise,
            grown: self.grown,
            complete: manifest.complete,
            already_complete: false,
            interrupted: crate::base::interrupt::requested(),
            threads,
            steps: self.steps.load(Ordering::Relaxed),
            wall_seconds: t0.elapsed().as_secs_f64(),
            peak_rss_bytes: crate::base::os::peak_rss_bytes(),
        })
    }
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

/// The journal and, for a sweep of CSV rows, `runs.csv` open for appending, both cut back to whole
/// records.
struct Sinks {
    journal: journal::Appender,
    journal_path: PathBuf,
    runs: Option<RecordAppender>,
    runs_path: PathBuf,
}

/// Where a sweep resumes: its open files, the runs done before, the runs to do, and the bad journal
/// lines that `--repair` dropped.
struct Resumed {
    sinks: Sinks,
    done_before: u64,
    pub(crate) todo: Vec<u64>,
    repaired: Vec<(usize, String)>,
}

/// Reads what the journal already holds (dropping a torn last line), rebuilds `runs.csv` (of a CSV
/// sweep) from it so that it matches whatever state a kill left it in, and lists the runs of this shard
/// still to run. A bad line (damaged, from another sweep, a run that does not fit) refuses the resume unless
/// `opts.repair`, which rewrites the journal with its good lines and returns the bad ones.
fn resume(
    dir: &Path,
    spec: &SweepSpec,
    points: &[GridPoint],
    opts: &SweepOptions,
    sweep_id: &str,
) -> Result<Resumed, SweepError> {
    let journal_path = dir.join(journal::FILE);
    let mut found = journal::read(&journal_path, |e| fits(spec, points, sweep_id, opts.shard, e))?;
    if let Some(first) = found.bad.first() {
        if !opts.repair {
            return Err(bad_journal(&journal_path, &found.bad, first, "in the journal").into());
        }
        let good: String = found.entries.iter().map(Entry::line).collect();
        write_atomic(&journal_path, good.as_bytes()).map_err(FileError::write(&journal_path))?;
        found.valid_len = good.len() as u64;
    }
    let done = journal::done_runs(spec.n_runs(), &found.entries);
    let done_before = done.iter().filter(|&&d| d).count() as u64;
    let journal = journal::Appender::open(&journal_path, found.valid_len)
        .map_err(|e| unusable(&journal_path, "cannot write the journal", e))?;
    let runs_path = dir.join(spec.format.file());
    let runs = match spec.format {
        RunsFormat::Csv => {
            let mut sorted = found.entries;
            sorted.sort_by_key(|e| e.run_id);
            write_runs_csv(&runs_path, spec, points, &sorted)?;
            drop(sorted);
            let runs_len = std::fs::metadata(&runs_path)
                .map_err(|e| unusable(&runs_path, "cannot read", e))?
                .len();
            Some(RecordAppender::open(&runs_path, runs_len).map_err(|e| unusable(&runs_path, "cannot write", e))?)
        }
        RunsFormat::Parquet => None,
    };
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

fn panic_text(panic: &Box<dyn std::any::Any + Send>) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic".into())
}
