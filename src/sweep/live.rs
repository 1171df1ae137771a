//! One sweep in a work queue, once it is open (`open.rs`): its runs left to do, each run's journal line
//! as soon as it is over (the journal is the only file written as runs finish), and the files made from
//! the journal, once, at the end (or at a stop).

use std::path::PathBuf;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Instant;

use super::dir::files::{Entries, write_outputs};
use super::dir::journal::{self, Entry, Status};
use super::dir::manifest::{self, Manifest};
use super::error::SweepError;
use super::progress::Progress;
use super::spec::{GridPoint, SweepSpec};
use super::{SweepOptions, SweepReport};
use crate::base::FileError;
use crate::base::fs::DirLock;
use crate::run::{RunError, RunId, RunSeed};
use crate::world::Env;

/// A sweep with runs to do: its grid, maps, directory (locked), open files and the runs left.
pub(crate) struct Live<'a> {
    pub(super) spec: &'a SweepSpec,
    pub(super) opts: &'a SweepOptions,
    pub(super) points: Vec<GridPoint>,
    pub(super) envs: Vec<Env>,
    pub(super) _lock: DirLock,
    pub(super) manifest: Manifest,
    pub(super) sweep_id: String,
    pub(super) sinks: Mutex<Sinks>,
    pub(super) journal_path: PathBuf,
    pub(super) done_before: u64,
    pub(super) todo: Vec<RunId>,
    pub(super) repaired: Vec<(usize, String)>,
    pub(super) grown: Option<u64>,
    /// Every run was done, and the files are made again for this reason (see [`SweepReport::remade`]).
    pub(super) remake: Option<String>,
    /// The directory's manifest, kept if the files remade are the ones it lists (see `Opened::keep`).
    pub(super) keep: Option<Manifest>,
    /// Set by a failed write, or by a failed run with `fail_fast`: the sweep's other batches are skipped.
    pub(super) stop: AtomicBool,
    pub(super) write_failure: Mutex<Option<FileError>>,
    pub(super) steps: AtomicU64,
    /// The CPU time this invocation's threads spent in this sweep's runs, all threads together.
    pub(super) busy_nanos: AtomicU64,
    /// When this invocation opened the sweep, for its entry in the manifest's history.
    pub(super) started: String,
    pub(super) ran: AtomicU64,
    pub(super) batches_left: AtomicU64,
}

impl Live<'_> {
    /// The expected work of the runs `chunk`: real steps times one plus the thought episodes per real
    /// one (thought-mode runs are the long ones).
    pub(crate) fn cost(&self, chunk: &[RunId]) -> f64 {
        chunk
            .iter()
            .map(|&r| {
                let c = &self.points[self.spec.point_of(r)].config;
                c.steps as f64 * (1.0 + f64::from(c.think))
            })
            .sum()
    }

    /// Writes the journal line of a run that is over, as one whole line, and keeps where it is.
    fn record_run(
        &self,
        run_id: RunId,
        outcome: Result<crate::run::record::RunRecord, String>,
        progress: &impl Progress,
    ) {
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
        let mut guard = self.sinks.lock().expect("no writer panics while holding the lock");
        let Sinks { journal, spans } = &mut *guard;
        let written = journal
            .append(&entry)
            .map(|span| spans.push(span))
            .map_err(FileError::write(&self.journal_path));
        drop(guard);
        if let Err(e) = written {
            self.stop.store(true, Ordering::Relaxed);
            self.write_failure.lock().expect("not poisoned").get_or_insert(e);
            return;
        }
        self.ran.fetch_add(1, Ordering::Relaxed);
        progress.run_done();
    }

    /// Runs one batch of runs interleaved (a table each, freed when its run is over), unless the sweep
    /// or the process was told to stop.
    pub(crate) fn run_batch(&self, chunk: &[RunId], progress: &impl Progress) {
        if self.stop.load(Ordering::Relaxed) || crate::base::interrupt::requested() {
            return;
        }
        let jobs = chunk
            .iter()
            .map(|&run_id| {
                let point = &self.points[self.spec.point_of(run_id)];
                let seed = RunSeed {
                    base: self.spec.base_seed,
                    index: self.spec.seed_of(run_id),
                };
                (&self.envs[point.map], &point.config, seed)
            })
            .collect();
        let mut reported = vec![false; chunk.len()];
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            crate::run::record::run_records(jobs, self.spec.greedy, |i, r| {
                reported[i] = true;
                // A run cut short by Ctrl-C leaves no trace: a resume runs it again.
                if !matches!(r, Err(RunError::Interrupted { .. })) {
                    self.record_run(chunk[i], r.map_err(|e| e.to_string()), progress);
                }
            })
        }));
        if let Err(panic) = outcome {
            let why = format!("internal error (a bug in rgoal): {}", panic_text(&panic));
            for (&run_id, _) in chunk.iter().zip(&reported).filter(|(_, r)| !**r) {
                self.record_run(run_id, Err(why.clone()), progress);
            }
        }
    }

    /// Ends the sweep: every output file from the journal, in run order, and its report.
    pub(crate) fn write_outputs(&self, threads: usize, t0: Instant) -> Result<SweepReport, SweepError> {
        if let Some(e) = self.write_failure.lock().expect("not poisoned").take() {
            return Err(e.into());
        }
        let mut sinks = self.sinks.lock().expect("not poisoned");
        sinks.journal.sync().map_err(FileError::write(&self.journal_path))?;
        let (spec, points, dir) = (self.spec, &self.points, &self.opts.out);
        // Where every line is is known (indexed when the sweep opened, kept as lines were appended), so the
        // journal is not read again to find them: the files are made from it a slice of runs at a time, in
        // run order. Only this process writes it (it holds the lock), so no run is in it twice.
        let mut spans = std::mem::take(&mut sinks.spans);
        drop(sinks);
        spans.sort_by_key(|s| s.run_id);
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
        let mazes: Vec<&crate::world::Maze> = self.envs.iter().map(Env::maze).collect();
        let keep = self.keep.as_ref().filter(|_| self.ran.load(Ordering::Relaxed) == 0);
        write_outputs(dir, spec, points, &mazes, entries, &manifest, keep)?;
        Ok(SweepReport {
            runs_in_shard: manifest.runs_in_shard,
            done_before: self.done_before,
            ran: self.ran.load(Ordering::Relaxed),
            failed: manifest.runs_failed,
            first_failure,
            repaired: self.repaired.clone(),
            remade: self.remake.clone(),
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

/// The journal open for appending (cut back to whole lines), and where each of its good lines is: those
/// found when the sweep opened, then those appended since.
pub(super) struct Sinks {
    pub(super) journal: journal::Appender,
    pub(super) spans: Vec<journal::Span>,
}

fn panic_text(panic: &Box<dyn std::any::Any + Send>) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic".into())
}
