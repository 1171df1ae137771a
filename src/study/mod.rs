//! Studies built on runs and sweeps. The files, by the job each does (the folders they will become):
//!
//! - **Reading and checking a sweep's files, and their statistics** (analysis): `inputs` (the files of a
//!   sweep directory the analysis commands read, checked against its journal), `metric` (the per-run
//!   metrics of `metrics.csv`), `select` (which runs go together: directories joined, filters, strata),
//!   `compare` with `compare_stats` (an axis's values compared as rliable recommends: `rgoal compare`),
//!   `contrast` (interactions), `agree` (whether two runs of one sweep agree: `rgoal agree`), `coverage`
//!   (the measured coverage of every interval: `rgoal coverage`), `tidy` (numbers as a data frame takes
//!   them).
//! - **Figures from sweep data** (what `rgoal plot` and the report draw): `figure` (plot's options checked
//!   against the sweep), `plotted` (the three kinds and their numbers), `sweep_curves` and
//!   `layout_curves` (learning curves, over seeds and over layouts), `final_score` (a per-run metric
//!   against a parameter, or a heat map), `effect` (the effect figure), `compare_view` (a comparison's
//!   performance profiles and table), `drawn` (the numbers a figure draws, for `plot --data`), `best` (the
//!   best scores possible, as dashed lines).
//! - **The experiments of `rgoal reproduce`**: `experiments` (the registry), `reproduce` (one work queue
//!   and the figures), `family` (a family of sweeps from one config), `studies` (the studies beyond the
//!   paper), `variants` and `baselines` (their experiments and figures).
//! - **Probes of a trained agent** (the only files that reach the kernel): `route` (a greedy route with
//!   its calls), `landmark_use` (which landmarks it calls), `throughput` (`rgoal throughput`).
//! - `error`: what can stop a study.

pub mod agree;
pub(crate) mod baselines;
mod best;
pub mod compare;
mod compare_stats;
mod compare_view;
pub mod contrast;
pub mod coverage;
pub mod drawn;
pub mod effect;
mod error;
pub(crate) mod experiments;
mod family;
pub mod figure;
mod final_score;
pub mod inputs;
pub(crate) mod landmark_use;
mod layout_curves;
pub(crate) mod metric;
pub(crate) mod plotted;
pub mod reproduce;
pub mod route;
pub(crate) mod select;
pub(crate) mod studies;
mod sweep_curves;
pub mod throughput;
pub mod tidy;
pub(crate) mod variants;

pub use error::StudyError;
