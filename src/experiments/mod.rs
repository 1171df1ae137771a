//! The experiments of `rgoal reproduce`: the paper's, the studies beyond it, the variants and the
//! baselines, each a family of sweeps with its figures.
//!
//! - `registry`: every experiment by name, in the order they run, and where its config is (data:
//!   `scripts/sweeps/experiments.toml`).
//! - `reproduce`: one work queue for every sweep of the experiments asked for, then their figures.
//! - `family`: a family of sweeps from one config (one per layout or per value).
//! - `studies`: the studies beyond the paper, each from its entry in the registry.
//! - `variants` and `baselines`: the experiments of the agent's variants and of the methods RGoal is
//!   compared with, and their figures.

pub(crate) mod baselines;
pub(crate) mod family;
pub(crate) mod registry;
pub mod reproduce;
pub(crate) mod studies;
pub(crate) mod variants;
