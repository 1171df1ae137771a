//! The grid's vocabulary: a position, a free cell, a landmark, a tile. Each is its own type, so that a
//! landmark number cannot be passed where a cell number is meant.

use std::fmt;

/// A position on the grid, zero-based. Rows grow downwards, columns to the right.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Pos {
    /// 0-based row.
    pub row: u32,
    /// 0-based column.
    pub col: u32,
}

impl Pos {
    /// The Euclidean distance between two positions, in cells.
    pub fn distance(self, other: Pos) -> f64 {
        let dr = f64::from(self.row) - f64::from(other.row);
        let dc = f64::from(self.col) - f64::from(other.col);
        (dr * dr + dc * dc).sqrt()
    }
}

impl fmt::Display for Pos {
    /// Positions are shown one-based as `line:column`, the way the map file is addressed.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.row + 1, self.col + 1)
    }
}

/// A free (floor or landmark) cell, numbered densely in reading order over the free cells only.
///
/// The Q table and the transition tables are indexed by `Cell`, so walls cost no memory.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Cell(pub u32);

impl Cell {
    /// The cell's number, as an index into per-cell tables.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A landmark: a free cell that may be a start, a goal and a subgoal. Numbered in reading order.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Landmark(pub u32);

impl Landmark {
    /// The landmark's number, as an index into per-landmark tables.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One tile of the grid as written in the map file.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Tile {
    /// `#`: no state.
    Wall,
    /// `.`: a free cell.
    Floor,
    /// `m`: a free cell that is a landmark.
    Landmark,
}
