//! Growing a sweep: a config that adds seeds, or adds values anywhere in axes (a scalar becoming a list
//! that holds it counts, and so does a layout seed added inside a `generate` table), runs only the new runs on the old sweep's directory, and ends with files
//! byte-identical to a fresh sweep of the new config.
//!
//! A run's random stream depends only on its settings and its seed index, never on its run id, so the
//! old runs are the new sweep's runs of the same grid point and seed; only their run ids (the point
//! times the seeds, plus the seed) and the sweep fingerprint on each journal line change. The journal is rewritten with those,
//! as one commit in the manner of a database's: the new journal is written beside the old as
//! [`GROWN_FILE`], then the new manifest replaces the old (the commit point), then the new journal
//! replaces the old. A kill before the commit leaves the old sweep whole (the grown file is deleted when
//! the directory is next opened); a kill after it leaves a grown file whose lines carry the manifest's
//! fingerprint, which the next opening moves into place.

use std::path::Path;

use super::dir::journal::GROWN_FILE;
use super::dir::journal::{self, Entry};
use super::dir::journal::{bad_journal, fits};
use super::dir::manifest::Manifest;
use super::error::SweepError;
use super::keys::is_runs_key;
use super::shard::Shard;
use super::spec::SweepSpec;
use crate::base::FileError;
use crate::base::fs::write_atomic;
use crate::run::RunId;

/// Whether the sweep of `new` grows the sweep of `old` (whose runs differ: see
/// [`Manifest::same_runs`]). The error says what else differs, naming the directory's value as the
/// directory's.
pub(crate) fn grows(old: &Manifest, new: &Manifest) -> Result<(), String> {
    let runs_key = |k: &str| is_runs_key(k);
    let items = |v: &toml::Value| match v {
        toml::Value::Array(a) => a.clone(),
        other => vec![other.clone()],
    };
    for (key, there) in old.config.iter().filter(|(k, _)| runs_key(k)) {
        let Some(here) = new.config.get(key) else {
            return Err(format!("`{key}` is set in the directory but not in this config"));
        };
        if here == there {
            continue;
        }
        let grown = match (key.as_str(), there, here) {
            ("seeds", toml::Value::Integer(a), toml::Value::Integer(b)) => b > a,
            // Values added anywhere in a list (the old ones kept): the old runs are the new grid's runs of
            // the same values, wherever those now stand.
            (_, _, toml::Value::Array(_)) => {
                let (a, b) = (items(there), items(here));
                b.len() > a.len() && a.iter().all(|v| b.contains(v))
            }
            _ => false,
        };
        if !grown {
            return Err(changed(key, there, here));
        }
    }
    if let Some(key) = new.config.keys().find(|k| runs_key(k) && !old.config.contains_key(*k)) {
        return Err(format!("`{key}` is set in this config but not in the directory"));
    }
    for (name, fingerprint) in &old.maps {
        if new.maps.get(name) != Some(fingerprint) {
            return Err(format!(
                "map {name:?} is not the map of the directory's runs (grid fingerprint {fingerprint} there)"
            ));
        }
    }
    if !old.resumable_as(super::Shard::ALL.to_string().as_str()) || new.shard != super::Shard::ALL.to_string() {
        return Err(format!(
            "only a whole sweep grows (the directory is shard {}, this is shard {}): merge the shards, then \
             grow the merged directory",
            old.shard, new.shard
        ));
    }
    Ok(())
}

/// Says how the value of `key` changed in a few words: both values when they are short, else the first
/// place where the lists differ (a 1,000-value axis with a value inserted was once refused in a
/// 2,000-character line).
fn changed(key: &str, there: &toml::Value, here: &toml::Value) -> String {
    const WHY: &str = "(a sweep grows only by more seeds or by values added to a list, the old ones kept)";
    let (t, h) = (there.to_string(), here.to_string());
    if t.len() + h.len() <= 120 {
        return format!("`{key}` is {t} in the directory but {h} in this config {WHY}");
    }
    let items = |v: &toml::Value| match v {
        toml::Value::Array(a) => a.clone(),
        other => vec![other.clone()],
    };
    let (a, b) = (items(there), items(here));
    let detail = match a.iter().position(|x| !b.contains(x)) {
        Some(i) => format!("`{key}`[{i}] = {} of the directory is not in this config's list", a[i]),
        None => format!(
            "`{key}` has {} values in this config, no more than the directory's",
            b.len()
        ),
    };
    format!("{detail} ({} values there, {} here) {WHY}", a.len(), b.len())
}

