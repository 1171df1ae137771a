//! [`sweep`] and [`sweep_queue`]: open each directory (refusing another sweep's), read what its journal
//! already holds, run the rest of every sweep in one work queue, the longest batches first, each
//! finished run appended at once, and as each sweep ends make its files from its journal (`live.rs`).

use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::Instant;

use super::error::SweepError;
use super::live::Live;
use super::open::{Stage, open_sweep};
use super::progress::Progress;
use super::spec::SweepSpec;
use super::{SweepOptions, SweepReport};
use crate::run::{BATCH, RunId};

/// Runs (or resumes) a sweep into `opts.out`: every (grid point, seed) of `spec`, in parallel, each
/// finished run journaled at once; then `runs.csv` (or `runs.parquet`), `summary.csv`, `status.csv`,
/// `episodes.csv`, `metrics.csv` and `manifest.toml` made from the journal. Running it again on the same directory resumes.
///
/// ```
/// use rgoal::sweep::{SweepOptions, SweepSpec, sweep};
///
/// let maps = concat!(env!("CARGO_MANIFEST_DIR"), "/maps");
/// let config = "map = \"four-rooms.txt\"\nsteps = 20000\nbin = 10000\nseeds = 2\ndepth = [0, 4]\n";
/// let spec = SweepSpec::parse(config, maps.as_ref())?;
/// let out = std::env::temp_dir().join(format!("rgoal-sweep-example-{}", std::process::id()));
/// let report = sweep(&spec, &SweepOptions::new(&out))?;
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
///
/// It runs on rayon's default threads (`RAYON_NUM_THREADS`, else every core) and shows nothing;
/// [`sweep_queue`] of one sweep chooses the threads and tells its progress.
pub fn sweep(spec: &SweepSpec, opts: &SweepOptions) -> Result<SweepReport, SweepError> {
    let mut queue = sweep_queue(&[(spec, opts)], None, &(), |_, _| {})?;
    Ok(queue.reports.pop().expect("one sweep, one report"))
}

/// What [`sweep_queue`] did: each sweep's report, in the order given, and how busy the threads were.
#[non_exhaustive]
#[derive(Clone, Debug)]
pub struct QueueReport {
    /// Each sweep's report, in the order given.
    pub reports: Vec<SweepReport>,
    /// The pool's threads.
    pub threads: usize,
    /// The queue's wall time.
    pub wall_seconds: f64,
    /// The CPU seconds the threads spent running runs, all threads together.
    pub busy_seconds: f64,
}

impl QueueReport {
    /// The parallel efficiency of the queue: the CPU time of the runs over the wall time times the
    /// threads (1 when no thread ever waited, and nothing else took the cores).
    pub fn efficiency(&self) -> f64 {
        self.busy_seconds / (self.wall_seconds * self.threads as f64).max(1e-9)
    }
}

