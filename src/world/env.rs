//! The environment: the 8 moves on a maze and their rewards, precomputed once per map as flat tables
//! over the free cells, so that a real step is two loads.

use super::grid::{Cell, Landmark};
use super::maze::Maze;
use super::moves::{DIAGONAL_REWARD, Move, N_MOVES, STRAIGHT_REWARD};

/// The maze with its transition and reward tables. Immutable and shared by every agent on the map: the
/// kernel's agents borrow its tables rather than build their own.
#[derive(Clone, Debug)]
pub struct Env {
    maze: Maze,
    /// `steps[cell * 8 + move]`: the cell after the move (the same cell after a wall hit) and the move's
    /// reward, packed together so that a move is one load.
    steps: Vec<(u32, f32)>,
    /// Per cell: its landmark's index, or [`NO_LANDMARK`].
    landmark_of: Vec<u32>,
    /// Per landmark: its cell's index.
    cell_of: Vec<u32>,
}

/// The landmark index of a cell that holds none, in [`Env::landmark_codes`].
pub(crate) const NO_LANDMARK: u32 = u32::MAX;

impl Env {
    /// The environment of `maze`: its transition and reward tables, built once and shared by every agent.
    pub fn new(maze: Maze) -> Env {
        let mut steps = Vec::with_capacity(maze.n_cells() * N_MOVES);
        for cell in maze.cells() {
            let p = maze.pos(cell);
            for m in Move::ALL {
                let (dr, dc) = m.delta();
                steps.push(match maze.cell_at(i64::from(p.row) + dr, i64::from(p.col) + dc) {
                    Some(to) if m.is_diagonal() => (to.0, DIAGONAL_REWARD),
                    Some(to) => (to.0, STRAIGHT_REWARD),
                    None => (cell.0, STRAIGHT_REWARD),
                });
            }
        }
        let landmark_of = maze
            .cells()
            .map(|c| maze.landmark_at(c).map_or(NO_LANDMARK, |l| l.0))
            .collect();
        let cell_of = maze.landmarks().map(|l| maze.landmark_cell(l).0).collect();
        Env {
            maze,
            steps,
            landmark_of,
            cell_of,
        }
    }

    /// `[cell * 8 + move]`: the next cell's index and the reward of every move from every cell.
    pub(crate) fn step_table(&self) -> &[(u32, f32)] {
        &self.steps
    }

    /// Per cell: its landmark's index, or [`NO_LANDMARK`].
    pub(crate) fn landmark_codes(&self) -> &[u32] {
        &self.landmark_of
    }

    /// Per landmark: its cell's index.
    pub(crate) fn landmark_cells(&self) -> &[u32] {
        &self.cell_of
    }

    /// The maze this environment is of.
    pub fn maze(&self) -> &Maze {
        &self.maze
    }

    /// How many free cells (states) the maze has.
    pub fn n_cells(&self) -> usize {
        self.maze.n_cells()
    }

    /// How many landmarks (subgoals) the maze has.
    pub fn n_landmarks(&self) -> usize {
        self.maze.n_landmarks()
    }

    /// Takes move `m` from `cell`: the next cell and the reward.
    #[inline]
    pub fn step(&self, cell: Cell, m: Move) -> (Cell, f32) {
        let (next, reward) = self.steps[cell.index() * N_MOVES + m.index()];
        (Cell(next), reward)
    }

    /// The cell of landmark `l`.
    #[inline]
    pub fn landmark_cell(&self, l: Landmark) -> Cell {
        self.maze.landmark_cell(l)
    }

    /// The landmark on cell `c`, if there is one.
    #[inline]
    pub fn landmark_at(&self, c: Cell) -> Option<Landmark> {
        self.maze.landmark_at(c)
    }
}
