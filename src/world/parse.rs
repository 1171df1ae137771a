//! The map text format, line by line: every way a map can be wrong is a [`MapError`] with its line and
//! column.

use std::path::Path;

use super::grid::{Landmark, Tile};
use super::map_error::{MapError, MapErrorKind};
use super::maze::{MAX_GRID_CELLS, Maze};
use crate::base::fs::read_input;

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
        // Only a regular file is read, and only up to the limit: a FIFO or a device is refused at once.
        let bytes =
            read_input(path, 4 * MAX_GRID_CELLS, "a map").map_err(|e| at_file(MapErrorKind::Unreadable(e.reason())))?;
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
        // Blank lines before the rows: the map is not empty, it starts late.
        let blank = rows.iter().take_while(|r| r.is_empty()).count();
        return Err(err(1, 1, MapErrorKind::LeadingBlankLines(blank)));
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

    let maze = Maze::from_tiles(width as u32, height as u32, tiles);

    if maze.n_landmarks() < 2 {
        let (line, column) = maze
            .landmarks()
            .next()
            .map(|l| maze.landmark_cell(l))
            .map_or((1, 1), |c| (maze.pos(c).row as usize + 1, maze.pos(c).col as usize + 1));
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