/// Runs several sweeps as one work queue on one pool: every run still to do of every sweep, in batches
/// of [`BATCH`], the batches with the most expected work first (real steps times one plus the thought
/// episodes per real one), so that no thread idles behind the last long runs of one sweep while another
/// sweep has work. Each sweep behaves as [`sweep`] alone would (its directory, lock, journal, resume and
/// files; its `limit`, `repair` and `fail_fast`); `done(i, report)` is called as soon as sweep `i` is
/// over, from the thread that finished it (a sweep already complete at once). The queue runs on
/// `threads` (`None`: rayon's default) and tells `progress` how it goes.
pub fn sweep_queue(
    sweeps: &[(&SweepSpec, &SweepOptions)],
    threads: Option<usize>,
    progress: &impl Progress,
    done: impl Fn(usize, &SweepReport) + Sync,
) -> Result<QueueReport, SweepError> {
    let t0 = Instant::now();
    let pool = crate::base::pool::thread_pool(threads)?;
    let threads = pool.current_num_threads();
    // Open every sweep before the first run: a bad directory or map stops the queue before any work.
    let mut stages = Vec::with_capacity(sweeps.len());
    for &(spec, opts) in sweeps {
        stages.push(open_sweep(spec, opts, threads, t0)?);
    }
    let mut reports: Vec<Option<SweepReport>> = vec![None; sweeps.len()];
    let mut live: Vec<(usize, Live)> = Vec::new();
    for (i, stage) in stages.into_iter().enumerate() {
        match stage {
            Stage::Complete(report) => {
                done(i, &report);
                reports[i] = Some(report);
            }
            Stage::Live(l) => live.push((i, *l)),
        }
    }
    // The batches of every live sweep, the most work first (a stable sort: ties keep the sweeps' order).
    let mut batches: Vec<(usize, &[RunId], f64)> = live
        .iter()
        .enumerate()
        .flat_map(|(k, (_, l))| l.todo.chunks(BATCH).map(move |chunk| (k, chunk, l.cost(chunk))))
        .collect();
    batches.sort_by(|a, b| b.2.total_cmp(&a.2));
    for (_, l) in &live {
        l.batches_left
            .store(l.todo.chunks(BATCH).count() as u64, Ordering::Relaxed);
    }
    progress.start(live.iter().map(|(_, l)| l.todo.len() as u64).sum());
    let finished: Vec<Mutex<Option<Result<SweepReport, SweepError>>>> = live.iter().map(|_| Mutex::new(None)).collect();
    let end = |k: usize| {
        let (i, l) = &live[k];
        let report = l.write_outputs(threads, t0);
        if let Ok(r) = &report {
            done(*i, r);
        }
        *finished[k].lock().expect("not poisoned") = Some(report);
    };
    // A sweep with nothing to run (a resume whose runs are all there, or --limit 0) ends at once.
    for (k, (_, l)) in live.iter().enumerate() {
        if l.todo.is_empty() {
            end(k);
        }
    }
    let next = AtomicUsize::new(0);
    let busy_nanos = AtomicU64::new(0);
    // While the pool runs, a first signal stops the runs and lets each sweep keep what finished; before
    // and after it, there is nothing in flight to keep, and a signal ends the process at once.
    let in_flight = crate::base::interrupt::RunsInFlight::enter();
    pool.scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|_| {
                loop {
                    let n = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&(k, chunk, _)) = batches.get(n) else {
                        break;
                    };
                    let l = &live[k].1;
                    // The thread's CPU time in the batch (its wall time where the system does not say).
                    let (t, cpu) = (Instant::now(), crate::base::os::thread_cpu_nanos());
                    l.run_batch(chunk, progress);
                    let used = match (cpu, crate::base::os::thread_cpu_nanos()) {
                        (Some(a), Some(b)) => b.saturating_sub(a),
                        _ => t.elapsed().as_nanos() as u64,
                    };
                    busy_nanos.fetch_add(used, Ordering::Relaxed);
                    l.busy_nanos.fetch_add(used, Ordering::Relaxed);
                    let steps: u64 = live.iter().map(|(_, l)| l.steps.load(Ordering::Relaxed)).sum();
                    let secs = t0.elapsed().as_secs_f64().max(1e-9);
                    progress.rate(steps as f64 / secs);
                    if l.batches_left.fetch_sub(1, Ordering::AcqRel) == 1 {
                        end(k);
                    }
                }
            });
        }
    });
    drop(in_flight);
    progress.finish();
    for ((i, _), f) in live.iter().zip(finished) {
        let report = f.into_inner().expect("not poisoned").expect("every live sweep ends")?;
        reports[*i] = Some(report);
    }
    Ok(QueueReport {
        reports: reports.into_iter().map(|r| r.expect("every sweep reports")).collect(),
        threads,
        wall_seconds: t0.elapsed().as_secs_f64(),
        busy_seconds: busy_nanos.into_inner() as f64 / 1e9,
    })
}
