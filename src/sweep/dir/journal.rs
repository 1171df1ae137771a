//! The journal: one JSON line per finished run, appended as runs finish. It is the sweep's record of
//! truth: every other output file is made from it, a resume reads it to skip finished runs, and `merge`
//! joins the journals of shards. A line is written with one `write` of the whole line, so a kill leaves
//! at most one partial last line, which [`read`] drops. At the end of a sweep it is rewritten in run
//! order, so it too is byte-identical whatever the thread count.
//!
//! Every line can be verified: it names the sweep it belongs to (the fingerprint of its manifest's
//! config and maps) and ends with a checksum of its own bytes, `"check"`, the FNV-1a hash of the line
//! without that field. [`read`] reports every line that fails, by number and why, rather than guess
//! around it.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::base::fs::{RecordAppender, read_input_if_any};
use crate::base::{ConfigError, FileError};
use crate::run::record::RunRecord;
use crate::run::{Counters, GreedyScores, RunConfig, RunId, RunResult, windows_from};
use crate::sweep::shard::Shard;
use crate::sweep::spec::{GridPoint, SweepSpec};
use hdrhistogram::Histogram;

/// The journal's file name in a sweep directory.
pub const FILE: &str = "journal.jsonl";

/// The journal of a growing sweep, before it replaces the old one (see `sweep::grow`).
pub(crate) const GROWN_FILE: &str = "journal.jsonl.grown";

/// Whether a run finished.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum Status {
    Ok,
    Failed,
}

/// One finished run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Entry {
    /// The fingerprint of the sweep the run belongs to (see `Manifest::fingerprint`).
    pub sweep: String,
    pub run_id: RunId,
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
    /// The learned policy's greedy scores, where the sweep asked for them (`greedy`); absent otherwise,
    /// so that a journal without them keeps its bytes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub greedy: Option<GreedyScores>,
}

fn buckets(h: &Histogram<u64>) -> Vec<(u64, u64)> {
    h.iter_recorded()
        .map(|v| (v.value_iterated_to(), v.count_at_value()))
        .collect()
}

impl Entry {
    pub(crate) fn ok(sweep: &str, run_id: RunId, record: &RunRecord) -> Entry {
        Entry {
            sweep: sweep.to_string(),
            run_id,
            status: Status::Ok,
            error: None,
            counters: record.result.counters,
            main_start: record.result.main_start,
            episodes: record.result.windows.iter().map(|w| w.episodes).collect(),
            lengths_pretrain: buckets(&record.lengths.pretrain),
            lengths_main: buckets(&record.lengths.main),
            greedy: record.result.greedy,
        }
    }

    pub(crate) fn failed(sweep: &str, run_id: RunId, error: String) -> Entry {
        Entry {
            sweep: sweep.to_string(),
            run_id,
            status: Status::Failed,
            error: Some(error),
            counters: Counters::default(),
            main_start: None,
            episodes: Vec::new(),
            lengths_pretrain: Vec::new(),
            lengths_main: Vec::new(),
            greedy: None,
        }
    }

    /// The run's result as `run` returned it.
    pub(crate) fn result(&self, config: &RunConfig) -> RunResult {
        RunResult {
            windows: windows_from(config, &self.episodes, self.main_start),
            counters: self.counters,
            main_start: self.main_start,
            greedy: self.greedy,
        }
    }

    /// Adds the run's episode lengths to `pretrain` and `main`: each bucket recorded straight into them,
    /// which counts as adding a histogram of the run's own would, without making one (its allocation and
    /// zeroing were a tenth of the work of making a sweep's files).
    pub(crate) fn add_lengths(&self, pretrain: &mut Histogram<u64>, main: &mut Histogram<u64>) {
        for (buckets, into) in [(&self.lengths_pretrain, pretrain), (&self.lengths_main, main)] {
            for &(v, n) in buckets {
                into.record_n(v, n)
                    .expect("an auto-resizing histogram records any value");
            }
        }
    }

