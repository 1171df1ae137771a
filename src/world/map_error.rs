//! A map that cannot be used: the file, the line and the column that show why, and what would be right,
//! so that a user can fix the map without reading the source.

use std::fmt;
use std::path::PathBuf;

use thiserror::Error;

/// A map that cannot be used, with the place in the file that shows why.
#[derive(Debug, Clone, PartialEq)]
pub struct MapError {
    pub file: PathBuf,
    /// 1-based line, when the problem has a place in the file.
    pub line: Option<usize>,
    /// 1-based column (in characters), when the problem has a place in the file.
    pub column: Option<usize>,
    pub kind: MapErrorKind,
}

/// What is wrong with a map.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MapErrorKind {
    #[error("cannot read the map: {0}")]
    Unreadable(String),
    #[error("the map generator refused its parameters: {0}")]
    Generator(String),
    #[error("this is a directory; give the path of a map file such as maps/paper-fig4.txt")]
    IsDirectory,
    #[error("this looks like a binary file (it holds a NUL byte); a map is plain text of '#', '.' and 'm'")]
    Binary,
    #[error("the map is not valid UTF-8 text; a map is plain text of '#', '.' and 'm'")]
    NotUtf8,
    #[error("the map is empty; write one grid row per line using '#' (wall), '.' (floor) and 'm' (landmark)")]
    Empty,
    #[error("the map starts with {0} blank line(s); remove them (blank lines are allowed only after the last row)")]
    LeadingBlankLines(usize),
    #[error("the map has {cells} cells, more than the limit of {limit}; use a smaller map")]
    TooLarge { cells: u64, limit: u64 },
    #[error("unknown character {0:?}; use '#' (wall), '.' (floor) or 'm' (landmark)")]
    UnknownChar(char),
    #[error("ragged row: it has {found} cells but the first row has {expected}; all rows must be the same length")]
    Ragged { expected: usize, found: usize },
    #[error("the map has {0} landmark(s); it needs at least 2 'm' cells (a start and a goal)")]
    TooFewLandmarks(usize),
    #[error(
        "landmark {landmark} cannot be reached from landmark 0 (at {from_pos}); every landmark must be \
         reachable from every other: open a path or remove it"
    )]
    Unreachable { landmark: u32, from: u32, from_pos: String },
}

impl fmt::Display for MapError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if let Some(column) = self.column {
            write!(f, ":{column}")?;
        }
        write!(f, ": {}", self.kind)
    }
}

impl std::error::Error for MapError {}
