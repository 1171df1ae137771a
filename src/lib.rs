//! rgoal: the RGoal architecture (Ichisugi et al., ICANN 2019) — hierarchical reinforcement learning with
//! unlimited recursive subroutine calls — as a benchmark harness.
//!
//! Data flows one way: [`maze`] (a parsed map) -> [`env`] (transition and reward tables) -> [`agent`]
//! (Fig. 3 over a [`qtable`] with the [`policy`]) -> [`run`] (the schedule and the score) -> [`report`]
//! (CSV and JSON bytes). Only the binary touches files.

pub mod agent;
pub mod env;
pub mod error;
pub mod mapgen;
pub mod maze;
pub mod policy;
pub mod qtable;
pub mod report;
pub mod run;
pub mod seed;

pub use error::{ConfigError, Error, MapError};
