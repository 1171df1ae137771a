//! Sweeps: thousands of seeded, independent agents over a hyperparameter grid, in parallel.
//!
//! Every (grid point, seed) is one run, numbered `run_id = point * seeds + seed`. A rayon task takes a
//! batch of runs (`run::BATCH`, 3), builds their agents, interleaves their steps to the end and drops
//! them, so memory holds a batch of Q tables per thread, not one per run. A finished run is appended to the journal (`journal`) and its rows to `runs.csv`
//! at once, under one lock, each as whole lines (a sweep of `format = "parquet"` writes `runs.parquet`
//! only at the end, from the journal). The journal is the record of truth: a resume reads it
//! and skips what is there (a kill loses only the runs in flight), `merge` joins the journals of
//! shards, and at the end every output file is made from it in run order and written atomically, so
//! the files are byte-identical whatever the thread count, the shard split or the interruptions.
//!
//! The files: `spec.rs` reads a config into a grid (`keys.rs` its keys beside the run parameters and how
//! each value is read, `maps.rs` its `map` key, generated maps included, `bounds.rs` its limits,
//! `format.rs` its `format` key), `open.rs` opens a sweep (its maps, its locked
//! directory, growth by `grow.rs`, the resume from its journal), `live.rs` is an open sweep with runs to
//! do (each run's lines as it ends, the files at the end), `driver.rs` runs one sweep or a queue of
//! several on one pool, telling its progress to a `Progress` (`progress.rs`),
//! `journal.rs` and `manifest.rs` are the directory's record, `files.rs` makes the output files from the
//! journal, `verify.rs` says whether they are still what it made (for a reader, and for `sweep` opening a
//! complete directory), `merge.rs` joins shards, `shard.rs` says which runs a shard owns.

mod bounds;
mod driver;
mod error;
pub(crate) mod files;
mod format;
mod grow;
pub(crate) mod journal;
mod keys;
mod live;
pub mod manifest;
mod maps;
mod merge;
mod open;
mod presentation;
mod progress;
mod shard;
pub(crate) mod spec;
pub(crate) mod verify;

use std::path::PathBuf;

pub use bounds::{MAX_BOOTSTRAP, MAX_POINTS, MAX_RUNS, MAX_TOTAL_WINDOWS};
pub use driver::{QueueReport, sweep, sweep_queue};
pub use error::SweepError;
pub use journal::FILE as JOURNAL_FILE;
pub use merge::{MergeOptions, MergeReport, merge};
pub(crate) use open::create_out_dir;
pub use progress::Progress;
pub use shard::Shard;
pub use spec::{GridPoint, PlotSpec, ReportSpec, RunsFormat, SweepSpec};

/// How to run a sweep.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// The sweep's directory.
    pub out: PathBuf,
    /// The share of the runs to run (every run by default).
    pub shard: Shard,
    /// Stop at the first failed run.
    pub fail_fast: bool,
    /// Run at most this many of the remaining runs, then stop as if interrupted (resumable).
    pub limit: Option<u64>,
    /// Resume past bad journal lines: keep every good line and rerun the runs of the bad ones.
    pub repair: bool,
    /// The command line, for the manifest.
    pub command: String,
}

impl SweepOptions {
    /// Every run of the sweep into `out`.
    pub fn new(out: impl Into<PathBuf>) -> SweepOptions {
        SweepOptions {
            out: out.into(),
            shard: Shard::ALL,
            fail_fast: false,
            limit: None,
            repair: false,
            command: String::new(),
        }
    }
}

/// What a sweep invocation did.
#[non_exhaustive]
#[derive(Clone, Debug, serde::Serialize)]
pub struct SweepReport {
    /// The runs this shard owns.
    pub runs_in_shard: u64,
    /// Runs found finished in the journal when this invocation started.
    pub done_before: u64,
    /// Runs this invocation ran.
    pub ran: u64,
    /// Failed runs in the whole journal.
    pub failed: u64,
    /// The first failure, if any.
    pub first_failure: Option<String>,
    /// The bad journal lines that `repair` dropped (their runs, where the line named one of this shard,
    /// became runs to do): line number and why.
    pub repaired: Vec<(usize, String)>,
    /// Every run was already done, but the files were made again from the journal (no run ran), and
    /// why: the config summarises or draws the runs otherwise (`interval`, `bootstrap`, `[plot]`), or a
    /// file was missing or not the one the manifest lists (changed, cut, replaced), or an older rgoal
    /// made them without checksums.
    pub remade: Option<String>,
    /// Every run of the shard is done.
    pub complete: bool,
    /// Every run was already done: nothing ran and no file was written.
    pub already_complete: bool,
    /// When this config grew the directory's sweep (more seeds, longer axes): how many of its runs were
    /// kept, renumbered into the new grid.
    pub grown: Option<u64>,
    /// Ctrl-C stopped this invocation; what finished is kept, and running it again resumes.
    pub interrupted: bool,
    /// Worker threads.
    pub threads: usize,
    /// Real steps this invocation took.
    pub steps: u64,
    /// The invocation's wall time.
    pub wall_seconds: f64,
    /// The process's peak resident memory, where the system reports it.
    pub peak_rss_bytes: Option<u64>,
}
