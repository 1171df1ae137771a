//! What can stop a sweep or a merge before its runs are recorded. A run that fails does not stop a
//! sweep: it is recorded as failed (see `status.csv`).

use crate::base::{ConfigError, FileError};
use crate::run::MemoryError;
use crate::world::MapError;

/// What stopped a sweep or a merge; each variant wraps a lower layer's error, whose message it says once.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A map that cannot be used.
    #[error(transparent)]
    Map(#[from] MapError),
    /// A value that cannot be used.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A map too large for memory.
    #[error(transparent)]
    Memory(#[from] MemoryError),
    /// A file that cannot be read or written.
    #[error(transparent)]
    File(#[from] FileError),
}
