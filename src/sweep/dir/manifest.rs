//! `manifest.toml`: what a sweep directory holds and how it was made. A resume or a merge compares the
//! resolved config, the maps' fingerprints and the shard with it, and refuses a mismatch.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::base::ConfigError;
use crate::base::fs::read_input_if_any;
use crate::base::hash::FileSum;
use crate::sweep::bounds::{MANIFEST_ROOM, MAX_MANIFEST_BYTES};
use crate::sweep::keys::{EVALUATION_KEYS, OUTPUT_KEYS, is_runs_key};
use crate::sweep::shard::Shard;
use crate::sweep::spec::SweepSpec;

/// The manifest's file name in a sweep directory.
pub const FILE: &str = "manifest.toml";

/// The largest manifest read back: 16 MiB. Writers check it before the first run ([`Manifest::encode`]).
pub(crate) const MAX_BYTES: u64 = MAX_MANIFEST_BYTES;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Manifest {
    pub rgoal_version: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub git_commit: Option<String>,
    /// The command line of the latest invocation.
    pub command: String,
    /// When the sweep first started (RFC 3339, UTC).
    pub started: String,
    /// When the latest invocation ended.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub finished: Option<String>,
    /// Whether every run of the shard has finished.
    pub complete: bool,
    /// `K/N`, or `merged` for the output of `rgoal merge`.
    pub shard: String,
    pub runs_total: u64,
    pub runs_in_shard: u64,
    pub runs_done: u64,
    pub runs_failed: u64,
    pub base_seed: u64,
    /// Whether the files made from the journal are whole and listed, with their checksums, in
    /// [`Manifest::files`]: `false` from an invocation's first change to them (its first write to the
    /// directory) until it has written them all, and absent (`None`) in a manifest of an rgoal older
    /// than the checksums, whose files can be checked only by making them again.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub files_made: Option<bool>,
    /// The format of the files made from the journal ([`super::files::FILES_FORMAT`] when this rgoal
    /// made them; absent before the formats were numbered): a complete sweep of an older format has its
    /// files made again, as this rgoal writes them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub files_format: Option<u32>,
    /// Each map as written in the config, and its grid's fingerprint.
    pub maps: BTreeMap<String, String>,
    /// Each map's best score possible in the main phase (optimal routes), for `metrics.csv`.
    #[serde(default)]
    pub best_possible: BTreeMap<String, f64>,
    /// Each file made from the journal (the journal itself, as it was rewritten in run order, included),
    /// with its length and checksum, as the invocation that made them wrote them: a reader refuses a file
    /// that is not this one, and `sweep` makes it again.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub files: BTreeMap<String, FileSum>,
    /// Every invocation that ran runs into this directory, made its files or merged it, oldest first
    /// (empty in a manifest written before rgoal kept them: its `command` is then the only record).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub invocations: Vec<Invocation>,
    /// The resolved config: every key, with the lists of the grid's axes.
    pub config: toml::Table,
}

/// One invocation of rgoal on a sweep directory: the command, the build that ran it, the machine, and
/// what it cost. Nothing here enters a result file: it is the directory's history, for its report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Invocation {
    pub command: String,
    pub rgoal_version: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub git_commit: Option<String>,
    /// Whether the build's sources differed from its commit (`None` when the build could not ask git).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub git_dirty: Option<bool>,
    /// The shard it ran (`K/N`), or `merged`.
    pub shard: String,
    /// When it started and ended (RFC 3339, UTC).
    pub started: String,
    pub finished: String,
    /// The runs it ran (0 for one that only made the files again, or merged).
    pub runs: u64,
    /// Its worker threads; the wall time from its start until this sweep's files were written (in a
    /// queue of sweeps, as `reproduce` runs, the sweeps' times overlap); and the CPU time its threads
    /// spent in this sweep's runs.
    pub threads: usize,
    pub wall_seconds: f64,
    pub cpu_seconds: f64,
    pub machine: Machine,
}

/// The machine an invocation ran on, as the system describes it (empty where it does not say).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub(crate) struct Machine {
    pub host: String,
    pub cpu: String,
    /// The logical CPUs this process may use.
    pub cpus: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub memory_bytes: Option<u64>,
}

