//! The journal: one JSON line per finished run, appended as runs finish. It is the sweep's record of
//! truth: every other output file is made from it, a resume reads it to skip finished runs, and `merge`
//! joins the journals of shards. A line is written with one `write` of the whole line, so a kill leaves
//! at most one partial last line, which [`read`] drops. At the end of a sweep it is rewritten in run
//! order, so it too is byte-identical whatever the thread count.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::base::fs::RecordAppender;
use crate::run::record::{EpisodeLengths, RunRecord, new_histogram};
use crate::run::{Counters, RunConfig, RunResult, windows_from};

/// The journal's file name in a sweep directory.
pub const FILE: &str = "journal.jsonl";

/// Whether a run finished.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Ok,
    Failed,
}

/// One finished run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Entry {
    pub run_id: u64,
    pub status: Status,
    /// Why a failed run failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    #[serde(default)]
    pub counters: Counters,
    #[serde(default)]
    pub main_start: Option<u64>,
    /// Real episodes ended per score window.
    #[serde(default)]
    pub episodes: Vec<u64>,
    /// The episode-length histograms as (value, count) pairs of their recorded buckets.
    #[serde(default)]
    pub lengths_pretrain: Vec<(u64, u64)>,
    #[serde(default)]
    pub lengths_main: Vec<(u64, u64)>,
}

fn buckets(h: &hdrhistogram::Histogram<u64>) -> Vec<(u64, u64)> {
    h.iter_recorded()
        .map(|v| (v.value_iterated_to(), v.count_at_value()))
        .collect()
}

fn histogram(buckets: &[(u64, u64)]) -> hdrhistogram::Histogram<u64> {
    let mut h = new_histogram();
    for &(v, n) in buckets {
        h.record_n(v, n).expect("an auto-resizing histogram records any value");
    }
    h
}

impl Entry {
    pub fn ok(run_id: u64, record: &RunRecord) -> Entry {
        Entry {
            run_id,
            status: Status::Ok,
            error: None,
            counters: record.result.counters,
            main_start: record.result.main_start,
            episodes: record.result.windows.iter().map(|w| w.episodes).collect(),
            lengths_pretrain: buckets(&record.lengths.pretrain),
            lengths_main: buckets(&record.lengths.main),
        }
    }

    pub fn failed(run_id: u64, error: String) -> Entry {
        Entry {
            run_id,
            status: Status::Failed,
            error: Some(error),
            counters: Counters::default(),
            main_start: None,
            episodes: Vec::new(),
            lengths_pretrain: Vec::new(),
            lengths_main: Vec::new(),
        }
    }

    /// The run's result as `run` returned it.
    pub fn result(&self, config: &RunConfig) -> RunResult {
        RunResult {
            windows: windows_from(config, &self.episodes, self.main_start),
            counters: self.counters,
            main_start: self.main_start,
        }
    }

    pub fn lengths(&self) -> EpisodeLengths {
        EpisodeLengths {
            pretrain: histogram(&self.lengths_pretrain),
            main: histogram(&self.lengths_main),
        }
    }

    /// The entry as one journal line, newline included.
    pub fn line(&self) -> String {
        let mut s = serde_json::to_string(self).expect("an entry always serialises");
        s.push('\n');
        s
    }
}

/// What [`read`] found.
pub(crate) struct Contents {
    pub entries: Vec<Entry>,
    /// The length in bytes of the whole lines that parsed; anything after it is a torn last write.
    pub valid_len: u64,
}

/// Reads a journal, keeping the whole, valid lines before the first bad one. `check` says whether an
/// entry fits the sweep (its run id exists and its window count is right); one that does not ends the
/// valid part like a torn line. A missing journal is an empty one.
pub(crate) fn read(path: &Path, check: impl Fn(&Entry) -> bool) -> std::io::Result<Contents> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => return Err(e),
    };
    let mut entries = Vec::new();
    let mut valid_len = 0usize;
    for line in bytes.split_inclusive(|&b| b == b'\n') {
        let Some(body) = line.strip_suffix(b"\n") else { break };
        match serde_json::from_slice::<Entry>(body) {
            Ok(e) if check(&e) => entries.push(e),
            _ => break,
        }
        valid_len += line.len();
    }
    Ok(Contents {
        entries,
        valid_len: valid_len as u64,
    })
}

/// Appends entries to a journal, one whole line per `write`.
pub(crate) struct Appender {
    file: RecordAppender,
}

impl Appender {
    /// Opens `path` for appending after cutting it to `valid_len` bytes (dropping a torn last line).
    pub fn open(path: &Path, valid_len: u64) -> std::io::Result<Appender> {
        Ok(Appender {
            file: RecordAppender::open(path, valid_len)?,
        })
    }

    /// Appends one line; a line that could not be written whole is cut off again.
    pub fn append(&mut self, entry: &Entry) -> std::io::Result<()> {
        self.file.append(entry.line().as_bytes())
    }

    pub fn sync(&self) -> std::io::Result<()> {
        self.file.sync()
    }
}
