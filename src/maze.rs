//! The maze: a grid of walls, floor and landmarks, parsed from the plain-text map format.
//!
//! The format (see the README and `../shared/spec.md`): one grid row per line, `#` wall, `.` floor,
//! `m` landmark. Landmarks are numbered 0, 1, 2, ... in reading order. All rows have the same length;
//! a trailing `\r` and empty trailing lines are accepted. Anything outside the grid counts as wall.
//!
//! Parsing never panics: every way a map can be wrong is a [`MapError`] that names the file, the line
//! and the column, and says what would be right.

use std::collections::VecDeque;
use std::fmt;
use std::path::Path;

use crate::error::{MapError, MapErrorKind};

/// A position on the grid, zero-based. Rows grow downwards, columns to the right.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Pos {
    pub row: u32,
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
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A landmark: a free cell that may be a start, a goal and a subgoal. Numbered in reading order.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Landmark(pub u32);

impl Landmark {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One tile of the grid as written in the map file.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Tile {
    Wall,
    Floor,
    Landmark,
}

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
    /// Reads and parses a map file. The error names `path`.
    pub fn load(path: &Path) -> Result<Maze, MapError> {
        let at_file = |kind| MapError {
            file: path.to_path_buf(),
            line: None,
            column: None,
            kind,
        };
        let meta = std::fs::metadata(path).map_err(|e| at_file(MapErrorKind::Unreadable(e.to_string())))?;
        if meta.is_dir() {
            return Err(at_file(MapErrorKind::IsDirectory));
        }
        // A map file is a few kilobytes of text; refuse absurd sizes before reading them into memory.
        if meta.len() > 4 * MAX_GRID_CELLS {
            return Err(at_file(MapErrorKind::TooLarge {
                cells: meta.len(),
                limit: MAX_GRID_CELLS,
            }));
        }
        let bytes = std::fs::read(path).map_err(|e| at_file(MapErrorKind::Unreadable(e.to_string())))?;
        Maze::parse_bytes(&bytes, path)
    }

    /// Parses map text held in memory. `file` is used only to name the source in errors.
    pub fn parse(text: &str, file: &Path) -> Result<Maze, MapError> {
        Maze::parse_bytes(text.as_bytes(), file)
    }

    /// Parses raw map bytes: refuses binary files and invalid UTF-8 with the position of the first bad
    /// byte, then parses the text.
    pub fn parse_bytes(bytes: &[u8], file: &Path) -> Result<Maze, MapError> {
        let err = |line: usize, column: usize, kind| MapError {
            file: file.to_path_buf(),
            line: Some(line),
            column: Some(column),
            kind,
        };
        if let Some(i) = bytes.iter().position(|&b| b == 0) {
            let (line, column) = line_col(bytes, i);
            return Err(err(line, column, MapErrorKind::Binary));
        }
        let text = match std::str::from_utf8(bytes) {
            Ok(t) => t,
            Err(e) => {
                let (line, column) = line_col(bytes, e.valid_up_to());
                return Err(err(line, column, MapErrorKind::NotUtf8));
            }
        };
        parse_text(text, file)
    }

    pub fn width(&self) -> u32 {
        self.width
    }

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

    pub fn n_landmarks(&self) -> usize {
        self.landmark_cells.len()
    }

    pub fn cells(&self) -> impl Iterator<Item = Cell> + use<> {
        (0..self.n_cells() as u32).map(Cell)
    }

    pub fn landmarks(&self) -> impl Iterator<Item = Landmark> + use<> {
        (0..self.n_landmarks() as u32).map(Landmark)
    }

    pub fn pos(&self, cell: Cell) -> Pos {
        self.cell_pos[cell.index()]
    }

    pub fn landmark_cell(&self, landmark: Landmark) -> Cell {
        self.landmark_cells[landmark.index()]
    }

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
        let mut h = crate::seed::Fnv1a::new();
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

/// The 1-based line and column of byte offset `i` (columns count characters of the valid prefix of the
/// line, so a bad byte is pointed at where an editor would show it).
fn line_col(bytes: &[u8], i: usize) -> (usize, usize) {
    let before = &bytes[..i];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let line_start = before.iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1);
    let column = String::from_utf8_lossy(&before[line_start..]).chars().count() + 1;
    (line, column)
}

