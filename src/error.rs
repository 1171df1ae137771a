//! Errors. Each one names what is wrong and where (file, line and column; key; flag) and says what
//! would be right, so that a user can fix the input without reading the source.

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
    #[error("this is a directory; give the path of a map file such as maps/paper-fig4.txt")]
    IsDirectory,
    #[error("this looks like a binary file (it holds a NUL byte); a map is plain text of '#', '.' and 'm'")]
    Binary,
    #[error("the map is not valid UTF-8 text; a map is plain text of '#', '.' and 'm'")]
    NotUtf8,
    #[error("the map is empty; write one grid row per line using '#' (wall), '.' (floor) and 'm' (landmark)")]
    Empty,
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
    #[error(
        "the Q table would need {} per agent ({cells} free cells x {landmarks} landmarks), and {agents} agent(s) \
         run at once: {} in all, but this machine has {} available; use a map with fewer free cells or \
         landmarks, or fewer --threads",
        gib(*per_agent), gib(per_agent.saturating_mul(*agents)), gib(*available)
    )]
    TooMuchMemory {
        cells: usize,
        landmarks: usize,
        per_agent: u64,
        agents: u64,
        available: u64,
    },
}

/// A byte count for people: GiB with one decimal, or MiB below 1 GiB.
fn gib(bytes: u64) -> String {
    if bytes >= 1 << 30 {
        format!("{:.1} GiB", bytes as f64 / (1u64 << 30) as f64)
    } else {
        format!("{:.1} MiB", bytes as f64 / (1u64 << 20) as f64)
    }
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

/// A parameter value that cannot be used. `key` is the parameter's name as the user wrote it (a flag
/// such as `--alpha` or a config key such as `alpha`).
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{key}: {message}")]
pub struct ConfigError {
    pub key: String,
    pub message: String,
}

impl ConfigError {
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        ConfigError {
            key: key.into(),
            message: message.into(),
        }
    }
}

/// Everything that can stop a command.
#[derive(Debug, Error)]
pub enum Error {
    #[error("{0}")]
    Map(#[from] MapError),
    #[error("{0}")]
    Config(#[from] ConfigError),
    /// An input or output path that is unusable before any work starts: bad input.
    #[error("{}: {message}", path.display())]
    Path { path: PathBuf, message: String },
    /// A run that could not finish (its learning diverged).
    #[error("{0}")]
    Run(crate::run::RunError),
    /// A figure could not be drawn.
    #[error("{0}")]
    Plot(#[from] crate::plot::PlotError),
    /// Ctrl-C stopped the command; the message says what was kept and how to go on.
    #[error("interrupted: {0}")]
    Interrupted(String),
    /// Writing results failed after work was done.
    #[error("writing {}: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

impl Error {
    /// The process exit status for this error: 2 for bad input (flags, map, config, paths), 130 for
    /// Ctrl-C, 1 for any other failure.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Map(_) | Error::Config(_) | Error::Path { .. } => 2,
            Error::Run(_) | Error::Plot(_) | Error::Write { .. } => 1,
            // 128 + SIGINT, as a shell reports a process that Ctrl-C ended.
            Error::Interrupted(_) => 130,
        }
    }
}