impl Machine {
    /// This machine.
    pub(crate) fn this() -> Machine {
        Machine {
            host: crate::base::os::host_name().unwrap_or_default(),
            cpu: crate::base::os::cpu_model().unwrap_or_default(),
            cpus: std::thread::available_parallelism().map_or(0, |n| n.get()),
            memory_bytes: crate::base::os::total_memory_bytes(),
        }
    }
}

impl Invocation {
    /// An invocation of this build on this machine, from its start to now.
    pub(crate) fn ended_now(
        command: &str,
        shard: &str,
        started: String,
        runs: u64,
        threads: usize,
        times: (f64, f64),
    ) -> Self {
        Invocation {
            command: command.to_string(),
            rgoal_version: env!("CARGO_PKG_VERSION").to_string(),
            git_commit: git_commit(),
            git_dirty: git_dirty(),
            shard: shard.to_string(),
            started,
            finished: now(),
            runs,
            threads,
            // To the millisecond: the manifest is read by people, and no clock is finer than that here.
            wall_seconds: (times.0 * 1e3).round() / 1e3,
            cpu_seconds: (times.1 * 1e3).round() / 1e3,
            machine: Machine::this(),
        }
    }
}

/// The commit rgoal was built from, when the build could ask git.
pub(crate) fn git_commit() -> Option<String> {
    option_env!("RGOAL_GIT_COMMIT")
        .map(str::to_string)
        .filter(|s| !s.is_empty())
}

/// Whether rgoal was built from sources that differ from its commit, when the build could ask git.
pub(crate) fn git_dirty() -> Option<bool> {
    match option_env!("RGOAL_GIT_DIRTY") {
        Some("true") => Some(true),
        Some("false") => Some(false),
        _ => None,
    }
}

/// The time now, in RFC 3339 to the second, as the manifest's history writes it.
pub(crate) fn now() -> String {
    humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string()
}

impl Manifest {
    pub(crate) fn to_toml(&self) -> String {
        toml::to_string(self).expect("a manifest always serialises")
    }

    /// The manifest as written, if rgoal can read it back: at most [`MAX_BYTES`], with room to spare
    /// for the counts and times a later invocation writes. Check it before the first run.
    pub(crate) fn encode(&self) -> Result<String, ConfigError> {
        let text = self.to_toml();
        let room = MANIFEST_ROOM;
        if text.len() as u64 + room > MAX_BYTES {
            return Err(ConfigError::new(
                "grid",
                format!(
                    "the sweep's manifest would be {} bytes, more than the {} that rgoal reads back (its \
                     axes and maps are listed in it): split the sweep into several",
                    text.len(),
                    MAX_BYTES - room
                ),
            ));
        }
        Ok(text)
    }

    /// The sweep this manifest's config describes (map paths as written in it).
    pub(crate) fn spec(&self, dir: &Path) -> Result<SweepSpec, ConfigError> {
        let text = toml::to_string(&self.config).expect("a table serialises");
        SweepSpec::parse(&text, Path::new(""))
            .map_err(|e| ConfigError::new(format!("{}: {}", dir.join(FILE).display(), e.key), e.message))
    }

    /// The runs this directory's journal may hold: its shard's, or every run for a merge.
    pub(crate) fn shard_runs(&self, dir: &Path) -> Result<Shard, ConfigError> {
        if self.shard == MERGED {
            return Ok(Shard::ALL);
        }
        self.shard.parse::<Shard>().map_err(|e| {
            ConfigError::new(
                format!("{}: shard", dir.join(FILE).display()),
                format!("{:?} is not a shard name ({})", self.shard, e.message),
            )
        })
    }

    /// Reads a manifest, or `None` if the directory has none.
    pub(crate) fn read(dir: &Path) -> Result<Option<Manifest>, ConfigError> {
        let path = dir.join(FILE);
        let bad = |m: String| ConfigError::new(path.display().to_string(), m);
        let Some(bytes) = read_input_if_any(&path, MAX_BYTES, "a manifest").map_err(|e| bad(e.reason()))? else {
            return Ok(None);
        };
        let text = String::from_utf8_lossy(&bytes);
        toml::from_str(&text).map(Some).map_err(|e| {
            ConfigError::new(
                path.display().to_string(),
                format!(
                    "not a readable rgoal manifest ({}); is this a sweep directory?",
                    e.message()
                ),
            )
        })
    }

