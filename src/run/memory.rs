//! Refusing a map whose Q tables would not fit in memory, before any is allocated: without this, a
//! huge map would be met by the allocator's abort instead of a message.

use std::path::{Path, PathBuf};

use crate::agent::Method;
use crate::kernel::Kernel;
use crate::world::Maze;

/// The Q tables of a map would not fit in the memory the system has available.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{}: the agents' tables would need {} ({cells} free cells x {landmarks} landmarks, {agents} agent(s) at once: \
     {} per agent for its Q table and weights, plus the map's own tables), but \
     this machine has {} available; use a map with fewer free cells or landmarks, or fewer --threads",
    file.display(), bytes(*need), bytes(*per_agent), bytes(*available)
)]
#[non_exhaustive]
pub struct MemoryError {
    /// The map's file.
    pub file: PathBuf,
    /// The map's free cells.
    pub cells: usize,
    /// The map's landmarks.
    pub landmarks: usize,
    /// The bytes one agent's tables take.
    pub per_agent: u64,
    /// Every table of the agents and the map together.
    pub need: u64,
    /// The agents that would hold tables at once.
    pub agents: u64,
    /// The bytes the system has available.
    pub available: u64,
}

/// A byte count for people: GiB with one decimal, or MiB below 1 GiB.
fn bytes(n: u64) -> String {
    if n >= 1 << 30 {
        format!("{:.1} GiB", n as f64 / (1u64 << 30) as f64)
    } else {
        format!("{:.1} MiB", n as f64 / (1u64 << 20) as f64)
    }
}

/// The bytes one agent's tables on `maze` take: for RGoal the kernel's Q values and the landmark rows'
/// weights, for a baseline its tables and model (`crate::baseline::bytes_for`).
pub fn agent_bytes(maze: &Maze, method: Method) -> u64 {
    match method {
        Method::Rgoal => Kernel::bytes_for(maze),
        m => crate::baseline::bytes_for(m, maze),
    }
}

/// The bytes that `agents` kernel agents on `maze` take at once, as they are built and run, besides the
/// maze itself (already in memory when this is asked), counted table by table, because a check that
/// counted only the Q values let a 5000 x 5000 map through at 1.1 GiB that then took 5.4 GB:
///
/// - per agent, the kernel's tables: its Q values and weights (`Kernel::bytes_for`). An agent builds
///   them in place, and a thread keeps a finished batch's tables for its next batch (`kernel/spare.rs`)
///   instead of holding both at once;
/// - once, the environment's tables, shared by every agent on the map: the transitions and rewards
///   (8 moves x a cell and an f32 per cell), the kernel's step table (the same again) and the landmark of
///   each cell (4 bytes per cell).
///
/// A baseline's agent counts its own tables instead ([`agent_bytes`]).
pub fn memory_need(maze: &Maze, agents: u64, method: Method) -> u64 {
    let cells = maze.n_cells() as u64;
    let agents = agents.max(1);
    let env_bytes = cells.saturating_mul(2 * 8 * 8 + 4);
    agent_bytes(maze, method)
        .saturating_mul(agents)
        .saturating_add(env_bytes)
}

/// Refuses `maze` (read from `file`) before any Q table is allocated if `agents` agents of `method` on
/// it, with every table they need ([`memory_need`]), would not fit in `available` bytes (the system's
/// free memory, when it is known). Without this, a huge map would be met by the allocator's abort
/// instead of a message.
pub fn check_memory(
    maze: &Maze,
    file: &Path,
    agents: u64,
    available: Option<u64>,
    method: Method,
) -> Result<(), MemoryError> {
    let need = memory_need(maze, agents, method);
    let limit = available.unwrap_or(isize::MAX as u64).min(isize::MAX as u64);
    if need <= limit {
        return Ok(());
    }
    Err(MemoryError {
        file: file.to_path_buf(),
        cells: maze.n_cells(),
        landmarks: maze.n_landmarks(),
        per_agent: agent_bytes(maze, method),
        need,
        agents: agents.max(1),
        available: limit,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The memory check once counted RGoal's kernel tables for every run, so that a MAXQ sweep (two
    /// tables per agent) could pass it and then not fit: each method counts its own.
    #[test]
    fn each_method_is_checked_against_its_own_tables() {
        let maze = Maze::parse(
            "#########\n#m.m...m#\n#.......#\n#m.....m#\n#########\n",
            Path::new("t.txt"),
        )
        .unwrap();
        let rgoal = agent_bytes(&maze, Method::Rgoal);
        let maxq = agent_bytes(&maze, Method::Maxq);
        assert!(maxq > rgoal, "{maxq} <= {rgoal}");
        let between = memory_need(&maze, 4, Method::Rgoal) + 1;
        assert!(check_memory(&maze, Path::new("t.txt"), 4, Some(between), Method::Rgoal).is_ok());
        let e = check_memory(&maze, Path::new("t.txt"), 4, Some(between), Method::Maxq).unwrap_err();
        assert_eq!(e.per_agent, maxq);
    }
}
