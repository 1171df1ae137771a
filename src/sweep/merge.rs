//! [`merge`]: the directories of a sharded sweep joined into one, byte-identical to an unsharded sweep.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::dir::files::{Entries, write_outputs};
use super::dir::journal::{self, BadLine, Entry, Status, fits};
use super::dir::manifest::{self, Invocation, MERGED, Manifest};
use super::error::SweepError;
use super::grow::committed_journal;
use super::open::create_out_dir;
use super::shard::Shard;
use super::spec::{GridPoint, SweepSpec};
use crate::base::fs::{DirLock, LOCK_FILE, is_stale_temp, remove_stale_temps, write_atomic};
use crate::base::{ConfigError, FileError};
use crate::run::RunId;

/// How to merge.
#[derive(Clone, Debug)]
pub struct MergeOptions {
    /// The merged directory: new, empty, or an earlier merge of the same sweep (which this completes).
    pub out: PathBuf,
    /// Write the merge even if some runs are in no directory; without it nothing is written then.
    pub allow_partial: bool,
    /// The command line, for the manifest.
    pub command: String,
}

/// What `merge` did.
#[derive(Clone, Debug, serde::Serialize)]
pub struct MergeReport {
    /// The runs of the sweep.
    pub runs_total: u64,
    /// The runs the inputs hold.
    pub runs_done: u64,
    /// Of those, the ones that failed.
    pub runs_failed: u64,
    /// How many runs no directory had, and up to 20 of their ids.
    pub missing: u64,
    /// Up to 20 of the missing runs' ids.
    pub missing_ids: Vec<RunId>,
    /// Whether the merged directory was written (not when runs are missing, unless `allow_partial`).
    pub written: bool,
}

impl MergeReport {
    /// What the merged `entries` (one per run) hold of `spec`'s runs, before anything is written.
    fn of(spec: &SweepSpec, entries: &[Entry]) -> MergeReport {
        let have = journal::done_runs(spec.n_runs(), entries.iter().map(|e| e.run_id));
        let missing: Vec<RunId> = spec.run_ids().filter(|&r| !have[r.index()]).collect();
        MergeReport {
            runs_total: spec.n_runs(),
            runs_done: entries.len() as u64,
            runs_failed: entries.iter().filter(|e| e.status == Status::Failed).count() as u64,
            missing: missing.len() as u64,
            missing_ids: missing.iter().copied().take(20).collect(),
            written: false,
        }
    }
}

