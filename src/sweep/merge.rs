//! [`merge`]: the directories of a sharded sweep joined into one, byte-identical to an unsharded sweep.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::driver::{fits, unusable};
use super::error::SweepError;
use super::files::write_outputs;
use super::journal::{self, Entry, Status};
use super::manifest::{self, Manifest};
use super::spec::{GridPoint, SweepSpec};
use crate::base::{ConfigError, FileError};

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
pub fn merge(dirs: &[PathBuf], out: &Path, command: &str) -> Result<MergeReport, SweepError> {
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
    for (m, d) in manifests.iter().zip(dirs).skip(1) {
        first.same_runs(m).map_err(|why| {
            ConfigError::new(
                d.display().to_string(),
                format!("is a shard of another sweep than {}: {why}", dirs[0].display()),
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

    let mut by_id: BTreeMap<u64, Entry> = BTreeMap::new();
    for d in dirs {
        let path = d.join(journal::FILE);
        let found = journal::read(&path, |e| fits(&spec, &points, e)).map_err(|e| unusable(&path, "cannot read", e))?;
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
    std::fs::create_dir_all(out).map_err(|e| unusable(out, "cannot create the output directory", e))?;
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
