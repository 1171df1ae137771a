//! Sweeps: thousands of seeded, independent agents over a hyperparameter grid, in parallel.
//!
//! Every (grid point, seed) is one run, numbered by its [`RunId`](crate::run::RunId), `point * seeds +
//! seed`. A rayon task takes a
//! batch of runs (`run::BATCH`, 3), builds their agents, interleaves their steps to the end and drops
//! them, so memory holds a batch of Q tables per thread, not one per run. A finished run is appended to the journal (`journal`) at once, as one whole line
//! under a lock: the journal is the only file written as runs finish, and the record of truth. A
//! resume indexes it once and skips what is there (a kill loses only the runs in flight), `merge` joins
//! the journals of shards, and when the sweep ends or stops every other file is made from it, once, in
//! run order, each written atomically, so that the files are byte-identical whatever the thread count,
//! the shard split or the interruptions.
//!
//! The files: `spec.rs` reads a config into a grid (`keys.rs` its keys beside the run parameters and how
//! each value is read, `maps.rs` its `map` key, generated maps included, `bounds.rs` its limits,
//! `format.rs` its `format` key), `open.rs` opens a sweep (its maps, its locked
//! directory, growth by `grow.rs`, the resume from its journal), `live.rs` is an open sweep with runs to
//! do (each run's lines as it ends, the files at the end), `driver.rs` runs one sweep or a queue of
//! several on one pool, telling its progress to a `Progress` (`progress.rs`),
//! `dir/` is the directory's format (`journal.rs` and `manifest.rs` its record, `files.rs` the files made
//! from the journal, `verify.rs` whether they are still what it made, for a reader and for `sweep`
//! opening a complete directory; its `mod.rs` lists every file with its writer and reader), `merge.rs`
//! joins shards, `shard.rs` says which runs a shard owns.

mod bounds;
pub(crate) mod dir;
mod driver;
mod error;
mod format;
mod grow;
mod keys;
mod live;
mod maps;
mod merge;
mod open;
mod presentation;
mod progress;
mod shard;
pub(crate) mod spec;

use std::path::PathBuf;

pub use bounds::{MAX_BOOTSTRAP, MAX_POINTS, MAX_RUNS, MAX_TOTAL_WINDOWS};
pub use dir::read::{read_metrics, read_summary};
pub use dir::runs::{fold_runs, read_runs};
pub use dir::{DIRECTORY_FILES, JOURNAL_FILE, MANIFEST_FILE};
pub use driver::{QueueReport, sweep, sweep_queue};
pub use error::SweepError;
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