    /// The entry as one journal line, its checksum last, newline included.
    pub(crate) fn line(&self) -> String {
        let body = serde_json::to_string(self).expect("an entry always serialises");
        let open = &body[..body.len() - 1];
        format!("{open}{CHECK}{:016x}\"}}\n", checksum(&body))
    }

    /// The entry of one journal line (without its newline), if its checksum holds.
    pub(crate) fn parse_line(line: &[u8]) -> Result<Entry, String> {
        let line = std::str::from_utf8(line).map_err(|_| "not UTF-8 text".to_string())?;
        let (open, check) = line
            .rsplit_once(CHECK)
            .ok_or_else(|| "no checksum: not a line of this version of rgoal's journal".to_string())?;
        let check = check
            .strip_suffix("\"}")
            .ok_or_else(|| "the checksum is not the line's last field".to_string())?;
        let body = format!("{open}}}");
        if format!("{:016x}", checksum(&body)) != check {
            return Err("the checksum does not match: the line was changed or damaged".into());
        }
        serde_json::from_str(&body).map_err(|e| format!("not a journal entry: {e}"))
    }
}

/// The field that ends every line: its checksum.
const CHECK: &str = ",\"check\":\"";

/// The checksum of a line's body (the line without its `check` field).
fn checksum(body: &str) -> u64 {
    let mut h = crate::base::hash::Fnv1a::new();
    h.write(body.as_bytes());
    h.finish()
}

/// A line of a journal that cannot be used, and why.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct BadLine {
    /// 1-based.
    pub line: usize,
    pub why: String,
}

/// What [`read`] found.
pub(crate) struct Contents {
    /// The entries of the good lines, in file order.
    pub entries: Vec<Entry>,
    /// The lines that failed, in file order.
    pub bad: Vec<BadLine>,
    /// The length in bytes of the whole lines; anything after it is a torn last write.
    pub valid_len: u64,
}

/// Which of a sweep's `n_runs` runs are among `run_ids` (a journal's entries' or spans'), indexed by run
/// id.
pub(crate) fn done_runs(n_runs: u64, run_ids: impl IntoIterator<Item = RunId>) -> Vec<bool> {
    let mut done = vec![false; n_runs as usize];
    for r in run_ids {
        done[r.index()] = true;
    }
    done
}

/// Reads a journal: every whole line is checked (it parses, its checksum holds, and `check` accepts the
/// entry: it belongs to this sweep, its run exists, it has every window), and goes to
/// [`Contents::entries`] or [`Contents::bad`]. A last line without its newline is a write that a kill
/// tore, and is dropped silently. A missing journal is an empty one; anything but a regular file is
/// refused.
pub(crate) fn read(path: &Path, check: impl Fn(&Entry) -> Result<(), String>) -> Result<Contents, FileError> {
    let bytes = read_input_if_any(path, u64::MAX / 2, "the journal")?.unwrap_or_default();
    let mut contents = Contents {
        entries: Vec::new(),
        bad: Vec::new(),
        valid_len: 0,
    };
    for (i, line) in bytes.split_inclusive(|&b| b == b'\n').enumerate() {
        let Some(body) = line.strip_suffix(b"\n") else { break };
        match Entry::parse_line(body).and_then(|e| check(&e).map(|()| e)) {
            Ok(e) => contents.entries.push(e),
            Err(why) => contents.bad.push(BadLine { line: i + 1, why }),
        }
        contents.valid_len += line.len() as u64;
    }
    Ok(contents)
}

/// Where a good entry of a journal is: its run, whether it failed, and its line's bytes in the file.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) struct Span {
    pub run_id: RunId,
    pub failed: bool,
    offset: u64,
    len: u32,
}

