//! [`merge`]: the directories of a sharded sweep joined into one, byte-identical to an unsharded sweep.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::error::SweepError;
use super::files::write_outputs;
use super::journal::{self, Entry, Status};
use super::journal::{bad_journal, fits};
use super::manifest::{self, MERGED, Manifest};
use super::open::create_out_dir;
use super::spec::{GridPoint, SweepSpec};
use crate::base::fs::{DirLock, LOCK_FILE};
use crate::base::{ConfigError, FileError};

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
#[derive(Clone, Debug)]
pub struct MergeReport {
    pub runs_total: u64,
    pub runs_done: u64,
    pub runs_failed: u64,
    /// How many runs no directory had, and up to 20 of their ids.
    pub missing: u64,
    pub missing_ids: Vec<u64>,
    /// Whether the merged directory was written (not when runs are missing, unless `allow_partial`).
    pub written: bool,
}

/// Joins the sweep directories `dirs` (shards of one sweep, or earlier partial merges of it) into
/// `opts.out`, with files byte-identical to a single-machine sweep of the same config when every run is
/// there. Every directory is read and checked before anything is written.
pub fn merge(dirs: &[PathBuf], opts: &MergeOptions) -> Result<MergeReport, SweepError> {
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
    let toml_text = toml::to_string(&first.config).expect("a table serialises");
    let spec = SweepSpec::parse(&toml_text, Path::new(".")).map_err(|e| {
        ConfigError::new(
            format!("{}: {}", dirs[0].join(manifest::FILE).display(), e.key),
            e.message,
        )
    })?;
    let points: Vec<GridPoint> = spec.points().collect();
    let sweep_id = first.fingerprint();

    let mut by_id: BTreeMap<u64, Entry> = BTreeMap::new();
    for d in dirs {
        let path = d.join(journal::FILE);
        let found = journal::read(&path, |e| fits(&spec, &points, &sweep_id, e))?;
        if let Some(bad) = found.bad.first() {
            let mut e = bad_journal(&path, &found.bad, bad, "in this shard");
            e.message = e.message.replace(
                "run the same command with --repair",
                "repair the shard first (rgoal sweep with its config, --out that directory and --repair)",
            );
            return Err(e.into());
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
    let entries: Vec<Entry> = by_id.into_values().collect();
    let runs_failed = entries.iter().filter(|e| e.status == Status::Failed).count() as u64;
    let mut have = vec![false; spec.n_runs() as usize];
    for e in &entries {
        have[e.run_id as usize] = true;
    }
    let missing_all: Vec<u64> = (0..spec.n_runs()).filter(|&r| !have[r as usize]).collect();
    let mut report = MergeReport {
        runs_total: spec.n_runs(),
        runs_done: entries.len() as u64,
        runs_failed,
        missing: missing_all.len() as u64,
        missing_ids: missing_all.iter().copied().take(20).collect(),
        written: false,
    };
    if report.missing > 0 && !opts.allow_partial {
        return Ok(report);
    }

    let out = &opts.out;
    create_out_dir(out)?;
    let _lock = DirLock::acquire(out)?;
    check_merge_target(out, first)?;
    let manifest = Manifest {
        command: opts.command.clone(),
        started: manifests.iter().map(|m| m.started.clone()).min().unwrap_or_default(),
        finished: Some(manifest::now()),
        complete: report.missing == 0,
        shard: MERGED.into(),
        runs_in_shard: spec.n_runs(),
        runs_done: entries.len() as u64,
        runs_failed,
        ..first.clone()
    };
    write_outputs(out, &spec, &points, &entries, &manifest)?;
    report.written = true;
    Ok(report)
}

/// Refuses a merge target that holds anything but an earlier merge of the same sweep, so that a merge
/// never overwrites another sweep's files, or a shard's.
fn check_merge_target(out: &Path, sweep: &Manifest) -> Result<(), SweepError> {
    let holds_files = std::fs::read_dir(out)
        .map_err(|e| FileError::unusable(out, format!("cannot read the directory: {e}")))?
        .filter_map(Result::ok)
        .any(|e| e.file_name() != LOCK_FILE);
    if !holds_files {
        return Ok(());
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
    Ok(())
}
