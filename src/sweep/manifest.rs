//! `manifest.toml`: what a sweep directory holds and how it was made. A resume or a merge compares the
//! resolved config, the maps' fingerprints and the shard with it, and refuses a mismatch.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::base::ConfigError;

/// The manifest's file name in a sweep directory.
pub const FILE: &str = "manifest.toml";

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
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
    /// Each map as written in the config, and its grid's fingerprint.
    pub maps: BTreeMap<String, String>,
    /// The resolved config: every key, with the lists of the grid's axes.
    pub config: toml::Table,
}

/// The commit rgoal was built from, when the build could ask git.
pub fn git_commit() -> Option<String> {
    option_env!("RGOAL_GIT_COMMIT")
        .map(str::to_string)
        .filter(|s| !s.is_empty())
}

pub fn now() -> String {
    humantime::format_rfc3339_seconds(std::time::SystemTime::now()).to_string()
}

impl Manifest {
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a manifest always serialises")
    }

    /// Reads a manifest, or `None` if the directory has none.
    pub fn read(dir: &Path) -> Result<Option<Manifest>, ConfigError> {
        let path = dir.join(FILE);
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => {
                return Err(ConfigError::new(
                    path.display().to_string(),
                    format!("cannot read: {e}"),
                ));
            }
        };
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

    /// Checks that `other` describes the same runs: the same resolved config (the `[plot]` table aside,
    /// which changes no run) and maps. Names the first difference.
    pub fn same_runs(&self, other: &Manifest) -> Result<(), String> {
        for (key, mine) in self.config.iter().filter(|(k, _)| *k != "plot") {
            match other.config.get(key) {
                Some(theirs) if theirs == mine => {}
                Some(theirs) => return Err(format!("key `{key}` is {theirs} there but {mine} here")),
                None => return Err(format!("key `{key}` is missing there")),
            }
        }
        if let Some(key) = other
            .config
            .keys()
            .find(|k| *k != "plot" && !self.config.contains_key(*k))
        {
            return Err(format!("key `{key}` is set there but not here"));
        }
        if self.maps != other.maps {
            return Err(format!("the maps differ: {:?} there, {:?} here", other.maps, self.maps));
        }
        Ok(())
    }
}
