//! rgoal: the RGoal architecture (Ichisugi et al., ICANN 2019) — hierarchical reinforcement learning with
//! unlimited recursive subroutine calls — as a benchmark harness.
//!
//! Data flows one way: [`maze`] (a parsed map) -> [`env`](mod@env) (transition and reward tables) -> [`agent`]
//! (Fig. 3 over a [`qtable`] with the [`policy`]) -> [`run`] (the schedule and the score) -> [`report`]
//! (CSV and JSON bytes), and for many runs [`sweep`] (a grid of seeded runs in parallel, its journal and
//! its CSV files). Only the command layer and the sweep driver touch files. Beside the paper's agent,
//! [`variant`] holds the switches of the authors' code (stackless, epsilon-greedy, Q-learning targets,
//! the max V, starts anywhere) and beta schedules, and [`landmark_use`] counts which subroutines an agent
//! shares.

pub mod agent;
pub mod env;
pub mod error;
pub mod figures;
pub mod interrupt;
pub mod kernel;
pub mod landmark_use;
pub mod mapgen;
pub mod maze;
pub mod param;
pub mod paths;
pub mod plot;
pub mod policy;
pub mod qtable;
pub mod record;
pub mod report;
pub mod reproduce;
pub mod route;
pub mod run;
pub mod seed;
pub mod sweep;
pub mod sys;
pub mod throughput;
pub mod variant;

pub use error::{ConfigError, Error, MapError};
