//! Opening a sweep directory: create it, take its lock, and check that the sweep it holds is this one
//! (or one this one grows, see [`super::grow`]).

use std::path::Path;

use super::SweepOptions;
use super::error::SweepError;
use super::grow::{grows, write_grown_journal};
use super::journal::{self, fits};
use super::manifest::{self, Manifest};
use super::spec::{GridPoint, OUTPUT_KEYS, SweepSpec};
use crate::base::fs::{DirLock, remove_stale_temps, write_atomic};
use crate::base::{ConfigError, FileError};
use crate::export::sweep::{EPISODES_FILE, METRICS_FILE, RUNS_FILE, RUNS_PARQUET_FILE, STATUS_FILE, SUMMARY_FILE};
use crate::world::Env;

/// Creates the directory and takes its lock, and checks that the sweep it holds is this one, or one
/// this config grows (which it then grows: see [`super::grow`]).
pub(crate) fn open_dir(dir: &Path, spec: &SweepSpec, opts: &SweepOptions, envs: &[Env]) -> Result<Opened, SweepError> {
    create_out_dir(dir)?;
    let lock = DirLock::acquire(dir)?;
    let mut manifest = Manifest {
        rgoal_version: env!("CARGO_PKG_VERSION").to_string(),
        git_commit: manifest::git_commit(),
        command: opts.command.clone(),
        started: manifest::now(),
        finished: None,
        complete: false,
        shard: opts.shard.to_string(),
        runs_total: spec.n_runs(),
        runs_in_shard: (0..spec.n_runs()).filter(|&r| opts.shard.owns(r)).count() as u64,
        runs_done: 0,
        runs_failed: 0,
        base_seed: spec.base_seed,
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
        invocations: Vec::new(),
        config: spec.resolved(),
    };
    let refuse = |m: String| {
        ConfigError::new(
            dir.join(manifest::FILE).display().to_string(),
            format!("{m}; this directory holds another sweep: use another --out, or delete it to start over"),
        )
    };
    // Whatever a killed rgoal left half-written here is its own, and nobody else's: the lock is held.
    remove_stale_temps(dir);
    let mut was_complete = false;
    let mut outputs_changed = false;
    let mut grown = None;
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
                    outputs_changed,
                    grown,
                });
            }
            if !old.resumable_as(&manifest.shard) {
                let (there, here) = (&old.shard, &manifest.shard);
                return Err(refuse(format!("it is shard {there} and this is shard {here}")).into());
            }
            outputs_changed = OUTPUT_KEYS
                .iter()
                .any(|k| old.config.get(*k) != manifest.config.get(*k));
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
        outputs_changed,
        grown,
    })
}

/// Refuses a directory without a manifest that holds files under the names a sweep writes.
fn refuse_foreign_files(dir: &Path) -> Result<(), FileError> {
    match OUTPUT_FILES.iter().find(|f| dir.join(f).exists()) {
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

/// The files a sweep writes beside its manifest and journal.
const OUTPUT_FILES: [&str; 6] = [
    RUNS_FILE,
    RUNS_PARQUET_FILE,
    SUMMARY_FILE,
    STATUS_FILE,
    METRICS_FILE,
    EPISODES_FILE,
];

/// A sweep directory opened by [`open_dir`].
pub(crate) struct Opened {
    /// The directory's lock, held for the whole sweep.
    pub lock: DirLock,
    /// The manifest of this invocation (written once it is known that there is work).
    pub manifest: Manifest,
    /// Whether the directory's manifest said the sweep was complete.
    pub was_complete: bool,
    /// Whether this config summarises or draws the runs otherwise than the directory's manifest says
    /// (`interval`, `bootstrap`, `[plot]`): the files must be made again even if no run is left.
    pub outputs_changed: bool,
    /// When this config grew the directory's sweep: how many of its runs were kept.
    pub grown: Option<u64>,
}

/// When the directory's manifest said complete: the number of runs done if the journal holds every run
/// of this shard, each line good, and `--limit`/`--repair` ask for nothing else; else `None`.
pub(crate) fn already_complete(
    dir: &Path,
    spec: &SweepSpec,
    points: &[GridPoint],
    opts: &SweepOptions,
    sweep_id: &str,
) -> Result<Option<u64>, SweepError> {
    let found = journal::read(&dir.join(journal::FILE), |e| {
        fits(spec, points, sweep_id, opts.shard, e)
    })?;
    if !found.bad.is_empty() {
        return Ok(None);
    }
    let done = journal::done_runs(spec.n_runs(), &found.entries);
    let owned = (0..spec.n_runs()).filter(|&r| opts.shard.owns(r));
    let all = owned.clone().all(|r| done[r as usize]);
    Ok(all.then(|| owned.count() as u64))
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