    /// Checks that `other` describes the same runs: the same resolved config (the output keys aside:
    /// `bootstrap`, `interval` and `[plot]` change no run) and maps. Names the first difference, calling this manifest's side `mine`
    /// and the other's `theirs` ("the directory", "this config").
    pub(crate) fn same_runs(&self, other: &Manifest, mine: &str, theirs: &str) -> Result<(), String> {
        let runs_key = |k: &str| is_runs_key(k);
        for (key, here) in self.config.iter().filter(|(k, _)| runs_key(k)) {
            match other.config.get(key) {
                Some(there) if there == here => {}
                Some(there) => return Err(format!("`{key}` is {here} in {mine} but {there} in {theirs}")),
                None => return Err(format!("`{key}` is set in {mine} but not in {theirs}")),
            }
        }
        if let Some(key) = other
            .config
            .keys()
            .find(|k| runs_key(k) && !self.config.contains_key(*k))
        {
            return Err(format!("`{key}` is set in {theirs} but not in {mine}"));
        }
        if self.maps != other.maps {
            return Err(format!(
                "the maps differ: {:?} in {mine}, {:?} in {theirs} (map name: grid fingerprint)",
                self.maps, other.maps
            ));
        }
        Ok(())
    }

    /// The fingerprint of the runs this manifest describes: its resolved config (the output keys aside)
    /// and its maps' fingerprints. Every journal line carries it, so that a line of another sweep
    /// is known for one.
    pub(crate) fn fingerprint(&self) -> String {
        let mut config = self.config.clone();
        for key in OUTPUT_KEYS.iter().chain(&EVALUATION_KEYS) {
            config.remove(*key);
        }
        let mut h = crate::base::hash::Fnv1a::new();
        h.write(toml::to_string(&config).expect("a table serialises").as_bytes());
        for (name, fingerprint) in &self.maps {
            h.write(name.as_bytes());
            h.write(fingerprint.as_bytes());
        }
        format!("{:016x}", h.finish())
    }

    /// Whether this directory's runs can be resumed as `shard`: the same shard, or a merge of all the
    /// shards resumed as the whole sweep.
    pub(crate) fn resumable_as(&self, shard: &str) -> bool {
        self.shard == shard || (self.shard == MERGED && shard == crate::sweep::Shard::ALL.to_string())
    }
}

/// The shard name of the output of `rgoal merge`.
pub(crate) const MERGED: &str = "merged";

#[cfg(test)]
mod tests {
    use super::*;

    fn manifest(seeds: i64) -> Manifest {
        let mut config = toml::Table::new();
        config.insert("seeds".into(), toml::Value::Integer(seeds));
        Manifest {
            rgoal_version: "0".into(),
            git_commit: None,
            command: String::new(),
            started: String::new(),
            finished: None,
            complete: false,
            shard: "0/1".into(),
            runs_total: 1,
            runs_in_shard: 1,
            runs_done: 0,
            runs_failed: 0,
            base_seed: 0,
            files_made: Some(false),
            files_format: None,
            maps: BTreeMap::from([("m.txt".to_string(), "00ff".to_string())]),
            best_possible: BTreeMap::new(),
            files: BTreeMap::new(),
            invocations: Vec::new(),
            config,
        }
    }

    /// The directory had `seeds = 2`, the new config 3: the message says so, the right way round.
    #[test]
    fn resume_mismatch_names_the_directory_value_as_the_directorys() {
        let (dir, new) = (manifest(2), manifest(3));
        assert_eq!(
            dir.same_runs(&new, "the directory", "this config"),
            Err("`seeds` is 2 in the directory but 3 in this config".into())
        );
        let mut moved = manifest(2);
        moved.maps.insert("m.txt".into(), "0aaa".into());
        let e = dir.same_runs(&moved, "the directory", "this config").unwrap_err();
        assert!(
            e.contains("{\"m.txt\": \"00ff\"} in the directory, {\"m.txt\": \"0aaa\"} in this config"),
            "{e}"
        );
    }

    #[test]
    fn the_fingerprint_ignores_the_plot_table_only() {
        let mut a = manifest(2);
        let b = a.clone();
        a.config.insert("plot".into(), toml::Value::Table(toml::Table::new()));
        assert_eq!(a.fingerprint(), b.fingerprint());
        assert_ne!(manifest(3).fingerprint(), b.fingerprint());
    }
}
