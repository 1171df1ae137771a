//! The environment: the 8 moves on a maze and their rewards, precomputed once per map as flat tables
//! over the free cells, so that a real step is two loads.

use crate::maze::{Cell, Landmark, Maze};

/// One of the 8 primitive moves. The discriminant is the move's column in a Q-table row.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Move {
    E = 0,
    S = 1,
    W = 2,
    N = 3,
    SE = 4,
    SW = 5,
    NW = 6,
    NE = 7,
}

/// The number of primitive moves, the width of a Q-table row on a cell that is not a landmark.
pub const N_MOVES: usize = 8;

/// The reward of a diagonal move that succeeds: -sqrt(2), the paper's value, in f32.
pub const DIAGONAL_REWARD: f32 = -std::f32::consts::SQRT_2;
/// The reward of a straight move, and of any move into a wall (the agent stays where it is).
pub const STRAIGHT_REWARD: f32 = -1.0;

impl Move {
    pub const ALL: [Move; N_MOVES] = [
        Move::E,
        Move::S,
        Move::W,
        Move::N,
        Move::SE,
        Move::SW,
        Move::NW,
        Move::NE,
    ];

    /// The move with column `i` of a Q-table row; `i` must be below [`N_MOVES`].
    pub fn from_index(i: usize) -> Move {
        Move::ALL[i]
    }

    pub fn index(self) -> usize {
        self as usize
    }

    /// (row delta, column delta).
    pub fn delta(self) -> (i64, i64) {
        match self {
            Move::E => (0, 1),
            Move::S => (1, 0),
            Move::W => (0, -1),
            Move::N => (-1, 0),
            Move::SE => (1, 1),
            Move::SW => (1, -1),
            Move::NW => (-1, -1),
            Move::NE => (-1, 1),
        }
    }

    pub fn is_diagonal(self) -> bool {
        let (dr, dc) = self.delta();
        dr != 0 && dc != 0
    }
}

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