/// What [`index`] found: [`Contents`] without the entries, only where they are (24 bytes a run).
pub(crate) struct Index {
    /// The good lines' spans, sorted by run id, one per run (the first in file order of a run written
    /// twice, as [`read`]'s entries are deduplicated).
    pub spans: Vec<Span>,
    pub bad: Vec<BadLine>,
    /// The length in bytes of the whole lines; anything after it is a torn last write.
    pub valid_len: u64,
}

impl Index {
    /// Which of a sweep's `n_runs` runs the journal holds, indexed by run id.
    pub(crate) fn done_runs(&self, n_runs: u64) -> Vec<bool> {
        done_runs(n_runs, self.spans.iter().map(|s| s.run_id))
    }
}

/// Reads a journal as [`read`] does, line by line, keeping only where each good entry is: a journal too
/// large to hold as entries can be indexed, then read a slice of runs at a time ([`read_spans`]).
pub(crate) fn index(path: &Path, check: impl Fn(&Entry) -> Result<(), String> + Sync) -> Result<Index, FileError> {
    use rayon::prelude::*;
    use std::io::BufRead;
    let mut index = Index {
        spans: Vec::new(),
        bad: Vec::new(),
        valid_len: 0,
    };
    let Some(file) = crate::base::fs::open_input_if_any(path, "the journal")? else {
        return Ok(index);
    };
    let mut reader = std::io::BufReader::with_capacity(1 << 16, file);
    let (mut offset, mut number) = (0u64, 0usize);
    // The lines are read LINES_AT_ONCE at a time and parsed in parallel: the parse is most of the work.
    let mut lines: Vec<Vec<u8>> = Vec::new();
    loop {
        lines.clear();
        while lines.len() < LINES_AT_ONCE {
            let mut line = Vec::new();
            reader.read_until(b'\n', &mut line).map_err(|e| unreadable(path, e))?;
            // A last line without its newline is torn: it is not a record.
            if !line.ends_with(b"\n") {
                break;
            }
            lines.push(line);
        }
        let parsed: Vec<Result<Entry, String>> = lines
            .par_iter()
            .map(|line| Entry::parse_line(&line[..line.len() - 1]).and_then(|e| check(&e).map(|()| e)))
            .collect();
        for (line, parsed) in lines.iter().zip(parsed) {
            number += 1;
            match parsed {
                Ok(e) => index.spans.push(Span {
                    run_id: e.run_id,
                    failed: e.status == Status::Failed,
                    offset,
                    len: line.len() as u32,
                }),
                Err(why) => index.bad.push(BadLine { line: number, why }),
            }
            offset += line.len() as u64;
        }
        if lines.len() < LINES_AT_ONCE {
            break;
        }
    }
    index.valid_len = offset;
    index.spans.sort_by_key(|s| s.run_id);
    index.spans.dedup_by_key(|s| s.run_id);
    Ok(index)
}

/// How many journal lines [`index`] parses at once (a few MB of them).
const LINES_AT_ONCE: usize = 1024;

impl Span {
    /// Where the line ends in the file.
    pub(crate) fn end(&self) -> u64 {
        self.offset + u64::from(self.len)
    }
}

/// The entries of `spans` (a slice of [`Index::spans`]) read back from the journal at `path`, which
/// must be the file indexed and unchanged since.
pub(crate) fn read_spans(path: &Path, spans: &[Span]) -> Result<Vec<Entry>, FileError> {
    use std::os::unix::fs::FileExt;
    let file = std::fs::File::open(path).map_err(|e| unreadable(path, e))?;
    let mut line = Vec::new();
    spans
        .iter()
        .map(|s| {
            line.resize(s.len as usize, 0);
            file.read_exact_at(&mut line, s.offset)
                .map_err(|e| unreadable(path, e))?;
            let body = line.strip_suffix(b"\n").unwrap_or(&line);
            Entry::parse_line(body)
                .map_err(|why| FileError::unusable(path, format!("the journal changed while it was read ({why})")))
        })
        .collect()
}

