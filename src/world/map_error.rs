//! A map that cannot be used: the file, the line and the column that show why, and what would be right,
//! so that a user can fix the map without reading the source.

use std::fmt;
use std::path::PathBuf;

use thiserror::Error;

/// A map that cannot be used, with the place in the file that shows why.
#[derive(Debug, Clone, PartialEq)]
pub struct MapError {
    /// The map's file.
    pub file: PathBuf,
    /// 1-based line, when the problem has a place in the file.
    pub line: Option<usize>,
    /// 1-based column (in characters), when the problem has a place in the file.
    pub column: Option<usize>,
    /// What is wrong.
    pub kind: MapErrorKind,
}

/// What is wrong with a map.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MapErrorKind {
    /// The file cannot be read.
    #[error("cannot read the map: {0}")]
    Unreadable(String),
    /// A generated map's parameters are refused.
    #[error("the map generator refused its parameters: {0}")]
    Generator(String),
    /// The path is a directory.
    #[error("this is a directory; give the path of a map file such as maps/paper-fig4.txt")]
    IsDirectory,
    /// The file holds a NUL byte.
    #[error("this looks like a binary file (it holds a NUL byte); a map is plain text of '#', '.' and 'm'")]
    Binary,
    /// The file is not UTF-8.
    #[error("the map is not valid UTF-8 text; a map is plain text of '#', '.' and 'm'")]
    NotUtf8,
    /// The file holds no grid.
    #[error("the map is empty; write one grid row per line using '#' (wall), '.' (floor) and 'm' (landmark)")]
    Empty,
    /// Blank lines before the first row.
    #[error("the map starts with {0} blank line(s); remove them (blank lines are allowed only after the last row)")]
    LeadingBlankLines(usize),
    /// More cells than a map may have.
    #[error("the map has {cells} cells, more than the limit of {limit}; use a smaller map")]
    TooLarge {
        /// The map's cells.
        cells: u64,
        /// The most cells a map may have.
        limit: u64,
    },
    /// A character that is not `#`, `.` or `m`.
    #[error("unknown character {0:?}; use '#' (wall), '.' (floor) or 'm' (landmark)")]
    UnknownChar(char),
    /// A row of another length than the first.
    #[error("ragged row: it has {found} cells but the first row has {expected}; all rows must be the same length")]
    Ragged {
        /// The first row's length.
        expected: usize,
        /// This row's length.
        found: usize,
    },
    /// Fewer than 2 landmarks.
    #[error("the map has {0} landmark(s); it needs at least 2 'm' cells (a start and a goal)")]
    TooFewLandmarks(usize),
    /// A landmark that cannot be reached from another.
    #[error(
        "landmark {landmark} cannot be reached from landmark 0 (at {from_pos}); every landmark must be \
         reachable from every other: open a path or remove it"
    )]
    Unreachable {
        /// The landmark that cannot be reached.
        landmark: u32,
        /// The landmark it cannot be reached from.
        from: u32,
        /// Where that landmark is, as `line:column`.
        from_pos: String,
    },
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
