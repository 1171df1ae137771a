//! Probes of trained agents: the only studies that run the agent itself rather than read a sweep's
//! files.
//!
//! - `route`: a trained agent's greedy route, with the subroutine calls it makes on the way.
//! - `landmark_use`: which landmarks an agent calls as subgoals, as a heat map over the maze.
//! - `throughput`: real steps per second of the kernel, the reference and the baselines
//!   (`rgoal throughput`).

pub(crate) mod landmark_use;
pub mod route;
pub mod throughput;
