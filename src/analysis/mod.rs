//! The statistics over a sweep directory's files (read and checked by `sweep::dir::read`): what `rgoal compare`,
//! `agree`, `coverage` and the report's numbers are made of. Nothing here draws.
//!
//! - `metric`: the per-run metrics of `metrics.csv` and how each is read from a run's windows.
//! - `select`: which runs go together: directories joined, filters, the strata of `--within`.
//! - `compare` with `compare_stats`: an axis's values compared as rliable recommends (`rgoal compare`),
//!   the estimates and their intervals, over seeds or over layouts.
//! - `contrast`: interactions, the difference of two comparisons' differences (`rgoal compare --contrast`).
//! - `agree`: whether two runs of one sweep agree (`rgoal agree`).
//! - `coverage`: the measured coverage of every interval the tool reports (`rgoal coverage`).
//! - `tidy`: comparisons and contrasts as one row per number, as a data frame takes them.
//! - `error`: what can stop a study, in this layer and the three above it.

pub mod agree;
pub mod compare;
pub(crate) mod compare_stats;
pub mod contrast;
pub mod coverage;
mod error;
pub(crate) mod metric;
pub(crate) mod select;
pub mod tidy;

pub use error::StudyError;
