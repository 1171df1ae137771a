//! Sweeps: thousands of seeded, independent agents over a hyperparameter grid, in parallel.
//!
//! Every (grid point, seed) is one run, numbered `run_id = point * seeds + seed`, and one rayon task:
//! a task builds its agent, runs it to the end and drops it, so memory holds one Q table per thread,
//! not one per run. A finished run is appended to the journal ([`journal`]) and its rows to `runs.csv`
//! at once, under one lock, each as whole lines. The journal is the record of truth: a resume reads it
//! and skips what is there (a kill loses only the runs in flight), `merge` joins the journals of
//! shards, and at the end every output file is made from it in run order and written atomically, so
//! the files are byte-identical whatever the thread count, the shard split or the interruptions.

pub mod config;
pub mod export;
pub mod journal;
pub mod manifest;
pub mod stats;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use crate::env::Env;
use crate::error::{ConfigError, Error};
use crate::maze::Maze;
use crate::run::RunSeed;
use crate::sys::write_atomic;
use config::{GridPoint, SweepSpec};
use journal::{Entry, Status};
use manifest::Manifest;

/// The output files of a sweep directory, besides the journal and the manifest.
pub const RUNS_FILE: &str = "runs.csv";
pub const SUMMARY_FILE: &str = "summary.csv";
pub const EPISODES_FILE: &str = "episodes.csv";
pub const STATUS_FILE: &str = "status.csv";

/// Which share of the runs this invocation owns: the runs with `run_id % n == k`.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Shard {
    pub k: u64,
    pub n: u64,
}

impl Shard {
    pub const ALL: Shard = Shard { k: 0, n: 1 };

    /// Parses `K/N`, as a Slurm array task id K of an array of N tasks.
    pub fn parse(s: &str) -> Result<Shard, ConfigError> {
        let bad = |m: String| ConfigError::new("--shard", m);
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| bad(format!("expected K/N such as 0/4, got {s:?}")))?;
        let k: u64 = k
            .trim()
            .parse()
            .map_err(|_| bad(format!("K in K/N must be a whole number, got {k:?}")))?;
        let n: u64 = n
            .trim()
            .parse()
            .map_err(|_| bad(format!("N in K/N must be a whole number, got {n:?}")))?;
        if n == 0 {
            return Err(bad("N in K/N must be at least 1".into()));
        }
        if k >= n {
            return Err(bad(format!(
                "K must be below N (K runs from 0 to {}), got {k}/{n}",
                n - 1
            )));
        }
        Ok(Shard { k, n })
    }

    pub fn owns(&self, run_id: u64) -> bool {
        run_id % self.n == self.k
    }

    pub fn name(&self) -> String {
        format!("{}/{}", self.k, self.n)
    }
}

/// How to run a sweep.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    pub out: PathBuf,
    /// Worker threads; `None` for rayon's default (`RAYON_NUM_THREADS`, else every core).
    pub threads: Option<usize>,
    pub shard: Shard,
    /// Show no progress bar.
    pub quiet: bool,
    /// Stop at the first failed run.
    pub fail_fast: bool,
    /// Run at most this many of the remaining runs, then stop as if interrupted (resumable).
    pub limit: Option<u64>,
    /// The command line, for the manifest.
    pub command: String,
}

/// What a sweep invocation did.
#[derive(Clone, Debug)]
pub struct SweepReport {
    pub runs_in_shard: u64,
    /// Runs found finished in the journal when this invocation started.
    pub done_before: u64,
    /// Runs this invocation ran.
    pub ran: u64,
    /// Failed runs in the whole journal.
    pub failed: u64,
    /// The first failure, if any.
    pub first_failure: Option<String>,
    pub complete: bool,
    /// Ctrl-C stopped this invocation; what finished is kept, and running it again resumes.
    pub interrupted: bool,
    pub threads: usize,
    /// Real steps this invocation took.
    pub steps: u64,
    pub wall_seconds: f64,
    pub peak_rss_bytes: Option<u64>,
}

/// Loads the maps of a sweep and checks every grid point against its map, and that `agents` Q tables of
/// each map fit in memory, before any is allocated.
fn load_maps(spec: &SweepSpec, points: &[GridPoint], agents: u64) -> Result<Vec<Env>, Error> {
    let available = crate::sys::available_memory_bytes();
    let mut envs = Vec::with_capacity(spec.map_paths.len());
    for path in &spec.map_paths {
        let maze = Maze::load(path)?;
        crate::run::check_memory(&maze, path, agents, available)?;
        envs.push(Env::new(maze));
    }
    for point in points {
        point.config.validate_for(envs[point.map].maze())?;
    }
    Ok(envs)
}

