//! The Q table: one flat contiguous `f32` array indexed by (s, g, action).
//!
//! A row is the action values of one augmented state (s, g). Its first 8 columns are the primitive moves
//! ([`Move`]); on a landmark cell the row goes on with one column per call C_m, m = 0..L.
//! Calls from a cell that is not a landmark are -inf forever (the spec's mask), so they are not stored at
//! all: such rows are 8 wide. Rows are contiguous and laid out cell-major, then subgoal, so the row of
//! (s, g) starts at `start[s] + g * width(s)`. On the paper's maze this is 243 KB per agent instead of the
//! 737 KB of a rectangular (s, g, 8 + L) array.

use rand_xoshiro::Xoshiro256PlusPlus;

use crate::base::counter::CounterStream;
use crate::world::{Cell, Env, Landmark, Maze, Move, N_MOVES};

/// An augmented action: a primitive move, a call of the subroutine of a landmark, or the implicit return.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum Action {
    /// One of the 8 moves.
    Move(Move),
    /// A call of the subroutine that reaches this landmark.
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
///
/// The U of each entry is the number at the entry's position ([`EntryNumbers`]) in a counter-based stream
/// whose key is one draw from the run's stream (`CounterStream`), so that the reference table and the
/// kernel's, laid out differently, hold the same values, and the kernel fills its arrays in bulk.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct QInit {
    /// The paper's -50.
    pub value: f32,
    /// The width of the uniform noise subtracted from `value`: the authors' 0.01.
    pub noise: f32,
}

impl QInit {
    /// The initial values of the entries at positions `first..first + out.len()` of the stream `noise`,
    /// none of which is on a row where s == g (those are 0: the caller writes them).
    #[inline]
    pub fn fill(&self, noise: CounterStream, first: u64, out: &mut [f32]) {
        if self.noise == 0.0 {
            out.fill(self.value);
        } else {
            noise.fill_below(first, self.value, self.noise, out);
        }
    }
}

/// The position of each table entry in the stream of initial noise: the moves of every (s, g) first,
/// `(s * L + g) * 8 + move`, then the calls of every landmark cell's rows,
/// `cells * L * 8 + (landmark(s) * L + g) * L + m`. It is the order of the kernel's two arrays, so the
/// kernel fills each in one pass; the reference table, whose rows hold a cell's moves and calls together,
/// fills each row in two pieces.
#[derive(Copy, Clone, Debug)]
pub struct EntryNumbers {
    cells: u64,
    landmarks: u64,
}

impl EntryNumbers {
    /// The numbering of the tables of `maze`.
    pub fn of(maze: &Maze) -> EntryNumbers {
        EntryNumbers {
            cells: maze.n_cells() as u64,
            landmarks: maze.n_landmarks() as u64,
        }
    }

    /// The position of Q(s, g, move 0); move m is m further.
    #[inline]
    pub fn moves(self, s: Cell, g: Landmark) -> u64 {
        (u64::from(s.0) * self.landmarks + u64::from(g.0)) * N_MOVES as u64
    }

    /// The position of Q(s, g, C_0) where s is the cell of `landmark`; C_m is m further.
    #[inline]
    pub fn calls(self, landmark: Landmark, g: Landmark) -> u64 {
        self.cells * self.landmarks * N_MOVES as u64
            + (u64::from(landmark.0) * self.landmarks + u64::from(g.0)) * self.landmarks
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

/// The reference agent's Q table: one flat, contiguous array indexed by (s, g, action), a row per pair
/// (s, g) of its 8 moves and, where s is a landmark, a call per landmark.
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

    /// A freshly initialised table ([`QInit`]). It takes one draw from `rng`, the key of its noise.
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
        let (noise, numbers) = (CounterStream::draw(rng), EntryNumbers::of(maze));
        for cell in maze.cells() {
            let w = width[cell.index()] as usize;
            for g in maze.landmarks() {
                if maze.landmark_cell(g) == cell {
                    continue;
                }
                let at = start[cell.index()] + g.index() * w;
                let (moves, calls) = values[at..at + w].split_at_mut(N_MOVES);
                init.fill(noise, numbers.moves(cell, g), moves);
                if let Some(lm) = maze.landmark_at(cell) {
                    init.fill(noise, numbers.calls(lm, g), calls);
                }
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

    /// How many landmarks (so subgoals) the table has rows for.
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

    /// The row (s, g) to write: its 8 moves, then (where s is a landmark) a call per landmark.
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
