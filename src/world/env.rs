//! The environment: the 8 moves on a maze and their rewards, precomputed once per map as flat tables
//! over the free cells, so that a real step is two loads.

use super::grid::{Cell, Landmark};
use super::maze::Maze;
use super::moves::{DIAGONAL_REWARD, Move, N_MOVES, STRAIGHT_REWARD};

/// The maze with its transition and reward tables. Immutable and shared by every agent on the map.
#[derive(Clone, Debug)]
pub struct Env {
    maze: Maze,
    /// `next[cell * 8 + move]`: the cell after the move (the same cell after a wall hit).
    next: Vec<Cell>,
    /// `reward[cell * 8 + move]`: the move's reward.
    reward: Vec<f32>,
}

impl Env {
    pub fn new(maze: Maze) -> Env {
        let n = maze.n_cells();
        let mut next = Vec::with_capacity(n * N_MOVES);
        let mut reward = Vec::with_capacity(n * N_MOVES);
        for cell in maze.cells() {
            let p = maze.pos(cell);
            for m in Move::ALL {
                let (dr, dc) = m.delta();
                match maze.cell_at(i64::from(p.row) + dr, i64::from(p.col) + dc) {
                    Some(to) => {
                        next.push(to);
                        reward.push(if m.is_diagonal() {
                            DIAGONAL_REWARD
                        } else {
                            STRAIGHT_REWARD
                        });
                    }
                    None => {
                        next.push(cell);
                        reward.push(STRAIGHT_REWARD);
                    }
                }
            }
        }
        Env { maze, next, reward }
    }

    pub fn maze(&self) -> &Maze {
        &self.maze
    }

    pub fn n_cells(&self) -> usize {
        self.maze.n_cells()
    }

    pub fn n_landmarks(&self) -> usize {
        self.maze.n_landmarks()
    }

    /// Takes move `m` from `cell`: the next cell and the reward.
    #[inline]
    pub fn step(&self, cell: Cell, m: Move) -> (Cell, f32) {
        let i = cell.index() * N_MOVES + m.index();
        (self.next[i], self.reward[i])
    }

    #[inline]
    pub fn landmark_cell(&self, l: Landmark) -> Cell {
        self.maze.landmark_cell(l)
    }

    #[inline]
    pub fn landmark_at(&self, c: Cell) -> Option<Landmark> {
        self.maze.landmark_at(c)
    }
}