/// Joins the sweep directories `dirs` (shards of one sweep, or earlier partial merges of it) into
/// `opts.out`, with files byte-identical to a single-machine sweep of the same config when every run is
/// there. Every directory is read and checked before anything is written.
///
/// A merge never loses a finished run: when `opts.out` is an earlier merge of the same sweep, its runs
/// are an input too. And a merge that was stopped (a kill, a full disk) is finished by running it again:
/// its first write is a manifest that says "incomplete merge", so the directory is known for an earlier
/// merge of this sweep whatever else it holds.
pub fn merge(dirs: &[PathBuf], opts: &MergeOptions) -> Result<MergeReport, SweepError> {
    let (t0, started) = (std::time::Instant::now(), manifest::now());
    let manifests = input_manifests(dirs)?;
    let first = &manifests[0];
    let spec = first.spec(&dirs[0])?;
    let points: Vec<GridPoint> = spec.points().collect();
    let sweep_id = first.fingerprint();

    // The target is checked (and, if it exists, locked) before anything is read from it or written.
    let out = &opts.out;
    let mut lock = None;
    let mut inputs: Vec<(PathBuf, PathBuf, Shard)> = Vec::new();
    for (d, m) in dirs.iter().zip(&manifests) {
        inputs.push((d.clone(), committed_journal(d, m), m.shard_runs(d)?));
    }
    // The history of the merged directory: every input's, and an earlier merge's, each once.
    let mut history: Vec<Invocation> = manifests.iter().flat_map(|m| m.invocations.clone()).collect();
    if out.is_dir() {
        lock = Some(DirLock::acquire(out)?);
        if let MergeTarget::EarlierMerge = check_merge_target(out, first)? {
            inputs.push((out.clone(), out.join(journal::FILE), Shard::ALL));
            history.extend(Manifest::read(out)?.map(|m| m.invocations).unwrap_or_default());
        }
    } else {
        check_merge_target(out, first)?;
    }

    let entries = read_inputs(&inputs, out, &spec, &points, &sweep_id)?;
    let mut report = MergeReport::of(&spec, &entries);
    let runs_failed = report.runs_failed;
    if report.missing > 0 && !opts.allow_partial {
        return Ok(report);
    }

    let merge = Invocation::ended_now(&opts.command, MERGED, started, 0, 1, (t0.elapsed().as_secs_f64(), 0.0));
    let history = joined_history(history, merge);
    let manifest = Manifest {
        command: opts.command.clone(),
        invocations: history,
        started: manifests.iter().map(|m| m.started.clone()).min().unwrap_or_default(),
        finished: Some(manifest::now()),
        complete: report.missing == 0,
        shard: MERGED.into(),
        runs_in_shard: spec.n_runs(),
        runs_done: entries.len() as u64,
        runs_failed,
        files_made: Some(false),
        files_format: None,
        files: Default::default(),
        ..first.clone()
    };
    // The maps are loaded as the sweep loaded them (a generated one made again from its seed): one that
    // cannot be is an error before the first write, not a metrics.csv without its near pairs.
    let mazes = spec.mazes()?;
    // Checked before the first write: a manifest rgoal could not read back would strand the merge, and
    // a format this build cannot write would leave it half written.
    manifest.encode()?;
    spec.format.check_built()?;
    if lock.is_none() {
        create_out_dir(out)?;
        lock = Some(DirLock::acquire(out)?);
        // Another merge may have made the directory since it was checked: its runs were not read, so
        // writing now could drop them.
        if let MergeTarget::EarlierMerge = check_merge_target(out, first)? {
            return Err(FileError::unusable(
                out,
                "another merge wrote this directory while this one read its inputs; run the same command again",
            )
            .into());
        }
    }
    remove_stale_temps(out);
    // The first write says "an incomplete merge of this sweep", so that a merge stopped anywhere after
    // it is finished by the same command (the files it did write are rewritten from the inputs).
    let provisional = Manifest {
        finished: None,
        complete: false,
        ..manifest.clone()
    };
    let path = out.join(manifest::FILE);
    write_atomic(&path, provisional.encode()?.as_bytes()).map_err(FileError::write(&path))?;
    let mazes: Vec<&crate::world::Maze> = mazes.iter().collect();
    write_outputs(
        out,
        &spec,
        &points,
        &mazes,
        Entries::InMemory(&entries),
        &manifest,
        None,
    )?;
    drop(lock);
    report.written = true;
    Ok(report)
}

/// The manifests of the directories to merge, checked to be shards of one sweep (the first's): at least
/// one, each a sweep directory.
fn input_manifests(dirs: &[PathBuf]) -> Result<Vec<Manifest>, SweepError> {
    let mut manifests = Vec::new();
    for d in dirs {
        match Manifest::read(d)? {
            Some(m) => manifests.push(m),
            None => {
                let message = format!("no {} here: not a sweep directory", manifest::FILE);
                return Err(FileError::unusable(d, message).into());
            }
        }
    }
    let first = manifests
        .first()
        .ok_or_else(|| ConfigError::new("merge", "give at least one directory"))?;
    let first_name = dirs[0].display().to_string();
    for (m, d) in manifests.iter().zip(dirs).skip(1) {
        first
            .same_runs(m, &first_name, &d.display().to_string())
            .map_err(|why| {
                ConfigError::new(
                    d.display().to_string(),
                    format!("is a shard of another sweep than {first_name}: {why}"),
                )
            })?;
    }
    Ok(manifests)
}