fn parse_text(text: &str, file: &Path) -> Result<Maze, MapError> {
    let err = |line: usize, column: usize, kind| MapError {
        file: file.to_path_buf(),
        line: Some(line),
        column: Some(column),
        kind,
    };
    let mut rows: Vec<&str> = text.split('\n').map(|l| l.strip_suffix('\r').unwrap_or(l)).collect();
    while rows.last().is_some_and(|r| r.is_empty()) {
        rows.pop();
    }
    if rows.is_empty() {
        return Err(err(1, 1, MapErrorKind::Empty));
    }
    let width = rows[0].chars().count();
    if width == 0 {
        return Err(err(1, 1, MapErrorKind::Empty));
    }
    let height = rows.len();
    if (width as u64).saturating_mul(height as u64) > MAX_GRID_CELLS {
        return Err(err(
            1,
            1,
            MapErrorKind::TooLarge {
                cells: width as u64 * height as u64,
                limit: MAX_GRID_CELLS,
            },
        ));
    }
    let mut tiles = Vec::with_capacity(width * height);
    for (r, row) in rows.iter().enumerate() {
        let mut n = 0;
        for (c, ch) in row.chars().enumerate() {
            if c >= width {
                return Err(err(
                    r + 1,
                    c + 1,
                    MapErrorKind::Ragged {
                        expected: width,
                        found: row.chars().count(),
                    },
                ));
            }
            tiles.push(match ch {
                '#' => Tile::Wall,
                '.' => Tile::Floor,
                'm' => Tile::Landmark,
                other => return Err(err(r + 1, c + 1, MapErrorKind::UnknownChar(other))),
            });
            n += 1;
        }
        if n < width {
            return Err(err(
                r + 1,
                n + 1,
                MapErrorKind::Ragged {
                    expected: width,
                    found: n,
                },
            ));
        }
    }

    let mut cell_at = vec![None; width * height];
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
            row: (i / width) as u32,
            col: (i % width) as u32,
        });
        if *t == Tile::Landmark {
            landmark_at.push(Some(Landmark(landmark_cells.len() as u32)));
            landmark_cells.push(cell);
        } else {
            landmark_at.push(None);
        }
    }
    let maze = Maze {
        width: width as u32,
        height: height as u32,
        tiles,
        cell_at,
        cell_pos,
        landmark_cells,
        landmark_at,
    };

    if maze.n_landmarks() < 2 {
        let (line, column) = maze.landmark_cells.first().map_or((1, 1), |&c| {
            (maze.pos(c).row as usize + 1, maze.pos(c).col as usize + 1)
        });
        return Err(err(line, column, MapErrorKind::TooFewLandmarks(maze.n_landmarks())));
    }
    let reached = maze.reachable_from(maze.landmark_cell(Landmark(0)));
    if let Some(lost) = maze.landmarks().find(|&l| !reached[maze.landmark_cell(l).index()]) {
        let p = maze.pos(maze.landmark_cell(lost));
        let p0 = maze.pos(maze.landmark_cell(Landmark(0)));
        return Err(err(
            p.row as usize + 1,
            p.col as usize + 1,
            MapErrorKind::Unreachable {
                landmark: lost.0,
                from: 0,
                from_pos: p0.to_string(),
            },
        ));
    }
    Ok(maze)
}

impl Maze {
    /// Which free cells the agent can reach from `start` with the 8 moves (no corner-cutting rule, so
    /// reachability is symmetric).
    pub fn reachable_from(&self, start: Cell) -> Vec<bool> {
        let mut seen = vec![false; self.n_cells()];
        let mut queue = VecDeque::from([start]);
        seen[start.index()] = true;
        while let Some(c) = queue.pop_front() {
            let p = self.pos(c);
            for m in crate::env::Move::ALL {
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
