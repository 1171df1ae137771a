//! The Q table: one flat contiguous `f32` array indexed by (s, g, action).
//!
//! A row is the action values of one augmented state (s, g). Its first 8 columns are the primitive moves
//! ([`Move`]); on a landmark cell the row goes on with one column per call C_m, m = 0..L.
//! Calls from a cell that is not a landmark are -inf forever (the spec's mask), so they are not stored at
//! all: such rows are 8 wide. Rows are contiguous and laid out cell-major, then subgoal, so the row of
//! (s, g) starts at `start[s] + g * width(s)`. On the paper's maze this is 243 KB per agent instead of the
//! 737 KB of a rectangular (s, g, 8 + L) array.

use rand_xoshiro::Xoshiro256PlusPlus;

use crate::base::rng::uniform_f32;
use crate::world::{Cell, Env, Landmark, Maze, Move, N_MOVES};

/// An augmented action: a primitive move, a call of the subroutine of a landmark, or the implicit return.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum Action {
    Move(Move),
    Call(Landmark),
    /// Taken when s == g: pop the stack. Its Q value is 0 by definition and it is never updated.
    Ret,
}

impl Action {
    /// The action in column `col` of a Q-table row.
    pub fn from_column(col: usize) -> Action {
        if col < N_MOVES {
            Action::Move(Move::from_index(col))
        } else {
            Action::Call(Landmark((col - N_MOVES) as u32))
        }
    }

    /// The column of this action in a Q-table row; `None` for RET, which has no column.
    pub fn column(self) -> Option<usize> {
        match self {
            Action::Move(m) => Some(m.index()),
            Action::Call(l) => Some(N_MOVES + l.index()),
            Action::Ret => None,
        }
    }
}

/// How the table is initialised: Q(s, g, a) = `value` - `noise` * U[0, 1) wherever s != g, 0 where s == g.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct QInit {
    /// The paper's -50.
    pub value: f32,
    /// The width of the uniform noise subtracted from `value`: the authors' 0.01.
    pub noise: f32,
}

impl QInit {
    /// The initial values of one row, in the order the table's rows are initialised (cell, then
    /// subgoal): 0 if the row's cell is its subgoal's, else the value less the noise, one draw from `rng`
    /// per entry (none if `noise` is 0). The reference table and the kernel both call it, row by row in
    /// that order, so that their tables hold the same values from the same draws.
    #[inline]
    pub fn fill_row(&self, at_subgoal: bool, row: &mut [f32], rng: &mut Xoshiro256PlusPlus) {
        if at_subgoal {
            row.fill(0.0);
        } else if self.noise == 0.0 {
            row.fill(self.value);
        } else {
            for v in row {
                *v = self.value - self.noise * uniform_f32(rng);
            }
        }
    }
}

impl Default for QInit {
    fn default() -> Self {
        QInit {
            value: -50.0,
            noise: 0.01,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct QTable {
    n_landmarks: usize,
    /// Per cell: the offset of row (cell, landmark 0).
    start: Vec<usize>,
    /// Per cell: the row width, 8 or 8 + L.
    width: Vec<u32>,
    values: Vec<f32>,
}

impl QTable {
    /// The number of `f32` entries the table of `maze` has; lets a caller refuse a map whose table would
    /// not fit in memory before allocating it.
    pub fn entries_for(maze: &Maze) -> u64 {
        let l = maze.n_landmarks() as u64;
        let n = maze.n_cells() as u64;
        n * l * N_MOVES as u64 + l * l * l
    }

    /// The table's size in bytes for `maze` (values only; the per-cell index adds 16 bytes per cell).
    pub fn bytes_for(maze: &Maze) -> u64 {
        Self::entries_for(maze) * std::mem::size_of::<f32>() as u64
    }

    /// A freshly initialised table. The noise is drawn from `rng` in memory order (cell, subgoal, column),
    /// one draw per entry that gets noise, and none if `init.noise` is 0.
    pub fn new(env: &Env, init: QInit, rng: &mut Xoshiro256PlusPlus) -> QTable {
        let maze = env.maze();
        let l = maze.n_landmarks();
        let mut start = Vec::with_capacity(maze.n_cells());
        let mut width = Vec::with_capacity(maze.n_cells());
        let mut offset = 0usize;
        for cell in maze.cells() {
            let w = if maze.landmark_at(cell).is_some() {
                N_MOVES + l
            } else {
                N_MOVES
            };
            start.push(offset);
            width.push(w as u32);
            offset += w * l;
        }
        let mut values = vec![0.0f32; offset];
        for cell in maze.cells() {
            let w = width[cell.index()] as usize;
            for g in maze.landmarks() {
                let at = start[cell.index()] + g.index() * w;
                init.fill_row(maze.landmark_cell(g) == cell, &mut values[at..at + w], rng);
            }
        }
        debug_assert_eq!(values.len() as u64, Self::entries_for(maze));
        QTable {
            n_landmarks: l,
            start,
            width,
            values,
        }
    }

    pub fn n_landmarks(&self) -> usize {
        self.n_landmarks
    }

    #[inline]
    fn offset(&self, s: Cell, g: Landmark) -> (usize, usize) {
        let w = self.width[s.index()] as usize;
        (self.start[s.index()] + g.index() * w, w)
    }

    /// The row of (s, g): 8 move values, then on a landmark cell one value per call.
    #[inline]
    pub fn row(&self, s: Cell, g: Landmark) -> &[f32] {
        let (o, w) = self.offset(s, g);
        &self.values[o..o + w]
    }

    #[inline]
    pub fn row_mut(&mut self, s: Cell, g: Landmark) -> &mut [f32] {
        let (o, w) = self.offset(s, g);
        &mut self.values[o..o + w]
    }

    /// Q(s, g, a). RET is 0; a call from a cell that is not a landmark is -inf (it is masked).
    #[inline]
    pub fn get(&self, s: Cell, g: Landmark, a: Action) -> f32 {
        match a.column() {
            None => 0.0,
            Some(c) => self.row(s, g).get(c).copied().unwrap_or(f32::NEG_INFINITY),
        }
    }

    /// Sets Q(s, g, a). Only stored entries can be set: RET and masked calls cannot.
    #[inline]
    pub fn set(&mut self, s: Cell, g: Landmark, a: Action, value: f32) {
        let c = a.column().expect("RET has no Q entry");
        self.row_mut(s, g)[c] = value;
    }

    /// All stored values, in memory order.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// The size of the stored values in bytes.
    pub fn bytes(&self) -> usize {
        self.values.len() * std::mem::size_of::<f32>()
    }
}