/// The runs of every input journal (directory, journal path, the directory's shard), one entry per run in
/// run order; a bad line, or a run that differs between two inputs, refuses the merge.
fn read_inputs(
    inputs: &[(PathBuf, PathBuf, Shard)],
    out: &Path,
    spec: &super::spec::SweepSpec,
    points: &[GridPoint],
    sweep_id: &str,
) -> Result<Vec<Entry>, SweepError> {
    let mut by_id: BTreeMap<RunId, Entry> = BTreeMap::new();
    for (dir, path, shard) in inputs {
        let found = journal::read(path, |e| fits(spec, points, sweep_id, *shard, e))?;
        if let Some(bad) = found.bad.first() {
            return Err(bad_input_journal(dir == out, path, &found.bad, bad).into());
        }
        for e in found.entries {
            if let Some(old) = by_id.get(&e.run_id)
                && *old != e
            {
                return Err(ConfigError::new(
                    path.display().to_string(),
                    format!("run {} differs from the same run in another directory", e.run_id),
                )
                .into());
            }
            by_id.insert(e.run_id, e);
        }
    }
    Ok(by_id.into_values().collect())
}

/// What a merge target holds, once [`check_merge_target`] accepts it.
enum MergeTarget {
    /// Nothing yet (or nothing but rgoal's lock and the temporary files of a killed rgoal).
    Empty,
    /// An earlier merge of the same sweep, complete or not: its runs are an input of the merge.
    EarlierMerge,
}

/// The error of a journal with bad lines among a merge's inputs: repair the shard (or the earlier
/// merge) with `rgoal sweep --repair` first.
fn bad_input_journal(is_target: bool, path: &Path, bad: &[BadLine], first: &BadLine) -> ConfigError {
    let (when, fix) = if is_target {
        (
            "in the earlier merge in --out",
            "repair it first (rgoal sweep with its config, --out that directory and --repair), or merge into \
             another directory",
        )
    } else {
        (
            "in this shard",
            "repair the shard first (rgoal sweep with its config, --out that directory and --repair)",
        )
    };
    ConfigError::new(
        format!("{}:{}", path.display(), first.line),
        format!("{} ({} bad line(s) {when}); {fix}", first.why, bad.len()),
    )
}

/// Refuses a merge target that holds anything but an earlier merge of the same sweep, so that a merge
/// never overwrites another sweep's files, or a shard's.
fn check_merge_target(out: &Path, sweep: &Manifest) -> Result<MergeTarget, SweepError> {
    if !out.exists() {
        return Ok(MergeTarget::Empty);
    }
    let holds_files = std::fs::read_dir(out)
        .map_err(|e| FileError::unusable(out, format!("cannot read the directory: {e}")))?
        .filter_map(Result::ok)
        .any(|e| {
            let name = e.file_name();
            name != LOCK_FILE && !is_stale_temp(&name.to_string_lossy())
        });
    if !holds_files {
        return Ok(MergeTarget::Empty);
    }
    let refuse = |why: String| {
        FileError::unusable(
            out,
            format!(
                "{why}; a merge writes only into a new or empty directory, or into an earlier merge of the same sweep"
            ),
        )
    };
    let Some(there) = Manifest::read(out)? else {
        return Err(refuse("this directory holds files but no manifest".into()).into());
    };
    if there.shard != MERGED {
        return Err(refuse(format!(
            "this directory holds shard {} of a sweep, not a merge",
            there.shard
        ))
        .into());
    }
    there
        .same_runs(sweep, "this directory", "the shards")
        .map_err(|why| refuse(format!("this directory holds a merge of another sweep ({why})")))?;
    Ok(MergeTarget::EarlierMerge)
}

/// The history of a merged directory: its inputs' invocations (an earlier merge's among them) in the
/// order they started, each once though it is in two inputs, then this merge.
fn joined_history(mut history: Vec<Invocation>, merge: Invocation) -> Vec<Invocation> {
    history.sort_by(|a, b| (&a.started, &a.shard, &a.finished).cmp(&(&b.started, &b.shard, &b.finished)));
    history.dedup();
    history.push(merge);
    history
}