fn fingerprints(spec: &SweepSpec, envs: &[Env]) -> BTreeMap<String, String> {
    spec.maps
        .iter()
        .zip(envs)
        .map(|(m, e)| (m.clone(), format!("{:016x}", e.maze().fingerprint())))
        .collect()
}

/// Whether a journal entry fits the sweep: its run exists and, if it finished, it has every window.
fn fits(spec: &SweepSpec, points: &[GridPoint], e: &Entry) -> bool {
    e.run_id < spec.n_runs()
        && match e.status {
            Status::Ok => e.episodes.len() == points[(e.run_id / spec.seeds) as usize].config.n_windows(),
            Status::Failed => true,
        }
}

fn path_error(path: &Path, what: &str, e: std::io::Error) -> Error {
    Error::Path {
        path: path.to_path_buf(),
        message: format!("{what}: {e}"),
    }
}

fn write_error(path: PathBuf) -> impl FnOnce(std::io::Error) -> Error {
    move |source| Error::Write { path, source }
}

/// Runs (or resumes) a sweep into `opts.out`.
pub fn sweep(spec: &SweepSpec, opts: &SweepOptions) -> Result<SweepReport, Error> {
    let t0 = Instant::now();
    let points: Vec<GridPoint> = spec.points().collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.unwrap_or(0))
        .build()
        .map_err(|e| Error::Config(ConfigError::new("--threads", e.to_string())))?;
    let threads = pool.current_num_threads();
    // At most a batch of runs per thread holds a Q table at once.
    let in_flight = ((threads * crate::run::BATCH) as u64).min(spec.n_runs());
    let envs = load_maps(spec, &points, in_flight)?;
    let dir = &opts.out;
    std::fs::create_dir_all(dir).map_err(|e| path_error(dir, "cannot create the output directory", e))?;

    let mut manifest = Manifest {
        rgoal_version: env!("CARGO_PKG_VERSION").to_string(),
        git_commit: manifest::git_commit(),
        command: opts.command.clone(),
        started: manifest::now(),
        finished: None,
        complete: false,
        shard: opts.shard.name(),
        runs_total: spec.n_runs(),
        runs_in_shard: (0..spec.n_runs()).filter(|&r| opts.shard.owns(r)).count() as u64,
        runs_done: 0,
        runs_failed: 0,
        base_seed: spec.base_seed,
        maps: fingerprints(spec, &envs),
        config: spec.resolved(),
    };
    if let Some(old) = Manifest::read(dir)? {
        let refuse = |m: String| {
            Error::Config(ConfigError::new(
                dir.join(manifest::FILE).display().to_string(),
                format!("{m}; this directory holds another sweep: use another --out, or delete it to start over"),
            ))
        };
        old.same_runs(&manifest)
            .map_err(|m| refuse(format!("the config differs: {m}")))?;
        if old.shard != manifest.shard {
            return Err(refuse(format!(
                "it is shard {} and this is shard {}",
                old.shard, manifest.shard
            )));
        }
        manifest.started = old.started;
    }
    let manifest_path = dir.join(manifest::FILE);
    write_atomic(&manifest_path, manifest.to_toml().as_bytes())
        .map_err(|e| path_error(&manifest_path, "cannot write to the output directory", e))?;

    // What is already done; a torn last line is dropped and the journal cut back to whole lines.
    let journal_path = dir.join(journal::FILE);
    let found = journal::read(&journal_path, |e| fits(spec, &points, e))
        .map_err(|e| path_error(&journal_path, "cannot read the journal", e))?;
    let mut done = vec![false; spec.n_runs() as usize];
    for e in &found.entries {
        done[e.run_id as usize] = true;
    }
    let done_before = done.iter().filter(|&&d| d).count() as u64;
    let appender = journal::Appender::open(&journal_path, found.valid_len)
        .map_err(|e| path_error(&journal_path, "cannot write the journal", e))?;
    // runs.csv is rebuilt from the journal, so that it matches it whatever state a kill left it in.
    let runs_path = dir.join(RUNS_FILE);
    let mut sorted = found.entries;
    sorted.sort_by_key(|e| e.run_id);
    write_atomic(&runs_path, &export::runs_csv(spec, &points, &sorted)).map_err(write_error(runs_path.clone()))?;
    drop(sorted);
    let runs_len = std::fs::metadata(&runs_path)
        .map_err(|e| path_error(&runs_path, "cannot read", e))?
        .len();
    let runs_csv = crate::sys::RecordAppender::open(&runs_path, runs_len)
        .map_err(|e| path_error(&runs_path, "cannot write", e))?;

    let mut todo: Vec<u64> = (0..spec.n_runs())
        .filter(|&r| opts.shard.owns(r) && !done[r as usize])
        .collect();
    if let Some(limit) = opts.limit {
        todo.truncate(limit as usize);
    }

    let bar = progress_bar(todo.len() as u64, opts.quiet);
    let sink = Mutex::new((appender, runs_csv));
    let stop = AtomicBool::new(false);
    let write_failure: Mutex<Option<Error>> = Mutex::new(None);
    let steps = AtomicU64::new(0);
    let ran = AtomicU64::new(0);
    let t_runs = Instant::now();
    // What happens to a run once it is over: its journal line and its rows, at once, as whole lines.
    let finish = |run_id: u64, outcome: Result<crate::record::RunRecord, String>| {
        let point = &points[(run_id / spec.seeds) as usize];
        let entry = match outcome {
            Ok(record) => {
                steps.fetch_add(record.result.counters.steps, Ordering::Relaxed);
                Entry::ok(run_id, &record)
            }
            Err(e) => Entry::failed(run_id, e),
        };
        if entry.status == Status::Failed && opts.fail_fast {
            stop.store(true, Ordering::Relaxed);
        }
        let rows = export::runs_rows(spec, point, &entry);
        let mut guard = sink.lock().expect("no writer panics while holding the lock");
        let (journal, csv) = &mut *guard;
        let written = journal
            .append(&entry)
            .map_err(write_error(journal_path.clone()))
            .and_then(|()| csv.append(&rows).map_err(write_error(runs_path.clone())));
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
    pool.install(|| {
        // A task runs BATCH runs interleaved (see `run::BATCH`): a table each, freed when the run is over.
        todo.par_chunks(crate::run::BATCH).for_each(|chunk| {
            if stop.load(Ordering::Relaxed) || crate::interrupt::requested() {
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
                crate::record::run_records(jobs, |i, r| {
                    reported[i] = true;
                    // A run cut short by Ctrl-C leaves no trace: a resume runs it again.
                    if !matches!(r, Err(crate::run::RunError::Interrupted { .. })) {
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
    });
    bar.finish_and_clear();
    if let Some(e) = write_failure.into_inner().expect("not poisoned") {
        return Err(e);
    }
    let (journal, _) = sink.into_inner().expect("not poisoned");
    journal.sync().map_err(write_error(journal_path.clone()))?;

    // Every output file from the journal, in run order.
    let all = journal::read(&journal_path, |e| fits(spec, &points, e)).map_err(write_error(journal_path.clone()))?;
    let mut entries = all.entries;
    entries.sort_by_key(|e| e.run_id);
    entries.dedup_by_key(|e| e.run_id);
    let failed: Vec<&Entry> = entries.iter().filter(|e| e.status == Status::Failed).collect();
    let first_failure = failed
        .first()
        .map(|e| format!("run {}: {}", e.run_id, e.error.clone().unwrap_or_default()));
    let runs_failed = failed.len() as u64;
    manifest.runs_done = entries.len() as u64;
    manifest.runs_failed = runs_failed;
    manifest.complete = manifest.runs_done == manifest.runs_in_shard;
    manifest.finished = Some(manifest::now());
    write_outputs(dir, spec, &points, &entries, &manifest)?;

    Ok(SweepReport {
        runs_in_shard: manifest.runs_in_shard,
        done_before,
        ran: ran.into_inner(),
        failed: runs_failed,
        first_failure,
        complete: manifest.complete,
        interrupted: crate::interrupt::requested(),
        threads,
        steps: steps.into_inner(),
        wall_seconds: t0.elapsed().as_secs_f64(),
        peak_rss_bytes: crate::sys::peak_rss_bytes(),
    })
}

/// Writes every output file of a sweep directory from its journal entries, each atomically.
fn write_outputs(
    dir: &Path,
    spec: &SweepSpec,
    points: &[GridPoint],
    entries: &[Entry],
    manifest: &Manifest,
) -> Result<(), Error> {
    let journal: String = entries.iter().map(Entry::line).collect();
    let files: [(&str, Vec<u8>); 6] = [
        (journal::FILE, journal.into_bytes()),
        (RUNS_FILE, export::runs_csv(spec, points, entries)),
        (STATUS_FILE, export::status_csv(spec, points, entries)),
        (SUMMARY_FILE, export::summary_csv(spec, points, entries)),
        (EPISODES_FILE, export::episodes_csv(spec, points, entries)),
        (manifest::FILE, manifest.to_toml().into_bytes()),
    ];
    for (name, bytes) in files {
        let path = dir.join(name);
        write_atomic(&path, &bytes).map_err(write_error(path))?;
    }
    Ok(())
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

/// What `merge` did.
#[derive(Clone, Debug)]
pub struct MergeReport {
    pub runs_total: u64,
    pub runs_done: u64,
    pub runs_failed: u64,
    /// Up to 20 run ids that no directory had.
    pub missing: Vec<u64>,
}

/// Joins the sweep directories `dirs` (shards of one sweep) into `out`, with files byte-identical to a
/// single-machine sweep of the same config when every run is there.
pub fn merge(dirs: &[PathBuf], out: &Path, command: &str) -> Result<MergeReport, Error> {
    let mut manifests = Vec::new();
    for d in dirs {
        match Manifest::read(d)? {
            Some(m) => manifests.push(m),
            None => {
                return Err(Error::Path {
                    path: d.clone(),
                    message: format!("no {} here: not a sweep directory", manifest::FILE),
                });
            }
        }
    }
    let first = manifests
        .first()
        .ok_or_else(|| Error::Config(ConfigError::new("merge", "give at least one directory")))?;
    for (m, d) in manifests.iter().zip(dirs).skip(1) {
        first.same_runs(m).map_err(|why| {
            Error::Config(ConfigError::new(
                d.display().to_string(),
                format!("is a shard of another sweep than {}: {why}", dirs[0].display()),
            ))
        })?;
    }
    let toml_text = toml::to_string(&first.config).expect("a table serialises");
    let spec = SweepSpec::parse(&toml_text, Path::new(".")).map_err(|e| {
        ConfigError::new(
            format!("{}: {}", dirs[0].join(manifest::FILE).display(), e.key),
            e.message,
        )
    })?;
    let points: Vec<GridPoint> = spec.points().collect();

    let mut by_id: BTreeMap<u64, Entry> = BTreeMap::new();
    for d in dirs {
        let path = d.join(journal::FILE);
        let found =
            journal::read(&path, |e| fits(&spec, &points, e)).map_err(|e| path_error(&path, "cannot read", e))?;
        for e in found.entries {
            if let Some(old) = by_id.get(&e.run_id)
                && *old != e
            {
                return Err(Error::Config(ConfigError::new(
                    path.display().to_string(),
                    format!("run {} differs from the same run in another directory", e.run_id),
                )));
            }
            by_id.insert(e.run_id, e);
        }
    }
    let entries: Vec<Entry> = by_id.into_values().collect();
    std::fs::create_dir_all(out).map_err(|e| path_error(out, "cannot create the output directory", e))?;
    let runs_failed = entries.iter().filter(|e| e.status == Status::Failed).count() as u64;
    let mut have = vec![false; spec.n_runs() as usize];
    for e in &entries {
        have[e.run_id as usize] = true;
    }
    let missing: Vec<u64> = (0..spec.n_runs()).filter(|&r| !have[r as usize]).take(20).collect();
    let manifest = Manifest {
        command: command.to_string(),
        started: manifests.iter().map(|m| m.started.clone()).min().unwrap_or_default(),
        finished: Some(manifest::now()),
        complete: entries.len() as u64 == spec.n_runs(),
        shard: "merged".into(),
        runs_in_shard: spec.n_runs(),
        runs_done: entries.len() as u64,
        runs_failed,
        ..first.clone()
    };
    write_outputs(out, &spec, &points, &entries, &manifest)?;
    Ok(MergeReport {
        runs_total: spec.n_runs(),
        runs_done: entries.len() as u64,
        runs_failed,
        missing,
    })
}