/// Writes the old sweep's journal, renumbered for the new grid and marked with `new_id`, to
/// [`GROWN_FILE`]. Returns how many runs it keeps. A bad line of the old journal refuses the growth.
pub(crate) fn write_grown_journal(
    dir: &Path,
    old: &Manifest,
    new: &SweepSpec,
    new_id: &str,
) -> Result<u64, SweepError> {
    let old_spec = old.spec(dir)?;
    let old_points: Vec<_> = old_spec.points().collect();
    let old_id = old.fingerprint();
    let path = dir.join(journal::FILE);
    // Only a whole sweep (or a merge) grows: every run is the directory's.
    let found = journal::read(&path, |e| fits(&old_spec, &old_points, &old_id, Shard::ALL, e))?;
    if let Some(first) = found.bad.first() {
        return Err(bad_journal(&path, &found.bad, first, "in the journal of the sweep being grown").into());
    }
    let mut entries: Vec<Entry> = found
        .entries
        .into_iter()
        .map(|mut e| {
            e.run_id = renumber(&old_spec, new, e.run_id);
            e.sweep = new_id.to_string();
            e
        })
        .collect();
    entries.sort_by_key(|e| e.run_id);
    entries.dedup_by_key(|e| e.run_id);
    let grown: String = entries.iter().map(Entry::line).collect();
    let grown_path = dir.join(GROWN_FILE);
    write_atomic(&grown_path, grown.as_bytes()).map_err(FileError::write(&grown_path))?;
    Ok(entries.len() as u64)
}

/// Finishes or undoes a growth that a kill interrupted: a grown journal whose lines are of the
/// directory's manifest replaces the journal; any other is deleted.
pub(crate) fn recover(dir: &Path, manifest: Option<&Manifest>) -> Result<(), FileError> {
    let grown_path = dir.join(GROWN_FILE);
    if !grown_path.exists() {
        return Ok(());
    }
    if is_committed(dir, manifest) {
        commit(dir)
    } else {
        std::fs::remove_file(&grown_path).map_err(FileError::write(&grown_path))
    }
}

/// The journal that holds a directory's runs without changing the directory (for a reader such as
/// `merge`): the grown journal of a growth that committed but was not finished (its lines carry the
/// manifest's fingerprint), else the journal.
pub(crate) fn committed_journal(dir: &Path, manifest: &Manifest) -> std::path::PathBuf {
    if is_committed(dir, Some(manifest)) {
        dir.join(GROWN_FILE)
    } else {
        dir.join(journal::FILE)
    }
}

/// Whether `dir` holds a grown journal whose first line is of `manifest`'s sweep: a growth past its
/// commit point.
fn is_committed(dir: &Path, manifest: Option<&Manifest>) -> bool {
    let Ok(bytes) = std::fs::read(dir.join(GROWN_FILE)) else {
        return false;
    };
    let first = bytes
        .split(|&b| b == b'\n')
        .next()
        .and_then(|l| Entry::parse_line(l).ok());
    matches!((first, manifest), (Some(e), Some(m)) if e.sweep == m.fingerprint())
}

/// Moves the grown journal into place, once the new manifest is written.
pub(crate) fn commit(dir: &Path) -> Result<(), FileError> {
    let grown_path = dir.join(GROWN_FILE);
    std::fs::rename(&grown_path, dir.join(journal::FILE)).map_err(FileError::write(&grown_path))
}

/// The run id in `new` of run `run_id` of `old`: the same map, the same value of each parameter and
/// the same seed index, found by value (a value added before it moves it).
fn renumber(old: &SweepSpec, new: &SweepSpec, run_id: RunId) -> RunId {
    let (map, picks) = old.picks(old.point_of(run_id));
    let new_map = new
        .maps
        .iter()
        .position(|m| *m == old.maps[map])
        .expect("grows() checked that every old map is a new map");
    let point = new.values.iter().zip(&old.values).zip(&picks).fold(
        new_map as u64,
        |index, (((vals, _), (old_vals, _)), &k)| {
            let at = vals
                .iter()
                .position(|v| *v == old_vals[k])
                .expect("grows() checked that every old value is a new value");
            index * vals.len() as u64 + at as u64
        },
    );
    new.run_id(point as usize, old.seed_of(run_id))
}