/// Rewrites the journal at `path` with only the lines of `spans` (good lines, in run order), atomically,
/// and returns where each is in the new file: what `--repair` keeps of a journal with bad lines.
pub(crate) fn keep_only(path: &Path, spans: &[Span]) -> Result<Vec<Span>, FileError> {
    use std::io::Write;
    use std::os::unix::fs::FileExt;
    let file = std::fs::File::open(path).map_err(|e| unreadable(path, e))?;
    let mut out = crate::base::fs::AtomicFile::create(path).map_err(FileError::write(path))?;
    let (mut kept, mut line, mut offset) = (Vec::with_capacity(spans.len()), Vec::new(), 0u64);
    for s in spans {
        line.resize(s.len as usize, 0);
        file.read_exact_at(&mut line, s.offset)
            .map_err(|e| unreadable(path, e))?;
        out.write_all(&line).map_err(FileError::write(path))?;
        kept.push(Span { offset, ..*s });
        offset += u64::from(s.len);
    }
    out.commit().map_err(FileError::write(path))?;
    Ok(kept)
}

fn unreadable(path: &Path, e: std::io::Error) -> FileError {
    FileError::unusable(path, format!("cannot read the journal: {e}"))
}

/// Appends entries to a journal, one whole line per `write`.
pub(crate) struct Appender {
    file: RecordAppender,
}

impl Appender {
    /// Opens `path` for appending after cutting it to `valid_len` bytes (dropping a torn last line).
    pub(crate) fn open(path: &Path, valid_len: u64) -> std::io::Result<Appender> {
        Ok(Appender {
            file: RecordAppender::open(path, valid_len)?,
        })
    }

    /// Appends one line and says where it is; a line that could not be written whole is cut off again.
    pub(crate) fn append(&mut self, entry: &Entry) -> std::io::Result<Span> {
        let line = entry.line();
        let offset = self.file.len();
        self.file.append(line.as_bytes())?;
        Ok(Span {
            run_id: entry.run_id,
            failed: entry.status == Status::Failed,
            offset,
            len: line.len() as u32,
        })
    }

    pub(crate) fn sync(&self) -> std::io::Result<()> {
        self.file.sync()
    }
}

/// Whether a journal entry fits the sweep and the directory: it is of this sweep, its run exists, it is
/// a run of the directory's `shard` and, if it finished, it has every window. The error says which does
/// not hold.
pub(crate) fn fits(
    spec: &SweepSpec,
    points: &[GridPoint],
    sweep_id: &str,
    shard: Shard,
    e: &Entry,
) -> Result<(), String> {
    if e.sweep != sweep_id {
        return Err(format!(
            "run {} is of another sweep (fingerprint {}, this sweep's is {sweep_id})",
            e.run_id, e.sweep
        ));
    }
    if !spec.has_run(e.run_id) {
        return Err(format!(
            "run {} does not exist: the sweep has {} runs",
            e.run_id,
            spec.n_runs()
        ));
    }
    if !shard.owns(e.run_id) {
        return Err(format!(
            "run {} is not a run of this directory's shard {} (its runs have run_id % {} == {}): the line \
             is another shard's",
            e.run_id, shard, shard.n, shard.k
        ));
    }
    let want = points[spec.point_of(e.run_id)].config.n_windows();
    if e.status == Status::Ok && e.episodes.len() != want {
        return Err(format!(
            "run {} has {} score windows, not {want}",
            e.run_id,
            e.episodes.len()
        ));
    }
    Ok(())
}

/// The error of a journal with bad lines: the first, with its line number, and how many there are.
pub(crate) fn bad_journal(path: &Path, bad: &[BadLine], first: &BadLine, when: &str) -> ConfigError {
    ConfigError::new(
        format!("{}:{}", path.display(), first.line),
        format!(
            "{} ({} bad line(s) {when}); run the same command with --repair to keep every good line and \
             rerun only the runs of the bad ones",
            first.why,
            bad.len()
        ),
    )
}
