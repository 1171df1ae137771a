//! A sweep directory's format, in one place: every file's name, what it holds and its version, and the
//! code that writes it, reads it and checks it, side by side.
//!
//! | file | what it holds (its schema) | written by | read and checked by |
//! |---|---|---|---|
//! | `journal.jsonl` | one line per finished or failed run: `journal::Entry`, with its sweep's fingerprint and the line's own checksum | `journal::Appender`, a line as each run ends; rewritten in run order by `files` at the end | `journal::index` (a resume, the end of a sweep), `journal::read` (merge, growth), `journal::read_spans` |
//! | `journal.jsonl.grown` | the journal of a sweep being grown, before it replaces the old one | `sweep::grow` | `sweep::grow::recover`, `verify::check_readable` |
//! | `manifest.toml` | `manifest::Manifest`: the resolved config, the maps' fingerprints, the shard, the counts, the history of invocations, and the length and xxh3 of every file made from the journal | `sweep::open` (an invocation's start), `files` (the commit of the files, last) | `manifest::Manifest::read`; `verify::stale_files` |
//! | `runs.csv` or `runs.parquet` | one row per run and window: `export::sweep::RunsRow` | `files::write_outputs`, from the journal, once, at the end or a stop | `verify::read_made`/`check_made` (its checksum), then `runs::fold_runs` (a row at a time) |
//! | `summary.csv` | per grid point and window: `export::sweep::SummaryRow` (the statistic: `stats::window`) | `files::write_outputs` | `read::read_summary` |
//! | `metrics.csv` | per finished run: `export::sweep::MetricsRow` | `files::write_outputs` | `read::read_metrics` (with a metric of `runs.csv`: `analysis::metric::read_metrics_for`) |
//! | `status.csv` | per run: `export::sweep::StatusRow` | `files::write_outputs` | `read::read_status` |
//! | `episodes.csv` | per grid point and phase: `export::sweep::EpisodesRow` | `files::write_outputs` | (a reader's own tools) |
//! | `.lock` | the process that holds the directory | `base::fs::DirLock` | `base::fs::writer_of`, `verify::check_readable` |
//!
//! The versions: a journal line of another version has no checksum and is refused by line; the files
//! made from the journal are of [`files::FILES_FORMAT`], recorded in the manifest, and a complete
//! directory of an older format has them made again (no run runs). The CSV columns are written once, by
//! the row types of `export::sweep`, which both write and read them.

pub(crate) mod files;
pub(crate) mod journal;
pub(crate) mod manifest;
pub(crate) mod read;
pub(crate) mod runs;
pub(crate) mod verify;

pub use journal::FILE as JOURNAL_FILE;
pub use manifest::FILE as MANIFEST_FILE;

/// Every file a sweep directory holds: the journal, the manifest, the files made from the journal
/// ([`crate::export::sweep::MADE_FILES`]) and the lock.
pub const DIRECTORY_FILES: [&str; 9] = [
    JOURNAL_FILE,
    MANIFEST_FILE,
    crate::export::sweep::RUNS_FILE,
    crate::export::sweep::RUNS_PARQUET_FILE,
    crate::export::sweep::SUMMARY_FILE,
    crate::export::sweep::STATUS_FILE,
    crate::export::sweep::EPISODES_FILE,
    crate::export::sweep::METRICS_FILE,
    crate::base::LOCK_FILE,
];
