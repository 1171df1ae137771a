//! Refusing a map whose Q tables would not fit in memory, before any is allocated: without this, a
//! huge map would be met by the allocator's abort instead of a message.

use std::path::{Path, PathBuf};

use crate::kernel::Kernel;
use crate::world::Maze;

/// The Q tables of a map would not fit in the memory the system has available.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{}: the Q table and its weights would need {} per agent ({cells} free cells x {landmarks} landmarks), and {agents} agent(s) \
     run at once: {} in all, but this machine has {} available; use a map with fewer free cells or \
     landmarks, or fewer --threads",
    file.display(), bytes(*per_agent), bytes(per_agent.saturating_mul(*agents)), bytes(*available)
)]
pub struct MemoryError {
    pub file: PathBuf,
    pub cells: usize,
    pub landmarks: usize,
    pub per_agent: u64,
    pub agents: u64,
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

/// Refuses `maze` (read from `file`) before any Q table is allocated if `agents` tables of it, plus its
/// transition tables, would not fit in `available` bytes (the system's free memory, when it is known).
/// Without this, a huge map would be met by the allocator's abort instead of a message.
pub fn check_memory(maze: &Maze, file: &Path, agents: u64, available: Option<u64>) -> Result<(), MemoryError> {
    let per_agent = Kernel::bytes_for(maze);
    // The transition and reward tables, shared by all agents: 8 moves x (a cell and an f32) per cell.
    let env_bytes = maze.n_cells() as u64 * 8 * 8;
    let need = per_agent.saturating_mul(agents.max(1)).saturating_add(env_bytes);
    let limit = available.unwrap_or(isize::MAX as u64).min(isize::MAX as u64);
    if need <= limit {
        return Ok(());
    }
    Err(MemoryError {
        file: file.to_path_buf(),
        cells: maze.n_cells(),
        landmarks: maze.n_landmarks(),
        per_agent,
        agents: agents.max(1),
        available: limit,
    })
}
