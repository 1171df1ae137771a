//! Opening a sweep, all of it in one place: load and check its maps, create its directory and take its
//! lock, check that the sweep it holds is this one (or one this one grows, see [`super::grow`]), and
//! resume from its journal (repairing it if asked), so that what [`open_sweep`] returns is either a
//! sweep already complete or a [`Live`] one with its files open and its runs to do.

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64};
use std::time::Instant;

use super::dir::journal::{self, bad_journal, fits};
use super::dir::manifest::{self, Manifest};
use super::dir::verify::{Stale, stale_files};
use super::error::SweepError;
use super::grow::{grows, write_grown_journal};
use super::keys::OUTPUT_KEYS;
use super::live::{Live, Sinks};
use super::spec::{GridPoint, SweepSpec};
use super::{SweepOptions, SweepReport};
use crate::base::fs::{DirLock, remove_stale_temps, write_atomic};
use crate::base::{ConfigError, FileError};
use crate::export::sweep::MADE_FILES;
use crate::run::{BATCH, RunId, check_memory};
use crate::world::Env;

/// A sweep once its directory is open: complete already, or with runs to do.
pub(crate) enum Stage<'a> {
    Complete(SweepReport),
    Live(Box<Live<'a>>),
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
    let Opened {
        lock,
        manifest,
        was_complete,
        remake,
        grown,
        keep,
    } = open_dir(dir, spec, opts, &envs)?;
    let sweep_id = manifest.fingerprint();
    // The journal is indexed once, here: what it holds decides whether there is work, where the runs
    // resume, and (kept by the live sweep, with the lines it appends) what the files are made from.
    let journal_path = dir.join(journal::FILE);
    let index = journal::index(&journal_path, |e| fits(spec, &points, &sweep_id, opts.shard, e))?;
    // A directory whose runs are all there is left as it is: nothing to run, nothing to rewrite (its
    // manifest keeps the command and commit that made its runs). Unless the config summarises or draws
    // them otherwise, or a file is not the one the journal made: then the files are made again from the
    // journal, with no run.
    let complete = match was_complete {
        true => already_complete(spec, opts, &index),
        false => None,
    };
    if let (Some(done), None) = (complete, &remake) {
        return Ok(Stage::Complete(SweepReport {
            runs_in_shard: manifest.runs_in_shard,
            done_before: done,
            ran: 0,
            failed: 0,
            first_failure: None,
            repaired: Vec::new(),
            remade: None,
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
    // A restore leaves the directory's manifest in place until its files are made: it still says
    // truly what the directory holds, whatever stops the restore.
    let manifest_path = dir.join(manifest::FILE);
    let encoded = manifest.encode()?;
    if keep.is_none() {
        write_atomic(&manifest_path, encoded.as_bytes())
            .map_err(|e| unusable(&manifest_path, "cannot write to the output directory", e))?;
    }
    let Resumed {
        sinks,
        done_before,
        todo,
        repaired,
    } = resume(&journal_path, spec, opts, index)?;
    Ok(Stage::Live(Box::new(Live {
        spec,
        opts,
        points,
        envs,
        _lock: lock,
        manifest,
        sweep_id,
        journal_path,
        sinks: Mutex::new(sinks),
        done_before,
        todo,
        repaired,
        grown,
        remake: complete.and(remake),
        keep,
        stop: AtomicBool::new(false),
        write_failure: Mutex::new(None),
        steps: AtomicU64::new(0),
        busy_nanos: AtomicU64::new(0),
        started: manifest::now(),
        ran: AtomicU64::new(0),
        batches_left: AtomicU64::new(0),
    })))
}

/// Loads the maps of a sweep and checks every grid point against its map, and that `agents` Q tables of
/// each map fit in memory, before any is allocated.
fn load_maps(spec: &SweepSpec, points: &[GridPoint], agents: u64) -> Result<Vec<Env>, SweepError> {
    let available = crate::base::os::available_memory_bytes();
    let mut envs = Vec::with_capacity(spec.map_sources.len());
    // Every method of the grid: a baseline's agent may need more than RGoal's.
    let mut methods: Vec<crate::agent::Method> = points.iter().map(|p| p.config.method).collect();
    methods.sort_by_key(|m| m.name());
    methods.dedup();
    for (source, name) in spec.map_sources.iter().zip(&spec.maps) {
        let maze = source.load()?;
        for &method in &methods {
            check_memory(&maze, Path::new(name), agents, available, method)?;
        }
        envs.push(Env::new(maze));
    }
    for point in points {
        point.config.validate_for(envs[point.map].maze())?;
    }
    Ok(envs)
}

/// Where a sweep resumes: its open files, the runs done before, the runs to do, and the bad journal
/// lines that `--repair` dropped.
struct Resumed {
    sinks: Sinks,
    done_before: u64,
    todo: Vec<RunId>,
    repaired: Vec<(usize, String)>,
}

/// Where a sweep resumes from what its journal holds (`index`; a torn last line is cut off): the runs of
/// this shard still to run, and the journal open for appending. A bad line (damaged, from another
/// sweep, a run that does not fit) refuses the resume unless `opts.repair`, which rewrites the journal
/// with its good lines and returns the bad ones. Nothing else is written: the files made from the
/// journal are made once, when the sweep ends or stops.
fn resume(
    journal_path: &Path,
    spec: &SweepSpec,
    opts: &SweepOptions,
    mut index: journal::Index,
) -> Result<Resumed, SweepError> {
    if let Some(first) = index.bad.first() {
        if !opts.repair {
            return Err(bad_journal(journal_path, &index.bad, first, "in the journal").into());
        }
        index.spans = journal::keep_only(journal_path, &index.spans)?;
        index.valid_len = index.spans.iter().map(|s| s.end()).max().unwrap_or(0);
    }
    let done = index.done_runs(spec.n_runs());
    let done_before = done.iter().filter(|&&d| d).count() as u64;
    let journal = journal::Appender::open(journal_path, index.valid_len)
        .map_err(|e| unusable(journal_path, "cannot write the journal", e))?;
    let mut todo: Vec<RunId> = spec
        .run_ids()
        .filter(|&r| opts.shard.owns(r) && !done[r.index()])
        .collect();
    if let Some(limit) = opts.limit {
        todo.truncate(limit as usize);
    }
    let sinks = Sinks {
        journal,
        spans: index.spans,
    };
    let repaired = index.bad.into_iter().map(|b| (b.line, b.why)).collect();
    Ok(Resumed {
        sinks,
        done_before,
        todo,
        repaired,
    })
}

/// The manifest of this invocation of `spec`, before the directory's own is read: not complete, no
/// file made yet, its maps' fingerprints and best possible scores.
fn new_manifest(spec: &SweepSpec, opts: &SweepOptions, envs: &[Env]) -> Manifest {
    Manifest {
        rgoal_version: env!("CARGO_PKG_VERSION").to_string(),
        git_commit: manifest::git_commit(),
        command: opts.command.clone(),
        started: manifest::now(),
        finished: None,
        complete: false,
        shard: opts.shard.to_string(),
        runs_total: spec.n_runs(),
        runs_in_shard: spec.run_ids().filter(|&r| opts.shard.owns(r)).count() as u64,
        runs_done: 0,
        runs_failed: 0,
        base_seed: spec.base_seed,
        files_made: Some(false),
        files_format: None,
        maps: spec
            .maps
            .iter()
            .zip(envs)
            .map(|(m, e)| (m.clone(), format!("{:016x}", e.maze().fingerprint())))
            .collect(),
        best_possible: spec
            .maps
            .iter()
            .zip(envs)
            .map(|(m, e)| (m.clone(), crate::world::routes::best_episodes_per_step(e)))
            .collect(),
        files: Default::default(),
        invocations: Vec::new(),
        config: spec.resolved(),
    }
}

/// Creates the directory and takes its lock, and checks that the sweep it holds is this one, or one
/// this config grows (which it then grows: see [`super::grow`]).
pub(crate) fn open_dir(dir: &Path, spec: &SweepSpec, opts: &SweepOptions, envs: &[Env]) -> Result<Opened, SweepError> {
    create_out_dir(dir)?;
    let lock = DirLock::acquire(dir)?;
    let mut manifest = new_manifest(spec, opts, envs);
    let refuse = |m: String| {
        ConfigError::new(
            dir.join(manifest::FILE).display().to_string(),
            format!("{m}; this directory holds another sweep: use another --out, or delete it to start over"),
        )
    };
    // Whatever a killed rgoal left half-written here is its own, and nobody else's: the lock is held.
    remove_stale_temps(dir);
    let mut was_complete = false;
    let mut remake = None;
    let mut grown = None;
    let mut keep = None;
    let on_disk = Manifest::read(dir)?;
    super::grow::recover(dir, on_disk.as_ref())?;
    match on_disk {
        Some(old) => {
            if old.same_runs(&manifest, "the directory", "this config").is_err() {
                // Not the same runs: a config that grows the sweep renumbers its runs into the new grid
                // and goes on; any other is refused.
                grows(&old, &manifest).map_err(|m| refuse(format!("the config differs: {m}")))?;
                manifest.started = old.started.clone();
                manifest.invocations = old.invocations.clone();
                let text = manifest.encode()?;
                grown = Some(write_grown_journal(dir, &old, spec, &manifest.fingerprint())?);
                let path = dir.join(manifest::FILE);
                write_atomic(&path, text.as_bytes()).map_err(FileError::write(&path))?;
                super::grow::commit(dir)?;
                return Ok(Opened {
                    lock,
                    manifest,
                    was_complete,
                    remake,
                    grown,
                    keep,
                });
            }
            if !old.resumable_as(&manifest.shard) {
                let (there, here) = (&old.shard, &manifest.shard);
                return Err(refuse(format!("it is shard {there} and this is shard {here}")).into());
            }
            // `[report]` makes no file of the directory's: a change to it remakes none.
            let outputs_changed = OUTPUT_KEYS
                .iter()
                .filter(|k| **k != "report")
                .any(|k| old.config.get(*k) != manifest.config.get(*k));
            if outputs_changed {
                remake = Some("the config summarises or draws them otherwise (interval, bootstrap or [plot])".into());
            } else if old.complete
                && let Stale::Yes { why, only_missing } = stale_files(dir, &old, spec.format.file())
            {
                remake = Some(why);
                keep = only_missing.then(|| old.clone());
            }
            manifest.started = old.started;
            manifest.invocations = old.invocations;
            was_complete = old.complete;
        }
        // Runs without the manifest that says which sweep they are of cannot be adopted.
        None if dir.join(journal::FILE).exists() => {
            return Err(FileError::unusable(
                &dir.join(journal::FILE),
                format!(
                    "a journal without its {}: which sweep its runs are of is unknown, so they cannot be \
                     resumed; use another --out, or delete the directory to start over",
                    manifest::FILE
                ),
            )
            .into());
        }
        // Files under the names a sweep writes, without a manifest, are not a sweep rgoal made (or
        // its manifest is gone): they may be anybody's, and a sweep would overwrite them.
        None => refuse_foreign_files(dir)?,
    }
    Ok(Opened {
        lock,
        manifest,
        was_complete,
        remake,
        grown,
        keep,
    })
}

/// Refuses a directory without a manifest that holds files under the names a sweep writes.
fn refuse_foreign_files(dir: &Path) -> Result<(), FileError> {
    match MADE_FILES.iter().find(|f| dir.join(f).exists()) {
        Some(name) => Err(FileError::unusable(
            &dir.join(name),
            format!(
                "this directory holds a {name} but no {}: it is not a sweep directory rgoal made, and a sweep \
                 would overwrite it; use another --out (a new or empty directory)",
                manifest::FILE
            ),
        )),
        None => Ok(()),
    }
}

/// A sweep directory opened by [`open_dir`].
pub(crate) struct Opened {
    /// The directory's lock, held for the whole sweep.
    pub lock: DirLock,
    /// The manifest of this invocation (written once it is known that there is work).
    pub manifest: Manifest,
    /// Whether the directory's manifest said the sweep was complete.
    pub was_complete: bool,
    /// Why the files must be made again even if no run is left, if they must: this config summarises or
    /// draws the runs otherwise than the directory's manifest says (`interval`, `bootstrap`, `[plot]`), or
    /// a file of a complete directory is not the one its journal made ([`stale_files`]).
    pub remake: Option<String>,
    /// When this config grew the directory's sweep: how many of its runs were kept.
    pub grown: Option<u64>,
    /// The directory's manifest, when the only files to remake are missing ones: it is kept as it is
    /// (no invocation added) if the remade files are the ones it lists, so that restoring files left
    /// out of a copy (`runs.csv` of a clone's `results/`) changes nothing else.
    pub keep: Option<Manifest>,
}

/// When the directory's manifest said complete: the number of runs done if the journal (`index`) holds
/// every run of this shard, each line good, and `--limit`/`--repair` ask for nothing else; else `None`.
fn already_complete(spec: &SweepSpec, opts: &SweepOptions, index: &journal::Index) -> Option<u64> {
    if !index.bad.is_empty() {
        return None;
    }
    let done = index.done_runs(spec.n_runs());
    let owned = spec.run_ids().filter(|&r| opts.shard.owns(r));
    let all = owned.clone().all(|r| done[r.index()]);
    all.then(|| owned.count() as u64)
}

/// Creates an output directory (and its parents), or refuses a path that is something else.
pub(crate) fn create_out_dir(dir: &Path) -> Result<(), FileError> {
    if let Ok(meta) = std::fs::metadata(dir)
        && !meta.is_dir()
    {
        return Err(FileError::unusable(
            dir,
            "this is a file, not a directory: give --out a directory (it is created if needed)",
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| unusable(dir, "cannot create the output directory", e))
}

pub(crate) fn unusable(path: &Path, what: &str, e: std::io::Error) -> FileError {
    FileError::unusable(path, format!("{what}: {e}"))
}
