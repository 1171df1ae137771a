//! The maze: a grid of walls, floor and landmarks, parsed from the plain-text map format.
//!
//! The format (see `docs/architecture.md`): one grid row per line, `#` wall, `.` floor,
//! `m` landmark. Landmarks are numbered 0, 1, 2, ... in reading order. All rows have the same length;
//! a trailing `\r` and empty trailing lines are accepted. Anything outside the grid counts as wall.
//!
//! Parsing never panics: every way a map can be wrong is a [`MapError`](super::MapError) that names the file, the line
//! and the column, and says what would be right.

use std::collections::VecDeque;

use super::grid::{Cell, Landmark, Pos, Tile};
use super::moves::Move;

/// A parsed, validated maze: rectangular, at least two landmarks, all landmarks mutually reachable.
#[derive(Clone, Debug)]
pub struct Maze {
    width: u32,
    height: u32,
    tiles: Vec<Tile>,
    /// For every grid position, its free cell, or `None` for a wall.
    cell_at: Vec<Option<Cell>>,
    /// For every free cell, its position.
    cell_pos: Vec<Pos>,
    /// For every landmark, its cell.
    landmark_cells: Vec<Cell>,
    /// For every free cell, the landmark on it, if any.
    landmark_at: Vec<Option<Landmark>>,
}

/// A map larger than this many cells is refused before anything is allocated for it.
pub const MAX_GRID_CELLS: u64 = 1 << 26;

impl Maze {
    /// The map's width in tiles.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// The map's height in tiles.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The tile at a position; positions outside the grid are walls.
    pub fn tile(&self, row: i64, col: i64) -> Tile {
        if row < 0 || col < 0 || row >= i64::from(self.height) || col >= i64::from(self.width) {
            return Tile::Wall;
        }
        self.tiles[row as usize * self.width as usize + col as usize]
    }

    /// The free cell at a position, or `None` for a wall or a position outside the grid.
    pub fn cell_at(&self, row: i64, col: i64) -> Option<Cell> {
        if row < 0 || col < 0 || row >= i64::from(self.height) || col >= i64::from(self.width) {
            return None;
        }
        self.cell_at[row as usize * self.width as usize + col as usize]
    }

    /// The number of free cells (floor and landmarks).
    pub fn n_cells(&self) -> usize {
        self.cell_pos.len()
    }

    /// How many landmarks the map has.
    pub fn n_landmarks(&self) -> usize {
        self.landmark_cells.len()
    }

    /// Every free cell, in cell order.
    pub fn cells(&self) -> impl Iterator<Item = Cell> + use<> {
        (0..self.n_cells() as u32).map(Cell)
    }

    /// Every landmark, in the order the map numbers them.
    pub fn landmarks(&self) -> impl Iterator<Item = Landmark> + use<> {
        (0..self.n_landmarks() as u32).map(Landmark)
    }

    /// The row and column of `cell`.
    pub fn pos(&self, cell: Cell) -> Pos {
        self.cell_pos[cell.index()]
    }

    /// The cell of `landmark`.
    pub fn landmark_cell(&self, landmark: Landmark) -> Cell {
        self.landmark_cells[landmark.index()]
    }

    /// The landmark on `cell`, if there is one.
    pub fn landmark_at(&self, cell: Cell) -> Option<Landmark> {
        self.landmark_at[cell.index()]
    }

    /// The unordered landmark pairs `(a, b)`, `a < b`, whose Euclidean distance is at most `max_distance`.
    /// With the paper's 8 on the paper's maze these are the 60 pre-training pairs.
    pub fn near_pairs(&self, max_distance: f64) -> Vec<(Landmark, Landmark)> {
        let mut pairs = Vec::new();
        for a in self.landmarks() {
            for b in self.landmarks().filter(|b| *b > a) {
                let d = self
                    .pos(self.landmark_cell(a))
                    .distance(self.pos(self.landmark_cell(b)));
                if d <= max_distance {
                    pairs.push((a, b));
                }
            }
        }
        pairs
    }

    /// A stable 64-bit fingerprint of the grid (not of the file's bytes: line endings and trailing blank
    /// lines do not change it). Part of every run's seed, so that the same map gives the same runs.
    pub fn fingerprint(&self) -> u64 {
        let mut h = crate::base::hash::Fnv1a::new();
        h.write_u64(u64::from(self.width));
        h.write_u64(u64::from(self.height));
        for t in &self.tiles {
            h.write(&[match t {
                Tile::Wall => b'#',
                Tile::Floor => b'.',
                Tile::Landmark => b'm',
            }]);
        }
        h.finish()
    }

    /// The map in its own text format, one row per line.
    pub fn to_text(&self) -> String {
        let mut out = String::with_capacity((self.width as usize + 1) * self.height as usize);
        for row in 0..i64::from(self.height) {
            for col in 0..i64::from(self.width) {
                out.push(match self.tile(row, col) {
                    Tile::Wall => '#',
                    Tile::Floor => '.',
                    Tile::Landmark => 'm',
                });
            }
            out.push('\n');
        }
        out
    }
}

impl Maze {
    /// The maze of a grid of `width` x `height` tiles in reading order, with its cells and landmarks
    /// numbered. The caller has checked the grid (see `parse`).
    pub(super) fn from_tiles(width: u32, height: u32, tiles: Vec<Tile>) -> Maze {
        let mut cell_at = vec![None; tiles.len()];
        let mut cell_pos = Vec::new();
        let mut landmark_cells = Vec::new();
        let mut landmark_at = Vec::new();
        for (i, t) in tiles.iter().enumerate() {
            if *t == Tile::Wall {
                continue;
            }
            let cell = Cell(cell_pos.len() as u32);
            cell_at[i] = Some(cell);
            cell_pos.push(Pos {
                row: i as u32 / width,
                col: i as u32 % width,
            });
            if *t == Tile::Landmark {
                landmark_at.push(Some(Landmark(landmark_cells.len() as u32)));
                landmark_cells.push(cell);
            } else {
                landmark_at.push(None);
            }
        }
        Maze {
            width,
            height,
            tiles,
            cell_at,
            cell_pos,
            landmark_cells,
            landmark_at,
        }
    }

    /// Which free cells the agent can reach from `start` with the 8 moves (no corner-cutting rule, so
    /// reachability is symmetric).
    pub fn reachable_from(&self, start: Cell) -> Vec<bool> {
        let mut seen = vec![false; self.n_cells()];
        let mut queue = VecDeque::from([start]);
        seen[start.index()] = true;
        while let Some(c) = queue.pop_front() {
            let p = self.pos(c);
            for m in Move::ALL {
                let (dr, dc) = m.delta();
                if let Some(n) = self.cell_at(i64::from(p.row) + dr, i64::from(p.col) + dc)
                    && !seen[n.index()]
                {
                    seen[n.index()] = true;
                    queue.push_back(n);
                }
            }
        }
        seen
    }
}
